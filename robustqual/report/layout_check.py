"""A drawn page checked for what a reader would trip over: text that leaves the page or
its table cell, text over other text, a legend over the data, a marker outside its axes.

Used by the tests on every page of a report; also handy when adding a page::

    from robustqual.report.layout_check import layout_problems
    assert not layout_problems(fig)
"""
from __future__ import annotations

import numpy as np
from matplotlib.text import Text

__all__ = ["layout_problems"]

#: Slack of every comparison [px at the figure's dpi].
TOL_PX = 1.5
#: A cell's text must keep this share of the cell's width clear of each side: the text's
#: width at the check's resolution is not its width at every zoom of the PDF (a text
#: 1.6 px inside its cell here ran past it drawn at 80 dpi). [-]
CELL_MARGIN = 0.02


def _inside(inner, outer, tol=TOL_PX) -> bool:
    return (inner.x0 >= outer.x0 - tol and inner.x1 <= outer.x1 + tol
            and inner.y0 >= outer.y0 - tol and inner.y1 <= outer.y1 + tol)


def _overlap(a, b, tol=TOL_PX) -> bool:
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > tol
            and min(a.y1, b.y1) - max(a.y0, b.y0) > tol)


def _undrawn_tick_labels(fig) -> set:
    """Tick labels matplotlib keeps but does not draw: their ticks lie outside the view
    interval (compared in the axis's own scale, linear or log, with a relative slack)."""
    out = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            scale = axis.get_transform()
            lo, hi = sorted(scale.transform(np.asarray(axis.get_view_interval(), float)))
            slack = 1e-9 * max(abs(hi - lo), 1e-300)
            for ticks, locs in ((axis.majorTicks, axis.get_majorticklocs()),
                                (axis.minorTicks, axis.get_minorticklocs())):
                for k, t in enumerate(ticks):     # ticks past the locator's are spares
                    loc = float(scale.transform(np.array([t.get_loc()], float))[0]) \
                        if k < len(locs) else np.nan
                    if not lo - slack <= loc <= hi + slack:
                        out |= {id(t.label1), id(t.label2)}
    return out


def _texts(fig, renderer):
    hidden = _undrawn_tick_labels(fig)
    out = []
    for t in fig.findobj(Text):
        if t.get_visible() and t.get_text().strip() and id(t) not in hidden:
            out.append((t, t.get_window_extent(renderer)))
    return out


def _cell_problems(ax, renderer) -> list[str]:
    out = []
    for tab in ax.tables:
        for (r, c), cell in tab.get_celld().items():
            text = cell.get_text()
            if not text.get_text().strip():
                continue
            box, tb = cell.get_window_extent(renderer), text.get_window_extent(renderer)
            room = box.padded(-CELL_MARGIN * box.width, 0.0) if box.width > 0 else box
            if not _inside(tb, room, 0.0):           # too wide, or pushed past an edge
                out.append(f"table cell ({r}, {c}) {text.get_text()[:30]!r}: its text "
                           f"({tb.width:.0f} x {tb.height:.0f} px) leaves the cell "
                           f"({box.width:.0f} x {box.height:.0f} px)")
    return out


def _along(pts, per_segment: int = 24):
    """Points of a polyline in display coordinates, each segment divided into
    ``per_segment`` (a two-point line is a whole segment, not just its ends)."""
    if len(pts) < 2:
        return pts
    t = np.linspace(0.0, 1.0, per_segment, endpoint=False)[:, None]
    seg = [a + t * (b - a) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    return np.vstack(seg + [pts[-1:]])


def _reference_line(pts, axes_box) -> bool:
    """A horizontal or vertical line from one side of the axes to the other (axhline,
    axvline and the like), which a legend may cross."""
    dx, dy = np.ptp(pts[:, 0]), np.ptp(pts[:, 1])
    return (dy < 0.5 and dx >= 0.99 * axes_box.width) or \
        (dx < 0.5 and dy >= 0.99 * axes_box.height)


def _legend_problems(ax, renderer) -> list[str]:
    leg = ax.get_legend()
    if leg is None or not leg.get_visible():
        return []
    box = leg.get_window_extent(renderer)
    if not _overlap(box, ax.get_window_extent(renderer)):
        return []                                  # beside the axes
    out = []
    axes_box = ax.get_window_extent(renderer)
    for line in ax.get_lines():
        xy = np.column_stack([np.asarray(line.get_xdata(), float),
                              np.asarray(line.get_ydata(), float)])
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if not len(xy):
            continue
        pts = _along(line.get_transform().transform(xy))
        if _reference_line(pts, axes_box):
            continue                               # axhline, axvline: across the axes
        half = 0.5 * line.get_linewidth() * ax.figure.dpi / 72.0   # a thick line's width
        hit = ((pts[:, 0] > box.x0 - half) & (pts[:, 0] < box.x1 + half)
               & (pts[:, 1] > box.y0 - half) & (pts[:, 1] < box.y1 + half))
        if hit.any():
            out.append(f"the legend covers {int(hit.sum())} point(s) of "
                       f"{line.get_label()!r}")
    probe = np.array([[box.x0 + fx * box.width, box.y0 + fy * box.height]
                      for fx in np.linspace(0.05, 0.95, 7) for fy in np.linspace(0.05, 0.95, 7)])
    for coll in ax.collections:                      # bands (fill_between) and the like
        tr = coll.get_transform()
        for path in coll.get_paths():
            if len(path.vertices) > 2 and path.contains_points(probe, transform=tr).any():
                out.append(f"the legend covers part of the band {coll.get_label()!r}")
                break
    return out


def _marker_problems(ax) -> list[str]:
    out = []
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    for line in ax.get_lines():
        if line.get_marker() in (None, "None", "", " ") or line.get_linestyle() not in \
                ("None", "", " "):
            continue
        x = np.asarray(line.get_xdata(), float)
        y = np.asarray(line.get_ydata(), float)
        off = (x < x0) | (x > x1) | (y < y0) | (y > y1)
        if off.any():
            out.append(f"marker {line.get_label()!r} at ({x[off][0]:g}, {y[off][0]:g}) lies "
                       f"outside its axes ([{x0:g}, {x1:g}] x [{y0:g}, {y1:g}])")
    return out


def layout_problems(fig) -> list[str]:
    """Everything wrong with a drawn figure's layout, one sentence each (empty: none)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    out = []
    texts = _texts(fig, renderer)
    for t, box in texts:
        if not _inside(box, page):
            out.append(f"text {t.get_text()[:40]!r} leaves the page")
    title = fig.get_suptitle()
    free = [(t, b) for t, b in texts if t in fig.texts
            or (title and t.get_text() == title and t.axes is None and t not in fig.texts)]
    for i, (a, ba) in enumerate(free):              # the page's own texts (caption, notes)
        for b, bb in free[i + 1:]:
            if _overlap(ba, bb):
                out.append(f"texts {a.get_text()[:30]!r} and {b.get_text()[:30]!r} overlap")
    for ax in fig.axes:
        ab = ax.get_tightbbox(renderer)
        for t, box in free:
            if ab is not None and _overlap(box, ab) and ax.get_visible() and ax.axison:
                out.append(f"text {t.get_text()[:30]!r} overlaps the axes "
                           f"{ax.get_title() or ax.get_xlabel() or '?'!r}")
        out += _cell_problems(ax, renderer)
        out += _legend_problems(ax, renderer)
        out += _marker_problems(ax)
    return out


"""Report page: would this uncertainty model have predicted AV-4?  (``backtest.json``)"""
from __future__ import annotations

from .text.backtest_text import sized_by_av4_text
from .layout import page, table

__all__ = ["backtest_page"]

_ROWS = (("F_p,max [kN]", "Fp_max", 1e-3, ",.1f"), ("fill time [s]", "fill_time_s", 1.0, ".3f"))
_CHECKS = (("deploy q [Pa]", "deploy_q_Pa", 1.0, ".1f"), ("deploy Mach [-]", "deploy_mach", 1.0,
                                                          ".3f"),
           ("deploy altitude [km]", "deploy_altitude_m", 1e-3, ".2f"))


def _cells(label, b, scale, fmt):
    if not b["n"]:
        return [label, "no sample flew", "", "", f"{b['flown'] * scale:{fmt}}", "", "", ""]
    verdict = "inside" if b["inside_95"] else "OUTSIDE"
    info = "" if b["informative"] else " (uninformative)"
    return [label, f"{b['median'] * scale:{fmt}}",
            f"[{b['p2_5'] * scale:{fmt}}, {b['p97_5'] * scale:{fmt}}]",
            f"[{b['p5'] * scale:{fmt}}, {b['p95'] * scale:{fmt}}]",
            f"{b['flown'] * scale:{fmt}}", f"{b['flown_percentile']:.1f}", verdict,
            f"{b['halfwidth_pct']:.1f} %{info}"]


def _draw_bands(ax, r):
    """Each load model's peak-load band with its median and the flown load."""
    models = list(r["models"])
    for i, lm in enumerate(models):
        b = r["models"][lm]["Fp_max"]
        if not b["n"]:
            continue
        ax.plot([b["p2_5"] / 1e3, b["p97_5"] / 1e3], [i, i], color="C0", lw=6, alpha=0.35,
                label="95 % band" if i == 0 else None)
        ax.plot([b["p5"] / 1e3, b["p95"] / 1e3], [i, i], color="C0", lw=10, alpha=0.5,
                label="90 % band" if i == 0 else None)
        ax.plot(b["median"] / 1e3, i, "o", color="C0", label="median" if i == 0 else None)
    flown = r["models"][models[0]]["Fp_max"]["flown"] / 1e3
    ax.axvline(flown, color="C3", label=f"flown {flown:.1f} kN")
    ax.set_yticks(range(len(models)), models)
    ax.set_ylim(-0.7, len(models) - 0.3)
    ax.set_xlabel("AV-4 peak load predicted from the expected state [kN]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)   # off the bands


def backtest_page(run):
    """The AV-4 backtest: per load model the predicted peak load and fill time against the
    flight, and the deploy q, Mach and altitude as a check of the targeting model (None
    when the run folder has no ``backtest.json``)."""
    r = run.backtest
    if r is None:
        return None
    rows = []
    for lm, m in r["models"].items():
        rows += [_cells(f"{lm}: {label}", m[key], sc, fmt) for label, key, sc, fmt in _ROWS]
    rows += [_cells(label, r[key], sc, fmt) for label, key, sc, fmt in _CHECKS]

    def draw(fig):
        ax = fig.add_axes([0.03, 0.55, 0.94, 0.33])
        table(ax, rows, ["quantity", "median", "95 % band", "90 % band", "flown",
                         "flown percentile", "flown is", "half-width"],
              [0.24, 0.08, 0.14, 0.14, 0.08, 0.09, 0.06, 0.17], fontsize=8)
        _draw_bands(fig.add_axes([0.2, 0.24, 0.62, 0.24]), r)
    fc = r["forecast_atmosphere"]
    return page("Would this uncertainty model have predicted AV-4?", (
        f"AV-4 flown from its expected state of Table 5 (43,780 m, 708.4 m/s, Mach 2.178, "
        f"519 Pa) on the forecast atmosphere the expected column implies (US76 density x "
        f"{fc['rho_scale']:.3f}, T {fc['dT_K']:+.2f} K), with this campaign's dispersion "
        f"model: trigger {r['trigger']}, targeting errors as {r['sigma_convention']}, the "
        f"day's atmosphere, the constants' calibration posterior; {r['n']:,} samples. A band "
        f"is uninformative when its half-width exceeds {r['informative_halfwidth_pct']:.1f} % "
        f"of its median. {_sized_sentence(r)}"
        + (" Under the 3-sigma reading the flown q and Mach sit at 3 sigma of their own "
           "dispersion by construction." if r["sigma_convention"] == "3-sigma" else "")),
        draw)


def _sized_sentence(r: dict) -> str:
    """The backtest's own verdict on what AV-4 sized, as a sentence of the caption."""
    text = sized_by_av4_text(r)
    left = r.get("left_out") or []
    out = f" ({', '.join(left)} left out of the fits)" if left else ""
    return text[0].upper() + text[1:] + out + "."

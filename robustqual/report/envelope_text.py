"""Page 1's lead when the campaign names a model ensemble (``[epistemic]``): the envelope
of P(all within the band) over the models, which model gives which end, the per-model
table and the weighted mixture."""
from __future__ import annotations

import math

from ..flighttest.model_ensemble import pair_label
from ..studies.responses import RESPONSES
from .layout import table

__all__ = ["model_table_height", "envelope_lines", "draw_model_table", "robust_models_page"]


def _f(v, fmt=".3f") -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) \
        else format(v, fmt)


def envelope_lines(s: dict) -> list:
    """The envelope sentence and the mixture (empty for a single-model run)."""
    e = s.get("epistemic") or {}
    env, models = e.get("envelope"), e.get("models", [])
    if len(models) < 2 or not env:
        return []
    band = s["band_pct"]
    out = [f"P(all within ±{band:g} %) between {_f(env['min'])} ({env['argmin']}) and "
           f"{_f(env['max'])} ({env['argmax']}), over {len(models)} models on the same "
           "samples: the envelope is how far the answer moves between models the AV-4 "
           "data do not tell apart (not a probability interval)."]
    mix = e.get("mixture")
    if mix:
        out.append(f"Weighted mixture of the models: P(all within) = "
                   f"{_f(mix['p_all_within'])} [{_f(mix['lo'])}, {_f(mix['hi'])}].")
    return out


#: Page height [fraction] of one row of the per-model table at its full font size.
ROW_HEIGHT = 0.021
#: The per-model table's lowest edge on a page (above the caption) [fraction of height].
TABLE_FLOOR = 0.1


def model_table_height(s: dict) -> float:
    """Page height [fraction] the per-model table takes at its full size (0 if none)."""
    n = len((s.get("epistemic") or {}).get("models", []))
    return 0.0 if n < 2 else min(0.4, ROW_HEIGHT * (n + 1))


def draw_model_table(fig, s: dict, top: float) -> None:
    """The per-model table (P(all within), its interval, weight, each exceedance).

    The table sits above the page's footer, one row of ``ROW_HEIGHT`` of the page height
    per model and the header (at most 0.4), so that a large ensemble does not run into the
    footer; where the text above it ends lower than that, at ``top`` (a fraction of the
    page height), it is squeezed, with a smaller font, to stay below it.
    """
    models = (s.get("epistemic") or {}).get("models", [])
    if len(models) < 2:
        return
    size = 9 if len(models) <= 6 else 7.5
    h = model_table_height(s)
    if top - TABLE_FLOOR < h:
        room = max(top - TABLE_FLOOR, 0.3 * h)
        size *= room / h
        h = room
    rect = (0.05, TABLE_FLOOR, 0.9, h)
    rows = [[pair_label(m["model_set"], m["load_model"]), _f(m["p_all_within"]),
             f"[{_f(m['lo'])}, {_f(m['hi'])}]",
             "-" if m["weight"] is None else f"{m['weight']:.3g}",
             *[_f(m["p_exceed"][k]) for k in RESPONSES]] for m in models]
    band = s["band_pct"]
    cols = ["model set / load model", "P(all within)", "interval", "weight",
            *[f"P(|{k.removesuffix('_pct')}| > {band:g} %)" for k in RESPONSES]]
    table(fig.add_axes(rect), rows, cols, widths=[0.24, 0.1, 0.15, 0.06, 0.15, 0.15, 0.15],
          fontsize=size, fill=True)


def _cell(x) -> str:
    return "-" if x is None or x.get("p_all_within") is None else \
        f"{_f(x['p_all_within'])} [{_f(x['lo'])}, {_f(x['hi'])}]"


def _robust_model_rows(e: dict) -> tuple:
    """One row per model, one column per design (numbered), and the worst case of each
    design; then the designs' key: number, name and conditions."""
    by = {(x["design"], x["model"]): x for x in e["out_of_sample"]}
    names = list(e["designs"])
    rows = [[m, *[_cell(by.get((n, m))) for n in names]] for m in e["models"]]
    worst = []
    for n in names:
        ps = [by[(n, m)]["p_all_within"] for m in e["models"]
              if (n, m) in by and by[(n, m)]["p_all_within"] is not None]
        worst.append(_f(min(ps)) if ps else "n/a")
    rows.append(["worst over the models", *worst])
    cols = ["model set / load model"] + [f"design {j + 1}" for j in range(len(names))]
    key = [[f"design {j + 1}", n, f"{d['vehicle_mass_kg']:,.0f}", f"{d['altitude_m']:,.0f}",
            f"{d['flight_path_angle_deg']:.2f}"] for j, (n, d) in enumerate(e["designs"].items())]
    return rows, cols, key


def robust_models_page(run):
    """The robust stage's designs under every model of the ensemble (None without one).

    One row per model and one column per design (the robust stage's, the deterministic
    optimum, and each single-model robust design with ``worst_model`` or ``mixture``), so
    that a large ensemble stays readable; the last row is each design's worst case.
    """
    from .layout import page

    r = run.robust or {}
    e = r.get("epistemic")
    if not e:
        return None
    rows, cols, key = _robust_model_rows(e)
    k = len(cols) - 1

    def draw(fig):
        h = min(0.45, 0.03 * (len(rows) + 1))
        table(fig.add_axes((0.05, 0.85 - h, 0.9, h)), rows, cols,
              widths=[0.28] + [0.72 / k] * k, fontsize=8 if k > 2 else 9, fill=True)
        hk = min(0.85 - h - 0.2, 0.03 * (len(key) + 1))
        table(fig.add_axes((0.05, 0.85 - h - 0.05 - hk, 0.9, hk)), key,
              ["design", "what it is", "m_v [kg]", "h0 [m]", "gamma0 [deg]"],
              widths=[0.12, 0.43, 0.15, 0.15, 0.15], fontsize=9, fill=True)
    objective = {"worst_model": "judged by the worst model", "mixture": "judged by the "
                 "models' weighted mixture", "first_model": "judged by the run's own model"}
    return page("Robust designs under every model, "
                + objective.get(e["model_objective"], e["model_objective"]),
                f"P(all within ±{run.summary['band_pct']:g} %) of each design on the same "
                f"{r['n_check']:,} fresh samples under each model of [epistemic] (95 % Wilson "
                "intervals); 'robust' is the robust stage's design (model_objective "
                f"{e['model_objective']}), 'robust <model>' the single-model robust design of "
                "that model; the lower table says which design each column is. The last row "
                "of the upper table is each design's smallest P over the models.", draw)

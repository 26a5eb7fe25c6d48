"""Page 1 of the report: the decision, in words a test manager reads in half a minute.

The verdict and the design it is about; the probability that all three loads land within
the band, with its interval and its range over what is not known; each response's risk;
what drives the peak load's spread; and what would change the verdict.
"""
from __future__ import annotations

import textwrap

from ..flighttest.decision import DecisionSettings, decide
from ..studies.responses import RESPONSE_LABELS, RESPONSES
from .layout import page

__all__ = ["decision_page", "decision_text", "top_driver"]

#: Plain names of the uncertain inputs on page one.
INPUT_WORDS = {"mach": "the deploy Mach number (targeting)",
               "dynamic_pressure": "the deploy dynamic pressure (targeting)",
               "altitude": "the deploy altitude (targeting)",
               "atm_density": "the test day's air density",
               "atm_temperature": "the test day's temperature",
               "load_constant": "the opening-load constant",
               "alpha": "Greene's fill-time constant",
               "peak_load_discrepancy": "the load model's flight-to-flight discrepancy"}


def _p(v) -> str:
    return "n/a" if v is None else f"{v:.2f}"


def _design(d: dict) -> str:
    return (f"vehicle mass {d['vehicle_mass_kg']:,.0f} kg, altitude {d['altitude_m']:,.0f} m, "
            f"flight path angle {d['flight_path_angle_deg']:.1f} deg at line stretch")


def top_driver(s: dict, response: str = "dFp_max_pct") -> tuple[str, float, str] | None:
    """``(input, index, kind)`` of the largest total effect (Sobol' ST from Saltelli, else
    from the PCE, else the Shapley effect) on ``response``; None when none was computed."""
    e = (s.get("sensitivity") or {}).get(response) or {}
    for key, col, kind in (("saltelli", "ST", "total-effect Sobol' index"),
                           ("pce", "ST", "total-effect Sobol' index (PCE)"),
                           ("shapley", "Sh", "Shapley effect")):
        rows = [r for r in e.get(key) or [] if isinstance(r, dict) and r.get(col) is not None]
        if rows:
            r = max(rows, key=lambda x: x[col])
            return r["input"], float(r[col]), kind
    return None


def _range(s: dict, d: dict) -> str:
    """The answer's range over what is not known, from the run's own sensitivities (at the
    run's design; the decision may be at the robust one)."""
    h = s.get("headline") or {}
    env = h.get("envelope") or {}
    parts = [f"P = {_p(h.get('p_all_within'))}"]
    if env:
        parts.append(f"{_p(env['min'])} to {_p(env['max'])} across the load models")
    dc = s.get("discrepancy")
    if dc:
        pts = [p for p in dc["curve"] if p["earth_mars_correlation"] < 1.0
               and p["p_all_within"] is not None]
        if pts:
            ps = [p["p_all_within"] for p in pts]
            parts.append(f"{_p(min(ps))} to {_p(max(ps))} as the discrepancy's Earth-Mars "
                         f"correlation runs over {pts[0]['earth_mars_correlation']:g}-"
                         f"{pts[-1]['earth_mars_correlation']:g} "
                         f"({dc['earth_mars_correlation']:g} assumed)")
        parts.append(f"{_p(dc['without']['p_all_within'])} without the discrepancy")
    if d.get("range") and d["design"] != s["design"]:
        parts.append(f"{_p(d['range'][0])} to {_p(d['range'][1])} across the models at the "
                     "recommended design")
    elif d.get("worst_model_p") is not None:
        parts.append(f"{_p(d['worst_model_p'])} under the worst model at the recommended "
                     "design")
    where = "at the run's design" if d["design"] == s["design"] else \
        f"at the run's own design ({_design(s['design'])})"
    return f"{where}, " + "; ".join(parts)


def _risks(s: dict) -> str:
    band = s["band_pct"]
    p = {r["response"]: r["p"] for r in s["exceedance"] if r["event"] == f"|d| > {band:g}%"}
    return ", ".join(f"{RESPONSE_LABELS.get(k, k)} {_p(p.get(k))}" for k in RESPONSES)


def _changes(d: dict) -> str:
    need = d["p_required"]
    clear = [c["what"] for c in d.get("changes", []) if c["clears"]]
    if d["verdict"] == "GO":
        return (f"the verdict holds while the interval's lower end stays above {need:g}; "
                + ("it would not under: " + "; ".join(
                    c["what"] for c in d["changes"] if not c["clears"])
                   if any(not c["clears"] for c in d.get("changes", [])) else
                   "every sensitivity shown keeps it"))
    if clear:
        return f"it would be GO {'; or '.join(clear)}"
    return (f"none of the run's sensitivities reaches {need:g}; a GO needs a test that "
            "keeps the peak load within the band more often (a narrower targeting or a "
            "load model with a smaller flight-to-flight discrepancy), or a lower "
            "[decision] p_required")


def _decision(run) -> tuple[dict | None, str]:
    """The run's decision, or one the report makes from its summary with the campaign's
    ``[decision]`` settings when the folder has none (a run made without the main job);
    and a note saying which."""
    if run.decision is not None:
        return run.decision, ""
    if run.empty:
        return None, ""
    kw = ((run.manifest.get("campaign") or {}).get("decision") or {})
    settings = DecisionSettings(**{k: kw[k] for k in ("p_required", "require_worst_model")
                                   if k in kw})
    return decide(run.summary, run.robust, settings), (
        "This folder has no decision stage: the report made the decision from the run's "
        "summary with the campaign's [decision] settings.")


def decision_text(run) -> list[str]:
    """The page's paragraphs (also what ``summarize`` prints first)."""
    s = run.summary
    d, note = _decision(run)
    if d is None:
        return ["No decision: every sample of the run failed (see the next pages)."]
    lo, hi = d["interval"]
    out = [f"The test at {_design(d['design'])} ({d['at']}) lands all three loads within "
           f"±{s['band_pct']:g} % of the Mars values with probability "
           f"{_p(d['p_all_within'])} [{_p(lo)}, {_p(hi)}]; {d['p_required']:g} is required"
           + (", and of the worst model too" if d.get("require_worst_model") else "") + ".",
           f"Over what is not known, {_range(s, d)}.",
           f"Chance that each response misses the band (at the run's design): {_risks(s)}."]
    drv = top_driver(s)
    if drv:
        name, v, kind = drv
        noise = (", above 1 by the estimate's sampling noise: an index is at most 1"
                 if v > 1 else "")
        out.append(f"What drives the peak load's spread: {INPUT_WORDS.get(name, name)} "
                   f"({kind} {v:.2f}{noise}).")
    out.append(f"What would change the verdict: {_changes(d)}.")
    return out + ([note] if note else [])


def decision_page(run):
    """Page 1: the verdict, the design, P with its interval and range, the risks, the
    driver and what would change the verdict."""
    d, _ = _decision(run)
    verdict = d["verdict"] if d else "no decision"

    def draw(fig):
        fig.text(0.05, 0.84, verdict, fontsize=40, fontweight="bold",
                 color={"GO": "#1a7f37", "NO-GO": "#b42318"}.get(verdict, "0.3"))
        y = 0.70
        for para in decision_text(run):
            lines = textwrap.wrap(para, 118)
            fig.text(0.05, y, "\n".join(lines), fontsize=12, va="top")
            y -= 0.034 * len(lines) + 0.03
    return page(f"Decision for campaign {run.summary['name']}",
                "The verdict compares the lower end of the interval with the probability "
                "required ([decision] p_required). The pages after this one give the numbers "
                "behind each sentence: the campaign summary, the dispersions and their "
                "sources, the backtest, the loads, the probabilities, the sensitivities, the "
                "robust design, the risk map and the provenance.", draw)

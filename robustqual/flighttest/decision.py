"""The decision a run supports: GO when the headline's interval at the recommended design
clears the required probability, else NO-GO with what the recommended design reaches.

The recommended design is the robust optimum when the robust stage converged and did at
least as well as the deterministic design on the same fresh samples; else the run's design
(a robust design that does worse out of sample than where it started is not recommended,
and the decision says so).  Its P is the headline quantity there: the robust stage's
``p_predictive`` (the mixture of the models on fresh samples) or, without a robust stage,
the run's headline; ``range`` is its smallest and largest P over the models.
``[decision] p_required`` is the probability the test must reach that all three responses
land within the band; ``require_worst_model`` also asks it of the worst model.  What would
change the verdict is read off the run's own sensitivities: the answer without the
discrepancy (a correlation of 1), along the Earth-Mars correlation, and under the worst
model.
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DecisionSettings", "decide"]


@dataclass(frozen=True)
class DecisionSettings:
    """``[decision]``: the probability required and whether the worst model must reach it."""

    p_required: float = 0.9
    require_worst_model: bool = False


def _fresh(robust: dict, key: str):
    """A design's P on the robust stage's fresh samples: ``(P, [lo, hi], worst, range,
    basis)`` from its ``p_predictive`` and ``p_by_model``, or None."""
    u = robust if key == "robust" else robust.get("deterministic_under_models") or {}
    q = u.get("p_predictive")
    if not q:
        return None
    by = list((u.get("p_by_model") or {}).values())
    rng = [min(by), max(by)] if len(by) > 1 else None
    basis = "the models' weighted mixture" if len(by) > 1 else "its model"
    return q["p_all_within"], [q["lo"], q["hi"]], u.get("worst_model_p"), rng, basis


def _point(summary: dict, robust: dict | None):
    """(design, P, [lo, hi], worst model P, range over the models, where the numbers come
    from)."""
    if robust and robust.get("status") == "converged" and robust.get("p_predictive"):
        rob, det = _fresh(robust, "robust"), _fresh(robust, "deterministic")
        if det is not None and det[0] > rob[0]:
            return (robust["deterministic_design"], *det[:4],
                    f"the run's design, on fresh samples, {det[4]}; the robust design did "
                    f"worse there, {rob[0]:.3f} against {det[0]:.3f}, so it is not "
                    "recommended")
        return (robust["robust_design"], *rob[:4],
                f"the robust design, on fresh samples, {rob[4]}")
    h = summary["headline"]
    env = h.get("envelope") or {}
    worst = env.get("min", h["p_all_within"])
    rng = [env["min"], env["max"]] if env and env.get("argmin") != env.get("argmax") else None
    return (summary["design"], h["p_all_within"], h["interval"], worst, rng,
            "the run's design, on its own rows")


def _changes(summary: dict, p_required: float) -> list:
    """Sensitivities that would (or would not) carry the verdict across ``p_required``."""
    out = []
    d = summary.get("discrepancy")
    if d:
        w = d["without"]["p_all_within"]
        out.append({"what": "without the load model's discrepancy (Earth-Mars correlation 1)",
                    "p_all_within": w, "clears": w is not None and w >= p_required})
        for pt in d["curve"]:
            if pt["earth_mars_correlation"] not in (1.0, d["earth_mars_correlation"]):
                p = pt["p_all_within"]
                out.append({"what": f"Earth-Mars correlation {pt['earth_mars_correlation']:g}",
                            "p_all_within": p, "clears": p is not None and p >= p_required})
    return out


def decide(summary: dict, robust: dict | None, settings: DecisionSettings) -> dict:
    """``{verdict, p_required, design, p_all_within, interval, worst_model_p, range, at,
    changes}`` (JSON-ready)."""
    design, p, interval, worst, rng, where = _point(summary, robust)
    lo = interval[0]
    ok = lo is not None and lo >= settings.p_required
    if settings.require_worst_model:
        ok = ok and worst is not None and worst >= settings.p_required
    return {"verdict": "GO" if ok else "NO-GO", "p_required": settings.p_required,
            "require_worst_model": settings.require_worst_model, "design": design,
            "p_all_within": p, "interval": interval, "worst_model_p": worst, "range": rng,
            "at": where, "changes": _changes(summary, settings.p_required)}

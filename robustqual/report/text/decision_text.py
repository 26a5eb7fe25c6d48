"""The answer of a run, printed: the decision that leads the printout and the headline P
with what it integrates over (:mod:`robustqual.flighttest.decision`,
:mod:`robustqual.flighttest.headline`)."""
from __future__ import annotations

from .columns import fit, num

__all__ = ["decision_lines", "headline_lines"]


def decision_lines(d: dict) -> list[str]:
    """The decision that leads the printout: GO or NO-GO, why, and at which design.

    Parameters
    ----------
    d : dict
        A :func:`~robustqual.flighttest.decision.decide` result (``decision.json``).

    Returns
    -------
    list of str
        The sentence wrapped at the width, continuation lines indented.
    """
    des = d["design"]
    where = (f"m_v {des['vehicle_mass_kg']:,.0f} kg, h0 {des['altitude_m']:,.0f} m, gamma0 "
             f"{des['flight_path_angle_deg']:.1f} deg")
    lo, hi = d["interval"]
    p = f"P(all within) = {d['p_all_within']:.3f} [{lo:.3f}, {hi:.3f}]"
    if d.get("range"):
        p += f" ({d['range'][0]:.3f} to {d['range'][1]:.3f} over the models)"
    req = f"{d['p_required']:g}"
    if d["verdict"] == "GO":
        return fit([f"Decision: GO -- {p}, its lower bound >= {req} required, at {where} "
                    f"({d['at']})"])
    if lo is not None and lo < d["p_required"] <= d["p_all_within"]:
        why = f"its lower bound {lo:.3f} is below the {req} required"
    elif d["p_all_within"] < d["p_required"]:
        why = f"below the {req} required"
    else:
        why = f"the worst model's {d['worst_model_p']:.3f} is below the {req} required"
    return fit([f"Decision: NO-GO -- {p} at the recommended design, {why}; at {where} "
                f"({d['at']})"])


def headline_lines(s: dict) -> list[str]:
    """The printed headline: P with its interval, and what it integrates over.

    Parameters
    ----------
    s : dict
        A run's summary (``summary.json``); its ``headline`` entry is printed.

    Returns
    -------
    list of str
        Empty for a summary without a headline.
    """
    h = s.get("headline")
    if not h:
        return []
    lo, hi = h["interval"]
    lines = [f"Headline: P(all three responses within ±{h['band_pct']:g} % of Mars) = "
             f"{num(h['p_all_within'])} [{num(lo)}, {num(hi)}], over:"]
    lines += [f"  - {b}" for b in h["basis"]]
    env = h.get("envelope")
    if env and env["argmin"] != env["argmax"]:
        lines.append(f"  range over the models: {env['min']:.3f} ({env['argmin']}) to "
                     f"{env['max']:.3f} ({env['argmax']})")
    for k, v in (h.get("readings") or {}).items():
        lines.append(f"  sensitivity: targeting errors as AV-4's difference read {k} "
                     f"({v['model']}): {num(v['p_all_within'])} [{num(v['lo'])}, {num(v['hi'])}]")
    return fit(lines)

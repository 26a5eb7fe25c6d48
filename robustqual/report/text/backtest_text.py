"""The AV-4 backtest, printed (``robustqual backtest``, and the main job's backtest stage):
per load model the band of the peak load and of the fill time against what was flown, and
the targeting check (:func:`robustqual.flighttest.backtest.run_backtest`'s result).

A band too wide to say more than the flights' own spread is marked ``*`` after its
half-width, the legend under the table saying so.
"""
from __future__ import annotations

from .columns import fit

__all__ = ["format_backtest"]

#: Width of the quantity column (``deploy altitude [m]``).
_LABEL = 19
#: Width of a band's column (``[30,629, 154,908]``).
_BAND = 17


def _row(label: str, b: dict, scale: float = 1.0, fmt: str = ",.0f") -> str:
    """One quantity: median, 95 % and 90 % bands, flown value, its percentile, inside or
    outside, the half-width (``*``: uninformative)."""
    if not b["n"]:
        return f"  {label:<{_LABEL}s} no sample flew: no band"
    inside = "inside" if b["inside_95"] else "OUTSIDE"
    mark = "" if b["informative"] else "*"
    b95 = f"[{b['p2_5'] * scale:{fmt}}, {b['p97_5'] * scale:{fmt}}]"
    b90 = f"[{b['p5'] * scale:{fmt}}, {b['p95'] * scale:{fmt}}]"
    return (f"  {label:<{_LABEL}s} {b['median'] * scale:>7{fmt}} {b95:>{_BAND}s} "
            f"{b90:>{_BAND}s} {b['flown'] * scale:>7{fmt}} {b['flown_percentile']:5.1f} "
            f"{inside:<7s} {b['halfwidth_pct']:5.1f} %{mark}")


def _head() -> str:
    return (f"  {'quantity':<{_LABEL}s} {'median':>7s} {'95 % band':>{_BAND}s} "
            f"{'90 % band':>{_BAND}s} {'flown':>7s} {'pctile':>5s} {'':<7s} half-width")


def format_backtest(r: dict) -> str:
    """Printable table of a backtest's result.

    Parameters
    ----------
    r : dict
        A :func:`~robustqual.flighttest.backtest.run_backtest` result (``backtest.json``).

    Returns
    -------
    str
        The lines, each at most the width, joined by newlines.
    """
    fa = r["forecast_atmosphere"]
    lines = [f"AV-4 backtest: trigger {r['trigger']}, targeting errors as "
             f"{r['sigma_convention']}, {r['n']:,} Monte Carlo samples (seed {r['seed']})",
             f"  {r['model_set']} model set, from Table 5's expected state (43,780 m, "
             "708.4 m/s, Mach 2.178, 519 Pa)",
             f"  on the forecast atmosphere (US76 density x {fa['rho_scale']:.4f}, "
             f"T {fa['dT_K']:+.2f} K)", "", _head()]
    for lm, m in r["models"].items():
        lines.append(f" {lm} (nominal {m['nominal']['Fp_max']:,.0f} N, "
                     f"{m['nominal']['fill_time_s']:.3f} s; {m['n_failed']} failed)")
        lines.append(_row("F_p,max [N]", m["Fp_max"]))
        lines.append(_row("fill time [s]", m["fill_time_s"], fmt=".3f"))
        v = m.get("variance_shares")
        if v:
            shares = ", ".join(f"{k} {100 * x:.0f} %" for k, x in v["shares"].items())
            lines.append(f"    its band's variance (log F_p,max, one role at a time): {shares}")
    lines.append(" targeting check (all load models)")
    lines.append(_row("deploy q [Pa]", r["deploy_q_Pa"], fmt=".1f"))
    lines.append(_row("deploy Mach [-]", r["deploy_mach"], fmt=".3f"))
    lines.append(_row("deploy altitude [m]", r["deploy_altitude_m"]))
    lines.append(f"  * uninformative: the band's half-width exceeds "
                 f"{r['informative_halfwidth_pct']:.1f} % of its median (the 95 % half-width "
                 "of the flights' own F/(q S0))")
    lines.append("  " + sized_by_av4_text(r))
    return "\n".join(fit(lines))


def sized_by_av4_text(r: dict) -> str:
    """What of the dispersion model was sized with AV-4 itself (``sized_by_av4`` of
    ``backtest.json``), and what that means for the backtest, in one sentence."""
    own = [k for k, v in r.get("sized_by_av4", {}).items() if v]
    return "sized with AV-4 itself: " + (", ".join(own) + " (the band cannot fail where "
                                          "these decide it)" if own else "nothing; the model "
                                          "was fitted without AV-4, so the backtest can fail")

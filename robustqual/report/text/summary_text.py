"""The printed summary of an uncertainty run (``robustqual run``, ``robustqual summary``):
the decision, the campaign, the headline, the dispersions, the exceedance table, what the
answer depends on, the sensitivity indices and the notes, every line at most
:data:`~robustqual.report.text.columns.WIDTH` characters.

It reads the summary (:func:`robustqual.flighttest.summary.summarize`, ``summary.json``)
and nothing else.
"""
from __future__ import annotations

from .columns import fit, num, pack
from .decision_text import decision_lines, headline_lines
from .epistemic_text import discrepancy_lines, epistemic_lines, format_epistemic

__all__ = ["format_summary", "failed_phrase", "interval_label"]


def failed_phrase(s: dict) -> str:
    """How many of the probability rows failed and what the probabilities did with them.

    Parameters
    ----------
    s : dict
        A run's summary (``summary.json``).

    Returns
    -------
    str
        One phrase (the printed summary and the report use it).
    """
    k = s["n_failed"]
    if not k:
        return "none failed"
    if s.get("failed_samples", "exclude") == "miss":       # older summaries excluded them
        return f"{k} failed, counted as misses of every response"
    return (f"{k} failed, excluded ([uncertainty] failed_samples = 'exclude'): the "
            f"probabilities are over the {s['n_independent'] - k} that flew")


def _all_rows_phrase(s: dict) -> str:
    """The failed rows among every sample (the sensitivity rows too, Earth or Mars side),
    when they are more than the probability rows' failures."""
    n = s.get("n_failed_all_rows")
    if n is None or n <= s["n_failed"]:
        return ""
    return f"; {n} of all {s['n_samples']} rows failed (Earth or Mars flight)"


def interval_label(kind: str, replicates) -> str:
    """How an interval was computed, in words (printed summary and report).

    Parameters
    ----------
    kind : str
        The summary's ``interval`` (``binomial-wilson``, ``rqmc-student-t``...).
    replicates : int or None
        The design's replicates (for ``rqmc-student-t``).

    Returns
    -------
    str
    """
    if kind == "rqmc-student-t":
        return f"Student-t across {replicates} independent replicates of the design"
    return {"binomial-wilson": "binomial (Wilson score; Clopper-Pearson beside it)",
            "binomial-clopper-pearson": "binomial (Clopper-Pearson)"}.get(kind, kind)


def _f(v, fmt=".4f") -> str:
    return num(v, fmt)


def _header(s: dict) -> list[str]:
    """The campaign, its design, the samples and statuses, the trigger and atmosphere."""
    d = s["design"]
    corr = s.get("correlated_pairs") or []
    ms = f" ({s['model_set']} model set)" if s.get("model_set") else ""
    lines = fit([f"Campaign {s['name']}: {s['model']}{ms}, Mars reference {s['reference']}, "
                 f"dispersions as {s['sigma_convention']}, {s['method']} sampling, "
                 f"seed {s['seed']}",
                 f"  test design: m_v {d['vehicle_mass_kg']:,.1f} kg, h0 "
                 f"{d['altitude_m']:,.0f} m, gamma0 {d['flight_path_angle_deg']:.2f} deg, "
                 f"Mach {d['mach']:g}",
                 f"  samples {s['n_samples']} ({s['n_independent']} for the probabilities), "
                 f"of those {failed_phrase(s)}" + _all_rows_phrase(s)
                 + f"; Earth status {s['earth_status']}"
                 + (f", Mars status {s['mars_status']}" if s.get("mars_status") else ""),
                 f"  deploy trigger {s.get('trigger', '?')}, nominal atmosphere "
                 f"{s.get('atmosphere', '?')}"])
    if corr:
        lines += pack("  correlated inputs: ", [f"{a}-{b} rho {r:g}" for a, b, r in corr], 4)
    return lines


def _dispersion_lines(s: dict) -> list[str]:
    """One row per input (name, role, distribution, parameters), its source beneath it."""
    disp = s["dispersions"]
    wn = max([len(x["name"]) for x in disp] + [18])
    wr = max([len(x.get("role", "")) for x in disp] + [11])
    lines = ["", "Dispersions (errors; % of nominal unless K or deg; the source beneath each)"]
    for x in disp:
        par = ", ".join(f"{k}={v:g}" for k, v in x.items()
                        if k not in ("name", "distribution", "source", "role"))
        lines += fit([f"  {x['name']:<{wn}s} {x.get('role', ''):<{wr}s} "
                      f"{x['distribution']:<11s} {par}"], hang=wn + wr + 14)
        lines += fit([f"      {x['source']}"], hang=0)
    return lines


def _exceedance_lines(s: dict) -> list[str]:
    conf = 100 * s.get("conf", 0.95)
    kind = s.get("interval", "binomial-wilson")
    lines = ["", f"Probability of missing the Mars value by more than ±{s['band_pct']:g} %",
             f"  {conf:g} % intervals: {interval_label(kind, s.get('replicates'))}",
             f"  {'response':<14s} {'event':<16s} {'p':>7s} {'interval':>16s} "
             f"{'Clopper-Pearson' if kind != 'rqmc-student-t' else '':>16s}"]
    for r in s["exceedance"]:
        cp = f"[{_f(r.get('cp_lo'))}, {_f(r.get('cp_hi'))}]" if kind != "rqmc-student-t" \
            else ""
        lines.append(f"  {r['response']:<14s} {r['event']:<16s} {_f(r['p']):>7s} "
                     f"[{_f(r.get('lo', r.get('wilson_lo')))}, "
                     f"{_f(r.get('hi', r.get('wilson_hi')))}] {cp}".rstrip())
    h = s["sample_size_for_halfwidth"]
    lines.append(f"  samples needed for a ±{h['halfwidth']:g} interval on P(all within): "
                 f"{h['n_needed'] if h['n_needed'] is not None else 'n/a'}"
                 + (f" ({h['basis']})" if h.get("basis") else ""))
    q = s.get("sequential")
    if q:
        lines.append(f"  sequential ({q['rule']}, target ±{q['target_halfwidth']:g}): "
                     f"{_f(q['estimate'])} [{_f(q['lo'])}, {_f(q['hi'])}] after "
                     f"{q['stage']} stages, {q['rows']} rows; target reached: {q['reached']}")
    return fit(lines)


def _sobol_lines(k: str, e: dict) -> list[str]:
    info = e.get("pce_info", {})
    lines = [f"  {k}  (PCE degree {info.get('degree')}, hold-out error "
             f"{_f(info.get('holdout_rel_error'), '.3f')})"]
    sal = {r["input"]: r for r in e.get("saltelli", [])}
    rows = e.get("pce", []) or [{"input": i, "S1": None, "ST": None} for i in sal]
    wn = max([len(r["input"]) for r in rows] + [18])
    for r in rows:
        a = sal.get(r["input"])
        pce = f"S1 {_f(r['S1'], '6.3f')}  ST {_f(r['ST'], '6.3f')}"
        if not sal:                                   # polynomial chaos alone
            lines.append(f"    {r['input']:<{wn}s} {pce}")
            continue
        left = (f"S1 {_f(a['S1'], '6.3f')}±{_f(a['S1_conf'], '.3f')}  ST "
                f"{_f(a['ST'], '6.3f')}±{_f(a['ST_conf'], '.3f')}" if a else " " * 32)
        lines.append(f"    {r['input']:<{wn}s} {left}  |  {pce}")
    for r in e.get("saltelli_S2", []):
        lines.append(f"    S2 {r['input_1']} x {r['input_2']}: {_f(r['S2'], '6.3f')}"
                     f"±{_f(r['S2_conf'], '.3f')}")
    return lines


def _sensitivity_lines(s: dict) -> list[str]:
    mode = s.get("sensitivity_method", "sobol")
    conf = 100 * s.get("conf", 0.95)
    head = (f"Shapley effects (share of the variance, {conf:g} % half-widths; inputs "
            "correlated)" if mode == "shapley" else
            f"Sobol indices (Saltelli with {conf:g} % half-widths | polynomial chaos)"
            if s.get("method") == "saltelli" else "Sobol indices (polynomial chaos)")
    lines = ["", head]
    for k, e in s["sensitivity"].items():
        if e.get("degenerate"):
            lines.append(f"  {k}: no indices ({e['degenerate']})")
        elif "shapley" in e:
            lines.append(f"  {k}")
            w = max(18, *(len(r["input"]) for r in e["shapley"]))
            lines += [f"    {r['input']:<{w}s} Sh {_f(r['Sh'], '6.3f')}±"
                      f"{_f(r['Sh_conf'], '.3f')}" for r in e["shapley"]]
        elif e:
            lines += _sobol_lines(k, e)
    return fit(lines)


def format_summary(s: dict) -> str:
    """Printable tables of a summary, every line at most the width.

    Parameters
    ----------
    s : dict
        A run's summary (``summary.json``), with its ``decision`` when the main job made one.

    Returns
    -------
    str
        The lines, joined by newlines.
    """
    first = decision_lines(s["decision"]) + [""] if s.get("decision") else []
    lines = first + _header(s) + [""] + headline_lines(s) + _dispersion_lines(s) \
        + _exceedance_lines(s) \
        + discrepancy_lines(s) \
        + format_epistemic(s.get("epistemic"), s["band_pct"]) + epistemic_lines(s) \
        + _sensitivity_lines(s)
    if s["notes"]:
        lines += ["", "Notes"] + fit([f"  - {n}" for n in s["notes"]])
    return "\n".join(lines)

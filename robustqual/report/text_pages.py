"""Report pages of text and tables: the answer, the dispersions, the exceedance table,
the provenance.  Each takes a :class:`~robustqual.report.run_folder.RunFolder` and returns
one figure."""
from __future__ import annotations

import math
import textwrap

from ..studies.responses import RESPONSE_LABELS
from .envelope_text import (TABLE_FLOOR, draw_model_table, envelope_lines,
                            model_table_height)
from .layout import page, table
from .text.robust_text import near_optimal_text
from .text.summary_text import failed_phrase, interval_label

__all__ = ["title_page", "dispersions_page", "exceedance_page", "failures_page",
           "provenance_page"]


def _f(v, fmt=".3f") -> str:
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) \
        else format(v, fmt)


def _robust_lines(robust) -> list:
    if robust.get("status", "converged") != "converged":
        return ["", f"Robust optimization: {robust['status']} ({robust['message']})."]
    rp = {r["design"]: r for r in robust["out_of_sample"] if r["response"] == "all"}
    rd = robust["robust_design"]
    mo = robust.get("model_objective", "first_model")
    return ["", f"Robust-optimal design ({robust['formulation']}"
            f"{'' if mo == 'first_model' else ', ' + mo}): "
            f"{rd['vehicle_mass_kg']:,.1f} kg, {rd['altitude_m']:,.0f} m, "
            f"{rd['flight_path_angle_deg']:.2f} deg: P(all within) = "
            f"{_f(rp['robust']['p'])} [{_f(rp['robust']['wilson_lo'])}, "
            f"{_f(rp['robust']['wilson_hi'])}] on fresh samples, against "
            f"{_f(rp['deterministic']['p'])} at the deterministic optimum.",
            *(["As good within noise: " + near_optimal_text(robust["near_optimal"])]
              if robust.get("near_optimal") else [])]


def _answer(run, s) -> str:
    allrow = [r for r in s["exceedance"] if r["response"] == "all"][0]
    if run.empty:
        return (f"No answer: every one of the {s['n_independent']:,} samples failed "
                f"(Earth statuses {s['earth_status']}), so no probability can be given. "
                "The pages of figures are left out; see the statuses page.")
    kind = interval_label(allrow.get("interval", "binomial-wilson"), s.get("replicates"))
    many = len((s.get("epistemic") or {}).get("models", [])) > 1
    label = f"{s['model_set']}/{s['model']}" if s.get("model_set") else s["model"]
    who = f" for {label} (the design's model)" if many else ""
    return (f"Answer{who}: P(all three responses within ±{s['band_pct']:g} %) = "
            f"{_f(allrow['p'])}  ({run.conf_label} interval [{_f(allrow.get('lo'))}, "
            f"{_f(allrow.get('hi'))}], {kind}).")


def _backtest_lines(run) -> list:
    """One line per load model of the AV-4 backtest, when the run folder has one."""
    b = run.backtest
    if b is None:
        return []
    out = ["", "AV-4 backtest (this dispersion model, from AV-4's expected state):"]
    for lm, m in b["models"].items():
        f = m["Fp_max"]
        if not f["n"]:
            out.append(f"  {lm}: no sample flew (every one failed)")
            continue
        out.append(f"  {lm}: flown {f['flown']:,.0f} N at percentile "
                   f"{f['flown_percentile']:.1f} of [{f['p2_5']:,.0f}, {f['p97_5']:,.0f}] N "
                   f"({'inside' if f['inside_95'] else 'OUTSIDE'}, half-width "
                   f"{f['halfwidth_pct']:.1f} %{'' if f['informative'] else ', uninformative'})")
    return out


#: Font sizes [pt] tried for the title page's text, largest first, until the per-model
#: table fits below it at full size (else the table is squeezed below the smallest).
TITLE_SIZES = (10.5, 9.5, 8.5, 7.5)
_GAP = 0.02   # between the text and the table [fraction of the page height]


def _fitted_text(fig, lines, table_height) -> float:
    """Draw the title page's ``lines`` from the top, at the largest size that leaves
    ``table_height`` (a fraction of the page) free above the floor; returns where the
    text ends (minus a gap), as a fraction of the page height."""
    renderer = fig.canvas.get_renderer()
    for size in TITLE_SIZES:
        width = int(120 * TITLE_SIZES[0] / size)          # characters across the page
        wrapped = [w for line in lines
                   for w in (textwrap.wrap(line, width) or [""])]
        txt = fig.text(0.05, 0.88, "\n".join(wrapped), fontsize=size, va="top")
        bottom = txt.get_window_extent(renderer).transformed(fig.transFigure.inverted()).y0
        if bottom - _GAP - TABLE_FLOOR >= table_height:
            break
        if size != TITLE_SIZES[-1]:         # the smallest size stays, the table squeezes
            txt.remove()
    return bottom - _GAP


def title_page(run):
    """Page 2: the campaign in brief: the question, the design, the answer and its basis."""
    s, d = run.summary, run.summary["design"]
    mars = s["mars_nominal"]
    lines = [
        "Question: how likely is this Earth flight test to miss the Mars parachute "
        f"loads by more than ±{s['band_pct']:g} %?", "",
        *[x for line in envelope_lines(s) for x in (line, "")],
        f"Test design at line stretch: vehicle mass {d['vehicle_mass_kg']:,.1f} kg, "
        f"altitude {d['altitude_m']:,.0f} m, flight path angle "
        f"{d['flight_path_angle_deg']:.2f} deg, Mach {d['mach']:g}",
        f"Load model: {s['model']}" + (f", model set {s['model_set']}" if s.get("model_set")
                                        else "") + f".   Mars reference: {s['reference']} "
        f"(nominal peak {mars['fp_max_N'] / 1e3:,.1f} kN, t_M1.5 "
        f"{mars['t_mach15_s']:.3f} s, mean load {mars['fp_avg_N'] / 1e3:,.1f} kN, deploy "
        f"altitude {mars['deploy_altitude_m']:,.0f} m)",
        f"Deploy trigger {s.get('trigger', '?')}; targeting errors read as "
        f"{s['sigma_convention']}; {s['method']} sampling, "
        f"seed {s['seed']}, {s['n_samples']:,} samples ({s['n_independent']:,} "
        f"for the probabilities), {failed_phrase(s)}.", "", _answer(run, s),
    ]
    if run.robust:
        lines += _robust_lines(run.robust)
    lines += _backtest_lines(run)
    if run.missing:
        lines += ["", "Not in this run folder: " + "; ".join(run.missing) + ". The pages "
                  "of those stages are left out; rerun the campaign (--resume) to add them."]

    def draw(fig):
        draw_model_table(fig, s, top=_fitted_text(fig, lines, model_table_height(s)))
    return page(f"Campaign summary: {s['name']}",
                "The campaign behind the decision. Responses are percent differences Earth "
                "minus Mars over the Mars value (negative: Mars larger), as in the seed paper's "
                "Section 5.1.", draw)


def dispersions_page(run):
    """Page 2: the dispersion table, with sources and the sigma convention."""
    s = run.summary

    def draw(fig):
        ax = fig.add_axes([0.03, 0.15, 0.94, 0.72])
        rows = []
        for x in s["dispersions"]:
            par = ", ".join(f"{k} {v:.4g}" for k, v in x.items()
                            if k not in ("name", "distribution", "source", "role"))
            rows.append([x["name"], x.get("role", ""), x["distribution"],
                         "\n".join(textwrap.wrap(par, 34)),
                         "\n".join(textwrap.wrap(x["source"], 75))])
        t = table(ax, rows, ["input", "role", "distribution", "parameters (%, K or deg)",
                             "source"], [0.14, 0.07, 0.07, 0.2, 0.52], fontsize=7)
        t.scale(1, 2.6)
    return page("Dispersions", f"Uncertain inputs as errors on the test design (percent "
                f"of nominal, temperature in K, flight path angle in degrees). Deploy "
                f"trigger: {s.get('trigger', '?')}; nominal atmosphere "
                f"{s.get('atmosphere', '?')}. Targeting errors: "
                + ("the targeting model's predictive (every test with planned and achieved "
                   "deploy conditions)" if s["sigma_convention"] == "targeting_model" else
                   f"{s['sigma_convention']} (one observed AV-4 difference = one or three "
                   "standard deviations)")
                + "; the atmosphere's, the constants' and the discrepancy's spreads have "
                "their own sources.", draw)


def _exceedance_rows(s) -> list:
    binomial = s.get("interval", "binomial-wilson") != "rqmc-student-t"
    rows = []
    for r in s["exceedance"]:
        row = [RESPONSE_LABELS.get(r["response"], "all three"), r["event"], _f(r["p"], ".4f"),
               f"[{_f(r.get('lo'), '.4f')}, {_f(r.get('hi'), '.4f')}]"]
        if binomial:
            row.append(f"[{_f(r.get('cp_lo'), '.4f')}, {_f(r.get('cp_hi'), '.4f')}]")
        rows.append(row + [_KINDS.get(r.get("interval"), str(r.get("interval"))),
                           f"{r['k']}/{r['n']}"])
    return rows


_KINDS = {"rqmc-student-t": "Student t, replicates", "binomial-wilson": "Wilson",
          "binomial-clopper-pearson": "Clopper-Pearson (pooled)"}


def exceedance_page(run):
    """Page 5: the exceedance table, with the interval that fits the design."""
    s, cl = run.summary, run.conf_label
    kind = s.get("interval", "binomial-wilson")
    binomial = kind != "rqmc-student-t"

    def draw(fig):
        ax = fig.add_axes([0.05, 0.15, 0.9, 0.72])
        cols = ["response", "event", "probability", f"{cl} interval"] + (
            [f"Clopper-Pearson {cl}"] if binomial else []) + ["interval kind", "count"]
        widths = ([0.2, 0.12, 0.09, 0.14, 0.14, 0.21, 0.1] if binomial else
                  [0.2, 0.13, 0.09, 0.15, 0.23, 0.1])
        table(ax, _exceedance_rows(s), cols, widths, fontsize=9 if binomial else 10)
    h = s.get("sample_size_for_halfwidth", {})
    q = s.get("sequential")
    seq = "" if not q else (f" Sequential sampling ({q['rule']}) stopped after {q['stage']} "
                            f"stages and {q['rows']} rows at {_f(q['estimate'])} "
                            f"[{_f(q['lo'])}, {_f(q['hi'])}] (target ±"
                            f"{q['target_halfwidth']:g} reached: {q['reached']}).")
    return page("Exceedance probabilities", f"Probability of each response leaving the "
                f"±{s['band_pct']:g} % band, with {cl} intervals: "
                f"{interval_label(kind, s.get('replicates'))}. "
                f"{failed_phrase(s).capitalize()}. About {h.get('n_needed', '?')} samples "
                f"give a ±{h.get('halfwidth', '?')} interval on P(all within).{seq}", draw)


def failures_page(run):
    """The statuses of a run whose every sample failed (instead of empty figures)."""
    s = run.summary

    def draw(fig):
        ax = fig.add_axes([0.05, 0.3, 0.9, 0.55])
        rows = [["Earth", k, str(v)] for k, v in s["earth_status"].items()]
        rows += [["Mars", k, str(v)] for k, v in s.get("mars_status", {}).items()]
        table(ax, rows, ["trajectory", "status", "samples"], [0.3, 0.4, 0.3], fontsize=11)
    return page("Every sample failed", "How the trajectories of this run ended. No sample "
                "reached the stop condition with finite responses, so the report has no "
                "probability, figure or index to show: check the design and the dispersions "
                "of the campaign (a status other than stop_mach names the reason).", draw)


def provenance_page(run):
    """Page 9: campaign hash, seed, revision, executor, versions."""
    m = run.manifest

    def draw(fig):
        v = m.get("versions", {})
        stages = (run.decision or {}).get("stage_times_s") or {}
        lines = [f"campaign file: {m.get('campaign_file')}",
                 f"campaign SHA-256: {m.get('campaign_sha256')}",
                 f"seed: {m.get('seed')}", f"git revision: {m.get('git_revision')}",
                 f"executor: {m.get('executor')}, chunk size {m.get('chunk_size')}, "
                 f"{m.get('n_samples')} samples",
                 f"uncertainty run (sampling and analysis): {m.get('timing_s', 0):.1f} s",
                 f"created: {m.get('created')}"]
        if stages:
            lines += ["job stages up to the decision:"] + [
                f"  {k}: {t:.1f} s" for k, t in stages.items()] + [
                f"  in all {sum(stages.values()):.1f} s (the risk map and this report "
                "after them)"]
        lines += textwrap.wrap("versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
                               80, subsequent_indent="  ")
        fig.text(0.05, 0.85, "\n".join(lines), fontsize=9, va="top", family="monospace")
    return page("Provenance", "Everything needed to reproduce this report: rerun the "
                "campaign file (same hash) with the same seed and package versions.", draw)

"""The summary of an uncertainty run: exceedance, sensitivity, inputs, and how each was got.

* **Exceedance** on the rows that sample the inputs' distribution: binomial (Wilson and
  Clopper-Pearson) intervals on Monte Carlo rows, which are independent draws; Student-t
  intervals across the replicates on a replicated QMC design (Saltelli A/B rows, Sobol',
  LHS) or a sequential run (:mod:`robustqual.uq.rqmc`).  The table's ``interval`` column
  and the summary's ``interval`` say which.
* **Sensitivity**: Sobol' indices (Saltelli for a Saltelli design, with S2 and their
  intervals on request, and polynomial chaos) for independent inputs; Shapley effects for
  correlated ones (:mod:`robustqual.uq.shapley`); no indices, and a note, for a
  degenerate response (:func:`robustqual.uq.degenerate.degenerate_note`).
* A **sequential** run adds its stopping rule's estimate and interval.
"""
from __future__ import annotations

import math

import numpy as np

from ..studies.responses import RESPONSES
from ..uq.degenerate import degenerate_note
from ..uq.distributions import TABLE_KINDS
from ..uq.exceedance import exceedance_table, sample_size_for_halfwidth
from ..uq.sensitivity import compare_indices, pce_indices, saltelli_analyze
from ..uq.shapley import shapley_analyze
from .discrepancy_curve import discrepancy_curve
from .headline import headline
from .model_ensemble import ensemble_summary
from .scale_curve import epistemic_summary
from .spec import INDEPENDENT_ROLES, RunSpec

__all__ = ["summarize"]


def _records(frame):
    return frame.reset_index(names="input").to_dict(orient="records")


def _sobol(spec: RunSpec, space, U, y, name, notes, replicate=None) -> dict:
    """Saltelli (for a Saltelli design; Student-t half-widths across the replicates of a
    replicated one) and PCE indices of one response, compared."""
    s, entry, frame = spec.settings, {}, None
    if s.method == "saltelli":
        frame, s2, n_sal = saltelli_analyze(space, y, s.second_order, s.seed, s.conf, N=s.n,
                                            U=U, replicate=replicate)
        entry["saltelli"] = _records(frame)
        if s2 is not None:
            entry["saltelli_S2"] = s2.to_dict(orient="records")
        notes += [f"{name}: {n}" for n in n_sal]
    try:
        pce, info = pce_indices(space, U, y, s.pce_max_degree, s.seed)
    except ValueError as exc:
        notes.append(f"{name}: PCE not fitted ({exc})")
        return entry
    entry["pce"] = _records(pce)
    entry["pce_info"] = info
    notes += [f"{name}: {n}" for n in info.get("notes", [])]
    if frame is not None and frame.S1.notna().all():
        cmp = compare_indices(frame, pce, info["holdout_rel_error"])
        entry["disagree"] = [f"{i} {c.split('_')[0]}" for i in cmp.index
                             for c in ("S1_disagree", "ST_disagree") if cmp.loc[i, c]]
        if entry["disagree"]:
            notes.append(f"{name}: Saltelli and PCE disagree beyond their intervals on "
                         f"{entry['disagree']}")
    return entry


def _dispersion_entry(d, role: str) -> dict:
    """One input of the summary: its parameters (a table by its quantiles), role, source."""
    if d.kind in TABLE_KINDS:
        lo, med, hi = d.ppf(np.array([0.025, 0.5, 0.975]))
        par = {k: round(float(v), 9) + 0.0 for k, v in (("median", med), ("std", d.std),
                                                         ("p2_5", lo), ("p97_5", hi))}
        # (+ 0.0: a median rounded from -1e-12 is printed 0, not -0)
    else:
        par = dict(d.params)
    return {"name": d.name, "distribution": d.kind, **par, "role": role, "source": d.source}


def _shapley(spec: RunSpec, design, y, name, notes) -> dict:
    frame, info = shapley_analyze(design, y, spec.settings.conf)
    notes += [f"{name}: {n}".replace("increase n_outer", "increase [uncertainty] "
                                     "shapley_n_outer") for n in info["notes"]]
    return {"shapley": _records(frame), "shapley_info": info}


def _sensitivity(spec: RunSpec, space, rows, samples, shapley, notes) -> dict:
    """Indices per response, by the run's sensitivity method (a note when there are none)."""
    mode = spec.sensitivity
    if mode == "none":
        notes.append("sensitivity = 'none': no sensitivity indices")
        return {k: {} for k in RESPONSES}
    sel = rows.roles == "shapley" if mode == "shapley" else rows.roles != "shapley"
    out = {}
    for k in RESPONSES:
        y = samples[k].to_numpy()[sel]
        why = degenerate_note(y, name=k)
        if why:
            notes.append(why)
            out[k] = {"degenerate": why}
        elif mode == "shapley":
            out[k] = _shapley(spec, shapley, y, k, notes)
        else:
            out[k] = _sobol(spec, space, rows.U[sel], y, k, notes,
                            rows.replicate[sel] if spec.settings.replicated else None)
    return out


def _exceedance(spec: RunSpec, rows, samples, notes):
    """Exceedance table on the design's distribution rows, with the fitting interval;
    the rows used and their replicate ids (None: binomial intervals)."""
    s = spec.settings
    use = samples.role.isin(INDEPENDENT_ROLES).to_numpy()
    resp = {k: samples[k].to_numpy()[use] for k in RESPONSES}
    rep = rows.replicate[use]
    if s.replicated and rep.size and rep.min() >= 0:
        return exceedance_table(resp, s.band_pct, s.conf, replicate=rep,
                                failed=s.failed_samples), use, rep
    if s.method != "montecarlo":
        notes.append(f"binomial intervals on the rows of one {s.method} design over-cover (its "
                     "rows are not independent draws): set replicates >= 2 for intervals "
                     "that fit the design")
    return exceedance_table(resp, s.band_pct, s.conf, failed=s.failed_samples), use, None


def _sample_size(spec: RunSpec, all_row) -> dict:
    """Samples for a ``halfwidth`` interval on P(all within), by the interval used."""
    s, p = spec.settings, all_row["p"]
    out = {"halfwidth": s.halfwidth, "p_all_within": p, "interval": all_row["interval"],
           "n_needed": None, "n_needed_binomial": None}
    if p is None or not math.isfinite(p):
        return out
    out["n_needed_binomial"] = sample_size_for_halfwidth(min(max(p, 1e-6), 1 - 1e-6),
                                                         s.halfwidth, s.conf)
    half = (all_row["hi"] - all_row["lo"]) / 2 if all_row["interval"] == "rqmc-student-t" \
        else None
    if half is not None and math.isfinite(half) and half > 0:
        out["n_needed"] = int(math.ceil(all_row["n"] * (half / s.halfwidth) ** 2))
        out["basis"] = (f"the replicate interval ±{half:.3g} on {all_row['n']} rows, scaled "
                        "as 1/sqrt(n) (conservative for QMC, whose error falls faster)")
    else:
        out["n_needed"] = out["n_needed_binomial"]
        out["basis"] = "binomial (Wilson) sample size of independent draws"
    return out


def _sequential(state) -> dict | None:
    if state is None:
        return None
    d = state.to_dict()
    for k in ("sums", "counts"):
        d.pop(k)
    d["rows"] = state.rows_done
    return d


def _statuses(samples, use, notes):
    ok = np.all(np.isfinite(samples.loc[use, list(RESPONSES)].to_numpy()), axis=1)
    status = samples.earth_status.value_counts().to_dict()
    if use.sum() and not ok.any():
        notes.insert(0, f"every one of the {int(use.sum())} samples failed (Earth statuses "
                     f"{status}): no probability or index can be computed")
    return int(ok.sum()), status


def summarize(spec: RunSpec, test, rows, samples, shapley=None, sequential=None) -> dict:
    """Exceedance and sensitivity tables of a finished run (JSON-ready).

    Parameters
    ----------
    spec : RunSpec
    test : UncertainTest
    rows : RunDesign
        Every row of the run (design, stages, Shapley rows).
    samples : DataFrame
        The run's samples table (``samples.parquet``).
    shapley : ShapleyDesign, optional
        The Shapley rows' design (correlated inputs).
    sequential : SequentialState, optional
        The final state of a sequential run.
    """
    notes = []
    exc, use, rep = _exceedance(spec, rows, samples, notes)
    n_ok, status = _statuses(samples, use, notes)
    all_row = exc[exc.response == "all"].iloc[0].to_dict()
    sens = _sensitivity(spec, test.space, rows, samples, shapley, notes)
    st = spec.settings
    epistemic = {**epistemic_summary(spec, samples, use, rep),
                 **ensemble_summary(spec, samples, use, rep)}
    discrepancy = discrepancy_curve(spec, samples, use, rep)
    head = headline(spec, exc.to_dict(orient="records"), epistemic)
    notes += [f"ensemble member {m['model_set']}/{m['load_model']}: {m['n_failed']} of "
              f"{m['n']} samples failed; " + (
                  "they count as misses" if st.failed_samples == "miss" else
                  "its P is over the others, so the envelope compares slightly different "
                  "rows") for m in epistemic.get("models", []) if m.get("n_failed")]
    return {
        "name": spec.name, "model": spec.model, "model_set": spec.model_set,
        "reference": spec.reference,
        "sigma_convention": spec.sigma_convention, "method": st.method, "seed": st.seed,
        "design": spec.design.to_dict(), "band_pct": st.band_pct, "conf": st.conf,
        "trigger": spec.trigger, "atmosphere": spec.atmosphere,
        "dispersions": [_dispersion_entry(d, r)
                        for d, r in zip(spec.dispersions, spec.roles, strict=True)],
        "calibration": spec.calibration,
        "correlated_pairs": [list(p) for p in spec.correlated_pairs()],
        "mars_nominal": test.mars, "n_samples": int(len(samples)),
        "n_independent": int(use.sum()), "n_ok": n_ok,
        "all_failed": bool(use.sum() and n_ok == 0),
        "earth_status": {str(k): int(v) for k, v in status.items()},
        "mars_status": {str(k): int(v) for k, v in
                        samples.mars_status.value_counts().to_dict().items()},
        "n_failed": int(use.sum()) - n_ok, "failed_samples": st.failed_samples,
        "n_failed_all_rows": int((~np.all(np.isfinite(samples[list(RESPONSES)].to_numpy()),
                                          axis=1)).sum()),
        "interval": all_row["interval"],
        "replicates": st.replicates if st.replicated else None,
        "exceedance": exc.to_dict(orient="records"),
        "sample_size_for_halfwidth": _sample_size(spec, all_row),
        "sequential": _sequential(sequential),
        "sensitivity_method": spec.sensitivity, "sensitivity": sens, "notes": notes,
        "epistemic": epistemic, "discrepancy": discrepancy, "headline": head,
    }

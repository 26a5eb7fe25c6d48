"""``robustqual riskmap``: where in the design space the Earth test hits the Mars loads.

Two maps of P(all three responses within the band) and of each response's exceedance
P(|d| > band), from one set of common samples of the uncertain inputs:

* over Figure 6's flight-path-angle x altitude grid at a fixed vehicle mass
  (``riskmap_grid.parquet``, ``riskmap_grid.png``);
* over Figure 5's vehicle masses, with h0 and gamma0 re-optimized per mass by the
  deterministic optimizer (``riskmap_mass.parquet``, ``riskmap_mass.png``);

with the design under study (the deterministic optimum) and, when the folder holds
``robust_optimum.json``, the robust optimum evaluated on the same samples and marked
(``riskmap.json``).

The probabilities come from :mod:`~robustqual.jobs.design_risk`.  Common random
numbers: the samples are drawn once from ``[riskmap] seed`` and every design flies all of
them (:meth:`~robustqual.flighttest.uncertain.UncertainTest.evaluate` with
per-row designs, so whatever dispersion model the campaign defines), so that a design's
probability depends on the design alone, not on where it sits in the grid or on the
chunking, and neighbouring designs differ by their physics, not by sampling noise.

Intervals: with Monte Carlo common samples, each design's probability is a binomial
proportion of its finite samples (Wilson interval, valid for each design on its own;
the designs' estimates are correlated through the shared samples).  Latin-hypercube or
Sobol' rows are dependent, so they come as ``replicates`` independent scrambles and the
interval is Student t across them (:func:`~robustqual.uq.rqmc.replicate_intervals`).
Trajectories are evaluated in chunks of about ``chunk_size``: no batch result of the
whole map is ever held.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..campaign.sections import Campaign, RiskMapSection
from ..flighttest.run_costs import TRAJECTORY, current_rates
from ..flighttest.stage_work import riskmap_work
from ..flighttest.spec import RunSpec
from ..report.riskmap_pages import draw_risk_band, draw_risk_grid
from ..runs.budget import Estimate
from ..runs.integrity import write_json_atomic
from ..runs.inventory import check_campaign, commit_stage, ensure_manifest, verify_file
from ..studies.responses import DESIGN_VARIABLES
from .design_risk import common_samples, design_probabilities, risk_grid, risk_mass_band
from .problems import optimize_estimate

__all__ = ["LEVELS", "RISKMAP_OUTPUTS", "run_riskmap", "riskmap_estimate"]

#: What a risk map writes into its folder.
RISKMAP_OUTPUTS = ("riskmap.json", "riskmap_grid.parquet", "riskmap_mass.parquet",
                   "riskmap_grid.png", "riskmap_mass.png")
#: Bytes kept per design of the grid (its probabilities and intervals). [B]
_DESIGN_BYTES = 400

#: Probability contours drawn and summarized. [-]
LEVELS = (0.5, 0.8, 0.9, 0.95)


def _in_inventory(out: Path, c: Campaign, name: str) -> bool:
    """Whether the folder's inventory lists ``name`` for this campaign (checked)."""
    m = check_campaign(out, c.sha256, "riskmap", c.file or c.name)
    if m is None or name not in m.get("inventory", {}):
        return False
    verify_file(out, m, name)
    return True


def _marks(c: Campaign, out: Path) -> dict:
    """Designs to mark: the design under study and, if ``out`` holds one, the robust optimum."""
    label = "design ([design] table)" if c.has("design") else "deterministic optimum"
    marks = {"deterministic": (label, c.design.variables)}
    f = out / "robust_optimum.json"
    if _in_inventory(out, c, "robust_optimum.json"):
        try:
            rd = json.loads(f.read_text())["robust_design"]
            d = np.array([float(rd[v]) for v in DESIGN_VARIABLES])
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"{f}: not a robust optimum to mark ({exc!r}); expected "
                             f"'robust_design' with {list(DESIGN_VARIABLES)}") from None
        if not np.all(np.isfinite(d)):
            given = dict(zip(DESIGN_VARIABLES, d.tolist(), strict=True))
            raise ValueError(f"{f}: robust_design = {given} is not finite: nothing to mark "
                             "(rerun robustqual robust)")
        marks["robust"] = ("robust optimum", d)
    return marks


def _some_design_flies(grid: pd.DataFrame, c: Campaign):
    """Refuse a grid on which no design has a probability (every trajectory failed)."""
    rm = c.riskmap
    if (grid.n_failed < rm.n_samples).any():
        return
    raise ValueError(f"{c.file} [riskmap]: every trajectory of all {len(grid)} designs "
                     f"failed (flight_path_angle_deg = {list(rm.flight_path_angle_deg)}, "
                     f"altitude_m = {list(rm.altitude_m)} at {grid.vehicle_mass_kg.iloc[0]:g}"
                     " kg): no probability to map; expected a grid where the test flies")


def _region(grid: pd.DataFrame, level: float) -> dict:
    """Where P(all within) >= level on the grid: count, share and bounding ranges."""
    sel = grid[grid.p_all_within >= level]
    if sel.empty:
        return {"n_designs": 0, "share": 0.0}
    return {"n_designs": int(len(sel)), "share": len(sel) / len(grid),
            "flight_path_angle_deg": [float(sel.flight_path_angle_deg.min()),
                                      float(sel.flight_path_angle_deg.max())],
            "altitude_m": [float(sel.altitude_m.min()), float(sel.altitude_m.max())]}


def _mass_range(mass: pd.DataFrame, level: float, column: str = "p_all_within"):
    """Masses where ``column`` >= level, interpolated linearly between the masses (or None)."""
    m = mass.vehicle_mass_kg.to_numpy()
    fine = np.linspace(m[0], m[-1], 2001)
    ok = np.interp(fine, m, np.nan_to_num(mass[column].to_numpy())) >= level
    return [float(fine[ok].min()), float(fine[ok].max())] if ok.any() else None


def _grid_summary(grid, mass_kg, rm, t_grid, cpu_grid) -> dict:
    best = grid.loc[grid.p_all_within.idxmax()]
    n_traj = len(grid) * rm.n_samples
    return {"vehicle_mass_kg": mass_kg, "n_fpa": rm.n_fpa, "n_altitude": rm.n_altitude,
            "n_designs": len(grid), "n_trajectories": n_traj,
            "n_failed_trajectories": int(grid.n_failed.sum()), "time_s": t_grid,
            "cpu_s": cpu_grid, "trajectories_per_s": n_traj / t_grid,
            "p_all_within_max": float(best.p_all_within),
            "at_max": {v: float(best[v]) for v in DESIGN_VARIABLES},
            "regions": {f"{lv:g}": _region(grid, lv) for lv in LEVELS}}


def _mass_summary(mass) -> dict:
    return {"masses_kg": mass.vehicle_mass_kg.tolist(),
            "p_all_within": mass.p_all_within.tolist(),
            "ranges": {f"{lv:g}": _mass_range(mass, lv) for lv in LEVELS},
            "ranges_lower_bound": {f"{lv:g}": _mass_range(mass, lv, "p_all_within_lo")
                                   for lv in LEVELS}}


def _interval_note(rm: RiskMapSection) -> str:
    if rm.sampling == "montecarlo":
        return (f"binomial Wilson interval of each design's {rm.n_samples} Monte Carlo "
                "common samples (each valid for its design; neighbouring designs share the "
                "samples, so their estimates are correlated)")
    return (f"Student t across {rm.replicates} independent {rm.sampling} scrambles of "
            f"{rm.n_samples // rm.replicates} samples (Clopper-Pearson on the pooled rows, "
            "conservative, where every scramble agrees)")


def _figure_writer(name, draw, data, title, s):
    def write(path):
        fig = plt.figure(figsize=(11, 8))
        fig.suptitle(title, fontsize=11)
        draw(fig, data, s)
        fig.savefig(path, dpi=110, format="png")
        plt.close(fig)
    return write


def _figures(grid, mass, s) -> dict:
    """The writers of the two PNG figures, by file name."""
    what = (f"{s['name']}: {s['model']}, dispersions as {s['sigma_convention']}, "
            f"{s['common_samples']['n']} common samples per design")
    return {name: _figure_writer(name, draw, data, title, s) for name, draw, data, title in (
        ("riskmap_grid.png", draw_risk_grid, grid,
         f"Risk map at {s['grid']['vehicle_mass_kg']:,.1f} kg -- {what}"),
        ("riskmap_mass.png", draw_risk_band, mass,
         f"P(all within) against mass, h0 and gamma0 optimized -- {what}"))}


def riskmap_estimate(c: Campaign) -> Estimate:
    """Memory and time of ``[riskmap]`` before any work (:mod:`~robustqual.runs.budget`):
    every grid design, mass and marked optimum flies all the common samples, and each mass
    is one deterministic optimization."""
    rm = c.riskmap
    designs = rm.n_fpa * rm.n_altitude
    opt = optimize_estimate(c, 1, n_runs=rm.n_masses)
    flown = (designs + rm.n_masses + 2) * rm.n_samples + opt.evaluations
    return Estimate("risk map", f"[riskmap] n_fpa = {rm.n_fpa}, n_altitude = "
                    f"{rm.n_altitude}, n_samples = {rm.n_samples}, n_masses = {rm.n_masses}",
                    flown, max(min(rm.chunk_size, designs * rm.n_samples), opt.batch),
                    TRAJECTORY, designs + rm.n_masses, _DESIGN_BYTES,
                    work=riskmap_work(designs, rm.n_samples, rm.n_masses, opt.work),
                    rates=current_rates())


def run_riskmap(c: Campaign, spec: RunSpec, out, *, progress: bool = False,
                say=None) -> dict:
    """The risk maps of a campaign's ``[riskmap]`` table under the run's dispersions.

    Parameters
    ----------
    c : Campaign
        With the design under study (the deterministic optimum or the file's [design]).
    spec : RunSpec
        The uncertainty run (dispersions, load model, Mars reference, rtol, band, conf).
    out : Path
        Folder of the Parquet tables, figures and ``riskmap.json``; its
        ``robust_optimum.json``, if any, is marked.
    progress : bool
        Progress bar over the grid's designs.
    say : callable, optional
        ``say(text)`` for the stage lines.

    Returns
    -------
    dict
        The summary written to ``riskmap.json``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    say = say or (lambda text: None)
    t0, c0 = time.perf_counter(), time.process_time()
    rm, st = c.riskmap, spec.settings
    marks = _marks(c, out)                        # a bad robust_optimum.json stops here
    test = spec.test()
    X, rep = common_samples(test.space, rm)
    mass_kg = rm.vehicle_mass_kg or c.design.vehicle_mass_kg
    grid = risk_grid(test, rm, mass_kg, X, rep, st.band_pct, st.conf, progress,
                     st.failed_samples)
    _some_design_flies(grid, c)
    t_grid, cpu_grid = time.perf_counter() - t0, time.process_time() - c0
    say(f"  grid: {len(grid) * len(X):,} trajectories in {t_grid:.1f} s; mass band "
        f"({rm.n_masses} optimizations) ...")
    mass = risk_mass_band(c, test, X, rep, st.band_pct, st.conf, st.failed_samples)
    mp = design_probabilities(test, np.array([d for _, d in marks.values()]), X, st.band_pct,
                              st.conf, rm.chunk_size, rep, failed=st.failed_samples)
    s = {"name": c.name, "model": spec.model, "reference": spec.reference,
         "sigma_convention": spec.sigma_convention, "band_pct": st.band_pct, "conf": st.conf,
         "dispersions": [{"name": d.name, "distribution": d.describe()}
                         for d in spec.dispersions],
         "common_samples": {"n": rm.n_samples, "sampling": rm.sampling, "seed": rm.seed,
                            "replicates": None if rep is None else rm.replicates,
                            "interval": _interval_note(rm)},
         "levels": list(LEVELS), "grid": _grid_summary(grid, mass_kg, rm, t_grid, cpu_grid),
         "mass": _mass_summary(mass),
         "marked": {k: {"label": lab, **mp.iloc[i].to_dict(),
                        "on_grid_slice": bool(abs(d[0] - mass_kg) <= 0.5)}
                    for i, (k, (lab, d)) in enumerate(marks.items())},
         "settings": {k: getattr(rm, k) for k in rm.__dataclass_fields__}}
    s["time_s"] = time.perf_counter() - t0
    files = {"riskmap.json": lambda p: write_json_atomic(p, s),   # strict JSON: NaN as null
             "riskmap_grid.parquet": lambda p: grid.to_parquet(p, index=False),
             "riskmap_mass.parquet": lambda p: mass.to_parquet(p, index=False),
             **_figures(grid, mass, s)}
    ensure_manifest(out, c.sha256, c.file)
    commit_stage(out, "riskmap", c.sha256, files)
    return s

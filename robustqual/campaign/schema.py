"""The campaign schema: every table and key of a campaign file, its type, default and check.

Tables and keys (SI units, angles in degrees)::

    [campaign]      name, model_set
    [mars]          flight_path_angle_deg, load_model (default: same as each Earth model),
                    reference
    [design]        vehicle_mass_kg, altitude_m, flight_path_angle_deg, mach
    [robust]        formulation, n_samples, sampling, smoothing_pct, k, p_max_dt_mach15,
                    n_check, n_global, n_starts, seed, model_objective, ftol
    [uncertainty]   method, n, seed, second_order, sigma_convention, dispersions, inputs,
                    load_model, band_pct, conf, chunk_size, pce_max_degree, halfwidth, rtol,
                    sensitivity, replicates, shapley_n_outer, shapley_n_inner,
                    target_halfwidth, target_response, sequential_rule, max_samples
    [earth]         load_models, deploy_mach
    [earth.bounds]  vehicle_mass_kg, altitude_m, flight_path_angle_deg = [lo, hi]
    [optimize]      t_mach15_tolerance_pct, n_global, n_starts, seed, maxiter
    [sweep]         vehicle_mass_kg = [lo, hi], n, t_constraint, band_pct     (Figure 5)
    [grid]          vehicle_mass_kg, flight_path_angle_deg = [lo, hi], altitude_m = [lo, hi],
                    n_fpa, n_altitude, altitude_error_m                      (Figure 6)
    [riskmap]       vehicle_mass_kg, flight_path_angle_deg = [lo, hi], altitude_m = [lo, hi],
                    n_fpa, n_altitude, masses_kg = [lo, hi], n_masses, n_samples, sampling,
                    replicates, seed, chunk_size          (Figures 5-6 as probabilities)
    [dispersions.<input>]  distribution, source and the distribution's parameters
    [correlations]  pairs = [[input, input, r], ...]
    [trigger]       kind                                  (the deploy trigger)
    [atmosphere]    nominal, variability, month, density_sigma_pct, temperature_sigma_K,
                    density_temperature_correlation, include_bias, source   (test day)
    [calibration]   peak_load_sigma_pct, fill_time_sigma_s, deploy_q_sigma_pct,
                    deploy_mach_sigma_pct (each with a *_source), n_nuisance, n_grid,
                    n_nodes, seed, cx_range, k0_range, alpha_range   (AV-4 posterior)
    [backtest]      n, seed                               (robustqual backtest)
    [epistemic]     scale_factors, scale_prior            (the dispersion scale)
                    load_models, model_sets, weights      (the model ensemble)

Every number is bounded before any work: finite, within its physical range (positive
masses, altitudes inside the atmosphere models, angles within (-90, 90) deg, a supersonic
line stretch within the drag tables, 1e-12 <= rtol < 1e-2), every ``[lower, upper]``
increasing and finite, every count within a limit (the memory and time a job needs are
estimated before it starts, :mod:`robustqual.runs.budget`), and the campaign name is
one path component (the output folder ``out/<name>``).

The defaults written here are the only ones: each table becomes the frozen dataclass of
:data:`robustqual.campaign.sections.SECTION_TYPES` with the same field names (a new key is
an :class:`~robustqual.config.Option` here and a field there).
"""
from __future__ import annotations

import math
import re
from dataclasses import fields

from ..config import ConfigError, Option
from ..flighttest.day_atmosphere import GAS_LAW, NOMINALS, VARIABILITY_SOURCES
from ..flighttest.dispersions import AV4_INPUTS, CONVENTIONS, TARGETING_MODEL
from ..flighttest.inputs import get_input
from ..flighttest.run_settings import (FAILED_SAMPLES, SENSITIVITY_MODES, TARGET_RESPONSES,
                                       RunSettings, settings_problems)
from ..flighttest.trigger import TRIGGERS
from ..flighttest.uncertain import REFERENCE_MODES
from ..models.rra import RRA_PERIODS
from ..models.load_models import DEFAULT_LOAD_MODEL, PAPER_LOAD_MODELS, load_model_names
from ..studies.earth_problem import DEFAULT_BOUNDS
from ..studies.responses import DESIGN_VARIABLES
from ..studies.scenarios import DEFAULT_MODEL_SET, MODEL_SETS
from ..flighttest.model_ensemble import MODEL_OBJECTIVES
from ..uq.dispersion_scale import SCALE_PRIORS
from ..uq.robust import FORMULATIONS
from ..uq.sequential import RULES

__all__ = ["SCHEMA", "TABLES", "RANGE_TABLES", "NAME_PATTERN", "check_run_settings",
           "dispersion_problem", "LIMITS"]

#: Physical ranges of the design quantities: (lower, upper, unit); every lower is open.
LIMITS = {"vehicle_mass_kg": (0.0, 1e5, "kg"), "altitude_m": (0.0, 80_000.0, "m"),
          "flight_path_angle_deg": (-90.0, 90.0, "deg"), "mach": (1.0, 4.0, "")}
#: A campaign name: one path component (letters, digits, ``.``, ``_``, ``-``, inner spaces).
NAME_PATTERN = re.compile(r"[A-Za-z0-9_-](?:[A-Za-z0-9 ._-]{0,98}[A-Za-z0-9_-])?")


def _num(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _pair(v):
    return isinstance(v, list) and len(v) == 2 and all(_num(x) for x in v)


_CLOSED_ABOVE = ("vehicle_mass_kg", "mach")


def _within(name):
    lo, hi, _ = LIMITS[name]
    if name in _CLOSED_ABOVE:
        return lambda v: lo < v <= hi
    return lambda v: lo < v < hi


def _expect(name) -> str:
    lo, hi, unit = LIMITS[name]
    close = "]" if name in _CLOSED_ABOVE else ")"
    return f"in ({lo:g}, {hi:g}{close} {unit}".rstrip()


def _range_of(name):
    inside = _within(name)
    return dict(check=lambda v: _pair(v) and inside(v[0]) and inside(v[1]),
                expect=f"a list [lower, upper] of two finite numbers {_expect(name)}")


def _between(lo, hi):
    return dict(check=lambda v: lo <= v <= hi, expect=f"in [{lo}, {hi}]")


def _range_within(lo, hi, unit):
    """A ``[lower, upper]`` option check whose ends lie in the open interval (lo, hi)."""
    return dict(check=lambda v: _pair(v) and lo < v[0] and v[1] < hi,
                expect=f"a list [lower, upper] of two numbers within ({lo:g}, {hi:g}) {unit}")

def _names_ok(v, allowed) -> bool:
    """Distinct strings, each in ``allowed``."""
    if not all(isinstance(x, str) for x in v) or len(set(v)) != len(v):
        return False
    return all(x in allowed for x in v)


_POSITIVE_RANGE = dict(check=lambda v: _pair(v) and 0 < v[0] < v[1] <= 100,
                       expect="a list [lower, upper] of two numbers, 0 < lower < upper <= 100",
                       help="uniform prior range of the constant [-]")
#: A seed: numpy's SeedSequence takes any integer >= 0; 63 bits keep it an int64.
_SEED = dict(check=lambda v: 0 <= v < 2**63, expect="in [0, 2**63)")
#: Largest dispersion scale k (sigma = k x the AV-4 difference) and most points of a curve.
SCALE_MAX, SCALE_POINTS = 10.0, 32


#: What may calibrate the constants of a campaign.
EVIDENCE = ("flights", "av4")
#: Default correlation of the test's and the Mars flight's discrepancies, and the curve.
EARTH_MARS_CORRELATION = 0.5
CORRELATION_CURVE = (0.0, 0.25, 0.5, 0.75, 0.9, 1.0)


def _curve_ok(v) -> bool:
    return (len(v) <= 21 and all(_num(x) and 0 <= x <= 1 for x in v)
            and len(set(v)) == len(v))


def _scale_factors_ok(v) -> bool:
    return (len(v) <= SCALE_POINTS and all(_num(k) and 0 < k <= SCALE_MAX for k in v)
            and len(set(v)) == len(v))

SCHEMA = {
    "campaign": [
        Option("name", str, "campaign", check=lambda v: NAME_PATTERN.fullmatch(v) is not None
               and v not in (".", ".."),
               expect="one path component: letters, digits, '.', '_', '-' (inner spaces), "
                      "at most 100 characters, no '/' and no leading '.'",
               help="name of the campaign (its output folder out/<name>); without it, "
                    "the file's name less .toml"),
        Option("model_set", str, DEFAULT_MODEL_SET, choices=tuple(MODEL_SETS),
               help="named set of drag tables"),
    ],
    "mars": [
        Option("flight_path_angle_deg", float, -30.0, lambda v: -90 < v <= 0,
               "in (-90, 0] deg", help="gamma_Mars [deg]"),
        Option("load_model", str, "", check=lambda v: v in ("",) + load_model_names(),
               expect=lambda: f"one of {list(load_model_names())} (or empty: the Earth model)",
               help="load model of the Mars reference"),
        Option("reference", str, "fixed", choices=REFERENCE_MODES,
               help="uncertainty runs: fixed or paired Mars reference"),
    ],
    "design": [
        Option("vehicle_mass_kg", float, 2641.4, _within("vehicle_mass_kg"),
               _expect("vehicle_mass_kg"), help="test vehicle mass [kg]"),
        Option("altitude_m", float, 39_096.0, _within("altitude_m"), _expect("altitude_m"),
               help="line-stretch altitude [m]"),
        Option("flight_path_angle_deg", float, -25.43, _within("flight_path_angle_deg"),
               _expect("flight_path_angle_deg"), help="line-stretch flight path angle [deg]"),
        Option("mach", float, 3.0, _within("mach"),
               _expect("mach") + " (supersonic, within the drag tables)",
               help="line-stretch Mach [-]"),
    ],
    "robust": [
        Option("formulation", str, "max_p_all", choices=FORMULATIONS,
               help="robust formulation"),
        Option("n_samples", int, 2000, **_between(2, 10**6),
               help="common random samples of the uncertain inputs"),
        Option("sampling", str, "sobol", choices=("montecarlo", "lhs", "sobol"),
               help="how the common samples are drawn"),
        Option("smoothing_pct", float, 0.5, lambda v: 0 < v <= 100, "in (0, 100]",
               help="width of the smoothed indicator [%]"),
        Option("k", float, 1.0, **_between(0, 100), help="mean + k std (mean_std)"),
        Option("p_max_dt_mach15", float, 0.1, lambda v: 0 < v < 1, "in (0, 1)",
               help="chance constraint on P(|dt_M1.5| > band) (min_p_peak)"),
        Option("n_check", int, 4000, **_between(10, 10**7),
               help="fresh samples of the out-of-sample check"),
        Option("n_global", int, 64, **_between(2, 2**16), help="global-stage designs"),
        Option("n_starts", int, 2, **_between(1, 64), help="local runs"),
        Option("seed", int, 7, **_SEED,
               help="seed of the common samples and the global stage"),
        Option("model_objective", str, "headline", choices=MODEL_OBJECTIVES,
               help="which model(s) of [epistemic] the robust objective judges: headline "
                    "(the mixture the headline P uses, or the run's own model without an "
                    "ensemble), first_model, worst_model or mixture"),
        Option("ftol", float, 1e-6, lambda v: 1e-14 <= v <= 1e-2, "in [1e-14, 1e-2]",
               help="SLSQP's stopping tolerance on the smoothed objective"),
    ],
    "uncertainty": [
        Option("method", str, "saltelli", choices=("saltelli", "montecarlo", "lhs", "sobol"),
               help="sampling method; not given: saltelli for independent inputs, sobol "
                    "(replicated, with Shapley effects) when inputs are correlated"),
        Option("n", int, 1024, **_between(2, 2**40),
               help="samples (Saltelli: base size N, a power of two)"),
        Option("seed", int, 1, **_SEED, help="seed of every draw"),
        Option("second_order", bool, False, help="Saltelli second-order indices"),
        Option("sigma_convention", str, TARGETING_MODEL, choices=CONVENTIONS,
               help="the targeting errors: the targeting model's predictive (every test "
                    "with planned and achieved deploy conditions), or AV-4's one "
                    "expected-versus-flown difference read as 1 or 3 standard deviations "
                    "(sensitivities)"),
        Option("dispersions", str, "av4", choices=("av4", "none"),
               help="the AV-4 builder (targeting errors of the trigger, the day's "
                    "atmosphere, the constants' posterior), or only the tables"),
        Option("inputs", list, [],
               check=lambda v: all(x in AV4_INPUTS for x in v),
               expect=f"a list of {', '.join(AV4_INPUTS)} (empty: all of the trigger's)",
               help="which AV-4 dispersions to use (empty: all of the trigger's)"),
        Option("load_model", str, DEFAULT_LOAD_MODEL, choices=load_model_names,
               help="load model of the uncertainty run"),
        Option("band_pct", float, 10.0, lambda v: 0 < v <= 1000, "in (0, 1000]",
               help="good band [%]"),
        Option("conf", float, 0.95, lambda v: 0.5 <= v <= 0.9999, "in [0.5, 0.9999]",
               help="confidence level"),
        Option("chunk_size", int, 2048, **_between(1, 2**24),
               help="samples per batched evaluation"),
        Option("pce_max_degree", int, 5, lambda v: 1 <= v <= 10, "in [1, 10]",
               help="largest polynomial-chaos degree tried"),
        Option("halfwidth", float, 0.02, lambda v: 1e-4 <= v < 0.5, "in [1e-4, 0.5)",
               help="interval half-width for the sample-size estimate"),
        Option("rtol", float, 1e-7, lambda v: 1e-12 <= v < 1e-2,
               "in [1e-12, 1e-2) (below 1e-12 double precision cannot deliver it)",
               help="integrator tolerance"),
        # the sensitivity answer for dependent inputs, replicated QMC designs,
        # sequential sampling to a target half-width (the campaign side; see RunSettings)
        Option("sensitivity", str, "auto", choices=SENSITIVITY_MODES,
               help="auto: Sobol' indices (Saltelli, PCE) for independent inputs, Shapley "
                    "effects for correlated ones"),
        Option("replicates", int, 8, **_between(1, 1024),
               help="independent replicates of a QMC design (their spread gives the "
                    "intervals; 1: one design, binomial intervals)"),
        Option("shapley_n_outer", int, 500, **_between(10, 10**6),
               help="outer samples of the Shapley effects"),
        Option("shapley_n_inner", int, 3, **_between(2, 100),
               help="conditional draws per set of the Shapley effects"),
        Option("target_halfwidth", float, 0.0, lambda v: v == 0 or 1e-4 <= v < 0.5,
               "0 (off) or in [1e-4, 0.5)",
               help="sample until the interval on the target is this narrow (0: off)"),
        Option("target_response", str, "all", choices=TARGET_RESPONSES,
               help="all: P(all within the band); a response: P(|response| > band)"),
        Option("sequential_rule", str, "stein", choices=RULES,
               help="stopping rule of sequential sampling"),
        Option("max_samples", int, 1 << 20, **_between(2, 2**40),
               help="most rows a sequential run may draw"),
        Option("failed_samples", str, "miss", choices=FAILED_SAMPLES,
               help="miss: a sample that fails physically (non-finite, deploy below the "
                    "stop Mach, ground contact) counts as a miss of every response; "
                    "exclude: left out of every probability, the counts printed"),
    ],
    "earth": [
        Option("load_models", list, list(PAPER_LOAD_MODELS),
               check=lambda v: len(v) > 0 and _names_ok(v, load_model_names()),
               expect=lambda: f"a non-empty list of distinct names from "
                              f"{list(load_model_names())}", help="Earth load models"),
        Option("deploy_mach", float, 3.0, _within("mach"), _expect("mach"),
               help="Mach number at line stretch [-]"),
    ],
    "earth.bounds": [
        Option(name, list, list(DEFAULT_BOUNDS[name]), **_range_of(name))
        for name in DESIGN_VARIABLES
    ],
    "optimize": [
        Option("t_mach15_tolerance_pct", float, 10.0, lambda v: 0 < v <= 100, "in (0, 100]",
               help="tolerance of the t_M1.5 constraint [%]"),
        Option("n_global", int, 256, **_between(2, 2**20),
               help="points of the global stage"),
        Option("n_starts", int, 4, **_between(1, 64), help="local SLSQP runs"),
        Option("seed", int, 1, **_SEED, help="seed of the global stage"),
        Option("maxiter", int, 100, **_between(1, 10**4), help="SLSQP iterations"),
    ],
    "sweep": [
        Option("vehicle_mass_kg", list, [2000.0, 3400.0], **_range_of("vehicle_mass_kg")),
        Option("n", int, 8, **_between(2, 1000), help="masses in the sweep"),
        Option("t_constraint", bool, False, help="keep the t_M1.5 constraint in the sweep"),
        Option("band_pct", float, 10.0, lambda v: 0 < v <= 1000, "in (0, 1000]",
               help="good band [%]"),
    ],
    "grid": [
        Option("vehicle_mass_kg", float, 2900.0, _within("vehicle_mass_kg"),
               _expect("vehicle_mass_kg"), help="vehicle mass [kg]"),
        Option("flight_path_angle_deg", list, [-60.0, 20.0],
               **_range_of("flight_path_angle_deg")),
        Option("altitude_m", list, [34_000.0, 44_000.0], **_range_of("altitude_m")),
        Option("n_fpa", int, 50, **_between(3, 10**4), help="grid points in angle"),
        Option("n_altitude", int, 50, **_between(3, 10**4), help="grid points in altitude"),
        Option("altitude_error_m", float, 1000.0, lambda v: 0 < v < 80_000,
               "in (0, 80000) m", help="altitude error for the peak-load sensitivity [m]"),
    ],
    "riskmap": [
        Option("vehicle_mass_kg", float, 0.0, lambda v: 0 <= v <= 1e5,
               "in [0, 100000] kg (0: the design's)",
               help="vehicle mass of the grid [kg]; 0: the design under study's"),
        Option("flight_path_angle_deg", list, [-60.0, 20.0], **_range_within(-90, 90, "deg")),
        Option("altitude_m", list, [34_000.0, 44_000.0], **_range_within(0, 80_000, "m")),
        Option("n_fpa", int, 50, **_between(2, 10**4), help="grid points in angle"),
        Option("n_altitude", int, 50, **_between(2, 10**4), help="grid points in altitude"),
        Option("masses_kg", list, [2000.0, 3400.0], **_range_of("vehicle_mass_kg")),
        Option("n_masses", int, 8, **_between(2, 1000),
               help="masses of the band, h0 and gamma0 optimized at each"),
        Option("n_samples", int, 1000, **_between(2, 10**7),
               help="common samples of the uncertain inputs, the same for every design"),
        Option("sampling", str, "montecarlo", choices=("montecarlo", "lhs", "sobol"),
               help="how the common samples are drawn"),
        Option("replicates", int, 8, **_between(2, 10**4),
               help="lhs and sobol: independent scrambles, for Student-t intervals"),
        Option("seed", int, 11, **_SEED, help="seed of the common samples"),
        Option("chunk_size", int, 50_000, **_between(1, 10**7),
               help="trajectories per batched call (results do not depend on it)"),
    ],
    # --- the deploy trigger, the test-day atmosphere, the constants' calibration ----------
    "trigger": [
        Option("kind", str, "mach_q", choices=TRIGGERS,
               help="deploy when the measured Mach number and q reach their targets "
                    "(Viking BLDT, AIAA 73-456), or at a target altitude and speed"),
    ],
    "atmosphere": [
        Option("nominal", str, "us1976", check=lambda v: v in NOMINALS or v.endswith(".csv"),
               expect="'us1976', 'wsmr_rra_1983' or the path of a CSV profile",
               help="nominal Earth atmosphere the design is set on"),
        Option("variability", str, "wsmr_rra_1983", choices=VARIABILITY_SOURCES,
               help="the day's deviations: WSMR RRA 1983 statistics, or explicit"),
        Option("month", str, "annual", choices=RRA_PERIODS,
               help="RRA table: annual or a month (also the RRA nominal's)"),
        Option("density_sigma_pct", float, 0.0, lambda v: 0 <= v <= 50, "in [0, 50] %",
               help="explicit 1-sigma density deviation [%]"),
        Option("temperature_sigma_K", float, 0.0, lambda v: 0 <= v <= 50, "in [0, 50] K",
               help="explicit 1-sigma temperature deviation [K]"),
        Option("density_temperature_correlation", (float, str), GAS_LAW,
               check=lambda v: v == GAS_LAW or (not isinstance(v, str) and -1 < v < 1),
               expect=f"{GAS_LAW!r} or a number in (-1, 1)",
               help="correlation of the density and temperature deviations"),
        Option("include_bias", bool, True,
               help="US76 nominal: the RRA mean's offset from US76 is the day's mean"),
        Option("source", str, "", help="source of explicit sigmas"),
    ],
    "calibration": [
        Option("peak_load_sigma_pct", float, 2.0, lambda v: 0.01 <= v <= 100,
               "in [0.01, 100] %",
               help="1-sigma error of AV-4's measured peak load [%]"),
        Option("peak_load_source", str, "ASSUMPTION: no BLDT load-measurement accuracy "
               "was found (docs/modeling_notes.md, note R3); 2 % is a typical tensiometer class"),
        Option("fill_time_sigma_s", float, 0.02, lambda v: 1e-4 <= v <= 10,
               "in [1e-4, 10] s",
               help="1-sigma error of AV-4's measured fill time [s]"),
        Option("fill_time_source", str, "ASSUMPTION: no BLDT film frame rate was found; a "
               "few frames of a 64-400 frame/s camera (docs/modeling_notes.md, note R3)"),
        Option("deploy_q_sigma_pct", float, 2.0, lambda v: 0 <= v <= 100, "in [0, 100] %",
               help="1-sigma error of AV-4's reconstructed q at mortar fire [%]"),
        Option("deploy_q_source", str, "ASSUMPTION: no BLDT reconstruction accuracy was "
               "found; rocketsonde density error about 2 % up to 55 km (DTIC AD0432023, "
               "abstract)"),
        Option("deploy_mach_sigma_pct", float, 0.8, lambda v: 0 <= v <= 100,
               "in [0, 100] %",
               help="1-sigma error of AV-4's reconstructed Mach number at mortar fire [%]"),
        Option("deploy_mach_source", str, "ASSUMPTION: no BLDT figure was found; a 4 K "
               "temperature uncertainty of the day's sounding, 0.5 x 4/265 = 0.75 %"),
        Option("n_nuisance", int, 256, lambda v: 8 <= v <= 65_536, "in [8, 65536]",
               help="draws of the true AV-4 deploy state and fill time"),
        Option("n_grid", int, 201, lambda v: 21 <= v <= 10_001, "in [21, 10001]",
               help="grid points of each constant's posterior"),
        Option("n_nodes", int, 41, lambda v: 21 <= v <= 2_001, "in [21, 2001]",
               help="values of each constant flown per draw; the grid is each draw's cubic "
                    "spline through them (>= n_grid flies every grid point)"),
        Option("seed", int, 1, **_SEED, help="seed of the nuisance draws"),
        Option("cx_range", list, [1.0, 2.0], **_POSITIVE_RANGE),
        Option("k0_range", list, [0.5, 2.5], **_POSITIVE_RANGE),
        Option("alpha_range", list, [5.0, 10.0], **_POSITIVE_RANGE),
        Option("evidence", str, "flights", choices=EVIDENCE,
               help="what calibrates the constants: every admitted flight record with the "
                    "model's flight-to-flight discrepancy (flights), or AV-4 alone with its "
                    "measurement sigmas above (av4, the paper's one-flight calibration)"),
    ],
    "discrepancy": [
        Option("enabled", bool, True,
               help="draw the load model's discrepancy of the peak load (the flights "
                    "calibration's) as an input of the run"),
        Option("earth_mars_correlation", float, EARTH_MARS_CORRELATION,
               lambda v: 0 <= v <= 1, "in [0, 1]",
               help="correlation of the test's and the Mars flight's discrepancies (1: they "
                    "cancel); 0.5 by the flights of one parachute design (docs: methods)"),
        Option("curve", list, list(CORRELATION_CURVE), check=_curve_ok,
               expect="a list of at most 21 distinct numbers in [0, 1]",
               help="correlations at which P(all within) is also given"),
    ],
    "decision": [
        Option("p_required", float, 0.9, lambda v: 0 < v < 1, "in (0, 1)",
               help="the probability the test must reach that all three responses land "
                    "within the band (GO when the lower end of the headline's interval at "
                    "the recommended design reaches it)"),
        Option("require_worst_model", bool, False,
               help="also require it of the worst model of the ensemble"),
    ],
    "backtest": [
        Option("n", int, 20_000, lambda v: 100 <= v <= 10_000_000, "in [100, 10000000]",
               help="Monte Carlo samples of the AV-4 backtest"),
        Option("seed", int, 1, **_SEED, help="seed of the backtest"),
    ],
    # --- what we do not know (the dispersion scale, the model ensemble) ------------------
    "epistemic": [
        Option("scale_factors", list, [], check=_scale_factors_ok,
               expect=f"a list of at most {SCALE_POINTS} distinct numbers in (0, "
                      f"{SCALE_MAX:g}]: multiples k of the AV-4 differences as the "
                      "targeting sigma (1/3: the 3-sigma reading, 1: the 1-sigma one)",
               help="dispersion scales of the scale curve (empty: no curve); both "
                    "readings, k = 1/3 and 1, are added"),
        Option("scale_prior", str, "log_uniform", choices=SCALE_PRIORS,
               help="prior of the predictive answer over the scales: log_uniform "
                    "(Jeffreys, on the grid's range) or none"),
        Option("load_models", list, [], check=lambda v: _names_ok(v, load_model_names()),
               expect=lambda: f"a list of distinct names from {list(load_model_names())} "
                              "(empty: only [uncertainty] load_model)",
               help="load models of the ensemble (evaluated on the same samples)"),
        Option("model_sets", list, [], check=lambda v: _names_ok(v, tuple(MODEL_SETS)),
               expect=f"a list of distinct names from {sorted(MODEL_SETS)} (empty: only "
                      "[campaign] model_set)",
               help="model sets of the ensemble"),
        Option("weights", list, [], check=lambda v: all(_num(x) and x >= 0 for x in v),
               expect="a list of non-negative numbers, one per (model_set, load_model) pair",
               help="mixture weights (empty: as weighting says)"),
        Option("weighting", str, "flights", choices=("flights", "none"),
               help="without weights: the flights' stacking weights (the weights that best "
                    "predict each flight from the others), or none (the envelope only)"),
    ],
}

#: Every table a campaign file may hold (the schema's, the dispersions, the correlations).
TABLES = ("campaign", "mars", "earth", "optimize", "sweep", "grid", "design", "uncertainty",
          "dispersions", "correlations", "robust", "riskmap", "trigger", "atmosphere",
          "calibration", "discrepancy", "decision", "backtest", "epistemic")
#: Tables whose ``[lower, upper]`` lists must be increasing.
RANGE_TABLES = ("earth.bounds", "sweep", "grid", "riskmap", "calibration")


SIGMA_LOG_MAX = 3.0


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def dispersion_problem(name: str, params: dict) -> str | None:
    """What is out of range in a dispersion's parameters (None when nothing is).

    A ``tabulated`` dispersion's lists are checked element by element here (numbers, its
    points ``x`` within the bound); their order and the CDF's rise from 0 to 1 are the
    distribution's own checks.
    """
    entry = get_input(name)
    bound, unit = entry.bound, entry.unit
    for k, v in params.items():
        values = list(v) if isinstance(v, (list, tuple)) else [v]
        if not all(_number(x) for x in values):
            return f"{k} = {v!r}: expected numbers"
        if k == "cdf":
            continue
        lim = SIGMA_LOG_MAX if k == "sigma_log" else bound
        if not all(abs(x) <= lim for x in values):
            return f"{k} = {v!r}: expected |{k}| <= {lim:g}" + ("" if k == "sigma_log"
                                                               else f" {unit}")
    return None


def check_run_settings(u: dict, pairs, where: str):
    """The ``[uncertainty]`` keys checked together (replicates against n, sequential
    sampling against the method, Saltelli against correlated inputs), before any work.

    Raises
    ------
    ConfigError
        ``<where> [uncertainty] <key> = <value>: <what is expected>``.
    """
    names = [f.name for f in fields(RunSettings)]
    settings = RunSettings(**{k: u[k] for k in names})
    correlated = [tuple(p) for p in pairs if p[2] != 0]
    problems = settings_problems(settings, correlated)
    if problems:
        key, why = problems[0]
        said = why if why.startswith(f"{key} = ") else f"{key} = {u[key]!r}: {why}"
        raise ConfigError(f"{where} [uncertainty] {said}")

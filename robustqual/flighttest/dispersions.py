"""The AV-4 builder of a campaign's dispersions, each input with its role and source.

* ``targeting`` -- the trigger's errors, sized by Table 5's expected-versus-flown
  differences at mortar fire (Mach -2.39 %, q +0.58 % for ``mach_q``; altitude +2.47 %,
  velocity -1.47 % for ``altitude``), each one observation of a zero-mean error read as
  1 sigma or as 3 sigma (``sigma_convention``);
* ``atmosphere`` -- the day's density [%] and temperature [K] deviations from the
  nominal profile (:mod:`~robustqual.flighttest.day_atmosphere`: the WSMR Range
  Reference Atmosphere's variability at the design altitude), never from the AV-4 load;
* ``constant`` -- the load model's constant (C_x or k0, one column ``load_constant``) and
  alpha from their AV-4 calibration posterior
  (:mod:`~robustqual.studies.calibration_posterior`), each in percent about its median
  and applied to the nominal constant (paper Table 2).  The posterior's location (C_x
  about 1.41 with the flown atmosphere, against 1.529 on US76) is a property of the
  atmosphere the calibration assumed; it acts on both planets alike, so only its spread
  enters.

The one AV-4 observation enters once: as the targeting errors (from Table 5) and, through
how well it was measured, as the constants' spread; the old recalibration gap (C_x 13.4 %,
k0 36.7 %, the same observation again) is gone.
"""
from __future__ import annotations

import math

from ..studies.calibration_posterior import CalibrationPosterior, load_constant_name
from ..evidence.flights_posterior import discrepancy_table, flights_calibration
from ..evidence.targeting import predictive_table, targeting_model
from ..studies.paper import paper_tables
from ..uq.distributions import Dispersion
from .day_atmosphere import DayVariability, atmosphere_dispersions
from .trigger import TARGETING_INPUTS

__all__ = ["SIGMA_CONVENTIONS", "TARGETING_MODEL", "CONVENTIONS", "sensitivity_readings",
           "model_targeting_dispersions", "AV4_INPUTS", "table5_differences",
           "targeting_dispersions",
           "constant_dispersions", "av4_dispersions", "builder_inputs",
           "discrepancy_dispersion", "DISCREPANCY_INPUT"]

#: Readings of AV-4's one expected-versus-flown difference (Table 5) as a targeting sigma.
SIGMA_CONVENTIONS = {"1-sigma": 1.0, "3-sigma": 3.0}
#: The targeting model fitted on every test with planned and achieved deploy conditions
#: (:mod:`robustqual.evidence.targeting`): its posterior predictive is the default.
TARGETING_MODEL = "targeting_model"
#: ``[uncertainty] sigma_convention``: the targeting model, or one of the AV-4 readings
#: (kept as sensitivities).
CONVENTIONS = (TARGETING_MODEL,) + tuple(SIGMA_CONVENTIONS)
#: The inputs the AV-4 builder sizes (their roles are the registry's).
AV4_INPUTS = ("mach", "dynamic_pressure", "altitude", "velocity", "atm_density",
              "atm_temperature", "load_constant", "alpha", "peak_load_discrepancy")
#: The builder's discrepancy input.
DISCREPANCY_INPUT = "peak_load_discrepancy"
#: Table 5's column of each targeting input, and its unit.
_TABLE5 = {"mach": ("mach", "Mach number", ""), "dynamic_pressure": (
    "dynamic_pressure_Pa", "q", " Pa"), "altitude": ("altitude_m", "altitude", " m"),
    "velocity": ("velocity_m_s", "velocity", " m/s")}


def table5_differences() -> dict:
    """Flown minus expected over expected at mortar fire, Table 5 (AV-4) [%]."""
    t5 = paper_tables()["table5_av4_expected_vs_flight"]
    return {k: 100.0 * (t5[col]["flight"] / t5[col]["expected"] - 1.0)
            for k, (col, _, _) in _TABLE5.items()}


def builder_inputs(trigger: str, discrepancy: bool = False) -> tuple:
    """The inputs the builder gives for a trigger: its targeting errors, the atmosphere,
    the constants (and, with ``discrepancy``, the peak load's discrepancy)."""
    return TARGETING_INPUTS[trigger] + ("atm_density", "atm_temperature", "load_constant",
                                        "alpha") + ((DISCREPANCY_INPUT,) if discrepancy else ())


def discrepancy_dispersion(model_set: str, load_model: str, rho: float | None,
                           exclude: tuple = ()) -> Dispersion:
    """The peak load's discrepancy [%] of a load model from its flights calibration:
    test against Mars flight at correlation ``rho``, or one flight's (``rho`` None)."""
    cal = flights_calibration(model_set, load_model, tuple(exclude))
    x, cdf = discrepancy_table(cal, rho)
    t = cal.tau_summary()
    what = ("one flight's" if rho is None else
            f"the test's against the Mars flight's, earth_mars_correlation {rho:g}")
    src = (f"flights calibration of {load_model} ({model_set}, {cal.structure}) on "
           f"{len(cal.calibrated_on)} records: tau {t['median']:.3f} [{t['p2_5']:.3f}, "
           f"{t['p97_5']:.3f}]; {what}")
    return Dispersion(DISCREPANCY_INPUT, "tabulated", {"x": x, "cdf": cdf}, src)


def sensitivity_readings(sigma_convention: str, curve: bool) -> tuple:
    """The conventional readings a run flies beside its scale curve as sensitivities: AV-4's
    difference as 1 and 3 sigma, under the targeting model (none otherwise)."""
    return tuple(SIGMA_CONVENTIONS) if curve and sigma_convention == TARGETING_MODEL else ()


def model_targeting_dispersions(trigger: str, exclude: tuple = ()) -> list[Dispersion]:
    """The trigger's targeting errors [%]: the targeting model's posterior predictive of a
    new test (fitted on every test with planned and achieved values, less ``exclude``)."""
    model = targeting_model(exclude=tuple(exclude))
    out = []
    for name in TARGETING_INPUTS[trigger]:
        x, cdf = predictive_table(model, name)
        s = model.summary(name)
        tests = ", ".join(s["tests"]) or "none: the prior alone"
        outside = s["mass_outside_range"]
        src = (f"targeting model on {s['n_tests']} test(s) ({tests}): sigma "
               f"{s['sigma_median_pct']:.3g} % [{s['sigma_p2_5_pct']:.3g}, "
               f"{s['sigma_p97_5_pct']:.3g}]; "
               + (f"{100 * outside:.1f} % of the untruncated posterior outside the prior's "
                  "range; " if math.isfinite(outside) else "")
               + "a new test's error")
        out.append(Dispersion(name, "tabulated", {"x": x, "cdf": cdf}, src))
    return out


def targeting_dispersions(trigger: str, sigma_convention: str,
                          exclude: tuple = ()) -> list[Dispersion]:
    """The trigger's targeting errors [%]: the targeting model's predictive
    (``targeting_model``; without the tests ``exclude``), or zero-mean normals sized by
    Table 5's one observation read as 1 or 3 sigma."""
    if sigma_convention not in CONVENTIONS:
        raise ValueError(f"sigma_convention {sigma_convention!r}: expected one of "
                         f"{list(CONVENTIONS)}")
    if sigma_convention == TARGETING_MODEL:
        return model_targeting_dispersions(trigger, exclude)
    k = SIGMA_CONVENTIONS[sigma_convention]
    t5, diff = paper_tables()["table5_av4_expected_vs_flight"], table5_differences()
    out = []
    for name in TARGETING_INPUTS[trigger]:
        col, label, unit = _TABLE5[name]
        src = (f"Table 5 {label} expected {t5[col]['expected']:g}{unit} vs flown "
               f"{t5[col]['flight']:g}{unit} ({diff[name]:+.3f} %), {sigma_convention}")
        out.append(Dispersion(name, "normal", {"mean": 0.0, "std": abs(diff[name]) / k}, src))
    return out


def constant_dispersions(posterior: CalibrationPosterior, model: str,
                         nominal: dict) -> list[Dispersion]:
    """``load_constant`` (the model's C_x or k0) and ``alpha``: tabulated posteriors in
    percent about their medians; ``nominal`` holds the constants they scale."""
    out = []
    for name, key in (("load_constant", load_constant_name(model)), ("alpha", "alpha")):
        p = posterior.posteriors[key]
        x, cdf = p.relative_pct()
        s = p.summary()
        src = (f"calibration posterior of {key} ({p.source}): median {s['median']:.4g}, "
               f"sd {100 * s['sd'] / s['median']:.2f} %, 95 % [{s['p2_5']:.4g}, "
               f"{s['p97_5']:.4g}]; about the nominal {nominal[key]:g}")
        out.append(Dispersion(name, "tabulated", {"x": x, "cdf": cdf}, src))
    return out


def av4_dispersions(trigger: str, sigma_convention: str, day: DayVariability,
                    posterior: CalibrationPosterior | None, model: str, nominal: dict,
                    names=None, discrepancy: Dispersion | None = None
                    ) -> tuple[list[Dispersion], list]:
    """The AV-4 builder's dispersions (those in ``names``, default all of the trigger's)
    and the atmosphere's correlation pairs.

    Parameters
    ----------
    trigger : {"mach_q", "altitude"}
    sigma_convention : {"1-sigma", "3-sigma"}
        How Table 5's one observation sizes the targeting errors.
    day : DayVariability
        The day's atmosphere at the design altitude.
    posterior : CalibrationPosterior or None
        The constants' posterior; needed when ``load_constant`` or ``alpha`` is asked for.
    model : str
        Load model of the run (whose constant ``load_constant`` is).
    nominal : dict
        The nominal constants (``cx``, ``k0``, ``alpha``) the posterior spread scales.
    names : sequence of str, optional
        Inputs of :func:`builder_inputs` to keep.
    discrepancy : Dispersion, optional
        The peak load's discrepancy (:func:`discrepancy_dispersion`).
    """
    allowed = builder_inputs(trigger, discrepancy is not None)
    names = allowed if names is None else tuple(names)
    wrong = [n for n in names if n not in allowed]
    if wrong:
        raise ValueError(f"{wrong[0]!r} is not an AV-4 input of trigger {trigger!r}; "
                         f"expected some of {list(allowed)}")
    disp = targeting_dispersions(trigger, sigma_convention)
    atm, pairs = atmosphere_dispersions(day)
    disp += atm
    if "load_constant" in names or "alpha" in names:
        if posterior is None:
            raise ValueError("the AV-4 constants need the calibration posterior")
        disp += constant_dispersions(posterior, model, nominal)
    if discrepancy is not None:
        disp.append(discrepancy)
    disp = [d for d in disp if d.name in names]
    kept = {d.name for d in disp}
    return disp, [p for p in pairs if p[0] in kept and p[1] in kept]

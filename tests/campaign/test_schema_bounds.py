"""The campaign schema's numeric bounds, probed at each end: the end itself, just inside
and just outside, for every number, every ``[lower, upper]`` range (both ends) and the
design Mach's supersonic lower bound; and its other checks.

The ranges and the numeric defaults below are REGRESSION VALUES: the schema's own, as
of this test, written out so that a moved bound or default fails here (the messages are
built from the same numbers, so a message's text cannot catch it).  Regenerate with::

    python -m tests.campaign.test_schema_bounds
"""
import math
import pprint
import re

import pytest

from robustqual.campaign import load_campaign
from robustqual.campaign.schema import (LIMITS, NAME_PATTERN, SCALE_MAX, SCALE_POINTS,
                                        SCHEMA, SIGMA_LOG_MAX, check_run_settings,
                                        dispersion_problem)
from robustqual.config import ConfigError, check_table, toml_value
from robustqual.flighttest.inputs import get_input

from ..campaign_text import DESIGN, campaign, two_inputs

#: (table, key) -> the range of a number, in interval notation (REGRESSION VALUES).
RANGES = {
    ("mars", "flight_path_angle_deg"): "(-90, 0]",
    ("design", "vehicle_mass_kg"): "(0, 100000]",
    ("design", "altitude_m"): "(0, 80000)",
    ("design", "flight_path_angle_deg"): "(-90, 90)",
    ("design", "mach"): "(1, 4]",
    ("robust", "n_samples"): "[2, 1000000]",
    ("robust", "smoothing_pct"): "(0, 100]",
    ("robust", "k"): "[0, 100]",
    ("robust", "p_max_dt_mach15"): "(0, 1)",
    ("robust", "n_check"): "[10, 10000000]",
    ("robust", "n_global"): "[2, 65536]",
    ("robust", "n_starts"): "[1, 64]",
    ("robust", "seed"): "[0, 2**63)",
    ("robust", "ftol"): "[1e-14, 1e-2]",
    ("uncertainty", "n"): "[2, 1099511627776]",
    ("uncertainty", "seed"): "[0, 2**63)",
    ("uncertainty", "band_pct"): "(0, 1000]",
    ("uncertainty", "conf"): "[0.5, 0.9999]",
    ("uncertainty", "chunk_size"): "[1, 16777216]",
    ("uncertainty", "pce_max_degree"): "[1, 10]",
    ("uncertainty", "halfwidth"): "[1e-4, 0.5)",
    ("uncertainty", "rtol"): "[1e-12, 1e-2)",
    ("uncertainty", "replicates"): "[1, 1024]",
    ("uncertainty", "shapley_n_outer"): "[10, 1000000]",
    ("uncertainty", "shapley_n_inner"): "[2, 100]",
    ("uncertainty", "max_samples"): "[2, 1099511627776]",
    ("earth", "deploy_mach"): "(1, 4]",
    ("optimize", "t_mach15_tolerance_pct"): "(0, 100]",
    ("optimize", "n_global"): "[2, 1048576]",
    ("optimize", "n_starts"): "[1, 64]",
    ("optimize", "seed"): "[0, 2**63)",
    ("optimize", "maxiter"): "[1, 10000]",
    ("sweep", "n"): "[2, 1000]",
    ("sweep", "band_pct"): "(0, 1000]",
    ("grid", "vehicle_mass_kg"): "(0, 100000]",
    ("grid", "n_fpa"): "[3, 10000]",
    ("grid", "n_altitude"): "[3, 10000]",
    ("grid", "altitude_error_m"): "(0, 80000)",
    ("riskmap", "vehicle_mass_kg"): "[0, 100000]",
    ("riskmap", "n_fpa"): "[2, 10000]",
    ("riskmap", "n_altitude"): "[2, 10000]",
    ("riskmap", "n_masses"): "[2, 1000]",
    ("riskmap", "n_samples"): "[2, 10000000]",
    ("riskmap", "replicates"): "[2, 10000]",
    ("riskmap", "seed"): "[0, 2**63)",
    ("riskmap", "chunk_size"): "[1, 10000000]",
    ("atmosphere", "density_sigma_pct"): "[0, 50]",
    ("atmosphere", "temperature_sigma_K"): "[0, 50]",
    ("calibration", "peak_load_sigma_pct"): "[0.01, 100]",
    ("calibration", "fill_time_sigma_s"): "[1e-4, 10]",
    ("calibration", "deploy_q_sigma_pct"): "[0, 100]",
    ("calibration", "deploy_mach_sigma_pct"): "[0, 100]",
    ("calibration", "n_nuisance"): "[8, 65536]",
    ("calibration", "n_grid"): "[21, 10001]",
    ("calibration", "n_nodes"): "[21, 2001]",
    ("calibration", "seed"): "[0, 2**63)",
    ("discrepancy", "earth_mars_correlation"): "[0, 1]",
    ("decision", "p_required"): "(0, 1)",
    ("backtest", "n"): "[100, 10000000]",
    ("backtest", "seed"): "[0, 2**63)",
}

#: (table, key) -> the range each end of a ``[lower, upper]`` list lies in (REGRESSION).
LIST_RANGES = {
    ("earth.bounds", "vehicle_mass_kg"): "(0, 100000]",
    ("earth.bounds", "altitude_m"): "(0, 80000)",
    ("earth.bounds", "flight_path_angle_deg"): "(-90, 90)",
    ("sweep", "vehicle_mass_kg"): "(0, 100000]",
    ("grid", "flight_path_angle_deg"): "(-90, 90)",
    ("grid", "altitude_m"): "(0, 80000)",
    ("riskmap", "flight_path_angle_deg"): "(-90, 90)",
    ("riskmap", "altitude_m"): "(0, 80000)",
    ("riskmap", "masses_kg"): "(0, 100000]",
    ("calibration", "cx_range"): "(0, 100]",
    ("calibration", "k0_range"): "(0, 100]",
    ("calibration", "alpha_range"): "(0, 100]",
}

#: Numeric defaults of the schema (REGRESSION VALUES; [earth.bounds] is the optimizer's).
DEFAULTS = {
    "mars": {"flight_path_angle_deg": -30.0},
    "design": {"vehicle_mass_kg": 2641.4, "altitude_m": 39096.0,
               "flight_path_angle_deg": -25.43, "mach": 3.0},
    "robust": {"n_samples": 2000, "smoothing_pct": 0.5, "k": 1.0, "p_max_dt_mach15": 0.1,
               "n_check": 4000, "n_global": 64, "n_starts": 2, "seed": 7, "ftol": 1e-06},
    "uncertainty": {"n": 1024, "seed": 1, "band_pct": 10.0, "conf": 0.95,
                    "chunk_size": 2048, "pce_max_degree": 5, "halfwidth": 0.02,
                    "rtol": 1e-07, "replicates": 8, "shapley_n_outer": 500,
                    "shapley_n_inner": 3, "target_halfwidth": 0.0, "max_samples": 1048576},
    "earth": {"deploy_mach": 3.0},
    "earth.bounds": {"vehicle_mass_kg": [1500.0, 4500.0], "altitude_m": [30000.0, 48000.0],
                     "flight_path_angle_deg": [-70.0, 30.0]},
    "optimize": {"t_mach15_tolerance_pct": 10.0, "n_global": 256, "n_starts": 4, "seed": 1,
                 "maxiter": 100},
    "sweep": {"vehicle_mass_kg": [2000.0, 3400.0], "n": 8, "band_pct": 10.0},
    "grid": {"vehicle_mass_kg": 2900.0, "flight_path_angle_deg": [-60.0, 20.0],
             "altitude_m": [34000.0, 44000.0], "n_fpa": 50, "n_altitude": 50,
             "altitude_error_m": 1000.0},
    "riskmap": {"vehicle_mass_kg": 0.0, "flight_path_angle_deg": [-60.0, 20.0],
                "altitude_m": [34000.0, 44000.0], "n_fpa": 50, "n_altitude": 50,
                "masses_kg": [2000.0, 3400.0], "n_masses": 8, "n_samples": 1000,
                "replicates": 8, "seed": 11, "chunk_size": 50000},
    "atmosphere": {"density_sigma_pct": 0.0, "temperature_sigma_K": 0.0},
    "calibration": {"peak_load_sigma_pct": 2.0, "fill_time_sigma_s": 0.02,
                    "deploy_q_sigma_pct": 2.0, "deploy_mach_sigma_pct": 0.8,
                    "n_nuisance": 256, "n_grid": 201, "n_nodes": 41, "seed": 1,
                    "cx_range": [1.0, 2.0], "k0_range": [0.5, 2.5],
                    "alpha_range": [5.0, 10.0]},
    "discrepancy": {"earth_mars_correlation": 0.5,
                    "curve": [0.0, 0.25, 0.5, 0.75, 0.9, 1.0]},
    "decision": {"p_required": 0.9},
    "backtest": {"n": 20000, "seed": 1},
}


def _interval(text):
    """``"(a, b]"`` -> (a, b, a closed, b closed)."""
    m = re.fullmatch(r"([(\[])([^,]+), ([^)\]]+)([)\]])", text)
    lo, hi = (2.0**63 if s == "2**63" else float(s) for s in (m[2], m[3]))
    return lo, hi, m[1] == "[", m[4] == "]"


def _option(table, key):
    return next(o for o in SCHEMA[table] if o.name == key)


def _accepts(table, key, value) -> bool:
    try:
        check_table({key: value}, SCHEMA[table], f"f.toml [{table}]")
    except ConfigError as exc:
        assert f"f.toml [{table}]: {key} = {toml_value(value)}: expected" in str(exc)
        return False
    return True


def _probes(lo, hi, lo_closed, hi_closed, integer):
    """``(value, accepted)`` at each end, just inside and just outside."""
    def step(x):
        return 1 if integer else (abs(x) * 1e-6 if x else 1e-9)
    cast = int if integer else float
    return [(cast(lo), lo_closed), (cast(hi), hi_closed),
            (cast(lo) - step(lo), False), (cast(hi) + step(hi), False),
            (cast(lo) + step(lo), True), (cast(hi) - step(hi), True)]


@pytest.mark.parametrize("table, key", list(RANGES), ids=[f"{t}.{k}" for t, k in RANGES])
def test_every_number_is_refused_just_outside_its_range_and_accepted_inside(table, key):
    opt = _option(table, key)
    lo, hi, lo_c, hi_c = _interval(RANGES[table, key])
    integer = opt.kind is int
    for v, ok in _probes(lo, hi, lo_c, hi_c, integer):
        assert _accepts(table, key, v) is ok, (v, ok)


def test_every_numeric_option_has_its_range_listed():
    numeric = {(t, o.name) for t, opts in SCHEMA.items() for o in opts
               if o.kind in (int, float) and o.check is not None}
    assert numeric - set(RANGES) == {("uncertainty", "target_halfwidth")}


@pytest.mark.parametrize("table, key", list(LIST_RANGES),
                         ids=[f"{t}.{k}" for t, k in LIST_RANGES])
def test_both_ends_of_a_range_option_are_checked(table, key):
    lo, hi, lo_c, hi_c = _interval(LIST_RANGES[table, key])
    mid = (max(lo, -1e3) + min(hi, 1e3)) / 2
    lower, upper = _probes(lo, hi, lo_c, hi_c, False)[0::2], _probes(lo, hi, lo_c, hi_c,
                                                                      False)[1::2]
    for v, ok in lower:                        # the lower end probed, the upper inside
        assert _accepts(table, key, [v, mid]) is ok, (v, ok)
    for v, ok in upper:                        # the upper end probed, the lower inside
        assert _accepts(table, key, [mid, v]) is ok, (v, ok)
    # the upper end above the maximum is refused naming the field, the lower end fine
    top = hi + max(abs(hi), 1.0)
    assert not _accepts(table, key, [mid, top])
    bottom = lo - max(abs(lo), 1.0)
    assert not _accepts(table, key, [bottom, mid])
    for bad in ([mid], [mid, mid, mid], [mid, math.inf], [mid, math.nan], ["1", mid],
                [True, mid]):
        assert not _accepts(table, key, bad), bad


def test_an_upper_end_above_the_maximum_is_refused_in_a_file(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(campaign("b", 'method = "montecarlo"\nn = 8', after=two_inputs())
                 + "[earth.bounds]\nvehicle_mass_kg = [1500.0, 200000.0]\n")
    with pytest.raises(ConfigError, match=re.escape(
            "[earth.bounds]: vehicle_mass_kg = [1500.0, 200000.0]: expected a list [lower, "
            "upper] of two finite numbers in (0, 100000] kg")):
        load_campaign(f)
    f.write_text(campaign("b", 'method = "montecarlo"\nn = 8', after=two_inputs())
                 + "[calibration]\ncx_range = [1.0, 100.5]\n")
    with pytest.raises(ConfigError, match=re.escape("[calibration]: cx_range = [1.0, 100.5]: "
                                                    "expected a list [lower, upper]")):
        load_campaign(f)
    f.write_text(campaign("b", 'method = "montecarlo"\nn = 8', after=two_inputs())
                 + "[riskmap]\naltitude_m = [34000.0, 80000.0]\n")
    with pytest.raises(ConfigError, match=re.escape("[riskmap]: altitude_m = [34000.0, "
                                                    "80000.0]: expected a list")):
        load_campaign(f)


@pytest.mark.parametrize("mach, ok", [(0.99, False), (0.5, False), (1.0, False),
                                      (1.0 - 1e-9, False), (1.0 + 1e-9, True), (1.01, True),
                                      (3.0, True), (4.0, True), (4.0 + 1e-9, False)])
def test_the_design_mach_is_supersonic_and_within_the_drag_tables(tmp_path, mach, ok):
    assert LIMITS["mach"] == (1.0, 4.0, "")
    f = tmp_path / "c.toml"
    f.write_text(campaign("m", 'method = "montecarlo"\nn = 8', after=two_inputs(),
                          design=DESIGN.replace("mach = 3.0", f"mach = {mach!r}")))
    if ok:
        assert load_campaign(f).design.mach == mach
    else:
        with pytest.raises(ConfigError, match=re.escape(f"[design]: mach = {mach!r}: "
                                                        "expected in (1, 4]")):
            load_campaign(f)
    assert _accepts("earth", "deploy_mach", mach) is ok


def test_numeric_defaults():
    got = {}
    for t, opts in SCHEMA.items():
        vals = check_table({}, opts)
        num = {k: v for k, v in vals.items() if _numeric(v)}
        if num:
            got[t] = num
    assert got == DEFAULTS
    for t, d in got.items():                  # and the types: an int stays an int
        for k, v in d.items():
            assert type(v) is type(DEFAULTS[t][k])


def _numeric(v) -> bool:
    if isinstance(v, list):
        return bool(v) and all(_numeric(x) for x in v)
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def test_target_halfwidth_is_off_or_within_its_range():
    for v, ok in ((0.0, True), (1e-4, True), (0.4999, True), (0.5, False), (0.99e-4, False),
                  (-1e-4, False), (1e-9, False)):
        assert _accepts("uncertainty", "target_halfwidth", v) is ok, v


def test_density_temperature_correlation_is_gas_law_or_inside_minus_one_one():
    for v, ok in (("gas_law", True), (0.0, True), (0.999, True), (-0.999, True),
                  (1.0, False), (-1.0, False), ("other", False)):
        assert _accepts("atmosphere", "density_temperature_correlation", v) is ok, v


def test_curve_scale_factors_names_and_weights():
    assert _accepts("discrepancy", "curve", [i / 20 for i in range(21)])
    assert not _accepts("discrepancy", "curve", [i / 21 for i in range(22)])     # 22 points
    assert _accepts("discrepancy", "curve", [0.0, 1.0])
    for bad in ([0.5, 0.5], [-0.01], [1.01], [math.nan], ["x"]):
        assert not _accepts("discrepancy", "curve", bad), bad
    assert _accepts("discrepancy", "curve", [])
    assert (SCALE_MAX, SCALE_POINTS) == (10.0, 32)
    assert _accepts("epistemic", "scale_factors", [0.5 + i / 10 for i in range(32)])
    assert not _accepts("epistemic", "scale_factors", [0.5 + i / 10 for i in range(33)])
    assert _accepts("epistemic", "scale_factors", [10.0, 1e-9])
    for bad in ([10.0001], [0.0], [-1.0], [1.0, 1.0], [True]):
        assert not _accepts("epistemic", "scale_factors", bad), bad
    assert _accepts("epistemic", "load_models", ["inflation_curve", "apparent_mass"])
    for bad in (["inflation_curve", "inflation_curve"], ["nope"], [1]):
        assert not _accepts("epistemic", "load_models", bad), bad
    assert _accepts("epistemic", "weights", [0.0, 0.5, 2])
    for bad in ([-0.1], [math.inf], [True], ["1"]):
        assert not _accepts("epistemic", "weights", bad), bad


def test_load_model_lists_and_names():
    for ok in ("", "inflation_curve", "apparent_mass"):
        assert _accepts("mars", "load_model", ok), ok
    assert not _accepts("mars", "load_model", "nope")
    assert _accepts("earth", "load_models", ["apparent_mass"])
    assert _accepts("earth", "load_models", ["inflation_curve", "apparent_mass"])
    for bad in ([], ["nope"], ["apparent_mass", "apparent_mass"]):
        assert not _accepts("earth", "load_models", bad), bad


def test_campaign_names_are_one_path_component():
    for ok in ("a", "tiny", "a b", "x.y-z_1", "A" * 100):
        assert _accepts("campaign", "name", ok), ok
        assert NAME_PATTERN.fullmatch(ok)
    for bad in (".", "..", ".hidden", "a/b", " a", "a ", "A" * 101, ""):
        assert not _accepts("campaign", "name", bad), bad


def test_dispersion_parameters_are_bounded_by_their_input():
    assert SIGMA_LOG_MAX == 3.0
    assert dispersion_problem("altitude", {"mean": 0.0, "std": 2.0}) is None
    got = dispersion_problem("altitude", {"mean": 0.0, "std": "2"})
    assert got == "std = '2': expected numbers"
    assert dispersion_problem("altitude", {"x": [1.0, True]}) == \
        "x = [1.0, True]: expected numbers"
    entry = get_input("altitude")
    bound = entry.bound
    assert dispersion_problem("altitude", {"std": 1e9}) == \
        f"std = 1000000000.0: expected |std| <= {bound:g} {entry.unit}"
    assert dispersion_problem("altitude", {"std": bound}) is None
    assert dispersion_problem("altitude", {"std": -bound}) is None
    assert dispersion_problem("altitude", {"lower": -bound * 1.001}) is not None
    assert dispersion_problem("cx", {"sigma_log": 3.0}) is None
    assert dispersion_problem("cx", {"sigma_log": 3.01}) == \
        "sigma_log = 3.01: expected |sigma_log| <= 3"
    # a tabulated CDF is checked by the distribution, not against the bound
    assert dispersion_problem("altitude", {"x": [0.0, 1.0], "cdf": [0.0, 1e9]}) is None


def test_run_settings_are_checked_together():
    u = dict(check_table({}, SCHEMA["uncertainty"]))
    check_run_settings(u, [], "f.toml")
    bad = {**u, "method": "saltelli"}
    with pytest.raises(ConfigError, match=r"^f\.toml \[uncertainty\] method = 'saltelli'"):
        check_run_settings(bad, [("a", "b", 0.5)], "f.toml")
    check_run_settings(bad, [("a", "b", 0.0)], "f.toml")        # an uncorrelated pair


if __name__ == "__main__":
    # the tables above, from the schema's own messages and defaults
    num = {}
    for t, opts in SCHEMA.items():
        for o in opts:
            e = o.expect if isinstance(o.expect, str) else ""
            m = re.match(r"(?:a list \[lower, upper\] of two (?:finite )?numbers )?"
                         r"(?:in |within )?([(\[][^)\]]+[)\]])", e)
            if m:
                num[t, o.name] = m[1]
        d = {k: v for k, v in check_table({}, opts).items() if _numeric(v)}
        if d:
            num.setdefault("defaults", {})[t] = d
    pprint.pprint(num, width=95, sort_dicts=False)

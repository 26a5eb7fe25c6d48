"""The AV-4 builder: targeting errors from Table 5 under the trigger, the day's atmosphere
from the WSMR RRA, the constants from their posterior; each with its role."""
import numpy as np
import pytest

from robustqual.flighttest.day_atmosphere import (AtmosphereSettings, atmosphere_dispersions,
                                                  day_variability)
from robustqual.flighttest.dispersions import (av4_dispersions, builder_inputs,
                                               constant_dispersions, table5_differences,
                                               targeting_dispersions)
from robustqual.studies.calibration_posterior import CalibrationPosterior, grid_posterior

NOMINAL = {"cx": 1.529, "k0": 1.426, "alpha": 7.39}


def _atm(**kw):
    base = dict(nominal="us1976", variability="wsmr_rra_1983", month="annual",
                density_sigma_pct=0.0, temperature_sigma_K=0.0,
                density_temperature_correlation="gas_law", include_bias=True, source="")
    return AtmosphereSettings(**{**base, **kw})


def _posterior():
    """A stand-in posterior (normal on a grid; no simulation)."""
    posts = {}
    for key, (m, s) in {"cx": (1.41, 0.044), "k0": (1.22, 0.12), "alpha": (7.37, 0.27)}.items():
        g = np.linspace(m - 8 * s, m + 8 * s, 201)
        posts[key] = grid_posterior(key, g, g[:, None], m, s)
    return CalibrationPosterior("paper_fit", None, posts)


def test_targeting_errors_are_table_5_read_through_the_sigma_convention():
    # Table 5: Mach 2.178 / 2.126, q 519 / 522 Pa, V 708.4 / 698.0 m/s, h 43,780 / 44,860 m
    d = table5_differences()
    assert d["mach"] == pytest.approx(100 * (2.126 / 2.178 - 1), rel=1e-12)
    assert d["dynamic_pressure"] == pytest.approx(100 * (522 / 519 - 1), rel=1e-12)
    assert d["velocity"] == pytest.approx(100 * (698.0 / 708.4 - 1), rel=1e-12)
    assert d["altitude"] == pytest.approx(100 * (44_860 / 43_780 - 1), rel=1e-12)
    one = {x.name: x for x in targeting_dispersions("mach_q", "1-sigma")}
    three = {x.name: x for x in targeting_dispersions("mach_q", "3-sigma")}
    assert list(one) == ["mach", "dynamic_pressure"]
    assert one["dynamic_pressure"].params == {"mean": 0.0, "std": pytest.approx(0.578, abs=5e-4)}
    assert three["mach"].params["std"] == pytest.approx(abs(d["mach"]) / 3, rel=1e-15)
    assert "3-sigma" in three["mach"].source and "519" in three["dynamic_pressure"].source
    alt = [x.name for x in targeting_dispersions("altitude", "1-sigma")]
    assert alt == ["altitude", "velocity"]
    with pytest.raises(ValueError, match="sigma_convention '2-sigma'"):
        targeting_dispersions("mach_q", "2-sigma")


def test_atmosphere_dispersion_is_the_rra_at_the_design_altitude():
    # WSMR RRA 1983 Table II-13 (annual), 40 km: SD D 0.2109 / MEAN D 4.0770 g/m^3,
    # SD T 7.04 K, SD P 0.1680 / 2.9650 mb; US76 at 40 km 3.9957e-3 kg/m^3, 250.35 K
    v = day_variability(_atm(), 40_000.0)
    assert v.density_sigma_pct == pytest.approx(100 * 0.2109 / 4.0770, rel=1e-12)
    assert v.temperature_sigma_K == pytest.approx(7.04, rel=1e-12)
    sp, sd, st = 0.1680 / 2.9650, 0.2109 / 4.0770, 7.04 / 253.46
    assert v.correlation == pytest.approx((sp**2 - sd**2 - st**2) / (2 * sd * st), rel=1e-9)
    assert v.density_mean_pct == pytest.approx(100 * (4.0770e-3 / 3.9957e-3 - 1), abs=0.01)
    assert v.temperature_mean_K == pytest.approx(253.46 - 250.35, abs=0.01)
    assert "Table II-13" in v.source and "T2wsm83" in v.source
    # July (Table II-7), 40 km: SD D 0.1191 / 4.3420, SD T 5.08 K; no bias when asked
    j = day_variability(_atm(month="july", include_bias=False), 40_000.0)
    assert (j.density_sigma_pct, j.temperature_sigma_K) == (
        pytest.approx(100 * 0.1191 / 4.3420, rel=1e-12), pytest.approx(5.08, rel=1e-12))
    assert j.density_mean_pct == 0.0 and "Table II-7" in j.source
    disp, pairs = atmosphere_dispersions(v)
    assert [d.name for d in disp] == ["atm_density", "atm_temperature"]
    assert disp[0].params["std"] == v.density_sigma_pct and pairs[0][2] == v.correlation


def test_explicit_sigmas_and_the_rra_nominal_carry_no_bias():
    e = day_variability(_atm(variability="explicit", density_sigma_pct=3.0,
                             temperature_sigma_K=4.0, density_temperature_correlation=-0.3,
                             source="my sounding"), 39_000.0)
    assert (e.density_mean_pct, e.density_sigma_pct, e.temperature_sigma_K, e.correlation,
            e.source) == (0.0, 3.0, 4.0, -0.3, "my sounding")
    assert day_variability(_atm(nominal="wsmr_rra_1983"), 40_000.0).density_mean_pct == 0.0
    with pytest.raises(ValueError, match="gas_law' needs the RRA"):
        day_variability(_atm(variability="explicit"), 39_000.0)
    with pytest.raises(ValueError, match="outside the RRA table's range"):
        day_variability(_atm(), 28_000.0)


def test_constants_enter_as_their_posterior_about_its_median():
    post = _posterior()
    lc, alpha = constant_dispersions(post, "apparent_mass", NOMINAL)
    assert (lc.name, lc.kind, alpha.name) == ("load_constant", "tabulated", "alpha")
    assert lc.nominal == pytest.approx(0.0, abs=1e-9)
    # k0's sd in % of 1.22 (the table's cells add about dx^2/12 to the variance)
    assert lc.std == pytest.approx(100 * 0.12 / 1.22, rel=2e-3)
    assert "k0" in lc.source and "about the nominal 1.426" in lc.source
    u = np.array([0.025, 0.975])
    np.testing.assert_allclose(1.22 * (1 + lc.ppf(u) / 100),
                               post.posteriors["k0"].quantile(u), rtol=1e-9)


def test_builder_gives_the_trigger_inputs_with_roles_and_pairs():
    v = day_variability(_atm(), 39_096.0)
    disp, pairs = av4_dispersions("mach_q", "3-sigma", v, _posterior(), "inflation_curve",
                                  NOMINAL)
    assert [d.name for d in disp] == list(builder_inputs("mach_q")) == [
        "mach", "dynamic_pressure", "atm_density", "atm_temperature", "load_constant", "alpha"]
    assert pairs == [("atm_density", "atm_temperature", v.correlation)]
    some, none = av4_dispersions("altitude", "1-sigma", v, None, "inflation_curve", NOMINAL,
                                 ("altitude", "atm_density"))
    assert [d.name for d in some] == ["altitude", "atm_density"] and none == []
    with pytest.raises(ValueError, match="'mach' is not an AV-4 input of trigger 'altitude'"):
        av4_dispersions("altitude", "1-sigma", v, None, "inflation_curve", NOMINAL, ("mach",))
    with pytest.raises(ValueError, match="need the calibration posterior"):
        av4_dispersions("mach_q", "1-sigma", v, None, "inflation_curve", NOMINAL)


def test_a_table_centred_on_zero_reports_its_median_as_0_not_minus_0():
    from robustqual.flighttest.summary import _dispersion_entry
    from robustqual.uq.distributions import Dispersion

    # symmetric about 0 but for a 1e-13 shift: the rounded median is 0 and must print so
    d = Dispersion("load_constant", "tabulated",
                   {"x": [-1.0 - 1e-13, -1e-13, 1.0 - 1e-13], "cdf": [0.0, 0.5, 1.0]})
    entry = _dispersion_entry(d, "constant")
    assert entry["median"] == 0.0 and f"{entry['median']:g}" == "0"
    assert entry["p2_5"] == pytest.approx(-0.95) and entry["p97_5"] == pytest.approx(0.95)

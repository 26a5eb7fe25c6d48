"""Atmospheres against the published standard's tables and closed forms."""
import numpy as np
import pytest

from robustqual.models.atmosphere import (from_profile, get_atmosphere, mars_glenn, us1976)

# U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF, NASA-TM-X-74335), Table I, geometric
# altitude: (h [m], T [K], rho [kg/m^3], a [m/s]); printed to 5 significant digits.
US76_TABLE = [
    (0.0, 288.150, 1.2250, 340.29),
    (10_000.0, 223.252, 4.1351e-1, 299.53),
    (20_000.0, 216.650, 8.8910e-2, 295.07),
    (30_000.0, 226.509, 1.8410e-2, 301.71),
    (40_000.0, 250.350, 3.9957e-3, 317.19),
    (50_000.0, 270.650, 1.0269e-3, 329.80),
]


@pytest.mark.parametrize("h, T, rho, a", US76_TABLE)
def test_us1976_matches_published_table(h, T, rho, a):
    p = us1976().properties(h)
    assert p["temperature"] == pytest.approx(T, abs=2e-3)
    assert p["density"] == pytest.approx(rho, rel=1e-4)       # table's 5 digits
    assert p["speed_of_sound"] == pytest.approx(a, abs=0.01)
    assert p["gamma"] == 1.4


def test_us1976_gravity_inverse_square():
    # US76 uses g0 = 9.80665 m/s^2 and an effective Earth radius of 6,356,766 m
    g = us1976().properties(40_000.0)["gravity"]
    assert g == pytest.approx(9.80665 * (6356766 / (6356766 + 40_000)) ** 2, rel=1e-6)


def test_interpolation_between_grid_points_is_accurate():
    # between the 10 m grid points the linear table errs far below the table's digits
    from ambiance import Atmosphere as Amb

    h = np.array([12_345.6, 44_862.0, 71_003.3])
    p = us1976().properties(h)
    amb = Amb(h)
    np.testing.assert_allclose(p["density"], amb.density, rtol=2e-6)
    np.testing.assert_allclose(p["speed_of_sound"], amb.speed_of_sound, rtol=1e-7)


def test_density_scale_and_temperature_offset():
    atm = us1976()
    base = atm.properties(40_000.0)
    p = atm.properties(40_000.0, rho_scale=1.05, dT=5.0)
    assert p["density"] == pytest.approx(1.05 * base["density"], rel=1e-12)
    # a = sqrt(gamma R T): an offset of 5 K changes it as sqrt((T + 5) / T)
    assert p["speed_of_sound"] == pytest.approx(
        base["speed_of_sound"] * np.sqrt((250.35 + 5.0) / 250.35), rel=1e-6)
    assert p["temperature"] == pytest.approx(255.35, abs=1e-3)


@pytest.mark.parametrize("h", [-1.0, 80_001.0, np.nan])
def test_out_of_range_altitude_is_an_error(h):
    with pytest.raises(ValueError, match="outside the us1976 atmosphere"):
        us1976().properties(h)


@pytest.mark.parametrize("h", [0.0, 5_000.0, 6_985.0, 7_000.0, 20_000.0])
def test_mars_glenn_closed_form(h):
    # (the fit's temperature jumps by 0.95 K at 7000 m; the 10 m cell below it blends the two)
    # NASA Glenn Mars model: T [C], p [kPa], rho = p / (0.1921 (T + 273.1))
    t_c = -31.0 - 0.000998 * h if h < 7000 else -23.4 - 0.00222 * h
    p_kpa = 0.699 * np.exp(-0.00009 * h)
    rho = p_kpa / (0.1921 * (t_c + 273.1))
    a = np.sqrt(1.29 * 188.92 * (t_c + 273.1))
    p = mars_glenn().properties(h)
    assert p["density"] == pytest.approx(rho, rel=1e-12 if h % 10 == 0 else 1e-6)
    assert p["speed_of_sound"] == pytest.approx(a, rel=1e-6)
    assert p["gravity"] == 3.71


def test_profile_reproduces_its_rows_and_interpolates_log_linearly(tmp_path):
    f = tmp_path / "mars.csv"
    f.write_text("# test profile\naltitude_m,density_kg_m3,speed_of_sound_m_s\n"
                 "0,0.020,240\n5000,0.010,236\n10000,0.004,230\n")
    atm = from_profile(f)
    p = atm.properties([0.0, 5000.0, 10000.0, 2500.0])
    np.testing.assert_allclose(p["density"][:3], [0.020, 0.010, 0.004], rtol=1e-12)
    assert p["density"][3] == pytest.approx(np.sqrt(0.020 * 0.010), rel=1e-9)
    assert p["speed_of_sound"][3] == pytest.approx(238.0, rel=1e-12)
    with pytest.raises(ValueError, match="outside"):
        atm.properties(10_010.0)


@pytest.mark.parametrize("body, match", [
    ("altitude_m,density_kg_m3\n0,1\n1,1\n", "lacks column"),
    ("altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1,300\n0,1,300\n", "increase strictly"),
    ("altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1,300\n10,-1,300\n",
     "density_kg_m3, row 2"),
    ("altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1,300\n10,abc,300\n",
     "column density_kg_m3, row 2: value 'abc', expected a number"),
    ("altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1,300\n10,,300\n",
     "column density_kg_m3, row 2: value nan, expected a finite positive number"),
    ("altitude_m,density_kg_m3,speed_of_sound_m_s,gravity_m_s2\n0,1,300,9.8\n10,1,300,g\n",
     "column gravity_m_s2, row 2: value 'g', expected a number"),
    (b"altitude_m,density_kg_m3,speed_of_sound_m_s\n0,1,300\n10,\xff,300\n",
     "not a CSV table of UTF-8 text"),
    ("", "not a CSV table of UTF-8 text"),
])
def test_profile_errors_name_column_and_row(tmp_path, body, match):
    f = tmp_path / "bad.csv"
    f.write_bytes(body if isinstance(body, bytes) else body.encode())
    with pytest.raises(ValueError, match=match) as e:
        from_profile(f)
    assert str(f) in str(e.value)


def test_registry_lists_valid_names():
    with pytest.raises(ValueError, match=r"expected one of \['mars_glenn', 'profile', 'us1976'\]"):
        get_atmosphere("venus")

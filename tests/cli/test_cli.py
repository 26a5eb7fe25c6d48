"""Command-line interface: outputs, shapes and error handling."""
import json

import pandas as pd
import pytest

from robustqual.cli.main import main


def test_validate_json_shape(monkeypatch, capsys):
    import robustqual.studies.table4_check as table4_check
    monkeypatch.setattr(table4_check, "OPTIMIZER_DEFAULTS",     # Table 4's re-optimisation,
                        {"n_global": 8, "n_starts": 1, "seed": 1, "maxiter": 3})  # small
    assert main(["validate", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    av4 = rep["av4"]
    assert set(av4["fill_time_s"]) >= {"paper", "model"}
    assert av4["inflation_curve"]["constant_calibrated"]["paper"] == 1.529
    assert av4["apparent_mass"]["constant_calibrated"]["paper"] == 1.426
    assert av4["alpha_calibrated"]["paper"] == 7.39
    assert av4["inflation_curve"]["peak_load_N"]["paper"] == 72_064.0
    assert len(rep["mars"]) == 8
    m = rep["mars"][0]
    assert set(m) >= {"flight_path_angle_deg", "model", "deploy_altitude_m", "peak_load_N",
                      "t_mach15_s"}
    assert m["peak_load_N"]["paper"] == 729_800.0


def test_validate_text(capsys):
    assert main(["validate", "--model-set", "indicative"]) == 0
    out = capsys.readouterr().out
    assert "Mars reference descents" in out and "indicative" in out


def test_simulate_writes_history_and_plot(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text('load_model = "apparent_mass"\nvehicle_mass_kg = 2424.5\n'
                   'altitude_m = 40234.0\nflight_path_angle_deg = -45.3\n')
    out, png = tmp_path / "h.csv", tmp_path / "h.png"
    assert main(["simulate", str(cfg), "--out", str(out), "--plot", str(png)]) == 0
    df = pd.read_csv(out)
    assert {"t_s", "V_m_s", "fpa_deg", "h_m", "mach", "load_N", "phase"} <= set(df.columns)
    assert df.mach.iloc[-1] == pytest.approx(1.5, abs=1e-6)
    assert png.stat().st_size > 1000
    assert "peak load" in capsys.readouterr().out


@pytest.mark.parametrize("args, msg", [
    (["simulate", "--mass", "-1"], "vehicle_mass_kg = -1.0: expected in (0, 100000] kg"),
    (["simulate", "--model", "wolf"], "load_model = 'wolf': expected one of"),
    (["simulate", "--altitude", "85000"], "altitude_m = 85000"),
    (["simulate", "--mach", "0.7"], "supersonic"),
    (["simulate", "--dT", "-300"], "dT_K = -300"),
    (["simulate", "--parachute-cd", "nope"], "unknown drag table 'nope'"),
    (["simulate", "missing.toml"], "no such file"),
    (["validate", "--model-set", "x"], "invalid choice"),
    (["bench", "--n", "-3"], "expected an integer in [1, 10000000]"),
    (["bench", "--repeats", "0"], "expected an integer in [1, 100]"),
])
def test_errors_exit_2_with_a_message(args, msg, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(args))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err


def test_unknown_key_in_file(tmp_path, capsys):
    cfg = tmp_path / "t.toml"
    cfg.write_text("vehicle_mas_kg = 2900\n")
    assert main(["simulate", str(cfg)]) == 2
    assert "unknown key 'vehicle_mas_kg'" in capsys.readouterr().err


def test_bench_json_keys(capsys):
    assert main(["bench", "--json", "--n", "200", "--n-loop", "3", "--repeats", "1",
                 "--n-memory", "0"]) == 0
    b = json.loads(capsys.readouterr().out)
    for key in ("speedup", "max_abs_error_t_mach15_s"):
        assert b[key] > 0
    assert b["batched"]["trajectories_per_s"] > 0
    assert b["solve_ivp_loop"]["trajectories_per_s"] > 0
    assert b["max_rel_error"]["Fp_max"] < 1e-3 and b["max_rel_error"]["Fp_avg"] < 1e-3
    assert b["max_abs_error_t_mach15_s"] < 1e-3


def test_simulate_flags_come_from_the_trajectory_schema():
    from robustqual.cli.main import build_parser
    from robustqual.studies.trajectory import TRAJECTORY_SCHEMA

    assert all(o.flag for o in TRAJECTORY_SCHEMA)          # every key is also a flag
    argv = ["simulate"]
    for o in TRAJECTORY_SCHEMA:
        argv += [o.flag, "1" if o.kind is float else "x"]
    args = build_parser().parse_args(argv)
    for o in TRAJECTORY_SCHEMA:
        assert getattr(args, o.name) == (1.0 if o.kind is float else "x"), o.name


def test_simulate_flies_the_model_sets_canopy_mass_unless_told():
    """The 30 m parachute's canopy mass comes from the model set, as in the Earth test
    (scenarios.earth_test_inputs); an explicit value wins; another D0 has none."""
    from robustqual.studies.scenarios import get_model_set
    from robustqual.studies.trajectory import run_trajectory

    ms = get_model_set("reconstructed")
    base = {"model_set": "reconstructed", "vehicle_mass_kg": 2565.3, "altitude_m": 39535.0,
            "flight_path_angle_deg": -45.2}
    assert ms.canopy_mass > 90.0
    default = run_trajectory(base)[0]
    given = run_trajectory({**base, "canopy_mass_kg": ms.canopy_mass})[0]
    none = run_trajectory({**base, "canopy_mass_kg": 0.0})[0]
    assert default.fp_max[0] == given.fp_max[0] and default.t_mach15[0] == given.t_mach15[0]
    assert default.t_mach15[0] != none.t_mach15[0]
    small = {**base, "parachute_diameter_m": 16.15}
    assert run_trajectory(small)[0].fp_max[0] == \
        run_trajectory({**small, "canopy_mass_kg": 0.0})[0].fp_max[0]


def test_python_dash_m_is_the_same_command_line():
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "robustqual", "--version"], capture_output=True,
                       text=True, timeout=60)
    from robustqual import __version__
    assert r.returncode == 0 and r.stdout.strip() == f"robustqual {__version__}"
    bad = subprocess.run([sys.executable, "-m", "robustqual", "run", "no/such.toml"],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "no/such.toml" in bad.stderr and "Traceback" not in bad.stderr

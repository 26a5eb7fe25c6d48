"""The decision (robustqual.flighttest.decision): GO only when the interval's lower bound at
the recommended design clears [decision] p_required; the robust design is recommended only
when it did at least as well as the deterministic one on the same fresh samples."""
import pytest

from robustqual.flighttest.decision import DecisionSettings, decide
from robustqual.report.text.decision_text import decision_lines

RUN = {"x": 1.0}
ROB = {"vehicle_mass_kg": 2700.0, "altitude_m": 39000.0, "flight_path_angle_deg": -30.0}
DET = {"vehicle_mass_kg": 2900.0, "altitude_m": 38900.0, "flight_path_angle_deg": -7.0}


def _summary(p=0.10, lo=0.09, hi=0.11, env=None):
    h = {"p_all_within": p, "interval": [lo, hi]}
    if env:
        h["envelope"] = env
    return {"design": DET, "headline": h}


def _robust(p_rob, p_det, status="converged"):
    def under(p):
        return {"p_by_model": {"a/x": p - 0.02, "b/y": p + 0.02}, "worst_model_p": p - 0.02,
                "p_predictive": {"p_all_within": p, "lo": p - 0.01, "hi": p + 0.01}}
    return {"status": status, "robust_design": ROB, "deterministic_design": DET,
            **under(p_rob), "deterministic_under_models": under(p_det)}


def test_the_robust_design_is_recommended_when_it_does_at_least_as_well():
    d = decide(_summary(), _robust(0.152, 0.105), DecisionSettings(0.9))
    assert d["verdict"] == "NO-GO" and d["design"] == ROB and d["p_all_within"] == 0.152
    assert d["interval"] == [pytest.approx(0.142), pytest.approx(0.162)]
    assert d["range"] == [pytest.approx(0.132), pytest.approx(0.172)]
    line = " ".join(decision_lines(d))
    assert "P(all within) = 0.152 [0.142, 0.162] (0.132 to 0.172 over the models) at the " \
        "recommended design, below the 0.9 required" in " ".join(line.split())
    assert "the robust design, on fresh samples, the models' weighted mixture" in \
        " ".join(line.split())


def test_a_robust_design_that_did_worse_on_fresh_samples_is_not_recommended():
    d = decide(_summary(), _robust(0.070, 0.105), DecisionSettings(0.9))
    assert d["design"] == DET and d["p_all_within"] == 0.105
    assert "the robust design did worse there, 0.070 against 0.105" in d["at"]


def test_go_needs_the_lower_bound_and_with_require_worst_model_the_worst_model_too():
    assert decide(_summary(0.95, 0.91, 0.97), None, DecisionSettings(0.9))["verdict"] == "GO"
    assert decide(_summary(0.95, 0.89, 0.97), None, DecisionSettings(0.9))["verdict"] == \
        "NO-GO"                                               # the point clears, not its bound
    env = {"min": 0.85, "max": 0.96, "argmin": "a/x", "argmax": "b/y"}
    s = _summary(0.95, 0.91, 0.97, env)
    assert decide(s, None, DecisionSettings(0.9))["verdict"] == "GO"
    d = decide(s, None, DecisionSettings(0.9, require_worst_model=True))
    assert d["verdict"] == "NO-GO" and d["worst_model_p"] == 0.85 and d["range"] == [0.85, 0.96]
    assert "the worst model's 0.850 is below the 0.9 required" in " ".join(decision_lines(d))


def test_without_a_converged_robust_stage_the_runs_design_and_headline_decide():
    for robust in (None, _robust(0.5, 0.1, status="stopped")):
        d = decide(_summary(), robust, DecisionSettings(0.9))
        assert d["design"] == DET and d["p_all_within"] == 0.10 and d["range"] is None
        assert d["at"] == "the run's design, on its own rows"

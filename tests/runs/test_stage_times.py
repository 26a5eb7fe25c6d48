"""Estimates learn from this machine: the median of a stage's measured / planned ratios
corrects its next estimate (of the same size first, else of every size of the stage); a
damaged cache is no correction, never an error."""
import pytest

from robustqual.runs import stage_times as calibration
from robustqual.runs.budget import Estimate, UnitCost


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(calibration.CACHE_ENV, str(tmp_path))
    return tmp_path / "stage_ratios.json"


def test_the_median_ratio_corrects_the_next_estimate(cache):
    e = Estimate("robust optimization", "[robust] x = 1", 1000, 10, UnitCost(0.01, 100))
    assert e.planned_seconds == pytest.approx(10.0) and e.seconds == pytest.approx(10.0)
    assert " ".join(e.line().split()).endswith("about 10.0 s serial")
    for measured in (2.0, 4.0, 30.0):                    # ratios 0.2, 0.4, 3.0
        calibration.record_stage("robust optimization", e.planned_seconds, measured)
    assert calibration.stage_factor("robust optimization") == (pytest.approx(0.4), 3)
    assert e.seconds == pytest.approx(4.0)
    assert " ".join(e.line().split()).endswith("about 4.0 s corrected by 3 earlier runs")
    assert calibration.stage_factor("risk map") == (1.0, 0)      # stages apart
    for _ in range(calibration.KEEP + 3):                # only the last KEEP ratios count
        calibration.record_stage("robust optimization", 10.0, 1.0)
    assert calibration.stage_factor("robust optimization") == (pytest.approx(0.1),
                                                              calibration.KEEP)


@pytest.mark.parametrize("text", ["", "{", "[1, 2]", '{"robust optimization": "x"}',
                                  '{"robust optimization": [-1, "a", 1e400]}'])
def test_a_damaged_cache_is_no_correction(cache, text):
    cache.write_text(text)
    assert calibration.stage_factor("robust optimization") == (1.0, 0)
    calibration.record_stage("robust optimization", 10.0, 5.0)     # and it heals
    assert calibration.stage_factor("robust optimization") == (pytest.approx(0.5), 1)


def test_nonsense_times_are_not_recorded(cache):
    for planned, measured in ((0.0, 1.0), (1.0, 0.0), (float("nan"), 1.0), (-1.0, 1.0)):
        calibration.record_stage("x", planned, measured)
    assert not cache.exists()


def test_a_size_run_before_is_corrected_by_its_own_times(cache):
    small = Estimate("robust optimization", "[robust] n = 1", 1000, 10, UnitCost(0.01, 100),
                     scope="default")
    big = Estimate("robust optimization", "[robust] n = 9", 9000, 10, UnitCost(0.01, 100),
                   scope="default")
    assert small.size == "default: [robust] n = 1"
    calibration.record_stage(small.what, small.planned_seconds, 5.0, small.size)    # 0.5
    calibration.record_stage(big.what, big.planned_seconds, 180.0, big.size)       # 2.0
    assert small.seconds == pytest.approx(5.0) and big.seconds == pytest.approx(180.0)
    other = Estimate("robust optimization", "[robust] n = 3", 3000, 10, UnitCost(0.01, 100))
    assert calibration.stage_factor(other.what, other.size) == (pytest.approx(1.25), 2)
    assert other.seconds == pytest.approx(37.5)          # a new size: every size's median

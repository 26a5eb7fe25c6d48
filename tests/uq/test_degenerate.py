"""Degenerate outputs (constant, constant up to rounding, mostly failed): a note, no indices.

Every sensitivity engine (Saltelli, polynomial chaos, Shapley) must return the shared note
of robustqual.uq.degenerate and NaN instead of numbers; before issue 13 PCE returned
indices summing to 1 with a hold-out error of 1e-15 for a constant and Saltelli 0 +- 0.
"""
import numpy as np
import pytest

from robustqual.uq.benchmarks import ishigami, ishigami_space
from robustqual.uq.degenerate import degenerate_note
from robustqual.uq.sensitivity import pce_indices, saltelli_indices
from robustqual.uq.shapley import shapley_effects

C = 0.7
ULP = np.spacing(C)          # 1.1e-16: one unit in the last place of 0.7


def constant(X):
    return np.full(len(X), C)


def rounding_level(X):
    """0.7, or the next double up when x1 > 0: varies with x1, but only in the last bit."""
    return C + ULP * (X[:, 0] > 0)


def rounding_about_zero(X):
    """Mean about 0 (a percent difference), spread 5.6e-17: the relative rule is blind."""
    return ULP / 2 * np.sin(1000.0 * X[:, 0])


def underflow(X):
    """1e-300 x1: its variance underflows to 0 (no division by it may fail)."""
    return 1e-300 * X[:, 0]


def mostly_failed(X):
    y = ishigami(X)
    y[X[:, 1] > 1.5] = np.nan             # x2 ~ U(-pi, pi): 26 % of the samples fail
    return y


def test_near_constant_output_is_the_issue_case():
    y = rounding_level(ishigami_space().transform(np.random.default_rng(0).random((4000, 3))))
    # std of a two-valued output 1 ulp apart, half each: ulp / 2 = 5.6e-17 (the issue's figure)
    assert np.std(y) == pytest.approx(ULP / 2, rel=0.05)
    assert np.std(y) > 0                       # the campaign's old guard (nanstd == 0) misses it


@pytest.mark.parametrize("fun, words", [(constant, "constant (0.7 in all"),
                                        (rounding_level, "constant up to rounding"),
                                        (rounding_about_zero, "constant up to rounding"),
                                        (underflow, "constant up to rounding"),
                                        (mostly_failed, "samples failed")])
def test_every_engine_gives_a_note_and_no_indices(fun, words):
    space = ishigami_space()
    frame, s2, notes, U, Y = saltelli_indices(fun, space, 256, seed=1, second_order=True)
    assert frame.isna().all().all() and s2[["S2", "S2_conf"]].isna().all().all()
    assert any(words in n and "no sensitivity indices" in n for n in notes), notes

    pce, info = pce_indices(space, U, Y, max_degree=4)
    assert pce.isna().all().all() and info["degenerate"]
    assert any(words in n for n in info["notes"]), info["notes"]

    sh, info = shapley_effects(fun, space, n_outer=100, seed=2)
    assert sh.isna().all().all()
    assert any(words in n for n in info["notes"]), info["notes"]


def test_degenerate_rule_thresholds():
    rng = np.random.default_rng(1)
    x = rng.normal(size=1000)
    assert degenerate_note(x) is None
    # relative variance: std / |mean| = 1e-6 is exactly the limit (var = 1e-12 mean^2)
    assert degenerate_note(5.0 + 0.9e-6 * 5 * x / x.std()) is not None
    assert degenerate_note(5.0 + 1.1e-6 * 5 * x / x.std()) is None
    # NaN share: 10 % allowed by default, the limit is a parameter
    y = x.copy()
    y[:100] = np.nan
    assert degenerate_note(y) is None
    y[100] = np.nan
    assert "101 of 1000 samples failed" in degenerate_note(y)
    assert degenerate_note(y, max_nan_share=0.2) is None
    assert "only 1 finite" in degenerate_note(np.array([1.0, np.nan]), max_nan_share=0.6)
    with pytest.raises(ValueError, match="max_nan_share = 1.5"):
        degenerate_note(x, max_nan_share=1.5)
    # absolute floor: a spread of 1e-12 about 0 is none; 1e-11 is one; 0 turns it off
    assert "std 1e-12 <= 1e-12" in degenerate_note(1e-12 * x / x.std())
    assert degenerate_note(1e-11 * x / x.std()) is None
    assert degenerate_note(1e-13 * x / x.std(), abs_std_tol=0.0) is None
    with pytest.raises(ValueError, match="abs_std_tol = -1"):
        degenerate_note(x, abs_std_tol=-1)

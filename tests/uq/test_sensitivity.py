"""The Saltelli and PCE front ends: the sizes and seeds they take as documented, the notes
they give at their thresholds, and the comparison's allowance."""
import numpy as np
import pandas as pd
import pytest
from SALib.analyze import sobol as salib_sobol

from robustqual.uq.benchmarks import ishigami, ishigami_space
from robustqual.uq.rqmc import replicated_saltelli_design
from robustqual.uq.sampling import sample_unit
from robustqual.uq.sensitivity import (SMALL_N, compare_indices, pce_indices,
                                       saltelli_analyze, saltelli_design, saltelli_indices,
                                       saltelli_step)

SPACE = ishigami_space()


def test_design_sizes():
    assert saltelli_step(3) == 5 and saltelli_step(3, True) == 8
    U, X = saltelli_design(SPACE, 2, seed=0)                       # the smallest base
    assert U.shape == (10, 3) and X.shape == (10, 3)
    U2, _ = saltelli_design(SPACE, 2, seed=0, second_order=True)
    assert U2.shape == (16, 3)
    for N in (1, 3, 6, 0):
        with pytest.raises(ValueError, match=f"power of two >= 2, got {N}"):
            saltelli_design(SPACE, N, seed=0)


def test_saltelli_analyze_is_salibs_with_seed_plus_one():
    # saltelli_analyze(seed=s) draws the resamples SALib's analyze draws with seed s + 1
    U, X = saltelli_design(SPACE, 256, seed=2)
    Y = ishigami(X)
    frame, _, _ = saltelli_analyze(SPACE, Y, seed=4, conf=0.9, num_resamples=150, N=256)
    problem = {"num_vars": 3, "names": SPACE.names, "bounds": [[0, 1]] * 3}
    ref = salib_sobol.analyze(problem, Y, calc_second_order=False, num_resamples=150,
                              conf_level=0.9, seed=5)
    for k in ("S1", "S1_conf", "ST", "ST_conf"):
        np.testing.assert_array_equal(frame[k].to_numpy(), np.asarray(ref[k]), err_msg=k)
    default, _, _ = saltelli_analyze(SPACE, Y, N=256)
    explicit, _, _ = saltelli_analyze(SPACE, Y, False, 1, 0.95, 200, N=256)
    pd.testing.assert_frame_equal(default, explicit)


def test_saltelli_notes_at_their_thresholds():
    _, _, notes, _, _ = saltelli_indices(ishigami, SPACE, 64, seed=1)
    assert SMALL_N == 1024 and "base sample size N = 64 < 1024: indices may be unstable" \
        in notes
    assert "some confidence half-widths exceed 0.1: increase N for stable indices" in notes
    _, s2, notes, _, _ = saltelli_indices(ishigami, SPACE, 4096, seed=1, second_order=True)
    assert s2.S2_conf.max() < 0.1
    assert list(zip(s2.input_1, s2.input_2, strict=True)) == [("x1", "x2"), ("x1", "x3"),
                                                              ("x2", "x3")]
    assert not [n for n in notes if "exceed 0.1" in n or "unstable" in n]
    assert saltelli_indices(ishigami, SPACE, 1024, seed=1)[2][1:] == []     # N = 1024 is not small
    default = saltelli_indices(ishigami, SPACE, 64)                        # seed 0
    np.testing.assert_array_equal(default[3], saltelli_indices(ishigami, SPACE, 64, 0)[3])


def test_replicate_ids_must_fit_the_design():
    U, X, rep = replicated_saltelli_design(SPACE, 8, seed=1, R=2)      # 4 base points each
    Y = ishigami(X)
    frame, _, notes = saltelli_analyze(SPACE, Y, N=8, U=U, replicate=rep)
    assert notes[0].startswith("half-widths: Student t across the 2 replicates")
    assert frame.S1_conf.notna().all()
    for bad, match in ((np.zeros_like(rep), "1 replicate"),
                       (np.repeat(np.arange(8), 5), "the smallest with 1 base point"),
                       (rep[:-1], "ids for 40 samples")):
        with pytest.raises(ValueError, match=match):
            saltelli_analyze(SPACE, Y, N=8, U=U, replicate=bad)
    two = np.repeat([0, 1], 20)                                        # 4 and 4: accepted
    assert saltelli_analyze(SPACE, Y, N=8, U=U, replicate=two)[0].S1_conf.notna().all()
    U, X, rep = replicated_saltelli_design(SPACE, 4, seed=1, R=2)      # 2 base points each
    assert saltelli_analyze(SPACE, ishigami(X), N=4, U=U, replicate=rep)[0].S1_conf.notna() \
        .all()
    with pytest.raises(ValueError, match="Y has 0 values"):
        saltelli_analyze(SPACE, np.array([]), U=np.empty((0, 3)))


def test_pce_sizes_degrees_and_notes():
    U = sample_unit("montecarlo", 40, 3, 2)
    Y = ishigami(SPACE.transform(U))
    # 40 rows, 32 for training: at most 16 terms, degree 2 (10 terms) in three inputs
    frame, info = pce_indices(SPACE, U, Y, max_degree=6)
    assert info["degree"] <= 2 and info["n_used"] == 40 and info["n_failed"] == 0
    if info["degree"] == 2:
        assert info["notes"] == ["PCE degree 2 is the largest the 40 samples allow: more "
                                 "samples might fit better"]
    with pytest.raises(ValueError, match=r"too few samples \(6\) for a polynomial-chaos"):
        pce_indices(SPACE, U[:6], Y[:6])
    again, _ = pce_indices(SPACE, U, Y, 6, 0)                  # the default seed is 0
    pd.testing.assert_frame_equal(frame, again)
    # 25 rows, 20 for training: 10 terms (degree 2 in three inputs) is exactly the limit
    U25 = sample_unit("montecarlo", 25, 3, 4)
    quad = U25[:, 0] ** 2 + U25[:, 1] * U25[:, 2]
    _, info25 = pce_indices(SPACE, U25, quad, max_degree=6)
    assert info25["degree"] == 2 and "largest the 25 samples allow" in info25["notes"][0]
    # a line: degree 1 is best, below the largest tried (4) and the maximum: no note
    U100 = sample_unit("montecarlo", 100, 3, 4)
    _, info = pce_indices(SPACE, U100, U100[:, 0] + 0.01 * U100[:, 1], max_degree=10)
    assert info["degree"] == 1 and info["notes"] == []
    # the subset of at most max_points rows (4000 by default), and the hold-out of at least
    # one row
    U5 = sample_unit("montecarlo", 4001, 3, 4)
    assert pce_indices(SPACE, U5, ishigami(SPACE.transform(U5)), 3)[1]["n_used"] == 4000
    y100 = ishigami(SPACE.transform(U100))
    f100, i100 = pce_indices(SPACE, U100, y100, 3, max_points=100)
    f101, i101 = pce_indices(SPACE, U100, y100, 3, max_points=101)
    pd.testing.assert_frame_equal(f100, f101)
    assert i100["holdout_rel_error"] == i101["holdout_rel_error"]
    one = pce_indices(SPACE, U100, y100, 3, holdout=0.0)[1]["holdout_rel_error"]
    assert one == pce_indices(SPACE, U100, y100, 3, holdout=0.01)[1]["holdout_rel_error"]
    assert one != pce_indices(SPACE, U100, y100, 3, holdout=0.02)[1]["holdout_rel_error"]
    _, flat = pce_indices(SPACE, U, np.full(40, 3.0))
    assert flat["degenerate"] and flat["n_used"] == 0 and flat["degree"] is None
    U = sample_unit("montecarlo", 2000, 3, 2)
    # Ishigami needs a degree of 8 or more (the hold-out error falls up to about 10, see
    # test_pce.test_indices_approach_ishigamis_closed_form): the default cap, 6, binds
    frame, info = pce_indices(SPACE, U, ishigami(SPACE.transform(U)))
    assert info["degree"] == 6 and info["hit_max_degree"]
    assert info["notes"] == [f"PCE stopped at its maximum degree 6 (hold-out error "
                             f"{info['holdout_rel_error']:.3g}): a higher degree might fit "
                             "better"]
    # the hold-out error is the RMS error over the output's standard deviation
    assert 0 < info["holdout_rel_error"] < 0.2


def test_compare_indices_allowance():
    # binary-exact numbers: |0.5 - 0.625| = 0.125 = half-width 0.0625 + floor 0.0625, which
    # is not a disagreement; 0.75 is one
    names = ["a", "b"]
    sal = pd.DataFrame({"S1": [0.5, 0.5], "S1_conf": [0.0625, 0.0625],
                        "ST": [0.5, 0.5], "ST_conf": [0.0625, 0.0625]}, index=names)
    pce = pd.DataFrame({"S1": [0.625, 0.75], "ST": [0.375, 0.5]}, index=names)
    cmp = compare_indices(sal, pce, pce_error=0.0, floor=0.0625)
    assert cmp.S1_disagree.tolist() == [False, True] and not cmp.ST_disagree.any()
    assert cmp.S1_disagree.tolist() == compare_indices(sal, pce, 0.0625, 0.0).S1_disagree.tolist()
    # the default floor is 0.01: 0.5 against 0.57 is within a half-width 0.0625 and it
    near = pd.DataFrame({"S1": [0.57, 0.58], "ST": [0.5, 0.5]}, index=names)
    assert compare_indices(sal, near, 0.0).S1_disagree.tolist() == [False, True]
    assert list(cmp.columns) == ["S1_saltelli", "S1_saltelli_conf", "S1_pce", "S1_disagree",
                                 "ST_saltelli", "ST_saltelli_conf", "ST_pce", "ST_disagree"]


def test_base_points_with_a_failed_row_are_left_out_and_counted():
    # the estimators on the complete base points are SALib's on those base points alone
    U, X = saltelli_design(SPACE, 512, seed=3)
    Y = ishigami(X)
    step = saltelli_step(3)
    bad = np.array([5, 77, 300])                                   # 3 base points
    Yf = Y.copy()
    Yf[bad * step + np.array([1, 0, 4])] = np.nan                  # one row of each
    frame, _, notes = saltelli_analyze(SPACE, Yf, seed=4, num_resamples=50, N=512)
    keep = np.setdiff1d(np.arange(512), bad)
    Yk = Y.reshape(-1, step)[keep].ravel()
    problem = {"num_vars": 3, "names": SPACE.names, "bounds": [[0, 1]] * 3}
    ref = salib_sobol.analyze(problem, Yk, calc_second_order=False, num_resamples=50,
                              seed=5)
    for k in ("S1", "ST"):
        np.testing.assert_allclose(frame[k].to_numpy(), np.asarray(ref[k]), rtol=1e-12)
    assert notes[0] == ("3 failed samples: Saltelli indices on the 509 of 512 base points "
                        "whose every row succeeded (3 left out): those of the response where "
                        "it did not fail")
    # Ishigami's analytic S1 (0.314, 0.442, 0) still within the half-widths' reach
    np.testing.assert_allclose(frame.S1.to_numpy(), [0.3139, 0.4424, 0.0], atol=0.06)
    # too many left out: not computed, and said (a looser limit computes them)
    Yf[np.arange(0, 512, 8) * step] = np.nan                       # 64 more of 512: 13 %
    frame, _, notes = saltelli_analyze(SPACE, Yf, N=512, max_nan_share=0.5)
    assert frame.S1.notna().all() and "on the 445 of 512 base points" in notes[0]
    frame, _, notes = saltelli_analyze(SPACE, Yf, N=512, max_nan_share=0.1)
    assert frame.S1.isna().all() and notes == [
        "67 failed samples: 445 of 512 base points have every row (at most 10% may be left "
        "out); Saltelli indices not computed"]


def test_a_replicate_left_without_two_complete_base_points_is_not_estimated():
    U, X, rep = replicated_saltelli_design(SPACE, 8, seed=1, R=2)      # 4 base points each
    Y = ishigami(X)
    step = saltelli_step(3)
    Y[[0, step, 2 * step]] = np.nan                                  # 3 of replicate 0's 4
    frame, _, notes = saltelli_analyze(SPACE, Y, N=8, replicate=rep, max_nan_share=0.5)
    assert frame.S1.isna().all() and "Saltelli indices not computed" in notes[0]

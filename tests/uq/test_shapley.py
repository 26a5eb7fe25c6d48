"""Shapley effects against closed forms, and the refusal of Sobol' engines on a copula.

Closed forms:
* linear Gaussian model Y = b^T X, X ~ N(mu, Sigma): Shapley effects from the Schur
  complements of Sigma (Owen and Prieur 2017; Iooss and Prieur 2019, section 3), computed
  by robustqual.uq.benchmarks.linear_gaussian_shapley, itself checked against the
  published two-input formula;
* independent inputs: Shapley effect = sum of V_u / |u| over the sets u containing the
  input (Owen 2014): for Ishigami (V1 + V13/2, V2, V13/2) / V.
"""
import numpy as np
import pandas as pd
import pytest

from robustqual.uq import Dispersion, InputSpace
from robustqual.uq.benchmarks import (ishigami, ishigami_shapley, ishigami_space,
                                      linear_gaussian, linear_gaussian_shapley,
                                      linear_gaussian_space)
from robustqual.uq.sensitivity import (pce_indices, saltelli_analyze, saltelli_design,
                                       saltelli_indices)
from robustqual.uq.shapley import (shapley_analyze, shapley_design, shapley_effects,
                                   shapley_weights)

B3 = np.array([1.0, -2.0, 0.5])
SIG3 = np.array([1.0, 0.7, 2.0])
R3 = np.array([[1.0, 0.5, -0.3], [0.5, 1.0, 0.4], [-0.3, 0.4, 1.0]])


def test_linear_gaussian_closed_form_matches_the_two_input_formula():
    # Iooss and Prieur (2019), Y = b1 X1 + b2 X2, corr rho:
    # Sh1 = [b1^2 s1^2 (1 - rho^2/2) + rho b1 b2 s1 s2 + b2^2 s2^2 rho^2 / 2] / Var Y
    b, s, rho = np.array([1.0, 3.0]), np.array([2.0, 0.5]), -0.6
    var = (b[0] * s[0]) ** 2 + 2 * rho * b[0] * b[1] * s[0] * s[1] + (b[1] * s[1]) ** 2
    sh1 = ((b[0] * s[0]) ** 2 * (1 - rho**2 / 2) + rho * b[0] * b[1] * s[0] * s[1]
           + (b[1] * s[1]) ** 2 * rho**2 / 2) / var
    exact = linear_gaussian_shapley(b, s, [[1, rho], [rho, 1]])
    np.testing.assert_allclose(exact["Sh"], [sh1, 1 - sh1], rtol=1e-12)
    assert exact["var"] == pytest.approx(var, rel=1e-12)
    # three inputs, x1 independent of (x2, x3): Sh1 = b1^2 s1^2 / Var Y (same paper)
    R = np.array([[1, 0, 0], [0, 1, 0.7], [0, 0.7, 1]])
    ex3 = linear_gaussian_shapley([1, 1, 1], [1, 2, 3], R)
    assert ex3["Sh"][0] == pytest.approx(1 / (1 + 4 + 9 + 2 * 0.7 * 6), rel=1e-12)


@pytest.mark.parametrize("method", ["exact", "permutations"])
def test_correlated_linear_gaussian_within_intervals(method):
    exact = linear_gaussian_shapley(B3, SIG3, R3)   # Sh = 0.1964, 0.5631, 0.2404
    space = linear_gaussian_space([1.0, -2.0, 3.0], SIG3, R3)
    frame, info = shapley_effects(lambda X: linear_gaussian(X, B3), space, n_outer=4000,
                                  seed=7, method=method)
    err = np.abs(frame.Sh.to_numpy() - exact["Sh"])
    assert np.all(err <= frame.Sh_conf.to_numpy()), (err, frame.Sh_conf.to_numpy())
    assert frame.Sh.sum() == pytest.approx(1.0, abs=1e-12)      # exact by construction
    assert info["var_y"] == pytest.approx(exact["var"], abs=info["var_y_conf"])
    assert info["interval"] == "clt-delta-method"


def test_intervals_cover_over_repetitions():
    """95 % CLT intervals: coverage 0.95 +- 0.05 over 120 repetitions of a small design."""
    exact = linear_gaussian_shapley(B3, SIG3, R3)["Sh"]
    space = linear_gaussian_space([0.0, 0.0, 0.0], SIG3, R3)
    hits = np.zeros(3)
    for r in range(120):
        frame, _ = shapley_effects(lambda X: linear_gaussian(X, B3), space, n_outer=300,
                                   seed=100 + r)
        hits += np.abs(frame.Sh.to_numpy() - exact) <= frame.Sh_conf.to_numpy()
    assert np.all(np.abs(hits / 120 - 0.95) <= 0.05), hits / 120


def test_non_gaussian_marginals_through_the_copula():
    """Lognormal inputs, Y = sum b_i log x_i: the same effects as the Gaussian scores.

    Each x_i is a one-to-one function of its score, so the Shapley effects of Y with
    respect to x equal those of the linear Gaussian model in the scores.
    """
    sig = np.array([0.3, 0.1, 0.2])
    disp = tuple(Dispersion(f"x{i}", "lognormal", {"median": 2.0 + i, "sigma_log": s})
                 for i, s in enumerate(sig))
    space = InputSpace(disp, R3)
    exact = linear_gaussian_shapley(B3, sig, R3)["Sh"]
    frame, _ = shapley_effects(lambda X: np.log(X) @ B3, space, n_outer=3000, seed=4)
    assert np.all(np.abs(frame.Sh - exact) <= frame.Sh_conf), (frame.Sh, exact)


def test_independent_inputs_give_sobol_shares():
    frame, _ = shapley_effects(ishigami, ishigami_space(), n_outer=4000, seed=2)
    exact = ishigami_shapley()               # 0.4357, 0.4424, 0.1218
    assert np.all(np.abs(frame.Sh - exact) <= frame.Sh_conf), (frame.Sh, exact)


def test_permutations_above_six_inputs():
    d = 8
    rng = np.random.default_rng(3)
    A = rng.normal(size=(d, d))
    cov = A @ A.T + d * np.eye(d)
    s = np.sqrt(np.diag(cov))
    R = cov / np.outer(s, s)
    b = np.linspace(1.0, -0.5, d)
    exact = linear_gaussian_shapley(b, s, R)["Sh"]
    space = linear_gaussian_space(np.zeros(d), s, R)
    design = shapley_design(space, n_outer=3000, seed=5)
    assert design.method == "permutations" and design.n_rows == 3000 * d * 3
    frame, _ = shapley_analyze(design, linear_gaussian(design.X, b))
    # eight indices at once: 3.2 standard errors (1.65 half-widths) is a simultaneous 99 %
    # bound (Bonferroni); calibration of each interval is tested above
    assert np.all(np.abs(frame.Sh - exact) <= 1.65 * frame.Sh_conf), (frame.Sh, exact)
    assert frame.Sh.sum() == pytest.approx(1.0, abs=1e-12)


def test_design_is_reproducible_and_outputs_must_match_it():
    space = linear_gaussian_space([0, 0, 0], SIG3, R3)
    a, b = shapley_design(space, 50, seed=1), shapley_design(space, 50, seed=1)
    np.testing.assert_array_equal(a.X, b.X)
    assert a.n_rows == 50 * 7 * 3                    # 2^3 - 1 sets, 3 inner draws each
    with pytest.raises(ValueError, match="Y has 1049 values, the design has 1050 rows"):
        shapley_analyze(a, np.zeros(a.n_rows - 1))


def test_sobol_engines_refuse_a_correlated_space():
    space = linear_gaussian_space([0, 0, 0], SIG3, R3)
    msg = r"'x1' and 'x2' \(rho = 0.5\), 'x1' and 'x3' \(rho = -0.3\).*Shapley"
    with pytest.raises(ValueError, match=msg):
        saltelli_design(space, 64, seed=0)
    with pytest.raises(ValueError, match="saltelli_indices|saltelli_design"):
        saltelli_indices(lambda X: X[:, 0], space, 64)
    with pytest.raises(ValueError, match="saltelli_analyze: .*'x2' and 'x3'"):
        saltelli_analyze(space, np.zeros(64 * 5))
    with pytest.raises(ValueError, match="pce_indices: .*Shapley"):
        pce_indices(space, np.random.default_rng(0).random((200, 3)), np.zeros(200))
    # an identity correlation matrix is no correlation: accepted
    indep = InputSpace(space.dispersions, np.eye(3))
    U, X = saltelli_design(indep, 64, seed=0)
    assert isinstance(saltelli_analyze(indep, X[:, 0], N=64)[0], pd.DataFrame)


@pytest.mark.parametrize("method", ["exact", "permutations"])
def test_zero_spread_input_is_left_out_of_the_copula(method):
    """Y = X1 + X2 + X3 with X2 constant and correlated with X1 and X3 in the copula: X2's
    effect is 0, and X1, X3 share the variance as the two-input linear Gaussian model of
    their own correlation does (0.5 / 0 / 0.5 for equal spreads, by symmetry; 0.2798 /
    0 / 0.7202 for spreads 1 and 2, the two-input formula checked above)."""
    R = np.array([[1.0, 0.5, 0.3], [0.5, 1.0, 0.4], [0.3, 0.4, 1.0]])
    for s3 in (1.0, 2.0):
        disp = (Dispersion("x1", "normal", {"mean": 0.0, "std": 1.0}),
                Dispersion("x2", "normal", {"mean": 2.0, "std": 0.0}),
                Dispersion("x3", "normal", {"mean": 0.0, "std": s3}))
        pair = linear_gaussian_shapley([1, 1], [1.0, s3], R[np.ix_([0, 2], [0, 2])])["Sh"]
        frame, info = shapley_effects(lambda X: X.sum(axis=1), InputSpace(disp, R),
                                      n_outer=2000, seed=3, method=method)
        assert frame.Sh["x2"] == 0.0 and frame.Sh_conf["x2"] == 0.0
        err = np.abs(frame.Sh[["x1", "x3"]].to_numpy() - pair)
        assert np.all(err <= frame.Sh_conf[["x1", "x3"]].to_numpy()), (s3, err)
        assert any("x2: no spread" in n for n in info["notes"])


def _independent(d):
    return InputSpace(tuple(Dispersion(f"x{i}", "normal", {"mean": 0.0, "std": 1.0})
                            for i in range(d)))


def test_the_estimate_is_the_documented_formula():
    """Two inputs: the three cells {x0}, {x1}, {x0, x1} and their Shapley weights
    (+1/2 for a set holding the input alone or with the other, -1/2 for the other's set),
    the per-outer variances (ddof 1), the share mean(phi) / mean(v) and its delta-method
    half-width z sd(psi) / sqrt(n), psi = (phi - S v) / mean(v)."""
    design = shapley_design(_independent(2), n_outer=40, n_inner=4, seed=1, method="exact")
    assert design.subsets == ((0,), (1,), (0, 1)) and design.rows_per_outer() == 12
    y = design.X[:, 0] + 2 * design.X[:, 1] + design.X[:, 0] * design.X[:, 1]
    frame, info = shapley_analyze(design, y, conf=0.9)
    V = y.reshape(40, 3, 4).var(axis=2, ddof=1)
    W = np.array([[0.5, -0.5, 0.5], [-0.5, 0.5, 0.5]])
    phi, v = V @ W.T, V[:, 2]
    share = phi.mean(axis=0) / v.mean()
    psi = (phi - share * v[:, None]) / v.mean()
    z = 1.6448536269514722                  # z_0.95: a two-sided level of 90 %
    np.testing.assert_allclose(frame.Sh, share, rtol=1e-12)
    np.testing.assert_allclose(frame.Sh_var, phi.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(frame.Sh_conf, z * psi.std(axis=0, ddof=1) / np.sqrt(40),
                               rtol=1e-12)
    assert info["var_y"] == pytest.approx(v.mean(), rel=1e-12)
    assert info["var_y_conf"] == pytest.approx(z * v.std(ddof=1) / np.sqrt(40), rel=1e-12)
    assert (info["n_outer"], info["n_inner"], info["n_rows"]) == (40, 4, 480)


def test_permutation_cells_hold_their_inputs_on_the_copula():
    """In cell 0 of an ordering only its first input is redrawn: the held ones keep the
    base point's scores, the same in every inner draw, jointly N(0, R)."""
    space = linear_gaussian_space([0, 0, 0], [1, 1, 1], R3)
    design = shapley_design(space, n_outer=3000, n_inner=3, seed=2, method="permutations")
    Z = design.Z.reshape(3000, 3, 3, 3)                         # outer, cell, inner, input
    first = design.perms[:, 0]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        held = (first != i) & (first != j)
        zi, zj = Z[held, 0, :, i], Z[held, 0, :, j]
        assert np.all(zi == zi[:, :1]) and np.all(zj == zj[:, :1])
        assert np.corrcoef(zi[:, 0], zj[:, 0])[0, 1] == pytest.approx(R3[i, j], abs=0.08)
    # the last cell redraws every input: its rows are the joint law again
    last = Z[:, 2].reshape(-1, 3)
    np.testing.assert_allclose(np.corrcoef(last.T), R3, atol=0.05)


def test_design_sizes_methods_and_defaults():
    design = shapley_design(_independent(3))
    assert (design.n_outer, design.n_inner, design.seed, design.method) == \
        (1000, 3, 0, "exact")
    assert shapley_design(_independent(6), n_outer=10).method == "exact"      # d <= 6
    assert shapley_design(_independent(7), n_outer=10).method == "permutations"
    small = shapley_design(_independent(2), n_outer=10, n_inner=2)
    assert small.n_rows == 10 * 3 * 2 == len(small.X)
    perm = shapley_design(_independent(4), n_outer=10, n_inner=2, method="permutations")
    assert perm.n_cells == 4 and perm.n_rows == 80 == len(perm.X)
    for kw, match in (({"n_outer": 9}, "n_outer=9"), ({"n_inner": 1}, "n_inner=1"),
                      ({"method": "sobol"}, "method = 'sobol'")):
        with pytest.raises(ValueError, match=match):
            shapley_design(_independent(2), **kw)
    fixed = InputSpace((Dispersion("a", "normal", {"mean": 1.0, "std": 0.0}),))
    with pytest.raises(ValueError, match="no input of \\['a'\\] has spread"):
        shapley_design(fixed, n_outer=10)


def test_weights_give_an_additive_game_its_own_values():
    # c(J) = sum of a_j over J: each input's Shapley value is a_i, and the weights of the
    # full set's cost add up to 1 (efficiency); checked up to d = 5
    for d in range(1, 6):
        subsets, W = shapley_weights(d)
        assert len(subsets) == 2**d - 1 and subsets[-1] == tuple(range(d))
        a = np.arange(1.0, d + 1)
        c = np.array([a[list(J)].sum() for J in subsets])
        np.testing.assert_allclose(W @ c, a, rtol=1e-12)
        np.testing.assert_allclose(W.sum(axis=0)[-1], 1.0, rtol=1e-12)


def test_notes_of_wide_intervals_and_failed_samples():
    space = _independent(2)
    frame, info = shapley_effects(lambda X: X[:, 0] + X[:, 1], space)      # the defaults
    assert info["design"].n_outer == 1000 and info["design"].seed == 0
    assert info["n_inner"] == 3
    again, _ = shapley_analyze(info["design"], info["design"].X.sum(axis=1), conf=0.95)
    np.testing.assert_array_equal(frame.to_numpy(), again.to_numpy())
    assert not any("exceed 0.1" in n for n in info["notes"])
    wide, info = shapley_effects(lambda X: X[:, 0] * X[:, 1], space, n_outer=40, seed=1)
    assert 0.1 < wide.Sh_conf.max() < 1.0
    assert "some Shapley half-widths exceed 0.1: increase n_outer" in info["notes"]
    design = shapley_design(space, n_outer=10, seed=1)
    y = design.X[:, 0].copy()
    y[3] = np.nan                                   # one outer sample of 10: left out
    frame, info = shapley_analyze(design, y)
    assert frame.Sh.notna().all() and info["n_outer_used"] == 9 and info["notes"][0] == (
        "1 failed samples: Shapley effects on the 9 of 10 outer samples whose every row "
        "succeeded (1 left out): those of the response where it did not fail")
    y[-1] = np.nan                                  # two of 10: past the 10 % allowed
    frame, info = shapley_analyze(design, y)
    assert frame.isna().all().all() and info["notes"] == [
        "2 failed samples: 8 of 10 outer samples have every row (at most 10% may be left "
        "out); Shapley effects not computed"]


@pytest.mark.parametrize("method", ["exact", "permutations"])
def test_outer_samples_with_a_failed_row_are_left_out(method):
    # the estimate with failed rows is the estimate on the design of the other outer
    # samples alone (exactly), and stays within its intervals of the closed form
    from dataclasses import replace

    exact = linear_gaussian_shapley(B3, SIG3, R3)
    space = linear_gaussian_space([1.0, -2.0, 3.0], SIG3, R3)
    design = shapley_design(space, n_outer=3000, seed=5, method=method)
    y = linear_gaussian(design.X, B3)
    rng = np.random.default_rng(0)
    bad = rng.choice(design.n_outer, 150, replace=False)           # 5 % of the outer
    per = design.n_cells * design.n_inner
    y_bad = y.copy()
    y_bad[bad * per + rng.integers(0, per, bad.size)] = np.nan     # one row of each
    frame, info = shapley_analyze(design, y_bad)
    keep = np.setdiff1d(np.arange(design.n_outer), bad)
    rows = (keep[:, None] * per + np.arange(per)).ravel()
    sub = replace(design, n_outer=keep.size, X=design.X[rows], Z=design.Z[rows],
                  perms=None if design.perms is None else design.perms[keep])
    ref, _ = shapley_analyze(sub, y[rows])
    pd.testing.assert_frame_equal(frame, ref, rtol=1e-12, atol=1e-15)
    assert info["n_outer_used"] == 2850 and "150 left out" in info["notes"][0]
    err = np.abs(frame.Sh.to_numpy() - exact["Sh"])
    assert np.all(err <= frame.Sh_conf.to_numpy()), (err, frame.Sh_conf.to_numpy())

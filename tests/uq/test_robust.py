"""Robust optimization on a synthetic problem with a known robust optimum."""
import numpy as np
import pytest
from scipy import stats
from scipy.optimize import minimize_scalar

from robustqual.uq.robust import ERROR_KEY, RobustProblem, smooth_within


NAMES = ("r1", "r2", "r3")


def _synthetic(n=4000, sigma=(1.0, 0.6), seed=0):
    # responses r1 = x + e1, r2 = 2 (x - 1) + e2, r3 = 0, e ~ N(0, sigma): P(all within b)
    # = P(|x + e1| <= b) P(|2(x-1) + e2| <= b), maximized where both windows overlap best
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n, 2)) * sigma        # common random numbers

    def responses(X):
        x = X[:, :1]
        return {"r1": x + e[:, 0], "r2": 2 * (x - 1) + e[:, 1], "r3": np.zeros((len(X), n))}
    return responses


def _exact(b, sigma=(1.0, 0.6)):
    def p(x):
        n = stats.norm
        p1 = n.cdf((b - x) / sigma[0]) - n.cdf((-b - x) / sigma[0])
        m = 2 * (x - 1)
        p2 = n.cdf((b - m) / sigma[1]) - n.cdf((-b - m) / sigma[1])
        return p1 * p2
    r = minimize_scalar(lambda x: -p(x), bounds=(-3, 3), method="bounded",
                        options={"xatol": 1e-10})
    return r.x, p(r.x)


def test_finds_the_known_robust_optimum():
    b = 1.5
    x_star, p_star = _exact(b)
    prob = RobustProblem(_synthetic(), [(-3.0, 3.0)], NAMES, "max_p_all", band=b,
                         smoothing=0.05)
    r = prob.optimize(seed=1, n_global=32, n_starts=2)
    assert r.x[0] == pytest.approx(x_star, abs=0.03)
    counted = prob.counted(prob.responses(r.x[None]))
    assert counted["p_all_within"][0] == pytest.approx(p_star, abs=0.02)   # 4000 samples


def test_common_random_numbers_make_repeats_identical():
    prob = RobustProblem(_synthetic(), [(-3.0, 3.0)], NAMES, "max_p_all", band=1.5)
    X = np.array([[0.3], [0.3], [0.7]])
    f, _, _ = prob.batch_fun(X)
    assert f[0] == f[1] != f[2]
    f2, _, _ = prob.batch_fun(X)
    np.testing.assert_array_equal(f, f2)


def test_smooth_indicator_tends_to_the_count():
    r = np.array([-12.0, -9.0, 0.0, 9.0, 12.0])
    np.testing.assert_allclose(smooth_within(r, 10.0, 1e-3), [0, 1, 1, 1, 0], atol=1e-12)


def test_chance_constrained_formulation_on_named_responses():
    # min P(|r1| > b) s.t. P(|r2| > b) <= 0.05: r2 = 2 (x - 1) + e2 (sd 0.6) needs x near 1,
    # which costs r1; the counted constraint holds at the answer (within the smoothing)
    b = 1.5
    prob = RobustProblem(_synthetic(), [(-3.0, 3.0)], NAMES, "min_p_peak", band=b,
                         smoothing=0.05, chance={"r2": 0.05})
    r = prob.optimize(seed=1, n_global=32, n_starts=2)
    assert r.feasible
    p_r2 = 1 - (stats.norm.cdf((b - 2 * (r.x[0] - 1)) / 0.6)
                - stats.norm.cdf((-b - 2 * (r.x[0] - 1)) / 0.6))
    assert p_r2 <= 0.05 + 0.01                      # analytic, at the optimizer's answer
    counted = prob.counted(prob.responses(r.x[None]))
    assert set(counted) == {"p_out_r1", "p_out_r2", "p_out_r3", "p_all_within", "n_failed"}


def test_unknown_formulation_and_names():
    with pytest.raises(ValueError, match="formulation 'best'"):
        RobustProblem(_synthetic(10), [(0, 1)], NAMES, "best")
    with pytest.raises(ValueError, match=r"responses \['dFp_max_pct'\] are not among"):
        RobustProblem(_synthetic(10), [(0, 1)], NAMES, "min_p_peak",
                      chance={"dFp_max_pct": 0.1})


def _fixed(R):
    """A responses callable that returns the same arrays for any designs (k = rows of X)."""
    return lambda X: {k: np.repeat(np.asarray(v, float)[None], len(X), axis=0)
                      for k, v in R.items()}


def test_counted_probabilities_by_hand():
    # band 10: |r| <= 10 is within (10 itself included); NaN is a failed sample and a miss
    R = {"r1": [0.0, 10.0, -10.5, np.nan], "r2": [5.0, 5.0, 5.0, 5.0]}
    prob = RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"))
    c = prob.counted(prob.responses(np.zeros((1, 1))))
    assert c["p_out_r1"][0] == pytest.approx(0.5) and c["p_out_r2"][0] == pytest.approx(0.25)
    assert c["p_all_within"][0] == pytest.approx(0.5) and c["n_failed"][0] == 1
    # two designs at once: one value per design (a failed sample misses every response)
    two = prob.counted({"r1": np.array([[0.0, 20.0], [0.0, 0.0]]),
                        "r2": np.array([[np.nan, 0.0], [0.0, 0.0]])})
    assert two["p_all_within"].tolist() == [0.0, 1.0] and two["n_failed"].tolist() == [1, 0]
    assert two["p_out_r1"].tolist() == [1.0, 0.0] and two["p_out_r2"].tolist() == [0.5, 0.0]
    assert (prob.band, prob.smoothing, prob.k) == (10.0, 1.0, 1.0)      # the defaults


def test_smoothed_objectives_by_hand():
    R = {"r1": [0.0, 3.0, np.nan], "r2": [1.0, -2.0, 0.5]}
    X = np.zeros((1, 1))
    w1 = np.r_[smooth_within(np.array([0.0, 3.0]), 2.0, 0.5), 0.0]      # NaN: 0
    w2 = smooth_within(np.array([1.0, -2.0, 0.5]), 2.0, 0.5)
    p = RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"), "max_p_all", band=2.0,
                      smoothing=0.5)
    f, eq, ineq = p.batch_fun(X)
    assert f[0] == pytest.approx(-np.mean(w1 * w2), rel=1e-12) and eq.shape == ineq.shape \
        == (1, 0)
    p = RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"), "min_p_peak", band=2.0,
                      smoothing=0.5, chance={"r2": 0.1})
    f, eq, ineq = p.batch_fun(X)
    assert f[0] == pytest.approx(1 - np.mean(w1), rel=1e-12)
    assert ineq[0, 0] == pytest.approx(0.1 - (1 - np.mean(w2)), rel=1e-12)
    assert RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"), "min_p_peak").batch_fun(X)[2] \
        .shape == (1, 0)


def test_mean_std_formulation_by_hand():
    # f = mean + k std of the error; eq = E[primary] / 100; each mean_within response r
    # gives band / 100 - E[r] / 100 >= 0 and band / 100 + E[r] / 100 >= 0
    R = {"r1": [2.0, 4.0], "r2": [-30.0, 10.0], ERROR_KEY: [1.0, 5.0]}
    p = RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"), "mean_std", band=10.0, k=2.0,
                      mean_within=("r2",))
    f, eq, ineq = p.batch_fun(np.zeros((1, 1)))
    assert f[0] == pytest.approx(3.0 + 2.0 * 2.0) and eq[0, 0] == pytest.approx(0.03)
    np.testing.assert_allclose(ineq[0], [0.1 + 0.1, 0.1 - 0.1], atol=1e-15)
    R[ERROR_KEY] = [1.0, np.nan]
    assert np.isnan(p.batch_fun(np.zeros((1, 1)))[0][0])         # a failed sample: no f
    none = RobustProblem(_fixed(R), [(0, 1)], ("r1",), "mean_std")
    assert none.batch_fun(np.zeros((1, 1)))[2].shape == (1, 0)


def test_smooth_indicator_values():
    # logistic of (band - sqrt(r^2 + w^2)) / w
    r = np.array([0.0, 1.0, 2.5])
    ref = 1 / (1 + np.exp(-(2.0 - np.sqrt(r**2 + 0.25)) / 0.5))
    np.testing.assert_allclose(smooth_within(r, 2.0, 0.5), ref, rtol=1e-12)


def test_excluded_failures_leave_the_counted_and_smoothed_probabilities():
    # failed_samples = "exclude": the design's probabilities are over its 3 good samples
    R = {"r1": [0.0, 10.0, -10.5, np.nan], "r2": [5.0, 5.0, 5.0, 5.0]}
    prob = RobustProblem(_fixed(R), [(0, 1)], ("r1", "r2"), failed="exclude")
    c = prob.counted(prob.responses(np.zeros((1, 1))))
    assert c["p_all_within"][0] == pytest.approx(2 / 3) and c["n_failed"][0] == 1
    assert c["p_out_r1"][0] == pytest.approx(1 / 3) and c["p_out_r2"][0] == pytest.approx(0.0)
    every = prob.counted({"r1": np.full((1, 2), np.nan), "r2": np.zeros((1, 2))})
    assert np.isnan(every["p_all_within"][0])                  # nothing left to judge by
    S = {"r1": [0.0, 3.0, np.nan], "r2": [1.0, -2.0, 0.5]}
    w1 = smooth_within(np.array([0.0, 3.0]), 2.0, 0.5)
    w2 = smooth_within(np.array([1.0, -2.0]), 2.0, 0.5)
    p = RobustProblem(_fixed(S), [(0, 1)], ("r1", "r2"), "max_p_all", band=2.0,
                      smoothing=0.5, failed="exclude")
    assert p.batch_fun(np.zeros((1, 1)))[0][0] == pytest.approx(-np.mean(w1 * w2), rel=1e-12)
    p = RobustProblem(_fixed(S), [(0, 1)], ("r1", "r2"), "min_p_peak", band=2.0,
                      smoothing=0.5, chance={"r2": 0.1}, failed="exclude")
    f, _, ineq = p.batch_fun(np.zeros((1, 1)))
    assert f[0] == pytest.approx(1 - np.mean(w1), rel=1e-12)
    assert ineq[0, 0] == pytest.approx(0.1 - (1 - np.mean(w2)), rel=1e-12)
    gone = RobustProblem(_fixed({"r1": [np.nan], "r2": [np.nan]}), [(0, 1)], ("r1", "r2"),
                         failed="exclude")
    assert gone.batch_fun(np.zeros((1, 1)))[0][0] == 0.0       # the worst, never NaN
    with pytest.raises(ValueError, match="expected 'miss' or 'exclude'"):
        RobustProblem(_fixed(S), [(0, 1)], ("r1", "r2"), failed="drop")

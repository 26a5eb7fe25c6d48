"""The multistart optimizer on synthetic problems with known optima."""
import numpy as np
import pytest

from robustqual.numerics.multistart import multistart_minimize


def test_finds_the_known_constrained_optimum_of_a_multimodal_problem():
    # a two-well objective f = min((x+1.5)^2 + y^2, (x-1.5)^2 + y^2 + 0.5), with the
    # equality x + y = 1 and the inequality y <= 2. On the line y = 1 - x the left well's
    # minimum is at x = -0.25 (f = 3.125), the right well's at x = 1.25
    # (f = 0.0625 + 0.0625 + 0.5 = 0.625): the global optimum is (1.25, -0.25)
    def fun(X):
        x, y = X[:, 0], X[:, 1]
        f = np.minimum((x + 1.5) ** 2 + y**2, (x - 1.5) ** 2 + y**2 + 0.5)
        return f, (x + y - 1.0)[:, None], (2.0 - y)[:, None]

    r = multistart_minimize(fun, [(-3, 3), (-3, 3)], seed=3, eq_tol=1e-8)
    assert r.feasible
    np.testing.assert_allclose(r.x, [1.25, -0.25], atol=1e-4)
    assert r.objective == pytest.approx(0.625, abs=1e-7)
    assert abs(r.eq[0]) < 1e-8


def test_active_inequality():
    # minimize x^2 + y^2 subject to x + 2y >= 2: optimum (0.4, 0.8), f = 0.8
    def fun(X):
        return (X**2).sum(axis=1), np.zeros((len(X), 0)), (X[:, 0] + 2 * X[:, 1] - 2)[:, None]

    r = multistart_minimize(fun, [(-2, 2), (-2, 2)], seed=1)
    np.testing.assert_allclose(r.x, [0.4, 0.8], atol=1e-4)
    assert r.ineq[0] == pytest.approx(0.0, abs=1e-7)


def test_infeasible_bounds_say_so():
    def fun(X):
        return X[:, 0] ** 2, (X[:, 0] - 5.0)[:, None], np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-1, 1)], seed=0)
    assert not r.feasible
    assert "no feasible point" in r.message and r.violation == pytest.approx(4.0, abs=1e-6)


def test_inverted_bounds_rejected():
    with pytest.raises(ValueError, match="lower 2 must be below upper 1"):
        multistart_minimize(lambda X: (X[:, 0], X[:, :0], X[:, :0]), [(2.0, 1.0)])


def test_counts_batched_calls_and_extra_starts():
    # one call for the global stage, then a one-point call per new SLSQP point and a
    # d-point call (d = 1 here) for the Jacobian of each iterate; an extra start at the
    # optimum (x = 0.3) adds a run that ends there
    calls = []

    def fun(X):
        calls.append(len(X))
        return (X[:, 0] - 0.3) ** 2, np.zeros((len(X), 0)), np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-1.0, 1.0)], n_global=8, n_starts=1, seed=2,
                            starts=[[0.3]])
    assert calls[0] == 8 and set(calls[1:]) == {1}
    assert r.n_calls == len(calls) and r.n_points == sum(calls)
    assert len(r.runs) == 2 and r.x[0] == pytest.approx(0.3, abs=1e-6)


def test_line_search_points_cost_one_point_and_iterates_d_more():
    # d = 2: a point's values come alone (1 point), its Jacobian from the 2 shifted points,
    # and only the points where SLSQP asks for a gradient get them
    calls = []

    def fun(X):
        calls.append(len(X))
        f = (X[:, 0] - 0.3) ** 2 + 10 * (X[:, 1] - X[:, 0] ** 2) ** 2
        return f, np.zeros((len(X), 0)), np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-1.0, 1.0), (-1.0, 1.0)], n_global=8, n_starts=1, seed=2)
    local = calls[1:]
    assert set(local) == {1, 2} and local.count(1) > local.count(2)   # line searches
    assert r.runs[0].nit <= local.count(2) <= local.count(1)
    assert r.x == pytest.approx([0.3, 0.09], abs=1e-4)


def test_failed_evaluations_are_never_called_converged():
    # the global stage evaluates (a quadratic), every later call fails (NaN): each local
    # run ends at a point without a finite objective, so the result is "failed" -- the
    # old code replaced the failed value by 1e3 and reported "converged"
    calls = []

    def fun(X):
        calls.append(len(X))
        f = (X**2).sum(axis=1) if len(calls) == 1 else np.full(len(X), np.nan)
        return f, np.zeros((len(X), 0)), np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-2, 2), (-2, 2)], seed=1, n_global=16, n_starts=2)
    assert r.status == "failed" and not r.feasible
    assert r.message.startswith("failed: none of the 2 local runs ended at a finite design")
    assert all(not np.isfinite(run.objective) for run in r.runs)


def test_statuses_converged_and_infeasible():
    def fun(X):       # x^2 + y^2 with x + y = 5 unreachable within [-1, 1]^2
        return (X**2).sum(axis=1), (X.sum(axis=1) - 5.0)[:, None], np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-1, 1), (-1, 1)], seed=1, n_global=16, n_starts=1)
    assert r.status == "infeasible" and "no feasible point" in r.message
    ok = multistart_minimize(lambda X: ((X**2).sum(axis=1), np.zeros((len(X), 0)),
                                        np.zeros((len(X), 0))), [(-1, 1)] * 2, seed=1,
                             n_global=16, n_starts=1)
    assert ok.status == "converged" and ok.feasible


@pytest.mark.parametrize("bounds, msg", [([(0, np.inf), (0, 1)], "expected finite"),
                                         ([(0, 1), (np.nan, 1)], "expected finite"),
                                         ([(1, 0), (0, 1)], "must be below upper")])
def test_bounds_must_be_finite_and_ordered(bounds, msg):
    with pytest.raises(ValueError, match=msg):
        multistart_minimize(lambda X: (X[:, 0], np.zeros((len(X), 0)),
                                       np.zeros((len(X), 0))), bounds)


def test_every_evaluated_point_is_kept_with_its_feasibility():
    # minimize x^2 subject to x >= 0.5 on [-1, 1]: every point of every call is returned,
    # in the caller's units, feasible exactly where x >= 0.5 - 1e-6 (ineq_tol)
    seen = []

    def fun(X):
        seen.append(X.copy())
        return X[:, 0] ** 2, np.zeros((len(X), 0)), (X[:, 0] - 0.5)[:, None]

    r = multistart_minimize(fun, [(-1.0, 1.0)], n_global=16, n_starts=2, seed=4)
    X, f, ok = r.evaluated
    np.testing.assert_array_equal(X, np.concatenate(seen))
    np.testing.assert_array_equal(f, X[:, 0] ** 2)
    np.testing.assert_array_equal(ok, X[:, 0] >= 0.5 - 1e-6)
    assert len(f) == r.n_points and ok.any() and not ok.all()


def test_a_looser_ftol_stops_sooner():
    # a curved valley with its minimum at (0.3, 0.09): SLSQP stops on the change of f, so
    # each looser ftol takes fewer iterations and ends farther from the minimum
    def fun(X):
        x, y = X[:, 0], X[:, 1]
        return (x - 0.3) ** 2 + 10 * (y - x**2) ** 2, np.zeros((len(X), 0)), np.zeros((len(X), 0))

    r = {t: multistart_minimize(fun, [(-1.0, 1.0), (-1.0, 1.0)], n_global=8, n_starts=1,
                                seed=2, ftol=t) for t in (1e-2, 1e-4, 1e-12)}
    nit = [r[t].runs[0].nit for t in (1e-2, 1e-4, 1e-12)]
    err = [np.linalg.norm(r[t].x - [0.3, 0.09]) for t in (1e-2, 1e-4, 1e-12)]
    assert nit[0] < nit[1] < nit[2]
    assert err[0] > err[1] > err[2] and err[2] < 1e-3 < err[1]


def test_a_run_stopped_by_its_iteration_limit_is_not_called_converged():
    # the Rosenbrock valley: SLSQP needs tens of iterations from (-1.5, 2); one is too few
    def fun(X):
        x, y = X[:, 0], X[:, 1]
        return (1 - x) ** 2 + 100 * (y - x**2) ** 2, np.zeros((len(X), 0)), \
            np.zeros((len(X), 0))

    r = multistart_minimize(fun, [(-2, 2), (-1, 3)], n_starts=1, starts=[[-1.5, 2.0]],
                            maxiter=1)
    assert r.feasible and r.status == "stopped"
    assert "did not converge" in r.message and "after 1 iterations" in r.message
    assert "local runs converged" in r.message
    r = multistart_minimize(fun, [(-2, 2), (-1, 3)], n_starts=1, starts=[[-1.5, 2.0]],
                            maxiter=500, fd_step=1e-7)
    assert r.status == "converged"
    # the minimum is (1, 1); the forward-difference gradient sets how close SLSQP gets
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-3)


def test_a_search_reports_its_progress_inside_search_progress():
    from robustqual.numerics.multistart import search_progress

    def fun(X):
        return np.sum((X - 0.3) ** 2, axis=1), np.zeros((len(X), 0)), np.zeros((len(X), 0))

    heard = []
    with search_progress(lambda n, best: heard.append((n, best))):
        r = multistart_minimize(fun, [(-1, 1), (-1, 1)], n_global=16, n_starts=1)
    assert heard and heard[0][0] == 16                     # the global stage first
    assert [n for n, _ in heard] == sorted(n for n, _ in heard)
    best = [b for _, b in heard]
    assert all(b2 <= b1 for b1, b2 in zip(best, best[1:], strict=False))   # never worse
    assert best[-1] == pytest.approx(r.objective, abs=1e-12)
    heard.clear()
    multistart_minimize(fun, [(-1, 1), (-1, 1)], n_global=16, n_starts=1)
    assert heard == []                                     # outside the block: silent


def test_a_local_run_never_ends_worse_than_its_start():
    # a narrow well at the start (x = 0.3): the forward difference there points uphill
    # out of it, SLSQP steps away and ends in the smooth bowl (f >= 0), worse than -1
    def fun(X):
        x = X[:, 0]
        f = np.where(np.abs(x - 0.3) < 1e-7, -1.0, (x - 0.9) ** 2)
        return f, X[:, :0], X[:, :0]

    r = multistart_minimize(fun, [(0.0, 1.0)], n_global=4, n_starts=1, seed=0,
                            starts=[[0.3]])
    kept = [run for run in r.runs if run.x0[0] == pytest.approx(0.3)][0]
    assert kept.objective == -1.0 and kept.x[0] == pytest.approx(0.3, abs=1e-12)
    assert "the start is kept" in kept.message
    assert r.objective == -1.0
    others = [run for run in r.runs if run is not kept]
    assert all("the start is kept" not in run.message for run in others)

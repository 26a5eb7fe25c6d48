"""Steps on the drag tables' linear pieces: no step crosses a kink (sim/pieces.py)."""
import numpy as np
import pytest

from robustqual.bench import dispersed_earth_tests
from robustqual.sim import slots as L
from robustqual.sim.engine import simulate
from robustqual.sim.physics import drag_coefficient, drag_on_piece
from robustqual.sim.pieces import enter_neighbour, set_piece
from robustqual.sim.reference import mach_point, simulate_reference
from robustqual.studies.scenarios import earth_test_inputs

# paper_fit's parachute C_D0 breakpoints (robustqual/data/dgb_cd0_paper_fit.csv); its
# slope changes at all of them but 0.9, where 0.6-0.9 and 0.9-1.2 are on one line
KINKS = [0.6, 1.2, 1.5, 2.0, 2.5, 3.0, 3.5]


@pytest.fixture(scope="module")
def T(earth_env):
    return L.pack_environment(earth_env)


def test_the_kinks_are_the_slope_changes_of_the_table(T):
    off, n = int(T[L.T_KINKS]), int(T[L.T_KINKS_N])
    np.testing.assert_allclose(T[off:off + n], KINKS, atol=1e-12)


def test_a_piece_is_the_table_inside_its_cell_and_its_straight_line_beyond(T):
    i = int(round((2.2 - T[L.T_CDP]) * T[L.T_CDP + 1]))       # a cell of the 2.0-2.5 piece
    for m in np.linspace(2.2, 2.21, 7)[:-1]:                    # inside the cell: bit for bit
        assert drag_on_piece(m, T, L.T_CDP, i) == drag_coefficient(m, T, L.T_CDP)
    # beyond it, the line through the breakpoints (2.0, 0.559) and (2.5, 0.351)
    for m in (1.8, 2.0, 2.45, 2.7):
        cd, inside = drag_on_piece(m, T, L.T_CDP, i)
        assert inside
        assert cd == pytest.approx(0.559 + (0.351 - 0.559) / 0.5 * (m - 2.0), abs=1e-12)
    assert not drag_on_piece(4.5, T, L.T_CDP, i)[1]            # off the table, flagged


def _piece(w):
    return w[L.S_PIECE_LO], w[L.S_PIECE_HI]


def test_set_piece_and_its_neighbours(T):
    w = np.zeros(L.N_WORK)
    set_piece(w, 2.2, T)
    assert w[L.S_PIECE] == 1.0 and _piece(w) == pytest.approx((2.0, 2.5))
    set_piece(w, 2.5, T)                      # a kink belongs to the piece above it
    assert _piece(w) == pytest.approx((2.5, 3.0))
    enter_neighbour(w, True, T)
    assert _piece(w) == pytest.approx((2.0, 2.5))
    assert w[L.S_CELL_P] == int(round((2.25 - T[L.T_CDP]) * T[L.T_CDP + 1]))
    enter_neighbour(w, False, T)
    enter_neighbour(w, False, T)
    assert _piece(w) == pytest.approx((3.0, 3.5))
    enter_neighbour(w, False, T)              # the last kink: open above
    assert _piece(w)[0] == pytest.approx(3.5) and _piece(w)[1] == np.inf
    set_piece(w, 0.3, T)
    assert _piece(w)[0] == -np.inf and _piece(w)[1] == pytest.approx(0.6)


def test_no_accepted_step_crosses_a_kink(earth_env):
    res = simulate(dispersed_earth_tests(200), earth_env, history=True)
    assert res.ok.all()
    crossed = 0
    for i in range(len(res)):
        h = res.history.for_sample(i)
        m, ph = h.mach.to_numpy(), h.phase.to_numpy()
        for a, b, same in zip(m[:-1], m[1:], ph[:-1] == ph[1:]):
            lo, hi = min(a, b), max(a, b)
            inside = [k for k in KINKS if lo + 1e-9 < k < hi - 1e-9]
            assert not (same and inside), (i, a, b, inside)
        crossed += sum(np.any(np.abs(m - k) < 1e-9) for k in (2.0, 2.5))
    assert crossed == 2 * len(res)            # each ended a step on Mach 2.5 and 2.0


def test_a_line_stretch_on_a_kink_flies_as_the_reference(earth_env):
    # the engine's Mach number at line stretch exactly on the 3.0 kink or one ulp above:
    # the first step starts on the piece above and must move to the one below
    inp = earth_test_inputs(3000.0, 40e3, -30.0, mach0=3.0, model_set="paper_fit")
    p = L.pack_inputs(inp)[0][0]
    T = L.pack_environment(earth_env)
    y = np.array([inp.v0[0], inp.fpa0[0], inp.h0[0], 0.0, 0.0])
    while mach_point(y, p, T) < 3.0:
        y[0] = np.nextafter(y[0], np.inf)
    assert mach_point(y, p, T) - 3.0 < 1e-15
    inp = earth_test_inputs(3000.0, 40e3, -30.0, mach0=3.0, model_set="paper_fit",
                            v0=y[0])
    res, ref = simulate(inp, earth_env), simulate_reference(inp, earth_env)
    assert res.ok.all()
    for key in ("fp_max", "fp_avg"):
        assert getattr(res, key)[0] == pytest.approx(ref[key][0], rel=1e-6)
    assert res.t_mach15[0] == pytest.approx(ref["t_mach15"][0], abs=1e-5)

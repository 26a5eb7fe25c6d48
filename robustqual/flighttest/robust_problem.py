"""The robust Earth-test problem: design rows times common samples in one batched call."""
from __future__ import annotations

import numpy as np

from ..studies.earth_problem import mars_target
from ..studies.responses import DESIGN_VARIABLES, DT_MACH15, RESPONSES
from ..uq.robust import ERROR_KEY, RobustProblem
from .uncertain import UncertainTest

__all__ = ["EarthRobustProblem", "earth_robust_problem", "minimize_robust"]


class EarthRobustProblem(RobustProblem):
    """Robust test conditions for an :class:`~robustqual.flighttest.uncertain.UncertainTest`.

    The generic problem judges the three Earth-test responses
    (:data:`~robustqual.studies.responses.RESPONSES`, the peak load first); ``mean_std``
    keeps the mean time to Mach 1.5 within the band, as the deterministic problem does.

    Parameters
    ----------
    test : UncertainTest
        Dispersions, model, Mars reference mode.
    samples : ndarray, shape (n, d)
        The common samples of the uncertain inputs (drawn once).
    bounds : dict
        Bounds of ``vehicle_mass_kg``, ``altitude_m``, ``flight_path_angle_deg``.
    **kwargs
        Of :class:`~robustqual.uq.robust.RobustProblem`.
    """

    def __init__(self, test: UncertainTest, samples, bounds: dict, formulation="max_p_all",
                 **kwargs):
        self.test = test
        self.samples = np.asarray(samples, float)
        self.reference = None
        if formulation == "mean_std":
            tg = mars_target(test.fpa_mars_deg, test.model, model_set=test.model_set,
                             constants=test.constants)
            self.reference = tg.reference
            self._norm = tg.fp_max**2 * tg.t_mach15
        kwargs.setdefault("mean_within", (DT_MACH15,))
        super().__init__(self._responses, [bounds[k] for k in DESIGN_VARIABLES], RESPONSES,
                         formulation, **kwargs)

    def frame(self, designs):
        """Sample responses of every design (rows: design-major) as a DataFrame."""
        designs = np.atleast_2d(np.asarray(designs, float))
        k, n = designs.shape[0], self.samples.shape[0]
        X = np.tile(self.samples, (k, 1))
        D = np.repeat(designs, n, axis=0)
        return self.test.evaluate(X, designs=D, reference_load=self.reference)

    def _responses(self, designs):
        designs = np.atleast_2d(np.asarray(designs, float))
        k, n = designs.shape[0], self.samples.shape[0]
        df = self.frame(designs)
        out = {r: df[r].to_numpy().reshape(k, n) for r in RESPONSES}
        if self.reference is not None:
            out[ERROR_KEY] = df["load_error_N2s"].to_numpy().reshape(k, n) / self._norm
        return out


def earth_robust_problem(spec, rb, bounds: dict):
    """The robust problem of a run (``spec``: a RunSpec) under ``[robust]`` settings
    ``rb``, on its common samples (drawn from ``rb.seed``); returns ``(test, problem)``."""
    from ..uq.sampling import sample_unit

    test = spec.test()
    U = sample_unit(rb.sampling, rb.n_samples, test.space.d, rb.seed)
    prob = EarthRobustProblem(test, test.space.transform(U),
                              {k: tuple(v) for k, v in bounds.items()}, rb.formulation,
                              band=spec.settings.band_pct, smoothing=rb.smoothing_pct, k=rb.k,
                              chance={DT_MACH15: rb.p_max_dt_mach15},
                              failed=spec.settings.failed_samples)
    return test, prob


def minimize_robust(prob, rb, starts, bounds: dict):
    """``prob.optimize`` with the ``[robust]`` budgets and stop, from ``starts`` (k, 3);
    an infeasible search ends in a ValueError naming ``[earth.bounds]``."""
    try:
        return prob.optimize(seed=rb.seed, n_global=rb.n_global, n_starts=rb.n_starts,
                             starts=starts, ftol=rb.ftol)
    except ValueError as exc:
        raise ValueError(f"robust optimization over [earth.bounds] {bounds}: {exc}; check "
                         "the bounds and the dispersions") from None

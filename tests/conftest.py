"""Shared fixtures."""
import numpy as np
import pytest

from robustqual.studies.scenarios import earth_environment, mars_environment


@pytest.fixture(scope="session")
def earth_env():
    return earth_environment("paper_fit")


@pytest.fixture(scope="session")
def mars_env():
    return mars_environment("paper_fit")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def pytest_configure(config):
    """Compile the engine once, before any test (and before pytest-xdist starts its
    workers, which then load it from numba's cache).

    From an empty cache (a fresh clone) this is the ~20 s first-run compile, paid once
    instead of in every worker at the same time; with a warm cache it is the cache's
    load. ``tests/sim/test_first_run.py`` checks the cold path itself, in a subprocess
    with a cache of its own.
    """
    if hasattr(config, "workerinput"):           # an xdist worker: the controller did it
        return
    from robustqual.bench import dispersed_earth_tests
    from robustqual.sim import kernel
    from robustqual.sim.reference import simulate_reference

    if not kernel.is_compiled():
        print("compiling the engine (first run only, ~20 s)", flush=True)
    kernel.warm_up()
    simulate_reference(dispersed_earth_tests(1), earth_environment("paper_fit"))

"""Shared pytest set-up of the railsweep tests: markers and fixtures.

Markers (declared in ``[tool.pytest.ini_options]`` of pyproject.toml):

``slow``
    The test (or a fixture only it and its siblings use) takes about 8 s or more on this 2-core
    machine with a warm Numba cache: real-model sweeps, CLI and driver subprocesses, stores run
    and resumed several times. Plain ``pytest`` runs them; ``pytest -m "not slow"`` skips them,
    the quick loop while developing. Numba compilation alone is no reason to mark a test: with a
    cold cache the first test of a kernel pays it, whichever test that is.
``cluster``
    Needs external services (SLURM, Ray): today tests/sweep/test_cluster_slurm.py, whose
    fixture starts a single-node SLURM with ``ci/slurm/start.sh``. Without the packages the tests
    skip and say why (in CI, ``CI=true``, a SLURM that cannot start fails them).

Fixtures, by the conftest that defines them:

tests/conftest.py (every test)
    ``lsim_reference``: ``(params, ag, dt) -> (u, v, a_abs)``, the linear SDOF response by
    ``scipy.signal.lsim``, a reference independent of our integrator.
tests/models/conftest.py (models only)
    ``sine_run``, ``kink_run``: vehicle A on the stiff structure under a tapered sine, or
    crossing one kink, with the settings of ``workflows/validate_vehicle.py``.
tests/sweep/conftest.py
    ``surrogate``: the small vibration grid on the surrogate model (``surrogate_model:simulate``)
    and helpers on its store: ``run(out, *extra)``, ``one_batch(out)``, ``copy(src, dest)``,
    ``set(out, var, value, where)``, and its ``model``, ``grid`` and ``store`` name.
    ``worker_funcs``: functions and a warmup callable run on the Dask, Ray and SLURM workers,
    shipped by value (``sleepy``, ``flaky``, ``suicidal``, ``peak_drifts``, ``MarkPid``, ...).

Test doubles that the engine loads by name (``"module:function"``), not fixtures:
tests/sweep/surrogate_model.py and tests/sweep/killing_model.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest


def _lsim_reference(params, ag: np.ndarray, dt: float):
    """Linear SDOF relative response by scipy.signal.lsim (independent of our integrator).

    ``params`` is a ``models.structure.StructureParams`` (``feq`` [Hz], ``damping_ratio``).
    Returns the relative displacement [m], relative velocity [m/s] and absolute acceleration
    [m/s^2].
    """
    from scipy import signal

    w0 = 2 * math.pi * params.feq
    c = 2 * params.damping_ratio * w0
    t = np.arange(ag.size) * dt
    a = np.array([[0.0, 1.0], [-(w0**2), -c]])
    b = np.array([[0.0], [-1.0]])
    cmat = np.array([[1.0, 0.0], [0.0, 1.0], [-(w0**2), -c]])
    d = np.array([[0.0], [0.0], [-1.0]])
    _, y, _ = signal.lsim((a, b, cmat, d), ag, t)
    u, v, arel = y[:, 0], y[:, 1], y[:, 2]
    return u, v, arel + ag


@pytest.fixture(scope="session")
def lsim_reference():
    """``(params, ag, dt) -> (u, v, a_abs)``: the linear SDOF response by scipy's lsim."""
    return _lsim_reference


@pytest.fixture(scope="session", autouse=True)
def _private_cost_record(tmp_path_factory):
    """Point the per-machine cost record of ``railsweep run`` (:mod:`sweep.cost`) at a
    session folder, so that the tests' runs never rewrite the user's own record (subprocesses
    inherit it)."""
    import os

    old = os.environ.get("RAILSWEEP_COST_FILE")
    os.environ["RAILSWEEP_COST_FILE"] = str(tmp_path_factory.mktemp("cost") / "cost.json")
    yield
    if old is None:
        os.environ.pop("RAILSWEEP_COST_FILE", None)
    else:
        os.environ["RAILSWEEP_COST_FILE"] = old

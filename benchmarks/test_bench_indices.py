"""Benchmarks of the response-index kernels (run: ``pytest benchmarks --benchmark-enable``).

Target (DESIGN §6 / task brief): the SI value of a 60 s record at 100 Hz costs < 50 ms after
compilation. Each benchmark calls the function once before timing so Numba compilation (or
the on-disk cache load) is excluded.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.indices import response_spectrum, si_value, structure_indices

DT = 0.01  # 100 Hz


@pytest.fixture(scope="module")
def record() -> np.ndarray:
    """Seeded 60 s white noise at 100 Hz [m/s^2] (synthetic; only its length matters here)."""
    return np.random.default_rng(0).standard_normal(6000)


def test_bench_si_60s_100hz(benchmark, record):
    si_value(record, DT)  # compile
    result = benchmark(si_value, record, DT)
    assert result > 0.0


def test_bench_spectrum_100_periods(benchmark, record):
    periods = np.geomspace(0.02, 10.0, 100)
    response_spectrum(record, DT, periods, 0.05)
    sd, _, _ = benchmark(response_spectrum, record, DT, periods, 0.05)
    assert np.all(sd > 0.0)


def test_bench_structure_indices(benchmark, record):
    vel = np.cumsum(record) * DT
    disp = np.cumsum(vel) * DT
    structure_indices(DT, record, record, vel, disp)
    ind = benchmark(structure_indices, DT, record, record, vel, disp)
    assert ind.psa > 0.0

"""Speed of one coupled run: 30 s simulated at 260 km/h on one core (target <= 0.1 s)."""

from __future__ import annotations

import numpy as np
import pytest

from models.contact import WheelRailParams
from models.simulate import simulate, warmup
from models.structure import StructureParams
from models.vehicle import VehicleParams

DT_IN = 0.01
T_RUN = 30.0
SPEED = 260.0 / 3.6


def _input() -> np.ndarray:
    """30 s of a 1 Hz, 2 m/s^2 sine: the car sways hard but stays on the rails."""
    t = np.arange(int(T_RUN / DT_IN) + 1) * DT_IN
    return 2.0 * np.sin(2.0 * np.pi * 1.0 * t) * np.minimum(t / 3.0, 1.0)


@pytest.mark.parametrize("structure", ["linear", "nonlinear"])
def test_bench_simulate_30s(benchmark, structure):
    warmup()
    sp = StructureParams(khy="linear", feq=2.0) if structure == "linear" else StructureParams(
        khy=0.3, feq=2.0)
    veh, wr, ag = VehicleParams(), WheelRailParams(), _input()
    result = benchmark(simulate, veh, wr, sp, ag, DT_IN, SPEED)
    assert result.status == "ok" and not result.derailed
    ns_per_step = result.wall_time / result.n_steps * 1e9
    benchmark.extra_info["kernel_s_per_30s_run"] = result.wall_time
    benchmark.extra_info["ns_per_step"] = ns_per_step
    benchmark.extra_info["n_steps"] = result.n_steps
    print(f"\n{structure}: kernel {result.wall_time:.4f} s per 30 s run, "
          f"{ns_per_step:.0f} ns/step, {result.n_steps} steps")

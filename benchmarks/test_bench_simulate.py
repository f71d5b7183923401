"""Speed of one coupled run: 30 s simulated at 260 km/h on one core (target <= 0.1 s per run).

Figure: the minimum wall time of ``simulate`` over the rounds (and the kernel's own time and
ns per step from the result).
"""

from __future__ import annotations

import numpy as np
import pytest
from _figures import report, timed

from models.simulate import simulate, warmup
from models.structure import StructureParams
from models.units import KMH_TO_M_S
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams

DT_IN = 0.01
T_RUN = 30.0
SPEED = 260.0 * KMH_TO_M_S
TARGET_S = 0.1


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
    result, t = timed(benchmark, simulate, veh, wr, sp, ag, DT_IN, SPEED, rounds=9)
    assert result.status == "ok" and not result.derailed
    ns_per_step = result.wall_time / result.n_steps * 1e9
    report(benchmark, f"simulate 30 s @260 km/h ({structure} structure): {t:.3f} s "
           f"(target <= {TARGET_S} s); kernel {result.wall_time:.3f} s, {ns_per_step:.0f} ns/step, "
           f"{result.n_steps} steps", run_min_s=t, kernel_s_per_30s_run=result.wall_time,
           ns_per_step=ns_per_step, n_steps=result.n_steps)


@pytest.mark.parametrize("axle_spin", ["quasi_static", "inertial"])
def test_bench_simulate_30s_axle_spin(benchmark, axle_spin):
    """The nonlinear-structure run with each axle-spin model (issue 17, lever 9): the
    ``inertial`` spin drops the spin balance's law calls and the rail solves it repeats."""
    warmup()
    sp = StructureParams(khy=0.3, feq=2.0)
    veh, wr, ag = VehicleParams(axle_spin=axle_spin), WheelRailParams(), _input()
    result, t = timed(benchmark, simulate, veh, wr, sp, ag, DT_IN, SPEED, rounds=9)
    assert result.status == "ok" and not result.derailed
    ns_per_step = result.wall_time / result.n_steps * 1e9
    report(benchmark, f"simulate 30 s @260 km/h (nonlinear, axle_spin={axle_spin}): {t:.3f} s "
           f"(target <= {TARGET_S} s); kernel {result.wall_time:.3f} s, {ns_per_step:.0f} ns/step",
           run_min_s=t, kernel_s_per_30s_run=result.wall_time, ns_per_step=ns_per_step,
           n_steps=result.n_steps)


@pytest.mark.parametrize("axle_spin", ["quasi_static", "inertial"])
@pytest.mark.parametrize("creep_table", ["cubic", "linear"])
def test_bench_simulate_30s_creep_table(benchmark, creep_table, axle_spin):
    """The nonlinear-structure run with each reading of the default law's table (issue 31
    item 4): ``linear`` (16 nodes, polynomial atan2) against ``cubic`` (64 nodes, libm)."""
    warmup()
    sp = StructureParams(khy=0.3, feq=2.0)
    veh, wr = VehicleParams(axle_spin=axle_spin), WheelRailParams(creep_table=creep_table)
    result, t = timed(benchmark, simulate, veh, wr, sp, _input(), DT_IN, SPEED, rounds=9)
    assert result.status == "ok" and not result.derailed
    ns_per_step = result.wall_time / result.n_steps * 1e9
    report(benchmark, f"simulate 30 s @260 km/h (nonlinear, creep_table={creep_table}, "
           f"axle_spin={axle_spin}): {t:.3f} s (target <= {TARGET_S} s); kernel "
           f"{result.wall_time:.3f} s, {ns_per_step:.0f} ns/step", run_min_s=t,
           kernel_s_per_30s_run=result.wall_time, ns_per_step=ns_per_step, n_steps=result.n_steps)

"""A massive rail head (``contact.rail_head_mass``): its effective mass, its step, its limit.

The rail head's lateral deflection is a massless spring by default (the model of Tokunaga et
al. 2021 [R1] §2.1). Issue 31 allows an effective mass where it helps an implicit scheme; these
tests check the mass the docs derive, the discrete equation the rail solve then solves, and
that a vanishing mass gives back the massless car.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from models.contact import (
    C_MR,
    N_WSTATE,
    W_FN,
    W_VR,
    W_Y,
    contact_arrays,
    creep_table,
    rail_solve,
    roll_cell,
    static_contact,
)
from models.contact_geometry import contact_table_2d
from models.params import ParameterError
from models.simulate import simulate
from models.track import TrackParams
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams


def test_effective_mass_of_the_winkler_rail_is_1_5_m_over_beta():
    """Rayleigh's method on the static shape w = exp(-beta x)(cos beta x + sin beta x) of the
    point-loaded Winkler beam [R41]: int m' w^2 dx = 1.5 m'/beta, 28 kg for a 60 kg/m rail at
    beta = 3.29 1/m (issue 31's figure; docs/vehicle-model.md)."""
    beta = 3.29
    shape2, _ = quad(lambda x: (math.exp(-beta * x) * (math.cos(beta * x) + math.sin(beta * x))) ** 2,
                     0.0, 40.0 / beta, limit=200)
    assert 2.0 * shape2 == pytest.approx(1.5 / beta, rel=1e-9)
    assert 60.8 * 1.5 / beta == pytest.approx(27.7, abs=0.05)


def test_free_rail_head_follows_the_backward_euler_oscillator():
    """With the wheel lifted the rail solve is the backward Euler step of m y'' = -k_t y:
    (1 + w^2 dt^2) y_(n+1) = 2 y_n - y_(n-1), w^2 = k_t/m, to the rail tolerance; its period
    is 2 pi dt / atan(w dt), which tends to 2 pi sqrt(m/k_t)."""
    p = WheelRailParams(table_step=1e-3, roll_range=0.0, rail_head_mass=28.0)
    tab = contact_table_2d(p)
    y0, dz0, zeta0, rs = static_contact(p, 56e3)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    assert cp[C_MR] == 28.0
    ia, ib, fa = roll_cell(tab.a0, 0.0, tab.data.shape[0], 0.0)
    dt = 1e-4
    w2 = p.rail_tilt_stiffness / p.rail_head_mass
    st = np.zeros(N_WSTATE)
    ys = [1e-3, 1e-3]  # y_(-1), y_0: released from rest at 1 mm
    ref = list(ys)
    for _ in range(400):
        st[W_VR] = (ys[-1] - ys[-2]) / dt
        y = rail_solve(cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, 0.0, 5e-3,
                       0.0, 0.0, 0.0, 0.0, 1.0 / rs, ys[-1], ys[-1], 1.0 / dt, 1.0 / 70.0, st,
                       creep_table(p))
        assert st[W_FN] == 0.0  # lifted: the rail swings free
        ys.append(y)
        ref.append((2.0 * ref[-1] - ref[-2]) / (1.0 + w2 * dt * dt))
    ys, ref = np.array(ys), np.array(ref)
    assert np.max(np.abs(ys - ref)) <= 1e-9  # RAIL_TOL / (k_t + m/dt^2) is 1.8e-10 m
    # period from the zero crossings against the scheme's and the continuum's
    up = np.flatnonzero((ys[:-1] < 0.0) & (ys[1:] >= 0.0))
    period = np.mean(np.diff(up)) * dt
    w = math.sqrt(w2)
    assert period == pytest.approx(2.0 * math.pi * dt / math.atan(w * dt), rel=0.02)
    assert period == pytest.approx(2.0 * math.pi / w, rel=0.02)
    # and the massless rail head sits at the balance at once
    st = np.zeros(N_WSTATE)
    cp0 = cp.copy()
    cp0[C_MR] = 0.0
    y = rail_solve(cp0, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, 0.0, 5e-3, 0.0,
                   0.0, 0.0, 0.0, 1.0 / rs, 1e-3, 1e-3, 1.0 / dt, 1.0 / 70.0, st, creep_table(p))
    assert abs(y) <= 1e-7 and st[W_Y] == y


def test_rail_head_mass_is_checked():
    with pytest.raises(ParameterError, match="rail_head_mass"):
        WheelRailParams(rail_head_mass=-1.0)
    assert WheelRailParams().rail_head_mass == 0.0  # massless by default


@pytest.mark.slow
def test_a_light_rail_head_gives_back_the_massless_car():
    """A 15 mrad kink at 260 km/h (a flange impact): a 10 g rail head runs as the massless
    one, the 28 kg head runs stable and lands within 1 % of its largest lateral displacement
    (the limits: docs/vehicle-model.md, "Rail head mass")."""
    v = 260 / 3.6
    n = int(60.0 / v / 0.01) + 1
    tp15 = TrackParams(shape="single", angle_mrad=15.0, boundary_position=15.0)
    veh = VehicleParams(axle_spin="inertial")
    runs = {m: simulate(veh, WheelRailParams(rail_head_mass=m), None, np.zeros(n), 0.01, v, tp15)
            for m in (0.0, 0.01, 28.0)}
    base = runs[0.0]
    assert base.status == "ok" and not base.derailed
    assert runs[0.01].max_lateral == pytest.approx(base.max_lateral, rel=1e-4)
    assert runs[28.0].status == "ok" and not runs[28.0].derailed
    assert runs[28.0].max_lateral != base.max_lateral  # the mass reaches the kernel
    assert runs[28.0].max_lateral == pytest.approx(base.max_lateral, rel=0.01)  # 0.15 % measured

"""Contact geometry and forces: tables from profiles, Hertz, Kalker saturation, Klingel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.contact import (
    WheelRailParams,
    contact_arrays,
    contact_table,
    static_contact,
    wheel_forces,
)
from models.params import ParameterError

P = WheelRailParams()
LOAD = 56.4e3  # static wheel load of a 46 t car [N]


def _cp(p: WheelRailParams = P):
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    return contact_arrays(p, dz0, zeta0, y0, rs), y0, rs


def test_rolling_radius_difference_slope_is_twice_conicity():
    tab = contact_table(P)
    e, r = tab.e, tab.column("r")
    u = np.linspace(-0.003, 0.003, 13)
    dr = np.interp(u, e, r) - np.interp(-u, e, r)
    slope = np.polyfit(u, dr, 1)[0]
    assert slope == pytest.approx(2.0 * P.conicity, rel=0.02)


def test_contact_angle_reaches_flange_angle_and_rise_reaches_flange_height():
    tab = contact_table(P)
    gam = tab.column("gamma")
    zeta = tab.column("zeta")
    assert gam.max() == pytest.approx(P.flange_angle, abs=math.radians(0.5))
    assert zeta.max() == pytest.approx(P.flange_height, abs=0.5e-3)
    # tread contact near the centre: the cone angle, no rise
    i0 = int(np.argmin(np.abs(tab.e)))
    assert gam[i0] == pytest.approx(math.atan(P.conicity), abs=1e-4)
    assert zeta[i0] == pytest.approx(0.0, abs=1e-9)
    # the rise grows monotonically while the contact climbs the flange face
    climb = (tab.e > 0.0) & (tab.e < 0.03)
    assert np.all(np.diff(zeta[climb]) >= -1e-9)
    # wheel rise is the integral of tan(gamma) (rigid contact), checked away from the jump
    k = (tab.e > 0.008) & (tab.e < 0.04)
    dz = np.gradient(zeta, tab.e)
    assert np.allclose(dz[k], tab.column("tan")[k], atol=0.05)


def test_flange_contact_starts_near_the_flange_clearance():
    tab = contact_table(P)
    gam = tab.column("gamma")
    e_flange = tab.e[np.argmax(gam > math.radians(30.0))]
    assert 0.5 * P.flange_clearance < e_flange < 1.2 * P.flange_clearance


def test_arc_tread_is_steeper_toward_the_flange():
    cone = contact_table(P)
    arc = contact_table(WheelRailParams(tread="arc"))
    i = int(np.argmin(np.abs(cone.e - 0.004)))
    assert arc.column("gamma")[i] > cone.column("gamma")[i]


def test_static_overlap_matches_hertz_constant():
    _, dz0, _, _ = static_contact(P, 56e3)
    assert dz0 == pytest.approx(76e-6, rel=0.03)  # DESIGN §8: ~76 um under 56 kN


def test_left_right_mirror_symmetry():
    cp, y0, _ = _cp()
    tab = contact_table(P)
    args = (0.004, 1e-5, 0.01, -0.002, 0.03, 0.05, y0, 4000.0, 1.0 / 70.0)
    left = wheel_forces(cp, tab.data, tab.e0, 1.0 / tab.de, 1.0, *args)
    right = wheel_forces(cp, tab.data, tab.e0, 1.0 / tab.de, -1.0, *args[:4], args[4], -args[5],
                         *args[6:])
    # same local lateral/vertical force; the yaw-rate creepage flips with the side
    assert left[0] == pytest.approx(right[0], rel=1e-12)
    assert left[1] == pytest.approx(right[1], rel=1e-12)
    assert left[2] == pytest.approx(right[2], rel=1e-12)


def test_lifted_wheel_carries_nothing():
    cp, y0, _ = _cp()
    tab = contact_table(P)
    out = wheel_forces(cp, tab.data, tab.e0, 1.0 / tab.de, 1.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0,
                       y0, 4000.0, 1.0 / 70.0)
    assert out[0] == 0.0 and out[1] == 0.0 and out[3] == 0.0
    assert out[7] < 0.0


def test_creep_saturates_at_mu_n():
    cp, y0, _ = _cp()
    tab = contact_table(P)
    lat, vert, fx, fn, *_ = wheel_forces(cp, tab.data, tab.e0, 1.0 / tab.de, 1.0, 0.0, 0.0, 0.0,
                                         0.0, 5.0, 0.0, y0, 4000.0, 1.0 / 70.0)
    tang = lat + fn * math.sin(math.atan(P.conicity))  # creep part of the outward force
    assert abs(tang) == pytest.approx(P.mu * fn, rel=0.02)
    assert tang < 0.0  # opposes the outward sliding


def test_flange_contact_force_ratio_is_tan_gamma_without_creep():
    """On the flange face at rest the rail spring balances N sin(gamma): Q/P = tan(gamma)."""
    cp, y0, _ = _cp()
    tab = contact_table(P)
    e = 0.010
    z_l = float(np.interp(0.0095, tab.e, tab.column("zeta")))  # wheel held 0.5 mm short
    y_r = 0.0
    for _ in range(50):  # settle the massless rail (quasi-static: no sliding left)
        lat, vert, fx, fn, y_r, r, xi, dz = wheel_forces(
            cp, tab.data, tab.e0, 1.0 / tab.de, 1.0, e, z_l, 0.0, 0.0, 0.0, 0.0, y_r, 4000.0,
            1.0 / 70.0)
    assert y_r > 0.0  # the rail head is pushed outward
    assert -lat == pytest.approx(P.rail_tilt_stiffness * y_r, rel=1e-3)
    assert -lat / vert == pytest.approx(math.tan(P.flange_angle), rel=0.02)


def test_klingel_wavelength_of_a_free_wheelset():
    """Free wheelset (lateral + yaw) at 20 m/s: wavelength 2 pi sqrt(r0 b / lambda)."""
    cp, y0, rs = _cp()
    tab = contact_table(P)
    m, iz, v, dt = 1800.0, 1000.0, 20.0, 5e-4
    inv_de = 1.0 / tab.de
    y, psi, vy, vpsi = 0.003, 0.0, 0.0, 0.0
    yr = [y0, y0]
    ys = []
    xi0 = tab.column("xi")[int(np.argmin(np.abs(tab.e + y0)))]
    for _ in range(int(100.0 / v / dt)):
        fy = mz = 0.0
        for k, s in enumerate((1.0, -1.0)):
            lat, vert, fx, fn, yr[k], r, xi, dz = wheel_forces(
                cp, tab.data, tab.e0, inv_de, s, s * y, 0.0, s * vy, 0.0, s * (vy - v * psi),
                vpsi, yr[k], 1.0 / dt, 1.0 / v)
            fy += s * lat
            mz += -s * (P.contact_half_distance + xi) * fx
        vy += dt * fy / m
        vpsi += dt * mz / iz
        y += dt * vy
        psi += dt * vpsi
        ys.append(y)
    ys = np.array(ys)
    x = v * dt * np.arange(ys.size)
    up = np.flatnonzero((ys[:-1] < 0.0) & (ys[1:] >= 0.0))
    wavelength = np.mean(np.diff(x[up]))
    b = P.contact_half_distance + xi0
    expected = 2.0 * math.pi * math.sqrt(rs * b / P.conicity)
    assert up.size >= 3
    assert wavelength == pytest.approx(expected, rel=0.05)


def test_bad_parameters_fail_with_one_line():
    with pytest.raises(ParameterError, match=r"contact\.mu=2.0"):
        WheelRailParams(mu=2.0)
    with pytest.raises(ParameterError, match="tread"):
        WheelRailParams(tread="worn")

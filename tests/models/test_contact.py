"""Contact geometry and forces: tables from profiles, Hertz, Kalker saturation, Klingel."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from models.contact import (
    C_RS,
    N_WSTATE,
    RAIL_STEP_MAX,
    RAIL_TOL,
    W_CG,
    W_FN,
    W_FY,
    W_SG,
    W_Y,
    contact_arrays,
    creep_table,
    rail_solve,
    roll_cell,
    static_contact,
    wheel_forces,
)
from models.contact_geometry import contact_table, contact_table_2d, rail_profile, wheel_profile
from models.params import ParameterError
from models.wheel_rail import WheelRailParams

P = WheelRailParams()
PC = WheelRailParams(contact_mechanics="constant", creep_law="she")  # no spin creep
LOAD = 56.4e3  # static wheel load of a 46 t car [N]


def _cp(p: WheelRailParams = P):
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    return contact_arrays(p, dz0, zeta0, y0, rs), y0, rs


def _wf(cp, p, s, e_w, z_l, edot, zdot, v_eta, psidot, y_old, inv_dt, inv_v, omega=None,
        alpha=0.0):
    """One wheel on the 2-D table of ``p`` (level unless ``alpha``), spin 1/r_s unless given:
    ``(L, Z, Tx, N, y_r, r, xi, dz)``."""
    tab = contact_table_2d(p)
    om = 1.0 / cp[C_RS] if omega is None else omega
    lat, vert, fx, mz, fn, y, r, xi, dz = wheel_forces(
        cp, tab.data, tab.e0, 1.0 / tab.de, tab.a0, 1.0 / tab.da, s, e_w, alpha, z_l, edot, zdot,
        v_eta, psidot, om, y_old, inv_dt, inv_v, creep_table(p))
    return lat, vert, fx, fn, y, r, xi, dz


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
    inner = tab.e > -0.05  # far inward the finite wheel's outer edge meets the gauge corner
    e_flange = tab.e[inner][np.argmax(gam[inner] > math.radians(30.0))]
    assert 0.5 * P.flange_clearance < e_flange < 1.2 * P.flange_clearance


def test_arc_tread_is_steeper_toward_the_flange():
    cone = contact_table(P)
    arc = contact_table(WheelRailParams(tread="arc"))
    i = int(np.argmin(np.abs(cone.e - 0.004)))
    assert arc.column("gamma")[i] > cone.column("gamma")[i]


def test_static_overlap_matches_hertz_constant():
    # per-point Hertz (default): E = 210 GPa, nu = 0.28, the 0.43 m wheel on the 300 mm crown
    _, dz0, _, _ = static_contact(P, 56e3)
    assert dz0 == pytest.approx(72e-6, rel=0.03)  # docs/references.md §3: 72 um under 56 kN
    # the constant law: G = hertz_g, ~76 um (DESIGN §8)
    _, dz0, _, _ = static_contact(WheelRailParams(contact_mechanics="constant", creep_law="she"), 56e3)
    assert dz0 == pytest.approx(76e-6, rel=0.03)


def test_left_right_mirror_symmetry():
    cp, y0, _ = _cp()

    args = (0.004, 1e-5, 0.01, -0.002, 0.03, 0.05, y0, 4000.0, 1.0 / 70.0)
    left = _wf(cp, P, 1.0, *args)
    right = _wf(cp, P, -1.0, *args[:4], args[4], -args[5], *args[6:])
    # same local lateral/vertical force; the yaw-rate creepage flips with the side
    assert left[0] == pytest.approx(right[0], rel=1e-12)
    assert left[1] == pytest.approx(right[1], rel=1e-12)
    assert left[2] == pytest.approx(right[2], rel=1e-12)


def test_lifted_wheel_carries_nothing():
    cp, y0, _ = _cp()

    out = _wf(cp, P, 1.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, y0, 4000.0, 1.0 / 70.0)
    assert out[0] == 0.0 and out[1] == 0.0 and out[3] == 0.0
    assert out[7] < 0.0


def test_creep_saturates_at_mu_n():
    cp, y0, _ = _cp()

    lat, vert, fx, fn, *_ = _wf(cp, P, 1.0, 0.0, 0.0, 0.0, 0.0, 5.0, 0.0, y0, 4000.0, 1.0 / 70.0)
    tang = lat + fn * math.sin(math.atan(P.conicity))  # creep part of the outward force
    assert abs(tang) == pytest.approx(P.mu * fn, rel=0.02)
    assert tang < 0.0  # opposes the outward sliding


def test_flange_contact_force_ratio_is_tan_gamma_without_creep():
    """On the flange face at rest the rail spring balances N sin(gamma): Q/P = tan(gamma).

    Without spin creep (constant mechanics); with it, a wheel rolling on the 65 deg face also
    carries the spin creep force (tests/models/test_wheelset_spin.py)."""
    cp, y0, _ = _cp(PC)
    tab = contact_table(PC)
    e = 0.010
    z_l = float(np.interp(0.0095, tab.e, tab.column("zeta")))  # wheel held 0.5 mm short
    y_r = 0.0
    for _ in range(50):  # settle the massless rail (quasi-static: no sliding left)
        lat, vert, fx, fn, y_r, r, xi, dz = _wf(
            cp, PC, 1.0, e, z_l, 0.0, 0.0, 0.0, 0.0, y_r, 4000.0, 1.0 / 70.0)
    assert y_r > 0.0  # the rail head is pushed outward
    assert -lat == pytest.approx(P.rail_tilt_stiffness * y_r, rel=1e-3)
    assert -lat / vert == pytest.approx(math.tan(P.flange_angle), rel=0.02)


def test_klingel_wavelength_of_a_free_wheelset():
    """Free wheelset (lateral + yaw) at 20 m/s: wavelength 2 pi sqrt(r0 b / lambda)."""
    cp, y0, rs = _cp()
    tab = contact_table(P)
    m, iz, v, dt = 1800.0, 1000.0, 20.0, 5e-4

    y, psi, vy, vpsi = 0.003, 0.0, 0.0, 0.0
    yr = [y0, y0]
    ys = []
    xi0 = tab.column("xi")[int(np.argmin(np.abs(tab.e + y0)))]
    for _ in range(int(100.0 / v / dt)):
        fy = mz = 0.0
        for k, s in enumerate((1.0, -1.0)):
            lat, vert, fx, fn, yr[k], r, xi, dz = _wf(
                cp, P, s, s * y, 0.0, s * vy, 0.0, s * (vy - v * psi), vpsi, yr[k], 1.0 / dt,
                1.0 / v)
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


def _brute_force(p: WheelRailParams, e_vals: np.ndarray, d_eta: float = 2e-6) -> dict:
    """Independent contact search: for each offset e, minimise the vertical gap between the
    sampled wheel (evaluated directly at eta - e, no interpolation) and the rail on a 2 um grid.
    """
    eta = np.arange(-p.rail_half_width, p.rail_half_width + 0.5 * d_eta, d_eta)
    zr = rail_profile(p, eta)
    h = 1e-6
    out = {k: [] for k in ("gap", "xi", "gamma", "r", "rail_gamma", "second")}
    for e in np.concatenate([[0.0], e_vals]):
        gap = wheel_profile(p, eta - e) - zr
        j = int(np.argmin(gap))
        xi = eta[j] - e
        sw = float(wheel_profile(p, xi + h) - wheel_profile(p, xi - h)) / (2 * h)
        inside = abs(eta[j]) < p.rail_half_width - 2 * h
        sr = float(rail_profile(p, eta[j] + h) - rail_profile(p, eta[j] - h)) / (2 * h)
        # best gap among rail points more than 3 mm away: a near-tie means two-point contact
        far = np.abs(eta - eta[j]) > 3e-3
        out["gap"].append(gap[j])
        out["xi"].append(xi)
        out["gamma"].append(math.atan(sw))
        out["r"].append(p.wheel_radius - float(wheel_profile(p, xi)))
        out["rail_gamma"].append(math.atan(sr) if inside else math.nan)
        out["second"].append(gap[far].min() - gap[j])
    res = {k: np.array(v[1:]) for k, v in out.items()}
    res["zeta"] = -(res["gap"] - out["gap"][0])
    return res


@pytest.mark.parametrize("root", [0.015, 0.010])
def test_table_matches_a_brute_force_contact_search(root):
    """Table rows against an independent search (contact point, rise, angle, radius, tangency)."""
    p = WheelRailParams(flange_root_radius=root)
    tab = contact_table(p)
    idx = np.arange(int(round((-0.055 - tab.e0) / tab.de)), int(round((0.060 - tab.e0) / tab.de)), 5)
    e = tab.e[idx]
    bf = _brute_force(p, e)
    zeta, gam, r, xi = (tab.column(c)[idx] for c in ("zeta", "gamma", "r", "xi"))
    assert np.max(np.abs(zeta - bf["zeta"])) < 2e-6  # the rise is a minimum: always continuous
    # contact point, angle and radius wherever the minimum is unique (no two-point tie)
    single = bf["second"] > 5e-6
    assert single.mean() > 0.9
    assert np.max(np.abs(xi - bf["xi"])[single]) < 0.1e-3
    assert np.max(np.abs(gam - bf["gamma"])[single]) < math.radians(0.2)
    assert np.max(np.abs(r - bf["r"])[single]) < 20e-6
    # rigid contact is tangent: wheel slope = rail slope at the contact point
    tang = single & np.isfinite(bf["rail_gamma"])
    assert np.max(np.abs(bf["gamma"] - bf["rail_gamma"])[tang]) < math.radians(0.1)


def test_rise_is_continuous_and_gamma_follows_the_contact_point():
    """zeta never jumps (|d zeta| <= tan(gamma_max) de); gamma only jumps at two-point contact."""
    for root in (0.010, 0.015, 0.020):
        tab = contact_table(WheelRailParams(flange_root_radius=root))
        k = (tab.e > -0.05) & (tab.e < 0.055)
        dzeta = np.diff(tab.column("zeta")[k])
        assert np.max(np.abs(dzeta)) <= math.tan(P.flange_angle) * tab.de * 1.01
        # where the contact point slides continuously along the wheel, gamma turns by at most
        # the wheel curvature (tightest radius: fillet or flange tip) times the arc length
        xi = tab.column("xi")[k]
        gam = tab.column("gamma")[k]
        dxi = np.abs(np.diff(xi))
        ds = dxi / np.cos(np.maximum(np.abs(gam[1:]), np.abs(gam[:-1])))
        smooth = dxi < 1e-3
        kappa = 1.0 / min(root, P.flange_tip_radius)
        assert np.all(np.abs(np.diff(gam))[smooth] <= 1.05 * kappa * ds[smooth] + 1e-4)


def test_flange_root_radius_only_changes_the_throat():
    """Tread and flange-face rows do not depend on the fillet; the flange onset moves a little.

    The fillet (R) meets the rail's 13 mm gauge corner: for R <= 13 mm the throat cannot conform
    and the contact jumps straight from the tread (1.4 deg) onto the 65 deg face (two-point
    contact); for R > 13 mm part of the throat conforms. Either way only 5.5 mm < e < 7 mm
    (R = 10-15 mm) changes.
    """
    ref = contact_table(WheelRailParams(flange_root_radius=0.015))
    onset = []
    for root in (0.010, 0.012, 0.015, 0.020):
        tab = contact_table(WheelRailParams(flange_root_radius=root))
        out = (tab.e < 0.003) | (tab.e > 0.0085)
        assert np.allclose(tab.data[out], ref.data[out], atol=1e-9, rtol=0.0)
        onset.append(tab.e[np.argmax(tab.column("gamma") > math.radians(30.0))])
    assert np.all(np.diff(onset) <= 0.0)  # a larger fillet touches the gauge corner earlier
    assert onset[0] - onset[2] < 0.5e-3  # 10 vs 15 mm: onset within 0.5 mm


def _push_into_flange(p: WheelRailParams, v: float = 0.05, dt: float = 2.5e-4):
    """Loaded wheel (900 kg, free vertically) pushed outward at ``v`` from e = 4 to 10 mm."""
    tab = contact_table(p)
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    e = 0.004
    z = float(np.interp(e - y0, tab.e, tab.column("zeta"))) - zeta0
    y, vz, a = y0, 0.0, 0.0
    rows = []
    while e < 0.010:
        e += v * dt
        vh = vz + 0.5 * dt * a
        z += dt * vh
        vp = vh + 0.5 * dt * a
        lat, vert, fx, fn, y, r, xi, dz = _wf(cp, p, 1.0, e,
                                                       z, v, vp, v, 0.0, y, 1.0 / dt, 1.0 / 70.0)
        a = (vert - LOAD - 3000.0 * vp) / 900.0
        vz = vh + 0.5 * dt * a
        rows.append((e, y, lat, p.rail_tilt_stiffness * y + lat))
    return np.array(rows)


@pytest.mark.parametrize("root", [0.010, 0.015])
def test_rail_equilibrium_converges_across_the_contact_jump(root):
    """At the tread -> flange jump gamma rises over one table cell; the rail solve must converge
    there (before the fix its two plain Newton steps left 20-90 kN residuals and a chattering
    flange force, which halved every sine limit for a 10 mm fillet)."""
    rows = _push_into_flange(WheelRailParams(flange_root_radius=root))
    e, y, lat, res = rows.T
    assert np.max(np.abs(res)) <= RAIL_TOL * 1.0001
    # the flange force grows smoothly: rail spring in series with a nearly rigid flange
    q = -lat
    assert np.max(np.abs(np.diff(q))) < 2.0e3
    on = e > 0.0075
    slope = np.polyfit(e[on], q[on], 1)[0]
    assert 0.6 * P.rail_tilt_stiffness < slope < 1.1 * P.rail_tilt_stiffness


def test_flange_force_hardly_depends_on_the_fillet_radius():
    q10 = -_push_into_flange(WheelRailParams(flange_root_radius=0.010))[:, 2]
    q15 = -_push_into_flange(WheelRailParams(flange_root_radius=0.015))[:, 2]
    assert abs(q10[-1] - q15[-1]) < 0.1 * q15[-1]


def test_bad_parameters_fail_with_one_line():
    with pytest.raises(ParameterError, match=r"contact\.mu=2.0"):
        WheelRailParams(mu=2.0)
    with pytest.raises(ParameterError, match="tread"):
        WheelRailParams(tread="worn")


@pytest.mark.parametrize("law", ["default", "she"])
def test_rail_solve_stays_physical_from_a_poor_guess(law):
    """Flange contact: started up to 5 mm off, the rail solve ends with millimetres of rail
    deflection. Before the step cap a flat secant across the root -> face jump could land on
    a spurious root 0.3 m off (a contact beyond the wheel's faces, meganewtons of normal
    force), which a run then reported as a derailment. (From such guesses, in the fold of the
    jump, it may need more than RAIL_MAXIT steps to reach RAIL_TOL; a run's guesses are
    micrometres off.)"""
    p = dataclasses.replace(P, creep_law=law)
    tab = contact_table_2d(p)
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    ct = creep_table(p)
    ia, ib, fa = roll_cell(tab.a0, 1.0 / tab.da, tab.data.shape[0], 0.0)
    n_flange = 0
    for e_w in np.linspace(0.006, 0.011, 11):  # tread -> root -> flange face
        for z_o in (0.0, 2e-4):
            args = (cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, e_w, z_o, 0.0,
                    0.0, 0.0, 0.0, 1.0 / rs, y0)
            st = np.zeros(N_WSTATE)
            rail_solve(*args, y0, 0.0, 1.0 / 70.0, st, ct)
            n_flange += st[W_SG] > 0.5
            for off in (-0.005, -0.002, 0.002, 0.005):
                st = np.zeros(N_WSTATE)
                y = rail_solve(*args, y0 + off, 0.0, 1.0 / 70.0, st, ct)
                push = st[W_FN] * st[W_SG] - st[W_FY] * st[W_CG]
                where = f"e_w={e_w:.4f} z_o={z_o} guess {off:+.3f}: y={y:.3e}, N={st[W_FN]:.3g}"
                assert abs(y) < 0.01 and st[W_FN] < 2e6 and math.isfinite(push), where
    assert n_flange >= 4  # the sweep reaches the flange face


def test_rail_solve_steps_are_capped():
    p = P
    tab = contact_table_2d(p)
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    ia, ib, fa = roll_cell(tab.a0, 1.0 / tab.da, tab.data.shape[0], 0.0)
    st = np.zeros(N_WSTATE)
    # wheel deep in the flange (outward offset 12 mm) from the static guess: the first
    # Newton step would be centimetres; the cap takes it in RAIL_STEP_MAX strides
    rail_solve(cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, 0.012, 0.0, 0.0,
               0.0, 0.0, 0.0, 1.0 / rs, y0, y0, 0.0, 1.0 / 70.0, st, creep_table(p))
    assert abs(st[W_Y]) < 0.03 and st[W_FN] < 1e6  # physical: mm of deflection, < 1 MN
    assert RAIL_STEP_MAX <= 5e-3

"""Axle spin from the torque balance, spin creep and gyroscopic moments (issue 9, finding 1).

The wheelset's spin is not a DOF: each step it is the spin at which the longitudinal creep
torques of its two wheels cancel about the axle (:func:`models.contact.spin_balance`). These
tests check that law on single wheelsets and in whole-car runs, and the alternative
``vehicle.axle_spin="inertial"`` (:func:`models.contact.spin_step`: the spin a state with the
wheelset's inertia).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from models.contact import (
    C_B0,
    C_MU,
    C_R0,
    N_WSTATE,
    W_CG,
    W_FN,
    W_FY,
    W_R,
    W_SG,
    W_TX,
    W_TY,
    W_XIX0,
    contact_arrays,
    creep_forces,
    creep_table,
    rail_solve,
    roll_cell,
    spin_balance,
    spin_step,
    spin_update,
    static_contact,
)
from models.contact_geometry import contact_table_2d
from models.simulate import simulate
from models.track import TrackParams
from models.units import KMH_TO_M_S
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams

P = WheelRailParams()
CT = creep_table(P)  # the default law's table (every other law ignores it)
LOAD = 56.4e3  # static wheel load of a 46 t car [N]
V = 260.0 * KMH_TO_M_S


def _wheelset(u: float, p: WheelRailParams = P, psidot: float = 0.0, v_lat: float = 0.0):
    """Both wheels of a wheelset at lateral offset ``u`` [m] (+ left), each pressed down until
    it carries the static load ``LOAD`` vertically (so a flanging wheel has a realistic N).

    Returns the two contact states (left, right), the kernel parameters and r_s.
    """
    tab = contact_table_2d(p)
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    ia, ib, fa = roll_cell(tab.a0, 1.0 / tab.da, tab.data.shape[0], 0.0)
    states = []
    for s in (1.0, -1.0):
        st = np.zeros(N_WSTATE)
        e_w = s * u
        lo, hi = -0.05, 0.05  # vertical position of the wheel [m]: bisect on its upward force

        def solve(z_o, s=s, e_w=e_w, st=st):
            rail_solve(cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, s, e_w, z_o,
                       0.0, 0.0, s * v_lat, psidot, 1.0 / rs, y0, y0, 1e4, 1.0 / V, st,
                       CT)
            return st[W_FN] * st[W_CG] + st[W_FY] * st[W_SG]  # upward force on the wheel

        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if solve(mid) > LOAD:
                lo = mid
            else:
                hi = mid
        solve(0.5 * (lo + hi))
        states.append(st)
    return states[0], states[1], cp, rs


def test_free_rolling_centred_wheelset_has_no_longitudinal_creep():
    left, right, cp, rs = _wheelset(0.0)
    om = spin_balance(left, right, 1.0 / rs, cp[C_MU], CT)
    assert om == pytest.approx(1.0 / left[W_R], rel=1e-9)  # rolls at its own radius
    for st in (left, right):
        tx, ty, mz, _ = creep_forces(st, om, cp[C_MU], CT)
        assert abs(tx) < 1.0  # [N]
    # a whole car on straight track at rest relative to the rails: no creep forces at all
    r = simulate(VehicleParams(), P, None, np.zeros(201), 0.01, V, histories=True)
    assert np.max(np.abs(r.histories["Tx"])) < 1.0


@pytest.mark.parametrize("u", [0.003, 0.0085, 0.010])
def test_the_two_wheels_longitudinal_forces_balance_about_the_axle(u):
    """Tread (3 mm) and flange contact (8.5, 10 mm): r_l T_l + r_r T_r = 0 to the solver tolerance."""
    left, right, cp, rs = _wheelset(u)
    om = spin_balance(left, right, 1.0 / rs, cp[C_MU], CT)
    txl = creep_forces(left, om, cp[C_MU], CT)[0]
    txr = creep_forces(right, om, cp[C_MU], CT)[0]
    torque = left[W_R] * txl + right[W_R] * txr
    assert abs(torque) < 1e-3 * max(abs(txl), 1.0) * left[W_R] + 1.0
    # opposite: the larger wheel is pushed forward (its contact point slips backward), the
    # smaller one back; that pair is the wheelset's yaw-restoring moment
    assert txl > 0.0 > txr
    # the creepages split about the mean radius, ~-+ dr/(2 r0) on each wheel, where the
    # pre-issue-9 fixed spin put all of it on the flanging wheel (about -0.038 and +0.001)
    xl = left[W_XIX0] - left[W_R] * om
    xr = right[W_XIX0] - right[W_R] * om
    dr = left[W_R] - right[W_R]
    if u < 0.005:  # unsaturated tread contact: equal and opposite creepages (equal f11)
        assert xl == pytest.approx(-xr, rel=0.1)
        assert xl == pytest.approx(-dr / (left[W_R] + right[W_R]), rel=0.1)
    else:
        # flange contact: how dr/r splits depends on which wheel saturates (on the 65 deg face
        # the spin creep takes most of mu N); the balance holds regardless, where the fixed
        # spin 1/r_s of the pre-issue-9 law leaves a net torque of the order of the forces
        t_fixed = (left[W_R] * creep_forces(left, 1.0 / rs, cp[C_MU], CT)[0]
                   + right[W_R] * creep_forces(right, 1.0 / rs, cp[C_MU], CT)[0])
        assert abs(t_fixed) > 100.0 * abs(torque)
        assert xl < 0.0 < xr


def test_spin_balance_handles_lift_and_saturation():
    left, right, cp, rs = _wheelset(0.009)
    # right wheel lifted: the left one rolls without longitudinal slip
    lifted = right.copy()
    lifted[W_FN] = 0.0
    om = spin_balance(left, lifted, 1.0 / rs, cp[C_MU], CT)
    assert om == pytest.approx(left[W_XIX0] / left[W_R], rel=1e-12)
    # both lifted: the spin is kept
    l2 = left.copy()
    l2[W_FN] = 0.0
    assert spin_balance(l2, lifted, 2.5, cp[C_MU], CT) == 2.5
    # deep saturation (mu tiny): still balanced, never outside the two wheels' own spins
    om = spin_balance(left, right, 1.0 / rs, 0.01, CT)
    lo, hi = sorted([left[W_XIX0] / left[W_R], right[W_XIX0] / right[W_R]])
    assert lo <= om <= hi
    t = (left[W_R] * creep_forces(left, om, 0.01, CT)[0]
         + right[W_R] * creep_forces(right, om, 0.01, CT)[0])
    assert abs(t) < 1.0


def test_spin_creep_pushes_a_tread_wheel_toward_its_flange():
    """Kalker's spin term: a wheel rolling on a cone spins about the contact normal by
    -sin(gamma_w) r0/r; T_y = -f22 xi_y - f23 phi then pushes it outward (toward its flange),
    sign and size as the linear theory (f23 phi)."""
    left, right, cp, rs = _wheelset(0.0)
    om = spin_balance(left, right, 1.0 / rs, cp[C_MU], CT)
    spin_update(left, om, cp[C_MU], CT)
    tx, ty, mz, _ = creep_forces(left, om, cp[C_MU], CT)
    assert ty > 0.0  # outward
    assert P.contact_mechanics == "hertz"
    # the constant (pre-issue-9) mechanics has no spin term: no lateral force at rest
    pc = WheelRailParams(contact_mechanics="constant", creep_law="she")
    l2, r2, cp2, rs2 = _wheelset(0.0, pc)
    om2 = spin_balance(l2, r2, 1.0 / rs2, cp2[C_MU], CT)
    assert abs(creep_forces(l2, om2, cp2[C_MU], CT)[1]) < 1.0


def test_car_runs_keep_every_axle_balanced_through_flange_contact():
    """A kink close to the limit: the flanges hit, T_x is large, and each axle's torque is nil."""
    tp = TrackParams(shape="single", angle_mrad=15.0, boundary_position=15.0)
    n = int(60.0 / V / 0.01) + 1
    r = simulate(VehicleParams(), P, None, np.zeros(n), 0.01, V, tp, histories=True)
    tx = r.histories["Tx"]
    ok = np.all(np.isfinite(tx), axis=1)
    tx = tx[ok]
    assert np.max(np.abs(tx)) > 2e3  # [N] real longitudinal forces in flange contact
    rw = 1.0 / r.histories["spin"][ok]  # rolling-radius scale of each axle [m]
    for i in range(4):
        net = tx[:, 2 * i] + tx[:, 2 * i + 1]  # radii differ by < 5 %: net force ~ torque / r
        assert np.max(np.abs(net)) < 0.06 * np.max(np.abs(tx[:, 2 * i])) + 5.0
        assert np.all((rw[:, i] > 0.40) & (rw[:, i] < 0.47))


def test_gyroscopic_moments_need_spin_inertia():
    """I_y = 0 removes the gyroscopic coupling; a kink run then differs, but only slightly."""
    tp = TrackParams(shape="single", angle_mrad=10.0, boundary_position=15.0)
    n = int(40.0 / V / 0.01) + 1
    a = simulate(VehicleParams(), P, None, np.zeros(n), 0.01, V, tp)
    b = simulate(VehicleParams(wheelset_iy=0.0), P, None, np.zeros(n), 0.01, V, tp)
    assert a.max_lateral != b.max_lateral
    assert a.max_lateral == pytest.approx(b.max_lateral, rel=0.2)
    assert math.isclose(VehicleParams().wheelset_iy, 112.0)
    assert C_B0 >= 0 and C_R0 >= 0 and W_TX >= 0


# --- vehicle.axle_spin="inertial": the spin a state with the wheelset's inertia (issue 17) ---

def _torque(left, right, om, mu):
    """Axle torque r_l T_x,l + r_r T_x,r [N m] at spin ``om``, by fresh law calls."""
    tl = creep_forces(left, om, mu, CT)[0]
    tr = creep_forces(right, om, mu, CT)[0]
    return left[W_R] * tl + right[W_R] * tr


@pytest.mark.parametrize("t_end", [4e-3, 8e-3])
def test_inertial_spin_relaxes_as_the_axle_equation_under_step_refinement(t_end):
    """Tread contact (3 mm, unsaturated): from a spin off the balance, the deviation decays as
    exp(-t/tau), tau = I_y V / (dM/dOmega), the solution of I_y V dOmega/dt = -M linearized;
    the backward-Euler steps converge to it at first order as dt is refined."""
    left, right, cp, rs = _wheelset(0.003)
    mu = cp[C_MU]
    om_qs = spin_balance(left.copy(), right.copy(), 1.0 / rs, mu, CT)
    iv = VehicleParams().wheelset_iy * V
    h = 1e-6 * om_qs
    slope = (_torque(left, right, om_qs + h, mu) - _torque(left, right, om_qs - h, mu)) / (2 * h)
    tau = iv / slope
    assert 1e-3 < tau < 1e-2  # ~2-3 ms at 260 km/h (docs/vehicle-model.md)
    om0 = om_qs * (1.0 + 2e-5)  # small: the torque stays linear in the spin
    errs = []
    for dt in (5e-4, 2.5e-4, 1.25e-4):
        om = om0
        for _ in range(round(t_end / dt)):
            om = spin_step(left, right, om, om, iv / dt, mu, CT)
        exact = math.exp(-t_end / tau)
        errs.append(abs((om - om_qs) / (om0 - om_qs) - exact))
    assert errs[2] < errs[1] < errs[0]
    assert errs[0] / errs[2] == pytest.approx(4.0, rel=0.25)  # first order
    assert errs[2] < 0.02


def test_inertial_spin_applies_the_rail_solves_own_forces():
    """The step stores the creep forces the rail solves were evaluated with, bit for bit, so
    the rail equilibrium they reached holds for the forces the car gets (the quasi-static
    balance moves T_y after the solves and redoes them only beyond SPIN_FORCE_TOL)."""
    for u in (0.003, 0.0085):
        left, right, cp, rs = _wheelset(u)
        om = 1.0 / rs  # the spin the rail solves of _wheelset used
        spin_step(left, right, om, om, 112.0 * V / 5e-4, cp[C_MU], CT)
        for st in (left, right):
            assert st[W_TY] == st[W_FY]
        lq, rq, _, _ = _wheelset(u)
        spin_balance(lq, rq, om, cp[C_MU], CT)
        assert lq[W_TY] != lq[W_FY]  # the balanced spin is another spin


def test_inertial_spin_of_an_airborne_axle_is_kept():
    left, right, cp, rs = _wheelset(0.0)
    left[W_FN] = right[W_FN] = 0.0
    assert spin_step(left, right, 2.4, 2.3, 1e7, cp[C_MU], CT) == 2.3


def test_car_with_inertial_spin_converges_and_agrees_below_saturation():
    """Whole car: at rest relative to the rails no creep arises; a 10 mrad kink (tread and
    light flange contact) gives the quasi-static result to 1 %, and a 15 mrad kink converges
    under dt refinement (5e-4 -> 2.5e-4 s) to 1e-3 in the largest lateral displacement."""
    spin = VehicleParams(axle_spin="inertial")
    r = simulate(spin, P, None, np.zeros(201), 0.01, V, histories=True)
    assert np.max(np.abs(r.histories["Tx"])) < 1.0
    n = int(60.0 / V / 0.01) + 1
    tp10 = TrackParams(shape="single", angle_mrad=10.0, boundary_position=15.0)
    a = simulate(spin, P, None, np.zeros(n), 0.01, V, tp10)
    b = simulate(VehicleParams(), P, None, np.zeros(n), 0.01, V, tp10)
    assert a.max_lateral != b.max_lateral
    assert a.max_lateral == pytest.approx(b.max_lateral, rel=0.01)
    tp15 = TrackParams(shape="single", angle_mrad=15.0, boundary_position=15.0)
    c = simulate(spin, P, None, np.zeros(n), 0.01, V, tp15, histories=True)
    d = simulate(spin, P, None, np.zeros(n), 0.01, V, tp15, dt=2.5e-4)
    assert not c.derailed and c.status == "ok"
    assert c.max_lateral == pytest.approx(d.max_lateral, rel=1e-3)
    # the flange's larger rolling radius: the axle's spin falls, slower than the balance would
    # let it (torque-limited by saturation), so the axle's two T_x do not cancel at impact
    tx = c.histories["Tx"][np.all(np.isfinite(c.histories["Tx"]), axis=1)]
    net = np.max(np.abs(tx[:, 0::2] + tx[:, 1::2]))
    assert net > 0.2 * np.max(np.abs(tx))


def test_car_with_the_multilinear_table_follows_the_cubic_one():
    """``contact.creep_table=linear`` in the whole car (issue 31 item 4): a 15 mrad kink at
    260 km/h (flange impact, saturated creep) with either spin model gives the cubic reading's
    largest lateral displacement to 2 %, and the run is not the same run (the option reaches
    the kernel)."""
    n = int(60.0 / V / 0.01) + 1
    tp15 = TrackParams(shape="single", angle_mrad=15.0, boundary_position=15.0)
    for veh in (VehicleParams(), VehicleParams(axle_spin="inertial")):
        cubic = simulate(veh, P, None, np.zeros(n), 0.01, V, tp15)
        lin = simulate(veh, dataclasses.replace(P, creep_table="linear"), None, np.zeros(n),
                       0.01, V, tp15)
        assert cubic.status == lin.status == "ok" and not (cubic.derailed or lin.derailed)
        assert lin.max_lateral != cubic.max_lateral
        assert lin.max_lateral == pytest.approx(cubic.max_lateral, rel=0.02)
        assert lin.max_lift == pytest.approx(cubic.max_lift, rel=0.05, abs=2e-4)

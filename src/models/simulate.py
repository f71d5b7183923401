"""The coupled vehicle–structure time loop and its :class:`Result`.

One call runs one car over a (possibly moving, possibly kinked) track:

* the structure (SDOF, :mod:`models.structure`) is shaken by the ground acceleration and
  loaded by the sum of the lateral wheel–rail forces of the car;
* the car (31 DOF, :mod:`models.vehicle`) runs at constant speed ``V`` on the structure top;
  the track under wheelset ``i`` sits at ``y_track = u_top(t) + y_irr(x_i + V t)``;
* optionally the track also moves as a field ``y(x, t)`` (:class:`models.track_field.TrackField`,
  a line of structures, paper [R1] §4.2): each wheelset samples its offset, slope and material
  velocity at its own ``x_i + V t``, so ``y_track += y(x_i, t)`` and the rail moves laterally at
  ``dy/dt + V dy/dx`` (the creepage sees the material velocity ``dy/dt``). The field is one-way
  (the car does not load it; mass ratio about 20, docs/line.md);
* each of the 8 wheels carries Hertz, creep and rail-tilting forces (:mod:`models.contact`).

Integrator: velocity Verlet with one force evaluation per step; velocity-dependent forces
(dampers, creep, contact damping) see the predicted velocity ``v_n + dt a_n``. Maxwell dampers
(``damper_model="maxwell"``, the default since issue 9) instead advance their internal state
exactly over the step from the new positions (:func:`models.vehicle.maxwell_step`), once per
step. The structure is advanced first in each step (its own Verlet,
:func:`models.structure.structure_step`) with the car's force from the previous step (mass ratio
~54, so the one-step lag is harmless).

When any wheelset's lateral wheel–rail displacement exceeds ``derailment_displacement`` of
:class:`models.wheel_rail.WheelRailParams` (70 mm, :data:`DERAIL_LIMIT`) the car is derailed: its
integration stops there, the structure runs on (unloaded) to the end of the input so that the
response indices cover the whole input.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from models import contact_geometry
from models._jit import inline_kernel, kernel
from models.contact import (
    C_B0,
    C_DERAIL,
    C_MU,
    C_R0,
    N_WSTATE,
    SPIN_FORCE_TOL,
    SPIN_OUTER,
    W_CG,
    W_FN,
    W_FY,
    W_R,
    W_TY,
    W_VR,
    W_XI,
    W_Y,
    contact_arrays,
    creep_table,
    rail_solve,
    roll_cell,
    spin_balance,
    spin_step,
    static_contact,
    static_contact_point,
    wheel_loads,
)
from models.structure import S_A, S_U, S_V, StructureParams, structure_arrays, structure_state, structure_step
from models.track import lookup as _lookup
from models.track import track_table
from models.track_field import TrackField, field_sample
from models.vehicle import (
    BODY,
    BOGIE,
    N_DOF,
    WHEELSET,
    VehicleParams,
    maxwell_step,
    maxwell_table,
    vehicle_model,
)
from models.wheel_rail import WheelRailParams

__all__ = ["DERAIL_LIMIT", "DT_DEFAULT", "Result", "simulate", "warmup"]

DT_DEFAULT = 5e-4  # target integrator step [s] (convergence: docs/vehicle-model.md, §4 of validation)
DERAIL_LIMIT = 0.070  # default lateral wheel-rail displacement at derailment [m] (contact key)
SPEED_MAX = 200.0  # fastest running speed the model accepts [m/s] (720 km/h)
DT_MAX = 0.002  # largest integrator step [s]: beyond ~2 ms the Hertz contact (~175 Hz) is unstable
_BLOWUP = 10.0  # |DOF| beyond which a run is declared unstable [m or rad]
# |rail head deflection| beyond which a run is declared unstable [m]: a spurious rail-solve root
# (seen at 0.3 m) and not a state of the track. 0.25 m is 7.5 MN on the 3e7 N/m rail-tilt
# spring; a bound of 3 cm (0.9 MN) also caught real flange impacts of kinks at 420 km/h
RAIL_ABSURD = 0.25
LATERAL_DOFS = (BODY, *BOGIE, *WHEELSET)  # the y DOF of every body (initial_lateral_offset)

# history channels
H_LAT, H_LIFT, H_Q, H_P = 0, 4, 12, 20
H_BODY_Y, H_BODY_PHI, H_BODY_Z = 28, 29, 30
H_TX, H_SPIN = 31, 39  # per wheel: forward creep force [N]; per wheelset: axle spin / V [1/m]
N_HIST = 43
# scalar outputs of the kernel
R_DERAILED, R_TDERAIL, R_MAXLAT, R_MAXLIFT, R_NSTEPS, R_STATUS, R_STEP_BAD, R_WHEELSET = range(8)
N_SCAL = 8


@dataclass(frozen=True)
class Result:
    """Outcome of one run (SI units).

    ``n_steps`` counts vehicle integration steps (they stop at derailment); ``duration`` is the
    simulated time of the structure (the whole input, or ``t_end``); ``wall_time`` is the time
    spent in the compiled kernel. Structure indices are NaN when there is no structure.
    ``derail_wheelset`` is the index (order of :attr:`models.vehicle.VehicleModel.x_wheelset`)
    of the wheelset whose lateral displacement crossed the derailment displacement first, and
    ``x_derail`` [m] its position along the track then (chainage of a
    :class:`~models.track_field.TrackField`, whose ``x_origin`` is added); both NaN without a
    derailment.

    Examples
    --------
    >>> [f.name for f in dataclasses.fields(Result)][:4]
    ['derailed', 't_derail', 'max_lateral', 'max_lift']
    >>> "histories" in [f.name for f in dataclasses.fields(Result)]
    True
    """

    derailed: bool
    t_derail: float
    max_lateral: float
    max_lift: float
    psa: float
    psa_rel: float
    psv: float
    psd: float
    si: float
    fs: float
    teq_prime: float
    residual: float
    duration: float
    n_steps: int
    wall_time: float
    status: str
    reason: str
    histories: dict | None = field(default=None, repr=False, compare=False)
    derail_wheelset: float = math.nan
    x_derail: float = math.nan

    def scalars(self) -> dict:
        """Every field except ``histories``."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "histories"}


@kernel
def _forces(q, v, t, ag, u_top, v_top, minv, kc_ptr, kc_col, kc_val, stop_idx, stop_coef,
            stop_par, xws, wsload, cp, tab, te0, tinv_de, ta0, tinv_da, n_roll, speed, inv_v,
            inv_dt, gyro, spin_iv, omg, wst, trk_x0, trk_dx, trk_y, trk_s, has_track, y_rd, y_rp, xi_w,
            w_out, acc, qv, fld_x, fld_t0, fld_dt, fld_u, fld_v, fld_beta, dmp_idx, dmp_coef,
            dmp_par, dmp_st, ctab):
    """Accelerations ``acc`` of all DOFs; returns the lateral force of the car on the track [N].

    ``dmp_*``: the Maxwell dampers (:class:`models.vehicle.DamperSet`; stroke rows, the
    :func:`~models.vehicle.maxwell_table` coefficients and their (nd, 3) states, advanced here
    once per call, i.e. once per step), or ``None`` for linear dampers (all in C).

    ``y_rd`` rail deflections of the 8 wheels (updated), ``y_rp`` those of the step before
    (updated; their extrapolation starts the rail iteration).

    ``w_out[w, :]`` receives per wheel: u (wheelset lateral relative displacement) [m], lift
    [m], Q (outward force on the rail) [N], P (vertical force) [N], T_x (forward creep force on
    the wheel) [N], the wheelset's axle spin / V [1/m].

    ``omg`` (8,): the axle spins / V [1/m] of the 4 wheelsets, then their values a step before
    (updated); ``wst`` (8, N_WSTATE) per-wheel contact states (:func:`models.contact.rail_solve`);
    ``gyro`` the axle's angular momentum I_y V / r0 [N m s]; ``spin_iv`` I_y V [kg m^3/s] with
    ``vehicle.axle_spin="inertial"`` (the spin a state, :func:`models.contact.spin_step`), 0 for
    the quasi-static torque balance.
    """
    n = q.shape[0]
    for j in range(n):
        qv[j] = q[j]
        qv[n + j] = v[j]
    # linear suspension: acc = -(K q + C v), [K C] stored sparse by rows (~250 of 1922 entries)
    for i in range(n):
        acc_i = 0.0
        for k in range(kc_ptr[i], kc_ptr[i + 1]):
            acc_i -= kc_val[k] * qv[kc_col[k]]
        acc[i] = acc_i
    # Maxwell dampers (relief valve + series spring); None: Numba prunes the branch
    if dmp_idx is not None:
        for s in range(dmp_idx.shape[0]):
            d = 0.0
            for m in range(6):
                k = dmp_idx[s, m]
                if k >= 0:
                    d += dmp_coef[s, m] * q[k]
            f = maxwell_step(dmp_par, dmp_st, s, d, inv_dt)
            for m in range(6):
                k = dmp_idx[s, m]
                if k >= 0:
                    acc[k] -= f * dmp_coef[s, m]
    # bilinear stoppers
    for s in range(stop_idx.shape[0]):
        d = 0.0
        for m in range(6):
            k = stop_idx[s, m]
            if k >= 0:
                d += stop_coef[s, m] * q[k]
        gap = stop_par[s, 0]
        if d > gap:
            f = -stop_par[s, 1] * (d - gap)
        elif d < -gap:
            f = -stop_par[s, 1] * (d + gap)
        else:
            continue
        for m in range(6):
            k = stop_idx[s, m]
            if k >= 0:
                acc[k] += f * stop_coef[s, m]
    # wheel-rail contact
    f_track = 0.0
    r0 = cp[C_R0]
    b0 = cp[C_B0]
    mu = cp[C_MU]
    for i in range(4):
        b = 15 + 4 * i
        x = xws[i] + speed * t
        y_tr = u_top
        vy_tr = v_top
        v_rail = v_top
        if has_track:
            y_tr += _lookup(x, trk_x0, trk_dx, trk_y)
            vy_tr += speed * _lookup(x, trk_x0, trk_dx, trk_s)
        if fld_u is not None:  # None: Numba prunes the branch at compile time
            yf, sf, tf = field_sample(x, t, fld_x, fld_t0, fld_dt, fld_u, fld_v, fld_beta)
            y_tr += yf
            vy_tr += tf + speed * sf
            v_rail += tf
        u = q[b] - y_tr
        udot = v[b] - vy_tr
        phi = q[b + 2]
        phid = v[b + 2]
        psi = q[b + 3]
        psid = v[b + 3]
        # rolled wheelset: each wheel's profile origin (tape-circle point, at +-b0 and -r0 from
        # the axle centre) moves with the exact rotation; the table takes the profile's roll
        cph, sph = _cos_sin(phi)
        # axle spin: start from the extrapolation of the last two steps, balance the torque,
        # redo the rail solves while the spin still moves (rarely more than once)
        om = 2.0 * omg[i] - omg[4 + i]
        for it in range(SPIN_OUTER):
            for side in range(2):
                w = 2 * i + side
                sgn = 1.0 - 2.0 * side
                alpha = sgn * phi
                ia, ib, fa = roll_cell(ta0, tinv_da, n_roll, alpha)
                e_w = sgn * (u + r0 * sph) + b0 * (cph - 1.0)
                ed_w = sgn * (udot + r0 * cph * phid) - b0 * sph * phid
                z_o = q[b + 1] + sgn * b0 * sph + r0 * (1.0 - cph)
                yc = sgn * (b0 + xi_w[w])
                zd_l = v[b + 1] + yc * phid
                v_eta = sgn * (v[b] + r0 * phid - v_rail - speed * psi)
                y_old = y_rd[w]
                guess = 2.0 * y_old - y_rp[w] if it == 0 else wst[w, W_Y]
                rail_solve(cp, tab, te0, tinv_de, ia, ib, fa, cph, sgn * sph, sgn, e_w, z_o,
                           ed_w, zd_l, v_eta, psid, om, y_old, guess, inv_dt, inv_v, wst[w],
                           ctab)
            if spin_iv > 0.0:  # the spin a state: one step on from the rail solves' forces
                om = spin_step(wst[2 * i], wst[2 * i + 1], om, omg[i], spin_iv * inv_dt, mu, ctab)
                break
            om = spin_balance(wst[2 * i], wst[2 * i + 1], om, mu, ctab)
            if wst[2 * i, W_FN] <= 0.0 and wst[2 * i + 1, W_FN] <= 0.0:
                # airborne axle: no torque, so it keeps the last step's spin (spin_balance
                # returns the guess, an extrapolation that would drift on at the last slope)
                om = omg[i]
            # the rail solves saw the old spin through T_y only: redo them if T_y moved
            stl = wst[2 * i]
            str_ = wst[2 * i + 1]
            if (abs(stl[W_TY] - stl[W_FY]) * stl[W_CG] <= SPIN_FORCE_TOL
                    and abs(str_[W_TY] - str_[W_FY]) * str_[W_CG] <= SPIN_FORCE_TOL):
                break
        omg[4 + i] = omg[i]
        omg[i] = om
        for side in range(2):
            w = 2 * i + side
            sgn = 1.0 - 2.0 * side
            st = wst[w]
            lat, vert, fx, mz = wheel_loads(st)
            r = st[W_R]
            st[W_VR] = (st[W_Y] - y_rd[w]) * inv_dt  # the rail head's velocity (its inertia)
            y_rp[w] = y_rd[w]
            y_rd[w] = st[W_Y]
            xi_w[w] = st[W_XI]
            yc = sgn * (b0 + st[W_XI])
            fy = sgn * lat
            acc[b] += fy
            acc[b + 1] += vert
            acc[b + 2] += yc * vert + r * fy
            acc[b + 3] += -yc * fx + sgn * mz * st[W_CG]
            f_track -= fy
            w_out[w, 0] = u
            w_out[w, 1] = q[b + 1] + yc * phi
            w_out[w, 2] = -lat
            w_out[w, 3] = vert
            w_out[w, 4] = fx
            w_out[w, 5] = om
        # gyroscopic moments of the spinning axle (angular momentum gyro = I_y V / r0 along +y)
        acc[b + 2] += gyro * psid
        acc[b + 3] -= gyro * phid
        acc[b + 1] -= wsload
    # inertial force of the ground acceleration (frame moving with the ground)
    acc[0] -= ag / minv[0]
    acc[5] -= ag / minv[5]
    acc[10] -= ag / minv[10]
    for i in range(4):
        acc[15 + 4 * i] -= ag / minv[15 + 4 * i]
    for j in range(n):
        acc[j] *= minv[j]
    return f_track


@kernel
def _run(minv, kc_ptr, kc_col, kc_val, stop_idx, stop_coef, stop_par, xws, wsload, cp, tab, te0,
         tinv_de, ta0, tinv_da, gyro, spin_iv, omega0, speed, ag, n_sub, dt, ps, ss, has_struct, trk_x0,
         trk_dx, trk_y, trk_s, has_track,
         y_rd, xi_w, s_hist, v_hist, record, scal, fld_x, fld_t0, fld_dt, fld_u, fld_v, fld_beta,
         dmp_idx, dmp_coef, dmp_par, dmp_st, dmp_hist, q0, ctab):
    """Whole time loop (symbols in the module docstring).

    ``ag`` (n_in,) ground acceleration at the input rate; ``n_sub`` integrator steps per input
    interval of ``dt`` [s] each; ``s_hist`` (n_in, 4) structure u, v, a_rel, a_abs at the input
    rate; ``v_hist`` (n_in, N_HIST) vehicle channels when ``record``; ``scal`` (N_SCAL,) outputs.
    ``dmp_*``: Maxwell dampers (see :func:`_forces`; ``dmp_hist`` (n_in, nd) their forces when
    ``record``), all ``None`` with linear dampers. ``q0`` (n,) initial displacements [m, rad]
    (zeros: the static equilibrium; :func:`simulate` ``initial_lateral_offset``).
    """
    n = minv.shape[0]
    q = q0.copy()
    v = np.zeros(n)
    a = np.zeros(n)
    vh = np.zeros(n)
    qv = np.zeros(2 * n)
    w_out = np.zeros((8, 6))
    y_rp = y_rd.copy()
    omg = np.full(8, omega0)  # axle spin / V [1/m]: 4 wheelsets, then their values a step before
    wst = np.zeros((8, N_WSTATE))
    n_roll = tab.shape[0]
    n_in = ag.shape[0]
    inv_v = 1.0 / max(speed, 1.0)
    inv_dt = 1.0 / dt
    derail_at = cp[C_DERAIL]
    f_ext = 0.0
    running = True
    derailed = False
    t_derail = np.nan
    max_lat = 0.0
    max_lift = 0.0
    n_steps = 0
    status = 0
    f_ext = _forces(q, v, 0.0, ag[0], ss[S_U], ss[S_V], minv, kc_ptr, kc_col, kc_val, stop_idx, stop_coef,
                    stop_par, xws, wsload, cp, tab, te0, tinv_de, ta0, tinv_da, n_roll, speed,
                    inv_v, inv_dt, gyro, spin_iv, omg, wst, trk_x0, trk_dx, trk_y, trk_s, has_track, y_rd,
                    y_rp, xi_w, w_out, a, qv,
                    fld_x, fld_t0, fld_dt, fld_u, fld_v, fld_beta, dmp_idx, dmp_coef, dmp_par, dmp_st,
                    ctab)
    s_hist[0, 0] = ss[S_U]
    s_hist[0, 1] = ss[S_V]
    s_hist[0, 2] = ss[S_A]
    s_hist[0, 3] = ss[S_A] + ag[0]
    if record:
        _record(v_hist, 0, w_out, q)
    for k in range(n_in - 1):
        a0 = ag[k]
        da = (ag[k + 1] - a0) / n_sub
        just_stopped = False
        for j in range(n_sub):
            step = k * n_sub + j + 1
            t = step * dt
            ag_now = a0 + da * (j + 1)
            if has_struct:
                structure_step(ps, ss, ag_now, f_ext if running else 0.0, dt)
            if not running:
                continue
            for m in range(n):
                vh[m] = v[m] + 0.5 * dt * a[m]
                q[m] += dt * vh[m]
                v[m] = vh[m] + 0.5 * dt * a[m]  # predictor v_n + dt a_n
            f_ext = _forces(q, v, t, ag_now, ss[S_U], ss[S_V], minv, kc_ptr, kc_col, kc_val,
                            stop_idx, stop_coef, stop_par, xws, wsload, cp, tab, te0, tinv_de,
                            ta0, tinv_da, n_roll, speed, inv_v, inv_dt, gyro, spin_iv, omg, wst, trk_x0,
                            trk_dx, trk_y, trk_s, has_track,
                            y_rd, y_rp, xi_w, w_out, a, qv, fld_x, fld_t0, fld_dt, fld_u,
                            fld_v, fld_beta, dmp_idx, dmp_coef, dmp_par, dmp_st, ctab)
            for m in range(n):
                v[m] = vh[m] + 0.5 * dt * a[m]
            n_steps += 1
            for i in range(4):
                u = abs(w_out[2 * i, 0])
                if u > max_lat:
                    max_lat = u
            for w in range(8):
                if w_out[w, 1] > max_lift:
                    max_lift = w_out[w, 1]
            if not (max_lat < 1.0) or _rail_absurd(y_rd):  # NaN, or a jump no derailment makes
                status = 1
                running = False
                scal[R_STEP_BAD] = n_steps
            elif max_lat > derail_at and _absurd(q, v):  # blow-up, not a derailment
                status = 1
                running = False
                scal[R_STEP_BAD] = n_steps
            elif max_lat > derail_at:
                running = False
                derailed = True
                just_stopped = True
                t_derail = t
                w_max = 0.0
                for i in range(4):
                    if abs(w_out[2 * i, 0]) > w_max:
                        w_max = abs(w_out[2 * i, 0])
                        scal[R_WHEELSET] = i
        s_hist[k + 1, 0] = ss[S_U]
        s_hist[k + 1, 1] = ss[S_V]
        s_hist[k + 1, 2] = ss[S_A]
        s_hist[k + 1, 3] = ss[S_A] + ag[k + 1]
        if running:
            if not math.isfinite(f_ext) or _absurd(q, v):
                status = 1
                running = False
                scal[R_STEP_BAD] = n_steps
        if record:
            if running or just_stopped:
                _record(v_hist, k + 1, w_out, q)
            else:
                for c in range(v_hist.shape[1]):
                    v_hist[k + 1, c] = np.nan
        if dmp_hist is not None:
            if record:
                for c in range(dmp_hist.shape[1]):
                    dmp_hist[k + 1, c] = dmp_st[c, 2] if (running or just_stopped) else np.nan
    scal[R_DERAILED] = 1.0 if derailed else 0.0
    scal[R_TDERAIL] = t_derail
    scal[R_MAXLAT] = max_lat
    scal[R_MAXLIFT] = max_lift
    scal[R_NSTEPS] = n_steps
    scal[R_STATUS] = status


def _spin_iv(vehicle: VehicleParams, speed: float) -> float:
    """``I_y V`` [kg m^3/s] of the inertial axle spin, 0 for the quasi-static balance."""
    return vehicle.wheelset_iy * float(speed) if vehicle.axle_spin == "inertial" else 0.0


@inline_kernel
def _cos_sin(x):
    """cos and sin [1] of a wheelset roll angle [rad]: Taylor series below 0.15 rad (error
    < 1e-11; two library calls cost more than the rest of the wheelset kinematics)."""
    if abs(x) < 0.15:
        x2 = x * x
        c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0))))
        s = x * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362880.0)))))
        return c, s
    return math.cos(x), math.sin(x)


@inline_kernel
def _rail_absurd(y_rd):
    """True when a rail deflection is non-finite or beyond :data:`RAIL_ABSURD`: a rail solve
    that found a spurious root (a contact beyond the wheel's faces), not a state of the track."""
    for w in range(y_rd.shape[0]):
        if not (abs(y_rd[w]) < RAIL_ABSURD):
            return True
    return False


@inline_kernel
def _absurd(q, v):
    """True when the state is non-finite or beyond anything a car can do (|DOF| > 10 m or rad,
    |rate| > 1000, wheelset lateral speed > 50 m/s).

    Lateral translations are exempt from the 10 m bound: after a single-angle kink the track
    itself heads off at theta, so a car that follows it travels tens of metres sideways in a long
    run (their offset from the rail is bounded by the wheel-rail check instead)."""
    for m in range(q.shape[0]):
        lateral = m == 0 or m == 5 or m == 10 or (m >= 15 and (m - 15) % 4 == 0)
        if not (lateral or abs(q[m]) < _BLOWUP) or not (abs(q[m]) < 1e6) or not (abs(v[m]) < 1e3):
            return True
    for b in (15, 19, 23, 27):
        if not (abs(v[b]) < 50.0):
            return True
    return False


@inline_kernel
def _record(v_hist, k, w_out, q):
    for i in range(4):
        v_hist[k, H_LAT + i] = w_out[2 * i, 0]
    for w in range(8):
        v_hist[k, H_LIFT + w] = w_out[w, 1]
        v_hist[k, H_Q + w] = w_out[w, 2]
        v_hist[k, H_P + w] = w_out[w, 3]
        v_hist[k, H_TX + w] = w_out[w, 4]
    for i in range(4):
        v_hist[k, H_SPIN + i] = w_out[2 * i, 5]
    v_hist[k, H_BODY_Y] = q[0]
    v_hist[k, H_BODY_PHI] = q[2]
    v_hist[k, H_BODY_Z] = q[1]


def _prepare(vehicle: VehicleParams, wheel_rail: WheelRailParams):
    model = vehicle_model(vehicle, wheel_rail)
    tab = contact_geometry.contact_table_2d(wheel_rail)
    load = model.wheelset_load / 2.0
    y0, dz0, zeta0, r_s = static_contact(wheel_rail, load)
    cp = contact_arrays(wheel_rail, dz0, zeta0, y0, r_s)
    kc = np.hstack([model.K, model.C])
    ptr = np.zeros(N_DOF + 1, dtype=np.int64)
    cols, vals = [], []
    for i in range(N_DOF):
        nz = np.flatnonzero(kc[i])
        cols.append(nz)
        vals.append(kc[i, nz])
        ptr[i + 1] = ptr[i] + nz.size
    csr = (ptr, np.concatenate(cols).astype(np.int64), np.concatenate(vals))
    xi0 = static_contact_point(wheel_rail, load)
    return model, tab, cp, csr, y0, xi0, r_s


def _inv_step(step: float) -> float:
    return 1.0 / step if step > 0.0 else 0.0


def car_accelerations(vehicle: VehicleParams, wheel_rail: WheelRailParams, speed: float):
    """The time loop's own force function as ``acc(q, v)`` of the car on a rigid straight track.

    For linearisation (:mod:`models.modes`): each call runs :func:`_forces` (the kernel the
    integrator calls every step) from the static contact state (rail deflections, axle spins
    at rest), so the result depends on ``(q, v)`` only. Two things differ from a time step, both
    because they are states of the step rather than of the car: the rail's own velocity
    ``(y_r - y_r,old)/dt`` is left out of the creepage and the contact damping (``inv_dt = 0``:
    the rail head is the massless spring it is), and the yaw and lateral dampers are their
    linear dashpots (``damper_model="linear"``): the Maxwell elements' relief is not reached in
    small motion, and their series spring (corner ~8 Hz) lies above the car's modes.

    Parameters
    ----------
    vehicle : VehicleParams
    wheel_rail : WheelRailParams
    speed : float
        Running speed V [m/s].

    Returns
    -------
    callable
        ``acc(q, v) -> ndarray`` of shape (31,): accelerations [m/s^2, rad/s^2] at displacements
        ``q`` [m, rad] and velocities ``v`` [m/s, rad/s] (zeros: the static equilibrium).

    Examples
    --------
    >>> from models.vehicle import VehicleParams
    >>> acc = car_accelerations(VehicleParams(), WheelRailParams(), 70.0)  # doctest: +SKIP
    >>> bool(np.max(np.abs(acc(np.zeros(31), np.zeros(31)))) < 1e-6)  # at rest  # doctest: +SKIP
    True
    """
    if not (math.isfinite(speed) and 0.0 < speed <= SPEED_MAX):
        raise ValueError(f"speed={speed!r} m/s is out of range; valid range is (0, {SPEED_MAX:g}] m/s")
    veh = dataclasses.replace(vehicle, damper_model="linear")
    model, tab, cp, (kc_ptr, kc_col, kc_val), y0, xi0, r_s = _prepare(veh, wheel_rail)
    minv = 1.0 / model.mass
    ctab = creep_table(wheel_rail)
    gyro = veh.wheelset_iy * float(speed) / wheel_rail.wheel_radius
    spin_iv = _spin_iv(veh, speed)
    n = N_DOF
    args_static = (np.full(8, y0), np.full(8, xi0), 1.0 / r_s)

    def acc(q: np.ndarray, v: np.ndarray) -> np.ndarray:
        y_rd = args_static[0].copy()
        y_rp = y_rd.copy()
        xi_w = args_static[1].copy()
        omg = np.full(8, args_static[2])
        wst = np.zeros((8, N_WSTATE))
        out = np.zeros(n)
        _forces(np.ascontiguousarray(q, dtype=np.float64), np.ascontiguousarray(v, dtype=np.float64),
                0.0, 0.0, 0.0, 0.0, minv, kc_ptr, kc_col, kc_val, model.stop_idx, model.stop_coef,
                model.stop_par, model.x_wheelset, model.wheelset_load, cp, tab.data, tab.e0,
                1.0 / tab.de, tab.a0, _inv_step(tab.da), tab.data.shape[0], float(speed),
                1.0 / float(speed), 0.0, gyro, spin_iv, omg, wst, 0.0, 1.0, np.zeros(2), np.zeros(2), False,
                y_rd, y_rp, xi_w, np.zeros((8, 6)), out, np.zeros(2 * n), None, 0.0, 1.0, None,
                None, 1.0, None, None, None, None, ctab)
        return out

    return acc


def simulate(
    vehicle: VehicleParams,
    wheel_rail: WheelRailParams,
    structure: StructureParams | None,
    ground_acc: np.ndarray,
    dt_input: float,
    speed: float,
    track=None,
    *,
    dt: float | None = None,
    t_end: float | None = None,
    histories: bool = False,
    initial_lateral_offset: float = 0.0,
) -> Result:
    """Run one car over one structure (or a rigid track) under one ground motion.

    Parameters
    ----------
    vehicle : VehicleParams
    wheel_rail : WheelRailParams
    structure : StructureParams or None
        ``None``: rigid track that does not move (ground motion ignored; indices NaN), unless a
        :class:`~models.track_field.TrackField` is given as ``track``: then the ground motion
        acts on the car and the field moves the track relative to the ground.
    ground_acc : np.ndarray
        Ground acceleration [m/s^2] sampled at ``dt_input``; linearly interpolated.
    dt_input : float
        Input sampling interval [s].
    speed : float
        Running speed V [m/s] (> 0).
    track : TrackParams or TrackField or None
        Lateral track irregularity (kinks at structure boundaries); ``None``: straight. A
        :class:`~models.track_field.TrackField` is a moving track y(x, t) (a line of
        structures), sampled by every wheelset at its own position; it adds to the structure
        top (when there is one). Response indices then come from ``track.reference`` when
        there is no structure (NaN without one).
    dt : float, optional
        Integrator step target [s] (default :data:`DT_DEFAULT`); the step used divides
        ``dt_input`` evenly.
    t_end : float, optional
        Simulated time [s]; default the input duration ``(len(ground_acc) - 1) dt_input``.
        Beyond the input the ground is at rest.
    histories : bool
        Also return time histories at the input rate.
    initial_lateral_offset : float
        Rigid lateral shift of the whole car relative to the track at t = 0 [m] (+ = left;
        body, bogies and wheelsets alike, at rest, so the suspension is unstrained), in
        [-0.01, 0.01] m. Default 0: the static equilibrium (the ensemble members of
        :mod:`sweep.studies` use sub-millimetre offsets).

    Returns
    -------
    Result

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.1 (31-DOF car, contact, 70 mm derailment bound),
    §2.2 (structure), Fig. 3 (kinks).

    Examples
    --------
    Vehicle A at 252 km/h (70 m/s) on a rigid, straight track for 0.1 s: it stays on the rails.
    Skipped when the doctests run: compiling the time loop takes tens of seconds on a cold
    Numba cache (the simulate tests exercise it).

    >>> from models.vehicle import VehicleParams
    >>> r = simulate(VehicleParams(), WheelRailParams(), None, np.zeros(11), 0.01, 70.0)  # doctest: +SKIP
    >>> r.status, r.derailed, round(r.duration, 6)  # doctest: +SKIP
    ('ok', False, 0.1)
    """
    ag = np.ascontiguousarray(np.asarray(ground_acc, dtype=np.float64).ravel())
    if ag.size < 2:
        raise ValueError(f"ground_acc has {ag.size} samples; need at least 2")
    if not np.all(np.isfinite(ag)):
        raise ValueError("ground_acc contains NaN or inf values [m/s^2]")
    if not (math.isfinite(dt_input) and dt_input > 0.0):
        raise ValueError(f"dt_input={dt_input!r} s is out of range; valid range is (0, inf) s")
    if not (math.isfinite(speed) and 0.0 < speed <= SPEED_MAX):
        raise ValueError(f"speed={speed!r} m/s is out of range; valid range is (0, {SPEED_MAX:g}] m/s")
    dt_target = DT_DEFAULT if dt is None else float(dt)
    if not (math.isfinite(dt_target) and 0.0 < dt_target <= DT_MAX):
        raise ValueError(f"dt={dt!r} s is out of range; valid range is (0, {DT_MAX:g}] s")
    n_sub = max(1, int(math.ceil(dt_input / dt_target - 1e-9)))
    h = dt_input / n_sub
    duration_in = (ag.size - 1) * dt_input
    t_sim = duration_in if t_end is None else float(t_end)
    if not (math.isfinite(t_sim) and t_sim > 0.0):
        raise ValueError(f"t_end={t_end!r} s is out of range; valid range is (0, inf) s")
    n_in = int(round(t_sim / dt_input)) + 1
    y_off = float(initial_lateral_offset)
    if not (math.isfinite(y_off) and abs(y_off) <= 0.01):
        raise ValueError(f"initial_lateral_offset={initial_lateral_offset!r} m is out of range; "
                         "valid range is [-0.01, 0.01] m")
    if n_in <= ag.size:
        ag_run = ag[:n_in].copy()
    else:
        ag_run = np.concatenate([ag, np.zeros(n_in - ag.size)])
    if n_in < 2:
        raise ValueError(f"t_end={t_end!r} s is shorter than one input step {dt_input} s")

    fld = track if isinstance(track, TrackField) else None
    if fld is not None:
        track = None
    model, tab, cp, (kc_ptr, kc_col, kc_val), y0, xi0, r_s = _prepare(vehicle, wheel_rail)
    minv = 1.0 / model.mass
    if structure is not None:
        ps = structure_arrays(structure)
        has_struct = True
    else:
        ps = np.zeros(16)
        has_struct = False
        if fld is None:
            ag_run = np.zeros_like(ag_run)
    ss = structure_state()
    if fld is not None:
        fld_args = (fld.x, float(fld.t0), float(fld.dt), fld.u, fld.v, float(fld.beta))
    else:  # None arrays: the kernel is compiled without the field branch (default path unchanged)
        fld_args = (None, 0.0, 1.0, None, None, 1.0)
    if track is not None and track.shape != "straight" and track.angle != 0.0:
        x_lo = float(model.x_wheelset.min()) - 5.0
        x_hi = float(model.x_wheelset.max()) + speed * (n_in - 1) * dt_input + 5.0
        trk_x0, trk_dx, trk_y, trk_s = track_table(track, x_lo, x_hi)
        has_track = True
    else:
        trk_x0, trk_dx, trk_y, trk_s = 0.0, 1.0, np.zeros(2), np.zeros(2)
        has_track = False
    y_rd = np.full(8, y0)
    xi_w = np.full(8, xi0)
    s_hist = np.zeros((n_in, 4))
    v_hist = np.zeros((n_in if histories else 1, N_HIST))
    scal = np.zeros(N_SCAL)
    scal[R_WHEELSET] = -1.0
    dmp = model.dampers
    if dmp is not None:
        dmp_args = (dmp.idx, dmp.coef, maxwell_table(dmp.par, h), np.zeros((dmp.idx.shape[0], 3)),
                    np.zeros((n_in if histories else 1, dmp.idx.shape[0])))
    else:  # None arrays: the kernel is compiled without the damper branch (default path unchanged)
        dmp_args = (None, None, None, None, None)
    q0 = np.zeros(N_DOF)
    if y_off != 0.0:
        q0[list(LATERAL_DOFS)] = y_off
    t0 = time.perf_counter()
    _run(minv, kc_ptr, kc_col, kc_val, model.stop_idx, model.stop_coef, model.stop_par, model.x_wheelset,
         model.wheelset_load, cp, tab.data, tab.e0, 1.0 / tab.de, tab.a0, _inv_step(tab.da),
         vehicle.wheelset_iy * float(speed) / wheel_rail.wheel_radius, _spin_iv(vehicle, speed),
         1.0 / r_s, float(speed),
         ag_run, n_sub, h, ps, ss, has_struct, trk_x0, trk_dx, trk_y, trk_s,
         has_track, y_rd, xi_w, s_hist, v_hist, histories, scal, *fld_args, *dmp_args, q0,
         creep_table(wheel_rail))
    wall = time.perf_counter() - t0

    status = "ok" if scal[R_STATUS] == 0 else "unstable"
    reason = ""
    if status == "unstable":
        reason = (f"non-finite or absurd vehicle state (|non-lateral DOF| > {_BLOWUP:g}, wheelset speed > "
                  f"50 m/s, wheel-rail offset > 1 m or rail deflection > {RAIL_ABSURD:g} m) after "
                  f"{int(scal[R_STEP_BAD])} steps at dt={h:.3g} s")
    if has_struct and status == "ok":
        from models.indices import structure_indices

        ind = structure_indices(dt_input, s_hist[:, 3], s_hist[:, 2], s_hist[:, 1],
                                s_hist[:, 0]).as_dict()
    elif fld is not None and fld.reference is not None and status == "ok":
        from models.indices import structure_indices

        ref = fld.reference
        ind = structure_indices(float(ref["dt"]), ref["acc_abs"], ref["acc_rel"], ref["vel"],
                                ref["disp"]).as_dict()
    else:
        ind = dict.fromkeys(("psa", "psa_rel", "psv", "psd", "si", "fs", "teq_prime",
                             "residual"), float("nan"))
    hist = None
    if histories:
        hist = {
            "time": dt_input * np.arange(n_in),
            "lateral": v_hist[:, H_LAT : H_LAT + 4].copy(),
            "lift": v_hist[:, H_LIFT : H_LIFT + 8].copy(),
            "Q": v_hist[:, H_Q : H_Q + 8].copy(),
            "P": v_hist[:, H_P : H_P + 8].copy(),
            "Tx": v_hist[:, H_TX : H_TX + 8].copy(),
            "spin": v_hist[:, H_SPIN : H_SPIN + 4].copy(),
            "body_y": v_hist[:, H_BODY_Y].copy(),
            "body_roll": v_hist[:, H_BODY_PHI].copy(),
            "body_z": v_hist[:, H_BODY_Z].copy(),
            "structure_disp": s_hist[:, 0].copy(),
            "structure_acc": s_hist[:, 3].copy(),
            "ground_acc": ag_run.copy(),
        }
        if dmp is not None:
            hist["damper_force"] = dmp_args[4].copy()
    derailed = bool(scal[R_DERAILED] > 0.5)
    iw = int(scal[R_WHEELSET])
    x_derail = math.nan
    if derailed and iw >= 0:
        x_derail = (float(model.x_wheelset[iw]) + float(speed) * float(scal[R_TDERAIL])
                    + (float(fld.x_origin) if fld is not None else 0.0))
    return Result(
        derailed=derailed,
        t_derail=float(scal[R_TDERAIL]),
        max_lateral=float(scal[R_MAXLAT]),
        max_lift=float(max(scal[R_MAXLIFT], 0.0)),
        psa=ind["psa"], psa_rel=ind["psa_rel"], psv=ind["psv"], psd=ind["psd"], si=ind["si"],
        fs=ind["fs"], teq_prime=ind["teq_prime"], residual=ind["residual"],
        duration=float((n_in - 1) * dt_input),
        n_steps=int(scal[R_NSTEPS]),
        wall_time=float(wall),
        status=status,
        reason=reason,
        histories=hist,
        derail_wheelset=float(iw) if derailed and iw >= 0 else math.nan,
        x_derail=x_derail,
    )


def warmup() -> None:
    """Compile (or load from cache) the kernel on a tiny case.

    Examples
    --------
    Skipped when the doctests run, for the same reason as :func:`simulate`'s example.

    >>> warmup()  # doctest: +SKIP
    """
    from models.structure import StructureParams as _SP

    ag = np.zeros(11)
    simulate(VehicleParams(), WheelRailParams(), _SP(khy="linear"), ag, 0.01, 70.0)
    simulate(VehicleParams(), WheelRailParams(), None, ag, 0.01, 70.0)


assert N_DOF == 31

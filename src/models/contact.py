"""Wheel–rail contact: profiles → contact tables, Hertz normal force, Kalker creep, rail tilting.

Geometry (built once per :class:`WheelRailParams`, interpolated inside kernels)
---------------------------------------------------------------------------------
Each wheel is described in its own cross-section with a lateral coordinate pointing
*outward* (away from the track centre, toward the field side). The flange is on the inner
(gauge) side. For a lateral offset ``e`` of the wheel relative to its rail (``e > 0``: the wheel
moves outward, so its flange approaches the rail's gauge corner) the rigid contact point is the
minimum of the vertical gap between the wheel surface ``w(xi)`` (height above the nominal
contact level, ``xi`` on the wheel, outward) and the rail head ``z_r(eta)`` (``eta`` on the rail):

    gap(eta; e) = w(eta - e) - z_r(eta),    eta* = argmin gap,    xi* = eta* - e

and the table stores, as functions of ``e``:

* ``zeta``  wheel rise [m]: how far the wheel must rise to touch, ``-min gap`` (0 at e = 0);
  it climbs to the flange height when the contact runs up the flange and stays there while the
  flange tip rides on the rail head; beyond the rail's field corner it drops (the wheel falls off).
* ``gamma`` contact angle [rad], ``atan w'(xi*)`` (> 0 when the normal pushes the wheel inward);
  ``d zeta / d e = tan gamma`` for rigid contact.
* ``r``     rolling radius [m], ``r0 - w(xi*)``.
* ``xi``    contact point on the wheel [m], outward from the tape circle.

Forces per wheel (kernel :func:`wheel_forces`)
----------------------------------------------
The rail head is held by a massless lateral ("rail-tilting") spring ``k_t``; it deflects
outward by ``y_r``, so the wheel sits at ``e_c = e - y_r`` on the deflected rail. With the
vertical overlap ``dz = dz0 + zeta(e_c) - zeta(e_c0) - z_l`` (``z_l``: vertical displacement of
the wheel at the contact point from its static position, ``dz0`` the static overlap) the normal
penetration is ``dn = dz cos gamma`` and

    N = (dn / G)^(3/2) + c_n d(dn)/dt     (Hertz [R16], zero when dn <= 0: the wheel has lifted)

The rail spring balances the wheel's outward force on the rail (a massless head by default;
``rail_head_mass`` adds the head's inertia to the balance, docs/vehicle-model.md),
``k_t y_r = N sin gamma - T_y cos gamma``; ``y_r`` is solved each step to ``RAIL_TOL`` newtons
by a bracketed Newton iteration started from the extrapolated last values (the Hertz contact is
~30 times stiffer than ``k_t``, so the pair acts as the rail-tilting spring in series with a
nearly rigid contact once the flange touches: the "flange force" of Tokunaga et al. 2021 [R1] §2.1).
Where the rigid contact point jumps (two-point contact: for a throat fillet tighter than the
rail's 13 mm gauge corner the contact leaves the tread at 1.4 deg and lands on the 65 deg flange
face) the table's ``gamma`` rises within one cell; the equilibrium then sits on that cell with
``Q ~ k_t (e - e_jump)``, independent of the table step. The Newton derivative therefore carries
the table slopes (``N d sin(gamma)/de`` is 20-50 ``k_t`` there): a fixed number of plain Newton
steps diverged at the jump and made the flange force chatter.

Rolled wheelsets (issue 9): the time loop uses the 2-D tables of
:func:`models.contact_geometry.contact_table_2d`, in ``e`` and the wheel's local roll ``alpha``
(the profile rotated about its tape-circle point), with per-point Hertz constant and Kalker
coefficients from the local curvatures (``contact_mechanics="hertz"``; ``"constant"`` keeps
``hertz_g``, ``creep_f11``, ``creep_f22`` and no spin). :func:`contact_table` is the 1-D table
of the level wheel (``alpha = 0``); docs/contact-geometry.md.

Creep forces in the contact plane follow Kalker's linear theory with spin [R4],
``T_x = -f11 xi_x``, ``T_y = -f22 xi_y - f23 phi``, ``M_z = f23 xi_y - f33 phi``
(``f11, f22 ~ N^(2/3)``, ``f23 ~ N``, ``f33 ~ N^(4/3)``), scaled together by the
Shen–Hedrick–Elkins factor [R5] of ``|(T_x, T_y)|`` against ``mu N`` (:func:`creep_forces`). Creepages:

    xi_x = 1 - r Omega - y_c psi'/V              (longitudinal; y_c lateral arm of the contact)
    xi_y = (v_eta cos gamma + v_z sin gamma)/V  (lateral, in the inclined contact plane)
    phi  = -Omega sin(gamma - alpha) + s psi' cos(gamma)/V   (spin; gamma - alpha: wheel frame)

with ``Omega`` the axle's angular speed / V [1/m], the same for both wheels of a wheelset and set
each step by the torque balance about the axle (:func:`spin_balance`), ``v_eta`` the outward
sliding velocity of the wheel against the rail head (including ``-V psi`` from the yaw angle) and
``v_z`` the vertical velocity of the wheel point. Forces on the wheel: outward
``L = -N sin gamma + T_y cos gamma``, upward ``Z = N cos gamma + T_y sin gamma``, forward ``T_x``,
spin moment ``M_z`` about the normal. Flange climbing is not scripted: on the flange face (steep
``gamma``) the normal force holds the wheel unless the lateral push beats the Nadal-like ratio [R30],
the wheel then rises along ``zeta`` to the flange height, and once the flange tip is on the rail
head (``gamma`` ~ 0) nothing holds it laterally any more.
"""

from __future__ import annotations

import math

import numpy as np

from models._jit import inline_kernel, kernel
from models.creep import (
    FASTSIM_NX,
    FASTSIM_NY,
    LAW_DEFAULT,
    LAW_DEFAULT_LINEAR,
    LAW_FASTSIM_PARABOLIC,
    LAW_POLACH,
    LAW_SHE,
    LAWS,
    fastsim_forces,
    polach_forces,
    table_forces,
    table_forces_linear,
)
from models.wheel_rail import (
    T_A1,
    T_B1,
    T_COS,
    T_G,
    T_K11,
    T_K22,
    T_K23,
    T_K33,
    T_R,
    T_SIN,
    T_TAN,
    T_XI,
    T_ZETA,
    WheelRailParams,
)

__all__ = [
    "contact_arrays",
    "creep_forces",
    "rail_solve",
    "spin_balance",
    "spin_update",
    "static_contact",
    "wheel_forces",
    "wheel_loads",
]


# Kernel parameter vector layout (contact_arrays); C_LAW: the creep law's models.creep code;
# C_DERAIL: the derailment displacement [m] (read by the time loop, not by the contact);
# C_MR: the rail head's effective lateral mass [kg] (0: the massless rail head)
C_KT, C_MU, C_CN, C_R0, C_RS, C_DZ0, C_Z0, C_B0, C_LAW, C_DERAIL, C_MR = range(11)
N_CPARAMS = 11
# the creep-law table argument of the laws that read none (models.creep: any 5-D array)
NO_CREEP_TABLE = np.zeros((1, 1, 1, 1, 4))

# ---------------------------------------------------------------------------------------------
# Kernels
# ---------------------------------------------------------------------------------------------


@inline_kernel
def offset_cell(u, n):
    """Offset cell ``(i, f, flat)`` of a table with ``n`` offset rows at grid coordinate ``u``
    (``(e - e0) / de``): end rows are held outside the table (``flat``: no slope there).

    Examples
    --------
    >>> offset_cell(2.5, 10), offset_cell(12.0, 10), offset_cell(-1.0, 10)
    ((2, 0.5, False), (8, 1.0, True), (0, 0.0, True))
    """
    if u > 0.0 and u < n - 1:
        i = int(u)
        return i, u - i, False
    if u >= n - 1:
        return n - 2, 1.0, True
    return 0, 0.0, True  # below the table, or NaN (a blown-up state is caught by the time loop)


@inline_kernel
def roll_cell(a0, inv_da, n_a, alpha):
    """Roll cell ``(ia, ib, fa)`` of a 2-D table for local roll ``alpha`` [rad] (held at the ends).

    Examples
    --------
    Five rolls from -0.02 rad in steps of 0.01 rad; a single-roll table has one cell:

    >>> roll_cell(-0.02, 100.0, 5, 0.005), roll_cell(-0.02, 100.0, 5, 1.0), roll_cell(0.0, 1.0, 1, 0.3)
    ((2, 3, 0.5), (3, 4, 1.0), (0, 0, 0.0))
    """
    if n_a < 2:
        return 0, 0, 0.0
    ua = (alpha - a0) * inv_da
    if ua > 0.0 and ua < n_a - 1:
        ia = int(ua)
        return ia, ia + 1, ua - ia
    if ua >= n_a - 1:
        return n_a - 2, n_a - 1, 1.0
    return 0, 1, 0.0  # below the grid, or NaN


@inline_kernel
def table_value(tab, ia, ib, fa, i, f, c):
    """Bilinear value of column ``c`` between roll rows ``ia``/``ib`` and offset cells ``i``/``i+1``.

    Examples
    --------
    >>> tab = np.array([[[0.0], [1.0], [2.0]], [[3.0], [4.0], [5.0]]])  # (roll, offset, column)
    >>> table_value(tab, 0, 1, 0.5, 1, 0.5, 0)  # midway in both: mean of 1, 2, 4, 5
    3.0
    """
    ga = 1.0 - fa
    v0 = ga * tab[ia, i, c] + fa * tab[ib, i, c]
    v1 = ga * tab[ia, i + 1, c] + fa * tab[ib, i + 1, c]
    return v0 + f * (v1 - v0)


# Rail-equilibrium solve: stop when the force residual is below this [N] (the forces are ~1e4-1e5 N).
# Issue 17 measured 5 N: 1.13x faster, limit ladders moved only inside their round-off bands
# (docs/ladder-comparison.md), but the stopping decision then flips with round-off: the lock run
# of tests/models/test_dampers.py moved by 3e-5 under a 1e-12 speed change and by 2.6e-4 on the
# generic CPU target (1e-6 and 5e-6 at 0.5 N). Kept at 0.5 N.
RAIL_TOL = 0.5
RAIL_MAXIT = 16
RAIL_STEP_MAX = 2e-3  # [m] largest iteration step (deflections are < 7 mm; steps are ~um)
# Spin balance of a wheelset: Newton on the axle torque; stop when the spin creepage moves by less
SPIN_TOL = 1e-8  # [1] (r0 * d Omega; 0.1 N of T_x; issue 17: 1e-7 is 1.05x faster but moves limits)
SPIN_MAXIT = 8
SPIN_OUTER = 3  # rail solves repeated with the new spin while it moves T_y by more than SPIN_FORCE_TOL
SPIN_FORCE_TOL = 50.0  # [N]: 1.7 um of rail deflection, ~2e-3 of a flange force

# Per-wheel contact state (filled by rail_solve, read by creep_forces and spin_balance)
# (W_CTX, W_FY, W_CMZ: the law's forces at the spin W_COM of the last rail-solve evaluation,
# which spin_balance's first iterate reuses; W_COM is NaN when there are none; W_VR: the rail
# head's lateral velocity over the last step [m/s], kept by the time loop for a massive rail head)
(W_FN, W_F11, W_F22, W_F23, W_F33, W_XIX0, W_XIY, W_SGW, W_SPIN0, W_R, W_SG, W_CG, W_XI,
 W_DZ, W_Y, W_FY, W_TX, W_TY, W_MZ, W_A, W_B, W_LAW, W_CTX, W_CMZ, W_COM, W_VR) = range(26)
N_WSTATE = 26


@inline_kernel
def _saturate(fx, fy, mun):
    """Shen–Hedrick–Elkins factor ``k = T/T_lin`` and slope ``dsat = dT/dT_lin`` [1] ([R5])."""
    t2 = fx * fx + fy * fy
    if t2 <= 0.0:
        return 1.0, 1.0, t2
    tlin = math.sqrt(t2)
    eps = tlin / mun
    if eps < 3.0:  # T = mu N (eps - eps^2/3 + eps^3/27)
        return (1.0 - eps * (1.0 / 3.0) + eps * eps * (1.0 / 27.0),
                1.0 - eps * (2.0 / 3.0) + eps * eps * (1.0 / 9.0), t2)
    return mun / tlin, 0.0, t2


@kernel  # not inlined: the laws' loops, inlined at every call site, would swamp the compiler
def law_forces(law, fn, a, b, f11, f22, f23, f33, xix, xiy, phi, mu, ctab):
    """Creep forces ``(T_x, T_y, M_z)`` of one contact point by the law ``law`` (a
    :data:`models.creep.LAWS` code) other than SHE's closed form; ``ctab`` the default law's
    table (:func:`models.creep.default_table`) or :data:`NO_CREEP_TABLE`.

    References
    ----------
    [R33] Kalker 1982 (FASTSIM); [R18] Polach 2000; docs/creep.md.

    Examples
    --------
    Small creep: every law gives Kalker's linear force (here FASTSIM, ``T_x = -f11 xi_x``):

    >>> from models.creep import LAW_FASTSIM, kalker_f
    >>> f11, f22, f23, f33 = kalker_f(6e-3, 5e-3, 8.2e10, 0.28)
    >>> tx, ty, mz = law_forces(LAW_FASTSIM, 56e3, 6e-3, 5e-3, f11, f22, f23, f33, 1e-6, 0.0,
    ...                         0.0, 0.3, NO_CREEP_TABLE)
    >>> round(tx / (-f11 * 1e-6), 2)
    1.0
    """
    if law == LAW_DEFAULT:
        return table_forces(fn, a, b, f11, f22, f23, xix, xiy, phi, mu, ctab)
    if law == LAW_DEFAULT_LINEAR:
        return table_forces_linear(fn, a, b, f11, f22, f23, xix, xiy, phi, mu, ctab)
    if law == LAW_POLACH:
        return polach_forces(fn, a, b, f11, f22, f23, f33, xix, xiy, phi, mu)
    l1 = 8.0 * a * a * b / (3.0 * f11)
    l2 = 8.0 * a * a * b / (3.0 * f22)
    l3 = math.pi * a * a * a * b / (4.0 * f23) if f23 > 0.0 else math.inf
    return fastsim_forces(fn, a, b, xix, xiy, phi, mu, l1, l2, l3, FASTSIM_NX, FASTSIM_NY,
                          law == LAW_FASTSIM_PARABOLIC, True)


@inline_kernel
def creep_forces(st, omega, mu, ctab):
    """Saturated creep forces of one wheel at axle spin ``omega`` = angular speed / V [1/m].

    Kalker's linear law with spin, ``T_x = -f11 xi_x``, ``T_y = -f22 xi_y - f23 phi``,
    ``M_z = f23 xi_y - f33 phi``, all three scaled by the Shen–Hedrick–Elkins factor of the
    resultant ``|(T_x, T_y)|`` against ``mu N``. Creepages: ``xi_x = 1 - r omega - y_c psi'/V``,
    ``phi = -omega sin(gamma_w) + s psi' cos(gamma)/V`` (``gamma_w`` the contact angle in the
    wheel's own frame; local frame, lateral outward). ``st`` from :func:`rail_solve`.

    Returns ``(T_x [N], T_y [N], M_z [N m], dT_x/d omega [N m])``; for the laws other than
    SHE's closed form the slope is an estimate (the linear slope times the law's secant
    saturation), which :func:`spin_balance` refines by secants.

    References
    ----------
    [R4] Kalker 1990 (linear law with spin).
    [R5] Shen, Hedrick & Elkins 1983 (saturation).
    [R19] Garg & Dukkipati 1984 (sign of the spin term, a check).

    Examples
    --------
    A hand-made state: a wheel carrying 56 kN with ``f11 = 10 MN``. A longitudinal creepage of
    1e-4 gives nearly ``-f11 xi_x`` (2 % saturated); one of 1e-2 saturates at ``mu N``:

    >>> st = np.zeros(N_WSTATE)
    >>> st[W_FN], st[W_F11], st[W_F22], st[W_R], st[W_XIX0] = 56e3, 1e7, 9e6, 0.43, 1.0
    >>> for xi_x in (1e-4, 1e-2):
    ...     tx, ty, mz, dtx = creep_forces(st, (1.0 - xi_x) / 0.43, 0.3, NO_CREEP_TABLE)  # xi_x = 1 - r omega
    ...     print(round(tx / (-1e7 * xi_x), 3), round(abs(tx) / (0.3 * 56e3), 3))
    0.98 0.058
    0.168 1.0
    """
    fn = st[W_FN]
    if fn <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    r = st[W_R]
    xix = st[W_XIX0] - r * omega
    phi = st[W_SPIN0] - omega * st[W_SGW]
    xiy = st[W_XIY]
    f11 = st[W_F11]
    f23 = st[W_F23]
    law = int(st[W_LAW])
    if law != LAW_SHE:
        f22 = st[W_F22]
        if omega == st[W_COM]:  # the rail solve's last evaluation: the same inputs, bit for bit
            tx, ty, mz = st[W_CTX], st[W_FY], st[W_CMZ]
        else:
            tx, ty, mz = law_forces(law, fn, st[W_A], st[W_B], f11, f22, f23, st[W_F33], xix,
                                    xiy, phi, mu, ctab)
        # slope without a second call: the linear slope f11 r times the law's secant
        # saturation |T|/|T_lin| (exact at small creep; spin_balance refines it by secants)
        lx = f11 * xix
        ly = f22 * xiy + f23 * phi
        tl = math.sqrt(lx * lx + ly * ly)
        k = math.sqrt(tx * tx + ty * ty) / tl if tl > 0.0 else 1.0
        return tx, ty, mz, k * f11 * r
    fx = -f11 * xix
    fy = -st[W_F22] * xiy - f23 * phi
    mz = f23 * xiy - st[W_F33] * phi
    k, dsat, t2 = _saturate(fx, fy, mu * fn)
    dfx = f11 * r
    dfy = f23 * st[W_SGW]
    dtx = k * dfx
    if t2 > 0.0:
        dtx += (dsat - k) * fx * (fx * dfx + fy * dfy) / t2
    return k * fx, k * fy, k * mz, dtx


@inline_kernel
def _store_forces(st, tx, ty, mz):
    st[W_TX] = tx
    st[W_TY] = ty
    st[W_MZ] = mz


@inline_kernel
def spin_update(st, omega, mu, ctab):
    """Store the creep forces of one wheel at spin ``omega`` in ``st`` (``W_TX``, ``W_TY``,
    ``W_MZ``) and return how far ``T_y`` moved from the rail solve's value [N].

    Examples
    --------
    >>> st = np.zeros(N_WSTATE)
    >>> st[W_FN], st[W_F11], st[W_F22], st[W_R], st[W_XIX0] = 56e3, 1e7, 9e6, 0.43, 1.0
    >>> moved = spin_update(st, (1.0 - 1e-4) / 0.43, 0.3, NO_CREEP_TABLE)
    >>> tx = creep_forces(st, (1.0 - 1e-4) / 0.43, 0.3, NO_CREEP_TABLE)[0]
    >>> moved, round(float(st[W_TX]), 1) == round(tx, 1)
    (0.0, True)
    """
    fx, fy, mz, _ = creep_forces(st, omega, mu, ctab)
    _store_forces(st, fx, fy, mz)
    return abs(fy - st[W_FY]) * st[W_CG]


@inline_kernel
def spin_balance(st_l, st_r, omega, mu, ctab):
    """Axle spin [1/m] at which the two wheels' longitudinal creep torques cancel.

    Quasi-static torque balance about the axle, ``r_l T_x,l + r_r T_x,r = 0`` (no traction or
    braking; the spin's own time constant, I_y V / (r^2 (f11,l + f11,r)) ~ 2 ms, is below the
    motions that matter). The torque rises with the spin and each wheel's ``T_x`` changes sign where its own
    ``xi_x = 0``, so the root lies between those two spins: Newton from ``omega``, safeguarded
    by bisection in that bracket. One loaded wheel rolls without longitudinal slip; with both
    wheels lifted ``omega`` is returned as given (a caller that passes an extrapolated guess
    keeps its last spin instead, as :func:`models.simulate._forces` does: no torque acts).

    The creep forces at the returned spin are left in ``st_l``/``st_r`` (``W_TX``, ``W_TY``,
    ``W_MZ``, as :func:`spin_update`); the returned spin is the last one evaluated, so the
    torque balance holds to the last Newton step (< :data:`SPIN_TOL`).

    Examples
    --------
    Two loaded wheels of rolling radii 0.430 and 0.431 m: the axle spins between the two
    pure-rolling values, one wheel drives and the other brakes, and their torques cancel:

    >>> left = np.zeros(N_WSTATE)
    >>> left[W_FN], left[W_F11], left[W_F22], left[W_R], left[W_XIX0] = 56e3, 1e7, 9e6, 0.43, 1.0
    >>> right = left.copy()
    >>> right[W_R] = 0.431
    >>> om = spin_balance(left, right, 1.0 / 0.43, 0.3, NO_CREEP_TABLE)
    >>> bool(1.0 / 0.431 < om < 1.0 / 0.43), bool(left[W_TX] < 0.0 < right[W_TX])
    (True, True)
    >>> bool(abs(0.43 * left[W_TX] + 0.431 * right[W_TX]) < 1.0)  # axle torque [N m]
    True
    """
    lo = math.inf
    hi = -math.inf
    for st in (st_l, st_r):  # noqa: B007
        if st[W_FN] > 0.0:
            om_w = st[W_XIX0] / st[W_R]
            lo = min(lo, om_w)
            hi = max(hi, om_w)
    if not (lo <= hi):
        om = omega
    elif hi - lo <= SPIN_TOL / st_l[W_R]:
        om = 0.5 * (lo + hi)
    else:
        om = min(max(omega, lo), hi)
        secant = int(st_l[W_LAW]) != LAW_SHE  # laws without an analytic slope
        om_prev = math.nan
        m_prev = 0.0
        for _ in range(SPIN_MAXIT):
            txl, tyl, mzl, dl = creep_forces(st_l, om, mu, ctab)
            txr, tyr, mzr, dr = creep_forces(st_r, om, mu, ctab)
            m = st_l[W_R] * txl + st_r[W_R] * txr
            if m > 0.0:
                hi = om
            else:
                lo = om
            dm = st_l[W_R] * dl + st_r[W_R] * dr
            if secant and om != om_prev and math.isfinite(om_prev):
                ds = (m - m_prev) / (om - om_prev)
                if ds > 0.0:
                    dm = ds
            om_prev = om
            m_prev = m
            om_new = om - m / dm if dm > 0.0 else 0.5 * (lo + hi)
            if not (lo <= om_new <= hi):
                om_new = 0.5 * (lo + hi)
            if abs(om_new - om) * st_l[W_R] < SPIN_TOL:
                # the forces at om are those just evaluated: store them, no third call
                _store_forces(st_l, txl, tyl, mzl)
                _store_forces(st_r, txr, tyr, mzr)
                return om
            om = om_new
    spin_update(st_l, om, mu, ctab)
    spin_update(st_r, om, mu, ctab)
    return om


@inline_kernel
def spin_step(st_l, st_r, omega, omega_n, inertia, mu, ctab):
    """Axle spin [1/m] one step on, with the axle's inertia (``vehicle.axle_spin="inertial"``).

    The spin is a state: ``I_y V dOmega/dt = -(r_l T_x,l + r_r T_x,r)`` (no traction or
    braking), advanced by one linearly implicit Euler step linearized at ``omega``, the spin at
    which the rail solves of this step evaluated the creep forces (the prediction
    ``2 Omega_n - Omega_(n-1)``):

        Omega_(n+1) = omega + (J (Omega_n - omega) - M) / (J + dM/dOmega),   J = I_y V / dt

    ``omega_n`` is ``Omega_n`` [1/m]; ``inertia`` is ``J`` [N m^2]. The creep forces at
    ``omega`` (the rail solves' own, no law call) are stored in ``st_l``/``st_r`` (``W_TX``,
    ``W_TY``, ``W_MZ``), so the forces of the step are those the rail equilibrium was solved
    with. Airborne axle: no torque, the spin is kept. With ``J -> 0`` the step becomes one
    Newton step of :func:`spin_balance`'s balance; with ``J`` large against ``dM/dOmega`` the
    deviation from the balance decays as ``1/(1 + dt/tau)`` per step, ``tau = I_y V/(dM/dOmega)``
    (~2 ms at 260 km/h).

    Examples
    --------
    Two wheels of rolling radii 0.430 and 0.431 m (as :func:`spin_balance`), the spin started
    at the left wheel's rolling value: each step moves it part of the way to the balance:

    >>> left = np.zeros(N_WSTATE)
    >>> left[W_FN], left[W_F11], left[W_F22], left[W_R], left[W_XIX0] = 56e3, 1e7, 9e6, 0.43, 1.0
    >>> right = left.copy()
    >>> right[W_R] = 0.431
    >>> om_qs = spin_balance(left.copy(), right.copy(), 1.0 / 0.43, 0.3, NO_CREEP_TABLE)
    >>> om = 1.0 / 0.43
    >>> for _ in range(200):  # 0.1 s at dt = 5e-4
    ...     om = spin_step(left, right, om, om, 112.0 * 72.0 / 5e-4, 0.3, NO_CREEP_TABLE)
    >>> bool(abs(om - om_qs) < 1e-7 * om_qs)  # to the balance's own tolerance (SPIN_TOL)
    True
    """
    txl, tyl, mzl, dl = creep_forces(st_l, omega, mu, ctab)
    txr, tyr, mzr, dr = creep_forces(st_r, omega, mu, ctab)
    _store_forces(st_l, txl, tyl, mzl)
    _store_forces(st_r, txr, tyr, mzr)
    m = st_l[W_R] * txl + st_r[W_R] * txr
    dm = st_l[W_R] * dl + st_r[W_R] * dr
    # the slope only shapes the step (a saturated SHE slope can be negative): J keeps it > 0
    return omega + (inertia * (omega_n - omega) - m) / (inertia + max(dm, 0.0))


@inline_kernel
def _wheel_eval(cp, tab, e0, inv_de, ia, ib, fa, ca, sa, s, e_w, z_o, edot_w, zdot_l, v_eta0,
                psidot, omega, y, y_old, inv_dt, inv_v, st, ctab):
    """Contact state at rail deflection ``y``; see :func:`rail_solve` for the symbols.

    Returns ``(h, dh)``: the rail-equilibrium residual ``k_t y - (N sin gamma - T_y cos gamma)``
    [N] and its derivative in ``y`` [N/m], and fills ``st`` (``W_*`` layout). The derivative
    includes the slope of the table in the current cell (``d sin gamma / d e``): where the
    contact point jumps (two-point contact, e.g. tread -> flange face) the interpolated ``gamma``
    rises over one table cell, ``N d(sin gamma)/de`` is then ~20-50 times ``k_t``, and a Newton
    step without it overshoots by that factor. Creep saturation enters by its tangent.
    """
    kt = cp[C_KT]
    n = tab.shape[1]
    i, f, flat = offset_cell((e_w - y - e0) * inv_de, n)
    ga = 1.0 - fa
    z0 = ga * tab[ia, i, T_ZETA] + fa * tab[ib, i, T_ZETA]
    z1 = ga * tab[ia, i + 1, T_ZETA] + fa * tab[ib, i + 1, T_ZETA]
    s0 = ga * tab[ia, i, T_SIN] + fa * tab[ib, i, T_SIN]
    s1 = ga * tab[ia, i + 1, T_SIN] + fa * tab[ib, i + 1, T_SIN]
    c0 = ga * tab[ia, i, T_COS] + fa * tab[ib, i, T_COS]
    c1 = ga * tab[ia, i + 1, T_COS] + fa * tab[ib, i + 1, T_COS]
    dzeta = z1 - z0
    dsg = s1 - s0
    dcg = c1 - c0
    zeta = z0 + f * dzeta
    sg = s0 + f * dsg
    cg = c0 + f * dcg
    if flat:  # end rows are held: no slope
        dzeta = dsg = dcg = 0.0
    r = table_value(tab, ia, ib, fa, i, f, T_R)
    xi = table_value(tab, ia, ib, fa, i, f, T_XI)
    dz = cp[C_DZ0] + zeta - cp[C_Z0] - z_o
    dn = dz * cg
    st[W_R] = r
    st[W_SG] = sg
    st[W_CG] = cg
    st[W_XI] = xi
    st[W_DZ] = dz
    st[W_Y] = y
    st[W_FN] = 0.0
    st[W_FY] = 0.0
    st[W_COM] = math.nan
    if dn <= 0.0:
        return kt * y, kt
    inv_g = 1.0 / table_value(tab, ia, ib, fa, i, f, T_G)
    x = dn * inv_g  # N_el^(2/3)
    sx = math.sqrt(x)
    fel = x * sx
    ydot = (y - y_old) * inv_dt
    tg = table_value(tab, ia, ib, fa, i, f, T_TAN)
    fn = fel + cp[C_CN] * (tg * (edot_w - ydot) - zdot_l) * cg
    if fn <= 0.0:
        return kt * y, kt
    # Kalker coefficients from the contact ellipse: f11, f22 ~ ab ~ N^(2/3), f23 ~ N, f33 ~ N^(4/3)
    f11 = table_value(tab, ia, ib, fa, i, f, T_K11) * x
    f22 = table_value(tab, ia, ib, fa, i, f, T_K22) * x
    f23 = table_value(tab, ia, ib, fa, i, f, T_K23) * fel
    f33 = table_value(tab, ia, ib, fa, i, f, T_K33) * x * x
    yc = s * (cp[C_B0] + xi)
    xix0 = 1.0 - yc * psidot * inv_v
    xiy = ((v_eta0 - ydot) * cg + zdot_l * sg) * inv_v
    sgw = sg * ca - cg * sa
    spin0 = s * psidot * cg * inv_v
    phi = spin0 - omega * sgw
    fx = -f11 * (xix0 - r * omega)
    fy = -f22 * xiy - f23 * phi
    mun = cp[C_MU] * fn
    k, dsat, t2 = _saturate(fx, fy, mun)
    kd = k  # d(saturated T_y)/d(linear T_y), for the Newton derivative
    if t2 > 0.0:
        kd = k + fy * fy / t2 * (dsat - k)
    law = int(cp[C_LAW])
    st[W_LAW] = law
    if law == LAW_SHE:
        fy *= k
    else:  # the law's force; SHE's slopes stay the Newton derivative (the bracket guards it)
        a = table_value(tab, ia, ib, fa, i, f, T_A1) * sx
        b = table_value(tab, ia, ib, fa, i, f, T_B1) * sx
        st[W_A] = a
        st[W_B] = b
        tx, fy, mz = law_forces(law, fn, a, b, f11, f22, f23, f33, xix0 - r * omega, xiy, phi,
                                cp[C_MU], ctab)
        st[W_CTX] = tx
        st[W_CMZ] = mz
        st[W_COM] = omega
    st[W_FY] = fy
    st[W_FN] = fn
    st[W_F11] = f11
    st[W_F22] = f22
    st[W_F23] = f23
    st[W_F33] = f33
    st[W_XIX0] = xix0
    st[W_XIY] = xiy
    st[W_SGW] = sgw
    st[W_SPIN0] = spin0
    lat = -fn * sg + fy * cg
    h = kt * y + lat
    # dh/dy = kt + d(N sin gamma)/d e_c - d(T_y cos gamma)/d e_c + (rail-velocity terms)/dt,
    # e_c = e_w - y; the creep force follows the contact size (f22 ~ dn) and, saturated, mu N
    dfel = 1.5 * sx * inv_g  # d fel / d dn
    dn_de = (dzeta * cg + dz * dcg) * inv_de
    dpush = dfel * dn_de * sg + fn * dsg * inv_de
    dfy = fy * dn_de * (dsat / (k * dn) + (1.0 - dsat / k) * dfel / fn)
    dh = (kt + dpush - dfy * cg - fy * dcg * inv_de
          + (cp[C_CN] * tg * cg * sg + kd * f22 * cg * cg * cg * inv_v) * inv_dt)
    if dh < 0.1 * kt:  # falling sin(gamma) (flange tip) can make h non-monotone: keep steps finite
        dh = 0.1 * kt
    return h, dh


@inline_kernel
def rail_solve(cp, tab, e0, inv_de, ia, ib, fa, ca, sa, s, e_w, z_o, edot_w, zdot_l, v_eta0,
               psidot, omega, y_old, y_guess, inv_dt, inv_v, st, ctab):
    """Rail deflection [m] of one wheel in equilibrium with its contact, and its state ``st``.

    Symbols: ``cp`` from :func:`contact_arrays`; ``tab`` a 2-D table
    (:func:`models.contact_geometry.contact_table_2d`) with offset grid ``e0``, ``1/de`` and the
    roll cell ``ia``, ``ib``, ``fa`` of :func:`roll_cell`; ``ca``, ``sa`` cos and sin of the local
    roll ``alpha``; ``s`` = +1 left / -1 right wheel; ``e_w`` outward offset of the wheel's
    profile origin from the undeformed rail [m]; ``z_o`` vertical displacement of the origin from
    rest [m]; ``edot_w`` d(e_w)/dt [m/s]; ``zdot_l`` vertical velocity of the wheel at the
    contact [m/s]; ``v_eta0`` outward sliding velocity against the undeformed rail, yaw term
    ``-V psi`` included [m/s]; ``psidot`` wheelset yaw rate [rad/s]; ``omega`` axle spin /
    V [1/m]; ``y_old`` rail deflection at the last step [m]; ``y_guess`` start of the iteration
    [m]; ``inv_dt`` [1/s]; ``inv_v`` 1/V [s/m].

    The rail deflection ``y`` solves ``k_t y = N sin gamma - T_y cos gamma`` to :data:`RAIL_TOL`
    newtons by a safeguarded Newton iteration (the residual is increasing in ``y``; steps that
    leave the bracket of the root become bisections, so the solve also converges where the
    contact point jumps and ``gamma`` rises steeply over one table cell). The rail's velocity
    ``(y - y_old)/dt`` enters the creepage and the contact damping, so the friction acts on the
    true wheel-rail sliding and the coupling stays implicit.

    References
    ----------
    [R16] Johnson 1985 (Hertz normal force); [R4] Kalker 1990, [R5] Shen, Hedrick & Elkins
    1983 (creep forces); [R1] Tokunaga, Narita & Goto 2021, §2.1 (rail-tilting flange force).

    Examples
    --------
    The centred wheel at rest: the solved rail deflection balances the contact's outward push
    to :data:`RAIL_TOL` newtons:

    >>> from models.contact_geometry import contact_table_2d
    >>> p = WheelRailParams(table_step=1e-3, roll_range=0.0)  # a small, fast table
    >>> tab = contact_table_2d(p)
    >>> load = 56e3
    >>> y0, dz0, zeta0, r_s = static_contact(p, load)
    >>> cp = contact_arrays(p, dz0, zeta0, y0, r_s)
    >>> st = np.zeros(N_WSTATE)
    >>> ia, ib, fa = roll_cell(tab.a0, 0.0, tab.data.shape[0], 0.0)
    >>> y = rail_solve(cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, 0.0, 0.0,
    ...                0.0, 0.0, 0.0, 0.0, 1.0 / r_s, y0, y0, 1.0 / 5e-4, 1.0 / 70.0, st,
    ...                creep_table(p))
    >>> push = st[W_FN] * st[W_SG] - st[W_FY] * st[W_CG]
    >>> bool(abs(p.rail_tilt_stiffness * y - push) <= RAIL_TOL), round(y / y0, 6)
    (True, 1.0)
    """
    y = y_guess
    lo = -math.inf
    hi = math.inf
    # laws other than SHE's closed form: _wheel_eval's slope is SHE's, so after the first step
    # the secant of the residual between iterates is the better slope (no extra law calls)
    secant = int(cp[C_LAW]) != LAW_SHE
    y_prev = math.nan
    h_prev = 0.0
    # a massive rail head (C_MR > 0): its inertia m (y - y_old - dt v_old)/dt^2 joins the balance,
    # the backward Euler step of m y'' = push - k_t y (v_old = st[W_VR], kept by the time loop);
    # inv_dt = 0 (static callers) leaves the rail massless
    m_dt2 = cp[C_MR] * inv_dt * inv_dt
    y_inert = y_old + st[W_VR] / inv_dt if m_dt2 > 0.0 else 0.0
    for _ in range(RAIL_MAXIT):
        h, dh = _wheel_eval(cp, tab, e0, inv_de, ia, ib, fa, ca, sa, s, e_w, z_o, edot_w,
                            zdot_l, v_eta0, psidot, omega, y, y_old, inv_dt, inv_v, st, ctab)
        if m_dt2 > 0.0:
            h += m_dt2 * (y - y_inert)
            dh += m_dt2
        if abs(h) <= RAIL_TOL:
            break
        y, lo, hi, y_prev, h_prev = _rail_step(h, dh, y, lo, hi, secant, y_prev, h_prev)
    return st[W_Y]


@inline_kernel
def _rail_step(h, dh, y, lo, hi, secant, y_prev, h_prev):
    """One safeguarded Newton (or secant) step of :func:`rail_solve` from residual ``h``."""
    if h > 0.0:
        hi = y
    else:
        lo = y
    if secant:
        if y != y_prev and math.isfinite(y_prev):
            ds = (h - h_prev) / (y - y_prev)
            if ds > 0.0:
                dh = ds
        y_prev = y
        h_prev = h
    step = h / dh
    # a flat slope (a secant across the jump of the contact point, or the Newton floor) can
    # step far beyond the wheel's faces onto a spurious root: at most RAIL_STEP_MAX per step
    if abs(step) > RAIL_STEP_MAX:
        step = math.copysign(RAIL_STEP_MAX, step)
    y_new = y - step
    if not (lo < y_new < hi):
        y_new = 0.5 * (lo + hi)  # a bracket exists and the Newton step left it
    return y_new, lo, hi, y_prev, h_prev


@inline_kernel
def wheel_loads(st):
    """Forces of one wheel from its state after :func:`spin_update`: ``(L, Z, T_x, M_z)``.

    ``L`` outward and ``Z`` upward force on the wheel in the track frame [N], ``T_x`` forward
    creep force [N], ``M_z`` spin moment about the contact normal (local frame) [N m].

    Examples
    --------
    A normal force of 50 kN on the 1/40 tread without creep: it holds the wheel up and pushes
    it inward (toward the track centre) by ``N sin gamma``:

    >>> st = np.zeros(N_WSTATE)
    >>> st[W_FN], st[W_SG], st[W_CG] = 5e4, math.sin(0.025), math.cos(0.025)
    >>> lat, vert, tx, mz = wheel_loads(st)
    >>> round(lat), round(vert), round(-lat / vert, 4)
    (-1250, 49984, 0.025)
    """
    fn = st[W_FN]
    fy = st[W_TY]
    sg = st[W_SG]
    cg = st[W_CG]
    return -fn * sg + fy * cg, fn * cg + fy * sg, st[W_TX], st[W_MZ]


@kernel
def wheel_forces(cp, tab, e0, inv_de, a0, inv_da, s, e_w, alpha, z_o, edot_w, zdot_l, v_eta0,
                 psidot, omega, y_old, inv_dt, inv_v, ctab):
    """Contact forces on one wheel at a given axle spin, with the rail head in equilibrium.

    Symbols as :func:`rail_solve` (``a0``, ``inv_da``: the table's roll grid; ``alpha`` the
    wheel's local roll [rad]). For tests and single-wheel studies: the time loop balances the
    spin of each wheelset instead (:func:`spin_balance`).

    Returns
    -------
    tuple
        ``(L, Z, Tx, Mz, N, y_r, r, xi, dz)``: outward [N], upward [N] and forward [N] force on
        the wheel, spin moment [N m], normal force [N], rail deflection [m], rolling radius [m],
        contact point on the wheel [m], vertical overlap [m] (< 0: lifted).

    References
    ----------
    [R16] Johnson 1985; [R4] Kalker 1990; [R5] Shen, Hedrick & Elkins 1983.

    Examples
    --------
    The centred wheel at its static state carries the load it was set up for; lifted by 1 mm
    it loses contact:

    >>> from models.contact_geometry import contact_table_2d
    >>> p = WheelRailParams(table_step=1e-3, roll_range=0.0)  # a small, fast table
    >>> tab = contact_table_2d(p)
    >>> load = 56e3
    >>> y0, dz0, zeta0, r_s = static_contact(p, load)
    >>> cp = contact_arrays(p, dz0, zeta0, y0, r_s)
    >>> def forces(z_o):
    ...     return wheel_forces(cp, tab.data, tab.e0, 1.0 / tab.de, tab.a0, 0.0, 1.0, 0.0, 0.0,
    ...                         z_o, 0.0, 0.0, 0.0, 0.0, 1.0 / r_s, y0, 1.0 / 5e-4, 1.0 / 70.0,
    ...                         creep_table(p))
    >>> lat, vert, tx, mz, fn, y_r, r, xi, dz = forces(0.0)
    >>> round(vert / load, 6), round(y_r / y0, 6), round(r, 3)
    (1.0, 1.0, 0.43)
    >>> lat, vert, tx, mz, fn, y_r, r, xi, dz = forces(1e-3)
    >>> fn, vert, bool(dz < 0.0)
    (0.0, 0.0, True)
    """
    st = np.zeros(N_WSTATE)
    ia, ib, fa = roll_cell(a0, inv_da, tab.shape[0], alpha)
    yr = rail_solve(cp, tab, e0, inv_de, ia, ib, fa, math.cos(alpha), math.sin(alpha), s, e_w,
                    z_o, edot_w, zdot_l, v_eta0, psidot, omega, y_old, y_old, inv_dt, inv_v, st,
                    ctab)
    spin_update(st, omega, cp[C_MU], ctab)
    lat, vert, fx, mz = wheel_loads(st)
    return lat, vert, fx, mz, st[W_FN], yr, st[W_R], st[W_XI], st[W_DZ]


@kernel
def _static_kernel(cp, tab, e0, inv_de, ia, load, out, ctab):
    """Static rail deflection and overlap of a wheel carrying ``load`` [N] (rest, symmetric).

    At rest the only creepage is the spin of rolling on the coned contact, ``phi = -sin(gamma)/r``:
    its creep force ``T_y = f23 sin(gamma)/r`` (saturated) pushes the wheel outward, so
    ``N cos g + T_y sin g = load`` and ``k_t y = N sin g - T_y cos g``.
    """
    kt = cp[C_KT]
    mu = cp[C_MU]
    n = tab.shape[1]
    y = 0.0
    fn = load
    cg = 1.0
    ty = 0.0
    for _ in range(200):
        i, f, _ = offset_cell((-y - e0) * inv_de, n)
        sg = table_value(tab, ia, ia, 0.0, i, f, T_SIN)
        cg = table_value(tab, ia, ia, 0.0, i, f, T_COS)
        r = table_value(tab, ia, ia, 0.0, i, f, T_R)
        k23 = table_value(tab, ia, ia, 0.0, i, f, T_K23)
        ty = k23 * fn * sg / r  # f23 = K23 N, phi = -sin(g)/r
        law = int(cp[C_LAW])
        if law == LAW_SHE:
            k, _, _ = _saturate(0.0, ty, mu * fn)
            ty *= k
        else:  # the same law as the time loop, so the car at rest does not settle
            n3 = fn ** (1.0 / 3.0)
            x = n3 * n3
            _, ty, _ = law_forces(law, fn, table_value(tab, ia, ia, 0.0, i, f, T_A1) * n3,
                                  table_value(tab, ia, ia, 0.0, i, f, T_B1) * n3,
                                  table_value(tab, ia, ia, 0.0, i, f, T_K11) * x,
                                  table_value(tab, ia, ia, 0.0, i, f, T_K22) * x, k23 * fn,
                                  table_value(tab, ia, ia, 0.0, i, f, T_K33) * x * x, 0.0, 0.0,
                                  -sg / r, mu, ctab)
        fn = (load - ty * sg) / cg
        y = (fn * sg - ty * cg) / kt
    i, f, _ = offset_cell((-y - e0) * inv_de, n)
    gh = table_value(tab, ia, ia, 0.0, i, f, T_G)
    # the normal force carries the contact damping too, but at rest only the elastic part acts
    out[0] = y
    out[1] = gh * fn ** (2.0 / 3.0) / cg
    out[2] = table_value(tab, ia, ia, 0.0, i, f, T_ZETA)
    out[3] = table_value(tab, ia, ia, 0.0, i, f, T_R)
    out[4] = table_value(tab, ia, ia, 0.0, i, f, T_XI)


def static_contact(p: WheelRailParams, load: float) -> tuple[float, float, float, float]:
    """Static state of a centred, level wheel under a vertical ``load`` [N].

    Returns
    -------
    tuple
        ``(y_r0 [m], dz0 [m], zeta0 [m], r_s [m])``: rail deflection, vertical overlap, wheel
        rise and rolling radius at rest.

    References
    ----------
    [R16] Johnson 1985 (Hertz approach); [R4] Kalker 1990 (the rest spin force).

    Examples
    --------
    Under 56 kN the Hertz approach is about 72 um (docs/references.md §3.5); the rest spin
    force pushes the rail head outward by about 9 um (10 um with the SHE law):

    >>> p = WheelRailParams(table_step=1e-3, roll_range=0.0)  # a small, fast table
    >>> y0, dz0, zeta0, r_s = static_contact(p, 56e3)
    >>> round(dz0 * 1e6), round(y0 * 1e6), round(r_s, 3)
    (72, 9, 0.43)
    """
    out = _static_state(p, float(load))
    return float(out[0]), float(out[1]), float(out[2]), float(out[3])


def static_contact_point(p: WheelRailParams, load: float) -> float:
    """Contact point on the wheel at rest [m] (outward from the tape circle).

    References
    ----------
    [R16] Johnson 1985; [R4] Kalker 1990 (as :func:`static_contact`).

    Examples
    --------
    On the 1/40-canted rail the centred wheel touches within a millimetre of its tape circle:

    >>> abs(static_contact_point(WheelRailParams(table_step=1e-3, roll_range=0.0), 56e3)) < 1e-3
    True
    """
    return float(_static_state(p, float(load))[4])


def _static_state(p: WheelRailParams, load: float) -> np.ndarray:
    from models.contact_geometry import contact_table_2d

    tab = contact_table_2d(p)
    out = np.zeros(5)
    _static_kernel(contact_arrays(p, 0.0, 0.0, 0.0, p.wheel_radius), tab.data, tab.e0,
                   1.0 / tab.de, level_row(tab.a0, tab.da, tab.data.shape[0]), load, out,
                   creep_table(p))
    return out


def creep_table(p: WheelRailParams) -> np.ndarray:
    """The creep-law table the kernels take for ``p.creep_law`` (:func:`models.creep.default_table`
    for ``default``, or its refined :func:`models.creep.linear_table` with
    ``creep_table="linear"``; :data:`NO_CREEP_TABLE` for the laws that read none).

    Examples
    --------
    >>> creep_table(WheelRailParams(creep_law="she")) is NO_CREEP_TABLE  # she reads no table
    True
    >>> creep_table(WheelRailParams()).shape  # the default law's FASTSIM table
    (12, 25, 16, 21, 4)
    >>> creep_table(WheelRailParams(creep_table="linear")).shape  # refined 2x in the angles
    (12, 25, 27, 37, 4)
    """
    if p.creep_law == "default":
        from models.creep import default_table, linear_table

        return linear_table() if p.creep_table == "linear" else default_table()
    return NO_CREEP_TABLE


def level_row(a0: float, da: float, n_a: int) -> int:
    """Row of a 2-D table at zero roll.

    Examples
    --------
    >>> level_row(-0.07, 0.07 / 16, 33), level_row(0.0, 0.01, 1)
    (16, 0)
    """
    return 0 if n_a < 2 else int(round(-a0 / da))


def contact_arrays(p: WheelRailParams, dz0: float, zeta0: float, y0: float, r_s: float) -> np.ndarray:
    """Kernel parameter vector for :func:`rail_solve` (``y0`` is unused, kept for symmetry).

    Parameters
    ----------
    p : WheelRailParams
    dz0 : float
        Static vertical overlap [m].
    zeta0 : float
        Wheel rise at the static contact position [m].
    y0 : float
        Static rail deflection [m].
    r_s : float
        Static rolling radius [m].

    Examples
    --------
    >>> cp = contact_arrays(WheelRailParams(), 7.2e-5, 0.0, 1e-5, 0.43)
    >>> cp.shape == (N_CPARAMS,), float(cp[C_MU]), float(cp[C_DZ0]), float(cp[C_B0])
    (True, 0.3, 7.2e-05, 0.7465)
    """
    cp = np.zeros(N_CPARAMS)
    cp[C_KT] = p.rail_tilt_stiffness
    cp[C_MU] = p.mu
    cp[C_CN] = p.contact_damping
    cp[C_R0] = p.wheel_radius
    cp[C_RS] = r_s
    cp[C_DZ0] = dz0
    cp[C_Z0] = zeta0
    cp[C_B0] = p.contact_half_distance
    cp[C_LAW] = (LAWS["default_linear"] if p.creep_law == "default" and p.creep_table == "linear"
                 else LAWS[p.creep_law])
    cp[C_DERAIL] = p.derailment_displacement
    cp[C_MR] = p.rail_head_mass
    return cp

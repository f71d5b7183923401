"""One wheelset pushed against a rail, quasi-statically: the flange-climb L/V (issue 16 item 2).

The check that a contact law gets flange climbing right without a car around it. One wheelset
of a vehicle, at its static axle load, rolls along a rigid, straight track at a fixed angle of
attack. A lateral force at rail level pushes it toward the left rail, slowly enough that
no velocity enters: every state is an equilibrium. The contact is the time loop's own
(:func:`models.contact.rail_solve` for each wheel with its rail head in equilibrium, then
:func:`models.contact.spin_balance` for the axle spin), so the check tests the code the
simulation runs, law switch included.

**Climbing onset.** At each point of the path the vertical load and the roll moment are
balanced, and the lateral force ``H`` that holds the wheelset there follows. The two axle-box
loads are equal and ``H`` acts at rail level, so it brings no roll moment and each wheel keeps
about half the axle load: the check isolates the flanging wheel's contact, as Nadal's analysis
does. (Applied at the axle centre, ``H`` would unload the other wheel by ``H r0 / 2 b0``, and
at small friction the wheelset would tip about the flange before the flange could climb.)

The onset is the first state on the path whose contact angle reaches the profile's largest
flange angle (within :data:`FACE_TOL`), and :func:`climb_ratio` returns the flanging wheel's
``L/V = Q/P`` there (``Q`` its lateral force on the rail, ``P`` its vertical force). On the
straight flange face the contact angle cannot grow, the creepages are those of the rolling
wheelset, so ``Q/P`` is fixed by the contact law, and with ``P`` held near half the axle load
``Q`` cannot grow either: a larger push moves the wheel up the face, to the tip. This is the
state of Nadal's limit, with the friction set by the creep law rather than by ``mu N`` up the
flange. The path is followed by arc-length continuation in the lateral displacement, the height
and the roll of the wheelset; where the contact point jumps from the flange root to the face
(two-point contact) the force is held and the wheelset snaps to the face.

**Rigid rail.** The check runs on a laterally rigid rail head (:data:`RIGID_RAIL`), as Nadal's
setting has it. With the car's rail spring (``rail_tilt_stiffness``) the rail equilibrium folds
where the contact jumps from the flange root to the face (the rail head snaps between two
deflections), and a quasi-static march cannot follow a snap. Pass ``wheel_rail`` to use
another stiffness.

Nadal's limit for contact angle ``delta`` and friction ``mu`` [R35] is the same ratio with the
full friction force ``mu N`` pointing up the flange:
``L/V = (tan delta - mu) / (1 + mu tan delta)``. It is reached when the lateral creepage
saturates the contact and nothing else shares the friction (large angle of attack).

References
----------
[R35] Nadal 1908 (the single-wheel climb limit); [R36] Wu & Wilson 2006 (quasi-static flange
climb against angle of attack); [R4] Kalker 1990; [R33] Kalker 1982.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from models._jit import kernel
from models.contact import (
    C_B0,
    C_MU,
    C_R0,
    N_WSTATE,
    W_CG,
    W_FY,
    W_R,
    W_SG,
    W_SGW,
    W_SPIN0,
    W_TY,
    W_XI,
    W_XIX0,
    W_XIY,
    W_Y,
    contact_arrays,
    creep_table,
    level_row,
    rail_solve,
    roll_cell,
    spin_balance,
    static_contact,
    static_contact_point,
    wheel_loads,
)
from models.contact_geometry import T_SIN, contact_table_2d
from models.vehicle import VehicleParams, vehicle_model
from models.wheel_rail import WheelRailParams

__all__ = ["climb_path", "climb_ratio", "max_contact_angle", "nadal_limit"]

SPEED = 70.0  # [m/s]; quasi-static creepages do not depend on it (ratios of velocities)
U_STEP = 1e-4  # [m] lateral step of the climb path
U_MAX = 0.030  # [m] beyond the flange clearance: the path stops there at the latest
# the spin/rail-solve loop of each wheelset state runs to 1 N (the time loop's SPIN_FORCE_TOL,
# 50 N, would be noise in an equilibrium solve to ~1 N)
OUTER_FORCE_TOL = 1.0  # [N]
OUTER_MAXIT = 20


def nadal_limit(delta: float, mu: float) -> float:
    """Nadal's single-wheel climb limit ``(tan delta - mu)/(1 + mu tan delta)`` [1].

    Parameters
    ----------
    delta : float
        Flange contact angle [rad].
    mu : float
        Friction coefficient [1].

    References
    ----------
    [R35] Nadal 1908.

    Examples
    --------
    >>> round(nadal_limit(math.radians(65.0), 0.3), 3)
    1.122
    >>> round(nadal_limit(math.radians(65.0), 0.0), 3) == round(math.tan(math.radians(65.0)), 3)
    True
    """
    t = math.tan(delta)
    return (t - mu) / (1.0 + mu * t)


def _largest_angle(tab) -> float:
    """Largest contact angle [rad] of a 2-D contact table's zero-roll row."""
    row = level_row(tab.a0, tab.da, tab.data.shape[0])
    return float(math.asin(min(1.0, float(np.max(tab.data[row, :, T_SIN])))))


def max_contact_angle(wheel_rail: WheelRailParams | None = None) -> float:
    """Largest contact angle [rad] of the level wheel on its rail (contact table, zero roll).

    The flange angle that enters Nadal's limit: with the rail canted, the contact normal on
    the flange face is the wheel's flange angle in the track frame.

    Examples
    --------
    >>> round(math.degrees(max_contact_angle()), 1)
    65.0
    """
    return _largest_angle(contact_table_2d(wheel_rail or WheelRailParams()))


@kernel
def _wheelset_forces(cp, tab, e0, inv_de, a0, inv_da, u, z, phi, psi, speed, omg, wst, y_rd, xi_w,
                     ctab, out):
    """Rail forces on one wheelset at rest in the track frame but rolling at ``speed``.

    ``u`` lateral displacement toward the left rail [m], ``z`` vertical displacement [m],
    ``phi`` roll [rad], ``psi`` yaw [rad] (positive: heading toward the left rail), all from the
    static state. ``omg`` (1,) the axle spin / V [1/m] (start; updated), ``y_rd`` (2,) and
    ``xi_w`` (2,) the rail deflections and contact points (start; updated), ``wst`` (2,
    N_WSTATE). ``out``: lateral force on the wheelset (+left) [N], vertical [N], roll moment
    about the axle centre with the pushing force at rail level [N m], then per wheel (left,
    right) ``Q`` (outward force on the rail) [N], ``P`` (vertical force) [N], contact angle
    [rad], lift [m]; then the left wheel's creepages ``xi_x``, ``xi_y`` and spin [1/m].

    The same per-wheel steps as the time loop's contact block (:func:`models.simulate._forces`),
    with every velocity zero and the rail head a massless spring (``inv_dt = 0``).
    """
    r0 = cp[C_R0]
    b0 = cp[C_B0]
    mu = cp[C_MU]
    inv_v = 1.0 / speed
    cph = math.cos(phi)
    sph = math.sin(phi)
    n_roll = tab.shape[0]
    om = omg[0]
    for it in range(OUTER_MAXIT):
        for side in range(2):
            sgn = 1.0 - 2.0 * side
            ia, ib, fa = roll_cell(a0, inv_da, n_roll, sgn * phi)
            e_w = sgn * (u + r0 * sph) + b0 * (cph - 1.0)
            z_o = z + sgn * b0 * sph + r0 * (1.0 - cph)
            v_eta = -sgn * speed * psi
            guess = y_rd[side] if it == 0 else wst[side, W_Y]
            rail_solve(cp, tab, e0, inv_de, ia, ib, fa, cph, sgn * sph, sgn, e_w, z_o, 0.0, 0.0,
                       v_eta, 0.0, om, y_rd[side], guess, 0.0, inv_v, wst[side], ctab)
        om = spin_balance(wst[0], wst[1], om, mu, ctab)
        if (abs(wst[0, W_TY] - wst[0, W_FY]) * wst[0, W_CG] <= OUTER_FORCE_TOL
                and abs(wst[1, W_TY] - wst[1, W_FY]) * wst[1, W_CG] <= OUTER_FORCE_TOL):
            break
    omg[0] = om
    for k in range(3):
        out[k] = 0.0
    for side in range(2):
        sgn = 1.0 - 2.0 * side
        st = wst[side]
        lat, vert, _, _ = wheel_loads(st)
        y_rd[side] = st[W_Y]
        xi_w[side] = st[W_XI]
        yc = sgn * (b0 + st[W_XI])
        fy = sgn * lat
        out[0] += fy
        out[1] += vert
        # roll moment about the axle centre: the contact lies r below it, and the pushing force
        # (-sum fy) acts at rail level, r0 below it
        out[2] += yc * vert + (st[W_R] - r0) * fy
        out[3 + 4 * side] = -lat
        out[4 + 4 * side] = vert
        out[5 + 4 * side] = math.atan2(st[W_SG], st[W_CG])
        out[6 + 4 * side] = z + yc * phi
    st = wst[0]  # the flanging wheel's creepages
    out[11] = st[W_XIX0] - st[W_R] * om
    out[12] = st[W_XIY]
    out[13] = st[W_SPIN0] - om * st[W_SGW]


@dataclasses.dataclass(frozen=True)
class ClimbPath:
    """The quasi-static climb of :func:`climb_path`, one entry per lateral step.

    Attributes
    ----------
    u : ndarray
        Lateral displacement of the wheelset toward the flanging (left) rail [m].
    lateral_force : ndarray
        Lateral force at rail level that holds it there, ``H`` [N].
    l_over_v : ndarray
        The flanging wheel's ``Q/P`` [1].
    contact_angle : ndarray
        The flanging wheel's contact angle [rad].
    lift : ndarray
        The flanging wheel's rise from its static height [m].
    xi_x, xi_y, spin : ndarray
        The flanging wheel's creepages [1, 1] and spin [1/m] (local frame, lateral outward).
    onset : int
        Index of the climbing onset (the first state on the flange face), or -1 if the path
        ended first.

    Examples
    --------
    >>> p = climb_path(0.01, creep_law="default")
    >>> k = p.onset
    >>> round(math.degrees(p.contact_angle[k]), 1), bool(p.lateral_force[k] > 0.0)  # on the face
    (65.0, True)
    """

    u: np.ndarray
    lateral_force: np.ndarray
    l_over_v: np.ndarray
    contact_angle: np.ndarray
    lift: np.ndarray
    xi_x: np.ndarray
    xi_y: np.ndarray
    spin: np.ndarray
    onset: int


def _setup(mu: float, creep_law: str | None, vehicle: VehicleParams | None,
           wheel_rail: WheelRailParams | None):
    p = wheel_rail or WheelRailParams(rail_tilt_stiffness=RIGID_RAIL)
    changes = {"mu": float(mu)}
    if creep_law is not None:
        changes["creep_law"] = creep_law
    p = dataclasses.replace(p, **changes)  # validated by the dataclass
    load = vehicle_model(vehicle or VehicleParams(), p).wheelset_load
    tab = contact_table_2d(p)
    y0, dz0, zeta0, r_s = static_contact(p, load / 2.0)
    cp = contact_arrays(p, dz0, zeta0, y0, r_s)
    return p, load, tab, cp, creep_table(p), y0, static_contact_point(p, load / 2.0), r_s


FACE_TOL = math.radians(0.25)  # [rad] contact angle this close to the largest: on the face
RIGID_RAIL = 1e9  # [N/m] rail head tilt stiffness of the check: 0.1 mm at 100 kN


def _arc_step(residual, y0: np.ndarray, tangent: np.ndarray, ds: float, tol: float = 2e-5,
              maxit: int = 40):
    """One pseudo-arc-length step of the climb path in scaled unknowns ``y``: the two
    equilibria plus ``(y - y0) . tangent = ds``; damped Newton, Jacobian by differences with a
    fixed step (the rail solves converge to RAIL_TOL, so relative steps would see noise).
    ``None`` if it does not converge."""
    y = y0 + ds * tangent
    eps = 1e-3
    for _ in range(maxit):
        f = np.append(residual(y), (y - y0) @ tangent - ds)
        if np.max(np.abs(f[:2])) < tol and abs(f[2]) < 1e-6:
            return y
        jac = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = eps
            jac[:2, j] = (residual(y + e) - f[:2]) / eps
        jac[2] = tangent
        try:
            dy = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            return None
        y = y + min(1.0, 2.0 / max(float(np.max(np.abs(dy))), 1e-30)) * dy
    return None


SNAP_U = (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)  # trial lateral jumps of a snap, in path steps


def _snap(residual, y0: np.ndarray, h_ratio: float, angle: float, load: float, out: np.ndarray):
    """The equilibrium at the same lateral force ``h_ratio`` (H / axle load) further along ``u``
    than ``y0``, on a contact angle at least ``angle``: Newton from trial jumps in ``u``.
    ``None`` if there is none within the trials."""
    def res3(y):
        r = residual(y)
        return np.array([r[0], r[1], -out[0] / load - h_ratio])

    eps = 1e-3
    for du in SNAP_U:
        y = y0 + np.array([du, 0.0, 0.0])
        for _ in range(40):
            f = res3(y)
            if np.max(np.abs(f)) < 2e-5:
                break
            jac = np.empty((3, 3))
            for j in range(3):
                e = np.zeros(3)
                e[j] = eps
                jac[:, j] = (res3(y + e) - f) / eps
            try:
                dy = np.linalg.solve(jac, -f)
            except np.linalg.LinAlgError:
                break
            y = y + min(1.0, 2.0 / max(float(np.max(np.abs(dy))), 1e-30)) * dy
        else:
            continue
        if np.max(np.abs(res3(y))) < 2e-5 and y[0] > y0[0] + 0.25 and out[5] >= angle:
            return y
    return None


def climb_path(aoa: float, mu: float = 0.3, creep_law: str | None = None,
               vehicle: VehicleParams | None = None, wheel_rail: WheelRailParams | None = None,
               step: float = U_STEP) -> ClimbPath:
    """March one wheelset quasi-statically into the left rail until it climbs.

    See the module docstring for the model and the onset. Parameters as :func:`climb_ratio`;
    ``step`` [m] the arc-length step of the march in ``(u, z, b0 phi)``. The path is followed by
    pseudo-arc-length continuation through the steep flange root. It ends two states after the
    onset, when the flanging wheel has risen by the flange height, or at ``u =`` :data:`U_MAX`.

    Returns
    -------
    ClimbPath

    Examples
    --------
    A yawed wheelset runs into the flange by itself: at the tread its lateral creep forces push
    it toward the rail, so the force that holds it there is negative (about mu times the axle
    load), and it turns positive only once the flange carries it:

    >>> p = climb_path(0.01, creep_law="default")
    >>> bool(p.lateral_force[0] < -30e3), bool(p.lateral_force[p.onset] > 0.0)
    (True, True)
    """
    if not (math.isfinite(aoa) and abs(aoa) <= 0.1):
        raise ValueError(f"aoa={aoa!r} rad is out of range; valid range is [-0.1, 0.1] rad")
    if not (math.isfinite(mu) and 0.0 < mu <= 1.0):
        raise ValueError(f"mu={mu!r} (friction coefficient, 1) is out of range; valid range is "
                         "(0, 1] (take mu -> 0 as a small positive value)")
    p, load, tab, cp, ctab, y0, xi0, r_s = _setup(mu, creep_law, vehicle, wheel_rail)
    args = (cp, tab.data, tab.e0, 1.0 / tab.de, tab.a0, 1.0 / tab.da if tab.da > 0 else 0.0)
    omg = np.array([1.0 / r_s])
    wst = np.zeros((2, N_WSTATE))
    y_rd = np.full(2, y0)
    xi_w = np.full(2, xi0)
    out = np.zeros(14)
    unit = np.array([step, step, step / p.contact_half_distance])  # y = (u, z, phi) / unit

    def residual(y):
        x = y * unit
        _wheelset_forces(*args, x[0], x[1], x[2], float(aoa), SPEED, omg, wst, y_rd, xi_w, ctab,
                         out)
        return np.array([out[1] / load - 1.0, out[2] / (load * p.contact_half_distance)])

    d_max = _largest_angle(tab)  # the table _setup built
    rows = []
    y = np.zeros(3)
    tangent = np.array([1.0, 0.0, 0.0])
    ds = 1.0
    onset = -1
    for _ in range(5000):
        y_new = _arc_step(residual, y, tangent, ds)
        if y_new is None:
            ds *= 0.5
            if ds >= 1e-3:
                continue
            # the path jumps (the contact point leaves the flange root for the face, two-point
            # contact): hold the force and snap to the equilibrium further on, as a slowly
            # pushed wheelset would
            residual(y)
            y_new = _snap(residual, y, -out[0] / load, out[5], load, out)
            if y_new is None:
                break
            tangent = np.array([1.0, 0.0, 0.0])
            ds = 1.0
        tangent = (y_new - y) / np.linalg.norm(y_new - y)
        y = y_new
        ds = min(1.0, 1.5 * ds)
        residual(y)  # leave ``out`` at the solution
        rows.append((y[0] * unit[0], -out[0], out[3] / out[4] if out[4] > 0.0 else math.nan,
                     out[5], out[6], out[11], out[12], out[13]))
        if onset < 0 and out[5] >= d_max - FACE_TOL:
            onset = len(rows) - 1
        if (onset >= 0 and len(rows) > onset + 2) or out[6] > p.flange_height \
                or y[0] * unit[0] > U_MAX:
            break
    cols = [np.array(c) for c in zip(*rows, strict=True)]
    return ClimbPath(*cols, onset=onset)


def climb_ratio(aoa: float, mu: float = 0.3, creep_law: str | None = None,
                vehicle: VehicleParams | None = None,
                wheel_rail: WheelRailParams | None = None) -> float:
    """L/V of the flanging wheel at which one wheelset starts to climb the rail [1].

    One wheelset of ``vehicle`` (default: vehicle A's parameters, :class:`VehicleParams`) on
    ``wheel_rail`` (default profiles), at its static axle load, pushed toward the left rail by a
    slowly increasing lateral force at rail level, at a fixed angle of attack. The onset is
    where the flange face first carries the wheel (module docstring).

    Parameters
    ----------
    aoa : float
        Angle of attack [rad], in [-0.1, 0.1]; positive: the flange leads into the rail.
    mu : float
        Friction coefficient [1], in (0, 1].
    creep_law : str, optional
        A :data:`models.creep.LAWS` name; ``None``: the one of ``wheel_rail``.

    Returns
    -------
    float
        ``Q/P`` of the flanging wheel at the onset; NaN if the path ends before it.

    References
    ----------
    [R35] Nadal 1908; [R36] Wu & Wilson 2006.

    Examples
    --------
    Under the FASTSIM-based law the climb ratio at a large angle of attack is Nadal's; without
    one, only the spin pushes up the flange and the ratio is well above it:

    >>> d = max_contact_angle()
    >>> lv40 = climb_ratio(0.04, creep_law="default")
    >>> lv0 = climb_ratio(0.0, creep_law="default")
    >>> round(nadal_limit(d, 0.3), 2), round(lv40, 2), round(lv0, 2)
    (1.12, 1.17, 1.55)
    """
    path = climb_path(aoa, mu, creep_law, vehicle, wheel_rail)
    return float(path.l_over_v[path.onset]) if path.onset >= 0 else math.nan

"""Wheel and rail profiles and the rigid contact tables built from them.

See :mod:`models.contact` for the coordinates (outward lateral ``e``, wheel ``xi``, rail ``eta``)
and for the 1-D table columns, and docs/contact-geometry.md for the 2-D table. The kernels that
use the tables live in :mod:`models.contact`.

Profiles
--------
* Rail ``rail_section="arc"``: one crown arc ``rail_crown_radius`` and corner arcs
  ``rail_corner_radius`` meeting vertical side faces at ``±rail_half_width`` (pre-issue-9).
  ``"jis60"``: compound head, crown arc (``rail_crown_radius``) over ``|u| <= 10 mm``, side arcs
  (``rail_side_radius``), corner arcs (``rail_corner_radius``) and vertical faces at
  ``±rail_half_width`` (EN 13674-1 60E1 radii R300/R80/R13 [R14] as a labelled proxy for the JIS
  60 kg head [R12], whose radii were not found). Either head is canted by ``atan(rail_inclination)`` toward
  the track centre (counterclockwise in the outward/up plane) and then placed so that its
  highest point is at ``z = 0`` and its gauge side, 14 mm below that point, is at
  ``eta = -rail_half_width``: the gauge point, and so ``flange_clearance``, stays where the
  upright rail has it. With ``rail_inclination = 0`` and ``"arc"`` the head is today's exactly.
* Wheel: :func:`wheel_profile` (tread, chamfer, flange); for ``wheel_outer_edge < 0.5 m`` the
  tread ends at ``xi = wheel_outer_edge`` in a 5 mm rounding into an 80 deg outer face (no
  material beyond it).

2-D table (:func:`contact_table_2d`)
------------------------------------
For a wheel profile rolled by ``alpha`` (counterclockwise about its origin, the tape-circle
point) and shifted outward by ``e``, the rigid contact minimises
``Z_rot(eta - e) - z_rail(eta)``; columns ``T_ZETA..T_XI`` as the 1-D table with
``gamma = atan w'(xi*) + alpha``, plus the Hertz constant ``T_G`` and Kalker coefficients
``T_K11..T_K33`` per contact point (see :func:`hertz_constants`, :func:`kalker_coefficients`).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.special import ellipk, elliprd

from models.wheel_rail import (  # noqa: F401 - the table columns, named where tables are built
    N_TCOLS,
    N_TCOLS2,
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

# jis60 head: half width of the central crown arc [m] (assumed; 60E1-like proportion, R12/R14)
JIS60_CROWN_HALF_WIDTH = 0.010
# Gauge point: 14 mm below the head top (EN 13848-1 / UIC gauge definition [R31])
GAUGE_DEPTH = 0.014
# Depth of the side faces kept in the rail outline [m] (below it the rail is "absent", -1 m)
RAIL_FACE_DEPTH = 0.05
# Finite wheel: rounding radius of the outer edge [m] and angle of the outer face [deg] (assumed)
WHEEL_EDGE_RADIUS = 0.005
WHEEL_FACE_ANGLE_DEG = 80.0
# Rail grid of the contact search [m] and wheel sampling grid
D_ETA = 2e-5
XI_MIN, XI_MAX, D_XI = -0.25, 0.25, 1e-5


# ---------------------------------------------------------------------------------------------
# Rail
# ---------------------------------------------------------------------------------------------


def _legacy_rail(p: WheelRailParams) -> bool:
    return p.rail_section == "arc" and p.rail_inclination == 0.0


@functools.lru_cache(maxsize=32)
def _rail_outline(p: WheelRailParams):
    """Visible rail surface as pieces ordered from the gauge side to the field side.

    Returns ``(arcs, face, support)``: ``arcs`` rows ``(cx, cz, R, x_lo, x_hi)`` (placed centre,
    radius, lateral interval, upper half circle), ``face`` ``(x0, z0, x1, z1)`` the visible field
    face or None, ``support`` ``(eta_lo, eta_hi)``.
    """
    w, rc, rg = p.rail_half_width, p.rail_crown_radius, p.rail_corner_radius
    half = 0.5 * math.pi
    if p.rail_section == "arc":
        cx = w - rg
        cz = -rc + math.sqrt((rc - rg) ** 2 - cx**2)
        ta = math.atan2(cx, cz + rc)
        up = [(-cx, cz, rg, -half, -ta), (0.0, -rc, rc, -ta, ta), (cx, cz, rg, ta, half)]
        z_face = cz
    else:
        rs = p.rail_side_radius
        u1 = JIS60_CROWN_HALF_WIDTH
        if not (rg < rs < rc and u1 < rc):
            raise ValueError("jis60 head needs corner < side < crown radius")
        t1 = math.asin(u1 / rc)
        csx, csz = (rc - rs) * math.sin(t1), -rc + (rc - rs) * math.cos(t1)
        cgx = w - rg
        dx = cgx - csx
        if not (0.0 < dx < rs - rg):
            raise ValueError("jis60 head: corner and side arcs cannot be joined at this width")
        cgz = csz + math.sqrt((rs - rg) ** 2 - dx**2)
        t2 = math.atan2(dx, cgz - csz)
        up = [(-cgx, cgz, rg, -half, -t2), (-csx, csz, rs, -t2, -t1), (0.0, -rc, rc, -t1, t1),
              (csx, csz, rs, t1, t2), (cgx, cgz, rg, t2, half)]
        z_face = cgz
    if _legacy_rail(p):
        arcs = [(c[0], c[1], c[2], c[0] + c[2] * math.sin(c[3]), c[0] + c[2] * math.sin(c[4]))
                for c in up]
        return tuple(arcs), None, (-w, w)
    b = math.atan(p.rail_inclination)
    cb, sb = math.cos(b), math.sin(b)

    def rot(x, z):
        return x * cb - z * sb, x * sb + z * cb

    # head top: the arc holding the upright normal angle b (rotated normal vertical)
    top = next(c for c in up if c[3] <= b <= c[4])
    tz = -(rot(top[0], top[1])[1] + top[2])
    # gauge point: gauge-side outline (corner arc, then vertical face) at z = -GAUGE_DEPTH
    cgx, cgz, rg_ = up[0][0], up[0][1], up[0][2]
    th = np.linspace(up[0][4], -half, 20001)
    pts = [np.array(rot(cgx + rg_ * np.sin(th), cgz + rg_ * np.cos(th)))]
    t = np.linspace(0.0, RAIL_FACE_DEPTH, 20001)
    pts.append(np.array(rot(-w + 0.0 * t, z_face - t)))
    for side_arc in up[1:0:-1]:  # pieces above the corner (side arc, crown), top-down order
        th = np.linspace(min(b, side_arc[4]), side_arc[3], 20001)
        pts.insert(0, np.array(rot(side_arc[0] + side_arc[2] * np.sin(th),
                                   side_arc[1] + side_arc[2] * np.cos(th))))
    xs = np.concatenate([q[0] for q in pts])
    zs = np.concatenate([q[1] for q in pts]) + tz
    k = int(np.argmax(zs < -GAUGE_DEPTH))
    f = (-GAUGE_DEPTH - zs[k - 1]) / (zs[k] - zs[k - 1])
    tx = -w - (xs[k - 1] + f * (xs[k] - xs[k - 1]))
    arcs = []
    for cx, cz, r, lo, hi in up:
        lo, hi = max(lo - b, -half), min(hi - b, half)  # rotated normal angles, visible part
        if hi <= lo:
            continue
        x, z = rot(cx, cz)
        x, z = x + tx, z + tz
        arcs.append((x, z, r, x + r * math.sin(lo), x + r * math.sin(hi)))
    x0, z0 = rot(w, z_face)
    x1, z1 = rot(w, z_face - RAIL_FACE_DEPTH)
    face = (x0 + tx, z0 + tz, x1 + tx, z1 + tz) if b > 0.0 else None
    eta_hi = face[2] if face is not None else arcs[-1][4]
    return tuple(arcs), face, (arcs[0][3], eta_hi)


def rail_geometry(p: WheelRailParams, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rail surface height [m], slope [1] and curvature [1/m] at outward positions ``eta`` [m].

    Curvature ``-z''/(1 + z'^2)^1.5`` (convex crown > 0). Outside the head: height -1 m, slope
    and curvature 0.

    References
    ----------
    [R12] JIS E 1101 60 kg rail (head width 65 mm).
    [R14] EN 13674-1, 60E1 head radii R300, R80, R13 (a labelled proxy).

    Examples
    --------
    On the 1/40-canted ``jis60`` head the crown (R300) holds the highest point; off the head
    the height is -1 m:

    >>> from models.wheel_rail import WheelRailParams
    >>> p = WheelRailParams()
    >>> eta = np.linspace(-0.03, 0.03, 6001)
    >>> z, slope, kappa = rail_geometry(p, eta)
    >>> i = int(np.argmax(z))
    >>> abs(float(z[i])) < 1e-9, round(float(kappa[i]), 6), 1.0 / p.rail_crown_radius
    (True, 3.333333, 3.3333333333333335)
    >>> rail_geometry(p, np.array([0.1]))[0].tolist()
    [-1.0]
    """
    eta = np.asarray(eta, dtype=np.float64)
    arcs, face, _ = _rail_outline(p)
    z = np.full(eta.shape, -1.0)
    dz = np.zeros(eta.shape)
    kap = np.zeros(eta.shape)
    for cx, cz, r, lo, hi in arcs:
        m = (eta >= lo) & (eta <= hi)
        u = eta[m] - cx
        s = np.sqrt(np.maximum(r * r - u * u, 0.0))
        z[m] = cz + s
        dz[m] = -u / np.maximum(s, 1e-300)
        kap[m] = 1.0 / r
    if face is not None:
        x0, z0, x1, z1 = face
        m = (eta > x0) & (eta <= x1)
        sl = (z1 - z0) / (x1 - x0)
        z[m] = z0 + sl * (eta[m] - x0)
        dz[m] = sl
    return z, dz, kap


def rail_support(p: WheelRailParams) -> tuple[float, float]:
    """Lateral extent ``(eta_lo, eta_hi)`` [m] of the visible rail surface.

    Examples
    --------
    The upright ``arc`` head spans its 65 mm width; the canted ``jis60`` head keeps its gauge
    point, and its field face shows:

    >>> from models.wheel_rail import WheelRailParams
    >>> rail_support(WheelRailParams(rail_section="arc", rail_inclination=0.0))
    (-0.0325, 0.0325)
    >>> lo, hi = rail_support(WheelRailParams())
    >>> round(float(lo), 4), round(float(hi), 4)
    (-0.0325, 0.0337)
    """
    return _rail_outline(p)[2]


def rail_profile(p: WheelRailParams, eta: np.ndarray) -> np.ndarray:
    """Rail head height [m] (0 at the head top) at outward positions ``eta`` [m].

    ``arc``: crown arc of radius ``rail_crown_radius`` joined tangentially to corner arcs of
    radius ``rail_corner_radius`` that meet vertical side faces at ``±rail_half_width``;
    ``jis60``: crown, side and corner arcs (module docstring). Canted by ``rail_inclination``
    (module docstring). Outside the head the height is -1 m (no rail).

    References
    ----------
    [R12] JIS E 1101 60 kg rail (head width 65 mm).
    [R14] EN 13674-1, 60E1 head radii (a labelled proxy).

    Examples
    --------
    The upright ``arc`` head is symmetric and 0 at its crown:

    >>> from models.wheel_rail import WheelRailParams
    >>> p = WheelRailParams(rail_section="arc", rail_inclination=0.0)
    >>> z = rail_profile(p, np.array([0.0, -0.01, 0.01, 0.05]))
    >>> float(z[0]), bool(z[1] == z[2]), float(z[3])
    (0.0, True, -1.0)
    >>> round(float(-z[1]), 7)  # crown arc R300 at 10 mm: 10^2 / (2 * 300) mm
    0.0001667
    """
    eta = np.asarray(eta, dtype=np.float64)
    if not _legacy_rail(p):
        return rail_geometry(p, eta)[0]
    rc, rg, w = p.rail_crown_radius, p.rail_corner_radius, p.rail_half_width
    a = np.abs(eta)
    cx = w - rg  # corner circle centre, lateral
    cz = -rc + math.sqrt((rc - rg) ** 2 - cx**2)  # corner circle centre, vertical
    at = cx * rc / (rc - rg)  # tangent point
    crown = -rc + np.sqrt(np.maximum(rc**2 - a**2, 0.0))
    corner = cz + np.sqrt(np.maximum(rg**2 - (a - cx) ** 2, 0.0))
    z = np.where(a <= at, crown, corner)
    return np.where(a <= w, z, -1.0)


# ---------------------------------------------------------------------------------------------
# Wheel
# ---------------------------------------------------------------------------------------------


def _fillet(xa, za, sa, sb, radius, concave):
    """Centre and tangent points of a circle tangent to two lines through (xa, za).

    Line A has slope ``sa`` (used for x > xa), line B slope ``sb`` (x < xa). ``concave``: the
    circle lies below both lines (throat); else above (convex tip, inside the material).
    """
    sign = -1.0 if concave else 1.0
    na = np.array([-sa, 1.0]) / math.hypot(sa, 1.0) * sign  # unit normals toward the centre
    nb = np.array([-sb, 1.0]) / math.hypot(sb, 1.0) * sign
    # centre c satisfies n·(c - P) = radius for both lines through P = (xa, za)
    m = np.array([na, nb])
    c = np.linalg.solve(m, np.array([radius, radius])) + np.array([xa, za])
    ta = c - radius * na
    tb = c - radius * nb
    return c, ta, tb


def wheel_profile(p: WheelRailParams, xi: np.ndarray) -> np.ndarray:
    """Wheel surface height [m] above the nominal contact level at wheel positions ``xi`` [m].

    ``xi`` points outward from the tape circle (``xi < 0`` toward the flange). Tread: cone of
    slope ``conicity`` (or, for ``arc``, a cone whose slope grows toward the flange as
    ``-xi / tread_arc_radius``); outer edge chamfer 1:10 beyond 65 mm; flange face at
    ``flange_angle`` joined to the tread by a throat fillet and ending in a rounded tip
    ``flange_height`` below the tape-circle level; back face at 80 deg. Finite wheel
    (``wheel_outer_edge < 0.5 m``): the tread (or chamfer) line meets an outer face at
    ``WHEEL_FACE_ANGLE_DEG`` at ``xi = wheel_outer_edge``, the corner rounded by
    ``WHEEL_EDGE_RADIUS``; beyond it the surface rises along the face (no material below it).

    References
    ----------
    [R15] EN 13715 / UIC 510-2 (wheel width and tape circle, a labelled proxy for the edge).
    [R10] Okamoto 1999 (arc treads of later Shinkansen bogies, ``tread="arc"``).

    Examples
    --------
    The default 1/40 cone rises outward with slope ``conicity``; the flange reaches
    ``flange_height`` below the tape-circle level:

    >>> from models.wheel_rail import WheelRailParams
    >>> p = WheelRailParams()
    >>> w = wheel_profile(p, np.array([0.0, 0.01]))
    >>> float(w[0]), round(float(w[1] / 0.01), 9)
    (0.0, 0.025)
    >>> xi = np.linspace(-0.08, 0.0, 8001)
    >>> round(float(wheel_profile(p, xi).min()), 6)
    -0.03
    """
    xi = np.asarray(xi, dtype=np.float64)
    lam, hf = p.conicity, p.flange_height
    tb = math.tan(p.flange_angle)
    rt = p.tread_arc_radius if p.tread == "arc" else math.inf

    def tread(x):
        x = np.asarray(x, dtype=np.float64)
        quad = np.where(x < 0.0, x * x / (2.0 * rt), 0.0) if math.isfinite(rt) else 0.0 * x
        out = lam * x - quad
        edge = 0.065
        return np.where(x > edge, lam * edge + 0.1 * (x - edge) + lam * (x - edge), out)

    def tread_slope(x):
        return lam - (x / rt if (math.isfinite(rt) and x < 0.0) else 0.0)

    # Flange face passes eta = -(w + clearance) at 14 mm below the rail top (gauge line).
    x_face = -(p.rail_half_width + p.flange_clearance)
    z_face = -0.014
    # root corner x_f where the face line meets the tread: tread(x_f) - tb (x_f - x_face) = z_face
    x_f = x_face
    for _ in range(50):
        g = float(tread(x_f)) - tb * (x_f - x_face) - z_face
        x_f -= g / (tread_slope(x_f) - tb)
    z_f = float(tread(x_f))
    s_tr = tread_slope(x_f)
    c_r, t_r_a, t_r_b = _fillet(x_f, z_f, s_tr, tb, p.flange_root_radius, concave=True)
    # flange tip: face line meets the tip level -hf; the tip is a circle tangent to the face
    # whose lowest point is at -hf, then an 80 deg back face.
    rtip = p.flange_tip_radius
    nface = np.array([tb, -1.0]) / math.hypot(tb, 1.0)  # unit normal into the material (up-in)
    # centre at height -hf + rtip, at distance rtip from the face line (inside the material)
    # face line: z = z_f + tb (x - x_f)  ->  points with (x,z): tb x - z + (z_f - tb x_f) = 0
    cz = -hf + rtip
    # signed distance of centre from the line must be -rtip (on the material side: above/left)
    # d = (tb cx - cz + z_f - tb x_f)/hypot ; material side has d < 0
    cx = (-rtip * math.hypot(tb, 1.0) + cz - z_f + tb * x_f) / tb
    tip_t_face = np.array([cx, cz]) - rtip * (-nface)  # tangent point on the face
    back = math.tan(math.radians(80.0))
    z = tread(xi)
    face = z_f + tb * (xi - x_f)
    z = np.where(xi < x_f, face, z)
    # throat fillet between tangent points (t_r_b on the face side, t_r_a on the tread side)
    in_root = (xi >= t_r_b[0]) & (xi <= t_r_a[0])
    root = c_r[1] + np.sqrt(np.maximum(p.flange_root_radius**2 - (xi - c_r[0]) ** 2, 0.0))
    z = np.where(in_root, root, z)
    # tip arc from the face tangent point to the bottom (x = cx), then back face
    in_tip = (xi < tip_t_face[0]) & (xi >= cx)
    tip = cz - np.sqrt(np.maximum(rtip**2 - (xi - cx) ** 2, 0.0))
    z = np.where(in_tip, tip, z)
    # beyond the bottom: tip arc on the back side until its slope reaches the back face
    xb = cx - rtip * math.sin(math.atan(back))
    zb = cz - rtip * math.cos(math.atan(back))
    in_tip_back = (xi < cx) & (xi >= xb)
    z = np.where(in_tip_back, tip, z)
    z = np.where(xi < xb, zb + back * (xb - xi), z)
    if p.wheel_outer_edge < 0.5:
        z = _outer_edge(p, xi, z, tread)
    return z


def _outer_edge(p: WheelRailParams, xi: np.ndarray, z: np.ndarray, tread) -> np.ndarray:
    """Replace the tread beyond the rounding start by the rounded edge and the outer face."""
    xe = p.wheel_outer_edge
    h = 1e-7
    ze = float(tread(xe))
    s_in = float(tread(xe) - tread(xe - h)) / h  # tread slope just inside the edge
    s_face = math.tan(math.radians(WHEEL_FACE_ANGLE_DEG))
    c, t_face, t_tread = _fillet(xe, ze, s_face, s_in, WHEEL_EDGE_RADIUS, concave=False)
    rnd = c[1] - np.sqrt(np.maximum(WHEEL_EDGE_RADIUS**2 - (xi - c[0]) ** 2, 0.0))
    z = np.where((xi >= t_tread[0]) & (xi <= t_face[0]), rnd, z)
    return np.where(xi > t_face[0], t_face[1] + s_face * (xi - t_face[0]), z)




# ---------------------------------------------------------------------------------------------
# Contact table (1-D, wheel upright)
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ContactTable:
    """Rigid contact geometry against the outward wheel offset ``e`` on a uniform grid.

    Attributes
    ----------
    e0 : float
        First grid point [m].
    de : float
        Grid step [m].
    data : np.ndarray
        ``(n, 6)`` columns zeta [m], sin gamma, cos gamma, tan gamma [1], r [m], xi [m].

    Examples
    --------
    >>> from models.wheel_rail import WheelRailParams
    >>> t = contact_table(WheelRailParams(table_step=1e-3))
    >>> t.data.shape, round(float(t.e[0]), 6), round(float(t.e[-1]), 6)
    ((191, 6), -0.095, 0.095)
    >>> i0 = int(np.argmin(np.abs(t.e)))  # centred: about r0, near the tape circle
    >>> round(float(t.column("r")[i0]), 3), abs(float(t.column("xi")[i0])) < 1e-3
    (0.43, True)
    """

    e0: float
    de: float
    data: np.ndarray

    @property
    def e(self) -> np.ndarray:
        """Grid of offsets [m]."""
        return self.e0 + self.de * np.arange(self.data.shape[0])

    def column(self, name: str) -> np.ndarray:
        """One column by name: zeta, gamma, r, xi."""
        if name == "gamma":
            return np.arctan2(self.data[:, T_SIN], self.data[:, T_COS])
        idx = {"zeta": T_ZETA, "r": T_R, "xi": T_XI, "sin": T_SIN, "cos": T_COS, "tan": T_TAN}
        return self.data[:, idx[name]]


def _e_grid(p: WheelRailParams) -> np.ndarray:
    n = int(round(2.0 * p.table_range / p.table_step)) + 1
    return -p.table_range + p.table_step * np.arange(n)


def _eta_grid(p: WheelRailParams) -> np.ndarray:
    lo, hi = rail_support(p)
    return np.arange(lo, hi + 0.5 * D_ETA, D_ETA)


@functools.lru_cache(maxsize=16)
def contact_table(p: WheelRailParams) -> ContactTable:
    """Build the contact table of ``p`` (cached per parameter set).

    The gap is minimised on a 0.02 mm rail grid and the minimum refined by a parabola through
    its neighbours, so ``zeta`` is smooth to well below a micrometre. This is the reference
    (pre-issue-9) algorithm, kept as it was; the rail grid spans the visible rail
    (:func:`rail_support`, ``±rail_half_width`` for the upright arc rail).

    Examples
    --------
    Centred (``e = 0``) the wheel sits on its 1/40 tread (1.43 deg, ``zeta = 0``); 10 mm
    outward, beyond the 7.5 mm flange clearance, it touches with its 65 deg flange face; the
    wheel rises at most by the flange height (the flange tip on the rail head):

    >>> from models.wheel_rail import WheelRailParams
    >>> t = contact_table(WheelRailParams(table_step=1e-3))
    >>> i0 = int(np.argmin(np.abs(t.e)))
    >>> abs(float(t.column("zeta")[i0])) < 1e-9, round(math.degrees(t.column("gamma")[i0]), 2)
    (True, 1.43)
    >>> i = int(np.argmin(np.abs(t.e - 0.010)))
    >>> round(math.degrees(t.column("gamma")[i]), 1), round(float(t.column("zeta").max()), 3)
    (65.0, 0.03)
    """
    de = p.table_step
    e = _e_grid(p)
    n = e.size
    d_eta = D_ETA
    eta = _eta_grid(p)
    zr = rail_profile(p, eta)
    xi_grid = np.arange(XI_MIN, XI_MAX, D_XI)
    wh_grid = wheel_profile(p, xi_grid)
    slope_grid = np.gradient(wh_grid, xi_grid)
    data = np.empty((n, N_TCOLS))
    zmin = np.empty(n)
    xi_c = np.empty(n)
    chunk = 200
    for k0 in range(0, n, chunk):
        ek = e[k0 : k0 + chunk]
        xs = eta[None, :] - ek[:, None]
        gap = np.interp(xs, xi_grid, wh_grid) - zr[None, :]
        j = np.argmin(gap, axis=1)
        jm = np.clip(j - 1, 0, eta.size - 1)
        jp = np.clip(j + 1, 0, eta.size - 1)
        rows = np.arange(ek.size)
        g0, gm, gp = gap[rows, j], gap[rows, jm], gap[rows, jp]
        curv = gp - 2.0 * g0 + gm
        shift = np.where((curv > 1e-15) & (j > 0) & (j < eta.size - 1),
                         0.5 * (gm - gp) / np.where(curv > 1e-15, curv, 1.0), 0.0)
        shift = np.clip(shift, -0.5, 0.5)
        zmin[k0 : k0 + chunk] = g0 - 0.25 * (gm - gp) * shift
        xi_c[k0 : k0 + chunk] = eta[j] + shift * d_eta - ek
    i0 = int(np.argmin(np.abs(e)))
    zeta = -(zmin - zmin[i0])
    slope = np.interp(xi_c, xi_grid, slope_grid)
    gam = np.arctan(slope)
    data[:, T_ZETA] = zeta
    data[:, T_SIN] = np.sin(gam)
    data[:, T_COS] = np.cos(gam)
    data[:, T_TAN] = slope
    data[:, T_R] = p.wheel_radius - np.interp(xi_c, xi_grid, wh_grid)
    data[:, T_XI] = xi_c
    data.setflags(write=False)
    return ContactTable(e0=float(e[0]), de=float(de), data=np.ascontiguousarray(data))


# ---------------------------------------------------------------------------------------------
# Hertz and Kalker per contact point
# ---------------------------------------------------------------------------------------------

# Kalker's linear creep coefficients (Kalker 1967/1990 [R4]); C11, C22, C23 cross-checked
# against a public transcription [R17],
# C33 not cross-checked. Columns s = a/b = 0.1..1.0, then b/a = 0.9..0.1 (a: rolling
# direction), rows nu = 0, 0.25, 0.5.
KALKER_NU = np.array([0.0, 0.25, 0.5])
KALKER_S = np.round(np.arange(0.1, 1.95, 0.1), 10)  # table variable: a/b, then 2 - b/a
KALKER_C11 = np.array([
    [2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40,
     3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7],
    [3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12,
     4.22, 4.36, 4.54, 4.78, 5.10, 5.57, 6.34, 7.78, 11.7],
    [4.85, 4.81, 4.80, 4.82, 4.83, 4.91, 4.97, 5.05, 5.12, 5.20,
     5.30, 5.42, 5.58, 5.80, 6.11, 6.57, 7.34, 8.82, 12.9]])
KALKER_C22 = np.array([
    [2.51, 2.59, 2.68, 2.78, 2.88, 2.98, 3.09, 3.19, 3.29, 3.40,
     3.51, 3.65, 3.82, 4.06, 4.37, 4.84, 5.57, 6.96, 10.7],
    [2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67,
     3.81, 3.99, 4.21, 4.50, 4.90, 5.48, 6.40, 8.14, 12.8],
    [2.53, 2.66, 2.81, 2.98, 3.14, 3.31, 3.48, 3.65, 3.82, 3.98,
     4.16, 4.39, 4.67, 5.04, 5.56, 6.31, 7.51, 9.79, 16.0]])
KALKER_C23 = np.array([
    [0.334, 0.483, 0.607, 0.720, 0.827, 0.930, 1.03, 1.13, 1.23, 1.33,
     1.44, 1.58, 1.76, 2.01, 2.35, 2.88, 3.79, 5.72, 12.2],
    [0.473, 0.603, 0.715, 0.823, 0.929, 1.03, 1.14, 1.25, 1.36, 1.47,
     1.59, 1.75, 1.95, 2.23, 2.62, 3.24, 4.32, 6.63, 14.6],
    [0.731, 0.809, 0.889, 0.977, 1.07, 1.18, 1.29, 1.40, 1.51, 1.63,
     1.77, 1.94, 2.18, 2.50, 2.96, 3.70, 5.01, 7.89, 18.0]])
KALKER_C33 = np.array([
    [6.42, 3.46, 2.49, 2.02, 1.74, 1.56, 1.43, 1.34, 1.27, 1.21,
     1.16, 1.10, 1.05, 1.01, 0.958, 0.912, 0.868, 0.828, 0.795],
    [8.28, 4.27, 2.96, 2.32, 1.93, 1.68, 1.50, 1.37, 1.27, 1.19,
     1.11, 1.04, 0.965, 0.892, 0.819, 0.747, 0.674, 0.601, 0.526],
    [11.7, 5.66, 3.72, 2.77, 2.22, 1.86, 1.60, 1.42, 1.27, 1.16,
     1.06, 0.954, 0.852, 0.751, 0.650, 0.549, 0.446, 0.341, 0.228]])


def kalker_coefficients(a_over_b: np.ndarray, nu: float) -> tuple[np.ndarray, ...]:
    """Kalker's ``C11, C22, C23, C33`` [1] at semi-axis ratios ``a/b`` (a: rolling direction).

    Quadratic (Lagrange) in ``nu`` through the three tabulated ratios, then linear in the
    table's own variable ``s`` (``a/b`` for ``a <= b``, ``2 - b/a`` beyond), held at the end
    values outside ``0.1 <= a/b <= 10`` (the patch is then clamped to the table's shape).

    References
    ----------
    [R4] Kalker 1990, Three-Dimensional Elastic Bodies in Rolling Contact (the table).
    [R17] Public transcription of C11, C22, C23 (cross-check).

    Examples
    --------
    A circular patch at ``nu = 0`` has ``C11 = C22``; at the tabulated ``nu = 0.25`` the table
    values come back exactly, and beyond ``a/b = 10`` the end column is held:

    >>> c11, c22, c23, c33 = kalker_coefficients(np.array([1.0]), 0.0)
    >>> float(c11[0]), float(c22[0])
    (3.4, 3.4)
    >>> c11, c22, c23, c33 = kalker_coefficients(np.array([1.0, 10.0, 20.0]), 0.25)
    >>> [round(float(c), 6) for c in c11]
    [4.12, 11.7, 11.7]
    """
    g = np.asarray(a_over_b, dtype=np.float64)
    s = np.where(g <= 1.0, g, 2.0 - 1.0 / np.maximum(g, 1e-300))
    s = np.clip(s, KALKER_S[0], KALKER_S[-1])
    x0, x1, x2 = KALKER_NU
    lw = np.array([(nu - x1) * (nu - x2) / ((x0 - x1) * (x0 - x2)),
                   (nu - x0) * (nu - x2) / ((x1 - x0) * (x1 - x2)),
                   (nu - x0) * (nu - x1) / ((x2 - x0) * (x2 - x1))])
    return tuple(np.interp(s, KALKER_S, lw @ c) for c in (KALKER_C11, KALKER_C22, KALKER_C23,
                                                            KALKER_C33))


def _kd(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Complete elliptic integrals ``K(m)`` and ``D(m) = (K - E)/m`` (scipy's ``m = e^2``).

    ``D`` from Carlson's ``R_D`` (``D = R_D(0, 1 - m, 1)/3``), free of the ``K - E``
    cancellation at small ``m``; ``E = K - m D`` (checked against ``scipy.special.ellipe``).
    """
    return ellipk(m), elliprd(0.0, 1.0 - m, 1.0) / 3.0


def _log_ratio(m: np.ndarray) -> np.ndarray:
    """``log(B/A)`` of the Hertz ellipse with eccentricity ``m = e^2``."""
    k, d = _kd(m)
    return np.log((k - d) / ((1.0 - m) * d))


@functools.lru_cache(maxsize=1)
def _ratio_table() -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 30.0, 6001)  # t = -log(1 - m): 1 - m down to 1e-13
    return _log_ratio(-np.expm1(-t)), t


def _solve_m(logq: np.ndarray, iters: int) -> np.ndarray:
    """Eccentricity ``m`` with ``log(B/A) = logq``: bisection on a bracket from a table.

    ``log(B/A)`` rises monotonically in ``t = -log(1 - m)``; a table on ``t`` brackets each
    root within one table cell, which ``iters`` bisections (of the exact relation) shrink to
    ``0.005 / 2^iters`` in ``t``.
    """
    lq, t = _ratio_table()
    logq = np.maximum(logq, 0.0)
    i = np.clip(np.searchsorted(lq, logq) - 1, 0, t.size - 2)
    lo, hi = t[i], t[i + 1]
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        up = _log_ratio(-np.expm1(-mid)) > logq
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    return -np.expm1(-0.5 * (lo + hi))


def hertz_constants(kx: np.ndarray, ky: np.ndarray, young: float, nu: float,
                    iters: int = 30) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hertz contact of two equal steels with relative curvatures ``kx`` (rolling), ``ky``.

    Parameters
    ----------
    kx, ky : array_like
        Relative principal curvatures [1/m] (both > 0), rolling and lateral direction.
    young, nu : float
        Young's modulus [Pa] and Poisson ratio [1] of both bodies.

    Returns
    -------
    tuple
        ``(G, a1, b1)``: approach ``delta = G N^(2/3)`` [m N^-2/3]; semi-axes
        ``a = a1 N^(1/3)`` (rolling) and ``b = b1 N^(1/3)`` (lateral) [m N^-1/3].

    Notes
    -----
    ``A = min/2``, ``B = max/2``; the eccentricity ``e^2 = m = 1 - (minor/major)^2`` solves
    ``B/A = (E/(1-m) - K)/(K - E) = (K - D)/((1 - m) D)`` (vectorised bisection, see
    :func:`_solve_m`);
    ``major^3 = 3 N D/(2 pi E* A)``, ``delta = 3 N K/(2 pi major E*)``,
    ``E* = E/(2(1 - nu^2))`` (Johnson, Contact Mechanics §3.4 / §4.2 [R16]). The major axis lies
    along the smaller curvature.

    References
    ----------
    [R16] Johnson 1985, Contact Mechanics, §3.4, §4.2.

    Examples
    --------
    Equal curvatures ``1/R`` (a sphere of radius R on a plane) give a circle with the sphere
    formula ``a = (3 N R / (4 E*))^(1/3)``:

    >>> young, nu, r = 2.1e11, 0.28, 0.43
    >>> g, a1, b1 = hertz_constants(np.array([1.0 / r]), np.array([1.0 / r]), young, nu)
    >>> estar = young / (2.0 * (1.0 - nu**2))
    >>> a = (3.0 * r / (4.0 * estar)) ** (1.0 / 3.0)
    >>> bool(np.isclose(a1[0], a, rtol=1e-9)), bool(np.isclose(b1[0], a, rtol=1e-9))
    (True, True)

    The 0.43 m wheel on the 0.3 m crown: G ~ 5e-8 m N^-2/3, an approach of ~70 um at 56 kN:

    >>> g, a1, b1 = hertz_constants(np.array([1.0 / 0.43]), np.array([1.0 / 0.3]), young, nu)
    >>> f"{g[0]:.2e}", round(float(g[0]) * 56e3 ** (2.0 / 3.0) * 1e6)
    ('4.93e-08', 72)
    """
    kx = np.asarray(kx, dtype=np.float64)
    ky = np.asarray(ky, dtype=np.float64)
    big_a = 0.5 * np.minimum(kx, ky)
    big_b = 0.5 * np.maximum(kx, ky)
    m = _solve_m(np.log(big_b / big_a), iters)
    k, d = _kd(m)
    estar = young / (2.0 * (1.0 - nu * nu))
    major = (3.0 * d / (2.0 * math.pi * estar * big_a)) ** (1.0 / 3.0)
    minor = major * np.sqrt(1.0 - m)
    g = 3.0 * k / (2.0 * math.pi * major * estar)
    roll_major = kx <= ky
    return g, np.where(roll_major, major, minor), np.where(roll_major, minor, major)


def ky_floor(kx: np.ndarray) -> np.ndarray:
    """Smallest lateral curvature kept [1/m]: the one giving ``b/a = 10`` (``a/b = 0.1``).

    Conformal contacts (throat against gauge corner, worn-like tread on the crown) can give a
    tiny or (smeared at a profile joint) negative relative lateral curvature; it is raised to
    this floor so that the patch stays inside Kalker's table (lateral axis <= 10 rolling axes).

    References
    ----------
    [R4] Kalker 1990 (table range 0.1 <= a/b <= 10).
    [R16] Johnson 1985 (Hertz ellipse).

    Examples
    --------
    At the floor the Hertz ellipse has exactly ``a/b = 0.1``:

    >>> kx = np.array([2.0])
    >>> g, a1, b1 = hertz_constants(kx, ky_floor(kx), 2.1e11, 0.28)
    >>> round(float(a1[0] / b1[0]), 6)
    0.1
    """
    m = 1.0 - 0.1**2
    k, d = _kd(np.array(m))
    return np.asarray(kx) / float((k - d) / ((1.0 - m) * d))


# ---------------------------------------------------------------------------------------------
# Contact table in (e, alpha)
# ---------------------------------------------------------------------------------------------

_COLS2 = {"zeta": T_ZETA, "sin": T_SIN, "cos": T_COS, "tan": T_TAN, "r": T_R, "xi": T_XI,
          "G": T_G, "K11": T_K11, "K22": T_K22, "K23": T_K23, "K33": T_K33}


@dataclass(frozen=True)
class ContactTable2D:
    """Rigid contact geometry and contact constants on a uniform ``(alpha, e)`` grid.

    Attributes
    ----------
    e0, de : float
        First offset and step [m].
    a0, da : float
        First roll and step [rad] (``alpha = 0`` is a grid point).
    data : np.ndarray
        ``(n_alpha, n_e, 11)``, read-only: columns zeta [m], sin, cos, tan gamma [1], r [m],
        xi [m], G [m N^-2/3], K11, K22 [N^1/3], K23 [m], K33 [m^2 N^-1/3].
    stats : tuple
        ``(n_ky_floor, n_kalker_clamped, build_s)``: rows whose lateral curvature was raised to
        :func:`ky_floor`, rows whose axis ratio left Kalker's table, build time [s].

    Examples
    --------
    >>> from models.wheel_rail import WheelRailParams
    >>> t = contact_table_2d(WheelRailParams(table_step=1e-3, roll_range=0.02, roll_step=0.01))
    >>> t.data.shape, [round(float(a), 6) for a in t.alpha]
    ((5, 191, 13), [-0.02, -0.01, 0.0, 0.01, 0.02])
    >>> t.slice(2).data.shape, t.column("G", 2).shape
    ((191, 6), (191,))
    """

    e0: float
    de: float
    a0: float
    da: float
    data: np.ndarray
    stats: tuple = (0, 0, 0.0)

    @property
    def e(self) -> np.ndarray:
        """Offsets [m]."""
        return self.e0 + self.de * np.arange(self.data.shape[1])

    @property
    def alpha(self) -> np.ndarray:
        """Rolls [rad] (the middle one exactly 0)."""
        n = self.data.shape[0]
        return self.da * (np.arange(n) - n // 2)

    def column(self, name: str, ia: int) -> np.ndarray:
        """Column ``name`` (zeta, gamma, sin, cos, tan, r, xi, G, K11, K22, K23, K33) at roll
        index ``ia``."""
        if name == "gamma":
            return np.arctan2(self.data[ia, :, T_SIN], self.data[ia, :, T_COS])
        return self.data[ia, :, _COLS2[name]]

    def slice(self, ia: int) -> ContactTable:
        """The 1-D table (first 6 columns) at roll index ``ia``."""
        return ContactTable(e0=self.e0, de=self.de,
                            data=np.ascontiguousarray(self.data[ia, :, :N_TCOLS]))


def _alpha_grid(p: WheelRailParams) -> np.ndarray:
    nh = int(round(p.roll_range / p.roll_step))
    if nh == 0:
        return np.zeros(1)
    return (p.roll_range / nh) * np.arange(-nh, nh + 1)


def _min_gap(xi_grid: np.ndarray, zu: np.ndarray, e: np.ndarray, eta: np.ndarray,
             zr: np.ndarray, stride: int = 8):
    """Gap minimisation with parabolic refinement (as :func:`contact_table`), coarse to fine.

    ``zu``: rotated wheel sampled on ``xi_grid``. A pass on every ``stride``-th rail point
    finds the best coarse point and the best one more than 3 coarse cells away from it (a
    second basin: two-point contact); the full 0.02 mm grid is then searched within
    ``±2 stride`` points of both and the better minimum refined by the parabola. The coarse
    gaps err by at most ``kappa h^2/8`` (< 1 um for the 10 mm flange tip at h = 0.16 mm), far
    less than any basin that could be missed. Returns the refined minimum gap and the contact
    position on the rail.
    """
    n, ne = eta.size, e.size
    jc_all = np.arange(0, n, stride)
    zmin = np.empty(ne)
    eta_c = np.empty(ne)
    w = 2 * stride
    off = np.arange(-w, w + 1)
    chunk = 400
    for k0 in range(0, ne, chunk):
        ek = e[k0 : k0 + chunk]
        rows = np.arange(ek.size)
        gc = np.interp(eta[None, jc_all] - ek[:, None], xi_grid, zu) - zr[None, jc_all]
        j1 = np.argmin(gc, axis=1)
        far = np.abs(np.arange(jc_all.size)[None, :] - j1[:, None]) > 3
        j2 = np.argmin(np.where(far, gc, np.inf), axis=1)
        cand = np.concatenate([jc_all[j1][:, None] + off[None, :],
                               jc_all[j2][:, None] + off[None, :]], axis=1)
        cand = np.clip(cand, 0, n - 1)
        gf = np.interp(eta[cand] - ek[:, None], xi_grid, zu) - zr[cand]
        j = cand[rows, np.argmin(gf, axis=1)]
        jm = np.clip(j - 1, 0, n - 1)
        jp = np.clip(j + 1, 0, n - 1)
        g3 = np.interp(eta[np.stack([jm, j, jp], axis=1)] - ek[:, None], xi_grid, zu)
        gm, g0, gp = (g3[:, 0] - zr[jm], g3[:, 1] - zr[j], g3[:, 2] - zr[jp])
        curv = gp - 2.0 * g0 + gm
        shift = np.where((curv > 1e-15) & (j > 0) & (j < n - 1),
                         0.5 * (gm - gp) / np.where(curv > 1e-15, curv, 1.0), 0.0)
        shift = np.clip(shift, -0.5, 0.5)
        zmin[k0 : k0 + chunk] = g0 - 0.25 * (gm - gp) * shift
        eta_c[k0 : k0 + chunk] = eta[j] + shift * D_ETA
    return zmin, eta_c


@functools.lru_cache(maxsize=8)
def contact_table_2d(p: WheelRailParams) -> ContactTable2D:
    """Contact table of ``p`` in outward offset ``e`` and wheel roll ``alpha`` (cached).

    For each ``alpha`` the wheel profile is rotated about its origin
    (``X = xi cos a - w sin a``, ``Z = xi sin a + w cos a``), resampled on the uniform wheel
    grid, and the gap ``Z(eta - e) - z_rail(eta)`` minimised as in :func:`contact_table`;
    ``zeta`` is normalised at ``(e, alpha) = (0, 0)``. Then per row: ``gamma = atan w' + alpha``,
    ``r = r0 - w``, and (``contact_mechanics="hertz"``) the Hertz/Kalker constants from the
    curvatures ``k_x = cos(atan w')/r``, ``k_y = kappa_rail + kappa_wheel`` (floored by
    :func:`ky_floor`); ``"constant"``: ``hertz_g`` and ``creep_f11, creep_f22`` scaled to
    ``N^(2/3)`` at ``creep_ref_load``, no spin.

    References
    ----------
    [R16] Johnson 1985 (Hertz constants per contact point).
    [R4] Kalker 1990 (creep coefficients per contact point).

    Examples
    --------
    A single-roll table (``roll_range = 0``) on a 1 mm offset grid (the defaults, 33 rolls on
    0.1 mm, take a few seconds). The level row equals the 1-D table, and on the tread the Hertz
    constant is that of the 0.43 m wheel on the 0.3 m crown:

    >>> from models.wheel_rail import WheelRailParams
    >>> p = WheelRailParams(table_step=1e-3, roll_range=0.0)
    >>> t = contact_table_2d(p)
    >>> t.data.shape, t.alpha.tolist()
    ((1, 191, 13), [0.0])
    >>> bool(np.allclose(t.slice(0).data, contact_table(p).data, atol=1e-9))
    True
    >>> i0 = int(np.argmin(np.abs(t.e)))
    >>> f"{t.column('G', 0)[i0]:.2e}"
    '4.93e-08'
    >>> contact_table_2d(p) is t  # cached per parameter set
    True
    """
    t0 = time.perf_counter()
    e = _e_grid(p)
    alpha = _alpha_grid(p)
    eta = _eta_grid(p)
    zr = rail_profile(p, eta)
    xi_grid = np.arange(XI_MIN, XI_MAX, D_XI)
    wh = wheel_profile(p, xi_grid)
    slope_grid = np.gradient(wh, xi_grid)
    w2_grid = np.gradient(slope_grid, xi_grid)
    na, ne = alpha.size, e.size
    zmin = np.empty((na, ne))
    xi_c = np.empty((na, ne))
    eta_c = np.empty((na, ne))
    for ia, a in enumerate(alpha):
        ca, sa = math.cos(a), math.sin(a)
        xg = xi_grid * ca - wh * sa
        zg = xi_grid * sa + wh * ca
        if np.any(np.diff(xg) <= 0.0):
            raise ValueError(f"rolled wheel profile not single-valued at alpha={a:.3f} rad "
                             "(steepest faces 80 deg: keep roll_range below ~0.17 rad)")
        zu = np.interp(xi_grid, xg, zg)
        zmin[ia], eta_c[ia] = _min_gap(xi_grid, zu, e, eta, zr)
        xi_c[ia] = np.interp(eta_c[ia] - e, xg, xi_grid)  # material point on the wheel
    ia0 = na // 2
    ie0 = int(np.argmin(np.abs(e)))
    data = np.empty((na, ne, N_TCOLS2))
    slope = np.interp(xi_c, xi_grid, slope_grid)
    ta = np.tan(alpha)[:, None]
    gam = np.arctan(slope) + alpha[:, None]
    data[..., T_ZETA] = -(zmin - zmin[ia0, ie0])
    data[..., T_SIN] = np.sin(gam)
    data[..., T_COS] = np.cos(gam)
    data[..., T_TAN] = (slope + ta) / (1.0 - slope * ta)
    r = p.wheel_radius - np.interp(xi_c, xi_grid, wh)
    data[..., T_R] = r
    data[..., T_XI] = xi_c
    n_floor = n_clamp = 0
    if p.contact_mechanics == "constant":
        nref = p.creep_ref_load ** (2.0 / 3.0)
        data[..., T_G] = p.hertz_g
        data[..., T_K11] = p.creep_f11 / nref
        data[..., T_K22] = p.creep_f22 / nref
        data[..., T_K23] = 0.0
        data[..., T_K33] = 0.0
        data[..., T_A1] = 0.0  # no contact ellipse: the creep law must be she
        data[..., T_B1] = 0.0
    else:
        kx = np.cos(np.arctan(slope)) / r
        kap_w = np.interp(xi_c, xi_grid, w2_grid) / (1.0 + slope**2) ** 1.5
        kap_r = rail_geometry(p, eta_c.ravel())[2].reshape(eta_c.shape)
        ky = kap_r + kap_w
        floor = ky_floor(kx)
        low = ky < floor
        n_floor = int(np.count_nonzero(low))
        ky = np.where(low, floor, ky)
        g, a1, b1 = hertz_constants(kx.ravel(), ky.ravel(), p.young_modulus, p.poisson_ratio)
        g, a1, b1 = (v.reshape(kx.shape) for v in (g, a1, b1))
        ratio = a1 / b1
        n_clamp = int(np.count_nonzero((ratio < 0.1 * (1 - 1e-9)) | (ratio > 10.0 * (1 + 1e-9))))
        c11, c22, c23, c33 = kalker_coefficients(ratio, p.poisson_ratio)
        gs = p.young_modulus / (2.0 * (1.0 + p.poisson_ratio))
        ab = a1 * b1
        data[..., T_G] = g
        data[..., T_K11] = gs * ab * c11
        data[..., T_K22] = gs * ab * c22
        data[..., T_K23] = gs * ab**1.5 * c23
        data[..., T_K33] = gs * ab**2 * c33
        data[..., T_A1] = a1
        data[..., T_B1] = b1
    data = np.ascontiguousarray(data)
    data.setflags(write=False)
    build_s = time.perf_counter() - t0
    return ContactTable2D(e0=float(e[0]), de=float(p.table_step), a0=float(alpha[0]),
                          da=float(p.roll_range / (na // 2)) if na > 1 else float(p.roll_step),
                          data=data, stats=(n_floor, n_clamp, build_s))

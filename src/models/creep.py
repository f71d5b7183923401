"""Tangential wheel–rail contact: creep forces from creepages, several laws (issue 16 item 1).

One Hertzian contact ellipse, semi-axes ``a`` (rolling direction x) and ``b`` (lateral y),
normal force ``N``, friction coefficient ``mu``, creepages ``xi_x``, ``xi_y`` [1] and spin
``phi`` [1/m]. Forces and moment are those **on the wheel** in Kalker's convention [R4]: for
small creepage every law tends to the linear theory

    F_x = -f11 xi_x,   F_y = -f22 xi_y - f23 phi,   M_z = f23 xi_y - f33 phi,

``f11 = G c^2 C11``, ``f22 = G c^2 C22``, ``f23 = G c^3 C23``, ``f33 = G c^4 C33``, ``c = sqrt(ab)``,
``C_ij`` Kalker's coefficients at ``(a/b, nu)`` (:func:`models.contact_geometry.kalker_coefficients`,
re-implemented here as the inline kernel :func:`kalker_f`). The rigid slip of the wheel against
the rail in the contact is ``(xi_x - phi y, xi_y + phi x)`` and rolling carries material from
the leading edge ``x = +a`` to ``x = -a`` (CONTACT's convention, body 1 = wheel, forces on body 1;
its ``CKSI, CETA, CPHI`` are ``xi_x, xi_y, phi``; docs/creep.md).

Laws (:data:`LAWS`; kernels take the integer codes ``LAW_*``):

* ``"she"`` — the linear law above, all three scaled by the Shen–Hedrick–Elkins factor [R5]
  of ``|(F_x, F_y)|`` against ``mu N``; numerically :func:`models.contact.creep_forces`.
* ``"fastsim"`` — Kalker's simplified theory (FASTSIM, Kalker 1982), three flexibilities
  ``L1 = 8a/(3 C11 G)``, ``L2 = 8a/(3 C22 G)``, ``L3 = pi a sqrt(a/b)/(4 C23 G)``, elliptic
  traction bound ``mu 3N/(2 pi ab) sqrt(1 - x^2/a^2 - y^2/b^2)``; ``"fastsim_parabolic"`` the
  same with Kalker's parabolic bound ``mu 2N/(pi ab) (1 - x^2/a^2 - y^2/b^2)``. The reference.
* ``"polach"`` — Polach's method [R18] with its spin term.
* ``"default"`` — FASTSIM (elliptic) precomputed on a table of normalised creepages and
  ``b/a`` and interpolated (the idea of Kalker's USETAB); :func:`default_table`, read cubically
  in the two angles (:func:`table_forces`) or, with ``contact.creep_table=linear`` (code
  ``"default_linear"``), multilinearly with exact slopes (:func:`table_forces_linear`,
  :func:`table_forces_linear_jac`; issue 31).

Accuracy and cost of each law: docs/creep.md.
"""

from __future__ import annotations

import math

import numpy as np

from models._jit import inline_kernel, kernel
from models.contact_geometry import (
    KALKER_C11,
    KALKER_C22,
    KALKER_C23,
    KALKER_C33,
    KALKER_NU,
    KALKER_S,
)

__all__ = [
    "LAWS",
    "creep_kernel",
    "creep_kernel_f",
    "default_table",
    "fastsim_forces",
    "kalker_f",
    "linear_table",
    "polach_forces",
    "she_forces",
    "atan2_right",
    "table_forces",
    "table_forces_linear",
    "table_forces_linear_jac",
    "LAW_JAC_COLUMNS",
    "tangential_forces",
]

LAW_SHE, LAW_FASTSIM, LAW_POLACH, LAW_DEFAULT, LAW_FASTSIM_PARABOLIC, LAW_DEFAULT_LINEAR = range(6)
# name -> kernel code ("default_linear": the default law's table read multilinearly,
# contact.creep_table=linear)
LAWS: dict[str, int] = {"default": LAW_DEFAULT, "default_linear": LAW_DEFAULT_LINEAR,
                        "fastsim": LAW_FASTSIM, "fastsim_parabolic": LAW_FASTSIM_PARABOLIC,
                        "polach": LAW_POLACH, "she": LAW_SHE}

# FASTSIM grid of the "fastsim" laws: strips across y, cells along x per strip (both cosine
# spaced). With the exact slip-direction step (see _fastsim_unit) the error falls as 1/n^2:
# 64 x 64 is within 0.05 % of the converged value on CONTACT's example, and against 192 x 192
# within 0.25 % of mu N in 95 % of 300 random cases, 0.7 % in the worst (spin pole inside the
# patch, near full sliding); docs/creep.md.
FASTSIM_NX = 64
FASTSIM_NY = 64


# ---------------------------------------------------------------------------------------------
# Kalker's coefficients
# ---------------------------------------------------------------------------------------------

_KNU0, _KNU1, _KNU2 = (float(v) for v in KALKER_NU)
_KS = np.ascontiguousarray(KALKER_S, dtype=np.float64)
_KC = np.ascontiguousarray(np.stack([KALKER_C11, KALKER_C22, KALKER_C23, KALKER_C33]),
                           dtype=np.float64)  # (coefficient, nu, s)


@inline_kernel
def kalker_f(a, b, shear_modulus, poisson):
    """Kalker's linear creep coefficients ``(f11, f22, f23, f33)`` [N, N, N m, N m^2] of an ellipse.

    ``f11 = G ab C11``, ``f22 = G ab C22``, ``f23 = G (ab)^(3/2) C23``, ``f33 = G (ab)^2 C33`` with
    ``C_ij`` interpolated exactly as :func:`models.contact_geometry.kalker_coefficients` does
    (quadratic in ``nu``, linear in ``a/b`` / ``2 - b/a``, held outside 0.1 <= a/b <= 10).

    References
    ----------
    [R4] Kalker 1990 (the table).

    Examples
    --------
    CONTACT's example ellipse (a = 8 mm, b = 4 mm, G = 82 GPa, nu = 0.28):

    >>> f11, f22, f23, f33 = kalker_f(8e-3, 4e-3, 8.2e10, 0.28)
    >>> round(f11 / (8.2e10 * 32e-6), 3), round(f23 / (8.2e10 * 32e-6 ** 1.5), 3)  # C11, C23
    (5.206, 2.657)
    """
    g = a / b
    s = g if g <= 1.0 else 2.0 - 1.0 / g
    s = min(max(s, _KS[0]), _KS[-1])
    nu = poisson
    w0 = (nu - _KNU1) * (nu - _KNU2) / ((_KNU0 - _KNU1) * (_KNU0 - _KNU2))
    w1 = (nu - _KNU0) * (nu - _KNU2) / ((_KNU1 - _KNU0) * (_KNU1 - _KNU2))
    w2 = (nu - _KNU0) * (nu - _KNU1) / ((_KNU2 - _KNU0) * (_KNU2 - _KNU1))
    n = _KS.shape[0]
    i = min(int((s - _KS[0]) / (_KS[1] - _KS[0])), n - 2)
    while i > 0 and s < _KS[i]:
        i -= 1
    while i < n - 2 and s > _KS[i + 1]:
        i += 1
    f = (s - _KS[i]) / (_KS[i + 1] - _KS[i])
    ab = a * b
    c0 = w0 * _KC[0, 0, i] + w1 * _KC[0, 1, i] + w2 * _KC[0, 2, i]
    d0 = w0 * _KC[0, 0, i + 1] + w1 * _KC[0, 1, i + 1] + w2 * _KC[0, 2, i + 1]
    c1 = w0 * _KC[1, 0, i] + w1 * _KC[1, 1, i] + w2 * _KC[1, 2, i]
    d1 = w0 * _KC[1, 0, i + 1] + w1 * _KC[1, 1, i + 1] + w2 * _KC[1, 2, i + 1]
    c2 = w0 * _KC[2, 0, i] + w1 * _KC[2, 1, i] + w2 * _KC[2, 2, i]
    d2 = w0 * _KC[2, 0, i + 1] + w1 * _KC[2, 1, i + 1] + w2 * _KC[2, 2, i + 1]
    c3 = w0 * _KC[3, 0, i] + w1 * _KC[3, 1, i] + w2 * _KC[3, 2, i]
    d3 = w0 * _KC[3, 0, i + 1] + w1 * _KC[3, 1, i + 1] + w2 * _KC[3, 2, i + 1]
    gab = shear_modulus * ab
    return (gab * (c0 + f * (d0 - c0)), gab * (c1 + f * (d1 - c1)),
            gab * math.sqrt(ab) * (c2 + f * (d2 - c2)), gab * ab * (c3 + f * (d3 - c3)))


# ---------------------------------------------------------------------------------------------
# "she": linear Kalker + Shen-Hedrick-Elkins
# ---------------------------------------------------------------------------------------------


@inline_kernel
def she_forces(normal_force, f11, f22, f23, f33, xi_x, xi_y, phi, mu):
    """Kalker's linear law with spin scaled by the Shen–Hedrick–Elkins factor: ``(F_x, F_y, M_z)``.

    ``k = 1 - eps/3 + eps^2/27`` for ``eps = |(F_x, F_y)_lin| / (mu N) < 3``, else ``1/eps``
    (so ``|F| = mu N (eps - eps^2/3 + eps^3/27)`` up to ``mu N``), applied to all three;
    the same law as :func:`models.contact.creep_forces`. Zero when ``N <= 0``.

    References
    ----------
    [R4] Kalker 1990 (linear law). [R5] Shen, Hedrick & Elkins 1983 (saturation).

    Examples
    --------
    >>> fx, fy, mz = she_forces(56e3, 1e7, 9e6, 2e4, 60.0, 1e-4, 0.0, 0.0, 0.3)
    >>> round(fx / -1e3, 2), round(fx / (-1e7 * 1e-4), 3)
    (0.98, 0.98)
    """
    if normal_force <= 0.0 or mu <= 0.0:
        return 0.0, 0.0, 0.0
    fx = -f11 * xi_x
    fy = -f22 * xi_y - f23 * phi
    mz = f23 * xi_y - f33 * phi
    tlin = math.sqrt(fx * fx + fy * fy)
    if tlin <= 0.0:
        return 0.0, 0.0, mz
    eps = tlin / (mu * normal_force)
    if eps < 3.0:
        k = 1.0 - eps * (1.0 / 3.0) + eps * eps * (1.0 / 27.0)
    else:
        k = mu * normal_force / tlin
    return k * fx, k * fy, k * mz


# ---------------------------------------------------------------------------------------------
# "polach"
# ---------------------------------------------------------------------------------------------


@inline_kernel
def polach_forces(normal_force, a, b, f11, f22, f23, f33, xi_x, xi_y, phi, mu):
    """Polach's method with spin [R18]: ``(F_x, F_y, M_z)`` on the wheel (Kalker's signs).

    With ``s_yC = xi_y + phi a`` if ``|xi_y + phi a| > |xi_y|`` else ``xi_y``,
    ``s_C = |(xi_x, s_yC)|``, ``s = |(xi_x, xi_y)|``, ``f_jj = sqrt((f11 xi_x)^2 + (f22 xi_y)^2)/s``
    (Polach's ``G ab c_jj``):

    * ``eps = (pi/4) f_jj s_C / (mu N)``, ``F = (2 mu N/pi)(eps/(1 + eps^2) + atan eps)``
      (the 1999 law, ``k_A = k_S = 1``), ``F_x = -F xi_x/s_C``, ``F_y = -F xi_y/s_C - F_yS``;
    * ``K_S = 1 + 6.3 (1 - exp(-a/b))``, ``eps_M = (8/3) f23 s_C / (a mu N K_S)``
      (= ``(8/3) G b sqrt(ab) C23 s_C / (mu N K_S)``), ``delta = (eps_M^2 - 1)/(eps_M^2 + 1)``,
      ``K_M = |eps_M| (delta^3/3 - delta^2/2 + 1/6) - sqrt((1 - delta^2)^3)/3`` (<= 0),
      ``F_yS = -(9/16) a mu N K_M K_S phi / s_C``.

    For small creepage this is ``F_y = -f22 xi_y - f23 phi`` exactly (and ``F_x = -f11 xi_x``);
    for combined ``xi_x, xi_y`` Polach's ``c_jj`` blends ``C11`` and ``C22``. The method has no
    spin moment: ``M_z`` is the ``"she"`` law's. Not verified against the paper (not read here):
    the formulas are as recalled and as written in two public transcriptions, which however
    disagree with each other and with this on two points (docs/creep.md): they use ``|s_yC|``
    instead of ``s_C`` in ``eps_M`` (the same when ``xi_x = 0``; with ``s_C`` the small-creep
    limit is Kalker's), and one has the ``s_yC`` rule inverted (which zeroes pure spin).

    References
    ----------
    [R18] Polach 2000 (1999 IAVSD), A fast wheel-rail forces calculation computer code.

    Examples
    --------
    Pure spin on CONTACT's example ellipse: the small-spin force is Kalker's ``-f23 phi``,
    a large spin gives less than ``mu N``:

    >>> f11, f22, f23, f33 = kalker_f(8e-3, 4e-3, 8.2e10, 0.28)
    >>> fx, fy, mz = polach_forces(82e3, 8e-3, 4e-3, f11, f22, f23, f33, 0.0, 0.0, 1e-3, 0.3)
    >>> round(fy / (-f23 * 1e-3), 3)
    1.0
    >>> fx, fy, mz = polach_forces(82e3, 8e-3, 4e-3, f11, f22, f23, f33, 0.0, 0.0, 5.0, 0.3)
    >>> round(fy / (0.3 * 82e3), 2)  # phi* = f23 phi/(mu N) = 8
    -0.06
    """
    if normal_force <= 0.0 or mu <= 0.0:
        return 0.0, 0.0, 0.0
    mun = mu * normal_force
    syc = xi_y + phi * a
    if abs(syc) <= abs(xi_y):
        syc = xi_y
    sc = math.sqrt(xi_x * xi_x + syc * syc)
    if sc <= 0.0:
        return 0.0, 0.0, 0.0
    s = math.sqrt(xi_x * xi_x + xi_y * xi_y)
    fx = 0.0
    fy = 0.0
    if s > 0.0:
        fjj = math.sqrt((f11 * xi_x) ** 2 + (f22 * xi_y) ** 2) / s
        eps = 0.25 * math.pi * fjj * sc / mun
        f = 2.0 * mun / math.pi * (eps / (1.0 + eps * eps) + math.atan(eps))
        fx = -f * xi_x / sc
        fy = -f * xi_y / sc
    ks = 1.0 + 6.3 * (1.0 - math.exp(-a / b))
    epsm = 8.0 / 3.0 * f23 * sc / (a * mun * ks)
    e2 = epsm * epsm
    dl = (e2 - 1.0) / (e2 + 1.0)
    km = abs(epsm) * (dl * dl * dl / 3.0 - dl * dl / 2.0 + 1.0 / 6.0) \
        - math.sqrt(max(0.0, 1.0 - dl * dl) ** 3) / 3.0
    fy -= -9.0 / 16.0 * a * mun * km * ks * phi / sc
    _, _, mz = she_forces(normal_force, f11, f22, f23, f33, xi_x, xi_y, phi, mu)
    return fx, fy, mz


# ---------------------------------------------------------------------------------------------
# "fastsim": Kalker's simplified theory
# ---------------------------------------------------------------------------------------------


@inline_kernel
def _fastsim_unit(ux, uy, us, ws, nx, ny, parabolic, exact):
    """Simplified theory on the unit disc: ``(∫∫P_x, ∫∫P_y, ∫∫X P_y, ∫∫Y P_x)`` over ``X^2+Y^2<1``.

    Traction ``P`` in units of the peak bound, rigid-slip rate ``(ux - ws Y, uy + us X)``; each
    strip (``ny`` strips, cosine spaced in Y, midpoint rule in the strip angle) is marched from
    its leading edge ``X = +A`` to ``-A`` over ``nx`` cosine-spaced cells: ``P_h = P - dX rate``
    (adhesion, exact for the linear rate), and where ``|P_h|`` exceeds the bound ``g``
    (``sqrt(1 - X^2 - Y^2)``, parabolic ``1 - X^2 - Y^2``) the traction slides at ``|P| = g``.
    ``exact = False``: Kalker's step, ``P = g P_h/|P_h|``. ``exact = True`` (default): a cell
    that starts sliding keeps ``|P| = g`` and its direction ``e`` obeys the continuum law
    ``de/d(-X) = -(rate - (rate.e)e)/g``, integrated exactly for the cell's midpoint rate and mean
    ``g`` (``tan(alpha/2)`` decays as ``exp(-|rate| dX/g)``, ``alpha`` the angle to ``-rate``).
    Both converge to the same solution; Kalker's step as 1/n, the exact one as 1/n^2.
    Integrals by the trapezoidal rule along each strip.
    """
    # all strips advance together, cell k of every strip at X = A_j cos(pi k/nx): the strips
    # are independent, so their dependency chains overlap in the CPU
    dth = math.pi / ny
    yy = np.empty(ny)
    aa = np.empty(ny)
    rx = np.empty(ny)
    px = np.zeros(ny)
    py = np.zeros(ny)
    g0 = np.zeros(ny)
    slip = np.zeros(ny, dtype=np.bool_)
    ix = np.zeros(ny)
    iy = np.zeros(ny)
    ixy = np.zeros(ny)
    for j in range(ny):
        th = dth * (j + 0.5)
        yy[j] = -math.cos(th)
        aa[j] = math.sin(th)  # half-length of strip j
        rx[j] = ux - ws * yy[j]
    ch = math.cos(math.pi / nx)
    sh = math.sin(math.pi / nx)
    c0 = 1.0
    s0 = 0.0
    for _k in range(nx):
        c1 = c0 * ch - s0 * sh
        s1 = s0 * ch + c0 * sh
        sg = s1 if s1 > 0.0 else 0.0
        for j in range(ny):
            a_j = aa[j]
            xa = a_j * c0
            xb = a_j * c1
            dx = xa - xb
            rxj = rx[j]
            ry = uy + us * 0.5 * (xa + xb)
            pxa = px[j]
            pya = py[j]
            hx = pxa - dx * rxj
            hy = pya - dx * ry
            g = a_j * sg
            if parabolic:
                g = g * g
            h2 = hx * hx + hy * hy
            if h2 <= g * g:
                pxb = hx
                pyb = hy
                slip[j] = False
            else:
                wa2 = rxj * rxj + ry * ry
                gm = 0.5 * (g0[j] + g)
                if exact and slip[j] and wa2 > 0.0 and gm > 0.0:
                    # P = g0 e, target direction d = R/|R|, R = -rate; tan(alpha/2) of the
                    # angle from d to e is (R x P)/(|R| g0 + R.P); it decays by exp(-|R| dx/gm)
                    wa = math.sqrt(wa2)
                    arg = wa * dx / gm
                    t1 = 0.0
                    if arg < 40.0:
                        t1 = (pxa * ry - pya * rxj) / max(wa * g0[j] - (rxj * pxa + ry * pya),
                                                          1e-300) * math.exp(-arg)
                    # P = g/(|R| (1 + t1^2)) ((1 - t1^2) R + 2 t1 R_perp), R_perp = (-Ry, Rx)
                    q = g / (wa * (1.0 + t1 * t1))
                    u1 = 1.0 - t1 * t1
                    u2 = 2.0 * t1
                    pxb = q * (-u1 * rxj + u2 * ry)
                    pyb = q * (-u1 * ry - u2 * rxj)
                else:
                    sc = g / math.sqrt(h2)
                    pxb = hx * sc
                    pyb = hy * sc
                slip[j] = True
            g0[j] = g
            ix[j] += 0.5 * (pxa + pxb) * dx
            iy[j] += 0.5 * (pya + pyb) * dx
            ixy[j] += 0.5 * (xa * pya + xb * pyb) * dx
            px[j] = pxb
            py[j] = pyb
        c0 = c1
        s0 = s1
    sx = 0.0
    sy = 0.0
    sxy = 0.0
    syx = 0.0
    for j in range(ny):
        wgt = aa[j] * dth  # dY = sin(th) dth
        sx += ix[j] * wgt
        sy += iy[j] * wgt
        sxy += ixy[j] * wgt
        syx += yy[j] * ix[j] * wgt
    return sx, sy, sxy, syx


@inline_kernel
def fastsim_forces(normal_force, a, b, xi_x, xi_y, phi, mu, l1, l2, l3, nx, ny, parabolic, exact):
    """Kalker's simplified theory (FASTSIM) on an ``nx x ny`` grid: ``(F_x, F_y, M_z)``.

    Flexibilities ``l1, l2, l3`` [m^3/N] for longitudinal, lateral and spin creepage (Kalker:
    ``8a/(3 C11 G)``, ``8a/(3 C22 G)``, ``pi a sqrt(a/b)/(4 C23 G)``; ``l3 = inf`` drops the
    spin). Bound ``mu p_z``, ``p_z`` Hertz's ellipsoid ``3N/(2 pi ab) sqrt(1 - x^2/a^2 - y^2/b^2)``
    or (``parabolic``) ``2N/(pi ab) (1 - x^2/a^2 - y^2/b^2)``. ``exact``: the slip-direction step
    of :func:`_fastsim_unit` (faster convergence) instead of Kalker's projection.

    References
    ----------
    [R33] Kalker 1982, A fast algorithm for the simplified theory of rolling contact, Vehicle
    System Dynamics 11, 1-13.

    Examples
    --------
    CONTACT's example (examples/fastsim.inp, mm and N) with CONTACT's printed flexibilities:

    >>> fx, fy, mz = fastsim_forces(82e3, 8.0, 4.0, 0.0, -6.25e-4, 6.25e-4, 0.3,
    ...                             4.937e-5, 5.152e-5, 4.090e-5, 64, 64, False, True)
    >>> round(fy / 1e3, 2), round(mz / 1e3, 1)  # N, N mm
    (-14.61, -44.6)
    """
    if normal_force <= 0.0 or mu <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    p0 = (2.0 / math.pi if parabolic else 1.5 / math.pi) * normal_force / (a * b)
    gm = mu * p0
    ux = a * xi_x / (gm * l1)
    uy = a * xi_y / (gm * l2)
    us = a * a * phi / (gm * l3)
    ws = a * b * phi / (gm * l3)
    sx, sy, sxy, syx = _fastsim_unit(ux, uy, us, ws, nx, ny, parabolic, exact)
    k = gm * a * b
    return k * sx, k * sy, k * (a * sxy - b * syx)


# ---------------------------------------------------------------------------------------------
# "default": FASTSIM table
# ---------------------------------------------------------------------------------------------

# Normalised FASTSIM (elliptic): with f11.. Kalker's coefficients the unit-disc rates are
#   ux = (pi/4) f11 xi_x/(mu N), uy = (pi/4) f22 xi_y/(mu N), us = (8/3) f23 phi/(mu N),
#   ws = (b/a) us,
# and F = mu N (3/(2 pi)) ∫∫P, M_z = mu N (3/(2 pi)) (a ∫∫X P_y - b ∫∫Y P_x).
# Table axes (uniform): z = rho/(1 + rho), rho = b/a, in [0, 10/11]; magnitude t = r/(1 + r),
# r = |(ux, uy, kappa(rho) us)|, in [0, 1]; polar angle th from the spin axis in [0, pi/2];
# azimuth be = atan2(uy, ux) in [-pi/2, pi/2]. kappa(rho) = sqrt(0.295^2 + (0.4 rho)^2) puts
# the knee of the force curve near r = 1 for translation and spin alike. Symmetries
# (reflection y -> -y; reversal of all creepages) reduce any input to ux >= 0, us >= 0 and give
# the ghost rows th = -dth, pi/2 + dth and columns be = -pi/2 - dbe, pi/2 + dbe exactly.
# Interpolation: linear in z and t, Catmull-Rom cubic in th and be.
# Stored per node, divided by t (so that t * table is exactly linear at small creepage; the node
# t = 0 holds the slope): F_x/(mu N), F_y/(mu N), (3/2pi)∫∫X P_y, (3/2pi)∫∫Y P_x / rho.
TAB_NZ = 12
TAB_NT = 25
TAB_NTH = 14
TAB_NB = 19
TAB_ZMAX = 10.0 / 11.0
TAB_KAPPA0 = 0.295
TAB_KAPPA1 = 0.4
# grid of each table entry (cells along x, strips); finer near full sliding (t >= TAB_T_FINE),
# where the slip direction turns fast about the spin pole
TAB_FASTSIM_NX = 32
TAB_FASTSIM_NY = 16
TAB_FASTSIM_NX_FINE = 64
TAB_FASTSIM_NY_FINE = 40
TAB_T_FINE = 0.79
_RHO_ZERO = 1e-6  # rho used for the node rho = 0 (the m2/rho column stays finite)
_T_ZERO = 1e-5  # t used for the node t = 0 (the slope: nonlinear terms ~ t^2)


@inline_kernel
def _tab_kappa(rho):
    return math.sqrt(TAB_KAPPA0 * TAB_KAPPA0 + (TAB_KAPPA1 * rho) ** 2)


@kernel
def _build_table(out, nx, ny, nx_fine, ny_fine, t_fine):
    """Fill ``out[z, t, 1 + th, 1 + be, :]`` by FASTSIM, then the ghost rows and columns."""
    nz, nt = out.shape[0], out.shape[1]
    nth, nb = out.shape[2] - 2, out.shape[3] - 2
    norm = 3.0 / (2.0 * math.pi)
    for iz in range(nz):
        z = TAB_ZMAX * iz / (nz - 1)
        rho = max(z / (1.0 - z), _RHO_ZERO)
        kap = _tab_kappa(rho)
        for it in range(nt):
            t = it / (nt - 1)
            if it == 0:  # the small-creep slope
                t = _T_ZERO
            r = t / (1.0 - t) if it < nt - 1 else 1e9
            mx, my = (nx_fine, ny_fine) if t >= t_fine else (nx, ny)
            for ith in range(nth):
                th = 0.5 * math.pi * ith / (nth - 1)
                for ib in range(nb):
                    if ith == 0 and ib > 0:
                        for q in range(4):
                            out[iz, it, 1, 1 + ib, q] = out[iz, it, 1, 1, q]
                        continue
                    be = math.pi * (ib / (nb - 1) - 0.5)
                    st = math.sin(th)
                    us = r * math.cos(th) / kap
                    sx, sy, sxy, syx = _fastsim_unit(r * st * math.cos(be), r * st * math.sin(be),
                                                     us, rho * us, mx, my, False, True)
                    out[iz, it, 1 + ith, 1 + ib, 0] = norm * sx / t
                    out[iz, it, 1 + ith, 1 + ib, 1] = norm * sy / t
                    out[iz, it, 1 + ith, 1 + ib, 2] = norm * sxy / t
                    out[iz, it, 1 + ith, 1 + ib, 3] = norm * syx / (rho * t)
            # ghosts. be = +-(pi/2 + d) is ux < 0 at be' = +-(pi/2 - d): F_x changes sign
            for ith in range(nth):
                for q in range(4):
                    sg = -1.0 if q == 0 else 1.0
                    out[iz, it, 1 + ith, 0, q] = sg * out[iz, it, 1 + ith, 2, q]
                    out[iz, it, 1 + ith, nb + 1, q] = sg * out[iz, it, 1 + ith, nb - 1, q]
            # th = -d is (-ux, -uy) at th = d: (ux, -uy) mirrored in be, F_x changes sign;
            # th = pi/2 + d is us < 0 at th = pi/2 - d, be -> -be: F_y, M_z change sign
            for ib in range(nb + 2):
                for q in range(4):
                    out[iz, it, 0, ib, q] = (-1.0 if q == 0 else 1.0) * out[iz, it, 2, nb + 1 - ib, q]
                    out[iz, it, nth + 1, ib, q] = (1.0 if q == 0 else -1.0) * out[iz, it, nth - 1,
                                                                                   nb + 1 - ib, q]


_TABLE: list[np.ndarray] = []


def default_table() -> np.ndarray:
    """The ``"default"`` law's FASTSIM table, built on first use (1.5–2.5 s) and kept per process.

    Shape ``(TAB_NZ, TAB_NT, TAB_NTH + 2, TAB_NB + 2, 4)`` (one ghost row/column each side of
    the angles), C-contiguous, read-only; axes and columns in the comment above
    :data:`TAB_NZ`. Pass it to :func:`creep_kernel` / :func:`table_forces`.

    Examples
    --------
    >>> tab = default_table()
    >>> tab.shape == (TAB_NZ, TAB_NT, TAB_NTH + 2, TAB_NB + 2, 4)
    True

    Pure longitudinal creepage (no spin, azimuth 0): the stored ``F_x/(mu N t)`` is the linear
    slope ``-4/pi = -1.273`` at ``t = 0`` (to the entry grid's 0.15 %) and ``-1`` (full
    sliding) at ``t = 1``:

    >>> col = tab[0, :, TAB_NTH, TAB_NB // 2 + 1, 0]
    >>> round(float(col[0]), 2), round(float(col[-1]), 3)
    (-1.27, -1.0)
    """
    if not _TABLE:
        out = np.zeros((TAB_NZ, TAB_NT, TAB_NTH + 2, TAB_NB + 2, 4))
        _build_table(out, TAB_FASTSIM_NX, TAB_FASTSIM_NY, TAB_FASTSIM_NX_FINE, TAB_FASTSIM_NY_FINE,
                     TAB_T_FINE)
        out.setflags(write=False)
        _TABLE.append(out)
    return _TABLE[0]


_LINEAR_TABLE: list[np.ndarray] = []


def _midpoints(t: np.ndarray, axis: int) -> np.ndarray:
    """Refine a ghost-padded axis of ``t`` 2x by its Catmull-Rom midpoints; drop the ghosts."""
    t = np.moveaxis(t, axis, 0)
    n = t.shape[0] - 2  # interior nodes
    out = np.empty((2 * n - 1, *t.shape[1:]))
    out[0::2] = t[1:n + 1]
    # Catmull-Rom at w = 1/2: (-1, 9, 9, -1)/16 (:func:`_catmull_rom`)
    out[1::2] = (-t[0:n - 1] + 9.0 * t[1:n] + 9.0 * t[2:n + 1] - t[3:n + 2]) / 16.0
    return np.moveaxis(out, 0, axis)


def linear_table() -> np.ndarray:
    """The table of :func:`table_forces_linear`: :func:`default_table` refined 2x in its two
    angles by the cubic reading's own midpoints, without ghosts; built on first use from the
    default table (no FASTSIM call) and kept per process.

    Shape ``(TAB_NZ, TAB_NT, 2 TAB_NTH - 1, 2 TAB_NB - 1, 4)`` (9.6 MB; the default table is
    3.2 MB), C-contiguous, read-only. Its nodes are exactly what :func:`table_forces` reads
    there, so the multilinear reading departs from the cubic one only inside the finer cells.

    Examples
    --------
    >>> lt = linear_table()
    >>> lt.shape == (TAB_NZ, TAB_NT, 2 * TAB_NTH - 1, 2 * TAB_NB - 1, 4)
    True
    >>> bool(np.array_equal(lt[:, :, ::2, ::2], default_table()[:, :, 1:-1, 1:-1]))
    True
    """
    if not _LINEAR_TABLE:
        out = np.ascontiguousarray(_midpoints(_midpoints(default_table(), 2), 3))
        out.setflags(write=False)
        _LINEAR_TABLE.append(out)
    return _LINEAR_TABLE[0]


@inline_kernel
def _catmull_rom(w):
    w2 = w * w
    w3 = w2 * w
    return (0.5 * (-w3 + 2.0 * w2 - w), 0.5 * (3.0 * w3 - 5.0 * w2 + 2.0),
            0.5 * (-3.0 * w3 + 4.0 * w2 + w), 0.5 * (w3 - w2))


@inline_kernel
def table_forces(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table):
    """The ``"default"`` law: FASTSIM (elliptic bound, Kalker's flexibilities) from ``table``.

    ``table`` from :func:`default_table`: linear in ``b/a`` and the creepage magnitude,
    cubic in its two direction angles; ``b/a`` is held at 10 beyond the table (``a/b < 0.1``,
    where Kalker's coefficients are held too). ``(F_x, F_y, M_z)`` on the wheel.

    References
    ----------
    [R33] Kalker 1982 (FASTSIM); the tabulated use is Kalker's USETAB (docs/creep.md).

    Examples
    --------
    >>> f11, f22, f23, f33 = kalker_f(8e-3, 4e-3, 8.2e10, 0.28)
    >>> fx, fy, mz = table_forces(82e3, 8e-3, 4e-3, f11, f22, f23, 0.0, -6.25e-4, 0.625, 0.3,
    ...                           default_table())
    >>> round(fy / 1e3, 1), round(mz, 0)
    (-14.6, -45.0)
    """
    if normal_force <= 0.0 or mu <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0.0, 0.0, 0.0
    mun = mu * normal_force
    ux = 0.25 * math.pi * f11 * xi_x / mun
    uy = 0.25 * math.pi * f22 * xi_y / mun
    us = 8.0 / 3.0 * f23 * phi / mun
    sgy = 1.0
    if us < 0.0:  # reflection y -> -y: (uy, us) -> -(uy, us); F_y, M_z change sign
        us = -us
        uy = -uy
        sgy = -1.0
    sgx = 1.0
    if ux < 0.0:  # with the reversal of all creepages: ux -> -ux; F_x changes sign
        ux = -ux
        sgx = -1.0
    rho = b / a
    rho_t = min(rho, TAB_ZMAX / (1.0 - TAB_ZMAX))
    vs = _tab_kappa(rho_t) * us
    rt = math.sqrt(ux * ux + uy * uy)
    r = math.sqrt(rt * rt + vs * vs)
    if r <= 0.0:
        return 0.0, 0.0, 0.0
    nz, nt = table.shape[0], table.shape[1]
    nth, nb = table.shape[2] - 2, table.shape[3] - 2
    if nz < 2 or nt < 2 or nth < 2 or nb < 2:  # not default_table() (e.g. NO_CREEP_TABLE): loud
        return math.nan, math.nan, math.nan
    uz = rho_t / (1.0 + rho_t) / TAB_ZMAX * (nz - 1)
    ut = r / (1.0 + r) * (nt - 1)
    uth = math.atan2(rt, vs) / (0.5 * math.pi) * (nth - 1)
    ub = (math.atan2(uy, ux) / math.pi + 0.5) * (nb - 1)
    i0 = min(int(uz), nz - 2)
    i1 = min(int(ut), nt - 2)
    i2 = min(int(uth), nth - 2)
    i3 = min(max(int(ub), 0), nb - 2)
    w0 = uz - i0
    w1 = ut - i1
    wth = _catmull_rom(uth - i2)
    wbe = _catmull_rom(min(max(ub - i3, 0.0), 1.0))
    o0 = 0.0
    o1 = 0.0
    o2 = 0.0
    o3 = 0.0
    for c0 in range(2):
        v0 = w0 if c0 else 1.0 - w0
        for c1 in range(2):
            v1 = v0 * (w1 if c1 else 1.0 - w1)
            for c2 in range(4):
                v2 = v1 * wth[c2]
                for c3 in range(4):
                    v = v2 * wbe[c3]
                    k0, k1, k2, k3 = i0 + c0, i1 + c1, i2 + c2, i3 + c3
                    o0 += v * table[k0, k1, k2, k3, 0]
                    o1 += v * table[k0, k1, k2, k3, 1]
                    o2 += v * table[k0, k1, k2, k3, 2]
                    o3 += v * table[k0, k1, k2, k3, 3]
    tt = r / (1.0 + r)
    mz = mun * tt * (a * o2 - b * rho * o3)
    return sgx * mun * tt * o0, sgy * mun * tt * o1, sgy * mz


# ---------------------------------------------------------------------------------------------
# The table read multilinearly, with its derivatives (issue 31 item 4)
# ---------------------------------------------------------------------------------------------
# Abramowitz & Stegun 4.4.49: atan(a) = a (1 + sum_k c_k a^(2k)) + eps, |eps| <= 2e-8 on [0, 1]
_ATAN_C = (-0.3333314528, 0.1999355085, -0.1420889944, 0.1065626393, -0.0752896400,
           0.0429096138, -0.0161657367, 0.0028662257)
_ATAN_C1, _ATAN_C2, _ATAN_C3, _ATAN_C4, _ATAN_C5, _ATAN_C6, _ATAN_C7, _ATAN_C8 = _ATAN_C


@inline_kernel
def atan2_right(y, x):
    """``atan2(y, x)`` for ``x >= 0`` [rad] by a polynomial, within 2e-8 rad of libm.

    The half plane the table's two angles live in (``x = u_x >= 0`` or ``x = v_s >= 0`` after
    the law's reflections). Octant reduction to ``a = min/max in [0, 1]``, then Abramowitz &
    Stegun 4.4.49 (a degree-17 odd polynomial, ``|error| <= 2e-8``); about a third of a libm
    ``atan2`` call (docs/creep.md, "Multilinear table").

    References
    ----------
    [R40] Abramowitz & Stegun 1964, eq. 4.4.49.

    Examples
    --------
    >>> bool(abs(atan2_right(1.0, 3.0) - math.atan2(1.0, 3.0)) < 2e-8)
    True
    >>> atan2_right(-2.0, 0.0) == -0.5 * math.pi, atan2_right(0.0, 0.0)
    (True, 0.0)
    """
    ay = abs(y)
    if ay <= x:
        if x <= 0.0:
            return 0.0
        a = ay / x
        swap = False
    else:
        a = x / ay
        swap = True
    s = a * a
    p = a * (1.0 + s * (_ATAN_C1 + s * (_ATAN_C2 + s * (_ATAN_C3 + s * (_ATAN_C4 + s * (
        _ATAN_C5 + s * (_ATAN_C6 + s * (_ATAN_C7 + s * _ATAN_C8))))))))
    if swap:
        p = 0.5 * math.pi - p
    return -p if y < 0.0 else p


@inline_kernel
def _linear_inputs(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table):
    """Normalised creepages, reflections and the table cell of :func:`table_forces_linear`.

    Returns ``(ok, mun, sgx, sgy, ux, uy, vs, rt, r, rho, kap, i0, i1, i2, i3, w0, w1, w2, w3,
    clamp3)``; ``ok`` is 0 for a contact without force, -1 for a table of the wrong shape.
    """
    nz, nt, nth, nb = table.shape[0], table.shape[1], table.shape[2], table.shape[3]
    if normal_force <= 0.0 or mu <= 0.0 or a <= 0.0 or b <= 0.0:
        return 0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, True
    if nz < 2 or nt < 2 or nth < 2 or nb < 2:
        return -1, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, True
    mun = mu * normal_force
    ux = 0.25 * math.pi * f11 * xi_x / mun
    uy = 0.25 * math.pi * f22 * xi_y / mun
    us = 8.0 / 3.0 * f23 * phi / mun
    sgy = 1.0
    if us < 0.0:
        us = -us
        uy = -uy
        sgy = -1.0
    sgx = 1.0
    if ux < 0.0:
        ux = -ux
        sgx = -1.0
    rho = b / a
    rho_t = min(rho, TAB_ZMAX / (1.0 - TAB_ZMAX))
    kap = _tab_kappa(rho_t)
    vs = kap * us
    rt = math.sqrt(ux * ux + uy * uy)
    r = math.sqrt(rt * rt + vs * vs)
    uz = rho_t / (1.0 + rho_t) / TAB_ZMAX * (nz - 1)
    ut = r / (1.0 + r) * (nt - 1)
    uth = atan2_right(rt, vs) * (2.0 / math.pi) * (nth - 1)
    ub = (atan2_right(uy, ux) / math.pi + 0.5) * (nb - 1)
    i0 = min(int(uz), nz - 2)
    i1 = min(int(ut), nt - 2)
    i2 = min(int(uth), nth - 2)
    i3 = min(max(int(ub), 0), nb - 2)
    w3 = ub - i3
    clamp3 = not (0.0 <= w3 <= 1.0)
    w3 = min(max(w3, 0.0), 1.0)
    return (1, mun, sgx, sgy, ux, uy, vs, rt, r, rho, kap, i0, i1, i2, i3, uz - i0, ut - i1,
            uth - i2, w3, clamp3)


@inline_kernel
def table_forces_linear(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table):
    """The ``"default"`` law's table read multilinearly: ``(F_x, F_y, M_z)`` on the wheel.

    The normalisation of :func:`table_forces`, read from :func:`linear_table` (the default
    table refined 2x in the two angles by its own cubic midpoints) linearly in all four axes
    (16 nodes, not 64), with the angles from :func:`atan2_right`. Against the cubic reading on
    law inputs captured from the kernel: 0.1 % of ``mu N`` at p95 (the test
    ``test_multilinear_table_against_cubic_on_kernel_inputs``; docs/creep.md). Its slopes are
    :func:`table_forces_linear_jac`'s.

    References
    ----------
    [R33] Kalker 1982 (FASTSIM); docs/creep.md.

    Examples
    --------
    CONTACT's example (exact ``F_y = -14.94 kN``, ``M_z = -48.2 N m``; the cubic reading
    gives -14.57 kN and -44.50 N m):

    >>> f11, f22, f23, f33 = kalker_f(8e-3, 4e-3, 8.2e10, 0.28)
    >>> fx, fy, mz = table_forces_linear(82e3, 8e-3, 4e-3, f11, f22, f23, 0.0, -6.25e-4, 0.625,
    ...                                  0.3, linear_table())
    >>> round(fy / 1e3, 2), round(mz, 2)
    (-14.57, -44.45)
    """
    (ok, mun, sgx, sgy, ux, uy, vs, rt, r, rho, kap, i0, i1, i2, i3, w0, w1, w2, w3,
     clamp3) = _linear_inputs(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table)
    if ok <= 0 or r <= 0.0:
        return (math.nan, math.nan, math.nan) if ok < 0 else (0.0, 0.0, 0.0)
    o0 = 0.0
    o1 = 0.0
    o2 = 0.0
    o3 = 0.0
    for c0 in range(2):
        v0 = w0 if c0 else 1.0 - w0
        for c1 in range(2):
            v1 = v0 * (w1 if c1 else 1.0 - w1)
            for c2 in range(2):
                v2 = v1 * (w2 if c2 else 1.0 - w2)
                for c3 in range(2):
                    v = v2 * (w3 if c3 else 1.0 - w3)
                    k0, k1, k2, k3 = i0 + c0, i1 + c1, i2 + c2, i3 + c3
                    o0 += v * table[k0, k1, k2, k3, 0]
                    o1 += v * table[k0, k1, k2, k3, 1]
                    o2 += v * table[k0, k1, k2, k3, 2]
                    o3 += v * table[k0, k1, k2, k3, 3]
    tt = mun * r / (1.0 + r)
    return sgx * tt * o0, sgy * tt * o1, sgy * tt * (a * o2 - b * rho * o3)


LAW_JAC_COLUMNS = 10  # (xi_x, xi_y, phi, N, a, b, f11, f22, f23, mu): table_forces_linear_jac


@inline_kernel
def _law_input_slopes(jac, f, rho_slopes, inputs):
    """Columns 3-9 of :func:`table_forces_linear_jac` from its creepage columns.

    ``f`` the forces ``(F_x, F_y, M_z)``; ``rho_slopes`` ``(dG_0/drho, dG_1/drho, G_2, G_3,
    dG_2/drho, dG_3/drho)`` scaled as the jac's rows (the first two by ``sgx mu N`` and
    ``sgy mu N``), then ``sgy mu N``; ``inputs`` ``(N, a, b, rho, f11, f22, f23, xi_x, xi_y,
    phi, mu)``.
    """
    gr0, gr1, g2, g3, gr2, gr3, smun = rho_slopes
    normal_force, a, b, rho, f11, f22, f23, xi_x, xi_y, phi, mu = inputs
    mun = mu * normal_force
    for i in range(3):
        cdf = xi_x * jac[i, 0] + xi_y * jac[i, 1] + phi * jac[i, 2]
        dm = (f[i] - cdf) / mun  # dF/d(mu N)
        jac[i, 3] = mu * dm
        jac[i, 9] = normal_force * dm
        jac[i, 6] = xi_x * jac[i, 0] / f11 if f11 != 0.0 else 0.0
        jac[i, 7] = xi_y * jac[i, 1] / f22 if f22 != 0.0 else 0.0
        jac[i, 8] = phi * jac[i, 2] / f23 if f23 != 0.0 else 0.0
    # F_x, F_y: through rho = b/a only; M_z = smun (a G_2 - b^2/a G_3) also explicitly
    jac[0, 4] = -rho / a * gr0
    jac[0, 5] = gr0 / a
    jac[1, 4] = -rho / a * gr1
    jac[1, 5] = gr1 / a
    dmz_rho = smun * (a * gr2 - b * rho * gr3)
    jac[2, 4] = smun * (g2 + rho * rho * g3) - rho / a * dmz_rho
    jac[2, 5] = -2.0 * smun * rho * g3 + dmz_rho / a


@inline_kernel
def table_forces_linear_jac(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table, jac):
    """:func:`table_forces_linear` and its exact slopes: ``jac[i, j] = dF_i / dc_j`` with
    ``F = (F_x, F_y, M_z)`` [N, N, N m] and ``c = (xi_x, xi_y, phi)`` [1, 1, 1/m].

    The slopes of the multilinear reading inside its table cell (piecewise constant in the
    cell's coordinates, carried through the normalisation and the two angles analytically), so
    a Newton iteration on the law sees the function it evaluates. At the spin pole (no
    translation creepage) the polar reading is only Lipschitz (a cone): the slope in ``xi_x``
    is the one along the azimuth 0, the slope in ``xi_y`` is left 0; on the reflection plane
    ``xi_x = 0`` the reading is even in ``xi_x`` with a kink, and its slopes are one-sided
    (0 exactly at ``xi_x = 0``). ``jac`` (3, 3) is filled;
    the forces are returned. Zero force (lifted wheel, ``mu = 0``, no creepage): zero slopes
    except at zero creepage, where the linear theory's ``-f11``, ``-f22``, ``-f23`` and ``f23``
    stand (the table's first node holds them).

    ``jac`` of shape (3, :data:`LAW_JAC_COLUMNS`) also receives the slopes in the law's other
    inputs, columns ``(N, a, b, f11, f22, f23, mu)`` after the three creepages, so that an
    implicit contact can chain them through the normal force and the contact size (f11, f22,
    a, b and f23 all follow the penetration). Two of them are new table slopes: the semi-axis
    ratio ``rho = b/a`` moves the table's first axis and the spin's weight ``kappa(rho)``; the
    rest follow from the law's form ``F = mu N G(f11 xi_x/(mu N), f22 xi_y/(mu N),
    f23 phi/(mu N), b/a)``:

        dF/d(mu N) = (F - sum_j c_j dF/dc_j)/(mu N),   dF/df11 = xi_x dF/dxi_x / f11, ...

    Examples
    --------
    At small creepage the slopes are Kalker's linear coefficients, to the table's 0.15 %:

    >>> f11, f22, f23, f33 = kalker_f(6e-3, 5e-3, 8.2e10, 0.28)
    >>> jac = np.zeros((3, 3))
    >>> _ = table_forces_linear_jac(56e3, 6e-3, 5e-3, f11, f22, f23, 1e-7, 0.0, 0.0, 0.3,
    ...                             linear_table(), jac)
    >>> round(float(jac[0, 0] / -f11), 2)
    1.0
    """
    for i in range(3):
        for j in range(jac.shape[1]):
            jac[i, j] = 0.0
    (ok, mun, sgx, sgy, ux, uy, vs, rt, r, rho, kap, i0, i1, i2, i3, w0, w1, w2, w3,
     clamp3) = _linear_inputs(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table)
    if ok < 0:
        return math.nan, math.nan, math.nan
    if ok == 0 or r <= 0.0:
        if ok > 0:  # zero creepage: the linear theory (the table's t = 0 node)
            jac[0, 0] = -f11
            jac[1, 1] = -f22
            jac[1, 2] = -f23
            jac[2, 1] = f23
        return 0.0, 0.0, 0.0
    nt, nth, nb = table.shape[1], table.shape[2], table.shape[3]
    inv1r = 1.0 / (1.0 + r)
    tt = r * inv1r
    dtt = inv1r * inv1r  # d tt / d r
    dut = (nt - 1) * dtt  # d u_t / d r
    kth = (2.0 / math.pi) * (nth - 1)  # d u_th / d th
    kbe = (nb - 1) / math.pi  # d u_be / d be
    inv_r = 1.0 / r
    inv_r2 = inv_r * inv_r
    # d th / d(ux, uy, vs) with th = atan2(rt, vs), d be / d(ux, uy) with be = atan2(uy, ux)
    if rt > 0.0:
        dth_x = vs * inv_r2 * ux / rt
        dth_y = vs * inv_r2 * uy / rt
        # at u_x = 0 the reflection u_x -> -u_x makes the reading even in xi_x, with a kink
        # (linear toward the edge node be = +-pi/2): the mean of the one-sided slopes, 0
        dbe_x = -uy / (rt * rt) if ux > 0.0 else 0.0
        dbe_y = ux / (rt * rt)
    else:  # the spin pole: the reading is a cone there; the slope along be = 0 (its cell)
        dth_x = inv_r
        dth_y = dbe_x = dbe_y = 0.0
    dth_s = -rt * inv_r2
    # the 3 normalised-coordinate slopes of G_q = tt * o_q
    cx = 0.25 * math.pi * f11 / mun * sgx  # d ux' / d xi_x
    cy = 0.25 * math.pi * f22 / mun * sgy  # d uy' / d xi_y
    cs = 8.0 / 3.0 * f23 / mun * sgy * kap  # d vs / d phi
    # d G_q / d rho through the table's first axis (u_z) and the spin weight (v_s = kappa u_s);
    # rho above the table's range is held at its edge: no slope
    full = jac.shape[1] >= LAW_JAC_COLUMNS  # (3, 3): the creepage slopes only, at their cost
    rho_max = TAB_ZMAX / (1.0 - TAB_ZMAX)
    kz = 0.0
    dvs_rho = 0.0
    if full and rho < rho_max:
        kz = (table.shape[0] - 1) / (TAB_ZMAX * (1.0 + rho) * (1.0 + rho))
        dvs_rho = TAB_KAPPA1 * TAB_KAPPA1 * rho / (kap * kap) * vs  # (dkappa/drho) u_s
    f0 = f1 = f2 = 0.0
    g2 = g3 = gr2 = gr3 = 0.0  # G_2, G_3 and their rho slopes (M_z's a and b columns)
    gr0 = gr1 = 0.0
    for q in range(4):
        # value and slopes in the cell coordinates (z, t, th, be) [per index] of column q
        o = oz = ot = oh = ob = 0.0
        for c0 in range(2):
            v0 = w0 if c0 else 1.0 - w0
            d0 = 1.0 if c0 else -1.0
            for c1 in range(2):
                v1 = w1 if c1 else 1.0 - w1
                d1 = 1.0 if c1 else -1.0
                for c2 in range(2):
                    v2 = w2 if c2 else 1.0 - w2
                    d2 = 1.0 if c2 else -1.0
                    for c3 in range(2):
                        v3 = w3 if c3 else 1.0 - w3
                        d3 = 0.0 if clamp3 else (1.0 if c3 else -1.0)
                        tab = table[i0 + c0, i1 + c1, i2 + c2, i3 + c3, q]
                        tv = v0 * tab
                        o += tv * v1 * v2 * v3
                        if full:
                            oz += tab * d0 * v1 * v2 * v3
                        ot += tv * d1 * v2 * v3
                        oh += tv * v1 * d2 * v3
                        ob += tv * v1 * v2 * d3
        gx = dtt * ux * inv_r * o + tt * (ot * dut * ux * inv_r + oh * kth * dth_x + ob * kbe * dbe_x)
        gy = dtt * uy * inv_r * o + tt * (ot * dut * uy * inv_r + oh * kth * dth_y + ob * kbe * dbe_y)
        gs = dtt * vs * inv_r * o + tt * (ot * dut * vs * inv_r + oh * kth * dth_s)
        gr = tt * oz * kz + gs * dvs_rho if full else 0.0
        # rows: F_x = sgx mun G_0; F_y = sgy mun G_1; M_z = sgy mun (a G_2 - b rho G_3)
        if q == 0:
            jac[0, 0] = sgx * mun * gx * cx
            jac[0, 1] = sgx * mun * gy * cy
            jac[0, 2] = sgx * mun * gs * cs
            f0 = sgx * mun * tt * o
            gr0 = sgx * mun * gr
        elif q == 1:
            jac[1, 0] = sgy * mun * gx * cx
            jac[1, 1] = sgy * mun * gy * cy
            jac[1, 2] = sgy * mun * gs * cs
            f1 = sgy * mun * tt * o
            gr1 = sgy * mun * gr
        else:
            arm = a if q == 2 else -b * rho
            jac[2, 0] += sgy * mun * arm * gx * cx
            jac[2, 1] += sgy * mun * arm * gy * cy
            jac[2, 2] += sgy * mun * arm * gs * cs
            f2 += sgy * mun * tt * arm * o
            if q == 2:
                g2, gr2 = tt * o, gr
            else:
                g3, gr3 = tt * o, gr
    if full:
        _law_input_slopes(jac, (f0, f1, f2), (gr0, gr1, g2, g3, gr2, gr3, sgy * mun),
                          (normal_force, a, b, rho, f11, f22, f23, xi_x, xi_y, phi, mu))
    return f0, f1, f2



# ---------------------------------------------------------------------------------------------
# Dispatch
# ---------------------------------------------------------------------------------------------


@inline_kernel
def creep_kernel_f(law, normal_force, a, b, f11, f22, f23, f33, xi_x, xi_y, phi, mu, table, out):
    """Creep forces of one contact point from Kalker's ``f11..f33`` into ``out[0:3]``.

    ``law``: a ``LAW_*`` code (:data:`LAWS`); ``table``: :func:`default_table` (read only by
    ``LAW_DEFAULT``; any 5-D float array otherwise). ``out = (F_x, F_y, M_z)`` on the wheel [N, N, N m].
    The FASTSIM laws use Kalker's flexibilities from ``f11, f22, f23`` (``l1 = 8a^2 b/(3 f11)``,
    ``l2 = 8a^2 b/(3 f22)``, ``l3 = pi a^3 b/(4 f23)``; no spin when ``f23 <= 0``) on
    ``FASTSIM_NX x FASTSIM_NY``. An unknown code gives NaN.

    Examples
    --------
    >>> out = np.zeros(3)
    >>> f = kalker_f(8e-3, 4e-3, 8.2e10, 0.28)
    >>> creep_kernel_f(LAW_SHE, 82e3, 8e-3, 4e-3, *f, 1e-6, 0.0, 0.0, 0.3, np.zeros((1, 1, 1, 1, 4)), out)
    >>> round(float(out[0] / (-f[0] * 1e-6)), 4)  # SHE: 1 - eps/3 at eps = 5.6e-4
    0.9998
    """
    if law == LAW_SHE:
        fx, fy, mz = she_forces(normal_force, f11, f22, f23, f33, xi_x, xi_y, phi, mu)
    elif law == LAW_POLACH:
        fx, fy, mz = polach_forces(normal_force, a, b, f11, f22, f23, f33, xi_x, xi_y, phi, mu)
    elif law == LAW_DEFAULT:
        fx, fy, mz = table_forces(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu, table)
    elif law == LAW_DEFAULT_LINEAR:
        fx, fy, mz = table_forces_linear(normal_force, a, b, f11, f22, f23, xi_x, xi_y, phi, mu,
                                         table)
    elif law == LAW_FASTSIM or law == LAW_FASTSIM_PARABOLIC:
        l1 = 8.0 * a * a * b / (3.0 * f11)
        l2 = 8.0 * a * a * b / (3.0 * f22)
        l3 = math.pi * a * a * a * b / (4.0 * f23) if f23 > 0.0 else math.inf
        fx, fy, mz = fastsim_forces(normal_force, a, b, xi_x, xi_y, phi, mu, l1, l2, l3,
                                    FASTSIM_NX, FASTSIM_NY, law == LAW_FASTSIM_PARABOLIC, True)
    else:
        fx = fy = mz = math.nan
    out[0] = fx
    out[1] = fy
    out[2] = mz


@kernel
def creep_kernel(law, normal_force, a, b, xi_x, xi_y, phi, mu, shear_modulus, poisson, table, out):
    """Creep forces of one contact point into ``out[0:3]``, Kalker's coefficients from ``(a/b, nu)``.

    :func:`kalker_f` then :func:`creep_kernel_f` (same arguments otherwise).

    Examples
    --------
    >>> out = np.zeros(3)
    >>> creep_kernel(LAW_SHE, 82e3, 8e-3, 4e-3, 0.0, 0.0, 100.0, 0.3, 8.2e10, 0.28,
    ...              np.zeros((1, 1, 1, 1, 4)), out)
    >>> round(float(np.hypot(out[0], out[1])) / (0.3 * 82e3), 6)
    1.0
    """
    f11, f22, f23, f33 = kalker_f(a, b, shear_modulus, poisson)
    creep_kernel_f(law, normal_force, a, b, f11, f22, f23, f33, xi_x, xi_y, phi, mu, table, out)


_NO_TABLE = np.zeros((1, 1, 1, 1, 4))  # the table argument of the other laws (unread)


def tangential_forces(law: str, normal_force: float, a: float, b: float, xi_x: float,
                      xi_y: float, phi: float, mu: float, shear_modulus: float = 8.2e10,
                      poisson: float = 0.28) -> tuple[float, float, float]:
    """Creep forces ``(F_x [N], F_y [N], M_z [N m])`` on the wheel of one Hertzian contact.

    Parameters
    ----------
    law : {"default", "default_linear", "fastsim", "fastsim_parabolic", "polach", "she"}
        Tangential law (module docstring; accuracy in docs/creep.md); ``"default_linear"`` is
        the default law's table read multilinearly (:func:`table_forces_linear`).
    normal_force : float
        ``N`` [N]; ``N <= 0`` (lifted wheel) gives zeros.
    a, b : float
        Semi-axes of the contact ellipse [m], ``a`` in the rolling direction, both > 0.
    xi_x, xi_y : float
        Longitudinal and lateral creepage [1].
    phi : float
        Spin creepage [1/m].
    mu : float
        Coefficient of friction [1].
    shear_modulus, poisson : float
        ``G`` [Pa] and ``nu`` [1] of the (common) material.

    Returns
    -------
    tuple of float
        Kalker's sign convention: ``F_x ~ -f11 xi_x``, ``F_y ~ -f22 xi_y - f23 phi``,
        ``M_z ~ f23 xi_y - f33 phi`` for small creepage.

    Raises
    ------
    ValueError
        An unknown ``law`` (the message lists the valid ones), or ``a``, ``b`` not positive.

    References
    ----------
    [R4] Kalker 1990 (linear theory, coefficients). [R5] Shen, Hedrick & Elkins 1983.
    [R18] Polach 2000. [R33] Kalker 1982 (FASTSIM). [R34] CONTACT (the published example).

    Examples
    --------
    CONTACT's example (a = 8 mm, b = 4 mm, N = 82 kN, mu = 0.3, xi_y = -6.25e-4,
    phi = 0.625 1/m), whose exact half-space solution is F_y = -14.94 kN, M_z = -48.2 N m:

    >>> for law in ("she", "fastsim", "default", "default_linear"):
    ...     fx, fy, mz = tangential_forces(law, 82e3, 8e-3, 4e-3, 0.0, -6.25e-4, 0.625, 0.3)
    ...     print(law, round(fy / 1e3, 1), round(mz, 0))
    she -13.1 -53.0
    fastsim -14.7 -45.0
    default -14.6 -45.0
    default_linear -14.6 -44.0
    >>> tangential_forces("kalker", 82e3, 8e-3, 4e-3, 0.0, 0.0, 0.0, 0.3)
    Traceback (most recent call last):
    ...
    ValueError: unknown creep law 'kalker'; valid: default, default_linear, fastsim,
    fastsim_parabolic, polach, she
    """
    code = LAWS.get(law)
    if code is None:
        raise ValueError(f"unknown creep law {law!r}; valid: {', '.join(sorted(LAWS))}")
    if not (a > 0.0 and b > 0.0):
        raise ValueError(f"semi-axes must be positive, got a={a!r}, b={b!r}")
    table = (default_table() if code == LAW_DEFAULT
             else linear_table() if code == LAW_DEFAULT_LINEAR else _NO_TABLE)
    out = np.zeros(3)
    creep_kernel(code, float(normal_force), float(a), float(b), float(xi_x), float(xi_y),
                 float(phi), float(mu), float(shear_modulus), float(poisson), table, out)
    return float(out[0]), float(out[1]), float(out[2])

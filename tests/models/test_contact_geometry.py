"""Contact tables in (e, alpha): legacy equality, brute force, tangency, Hertz, Kalker, edge."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from models.contact_geometry import (
    GAUGE_DEPTH,
    KALKER_C11,
    KALKER_C22,
    KALKER_C23,
    KALKER_C33,
    KALKER_NU,
    KALKER_S,
    N_TCOLS2,
    T_G,
    T_K11,
    T_K22,
    T_K23,
    T_K33,
    contact_table,
    contact_table_2d,
    hertz_constants,
    kalker_coefficients,
    rail_geometry,
    rail_profile,
    rail_support,
    wheel_profile,
)
from models.wheel_rail import WheelRailParams

P = WheelRailParams()
LEGACY = WheelRailParams(rail_section="arc", rail_inclination=0.0, wheel_outer_edge=1.0,
                         contact_mechanics="constant", creep_law="she")
ARC = WheelRailParams(rail_section="arc")  # arc rail, inclined, finite wheel, Hertz
LOAD = 56.4e3  # static wheel load of a 46 t car [N]
E_STAR = P.young_modulus / (2.0 * (1.0 - P.poisson_ratio**2))


def _i0(tab):
    return tab.data.shape[0] // 2


def test_table_layout_and_build_time():
    contact_table_2d.cache_clear()
    t0 = time.perf_counter()
    tab = contact_table_2d(P)
    dt = time.perf_counter() - t0
    n_floor, n_clamp, _ = tab.stats
    print(f"\ncontact_table_2d build {dt:.2f} s, shape {tab.data.shape}, ky floor rows {n_floor}, "
          f"Kalker-clamped rows {n_clamp}")
    na, ne, nc = tab.data.shape
    assert nc == N_TCOLS2 and na % 2 == 1 and ne == 1901
    assert tab.data.flags.c_contiguous and not tab.data.flags.writeable
    assert tab.alpha[na // 2] == 0.0
    assert tab.alpha[0] == pytest.approx(-P.roll_range) and tab.alpha[-1] == pytest.approx(P.roll_range)
    assert abs(tab.da - P.roll_step) < 0.1 * P.roll_step
    assert tab.column("zeta", na // 2)[np.argmin(np.abs(tab.e))] == 0.0
    assert np.all(np.isfinite(tab.data))
    assert contact_table_2d(P) is tab  # cached


def test_legacy_parameters_reproduce_the_1d_table():
    tab = contact_table_2d(LEGACY)
    ref = contact_table(LEGACY)
    sl = tab.slice(_i0(tab))
    assert sl.e0 == ref.e0 and sl.de == ref.de
    # same grids, same interpolation nodes (at alpha = 0 the rotation is exact): bit-equal
    assert np.max(np.abs(sl.data - ref.data)) <= 1e-12
    nref = LEGACY.creep_ref_load ** (2.0 / 3.0)
    d = tab.data
    assert np.all(d[..., T_G] == LEGACY.hertz_g)
    assert np.allclose(d[..., T_K11] * nref, LEGACY.creep_f11, rtol=1e-14)
    assert np.allclose(d[..., T_K22] * nref, LEGACY.creep_f22, rtol=1e-14)
    assert np.all(d[..., T_K23] == 0.0) and np.all(d[..., T_K33] == 0.0)


def test_legacy_profiles_are_unchanged():
    """The pre-issue-9 shapes, written out here independently (arc rail, chamfered tread)."""
    eta = np.linspace(-0.04, 0.04, 8001)
    rc, rg, w = 0.3, 0.013, 0.0325
    cx = w - rg
    cz = -rc + math.sqrt((rc - rg) ** 2 - cx**2)
    a = np.abs(eta)
    at = cx * rc / (rc - rg)
    ref = np.where(a <= at, -rc + np.sqrt(np.maximum(rc**2 - a**2, 0)),
                   cz + np.sqrt(np.maximum(rg**2 - (a - cx) ** 2, 0)))
    ref = np.where(a <= w, ref, -1.0)
    assert np.array_equal(rail_profile(LEGACY, eta), ref)
    # the piecewise-arc evaluator (used for inclined heads) gives the same upright head
    inside = np.abs(eta) < w
    assert np.max(np.abs(rail_geometry(LEGACY, eta)[0] - ref)[inside]) < 1e-12
    xi = np.linspace(0.0, 0.12, 1201)
    lam = LEGACY.conicity
    tread = np.where(xi > 0.065, lam * 0.065 + (0.1 + lam) * (xi - 0.065), lam * xi)
    assert np.max(np.abs(wheel_profile(LEGACY, xi) - tread)) < 1e-15


def test_inclined_rail_keeps_top_and_gauge_point():
    for p in (P, ARC):
        eta = np.linspace(*rail_support(p), 400001)
        z, dz, kap = rail_geometry(p, eta)
        assert z.max() == pytest.approx(0.0, abs=1e-12)
        # the crown's upright centre is where the slope is the inclination (conforms with 1/40)
        k = np.argmin(np.abs(dz - p.rail_inclination))
        assert kap[k] == pytest.approx(1.0 / p.rail_crown_radius)
        # gauge side 14 mm below the head top at -rail_half_width (gauge face under the corner)
        lo = eta[0]
        assert lo == pytest.approx(-p.rail_half_width, abs=0.5e-3)
        # leftmost visible point is the vertical tangent; the 14 mm level lies on (or just
        # under) it: the outline between them is within 0.4 mm of -w laterally
        assert z[0] < -0.010
    # jis60 radii in use: crown, side, corner
    eta = np.linspace(*rail_support(P), 200001)
    kap = rail_geometry(P, eta)[2]
    radii = set(np.round(1.0 / kap[kap > 0], 6))
    assert radii == {P.rail_crown_radius, P.rail_side_radius, P.rail_corner_radius}
    # upright jis60: the gauge face at -w starts ~14 mm below the top (60E1-like proportions)
    up = WheelRailParams(rail_inclination=0.0)
    e2 = np.linspace(-up.rail_half_width, up.rail_half_width, 65001)
    assert rail_profile(up, e2)[0] == pytest.approx(-GAUGE_DEPTH, abs=0.5e-3)


# ------------------------------------------------------------------------------ brute force


def _brute(p: WheelRailParams, e: float, a: float):
    """Independent search on the analytically rotated wheel (wheel evaluated directly).

    Parameter: the wheel material point xi; the wheel point sits at (X + e, Z) with
    ``X = xi cos a - w sin a``, ``Z = xi sin a + w cos a``; gap = Z - z_rail(X + e). A 2 um grid
    in xi over the rail's reach, then minimize_scalar on the best bracket.
    """
    lo, hi = rail_support(p)
    xi = np.arange(lo - e - 0.02, hi - e + 0.02, 2e-6)
    ca, sa = math.cos(a), math.sin(a)

    def gap(x):
        x = np.asarray(x, dtype=np.float64)
        wv = wheel_profile(p, x)
        return x * sa + wv * ca - rail_profile(p, x * ca - wv * sa + e)

    g = gap(xi)
    j = int(np.argmin(g))
    res = minimize_scalar(lambda x: float(gap(x)), bounds=(xi[max(j - 1, 0)], xi[min(j + 1, xi.size - 1)]),
                          method="bounded", options={"xatol": 1e-10})
    xs = res.x if res.fun <= g[j] else xi[j]
    far = np.abs(xi - xs) > 3e-3
    h = 1e-7
    sw = float(wheel_profile(p, xs + h) - wheel_profile(p, xs - h)) / (2 * h)
    return dict(gap=min(res.fun, g[j]), xi=xs, gamma=math.atan(sw) + a,
                r=p.wheel_radius - float(wheel_profile(p, xs)), second=g[far].min() - g[j])


@pytest.mark.parametrize("p", [P, ARC], ids=["jis60", "arc"])
def test_table_matches_a_brute_force_search(p):
    tab = contact_table_2d(p)
    rng = np.random.default_rng(9)
    ref0 = _brute(p, 0.0, 0.0)["gap"]
    na, ne, _ = tab.data.shape
    ia = rng.integers(0, na, 20)
    ie = rng.integers(int(0.03 * ne), int(0.97 * ne), 20)
    n_single = 0
    for i, k in zip(ia, ie, strict=True):
        e, a = tab.e[k], tab.alpha[i]
        bf = _brute(p, e, a)
        row = tab.data[i, k]
        assert -(bf["gap"] - ref0) == pytest.approx(row[0], abs=2e-6), (e, a)
        if bf["second"] > 5e-6:
            n_single += 1
            assert row[5] == pytest.approx(bf["xi"], abs=0.1e-3), (e, a)
            assert math.atan2(row[1], row[2]) == pytest.approx(bf["gamma"], abs=math.radians(0.2))
            assert row[4] == pytest.approx(bf["r"], abs=20e-6)
    assert n_single >= 15


@pytest.mark.parametrize("p", [P, ARC], ids=["jis60", "arc"])
def test_rigid_contact_is_tangent(p):
    """Rolled wheel slope angle at the contact = rail slope angle, away from contact jumps."""
    tab = contact_table_2d(p)
    lo, hi = rail_support(p)
    for ia in (0, _i0(tab) // 2, _i0(tab), tab.data.shape[0] - 1):
        a = tab.alpha[ia]
        gam = tab.column("gamma", ia)
        xi = tab.column("xi", ia)
        wv = wheel_profile(p, xi)
        eta = xi * math.cos(a) - wv * math.sin(a) + tab.e
        rail_angle = np.arctan(rail_geometry(p, eta)[1])
        jump = np.abs(np.gradient(gam)) > math.radians(0.5)
        near = np.convolve(jump, np.ones(5), "same") > 0
        ok = ~near & (eta > lo + 1e-4) & (eta < hi - 1e-4)
        assert ok.mean() > 0.7
        assert np.max(np.abs(gam - rail_angle)[ok]) < math.radians(0.1)


# ------------------------------------------------------------------------------ Hertz


def _hertz_integrals(a: float, b: float, n: float):
    """A, B, delta of an elliptic Hertz patch (semi-axes a along x, b along y) by quadrature.

    ``(A, B, delta) = 3N/(4 pi E*) int_0^inf (1/(a^2+w), 1/(b^2+w), 1) dw / sqrt((a^2+w)(b^2+w)w)``
    (Johnson, Contact Mechanics §3.4), substituted ``w = t^2`` to remove the end singularity.
    """
    c = 3.0 * n / (4.0 * math.pi * E_STAR)

    def f(t, k):
        w = t * t
        base = 2.0 / math.sqrt((a * a + w) * (b * b + w))
        return base * (1.0 / (a * a + w), 1.0 / (b * b + w), 1.0)[k]

    return tuple(c * quad(f, 0.0, np.inf, args=(k,), limit=400, epsabs=0, epsrel=1e-11)[0]
                 for k in range(3))


def test_hertz_sphere_formula():
    for r in (0.01, 0.2, 0.43):
        k = np.array([1.0 / r])
        g, a1, b1 = hertz_constants(k, k, P.young_modulus, P.poisson_ratio)
        rr = r  # relative curvatures 1/r both ways: A = B = 1/(2 r), A + B = 1/R, R = r
        delta = (9.0 * LOAD**2 / (16.0 * E_STAR**2 * rr)) ** (1.0 / 3.0)
        assert g[0] * LOAD ** (2.0 / 3.0) == pytest.approx(delta, rel=1e-9)
        assert a1[0] == pytest.approx(b1[0], rel=1e-9)
        assert a1[0] * LOAD ** (1.0 / 3.0) == pytest.approx((3 * LOAD * rr / (4 * E_STAR)) ** (1 / 3),
                                                            rel=1e-9)


@pytest.mark.parametrize("kx,ky", [(2.33, 3.33), (2.33, 1.0), (0.98, 77.0), (2.3, 0.2),
                                   (100.0, 103.0)])
def test_hertz_ellipse_matches_quadrature_and_hamrock_brewe(kx, ky):
    g, a1, b1 = hertz_constants(np.array([kx]), np.array([ky]), P.young_modulus,
                                P.poisson_ratio)
    a, b = a1[0] * LOAD ** (1 / 3), b1[0] * LOAD ** (1 / 3)
    big_a, big_b, delta = _hertz_integrals(a, b, LOAD)
    assert big_a == pytest.approx(0.5 * kx, rel=1e-6)
    assert big_b == pytest.approx(0.5 * ky, rel=1e-6)
    assert g[0] * LOAD ** (2 / 3) == pytest.approx(delta, rel=1e-6)
    # Hamrock & Brewe (1983) curve fit of the ellipticity, k = 1.0339 (R_y/R_x)^0.636: a few
    # per cent (5 % at R_y/R_x = 80, the flange on the gauge corner)
    ratio = max(a, b) / min(a, b)
    q = max(kx, ky) / min(kx, ky)
    assert ratio == pytest.approx(1.0339 * q**0.636, rel=0.06)
    assert (a > b) == (kx < ky)  # the long axis lies along the flatter direction


def test_tread_constants_at_the_static_load():
    tab = contact_table_2d(P)
    i = int(np.argmin(np.abs(tab.e)))
    row = tab.data[_i0(tab), i]
    n23 = LOAD ** (2 / 3)
    f11, f22 = row[T_K11] * n23, row[T_K22] * n23
    f23, f33 = row[T_K23] * LOAD, row[T_K33] * LOAD ** (4 / 3)
    print(f"\ntread at 56.4 kN: G {row[T_G]:.4g} m/N^(2/3), f11 {f11:.4g} N, f22 {f22:.4g} N, "
          f"f23 {f23:.4g} N m, f33 {f33:.4g} N m^2")
    assert row[T_G] == pytest.approx(5.18e-8, rel=0.1)  # R13 formula; Hertz check 4.93e-8
    assert f11 == pytest.approx(1.0e7, rel=0.4) and f22 == pytest.approx(0.9e7, rel=0.4)
    assert f23 > 0.0 and f33 > 0.0


# ------------------------------------------------------------------------------ Kalker


def test_kalker_interpolation_reproduces_the_table_nodes():
    g = np.where(KALKER_S <= 1.0, KALKER_S, 1.0 / (2.0 - KALKER_S))  # a/b at the nodes
    for inu, nu in enumerate(KALKER_NU):
        c = kalker_coefficients(g, float(nu))
        for got, tab in zip(c, (KALKER_C11, KALKER_C22, KALKER_C23, KALKER_C33), strict=True):
            assert np.allclose(got, tab[inu], rtol=1e-12, atol=1e-12)
    # nu = 0: the longitudinal and lateral coefficients coincide (a table property)
    assert np.array_equal(KALKER_C11[0], KALKER_C22[0])
    # clamped outside 0.1 <= a/b <= 10
    c_lo = kalker_coefficients(np.array([0.01, 0.1]), 0.25)
    c_hi = kalker_coefficients(np.array([10.0, 100.0]), 0.25)
    for c in c_lo + c_hi:
        assert c[0] == c[1]
    # between the nodes: monotone where the table is (C11 rises with a/b)
    c11 = kalker_coefficients(np.linspace(0.1, 10.0, 500), 0.28)[0]
    assert np.all(np.diff(c11) >= 0.0)


# ------------------------------------------------------------------------------ finite width


def test_finite_wheel_drops_inside_the_rail():
    """Far inward the wheel's outer edge passes the rail's gauge corner and the wheel falls."""
    p = WheelRailParams(table_range=0.12)
    q = WheelRailParams(table_range=0.12, wheel_outer_edge=1.0)
    drops = {}
    for name, par in (("edge", p), ("no edge", q)):
        tab = contact_table_2d(par)
        zeta = tab.column("zeta", _i0(tab))
        for e in (-0.09, -0.11):
            k = int(np.argmin(np.abs(tab.e - e)))
            drops[name, e] = par.conicity * tab.e[k] - zeta[k]  # below the cone line [m]
    print("\nzeta below the cone line:", {k: f"{v * 1e3:.2f} mm" for k, v in drops.items()})
    assert drops["edge", -0.11] > 0.010
    assert drops["no edge", -0.11] < 0.005
    assert drops["edge", -0.09] > drops["no edge", -0.09]
    # the edge rounding keeps zeta continuous: |d zeta| <= tan(80 deg) de
    tab = contact_table_2d(p)
    assert np.max(np.abs(np.diff(tab.column("zeta", _i0(tab))))) <= math.tan(math.radians(80.5)) * tab.de


# ------------------------------------------------------------------------------ sanity


def test_tread_angle_follows_the_roll_and_rise_integrates_tan_gamma():
    tab = contact_table_2d(P)
    tread = (tab.e > -0.04) & (tab.e < 0.003)
    for ia in range(0, tab.data.shape[0], 4):
        a = tab.alpha[ia]
        gam = tab.column("gamma", ia)
        # rolled cone on the crown: the angle is the cone's plus the roll
        assert np.allclose(gam[tread], math.atan(P.conicity) + a, atol=1e-6)
        # rigid contact: d zeta / d e = tan gamma on smooth stretches
        zeta = tab.column("zeta", ia)
        dz = np.gradient(zeta, tab.e)
        smooth = np.abs(np.gradient(gam)) < math.radians(0.05)
        smooth &= np.convolve(~smooth, np.ones(5), "same") == 0
        assert smooth.mean() > 0.4
        assert np.allclose(dz[smooth], tab.column("tan", ia)[smooth], atol=0.02)
    # zeta(0, alpha) is not normalised away (only (0, 0) is)
    k = int(np.argmin(np.abs(tab.e)))
    assert abs(tab.column("zeta", 0)[k]) > 1e-6


def test_flange_contact_constants():
    tab = contact_table_2d(P)
    ia = _i0(tab)
    gam = tab.column("gamma", ia)
    k = int(np.argmax(gam > math.radians(60.0)))
    row = tab.data[ia, k]
    n23 = LOAD ** (2 / 3)
    print(f"\nflange (e = {tab.e[k] * 1e3:.1f} mm, gamma {math.degrees(gam[k]):.1f} deg): "
          f"G {row[T_G]:.4g}, f11 {row[T_K11] * n23:.4g} N, f22 {row[T_K22] * n23:.4g} N, "
          f"f23 {row[T_K23] * LOAD:.4g} N m, f33 {row[T_K33] * LOAD ** (4 / 3):.4g} N m^2 "
          "at 56.4 kN")
    assert gam[k] == pytest.approx(P.flange_angle, abs=math.radians(0.5))
    # flange face (flat laterally) on the 13 mm gauge corner: a long narrow patch, a/b > 10
    kx = math.cos(P.flange_angle) / row[4]
    g, a1, b1 = hertz_constants(np.array([kx]), np.array([1 / P.rail_corner_radius]),
                                P.young_modulus, P.poisson_ratio)
    assert row[T_G] == pytest.approx(g[0], rel=1e-3)

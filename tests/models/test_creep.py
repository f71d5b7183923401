"""Tangential contact laws (models.creep): CONTACT's published example, limits, symmetries, spin.

Reference data: Vollebregt & Kalker's CONTACT (github.com/eve70a/CONTACT), examples/fastsim.inp
with its output examples/fastsim.ref_out (mm, N): a = 8 mm, b = 4 mm, FN = 82 kN, G = 82 GPa,
nu = 0.28, mu = 0.3, CKSI = 0, CETA = -6.25e-4, CPHI = 6.25e-4 1/mm. CONTACT's convention (user
guide: forces on body 1, the upper body, i.e. the wheel; creepages of body 1 against body 2;
rigid slip (CKSI - CPHI y, CETA + CPHI x); a positive CKSI gives a negative FX) is Kalker's,
the one of models.creep: no sign changes, only units (1/mm -> 1/m, N mm -> N m).
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from models import creep
from models.contact import (
    N_WSTATE,
    W_F11,
    W_F22,
    W_F23,
    W_F33,
    W_FN,
    W_R,
    W_SPIN0,
    W_XIX0,
    W_XIY,
    creep_forces,
)
from models.contact_geometry import kalker_coefficients
from models.creep import LAWS, kalker_f, tangential_forces

G, NU = 8.2e10, 0.28
# CONTACT's example in SI
CN, CA, CB, CMU, CETA, CPHI = 82e3, 8e-3, 4e-3, 0.3, -6.25e-4, 0.625
EXACT_FY, EXACT_MZ = -1.494e4, -4.821e1  # case 1, half-space (N, N m)
# CONTACT's FASTSIM (case 3: 40 x 40 elements, case 6: 200 x 200; elliptic bound) and the
# parabolic bound (cases 2 and 5), FY [N] and MZ [N m], run with CONTACT's flexibilities
CONTACT_FLX = (4.937e-14, 5.152e-14, 4.090e-14)  # printed FLX1..3 [mm^3/N] -> m^3/N
FS_ELLIP = {40: (-1.480e4, -4.829e1), 200: (-1.465e4, -4.530e1)}
FS_PARAB = {40: (-1.505e4, -3.900e1), 200: (-1.564e4, -3.798e1)}
ALL = sorted(LAWS)


def _linear(f, xi_x, xi_y, phi):
    f11, f22, f23, f33 = f
    return np.array([-f11 * xi_x, -f22 * xi_y - f23 * phi, f23 * xi_y - f33 * phi])


def _ellipse(a_over_b, c=5e-3):
    return c * math.sqrt(a_over_b), c / math.sqrt(a_over_b)


# --- CONTACT's example ---------------------------------------------------------------------


@pytest.mark.parametrize("law", ["default", "fastsim"])
def test_contact_example_against_the_exact_half_space_solution(law):
    fx, fy, mz = tangential_forces(law, CN, CA, CB, 0.0, CETA, CPHI, CMU)
    # 5 %: the bound for the fast and the reference law (measured: -1.9 % fastsim,
    # -2.2 % default; SHE is -12 %, Polach +6.5 %, so the bound separates the laws)
    assert abs(fy / EXACT_FY - 1.0) < 0.05, fy
    # the simplified theory's M_z is low by 7.5 % here (CONTACT's own FASTSIM, extrapolated to
    # a fine grid, by 7.6 %): sign and 10 %
    assert abs(mz / EXACT_MZ - 1.0) < 0.10, mz
    assert abs(fx) < 1e-6 * CMU * CN


def test_the_example_separates_the_laws():
    fy = {law: tangential_forces(law, CN, CA, CB, 0.0, CETA, CPHI, CMU)[1] for law in ALL}
    # SHE's saturation underestimates F_y by 12 % (-13.1 kN vs -14.94 kN); Polach overestimates
    assert fy["she"] / EXACT_FY < 0.9
    assert fy["polach"] / EXACT_FY > 1.03
    assert fy["fastsim_parabolic"] / EXACT_FY > 1.03  # the parabolic bound allows 33 % more


def _contact_fastsim(n, parabolic, exact=True):
    fx, fy, mz = creep.fastsim_forces(CN, CA, CB, 0.0, CETA, CPHI, CMU, *CONTACT_FLX, n, n,
                                      parabolic, exact)
    return fy, mz


@pytest.mark.parametrize("parabolic, ref", [(False, FS_ELLIP), (True, FS_PARAB)])
def test_fastsim_reproduces_contacts_fastsim(parabolic, ref):
    """Same flexibilities, same bound: our converged FASTSIM against CONTACT's cases 3/6 (2/5).

    CONTACT's FASTSIM works on element centres of a rectangular grid and converges as 1/n
    (40 -> 200 elements moves its F_y by 1 % and its M_z by 6 %); ours (cosine grid, exact
    slip-direction step) is converged to 0.05 % at 128 x 128. Extrapolating CONTACT's two grids
    linearly in the element size h (h_200 = h_40/5: X_0 = (5 X_200 - X_40)/4) gives its limit;
    ours must match that to 0.3 % (4-digit printout: 0.07 % each, amplified 1.5 times, plus
    the higher-order part of CONTACT's error), and the 200 x 200 values to 1 % (F_y) and 2 %
    (M_z, whose discretisation error in CONTACT is 1.6 % there).
    """
    fy, mz = _contact_fastsim(128, parabolic)
    (fy40, mz40), (fy200, mz200) = ref[40], ref[200]
    assert abs(fy / ((5 * fy200 - fy40) / 4) - 1.0) < 0.003, fy
    assert abs(mz / ((5 * mz200 - mz40) / 4) - 1.0) < 0.003, mz
    assert abs(fy / fy200 - 1.0) < 0.01
    assert abs(mz / mz200 - 1.0) < 0.02


def test_kalkers_step_and_the_exact_step_converge_to_the_same_solution():
    # Kalker's projection converges as 1/n (0.05 % left at n = 512), the exact step as 1/n^2
    fy_k, mz_k = _contact_fastsim(512, False, exact=False)
    fy_e, mz_e = _contact_fastsim(128, False)
    assert abs(fy_k / fy_e - 1.0) < 1e-3 and abs(mz_k / mz_e - 1.0) < 1e-3
    # and the exact step at 40 x 40 is closer to the limit than Kalker's at 128 x 128
    fy40, _ = _contact_fastsim(40, False)
    fy128k, _ = _contact_fastsim(128, False, exact=False)
    assert abs(fy40 - fy_e) < abs(fy128k - fy_e)


def test_the_public_fastsim_law_is_converged_on_the_example():
    # Kalker's own flexibilities (not CONTACT's blended ones): 64 x 64 against 256 x 256, 0.2 %
    f = kalker_f(CA, CB, G, NU)
    l1, l2 = 8 * CA**2 * CB / (3 * f[0]), 8 * CA**2 * CB / (3 * f[1])
    l3 = math.pi * CA**3 * CB / (4 * f[2])
    fine = creep.fastsim_forces(CN, CA, CB, 0.0, CETA, CPHI, CMU, l1, l2, l3, 256, 256, False, True)
    _, fy, mz = tangential_forces("fastsim", CN, CA, CB, 0.0, CETA, CPHI, CMU)
    assert abs(fy / fine[1] - 1.0) < 2e-3 and abs(mz / fine[2] - 1.0) < 2e-3


# --- Kalker's coefficients and the SHE law ------------------------------------------------


@pytest.mark.parametrize("a_over_b", [0.05, 0.1, 0.37, 1.0, 2.0, 6.3, 10.0, 16.0])
@pytest.mark.parametrize("nu", [0.0, 0.28, 0.5])
def test_kalker_f_is_the_geometry_modules_interpolation(a_over_b, nu):
    a, b = _ellipse(a_over_b)
    c = kalker_coefficients(np.array([a / b]), nu)
    want = [G * a * b * c[0][0], G * a * b * c[1][0], G * (a * b) ** 1.5 * c[2][0],
            G * (a * b) ** 2 * c[3][0]]
    np.testing.assert_allclose(kalker_f(a, b, G, nu), want, rtol=1e-12)


def test_she_is_models_contact_creep_forces():
    rng = np.random.default_rng(16)
    for _ in range(200):
        a, b = _ellipse(math.exp(rng.uniform(math.log(0.1), math.log(15))))
        n = rng.uniform(1e3, 1.5e5)
        f = kalker_f(a, b, G, NU)
        f = tuple(v * (n / 56e3) ** (1.0 / 3.0) for v in f)  # any coefficients will do
        xi_x, xi_y, phi = rng.normal(size=3) * np.array([2e-3, 2e-3, 1.0])
        mu = rng.uniform(0.05, 0.6)
        st = np.zeros(N_WSTATE)
        st[W_FN], st[W_F11], st[W_F22], st[W_F23], st[W_F33] = n, *f
        st[W_XIX0], st[W_XIY], st[W_SPIN0], st[W_R] = xi_x, xi_y, phi, 0.43
        want = creep_forces(st, 0.0, mu, creep._NO_TABLE)[:3]  # omega = 0: xi_x = W_XIX0, phi = W_SPIN0
        out = np.zeros(3)
        creep.creep_kernel_f(creep.LAW_SHE, n, a, b, *f, xi_x, xi_y, phi, mu,
                             creep._NO_TABLE, out)
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-9)


def test_she_front_door_uses_kalkers_coefficients():
    f = kalker_f(CA, CB, G, NU)
    got = tangential_forces("she", CN, CA, CB, 1e-4, CETA, CPHI, CMU)
    want = creep.she_forces(CN, *f, 1e-4, CETA, CPHI, CMU)
    np.testing.assert_allclose(got, want, rtol=1e-14)


# --- limits ----------------------------------------------------------------------------------

# creepages as multiples of the saturation level mu N / f_ij of each (the linear force reaches
# mu N at 1): (xi_x, xi_y, phi)
SMALL_CASES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 1, 1), (0, -1, 1), (1, 0, 1), (0.6, -0.8, 0)]


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0, 12.8])
@pytest.mark.parametrize(("law", "case"), [(law, case) for law in ALL for case in SMALL_CASES
                                           if not (law == "polach" and case[0] and case[1])])
def test_small_creep_forces_are_kalkers_linear_theory(law, a_over_b, case):
    """At 1e-3 of the saturation level every law is Kalker's linear F_x, F_y to 1 %.

    The nonlinear terms are ~1e-3 (SHE: eps/3), so 1 % is the tolerance of the tables: the
    default law's angular interpolation of a linear function (~1e-4) and its entry grid
    (0.15 %). Polach's c_jj blends C11 and C22 for combined xi_x, xi_y: not Kalker's linear
    law, so that case is not generated for Polach (checked separately below).
    """
    a, b = _ellipse(a_over_b)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    s = 1e-3 * mu * n
    xi = (case[0] * s / f[0], case[1] * s / f[1], case[2] * s / f[2])
    got = np.array(tangential_forces(law, n, a, b, *xi, mu))
    lin = _linear(f, *xi)
    scale = abs(f[0] * xi[0]) + abs(f[1] * xi[1]) + abs(f[2] * xi[2])  # case (0, -1, 1): F_y = 0
    np.testing.assert_allclose(got[:2], lin[:2], rtol=0, atol=0.01 * scale)


def test_polach_combined_small_creep_blends_the_coefficients():
    # the documented deviation: F = G ab c_jj s with c_jj = |(C11 xi_x, C22 xi_y)|/s
    a, b = _ellipse(1.0)
    f = kalker_f(a, b, G, NU)
    xi_x, xi_y = 3e-7, -4e-7
    fx, fy, _ = tangential_forces("polach", 60e3, a, b, xi_x, xi_y, 0.0, 0.3)
    fjj = math.hypot(f[0] * xi_x, f[1] * xi_y) / math.hypot(xi_x, xi_y)
    assert fx == pytest.approx(-fjj * xi_x, rel=1e-3)
    assert fy == pytest.approx(-fjj * xi_y, rel=1e-3)


@pytest.mark.parametrize("law", ["she", "polach"])
@pytest.mark.parametrize("case", SMALL_CASES)
def test_small_creep_moment_is_kalkers(law, case):
    a, b = _ellipse(2.0)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    s = 1e-3 * mu * n
    xi = (case[0] * s / f[0], case[1] * s / f[1], case[2] * s / f[2])
    mz = tangential_forces(law, n, a, b, *xi, mu)[2]
    assert mz == pytest.approx(_linear(f, *xi)[2], rel=0.01, abs=1e-12)


@pytest.mark.parametrize("law", ["fastsim", "default"])
@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0, 12.8])
@pytest.mark.parametrize("case", [(0, 1, 0), (0, 0, 1), (0, 1, 1)])
def test_small_creep_moment_of_the_simplified_theory(law, a_over_b, case):
    """FASTSIM's linear M_z is its own: ``(3 pi/32) a f22 xi_y - (32/(15 pi)) (b^2/a) f23 phi``.

    (The flexibilities are fitted to F_x, F_y; with them the theory's moment differs from
    Kalker's ``f23 xi_y - f33 phi``: at a/b = 2 both terms are ~20 % low.) 1 % as for the forces; the
    moment scale is the larger of the two terms.
    """
    a, b = _ellipse(a_over_b)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    s = 1e-3 * mu * n
    xi_x, xi_y, phi = (case[0] * s / f[0], case[1] * s / f[1], case[2] * s / f[2])
    t1 = 3 * math.pi / 32 * a * f[1] * xi_y
    t2 = 32 / (15 * math.pi) * b * b / a * f[2] * phi
    mz = tangential_forces(law, n, a, b, xi_x, xi_y, phi, mu)[2]
    assert abs(mz - (t1 - t2)) < 0.01 * max(abs(t1), abs(t2))


@pytest.mark.parametrize("law", ALL)
@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 12.8])
def test_large_creep_saturates_at_mu_n_in_every_direction(law, a_over_b):
    """Creepage 1e3 times the saturation level, in 12 directions of (xi_x, xi_y), with and
    without a spin whose slip (phi a) is 5 % of the translation: |F| = mu N to 1 %.

    (Under pure spin |F| does not tend to mu N: the slip turns about the centre; see the spin
    tests.) FASTSIM's elliptic bound leaves an adhesion zone of relative size ~1/r^2 at the
    leading edge; Polach's formula approaches 1 as 1/eps^3; SHE is exactly mu N. Polach's
    spin rule gives |F| = mu N s/s_C (up to 5 % less with this spin), so Polach is checked
    without spin only.
    """
    a, b = _ellipse(a_over_b)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    for k in range(12):
        ang = 2 * math.pi * k / 12 + 0.1
        xi_x = 1e3 * mu * n / f[0] * math.cos(ang)
        xi_y = 1e3 * mu * n / f[1] * math.sin(ang)
        for spin in (0.0,) if law == "polach" else (0.0, 0.05):
            phi = spin * math.hypot(xi_x, xi_y) / a
            fx, fy, mz = tangential_forces(law, n, a, b, xi_x, xi_y, phi, mu)
            assert math.hypot(fx, fy) == pytest.approx(mu * n, rel=0.01), (k, spin)


# --- symmetries ----------------------------------------------------------------------------


@pytest.mark.parametrize("law", ALL)
def test_symmetries(law):
    """Reflection y -> -y: (xi_y, phi) -> -(xi_y, phi) keeps F_x, flips F_y and M_z; reversing
    all creepages flips everything; so xi_x -> -xi_x flips F_x only. With xi_x = 0 the x-slip
    (-phi y) is odd in y on a symmetric ellipse: F_x = 0. Tolerance 1e-9 mu N: round-off (the
    default law's table is built from these symmetries, so they hold exactly there too).
    """
    a, b = _ellipse(1.6)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    tol = 1e-9 * mu * n
    rng = np.random.default_rng(7)
    for _ in range(6):
        xi_x, xi_y, phi = rng.normal(size=3) * mu * n / np.array(f[:3])
        base = np.array(tangential_forces(law, n, a, b, xi_x, xi_y, phi, mu))
        refl = np.array(tangential_forces(law, n, a, b, xi_x, -xi_y, -phi, mu))
        np.testing.assert_allclose(refl, base * [1, -1, -1], atol=tol, rtol=1e-12)
        rev = np.array(tangential_forces(law, n, a, b, -xi_x, -xi_y, -phi, mu))
        np.testing.assert_allclose(rev, -base, atol=tol, rtol=1e-12)
        flipx = np.array(tangential_forces(law, n, a, b, -xi_x, xi_y, phi, mu))
        np.testing.assert_allclose(flipx, base * [-1, 1, 1], atol=tol, rtol=1e-12)
        lat = tangential_forces(law, n, a, b, 0.0, xi_y, phi, mu)
        assert abs(lat[0]) < tol


# --- M_z ------------------------------------------------------------------------------------


@pytest.mark.parametrize("law", ALL)
def test_moment_signs(law):
    # Kalker: M_z = f23 xi_y - f33 phi: positive for lateral creepage, negative for spin
    a, b = _ellipse(1.6)
    n, mu = 60e3, 0.3
    f = kalker_f(a, b, G, NU)
    for level in (0.05, 0.5):
        assert tangential_forces(law, n, a, b, 0.0, level * mu * n / f[1], 0.0, mu)[2] > 0.0
        assert tangential_forces(law, n, a, b, 0.0, 0.0, level * mu * n / f[2], mu)[2] < 0.0


# --- large spin (issue 16) ------------------------------------------------------------------


def _spin_case(law, a_over_b, phi_star, xi_y_sat):
    a, b = _ellipse(a_over_b)
    n, mu = 56.4e3, 0.3
    f = kalker_f(a, b, G, NU)
    phi = phi_star * mu * n / f[2]  # phi* = G c^3 C23 phi/(mu N)
    xi_y = xi_y_sat * mu * n / f[1]
    fx, fy, mz = tangential_forces(law, n, a, b, 0.0, xi_y, phi, mu)
    return math.hypot(fx, fy) / (mu * n), fy


def test_flange_spin_against_lateral_creepage_saturates_only_in_she():
    """a/b = 12.8, phi* = 6.3 and xi_y at -4 times its saturation level (its force opposes the
    spin's): the linear resultant is 2.3 mu N, so SHE gives 0.987 mu N; the slip actually changes
    direction along the patch and FASTSIM gives 0.15 mu N, Polach 0.08 mu N (measured; the issue
    expects 0.1-0.5 and 0.01-0.2). Bounds: those ranges; default within 0.02 mu N of FASTSIM
    (its table error, ~0.5 % of mu N at the 95th percentile).
    """
    she, _ = _spin_case("she", 12.8, 6.3, -4.0)
    fs, fy_fs = _spin_case("fastsim", 12.8, 6.3, -4.0)
    po, _ = _spin_case("polach", 12.8, 6.3, -4.0)
    de, fy_de = _spin_case("default", 12.8, 6.3, -4.0)
    assert she == pytest.approx(0.987, abs=0.005)
    assert 0.1 <= fs <= 0.5
    assert 0.01 <= po <= 0.2
    assert abs(fy_de - fy_fs) < 0.02 * 0.3 * 56.4e3


@pytest.mark.parametrize("a_over_b", [0.5, 1.0, 3.0, 12.8])
def test_pure_spin_force_peaks_and_falls(a_over_b):
    """Pure spin: |F_y| rises with phi*, peaks below mu N and falls (the slip turns about the
    centre), in FASTSIM and Polach; SHE instead saturates at mu N. At phi* = 6.4 FASTSIM is at
    most 0.45 mu N (0.11-0.42 measured), i.e. under half of SHE's.
    """
    fs = [_spin_case("fastsim", a_over_b, p, 0.0)[0] for p in (0.5, 1.0, 2.0, 6.4)]
    po = [_spin_case("polach", a_over_b, p, 0.0)[0] for p in (0.5, 1.0, 2.0, 6.4)]
    she = _spin_case("she", a_over_b, 6.4, 0.0)[0]
    assert she == pytest.approx(1.0, abs=1e-12)
    assert max(fs) < 0.9 and fs[-1] < max(fs) and fs[-1] < 0.45
    assert max(po) < 0.9 and po[-1] < max(po)


# --- the default law against its reference ---------------------------------------------------


def test_default_law_follows_fastsim():
    """40 random contacts (a/b 0.1-20, creepage 0.02-50 times saturation, random direction):
    the table against the "fastsim" law. Measured over 300 cases against a 192 x 192 FASTSIM:
    max 1.9 % of mu N, 95th percentile 0.5 %, mean 0.14 %; bounds 3 % and mean 0.5 %."""
    rng = np.random.default_rng(3)
    n, mu = 60e3, 0.3
    err = []
    for _ in range(40):
        a, b = _ellipse(math.exp(rng.uniform(math.log(0.1), math.log(20))))
        f = kalker_f(a, b, G, NU)
        d = rng.normal(size=3)
        d *= math.exp(rng.uniform(math.log(0.02), math.log(50))) / np.linalg.norm(d)
        xi = d * mu * n / np.array(f[:3])
        want = tangential_forces("fastsim", n, a, b, *xi, mu)
        got = tangential_forces("default", n, a, b, *xi, mu)
        err.append(math.hypot(got[0] - want[0], got[1] - want[1]) / (mu * n))
    assert max(err) < 0.03 and np.mean(err) < 0.005, (max(err), np.mean(err))


# --- the front door ---------------------------------------------------------------------------


def test_unknown_law_is_one_line_listing_the_valid_ones():
    with pytest.raises(ValueError) as exc:
        tangential_forces("kalker", CN, CA, CB, 0.0, 0.0, 0.0, CMU)
    msg = str(exc.value)
    assert "\n" not in msg and all(law in msg for law in LAWS)


def test_non_positive_semi_axes_are_refused():
    with pytest.raises(ValueError):
        tangential_forces("default", CN, 0.0, CB, 0.0, 0.0, 0.0, CMU)


@pytest.mark.parametrize("law", ALL)
def test_lifted_wheel_and_zero_creepage_give_no_force(law):
    assert tangential_forces(law, 0.0, CA, CB, 1e-3, 1e-3, 1.0, CMU) == (0.0, 0.0, 0.0)
    assert tangential_forces(law, CN, CA, CB, 0.0, 0.0, 0.0, CMU) == (0.0, 0.0, 0.0)


def test_kernel_codes_match_the_names():
    assert sorted(LAWS.values()) == list(range(len(LAWS)))
    out = np.zeros(3)
    creep.creep_kernel(99, CN, CA, CB, 0.0, CETA, CPHI, CMU, G, NU, creep._NO_TABLE, out)
    assert np.all(np.isnan(out))


# --- the multilinear reading of the default table (issue 31 item 4) -------------------------

LAW_INPUTS = Path(__file__).resolve().parents[1] / "data" / "law_inputs.npz"


@functools.cache
def _kernel_law_inputs() -> np.ndarray:
    """Law inputs captured from the time loop (workflows/capture_law_inputs.py): N, a, b,
    f11, f22, f23, f33, xi_x, xi_y, phi, mu of 10,000 calls of five near-limit runs."""
    with np.load(LAW_INPUTS) as d:
        assert tuple(d["columns"]) == ("normal_force", "a", "b", "f11", "f22", "f23", "f33",
                                       "xi_x", "xi_y", "phi", "mu")
        return np.ascontiguousarray(d["inputs"])


@njit(cache=False)
def _both_readings(x, cubic, linear, out):
    for k in range(x.shape[0]):
        fn, a, b, f11, f22, f23, _, xix, xiy, phi, mu = x[k]
        out[k, 0:3] = creep.table_forces(fn, a, b, f11, f22, f23, xix, xiy, phi, mu, cubic)
        out[k, 3:6] = creep.table_forces_linear(fn, a, b, f11, f22, f23, xix, xiy, phi, mu,
                                                linear)



@njit(cache=False)
def _input_slopes(x, linear, h_rel, jac, fd):
    """jac (n, 3, 10) of every law input and its central differences fd (same shape)."""
    j = np.zeros((3, creep.LAW_JAC_COLUMNS))
    order = (7, 8, 9, 0, 1, 2, 3, 4, 5, 10)  # x's columns in jac's column order
    for k in range(x.shape[0]):
        fn, a, b, f11, f22, f23, _, xix, xiy, phi, mu = x[k]
        creep.table_forces_linear_jac(fn, a, b, f11, f22, f23, xix, xiy, phi, mu, linear, j)
        jac[k] = j
        for m in range(10):
            c = x[k].copy()
            h = max(abs(c[order[m]]) * h_rel, 1e-13)
            cp = c.copy()
            cm = c.copy()
            cp[order[m]] += h
            cm[order[m]] -= h
            fp = creep.table_forces_linear(cp[0], cp[1], cp[2], cp[3], cp[4], cp[5], cp[7], cp[8],
                                           cp[9], cp[10], linear)
            fm = creep.table_forces_linear(cm[0], cm[1], cm[2], cm[3], cm[4], cm[5], cm[7], cm[8],
                                           cm[9], cm[10], linear)
            for i in range(3):
                fd[k, i, m] = (fp[i] - fm[i]) / (2.0 * h)

def test_multilinear_table_against_cubic_on_kernel_inputs():
    """The issue's bound is 1 % of mu N at p95 and 2 % at most against the cubic reading, on
    law inputs the kernel evaluates (two thirds of them past the knee, |F| > mu N / 2). The
    refined table brings it to 0.13 % / 0.52 % (docs/creep.md); the test holds the reading to
    half the issue's bound, so that a coarser table or a wrong cell fails here."""
    x = _kernel_law_inputs()
    out = np.zeros((x.shape[0], 6))
    _both_readings(x, creep.default_table(), creep.linear_table(), out)
    mun = x[:, 10] * x[:, 0]
    err = np.hypot(out[:, 0] - out[:, 3], out[:, 1] - out[:, 4]) / mun
    assert np.all(np.isfinite(err))
    assert np.mean(np.hypot(out[:, 0], out[:, 1]) / mun > 0.5) > 0.5  # the saturated regime
    assert np.percentile(err, 95) <= 0.005
    assert err.max() <= 0.01
    # the spin moment, against its own scale mu N sqrt(ab)
    mz_err = np.abs(out[:, 2] - out[:, 5]) / (mun * np.sqrt(x[:, 1] * x[:, 2]))
    assert np.percentile(mz_err, 95) <= 0.01


def test_multilinear_slopes_are_the_derivatives_of_the_reading():
    """jac = d(F_x, F_y, M_z)/d(xi_x, xi_y, phi) of the reading itself (central differences
    within a cell, 2,000 kernel inputs): the Newton iterations of an implicit contact see the
    function they evaluate. A step that straddles a cell face may differ: at most 1 % of the
    points. Left out: the points at the spin pole (translation creepage below 1e-4 of the
    spin's, normalised as the table is), where the polar reading is a cone and has no slope in
    the translation creepages, and those on the reflection plane xi_x = 0 (|u_x| below 1e-6
    of the creepage: round-off leaves 1e-16 there), where the reading is even in xi_x with a
    kink and the slope is one-sided (together 5 % of the kernel's inputs)."""
    x = _kernel_law_inputs()[::5]
    jac = np.zeros((x.shape[0], 3, creep.LAW_JAC_COLUMNS))
    fd = np.zeros_like(jac)
    _input_slopes(x, creep.linear_table(), 1e-6, jac, fd)  # its creepage columns here
    jac, fd = jac[:, :, :3], fd[:, :, :3]
    scale = np.abs(jac).max(axis=2, keepdims=True) + 1e-300
    bad = (np.abs(jac - fd) / scale > 1e-4).any(axis=(1, 2))
    rt = np.hypot(0.25 * math.pi * x[:, 3] * x[:, 7], 0.25 * math.pi * x[:, 4] * x[:, 8])
    vs = 8.0 / 3.0 * 0.4 * np.abs(x[:, 5] * x[:, 9])  # kappa ~ 0.3-0.4: the order is enough
    ux = 0.25 * math.pi * np.abs(x[:, 3] * x[:, 7])
    pole = (rt < 1e-4 * vs) | (ux < 1e-6 * np.hypot(rt, vs))
    assert pole.mean() < 0.08
    assert bad[~pole].mean() <= 0.01
    # small creep: Kalker's linear coefficients f11, f22 (the table's first node holds them;
    # the M_z coupling is the simplified theory's, not f23: test_small_creep_moment_...)
    f11, f22, f23, _ = kalker_f(6e-3, 5e-3, G, NU)
    j = np.zeros((3, 3))
    for c, row, ref in (((1e-8, 0.0), 0, -f11), ((0.0, 1e-8), 1, -f22)):
        creep.table_forces_linear_jac(56e3, 6e-3, 5e-3, f11, f22, f23, *c, 0.0, 0.3,
                                      creep.linear_table(), j)
        assert j[row, row] == pytest.approx(ref, rel=3e-3)



def test_multilinear_slopes_in_every_law_input():
    """The (3, LAW_JAC_COLUMNS) form: the slopes in the normal force, the semi-axes, Kalker's
    coefficients and mu as well (an implicit contact chains them through the penetration),
    against central differences of the reading on 1,000 kernel inputs. The a and b columns
    carry the table's new rho slope (its first axis and the spin weight kappa(rho)); the rest
    follow from the law's homogeneity in mu N. Left out as in the creepage test: the spin pole
    and the xi_x = 0 plane; at most 1 % of the rest straddle a cell face. The first three
    columns are those of the (3, 3) form, bit for bit."""
    x = _kernel_law_inputs()[::10]
    jac = np.zeros((x.shape[0], 3, creep.LAW_JAC_COLUMNS))
    fd = np.zeros_like(jac)
    _input_slopes(x, creep.linear_table(), 1e-6, jac, fd)
    # a slope error as a force error for a 100 % change of the input, against each row's scale
    # (mu N for F_x and F_y, mu N sqrt(ab) for M_z)
    mun = (x[:, 10] * x[:, 0])[:, None, None]
    row = np.ones((x.shape[0], 3, 1))
    row[:, 2, 0] = np.sqrt(x[:, 1] * x[:, 2])
    size = np.abs(x[:, [7, 8, 9, 0, 1, 2, 3, 4, 5, 10]])[:, None, :] + 1e-300
    rel = np.abs(jac - fd) * size / (mun * row)
    assert np.all(np.isfinite(jac))
    rt = np.hypot(0.25 * math.pi * x[:, 3] * x[:, 7], 0.25 * math.pi * x[:, 4] * x[:, 8])
    vs = 8.0 / 3.0 * 0.4 * np.abs(x[:, 5] * x[:, 9])
    ux = 0.25 * math.pi * np.abs(x[:, 3] * x[:, 7])
    pole = (rt < 1e-4 * vs) | (ux < 1e-6 * np.hypot(rt, vs))
    bad = (rel > 1e-5).any(axis=(1, 2))
    assert bad[~pole].mean() <= 0.01
    # the a and b columns are not trivially zero: rho moves the reading
    assert np.percentile(np.abs(jac[~pole, 1, 4]) * x[~pole, 1] / mun[~pole, 0, 0], 50) > 1e-3
    j3 = np.zeros((3, 3))
    for k in range(0, x.shape[0], 97):
        fn, a, b, f11, f22, f23, _, xix, xiy, phi, mu = x[k]
        creep.table_forces_linear_jac(fn, a, b, f11, f22, f23, xix, xiy, phi, mu,
                                      creep.linear_table(), j3)
        assert np.array_equal(j3, jac[k, :, :3])

def test_polynomial_atan2_is_within_2e_8_rad_of_libm():
    ang = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 2001)
    for mag in (1e-9, 1.0, 1e6):
        for t in ang:
            y, x = mag * math.sin(t), max(mag * math.cos(t), 0.0)
            assert abs(creep.atan2_right(y, x) - math.atan2(y, x)) <= 2.1e-8
    assert creep.atan2_right(0.0, 0.0) == 0.0


def test_linear_table_keeps_the_default_tables_nodes():
    lt, dt = creep.linear_table(), creep.default_table()
    assert np.array_equal(lt[:, :, ::2, ::2], dt[:, :, 1:-1, 1:-1])
    # a midpoint in the azimuth is the cubic reading there: pure translation, no spin
    # (th = pi/2, a node), azimuth between two nodes
    f11, f22, f23, _ = kalker_f(CA, CB, G, NU)
    nb = creep.TAB_NB
    be = math.pi * ((3.5) / (nb - 1) - 0.5)
    r = 0.8  # t = r/(1 + r) between nodes either way: both readings are linear in t
    mun = CMU * CN
    xi_x = r * math.cos(be) * mun / (0.25 * math.pi * f11)
    xi_y = r * math.sin(be) * mun / (0.25 * math.pi * f22)
    cubic = creep.table_forces(CN, CA, CB, f11, f22, f23, xi_x, xi_y, 0.0, CMU, dt)
    lin = creep.table_forces_linear(CN, CA, CB, f11, f22, f23, xi_x, xi_y, 0.0, CMU, lt)
    assert lin[0] == pytest.approx(cubic[0], rel=1e-9)
    assert lin[1] == pytest.approx(cubic[1], rel=1e-9)

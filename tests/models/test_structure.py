"""Physics checks of the SDOF structure: closed forms, scipy references, hysteresis rules."""

import math

import numpy as np
import pytest
from scipy import signal

from models.params import ParameterError
from models.structure import G, StructureParams, push, respond
from models.vehicle import VehicleParams


def _noise_record(seed=1, n=3000, dt=0.01):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n)
    sos = signal.butter(4, [0.3, 8.0], btype="band", fs=1 / dt, output="sos")
    env = np.minimum(1.0, np.arange(n) * dt / 3.0) * np.exp(-np.maximum(0, np.arange(n) * dt - 15) / 5)
    ag = signal.sosfilt(sos, x) * env
    return ag / np.abs(ag).max() * 3.0


@pytest.mark.parametrize("feq", [0.5, 1.0, 2.5])
def test_linear_steady_state_sine_matches_closed_form(feq):
    p = StructureParams(feq=feq, khy="linear")
    f, a0, dt = 1.3, 2.0, 0.005
    t = np.arange(0, 80, dt)
    ag = a0 * np.sin(2 * math.pi * f * t)
    r = respond(p, ag, dt)
    w, w0, h = 2 * math.pi * f, 2 * math.pi * feq, p.damping_ratio
    amp = a0 / math.sqrt((w0**2 - w**2) ** 2 + (2 * h * w0 * w) ** 2)
    late = t > 60.0
    assert np.abs(r.disp[late]).max() == pytest.approx(amp, rel=0.01)
    # absolute acceleration amplitude of the steady state: |w0^2 u + c v| for harmonic motion
    acc_amp = amp * math.sqrt(w0**4 + (2 * h * w0 * w) ** 2)
    assert np.abs(r.acc_abs[late]).max() == pytest.approx(acc_amp, rel=0.01)


@pytest.mark.parametrize("record", ["sine", "noise"])
def test_linear_psa_psd_within_1pct_of_lsim(record, lsim_reference):
    p = StructureParams(feq=1.2, khy="linear")
    dt = 0.01
    if record == "sine":
        t = np.arange(0, 20, dt)
        ag = 2.5 * np.sin(2 * math.pi * 1.0 * t) * np.minimum(1, t / 3)
    else:
        ag = _noise_record()
    r = respond(p, ag, dt)
    u_ref, v_ref, a_ref = lsim_reference(p, ag, dt)
    assert np.abs(r.disp).max() == pytest.approx(np.abs(u_ref).max(), rel=0.01)
    assert np.abs(r.acc_abs).max() == pytest.approx(np.abs(a_ref).max(), rel=0.01)
    assert np.abs(r.vel).max() == pytest.approx(np.abs(v_ref).max(), rel=0.01)


def test_time_step_convergence_nonlinear():
    p = StructureParams(feq=1.0, khy=0.3)
    ag = _noise_record(seed=3) * 2.0
    coarse = respond(p, ag, 0.01, substeps=5)
    fine = respond(p, ag, 0.01, substeps=20)
    finer = respond(p, ag, 0.01, substeps=40)
    e1 = np.abs(coarse.disp - finer.disp).max()
    e2 = np.abs(fine.disp - finer.disp).max()
    assert e2 < e1
    assert e2 < 1e-3 * np.abs(finer.disp).max()


def test_energy_balance_nonlinear():
    """Input energy = kinetic + damping + restoring-force work (within 1%)."""
    p = StructureParams(feq=1.0, khy=0.3)
    dt = 0.01
    ag = _noise_record(seed=4) * 2.5
    r = respond(p, ag, dt, substeps=20)
    m, c = p.mass, 2 * p.damping_ratio * p.mass * 2 * math.pi * p.feq
    v = r.vel
    e_in = -np.sum(m * 0.5 * (ag[1:] * v[1:] + ag[:-1] * v[:-1]) * dt)
    e_kin = 0.5 * m * v[-1] ** 2
    e_damp = np.sum(c * 0.5 * (v[1:] ** 2 + v[:-1] ** 2) * dt)
    total = e_kin + e_damp + r.work[-1]
    assert total == pytest.approx(e_in, rel=0.01)
    assert np.abs(r.disp).max() > 2 * p.skeleton_points()[0]  # really went nonlinear


def test_monotonic_push_follows_skeleton():
    p = StructureParams(feq=1.5, khy=0.3, khmax=0.5)
    dy, fy, dm, fm = p.skeleton_points()
    u = np.linspace(0, 3 * dm, 3001)
    f = push(p, u)
    k1 = p.k1
    expected = np.where(u <= dy, k1 * u, np.where(u <= dm, fy + 0.1 * k1 * (u - dy), fm))
    np.testing.assert_allclose(f, expected, rtol=1e-9, atol=1e-9 * fm)
    assert fy / (p.mass * G) == pytest.approx(0.3)
    assert fm / (p.mass * G) == pytest.approx(0.5)
    # and the same in the negative direction
    np.testing.assert_allclose(push(p, -u), -expected, rtol=1e-9, atol=1e-9 * fm)


@pytest.mark.parametrize("ratio", [1.0, 1.2, 2.0])
def test_khmax_rule_sets_the_plateau_and_an_explicit_khmax_wins(ratio):
    """``khmax_ratio`` is the rule khmax = ratio khy (1: no hardening branch); the pushover
    plateau sits at ratio khy m g, and an explicit ``khmax`` overrides the rule."""
    p = StructureParams(feq=1.0, khy=0.3, khmax_ratio=ratio)
    dy, fy, dm, fm = p.skeleton_points()
    assert p.khmax_value == pytest.approx(ratio * 0.3)
    assert dm == pytest.approx(dy + (ratio - 1.0) * fy / (0.1 * p.k1))
    f = push(p, np.linspace(0.0, 3.0 * dm, 601))
    assert f[-1] == pytest.approx(fm) and fm / (p.mass * G) == pytest.approx(ratio * 0.3)
    assert np.all(np.diff(f) >= -1e-9 * fm)  # monotone push: no softening
    assert StructureParams(khy=0.3, khmax=0.5, khmax_ratio=ratio).khmax_value == 0.5


def _cycle_path(amplitudes, n=400):
    pts = [0.0]
    for a in amplitudes:
        pts += [a, -a]
    pts.append(0.0)
    return np.concatenate([np.linspace(pts[i], pts[i + 1], n) for i in range(len(pts) - 1)])


def test_cyclic_push_degrading_loops_and_energy():
    p = StructureParams(feq=1.0, khy=0.3)
    dy, fy, dm, fm = p.skeleton_points()
    amps = np.array([2, 4, 8]) * dy
    u = _cycle_path(amps)
    f = push(p, u)
    # unloading stiffness just after each positive peak falls as (Dm/dy)^-0.4
    slopes = []
    for a in amps:
        i = np.flatnonzero(np.isclose(u, a))[0]
        slopes.append((f[i] - f[i + 5]) / (u[i] - u[i + 5]))
    np.testing.assert_allclose(slopes, p.k1 * (amps / dy) ** -0.4, rtol=1e-6)
    assert slopes[0] > slopes[1] > slopes[2]
    # the loops enclose area: work done over each full cycle is positive
    work = np.cumsum(np.r_[0, 0.5 * (f[1:] + f[:-1]) * np.diff(u)])
    zero_force = np.flatnonzero(np.diff(np.sign(f)) != 0)
    assert np.all(work[zero_force] >= -1e-6 * fm * dy)
    assert work[-1] > 0
    # peak-oriented: after the 8dy cycle, reloading to +8dy returns to the skeleton peak
    u2 = np.r_[u, np.linspace(0, 8 * dy, 400)]
    f2 = push(p, u2)
    assert f2[-1] == pytest.approx(f[np.flatnonzero(np.isclose(u, 8 * dy))[0]], rel=1e-6)


def test_linear_has_no_hysteresis():
    p = StructureParams(feq=1.0, khy="linear")
    u = _cycle_path([0.5, 1.0])
    np.testing.assert_allclose(push(p, u), p.k1 * u)


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"feq": 0.0}, "structure.feq=0.0 Hz is out of range; valid range is (0, 20] Hz"),
        ({"feq": -1.0}, "structure.feq=-1.0"),
        ({"khy": 0.5, "khmax": 0.3}, "structure.khmax=0.3"),
        ({"khy": "plastic"}, "structure.khy='plastic'"),
        ({"damping_ratio": 1.5}, "structure.damping_ratio=1.5"),
        ({"khmax_ratio": 0.8}, "structure.khmax_ratio=0.8 1 is out of range; valid range is "
         "[1, 5] 1"),
    ],
)
def test_bad_parameters_one_line(kwargs, fragment):
    with pytest.raises(ParameterError) as err:
        StructureParams(**kwargs)
    msg = str(err.value)
    assert fragment in msg
    assert "\n" not in msg


def test_regression_structure_mass_ratio():
    """Regression lock: structure mass under one car / vehicle A's mass = 2,500 t / 46 t = 54.35.

    Stored values: the ``StructureParams()`` defaults 100 t/m x 25 m and vehicle A's
    ``VehicleParams().total_mass`` 46 t (models.parameter_sets; paper §2.3)."""
    ratio = StructureParams().mass / VehicleParams().total_mass
    assert ratio == pytest.approx(2.5e6 / 46e3, rel=1e-9)


def test_validation_structure_mass_ratio_against_the_paper():
    """Validation: paper §2.2, "about 50 times the mass of one train (unit mass of structure
    100 t/m, unit mass of vehicle 1.8 t/m)".

    The per-length masses are the paper's inputs and must match to their printed digits; the
    ratio the paper itself implies, 100 / 1.8 = 55.6, it calls "about 50", so "about 50" is
    read as 50 within 12 % (55.6 / 50 = 1.11): the model's ratio must lie in that band."""
    p = StructureParams()
    assert p.mass_per_length == pytest.approx(100e3, rel=1e-12)  # [kg/m]
    car_per_length = VehicleParams().total_mass / p.participating_length  # 46 t / 25 m [kg/m]
    assert car_per_length == pytest.approx(1.8e3, abs=0.05e3)  # "1.8 t/m": printed to 0.1 t/m
    assert abs(p.mass / VehicleParams().total_mass / 50.0 - 1.0) <= 0.12

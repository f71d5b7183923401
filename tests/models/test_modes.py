"""Linear modes of the car (issue 16 item 3): the linear algebra on known systems, and the
modes of the 31-DOF car against free-decay runs of the time loop itself."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from models.modes import car_modes, critical_speed, modal_properties, state_matrix
from models.simulate import LATERAL_DOFS, car_accelerations, simulate
from models.vehicle import N_DOF, VehicleParams
from models.wheel_rail import WheelRailParams

V260 = 260.0 / 3.6
Y0 = 0.5e-3  # initial lateral offset of the free decays [m]


def test_two_dof_system_with_damping_has_its_known_modes():
    # m = diag(2, 1), k = [[3, -1], [-1, 1]] * 100, c = 0.01 k (Rayleigh): the eigenvectors of
    # k phi = w^2 m phi give w^2 = 50 and 200; zeta = 0.01 w / 2
    m = np.array([2.0, 1.0])
    k = 100.0 * np.array([[3.0, -1.0], [-1.0, 1.0]])
    c = 0.01 * k
    a = state_matrix(lambda q, v: -(k @ q + c @ v) / m, 2)
    got = modal_properties(a, m)
    assert len(got) == 2
    for (f, z, e, _), w2 in zip(got, (50.0, 200.0), strict=True):
        w = math.sqrt(w2)
        assert f == pytest.approx(w / (2.0 * math.pi), rel=1e-6)
        assert z == pytest.approx(0.005 * w, rel=1e-5)
        assert e.sum() == pytest.approx(1.0)
    # a real (overdamped) pair is not a mode
    over = state_matrix(lambda q, v: -(q + 10.0 * v), 1)
    assert modal_properties(over, np.ones(1)) == []


def _peak(sig: np.ndarray, dt: float) -> float:
    sig = sig - sig.mean()
    n = 16 * sig.size
    spec = np.abs(np.fft.rfft(sig * np.hanning(sig.size), n))
    return float(np.fft.rfftfreq(n, dt)[np.argmax(spec[1:]) + 1])


@pytest.fixture(scope="module")
def decay():
    # vehicle A shifted 0.5 mm sideways at t = 0 on a rigid straight track, 10 s at 260 km/h:
    # the body sways freely (linear dashpots: the linearisation's damper model)
    veh = VehicleParams(damper_model="linear")
    r = simulate(veh, WheelRailParams(), None, np.zeros(1001), 0.01, V260, histories=True,
                 initial_lateral_offset=Y0)
    return veh, r


def test_the_free_decay_of_the_kernel_rings_at_the_listed_mode(decay):
    veh, r = decay
    h = r.histories
    f_run = _peak(h["body_y"], h["time"][1] - h["time"][0])
    modes = car_modes(veh, WheelRailParams(), V260)
    lower = modes[0]
    assert lower.name == "body lower sway"
    f_damped = lower.frequency_hz * math.sqrt(1.0 - lower.damping_ratio**2)
    assert f_run == pytest.approx(f_damped, rel=0.02)


def test_the_linear_system_follows_the_kernel_from_the_same_start(decay):
    veh, r = decay
    a = state_matrix(car_accelerations(veh, WheelRailParams(), V260), N_DOF)
    x = np.zeros(2 * N_DOF)
    x[list(LATERAL_DOFS)] = Y0
    t = r.histories["time"]
    step = expm(a * (t[1] - t[0]))
    y = np.empty(t.size)
    for i in range(t.size):
        y[i] = x[0]
        x = step @ x
    y_run = r.histories["body_y"]
    assert np.sqrt(np.mean((y - y_run) ** 2)) < 0.01 * np.max(np.abs(y_run))


def test_the_car_is_at_rest_in_its_static_state_and_stable_at_260():
    acc = car_accelerations(VehicleParams(), WheelRailParams(), V260)
    assert np.max(np.abs(acc(np.zeros(N_DOF), np.zeros(N_DOF)))) < 1e-3  # [m/s^2, rad/s^2]
    modes = car_modes(VehicleParams(), WheelRailParams(), V260)
    names = [m.name for m in modes]
    for want in ("body lower sway", "body upper sway", "body bounce", "body pitch", "body yaw"):
        assert want in names
    assert all(m.damping_ratio > 0.0 for m in modes)
    assert critical_speed(VehicleParams(), WheelRailParams(), 100.0, v_min=60.0) is None

"""Vehicle assembly: masses, symmetry, and linear modes against hand formulas."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from models.params import ParameterError
from models.vehicle import DOF_NAMES, GRAVITY, N_DOF, VehicleParams, vehicle_model
from models.wheel_rail import WheelRailParams

WR = WheelRailParams()
A = VehicleParams()  # the calibrated vehicle A (tests/sweep/test_vehicle_configs.py checks that)
# variants for the hand formulas (the configured B and C are checked in tests/sweep)
VARIANTS = {
    "A": A,
    "heavy-soft": dataclasses.replace(A, body_mass=1.1 * A.body_mass, air_spring_kz=0.8 * A.air_spring_kz,
                                      air_spring_ky=0.7 * A.air_spring_ky),
    "high-cg-anti-roll": dataclasses.replace(A, body_cg_height=A.body_cg_height + 0.1, anti_roll_k=1.0e6),
}


def _freqs(k: np.ndarray, m: np.ndarray) -> np.ndarray:
    w2 = scipy.linalg.eigh(k, np.diag(m), eigvals_only=True)
    return np.sqrt(np.maximum(w2, 0.0)) / (2.0 * math.pi)


def test_dof_layout():
    assert N_DOF == 31 and len(DOF_NAMES) == 31
    assert DOF_NAMES[0] == "body.y" and DOF_NAMES[14] == "bogie1.psi"
    assert DOF_NAMES[15] == "wheelset0.y" and DOF_NAMES[30] == "wheelset3.psi"


def test_matrices_symmetric_and_rigid_modes_free():
    m = vehicle_model(VehicleParams(), WR)
    assert np.allclose(m.K, m.K.T) and np.allclose(m.C, m.C.T)
    # a rigid lateral translation of the whole car stretches no spring
    g = np.zeros(N_DOF)
    g[[0, 5, 10, 15, 19, 23, 27]] = 1.0
    assert np.allclose(m.K @ g, 0.0, atol=1e-6)
    assert m.wheelset_load * 4 == pytest.approx(VehicleParams().total_mass * GRAVITY)


def _hand_body_modes(v: VehicleParams) -> dict[str, float]:
    """Body modes on the air springs with bogies held (textbook formulas)."""
    mb = v.body_mass
    d = v.body_cg_height - v.air_spring_height
    kz, ky = v.air_spring_kz, v.air_spring_ky
    a, b2 = v.bogie_half_distance, v.air_spring_half_span
    f = {}
    f["bounce"] = math.sqrt(4.0 * kz / mb) / (2.0 * math.pi)
    k_pitch = 4.0 * kz * a**2 + 4.0 * ky * d**2 - mb * GRAVITY * d
    f["pitch"] = math.sqrt(k_pitch / v.body_iy) / (2.0 * math.pi)
    # sway: y and roll coupled through the height d of the air springs below the CG
    kyy = 4.0 * ky
    kyp = 4.0 * ky * d
    kpp = 4.0 * ky * d**2 + 4.0 * kz * b2**2 + 2.0 * v.anti_roll_k - mb * GRAVITY * d
    p = kyy / mb + kpp / v.body_ix
    q = (kyy * kpp - kyp**2) / (mb * v.body_ix)
    disc = math.sqrt(p * p / 4.0 - q)
    f["lower_sway"] = math.sqrt(p / 2.0 - disc) / (2.0 * math.pi)
    f["upper_sway"] = math.sqrt(p / 2.0 + disc) / (2.0 * math.pi)
    return f


@pytest.mark.parametrize("name", list(VARIANTS))
def test_body_modes_match_hand_calculation(name):
    v = VARIANTS[name]
    m = vehicle_model(v, WR)
    body = slice(0, 5)
    fr = _freqs(m.K[body, body], m.mass[body])
    hand = _hand_body_modes(v)
    # body-only eigenvalues (bogies held): lower sway, upper sway, bounce, pitch among them
    for key in ("lower_sway", "upper_sway", "bounce", "pitch"):
        assert np.min(np.abs(fr - hand[key])) / hand[key] < 1e-6, key


def test_vehicle_a_body_modes_in_plausible_ranges():
    """DESIGN §7: lower sway in the 0.5-0.8 Hz region, bounce about 1 Hz."""
    hand = _hand_body_modes(A)
    assert 0.3 < hand["lower_sway"] < 0.9
    assert 0.8 < hand["bounce"] < 1.5


def test_bounce_with_free_bogies_matches_series_springs():
    v = VehicleParams()
    m = vehicle_model(v, WR)
    sl = slice(0, 15)  # body and bogies, wheelsets held
    fr = _freqs(m.K[sl, sl], m.mass[sl])
    ks = 1.0 / (1.0 / (4.0 * v.air_spring_kz) + 1.0 / (8.0 * v.primary_kz))
    f_series = math.sqrt(ks / v.body_mass) / (2.0 * math.pi)  # bogie mass neglected
    assert np.min(np.abs(fr - f_series)) / f_series < 0.05


def test_stopper_rows_measure_relative_displacement():
    v = VehicleParams()
    m = vehicle_model(v, WR)
    names = list(m.stop_names)
    s = names.index("sec_lat0")
    q = np.zeros(N_DOF)
    q[0] = 0.01  # body moves 10 mm left, bogie stays
    d = sum(m.stop_coef[s, k] * q[m.stop_idx[s, k]] for k in range(6) if m.stop_idx[s, k] >= 0)
    assert d == pytest.approx(0.01)  # body relative to bogie
    assert len(names) == 18


def test_cg_rule_is_one_line():
    with pytest.raises(ParameterError, match=r"vehicle\.bogie_cg_height"):
        VehicleParams(bogie_cg_height=2.0)
    with pytest.raises(ParameterError, match=r"vehicle\.body_mass=-1"):
        VehicleParams(body_mass=-1.0)

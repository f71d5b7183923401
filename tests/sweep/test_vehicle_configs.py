"""The configured vehicles (conf/vehicle/*.yaml through the sweep config) and their defaults.

Moved from tests/models/test_vehicle.py and test_validation_vehicle.py: tests/models import only
the models layer, so what needs a composed config lives here.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import scipy.linalg

from models.vehicle import VehicleParams, vehicle_model
from models.wheel_rail import WheelRailParams
from sweep.engine.run import build


@functools.cache
def _configured(name: str):
    cfg = build([f"vehicle={name}", "preset=smoke", "study=differential"])[0]
    return cfg.vehicle, cfg.contact


@pytest.mark.parametrize(("name", "mass"), [("A", 46e3), ("B", 46e3), ("C", 49e3)])
def test_config_masses(name, mass):
    """Paper §2.3: 46 t for A and B, 49 t for C (including bogies and wheelsets)."""
    v, _ = _configured(name)
    assert v.total_mass == pytest.approx(mass, rel=0.005)
    assert v.name == name


def test_configs_differ():
    a, b, c = (_configured(n)[0] for n in "ABC")
    assert a != b and b != c and a != c


def test_defaults_are_the_calibrated_vehicle_a():
    """``VehicleParams()`` is the configured vehicle A, and the default contact the configured one
    (the models tests use the dataclass defaults as vehicle A)."""
    veh, wr = _configured("A")
    assert VehicleParams() == veh
    assert WheelRailParams() == wr


def test_calibrated_values_are_in_the_configs():
    """The calibration record (docs/validation-vehicle.md §0) kept these three values (issue 9:
    the rule's pick under the new contact is the assumed 2 MN/m, not the earlier 3.5 MN/m)."""
    veh, wr = _configured("A")
    assert veh.sec_lat_k == pytest.approx(2.0e6)
    assert veh.sec_lat_gap == pytest.approx(0.03)
    assert wr.rail_tilt_stiffness == pytest.approx(3.0e7)


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_configured_body_modes_in_plausible_ranges(name):
    """Body modes on the air springs (bogies held): lower sway in the 0.5-0.8 Hz region and
    bounce about 1 Hz (DESIGN §7); the hand formulas themselves are checked in tests/models."""
    v, wr = _configured(name)
    m = vehicle_model(v, wr)
    body = slice(0, 5)
    w2 = scipy.linalg.eigh(m.K[body, body], np.diag(m.mass[body]), eigvals_only=True)
    f = np.sqrt(np.maximum(w2, 0.0)) / (2.0 * math.pi)
    assert 0.3 < f.min() < 0.9  # lower sway
    assert np.any((f > 0.8) & (f < 1.5))  # bounce

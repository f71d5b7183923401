"""Fixtures of the models tests: the shared vehicle runs (models only, see tests/conftest.py).

Settings of ``workflows/validate_vehicle.py``: vehicle A = ``VehicleParams()`` with the default
contact ``WheelRailParams()`` (both the calibrated configs, checked in
tests/sweep/test_vehicle_configs.py), linear structure feq = 10 Hz, 260 km/h, tapered sine
3 + 5 + 3 cycles at input dt 0.01 s; kinks on a rigid track, first kink 15 m ahead, 100 m run
past it.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.excitation import SineWaveParams, sine_wave
from models.simulate import simulate
from models.structure import StructureParams
from models.track import TrackParams
from models.units import KMH_TO_M_S
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams

STIFF = StructureParams(khy="linear", feq=10.0)  # the near-rigid structure of the sine runs
V260 = 260.0 * KMH_TO_M_S  # speed of the sine runs [m/s]


def _sine_run(freq: float, amp: float, wheel_rail: WheelRailParams | None = None):
    """Vehicle A at 260 km/h on the stiff structure under a tapered sine [Hz], [m/s^2]."""
    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=amp, dt=0.01))
    return simulate(VehicleParams(), wheel_rail or WheelRailParams(), STIFF, ag, 0.01, V260)


def _kink_run(theta_mrad: float, speed_kmh: float):
    """Vehicle A crossing one kink of ``theta_mrad`` [mrad] at ``speed_kmh`` [km/h]."""
    v = speed_kmh * KMH_TO_M_S
    tp = TrackParams(shape="single", angle_mrad=theta_mrad, boundary_position=15.0)
    n = int((15.0 + 100.0) / v / 0.01) + 1
    return simulate(VehicleParams(), WheelRailParams(), None, np.zeros(n), 0.01, v, tp)


@pytest.fixture(scope="session")
def sine_run():
    """``(freq [Hz], amp [m/s^2], wheel_rail=None) -> Result``: vehicle A at 260 km/h
    on the stiff structure (linear, feq = 10 Hz) under a tapered sine, input dt 0.01 s."""
    return _sine_run


@pytest.fixture(scope="session")
def kink_run():
    """``(theta_mrad, speed_kmh) -> Result``: vehicle A crossing one kink on a rigid
    track, 15 m ahead, running 100 m past it."""
    return _kink_run

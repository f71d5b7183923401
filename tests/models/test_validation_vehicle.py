"""Regression locks on the calibrated vehicle limits (docs/validation-vehicle.md).

The full studies live in workflows/validate_vehicle.py; these few runs catch kernel or config
changes that shift the limits the validation page reports. Amplitudes are ~0.65-0.75x and
~1.3x the recorded limits (vehicle A from conf/vehicle/A.yaml, contact conf/contact/default.yaml,
linear structure feq = 10 Hz, 260 km/h, tapered sine 3+5+3 cycles): far enough from the limit
that a change of one ladder step does not trip them, close enough that a real shift does.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.excitation import SineWaveParams, sine_wave
from models.simulate import simulate
from models.structure import StructureParams
from models.track import TrackParams

STIFF = StructureParams(khy="linear", feq=10.0)
V260 = 260.0 / 3.6


@pytest.fixture(scope="module")
def vehicle_a():
    from sweep.config import compose

    c = compose(["vehicle=A"])
    return c.vehicle, c.contact


def _sine(veh, wr, freq, amp):
    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=amp, dt=0.01))
    return simulate(veh, wr, STIFF, ag, 0.01, V260)


def _kink(veh, wr, theta_mrad, speed_kmh):
    v = speed_kmh / 3.6
    tp = TrackParams(shape="single", angle_mrad=theta_mrad, boundary_position=15.0)
    n = int((15.0 + 100.0) / v / 0.01) + 1
    return simulate(veh, wr, None, np.zeros(n), 0.01, v, tp)


def test_calibrated_values_are_in_the_configs(vehicle_a):
    veh, wr = vehicle_a
    assert veh.sec_lat_k == pytest.approx(3.5e6)
    assert veh.sec_lat_gap == pytest.approx(0.03)
    assert wr.rail_tilt_stiffness == pytest.approx(3.0e7)


@pytest.mark.parametrize(
    "freq, safe, derails",
    [
        (0.5, 1.6, 3.1),  # limit 2.375 m/s^2 (Eq. (2): 3.56)
        (1.0, 2.8, 5.2),  # limit 4.0 (Eq. (2): 5.23)
        (2.0, 7.0, 12.0),  # limit 10.125 (Eq. (2): 6.90)
    ],
)
def test_sine_limit_of_vehicle_a_on_a_stiff_structure(vehicle_a, freq, safe, derails):
    veh, wr = vehicle_a
    lo = _sine(veh, wr, freq, safe)
    hi = _sine(veh, wr, freq, derails)
    assert lo.status == "ok" and not lo.derailed
    assert hi.derailed and hi.max_lateral >= 0.07
    assert hi.psa == pytest.approx(derails, rel=0.12)  # near-rigid: top PSA ~ input amplitude


@pytest.mark.parametrize(
    "speed_kmh, safe, derails",
    [
        (260.0, (10.0, 14.0, 18.0), (24.0, 28.0)),  # theta_lim 23.75 mrad; 4700/V = 18.1
        (360.0, (8.0, 10.0, 14.0), (18.0, 20.0)),  # theta_lim 16.25 mrad; 4700/V = 13.1
    ],
)
def test_kink_limit_of_vehicle_a_near_4700_over_v(vehicle_a, speed_kmh, safe, derails):
    veh, wr = vehicle_a
    for th in safe:
        assert not _kink(veh, wr, th, speed_kmh).derailed, th
    for th in derails:
        assert _kink(veh, wr, th, speed_kmh).derailed, th


def test_sine_limit_does_not_hinge_on_the_flange_root_radius(vehicle_a):
    """A 10 mm throat fillet (vs 15 mm) used to halve every limit (1 Hz: 4.0 -> 1.9 m/s^2): the
    rail solve diverged at the tread -> flange contact jump. Now the 1 Hz lock holds for both."""
    import dataclasses

    veh, wr = vehicle_a
    wr10 = dataclasses.replace(wr, flange_root_radius=0.010)
    assert not _sine(veh, wr10, 1.0, 2.8).derailed
    assert _sine(veh, wr10, 1.0, 5.2).derailed

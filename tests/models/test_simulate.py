"""The coupled time loop: rest, derailment by shaking and by kinks, API, convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.excitation import SineWaveParams, sine_wave
from models.params import ParameterError
from models.simulate import Result, simulate, warmup
from models.structure import StructureParams
from models.track import TrackParams
from models.vehicle import GRAVITY, VehicleParams
from models.wheel_rail import WheelRailParams

V260 = 260.0 / 3.6
VEH = VehicleParams()
WR = WheelRailParams()
STIFF = StructureParams(khy="linear", feq=10.0)


def _sine(freq: float, amp: float) -> np.ndarray:
    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=amp, front_cycles=2,
                                     main_cycles=3, rear_cycles=1, dt=0.01, tail=0.5))
    return ag


def test_warmup_and_scalars():
    warmup()
    r = simulate(VEH, WR, STIFF, np.zeros(11), 0.01, V260)
    assert isinstance(r, Result)
    keys = set(r.scalars())
    assert {"derailed", "t_derail", "max_lateral", "max_lift", "psa", "psa_rel", "psv", "psd",
            "si", "fs", "teq_prime", "residual", "duration", "n_steps", "wall_time", "status",
            "reason", "derail_wheelset", "x_derail"} == keys
    assert r.status == "ok" and r.duration == pytest.approx(0.1)


@pytest.mark.parametrize("structure", [None, STIFF])
def test_at_rest_loads_sum_to_weight_and_no_drift(structure):
    r = simulate(VEH, WR, structure, np.zeros(201), 0.01, V260, histories=True)
    h = r.histories
    weight = VEH.total_mass * GRAVITY
    assert np.all(np.abs(h["P"].sum(axis=1) / weight - 1.0) < 0.005)
    assert np.max(np.abs(h["lateral"])) < 1e-9
    assert np.max(np.abs(h["body_y"])) < 1e-9 and np.max(np.abs(h["body_z"])) < 1e-9
    assert r.max_lift < 1e-9 and not r.derailed


def test_loads_follow_weight_after_a_shake():
    """Quasi-static wheel loads return to the weight after the input ends."""
    r = simulate(VEH, WR, STIFF, _sine(1.0, 1.0), 0.01, V260, t_end=10.0, histories=True)
    weight = VEH.total_mass * GRAVITY
    tail = r.histories["P"][-50:].sum(axis=1)
    assert np.all(np.abs(tail / weight - 1.0) < 0.005)


def test_sine_far_above_the_limit_derails_far_below_does_not():
    hi = simulate(VEH, WR, STIFF, _sine(1.0, 10.0), 0.01, V260, histories=True)
    lo = simulate(VEH, WR, STIFF, _sine(1.0, 1.0), 0.01, V260)
    assert hi.derailed and math.isfinite(hi.t_derail)
    assert hi.max_lateral >= 0.07
    assert not lo.derailed and math.isnan(lo.t_derail) and lo.max_lateral < 0.02
    # the structure keeps going to the end of the input after the car derails
    assert hi.duration == pytest.approx(lo.duration)
    h = hi.histories
    after = h["time"] > hi.t_derail + 0.02
    assert np.all(np.isnan(h["lateral"][after])) and np.all(np.isfinite(h["structure_acc"]))
    assert hi.psa == pytest.approx(np.max(np.abs(h["structure_acc"])))
    assert hi.psa == pytest.approx(10.0, rel=0.1)  # stiff structure: top ~ ground


def _kink(theta_mrad: float, speed: float):
    tp = TrackParams(shape="single", angle_mrad=theta_mrad, boundary_position=15.0)
    t = (15.0 + 40.0) / speed
    return simulate(VEH, WR, None, np.zeros(int(t / 0.01) + 1), 0.01, speed, tp)


def test_kink_big_angle_derails_tiny_does_not():
    assert _kink(40.0, V260).derailed
    small = _kink(2.0, V260)
    assert not small.derailed and small.max_lateral < 0.015
    assert math.isnan(small.psa)  # no structure, no indices


def test_derailment_threshold_is_the_contact_key():
    """``contact.derailment_displacement`` is where a run stops: a lower threshold stops the same
    derailing kink run earlier, at the first step past it; a safe run does not see it."""
    tp = TrackParams(shape="single", angle_mrad=40.0, boundary_position=15.0)
    ag = np.zeros(int(55.0 / V260 / 0.01) + 1)
    ref = simulate(VEH, WR, None, ag, 0.01, V260, tp)
    low = simulate(VEH, WheelRailParams(derailment_displacement=0.05), None, ag, 0.01, V260, tp)
    assert ref.derailed and low.derailed
    assert low.t_derail < ref.t_derail and low.n_steps < ref.n_steps
    assert 0.05 < low.max_lateral < 0.07 <= ref.max_lateral
    assert low.derail_wheelset == ref.derail_wheelset
    safe = TrackParams(shape="single", angle_mrad=2.0, boundary_position=15.0)
    a = simulate(VEH, WR, None, ag, 0.01, V260, safe)
    b = simulate(VEH, WheelRailParams(derailment_displacement=0.05), None, ag, 0.01, V260, safe)
    assert not a.derailed and a.max_lateral == b.max_lateral and a.n_steps == b.n_steps


def test_derailment_threshold_must_lie_inside_the_contact_table():
    with pytest.raises(ParameterError, match=r"^contact\.derailment_displacement=0\.1: must be "
                       r"below contact\.table_range=0\.095 m") as err:
        WheelRailParams(derailment_displacement=0.1)
    assert "\n" not in str(err.value)
    assert WheelRailParams(derailment_displacement=0.1, table_range=0.12).table_range == 0.12


def test_long_run_after_a_single_kink_follows_the_track():
    """After a single kink the track heads off at theta: 25 s at 260 km/h puts it ~30 m sideways.

    A car that follows it must stay 'ok' (this was once mistaken for a numerical blow-up).
    """
    track = TrackParams(shape="single", angle_mrad=15.0, boundary_position=30.0)
    r = simulate(VEH, WR, STIFF, np.zeros(2501), 0.01, V260, track)
    assert r.status == "ok", r.reason
    assert not r.derailed and r.duration == pytest.approx(25.0)


def test_halving_dt_keeps_the_outcome():
    ag = _sine(1.0, 6.0)
    a = simulate(VEH, WR, STIFF, ag, 0.01, V260)
    b = simulate(VEH, WR, STIFF, ag, 0.01, V260, dt=1.25e-4)
    assert a.derailed and b.derailed
    assert abs(a.t_derail - b.t_derail) < 0.1


def test_unstable_run_reports_instead_of_raising():
    # a yaw damper far too strong for its bogie and a coarse step: explicit blow-up
    veh = VehicleParams(bogie_iz=10.0, yaw_damper_c=1e7)
    r = simulate(veh, WR, STIFF, _sine(1.0, 0.5), 0.01, V260, dt=0.002)
    assert r.status == "unstable" and "absurd" in r.reason
    assert not r.derailed and math.isnan(r.psa)
    ok = simulate(VEH, WR, STIFF, _sine(1.0, 0.5), 0.01, V260, dt=0.001)
    assert ok.status == "ok"


def test_bad_arguments_raise_one_line():
    with pytest.raises(ValueError, match="speed"):
        simulate(VEH, WR, STIFF, np.zeros(5), 0.01, -1.0)
    with pytest.raises(ValueError, match="dt_input"):
        simulate(VEH, WR, STIFF, np.zeros(5), 0.0, 10.0)
    with pytest.raises(ValueError, match="ground_acc"):
        simulate(VEH, WR, STIFF, np.array([0.0, np.nan]), 0.01, 10.0)


@pytest.mark.parametrize("theta_mrad", [25.0, 40.0])
def test_a_violent_flange_impact_is_a_derailment_not_a_blow_up(theta_mrad, kink_run):
    """A kink far above the limit at 420 km/h slams the flange into the rail; the run must end
    as a derailment. (A first rail-deflection bound of 3 cm for 'absurd' states flagged these
    real impacts as unstable; the bound is 0.25 m, below the spurious root of 0.3 m it guards.)"""
    r = kink_run(theta_mrad, 420.0)
    assert r.status == "ok", r.reason
    assert r.derailed and r.max_lateral >= 0.07

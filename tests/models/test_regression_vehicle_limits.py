"""Regression locks: vehicle A's stored derailment limits, to the bisection step.

Not validation (that is ``test_validation_vehicle.py``): these lock *our own* numbers so that a
kernel, contact or parameter change that moves a limit is seen at once. Source of every stored
value: ``docs/validation-vehicle.json`` (``studies.sine`` / ``studies.kink``, vehicle A, written
by ``python workflows/validate_vehicle.py``; tables in docs/validation-vehicle.md §1-2), whose
limit search bisects to 1/8 of the ladder step: 0.125 m/s^2 (sine), 0.25 mrad (kink). Each lock
runs the stored ``last_safe`` (must stay on the rails) and the stored ``limit`` (must derail), so
a shift of one bisection step trips it.

Issue 16 (the `default` creep law, FASTSIM tabulated, and the rail-solve step cap) moved the
stored limits; the values below are the record rewritten by the workflow after it. Where a
stored limit or its last safe step is round-off sensitive, the lock takes the nearest
amplitudes whose outcome is robust.

Portability (issues 20 and 16): every amplitude below gave the same outcome in 18 runs: speed x
(1 + e) for e = 0, +-1e-10, +-3e-10, +-1e-9, +-3e-9, each with glibc's default maths and with its
non-FMA code paths (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-AVX512F``), on AMD EPYC
(znver3). The same check ruled out, with the default law: the 1 Hz last safe step 4.125 m/s^2
(derails in 1 of 9 and 2 of 9 runs; also with the 10 mm fillet), the 360 km/h kink at 15.0 mrad
(derails in 4 of 9) and 15.5 mrad (8 of 9). CI reruns this file with the generic target and the
non-FMA maths (.ci/run). The ensemble members of issue 9 item 5 are the real answer to that
sensitivity.
Settings as in the workflow (the ``sine_run`` and ``kink_run`` fixtures of
tests/models/conftest.py).

If a lock trips on purpose (a model change), rerun the workflow, update the docs and the numbers
here together.
"""

from __future__ import annotations

import dataclasses

import pytest

from models.wheel_rail import WheelRailParams


@pytest.mark.parametrize(
    ("freq", "safe", "derails"),
    [
        (0.5, 2.125, 2.25),  # docs/validation-vehicle.json studies.sine, A, 0.5 Hz
        (1.0, 4.0, 4.5),  # ... 1.0 Hz: stored 4.25, last safe 4.125 (round-off sensitive)
        (2.0, 6.0, 7.0),  # ... 2.0 Hz: stored 6.375, last safe 6.25
    ],
)
def test_regression_sine_limit_of_vehicle_a(freq, safe, derails, sine_run):
    lo = sine_run(freq, safe)
    hi = sine_run(freq, derails)
    assert lo.status == "ok" and not lo.derailed, f"{freq} Hz: {safe} m/s^2 now derails"
    assert hi.status == "ok" and hi.derailed, f"{freq} Hz: {derails} m/s^2 now stays on the rails"
    assert hi.max_lateral >= 0.07  # the derailment criterion, |u| >= 70 mm


@pytest.mark.parametrize(
    ("speed_kmh", "safe", "derails"),
    [
        (360.0, 14.25, 16.0),  # docs/validation-vehicle.json studies.kink, A, 360 km/h: stored
        # 14.5 (15.0 and 15.5 derail in only some of the perturbed runs)
        (260.0, 22.75, 23.0),  # ... 260 km/h
    ],
)
def test_regression_kink_limit_of_vehicle_a(speed_kmh, safe, derails, kink_run):
    assert not kink_run(safe, speed_kmh).derailed, f"{speed_kmh} km/h: {safe} mrad now derails"
    assert kink_run(derails, speed_kmh).derailed, f"{speed_kmh} km/h: {derails} mrad now safe"


def test_regression_sine_limit_with_a_10mm_flange_root(sine_run):
    """A 10 mm throat fillet (vs 15 mm) once halved every limit (1 Hz: 4.0 -> 1.9 m/s^2) through
    a diverging rail solve. Issue 16: 1 Hz limit as with 15 mm, last safe 4.125 round-off
    sensitive, so locked at 4.0 (safe) and 4.5 (derails). On the default jis60 rail the throat
    is not reached before derailment here (issue 20: the same derailment times as the 15 mm
    fillet); the lock still guards the rail solve against the old divergence."""
    wr10 = dataclasses.replace(WheelRailParams(), flange_root_radius=0.010)
    assert not sine_run(1.0, 4.0, wr10).derailed
    assert sine_run(1.0, 4.5, wr10).derailed

"""A cheap analytic stand-in for ``models.simulate.simulate`` (sweep-engine tests only).

Derails when an intensity measure passes a threshold, with a deterministic non-monotone pocket
just below it (an isolated derailing step one safe step under the steady range, as the real model
shows near the limit), fails (raises) or reports ``unstable`` for marked inputs.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

FAIL_FEQ = 1.7  # structure.feq [Hz] whose cases raise
UNSTABLE_FEQ = 2.3  # structure.feq [Hz] whose cases are unstable


def simulate(vehicle, wheel_rail, structure, ground_acc, dt_input, speed, track=None, *, dt=None,
             t_end=None, histories=False):
    pga = float(np.max(np.abs(ground_acc))) if len(ground_acc) else 0.0
    angle = 0.0 if track is None else float(track.angle_mrad)
    feq = 1.0 if structure is None else float(structure.feq)
    if math.isclose(feq, FAIL_FEQ):
        raise RuntimeError("surrogate failure for the tests")
    status = "unstable" if math.isclose(feq, UNSTABLE_FEQ) else "ok"
    # intensity: a resonance-shaped vibration part and a speed x angle part
    x = pga * (1.0 + 1.0 / (1.0 + (feq - 1.0) ** 2)) / 6.0 + angle * speed / 2000.0
    derailed = x > 1.0 or 0.75 < x < 0.85  # the pocket: derails, then 1-2 safe steps above
    return SimpleNamespace(
        derailed=derailed and status == "ok", t_derail=1.0 if derailed else math.nan,
        max_lateral=0.07 * min(x, 1.5), max_lift=0.01 * x, psa=pga * 1.1, psa_rel=pga * 0.2,
        psv=pga / 10, psd=pga / 100, si=pga / 8, fs=feq, teq_prime=1.0 / feq, residual=0.0,
        status=status, reason="surrogate blow-up" if status != "ok" else "")


def warmup():
    pass

"""Validation of vehicle A's derailment limits against the paper (independent references).

Regression locks on our own stored limits are in ``test_regression_vehicle_limits.py``; here the
reference is Tokunaga et al. (2021), and each tolerance says where it comes from. Settings as
there: vehicle A = ``VehicleParams()``, default contact, 260 km/h unless said, linear structure
feq = 10 Hz (near-rigid: top PSA ~ input amplitude, T'eq ~ 1/f), tapered sine 3 + 5 + 3 cycles.

Where the model is known to differ from the paper (sine 0.5-0.75 Hz: 15-50 % below Eq. (2);
1.5-2.0 Hz: 40-70 % above, docs/validation-vehicle.md §1 explains both) there is no test that
pretends otherwise; the validation band is the one the paper and this set-up share.
"""

from __future__ import annotations

import pytest


def eq2(period: float) -> float:
    """Paper Eq. (2): alpha_lim [m/s^2] at the predominant period T'eq [s]."""
    if period < 0.4:
        return 7.22
    if period < 1.5:
        return 8.56 - 3.33 * period
    if period < 2.0:
        return 3.56
    return 1.48 + 1.04 * period


# Eq. (2) is the "almost lower limit" of the paper's seismic cases; their PSA at the limit
# scatters with a coefficient of variation of 10-20 % for 0.5 < fs < 1.6 Hz (paper §3.1), and a
# 5-cycle resonant sine is harsher than the waves behind the fit (docs/validation-vehicle.md,
# "Reading Eq. (2)"). So the sine limit near T = 1 s must lie within 25 % below (about two
# coefficients of variation at the middle of that range) to 20 % above Eq. (2).
EQ2_BELOW, EQ2_ABOVE = 0.25, 0.20


@pytest.mark.parametrize("freq", [1.0, 1.25])
def test_sine_limit_near_1s_within_the_scatter_of_eq2(freq, sine_run):
    ref = eq2(1.0 / freq)
    lo = sine_run(freq, (1.0 - EQ2_BELOW) * ref)
    hi = sine_run(freq, (1.0 + EQ2_ABOVE) * ref)
    assert lo.status == "ok" and not lo.derailed, f"{freq} Hz derails {EQ2_BELOW:.0%} below Eq. (2)"
    assert hi.derailed, f"{freq} Hz does not derail {EQ2_ABOVE:.0%} above Eq. (2) = {ref:.2f} m/s^2"
    assert hi.psa == pytest.approx((1.0 + EQ2_ABOVE) * ref, rel=0.12)  # near-rigid: PSA ~ input


# Paper §3.2 / Fig. 8: theta_lim0 = 4700 / V [mrad, km/h] is the lower bound over the vehicle
# types, and "theta_lim varies about 10 mrad due to the influence of vehicle type". So a kink at
# 4700/V must not derail, and one 10 mrad above it must.
KINK_SPREAD_MRAD = 10.0


@pytest.mark.parametrize("speed_kmh", [260.0, 360.0])
def test_kink_limit_between_4700_over_v_and_the_vehicle_spread(speed_kmh, kink_run):
    bound = 4700.0 / speed_kmh
    assert not kink_run(bound, speed_kmh).derailed, f"derails at the paper's lower bound {bound:.1f}"
    assert kink_run(bound + KINK_SPREAD_MRAD, speed_kmh).derailed

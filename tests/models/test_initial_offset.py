"""``simulate(initial_lateral_offset=...)``: a rigid lateral shift of the car at t = 0."""

import numpy as np
import pytest

from models.simulate import simulate
from models.track import TrackParams
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams

ARGS = (VehicleParams(), WheelRailParams(), None, np.zeros(301), 0.01, 72.2,
        TrackParams(shape="single", angle_mrad=15.0, boundary_position=30.0))


def test_zero_offset_is_the_default_path():
    a = simulate(*ARGS, histories=True)
    b = simulate(*ARGS, histories=True, initial_lateral_offset=0.0)
    for k in ("derailed", "t_derail", "max_lateral", "max_lift", "n_steps", "status"):
        assert getattr(a, k) == getattr(b, k) or (np.isnan(a.t_derail) and k == "t_derail"), k
    for k in a.histories:
        np.testing.assert_array_equal(a.histories[k], b.histories[k], err_msg=k)


@pytest.mark.parametrize("offset", [0.5e-3, -0.3e-3])
def test_offset_shifts_the_whole_car_at_rest(offset):
    a = simulate(*ARGS, histories=True)
    r = simulate(*ARGS, histories=True, initial_lateral_offset=offset)
    h = r.histories
    # every wheelset is displaced by the offset against the rails, the body by the same amount
    np.testing.assert_allclose(h["lateral"][0], offset, rtol=0, atol=1e-12)
    assert h["body_y"][0] == pytest.approx(offset, abs=1e-12)
    assert h["body_roll"][0] == 0.0  # a shift, not a roll
    # before the kink (0.01-0.2 s) the car moves under the wheel-rail forces by no more than
    # the offset's scale; afterwards the runs differ
    d = abs(h["lateral"][1:20] - a.histories["lateral"][1:20])
    assert 0.0 < d.max() < 2.0 * abs(offset)
    assert r.max_lateral != a.max_lateral


@pytest.mark.parametrize("bad", [0.02, -0.011, float("nan")])
def test_offset_out_of_range(bad):
    with pytest.raises(ValueError, match=r"initial_lateral_offset=.* m is out of range"):
        simulate(*ARGS, initial_lateral_offset=bad)

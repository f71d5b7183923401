"""Checks of the beam-on-elastic-foundation track irregularity (models.track, paper Fig. 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models._jit import kernel
from models.params import ParameterError
from models.track import TrackParams, irregularity, kinks, lookup, track_table


def params(shape: str, angle_mrad: float = 10.0, **kw) -> TrackParams:
    return TrackParams(shape=shape, angle_mrad=angle_mrad, **kw)


def test_beta_matches_the_paper():
    p = TrackParams()
    assert p.beta == pytest.approx(3.29, abs=0.005)  # (4.8e8 / (4 * 1.02e6))^(1/4) = 3.2934
    assert params("single", 7.5).angle == pytest.approx(7.5e-3)


def test_single_kink_is_c2_continuous_at_the_boundary():
    """y, y' (and y'') of the two branches meet at x = xb: theta/(4b), theta/2, theta b/2."""
    p = params("single", 10.0, boundary_position=50.0)
    th, b = p.angle, p.beta
    eps = 1e-7
    x = np.array([50.0 - eps, 50.0, 50.0 + eps])
    y, d = irregularity(p, x)
    np.testing.assert_allclose(y, th / (4 * b), rtol=1e-6)
    np.testing.assert_allclose(d, th / 2, rtol=1e-6)
    # curvature from finite differences of the slope on each side
    h = 1e-4
    _, dl = irregularity(p, np.array([50.0 - h, 50.0]))
    _, dr = irregularity(p, np.array([50.0, 50.0 + h]))
    np.testing.assert_allclose((dl[1] - dl[0]) / h, th * b / 2, rtol=1e-3)
    np.testing.assert_allclose((dr[1] - dr[0]) / h, th * b / 2, rtol=1e-3)


def test_slope_is_the_derivative_of_the_offset():
    p = params("folding", 20.0, span=10.0, boundary_position=30.0)
    x = np.linspace(20.0, 60.0, 40001)
    y, d = irregularity(p, x)
    np.testing.assert_allclose(np.gradient(y, x), d, atol=1e-6 * p.angle)


def test_single_asymptotes():
    p = params("single", 10.0, boundary_position=100.0)
    th = p.angle
    before = np.linspace(0.0, 95.0, 200)  # > 15 / beta before the kink
    after = np.linspace(105.0, 400.0, 200)
    y, d = irregularity(p, before)
    assert np.max(np.abs(y)) < 1e-8 * th and np.max(np.abs(d)) < 1e-7 * th
    y, d = irregularity(p, after)
    np.testing.assert_allclose(y, th * (after - 100.0), rtol=0, atol=1e-9)
    np.testing.assert_allclose(d, th, atol=1e-9)


def test_far_field_overflow_free():
    p = params("single", 100.0, boundary_position=0.0)
    x = np.array([-1e5, -1e3, 0.0, 1e3, 1e5])
    with np.errstate(over="raise", invalid="raise"):  # underflow to 0 is fine
        y, d = irregularity(p, x)
    assert np.all(np.isfinite(y)) and y[0] == 0.0 and y[-1] == pytest.approx(0.1 * 1e5)


def test_superposition_symmetry():
    """The folding tent is mirror-symmetric about its apex; single kinks superpose."""
    p = params("folding", 15.0, span=10.0, boundary_position=100.0)
    apex = 110.0
    s = np.linspace(0.0, 40.0, 801)
    y_r, d_r = irregularity(p, apex + s)
    y_l, d_l = irregularity(p, apex - s)
    np.testing.assert_allclose(y_r, y_l, atol=1e-12)
    np.testing.assert_allclose(d_r, -d_l, atol=1e-12)
    # folding == sum of its three single kinks; parallel is antisymmetric about mid-span
    x = np.linspace(80.0, 140.0, 601)
    total = np.zeros_like(x)
    for xk, thk in kinks(p):
        one = params("single", abs(thk) * 1e3, boundary_position=xk)
        total += math.copysign(1.0, thk) * irregularity(one, x)[0]
    np.testing.assert_allclose(irregularity(p, x)[0], total, atol=1e-15)
    q = params("parallel", 15.0, span=10.0, boundary_position=100.0)
    off = q.angle * 10.0
    y_a, _ = irregularity(q, 105.0 + s)
    y_b, _ = irregularity(q, 105.0 - s)
    np.testing.assert_allclose(y_a - off / 2, -(y_b - off / 2), atol=1e-12)


def test_parallel_offset_far_after():
    p = params("parallel", 8.0, span=30.0, boundary_position=100.0)
    y, d = irregularity(p, np.linspace(140.0, 500.0, 100))
    np.testing.assert_allclose(y, p.angle * 30.0, atol=1e-12)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    y, _ = irregularity(p, np.linspace(0.0, 90.0, 100))
    assert np.max(np.abs(y)) < 1e-12


def test_folding_returns_to_zero_slope_and_offset_far_after():
    p = params("folding", 12.0, span=10.0, boundary_position=100.0)
    y, d = irregularity(p, np.linspace(130.0, 600.0, 100))
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    np.testing.assert_allclose(y, 0.0, atol=1e-12)
    y_apex, d_apex = irregularity(p, np.array([110.0]))
    # apex theta Lb / 2, less the local rounding of the -theta kink: -theta/(4 beta)
    np.testing.assert_allclose(y_apex, p.angle * 5.0 - p.angle / (4 * p.beta), rtol=1e-6)
    np.testing.assert_allclose(d_apex, 0.0, atol=1e-12)


def test_straight_and_zero_angle_are_flat():
    x = np.linspace(0, 300, 50)
    for p in (params("straight", 10.0), params("folding", 0.0)):
        y, d = irregularity(p, x)
        assert not np.any(y) and not np.any(d)


@kernel
def _lookup_many(xs, x0, dx, table, out):
    for i in range(xs.shape[0]):
        out[i] = lookup(xs[i], x0, dx, table)


def test_lookup_matches_numpy_interp_and_holds_the_ends():
    p = params("parallel", 10.0, span=10.0, boundary_position=20.0)
    x0, dx, y_tab, d_tab = track_table(p, 0.0, 60.0, dx=0.05)
    grid = x0 + dx * np.arange(y_tab.size)
    assert grid[-1] >= 60.0 - 1e-12 and y_tab.size == 1201
    xs = np.concatenate([np.linspace(-5.0, 70.0, 3001), grid[:5], [grid[-1]]])
    for tab in (y_tab, d_tab):
        out = np.empty_like(xs)
        _lookup_many(xs, x0, dx, tab, out)
        np.testing.assert_allclose(out, np.interp(xs, grid, tab), rtol=0, atol=1e-15)
    # interpolation error bound theta beta dx^2 / 16
    xs = np.linspace(0.0, 60.0, 7777)
    out = np.empty_like(xs)
    _lookup_many(xs, x0, dx, y_tab, out)
    exact, _ = irregularity(p, xs)
    assert np.max(np.abs(out - exact)) < p.angle * p.beta * dx**2 / 16 * 1.01


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"shape": "zigzag"}, r"^track\.shape='zigzag': valid shapes are"),
        ({"angle_mrad": 150.0}, r"^track\.angle_mrad=150\.0 mrad is out of range; .*\[0, 100\]"),
        ({"span": 0.0}, r"^track\.span=0\.0 m is out of range; valid range is \(0, 200\] m"),
        ({"foundation_modulus": -1.0}, r"^track\.foundation_modulus=-1\.0 N/m\^2"),
        ({"boundary_position": math.inf}, r"^track\.boundary_position=inf"),
    ],
)
def test_bad_parameters_raise_one_line(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern) as err:
        TrackParams(**kwargs)
    assert "\n" not in str(err.value)


def test_bad_table_arguments():
    p = params("single")
    with pytest.raises(ValueError, match="dx="):
        track_table(p, 0.0, 10.0, dx=0.0)
    with pytest.raises(ValueError, match="x_start"):
        track_table(p, 10.0, 0.0)

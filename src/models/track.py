"""Differential displacement at structure boundaries as a lateral track irregularity.

Paper [R1] Fig. 3. An angular rotation theta of the track at a structure boundary is
smoothed by the rail acting as a beam on an elastic foundation (Hetenyi [R29]), with relative
stiffness beta = (k / (4 EI))^(1/4). For one kink at x = xb (the paper's Lc, measured so that the
kink sits at xb), with s = x - xb:

    s <= 0:  y = theta/(4 beta) e^{ beta s} [cos(beta s) + sin(beta s)]
    s >= 0:  y = theta/(4 beta) e^{-beta s} [cos(beta s) - sin(beta s)] + theta s

Both branches give y = theta/(4 beta), y' = theta/2 and y'' = theta beta / 2 at s = 0, so the
shape is C2 (continuous curvature; the buffer "smooths the discontinuity of curvature"). Far
before the kink y -> 0; far after it y -> theta s: the rail follows a straight line that has
turned by theta. Several kinks superpose (the formula is linear in theta).

Sign convention: x runs along the track in the running direction [m]; y is the lateral
offset of the track centre line in the vehicle's +y direction [m]; a kink +theta increases the
slope dy/dx by theta [rad].

Shapes (first kink at xb, span Lb):

* ``straight``: no irregularity.
* ``single``: +theta at xb. The offset keeps growing as theta (x - xb); to the vehicle it is a
  kink in a straight line, so the table built by :func:`track_table` must cover the whole run.
* ``parallel``: +theta at xb, -theta at xb + Lb: a lateral offset theta Lb after the second
  kink (a girder of span Lb moved sideways, ends rotated by theta relative to its neighbours).
* ``folding``: +theta/2 at xb, -theta at xb + Lb, +theta/2 at xb + 2 Lb (the paper's
  theta/2, theta, theta/2 pattern): a "tent" with apex theta Lb / 2 at xb + Lb that returns to
  zero offset and slope after xb + 2 Lb, i.e. two spans folding about their common joint. The
  end kinks carry half the angle because each end is shared with an undeformed neighbour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models._jit import inline_kernel
from models.params import Validated, quantity

__all__ = ["SHAPES", "TrackParams", "curvature", "irregularity", "kinks", "lookup", "track_table"]

SHAPES = ("straight", "single", "parallel", "folding")


@dataclass(frozen=True)
class TrackParams(Validated):
    """Lateral track irregularity from an angular rotation at a structure boundary.

    ``angle_mrad`` is kept in mrad because that is how the CLI and the paper (Fig. 8) quote
    it; physics code uses :attr:`angle` [rad].

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 3 (k = 480 N/mm^2, EI = 1.02 MN m^2, shapes).
    [R29] Hetenyi (beam on an elastic foundation).

    Examples
    --------
    >>> p = TrackParams(shape="single", angle_mrad=5.0)
    >>> p.angle, round(p.beta, 2)
    (0.005, 3.29)
    """

    _prefix = "track."

    shape: str = quantity("straight", "", doc="straight | single | parallel | folding", source="paper Fig. 3")
    angle_mrad: float = quantity(
        0.0, "mrad", 0.0, 100.0, doc="angular rotation theta at the boundary", source="sweep"
    )
    span: float = quantity(
        10.0, "m", 0.0, 200.0, lo_open=True, doc="span Lb between kinks", source="paper Fig. 3"
    )
    boundary_position: float = quantity(
        100.0, "m", doc="x of the first kink along the track", source="assumed"
    )
    foundation_modulus: float = quantity(
        4.8e8,
        "N/m^2",
        0.0,
        None,
        lo_open=True,
        doc="rail support modulus k (480 N/mm^2)",
        source="paper Fig. 3, slab track, 60 kg rail",
    )
    rail_bending_stiffness: float = quantity(
        1.02e6,
        "N*m^2",
        0.0,
        None,
        lo_open=True,
        doc="lateral bending stiffness EI of the rail (1.02 MN m^2)",
        source="paper Fig. 3, slab track, 60 kg rail",
    )

    def _check(self) -> None:
        super()._check()
        if self.shape not in SHAPES:
            self.fail("shape", self.shape, f"valid shapes are {', '.join(SHAPES)}")
        if not math.isfinite(float(self.boundary_position)):
            self.fail("boundary_position", self.boundary_position, "must be a finite length [m]")

    @property
    def angle(self) -> float:
        """Angular rotation theta [rad]."""
        return float(self.angle_mrad) * 1e-3

    @property
    def beta(self) -> float:
        """Relative stiffness beta = (k / (4 EI))^(1/4) [1/m] (~3.29 1/m for the defaults)."""
        return (self.foundation_modulus / (4.0 * self.rail_bending_stiffness)) ** 0.25


def kinks(params: TrackParams) -> list[tuple[float, float]]:
    """Kink positions [m] and angles [rad] of the shape, in track order.

    Parameters
    ----------
    params : TrackParams
        Track irregularity parameters.

    Returns
    -------
    list of (float, float)
        ``(x_k, theta_k)`` pairs; empty for ``straight`` or a zero angle.

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 3 (single, parallel and folding kinks).

    Examples
    --------
    The folding shape turns by theta/2, -theta, theta/2: the track ends as straight as it began.

    >>> kinks(TrackParams(shape="folding", angle_mrad=5.0, span=10.0))
    [(100.0, 0.0025), (110.0, -0.005), (120.0, 0.0025)]
    >>> kinks(TrackParams(shape="single"))  # zero angle: no kink
    []
    """
    th, xb, lb = params.angle, float(params.boundary_position), float(params.span)
    if params.shape == "straight" or th == 0.0:
        return []
    if params.shape == "single":
        return [(xb, th)]
    if params.shape == "parallel":
        return [(xb, th), (xb + lb, -th)]
    return [(xb, 0.5 * th), (xb + lb, -th), (xb + 2.0 * lb, 0.5 * th)]  # folding


def _one_kink(s: np.ndarray, theta: float, beta: float) -> tuple[np.ndarray, np.ndarray]:
    """Offset [m] and slope [1] of one kink theta [rad] at s = 0 (s = x - xb [m])."""
    sl = beta * np.minimum(s, 0.0)  # clipped so neither branch overflows
    sr = beta * np.maximum(s, 0.0)
    el, er = np.exp(sl), np.exp(-sr)
    c = theta / (4.0 * beta)
    y_left = c * el * (np.cos(sl) + np.sin(sl))
    y_right = c * er * (np.cos(sr) - np.sin(sr)) + theta * np.maximum(s, 0.0)
    d_left = 0.5 * theta * el * np.cos(sl)
    d_right = theta - 0.5 * theta * er * np.cos(sr)
    left = s <= 0.0
    return np.where(left, y_left, y_right), np.where(left, d_left, d_right)


def irregularity(params: TrackParams, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lateral track irregularity and its slope along the track (superposed kinks).

    Parameters
    ----------
    params : TrackParams
        Track irregularity parameters.
    x : np.ndarray
        Positions along the track [m].

    Returns
    -------
    y : np.ndarray
        Lateral offset of the track [m].
    slope : np.ndarray
        dy/dx [1].

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 3.
    [R29] Hetenyi (beam on an elastic foundation).

    Examples
    --------
    At a single kink the offset is ``theta / (4 beta)`` and the slope ``theta / 2``; far
    behind it the track runs on at the turned slope ``theta``:

    >>> p = TrackParams(shape="single", angle_mrad=10.0)
    >>> y, slope = irregularity(p, np.array([100.0, 200.0]))
    >>> round(float(y[0] * 4.0 * p.beta / p.angle), 9), round(float(slope[0] / p.angle), 9)
    (1.0, 0.5)
    >>> round(float(y[1] / (p.angle * 100.0)), 9), round(float(slope[1] / p.angle), 9)
    (1.0, 1.0)
    >>> p = TrackParams(shape="parallel", angle_mrad=2.0, span=10.0)
    >>> round(float(irregularity(p, np.array([300.0]))[0][0] / (p.angle * p.span)), 9)
    1.0
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.zeros_like(x)
    slope = np.zeros_like(x)
    beta = params.beta
    for xk, thk in kinks(params):
        yk, dk = _one_kink(x - xk, thk, beta)
        y += yk
        slope += dk
    return y, slope


def _one_kink_curvature(s: np.ndarray, theta: float, beta: float) -> np.ndarray:
    """Curvature y'' [1/m] of one kink theta [rad] at s = 0 (s = x - xb [m]).

    Both branches of the Hetenyi shape give the same even function,
    y'' = theta beta / 2 e^{-beta |s|} [cos(beta |s|) + sin(beta |s|)].
    """
    u = beta * np.abs(s)
    return 0.5 * theta * beta * np.exp(-u) * (np.cos(u) + np.sin(u))


def curvature(params: TrackParams, x: np.ndarray) -> np.ndarray:
    """Curvature d2y/dx2 of the lateral track irregularity (superposed kinks), analytically.

    One kink theta gives y'' = theta beta / 2 e^{-beta |s|} [cos(beta |s|) + sin(beta |s|)]
    (s = x - x_k): an even pulse of peak theta beta / 2 at the kink and area theta, with a
    negative lobe of depth e^{-pi} theta beta / 2 at beta |s| = pi. A point mass running at
    speed V along the track has the lateral acceleration V^2 y''(V t).

    Parameters
    ----------
    params : TrackParams
        Track irregularity parameters.
    x : np.ndarray
        Positions along the track [m].

    Returns
    -------
    np.ndarray
        d2y/dx2 [1/m].

    References
    ----------
    [R29] Hetenyi (beam on an elastic foundation).

    Examples
    --------
    The peak ``theta beta / 2`` at the kink, the curvature even about it:

    >>> p = TrackParams(shape="single", angle_mrad=10.0)
    >>> c = curvature(p, np.array([99.5, 100.0, 100.5]))
    >>> round(float(c[1] / (p.angle * p.beta / 2.0)), 9), bool(abs(c[0] - c[2]) < 1e-15)
    (1.0, True)
    """
    x = np.asarray(x, dtype=np.float64)
    out = np.zeros_like(x)
    beta = params.beta
    for xk, thk in kinks(params):
        out += _one_kink_curvature(x - xk, thk, beta)
    return out


def track_table(
    params: TrackParams, x_start: float, x_end: float, dx: float = 0.05
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Tabulate the irregularity on a uniform grid for :func:`lookup` inside kernels.

    The grid starts at ``x_start`` and has ``ceil((x_end - x_start) / dx) + 1`` points, so it
    reaches at least ``x_end``. :func:`lookup` holds the end values outside the table, so the
    table must cover every position any wheel reaches during the run (a ``single`` shape keeps
    growing linearly after the kink). With dx = 0.05 m the interpolation error is below
    theta beta dx^2 / 16 (5 um at theta = 10 mrad).

    Parameters
    ----------
    params : TrackParams
        Track irregularity parameters.
    x_start, x_end : float
        Range to cover [m], ``x_end > x_start``.
    dx : float
        Grid spacing [m] (> 0).

    Returns
    -------
    x0 : float
        Position of the first point [m].
    dx : float
        Grid spacing [m].
    y_table : np.ndarray
        Lateral offset [m] at ``x0 + i dx``.
    slope_table : np.ndarray
        dy/dx [1] at ``x0 + i dx``.

    Examples
    --------
    >>> x0, dx, y, slope = track_table(TrackParams(shape="single", angle_mrad=5.0), 90.0, 110.0)
    >>> x0, dx, y.size, slope.size
    (90.0, 0.05, 401, 401)
    """
    if not (math.isfinite(dx) and dx > 0.0):
        raise ValueError(f"dx={dx!r} m is out of range; valid range is (0, inf) m")
    if not (math.isfinite(x_start) and math.isfinite(x_end) and x_end > x_start):
        raise ValueError(f"x_start={x_start!r} m, x_end={x_end!r} m: need x_start < x_end")
    n = int(math.ceil((x_end - x_start) / dx - 1e-9)) + 1
    x = float(x_start) + dx * np.arange(n)
    y, slope = irregularity(params, x)
    return float(x_start), float(dx), np.ascontiguousarray(y), np.ascontiguousarray(slope)


@inline_kernel
def lookup(x, x0, dx, table):
    """Linear interpolation in a uniform table; end values outside it.

    Parameters
    ----------
    x : float
        Position [m].
    x0 : float
        Position of ``table[0]`` [m].
    dx : float
        Grid spacing [m].
    table : np.ndarray
        Tabulated values at ``x0 + i dx`` (from :func:`track_table`).

    Returns
    -------
    float
        Interpolated value (``table[0]`` before, ``table[-1]`` after the table).

    Examples
    --------
    >>> table = np.array([0.0, 1.0, 4.0, 9.0])
    >>> lookup(15.0, 0.0, 10.0, table), lookup(-5.0, 0.0, 10.0, table), lookup(99.0, 0.0, 10.0, table)
    (2.5, 0.0, 9.0)
    """
    n = table.shape[0]
    u = (x - x0) / dx
    if u <= 0.0:
        return table[0]
    if u >= n - 1:
        return table[n - 1]
    i = int(u)
    f = u - i
    return table[i] + f * (table[i + 1] - table[i])

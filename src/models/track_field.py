"""A moving lateral track: the field y(x, t) built from the responses of the structures of a line.

Paper [R1] §2.2 (Fig. 3, Fig. 5) and §4.2. Along a line section the track rests on a chain of decks
(rigid-frame viaduct blocks, girders, joint spans, embankment). Each deck is rigid in plan, so
the track support is piecewise linear in x between *nodes* (deck ends, piers) whose lateral
displacements ``u_j(t)`` [m] come from the structure models (:mod:`models.line`). At every node
the support turns by the angular rotation

    theta_j(t) = s_j(t) - s_{j-1}(t),      s_j = (u_{j+1} - u_j) / (x_{j+1} - x_j)

(``s_{-1} = s_{n-1} = 0``: the support is flat beyond the first and the last node). The rail is a
beam on an elastic foundation (k, EI; beta = (k / 4 EI)^(1/4)) resting on that support; for a
support made of straight pieces the rail's exact (linear Hetenyi [R29]) shape is the support plus one
buffer term per node,

    y(x, t) = u0(x, t) + sum_j theta_j(t) c(x - x_j),
    c(s) = e^{-beta |s|} [cos(beta |s|) - sin(beta |s|)] / (4 beta),

``u0`` the piecewise-linear support. For one node with theta this is exactly the paper's buffer
(Fig. 3, :mod:`models.track`): y = theta/(4 beta) e^{beta s}(cos + sin) before the kink and
theta/(4 beta) e^{-beta s}(cos - sin) + theta s after it. The slope is
``dy/dx = s_k + sum_j theta_j c'(x - x_j)`` with ``c'(s) = -sign(s) e^{-beta|s|} cos(beta s)/2``.
The material velocity of the rail is ``dy/dt = u0_t + sum_j theta_j_t c(x - x_j)`` (from the
node velocities); a wheel running at V sees the rail moving at ``dy/dt + V dy/dx``.

Only kinks within ``CUTOFF_BETA / beta`` (~6 m) of a wheel are summed: beyond that
|c| < e^{-20}/(4 beta) = 4e-10 m per rad, below 1e-11 m for any realistic theta.

Samples: the node displacements and velocities are tabulated at a uniform time step; between
samples they are linearly interpolated, outside the table the end samples are held. Positions
``x`` are in the frame of :func:`models.simulate.simulate` (the car centre at x = V t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from models._jit import inline_kernel, kernel
from models.params import ParameterError

__all__ = ["CUTOFF_BETA", "TrackField", "field_from_kinks", "field_sample", "kink_angles", "evaluate"]

CUTOFF_BETA = 20.0  # kinks farther than CUTOFF_BETA / beta from a wheel are ignored [1]
BETA_DEFAULT = (4.8e8 / (4.0 * 1.02e6)) ** 0.25  # paper Fig. 3: k = 480 N/mm^2, EI = 1.02 MN m^2


@dataclass(frozen=True)
class TrackField:
    """Lateral track position field from node displacements (see module docstring).

    Attributes
    ----------
    x : np.ndarray
        Node positions along the track [m], strictly increasing, in the frame of
        :func:`models.simulate.simulate` (car centre at x = V t).
    u : np.ndarray
        Node lateral displacements [m], shape (n_t, n_nodes), relative to the ground frame of
        the vehicle, sampled every ``dt`` from ``t0``.
    v : np.ndarray
        Node lateral velocities [m/s], same shape.
    dt : float
        Sampling step [s].
    t0 : float
        Time of the first sample [s] (simulation time).
    beta : float
        Relative stiffness of the rail on its foundation (k / 4 EI)^(1/4) [1/m].
    reference : dict or None
        Optional structure-top histories of the location being checked, for the response
        indices of :func:`models.simulate.simulate`: ``dt`` [s], ``acc_abs``, ``acc_rel``
        [m/s^2], ``vel`` [m/s], ``disp`` [m] over the whole input.
    x_origin : float
        Chainage of the frame's ``x = 0`` [m] (a line's ``x`` minus it is ``x`` here);
        :func:`models.simulate.simulate` adds it to the derailment position ``x_derail``.

    Examples
    --------
    Two nodes 10 m apart, sampled twice 0.5 s apart; the second node moves by 10 mm:

    >>> f = TrackField(np.array([0.0, 10.0]), np.array([[0.0, 0.0], [0.0, 0.01]]),
    ...                np.zeros((2, 2)), dt=0.5)
    >>> f.n_nodes, f.t_end, round(f.beta, 2)
    (2, 0.5, 3.29)
    """

    x: np.ndarray
    u: np.ndarray
    v: np.ndarray
    dt: float
    t0: float = 0.0
    beta: float = BETA_DEFAULT
    reference: dict | None = field(default=None, repr=False, compare=False)
    x_origin: float = 0.0

    def __post_init__(self) -> None:
        x = np.ascontiguousarray(self.x, dtype=np.float64)
        u = np.ascontiguousarray(self.u, dtype=np.float64)
        v = np.ascontiguousarray(self.v, dtype=np.float64)
        if x.ndim != 1 or x.size < 1:
            raise ParameterError(f"track field x has shape {x.shape}; expected (n_nodes,) with n_nodes >= 1")
        if not np.all(np.isfinite(x)) or np.any(np.diff(x) <= 0.0):
            raise ParameterError("track field x [m] must be finite and strictly increasing")
        if u.ndim != 2 or u.shape[1] != x.size or u.shape[0] < 1 or v.shape != u.shape:
            raise ParameterError(f"track field u, v have shapes {u.shape}, {v.shape}; expected "
                                 f"(n_t, {x.size}) both")
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(v))):
            raise ParameterError("track field u [m] or v [m/s] contains NaN or inf")
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise ParameterError(f"track field dt={self.dt!r} s is out of range; valid range is (0, inf) s")
        if not (math.isfinite(self.beta) and self.beta > 0.0):
            raise ParameterError(f"track field beta={self.beta!r} 1/m is out of range; valid range "
                                 "is (0, inf) 1/m")
        if not math.isfinite(self.t0):
            raise ParameterError(f"track field t0={self.t0!r} s must be finite")
        if not math.isfinite(self.x_origin):
            raise ParameterError(f"track field x_origin={self.x_origin!r} m must be finite")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "v", v)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.x.size)

    @property
    def t_end(self) -> float:
        """Time of the last sample [s]."""
        return self.t0 + (self.u.shape[0] - 1) * self.dt


def kink_angles(x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Angular rotations theta_j [rad] of the support at every node (see module docstring).

    Parameters
    ----------
    x : np.ndarray
        Node positions [m], shape (n_nodes,).
    u : np.ndarray
        Node displacements [m], shape (..., n_nodes).

    Returns
    -------
    np.ndarray
        theta, shape of ``u``: slope after the node minus slope before it (0 beyond the ends).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2, Fig. 5 (angular rotation at structure boundaries).

    Examples
    --------
    A deck moved sideways by 10 mm between two fixed ones turns the support by +-1 mrad at
    its ends; the angles sum to zero:

    >>> x = np.array([0.0, 10.0, 20.0, 30.0])
    >>> theta = kink_angles(x, np.array([0.0, 0.0, 0.01, 0.01]))
    >>> [round(float(t), 6) for t in theta], round(float(theta.sum()), 12)
    ([0.0, 0.001, -0.001, 0.0], 0.0)
    """
    x = np.asarray(x, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    s = np.diff(u, axis=-1) / np.diff(x)
    zero = np.zeros(u.shape[:-1] + (1,))
    return np.concatenate([s, zero], axis=-1) - np.concatenate([zero, s], axis=-1)


def field_from_kinks(kinks: list[tuple[float, float]], x_end: float, beta: float = BETA_DEFAULT
                     ) -> TrackField:
    """A static field with the given kinks (``models.track.kinks`` output) before ``x_end``.

    The nodes are the kink positions; the offset after the last kink grows with the summed
    angle, so when that is not zero a last node at ``x_end`` (beyond every wheel of the run)
    brings the slope back to 0 there.

    Parameters
    ----------
    kinks : list of (float, float)
        ``(x_k [m], theta_k [rad])`` in increasing x.
    x_end : float
        Where a non-zero final slope is turned back to 0 [m] (past the end of the run).
    beta : float
        Relative stiffness [1/m].

    Returns
    -------
    TrackField
        Two identical time samples, zero velocity.

    Examples
    --------
    One 5 mrad kink at 100 m; a node at ``x_end`` turns the slope back to 0 there:

    >>> f = field_from_kinks([(100.0, 0.005)], 1000.0)
    >>> f.x.tolist(), [round(float(v), 6) for v in f.u[0]]
    ([100.0, 1000.0], [0.0, 4.5])
    """
    if not kinks:
        xs, us = [0.0], [0.0]
    else:
        xs, us, slope = [], [], 0.0
        for i, (xk, thk) in enumerate(kinks):
            us.append(0.0 if i == 0 else us[-1] + slope * (xk - xs[-1]))
            xs.append(float(xk))
            slope += float(thk)
        if abs(slope) > 0.0:
            if not x_end > xs[-1]:
                raise ParameterError(f"x_end={x_end!r} m must lie after the last kink at {xs[-1]} m")
            us.append(us[-1] + slope * (x_end - xs[-1]))
            xs.append(float(x_end))
    u = np.array([us, us], dtype=np.float64)
    return TrackField(np.array(xs), u, np.zeros_like(u), dt=1.0, beta=beta)


@inline_kernel
def _node_value(tab, i, w, j):
    return tab[i, j] + w * (tab[i + 1, j] - tab[i, j]) if w > 0.0 else tab[i, j]


@inline_kernel
def _slope_after(fx, tab, i, w, j):
    """Support slope between node j and j+1 (0 beyond the last node)."""
    n = fx.shape[0]
    if j < 0 or j >= n - 1:
        return 0.0
    return (_node_value(tab, i, w, j + 1) - _node_value(tab, i, w, j)) / (fx[j + 1] - fx[j])


@kernel
def field_sample(x, t, fx, ft0, fdt, fu, fv, beta):
    """Track offset, slope and material velocity at position ``x`` [m] and time ``t`` [s].

    Parameters
    ----------
    x, t : float
        Position [m] and time [s].
    fx : np.ndarray
        Node positions [m] (n_nodes,).
    ft0, fdt : float
        Time of the first sample and sampling step [s].
    fu, fv : np.ndarray
        Node displacements [m] and velocities [m/s], (n_t, n_nodes).
    beta : float
        Relative stiffness [1/m].

    Returns
    -------
    y : float
        Lateral offset [m].
    dydx : float
        Slope [1].
    dydt : float
        Material (rail) velocity at fixed x [m/s].

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 3 (buffer shape at a kink).
    [R29] Hetenyi (beam on an elastic foundation).

    Examples
    --------
    At a single kink theta the offset is ``theta / (4 beta)`` and the slope ``theta / 2``, as in
    :func:`models.track.irregularity`:

    >>> f = field_from_kinks([(100.0, 0.005)], 1000.0)
    >>> y, dydx, dydt = field_sample(100.0, 0.0, f.x, f.t0, f.dt, f.u, f.v, f.beta)
    >>> round(y * 4.0 * f.beta / 0.005, 9), round(dydx / 0.005, 9), dydt
    (1.0, 0.5, 0.0)
    """
    n = fx.shape[0]
    nt = fu.shape[0]
    # time interpolation (end samples held outside the table)
    st = (t - ft0) / fdt
    if nt < 2 or st <= 0.0:
        i, w = 0, 0.0
    elif st >= nt - 1:
        i, w = nt - 1, 0.0
    else:
        i = int(st)
        w = st - i
    if i >= nt - 1:
        i, w = nt - 1, 0.0
    # the support piece under x: node k <= x < node k+1 (k = -1 before the first node)
    k = np.searchsorted(fx, x, side="right") - 1
    if k < 0:
        y = _node_value(fu, i, w, 0)
        yt = _node_value(fv, i, w, 0)
        s = 0.0
    elif k >= n - 1:
        y = _node_value(fu, i, w, n - 1)
        yt = _node_value(fv, i, w, n - 1)
        s = 0.0
    else:
        dxk = x - fx[k]
        s = _slope_after(fx, fu, i, w, k)
        y = _node_value(fu, i, w, k) + s * dxk
        yt = _node_value(fv, i, w, k) + _slope_after(fx, fv, i, w, k) * dxk
    cut = CUTOFF_BETA / beta
    q = 0.25 / beta
    # kinks at and before x, then after x, while within the cut-off
    j = k
    while j >= 0 and x - fx[j] < cut:
        th = _slope_after(fx, fu, i, w, j) - _slope_after(fx, fu, i, w, j - 1)
        tht = _slope_after(fx, fv, i, w, j) - _slope_after(fx, fv, i, w, j - 1)
        b = beta * (x - fx[j])
        e = math.exp(-b)
        cb = math.cos(b)
        c = q * e * (cb - math.sin(b))
        y += th * c
        yt += tht * c
        s -= th * 0.5 * e * cb
        j -= 1
    j = k + 1
    while j < n and fx[j] - x < cut:
        th = _slope_after(fx, fu, i, w, j) - _slope_after(fx, fu, i, w, j - 1)
        tht = _slope_after(fx, fv, i, w, j) - _slope_after(fx, fv, i, w, j - 1)
        b = beta * (fx[j] - x)
        e = math.exp(-b)
        cb = math.cos(b)
        c = q * e * (cb - math.sin(b))
        y += th * c
        yt += tht * c
        s += th * 0.5 * e * cb
        j += 1
    return y, s, yt


def evaluate(fld: TrackField, x: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The field at positions ``x`` [m] and one time ``t`` [s] (NumPy, exact sums, no cut-off).

    Used by tests and figures; the kernels use :func:`field_sample`.

    Returns
    -------
    y : np.ndarray
        Lateral offset [m].
    dydx : np.ndarray
        Slope [1].
    dydt : np.ndarray
        Material velocity [m/s].

    References
    ----------
    [R29] Hetenyi (beam on an elastic foundation).

    Examples
    --------
    A static field with the kinks of a track shape equals that shape's irregularity:

    >>> from models.track import TrackParams, irregularity, kinks
    >>> p = TrackParams(shape="folding", angle_mrad=5.0, span=10.0)
    >>> x = np.linspace(90.0, 130.0, 9)
    >>> y, dydx, dydt = evaluate(field_from_kinks(kinks(p), 1000.0), x, 0.0)
    >>> y_ref, slope_ref = irregularity(p, x)
    >>> bool(np.allclose(y, y_ref, atol=1e-12)), bool(np.allclose(dydx, slope_ref, atol=1e-12))
    (True, True)
    """
    x = np.asarray(x, dtype=np.float64)
    nt = fld.u.shape[0]
    st = (float(t) - fld.t0) / fld.dt
    i = int(min(max(math.floor(st), 0), max(nt - 2, 0)))
    w = 0.0 if nt < 2 else min(max(st - i, 0.0), 1.0)
    u = fld.u[i] if nt < 2 else fld.u[i] + w * (fld.u[i + 1] - fld.u[i])
    v = fld.v[i] if nt < 2 else fld.v[i] + w * (fld.v[i + 1] - fld.v[i])
    xs = fld.x
    y0 = np.interp(x, xs, u)
    yt0 = np.interp(x, xs, v)
    if xs.size > 1:
        seg = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
        inside = (x >= xs[0]) & (x < xs[-1])
        s0 = np.where(inside, (u[seg + 1] - u[seg]) / (xs[seg + 1] - xs[seg]), 0.0)
    else:
        s0 = np.zeros_like(x)
    th = kink_angles(xs, u)
    tht = kink_angles(xs, v)
    y, s, yt = y0.copy(), s0.copy(), yt0.copy()
    beta = fld.beta
    for j in range(xs.size):
        d = x - xs[j]
        b = beta * np.abs(d)
        e = np.exp(-b)
        c = e * (np.cos(b) - np.sin(b)) / (4.0 * beta)
        y += th[j] * c
        yt += tht[j] * c
        s += -np.where(d >= 0.0, 1.0, -1.0) * th[j] * 0.5 * e * np.cos(b)
    return y, s, yt

"""Inputs of one whole-line running case: the car runs the whole line while the record plays.

The paper's precise check of a line section (Tokunaga et al. 2021 §4.2, Fig. 11) is a train
running along the line during the earthquake. One case here, for entry time ``t0`` and
amplitude factor ``scale``:

1. the node responses of the whole line at ``scale``, over the record followed by free
   vibration (the ground motion padded with zeros until the car has left the line);
2. the car centre passes the line's first node at record time ``t0``; it starts ``lead_in``
   seconds earlier on the entry embankment and runs at constant speed until its last wheelset
   is past the last node. ``t0`` may be negative: the car is then on the line before the
   record starts (the ground is at rest before record time 0), so that every part of the line
   can be passed during the strong motion;
3. the track is the moving field of every node of the line
   (:class:`models.track_field.TrackField`, chainage kept in ``x_origin``, so a derailment is
   reported at its line chainage, ``x_derail``);
4. the car's frame is the ground under it: it feels the ground acceleration of the ground
   type of the deck it is on, interpolated linearly between the deck's two nodes (so a change
   of ground type is blended over one deck), and the field holds the structures'
   displacements relative to their ground. Differential displacement *between* ground types
   is not modelled, as in the screening (:mod:`sweep.line.screening`) and the per-location
   check (:mod:`sweep.line.check`);
5. the track field and the ground acceleration felt by the car fade in over the first
   ``fade`` seconds (the car starts at rest on a still track).

A derailment anywhere on the line ends the run; its position, time and wheelset are the case's
``x_derail``, ``t_derail`` (run time; record time ``t_start + t_derail``) and
``derail_wheelset``.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from sweep.line.check import CAR_HALF_LENGTH, _fade
from sweep.line.inputs import LoadedLine

__all__ = ["RUN_OUT", "extended_line", "passage_seconds", "running_inputs"]

RUN_OUT = 20.0  # [m] the car runs this far past the last node (rear wheelset off the line)


def passage_seconds(line: LoadedLine, speed_m_s: float, lead_in: float) -> float:
    """Run time of one whole-line case [s]: lead-in, the line, and the car's length past it."""
    nx = line.model.node_x
    return float(lead_in + (nx[-1] - nx[0] + CAR_HALF_LENGTH + RUN_OUT) / speed_m_s)


@functools.lru_cache(maxsize=4)
def extended_line(line: LoadedLine, n_t: int) -> LoadedLine:
    """``line`` with its ground motions padded with zeros to ``n_t`` samples (free vibration)."""
    if n_t <= line.ground.shape[1]:
        return line
    ground = np.zeros((line.ground.shape[0], n_t))
    ground[:, : line.ground.shape[1]] = line.ground
    ground.setflags(write=False)
    return LoadedLine(line.file, line.model, ground, line.dt, line.spectrum, line.seed)


def ground_weights(node_x: np.ndarray, node_ground: np.ndarray, x: np.ndarray,
                   n_ground: int) -> np.ndarray:
    """Weights (len(x), n_ground) of each ground type felt at chainages ``x`` [m].

    Linear between the two nodes of the deck under ``x`` (one-hot at a node); the end nodes'
    types before the first and after the last node.
    """
    onehot = np.zeros((node_x.size, n_ground))
    onehot[np.arange(node_x.size), node_ground.astype(int)] = 1.0
    return np.stack([np.interp(x, node_x, onehot[:, g]) for g in range(n_ground)], axis=1)


def running_inputs(line: LoadedLine, t0: float, scale: float, speed_m_s: float,
                   lead_in: float = 4.0, fade: float = 2.0) -> dict:
    """Arguments of :func:`models.simulate.simulate` (without vehicle and contact) for one case.

    Parameters
    ----------
    line : LoadedLine
        The line (record as generated; padded here).
    t0 : float
        Record time at which the car centre passes the line's first node [s] (negative: before
        the record starts).
    scale : float
        Amplitude factor of every ground motion [1].
    speed_m_s : float
        Train speed [m/s].
    lead_in : float
        Run on the entry embankment before ``t0`` [s].
    fade : float
        Fade-in of the track field and the ground acceleration felt by the car [s].

    Returns
    -------
    dict
        ``structure`` (None), ``ground_acc`` [m/s^2], ``dt_input`` [s], ``speed_m_s``,
        ``track`` (:class:`~models.track_field.TrackField` with ``x_origin``), ``t_end`` [s],
        and for the record ``t_start`` (record time of run time 0) and ``x_origin``.

    Examples
    --------
    >>> from sweep.studies.line import LineGrid, loaded_line
    >>> line = loaded_line(LineGrid())
    >>> a = running_inputs(line, 10.0, 0.2, 320 / 3.6)
    >>> round(a["t_start"], 2), a["track"].n_nodes == line.model.n_nodes
    (6.0, True)
    >>> b = running_inputs(line, -30.0, 0.2, 320 / 3.6)  # on the line before the record starts
    >>> round(b["t_start"], 2), float(abs(b["ground_acc"][:3000]).max())
    (-34.0, 0.0)
    >>> round(a["t_end"] - 4.0, 1)  # the 5.05 km line and the car's length past it at 88.9 m/s
    57.2
    """
    from models.track_field import TrackField

    if not math.isfinite(t0):
        raise ValueError(f"t0={t0!r} s must be finite")
    dt = line.dt
    nx = line.model.node_x
    k0 = int(math.floor((t0 - lead_in) / dt + 1e-9))
    t_start = k0 * dt
    x_origin = float(nx[0] - speed_m_s * (t0 - t_start))
    t_run = (nx[-1] + CAR_HALF_LENGTH + RUN_OUT - x_origin) / speed_m_s
    n_run = int(math.ceil(t_run / dt - 1e-9))
    k1 = k0 + n_run
    # one padded length per (line, speed, lead-in, last t0 <= record): cached responses
    n_total = line.ground.shape[1] + int(math.ceil(passage_seconds(line, speed_m_s, lead_in) / dt)) + 2
    n_total = max(n_total, k1 + 1)
    ext = extended_line(line, n_total)
    r = ext.respond(scale)
    tau = np.arange(n_run + 1) * dt
    ramp, rate = _fade(tau, fade)
    # record samples k0..k1; before record time 0 everything is at rest
    a, b = max(k0, 0), max(k1 + 1, 0)
    pad = a - k0
    u = np.zeros((n_run + 1, nx.size))
    v = np.zeros((n_run + 1, nx.size))
    g = np.zeros((ext.ground.shape[0], n_run + 1))
    u[pad:pad + b - a] = r.disp[:, a:b].T
    v[pad:pad + b - a] = r.vel[:, a:b].T
    g[:, pad:pad + b - a] = ext.ground[:, a:b]
    u_eff = np.ascontiguousarray(ramp[:, None] * u)
    v_eff = np.ascontiguousarray(ramp[:, None] * v + rate[:, None] * u)
    fld = TrackField(nx - x_origin, u_eff, v_eff, dt=dt, t0=0.0, beta=line.model.params.beta,
                     x_origin=x_origin)
    w = ground_weights(nx, line.model.node_ground, x_origin + speed_m_s * tau, ext.ground.shape[0])
    ag = np.ascontiguousarray(ramp * scale * np.einsum("kg,gk->k", w, g))
    return {"structure": None, "ground_acc": ag, "dt_input": dt, "speed_m_s": float(speed_m_s),
            "track": fld, "t_end": n_run * dt, "t_start": t_start, "x_origin": x_origin}

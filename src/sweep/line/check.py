"""Inputs of one running-check case: the car passing one location of the line (paper §4.2).

For location (structure) ``i``, amplitude factor ``scale`` and time offset ``offset``:

1. the node responses of the whole line at ``scale`` (:meth:`LoadedLine.respond`, cached);
2. the *time of strongest shaking* of the location: the time ``t_peak`` and node where the
   instantaneous index ``r(t) = (|a(t)|/alpha_lim)^a + (|theta(t)|/theta_lim)^b`` of its nodes
   is largest (``a(t)`` absolute acceleration, ``theta(t)`` angular rotation; ``alpha_lim`` at
   the node's T'eq, ``theta_lim`` of its rotation kind, as in the screening);
3. the car centre passes that node at ``t_pass = t_peak + offset`` (clipped into the record);
4. the car runs from ``t_start = max(0, t_pass - t_before)`` to ``t_pass + t_after`` over the
   moving track of every node within reach (:class:`models.track_field.TrackField`), under the
   ground acceleration of the location's ground type; the track field and the ground
   acceleration felt by the car are faded in with a half-cosine over the first ``fade`` seconds
   (the car starts at rest on a still track instead of jumping onto a moving one).

A derailment anywhere in that window counts for the location.
"""

from __future__ import annotations

import math

import numpy as np

from models.track_field import CUTOFF_BETA, TrackField, kink_angles
from sweep.analysis.fit import EQ2_KNOTS
from sweep.analysis.rsi import Limits
from sweep.line.inputs import LoadedLine
from sweep.line.screening import _rotation_kinds

__all__ = ["CAR_HALF_LENGTH", "check_inputs", "strongest_shaking"]

CAR_HALF_LENGTH = 12.5  # [m] (25 m cars)


def strongest_shaking(line: LoadedLine, i: int, scale: float, speed_kmh: float,
                      limits: Limits | None = None, multiple_within: float = 40.0
                      ) -> tuple[float, int, float]:
    """Time [s], node and value of the largest instantaneous index at structure ``i``."""
    lim = limits or Limits()
    r = line.respond(scale)
    nodes = line.model.nodes_of(i)
    lo, hi = max(int(nodes[0]) - 1, 0), min(int(nodes[-1]) + 2, line.model.n_nodes)
    th = kink_angles(line.model.node_x[lo:hi], r.disp[lo:hi].T).T  # nodes lo..hi-1
    kinds = _rotation_kinds(line, multiple_within)
    best, t_best, n_best = -1.0, 0.0, int(nodes[0])
    for j in nodes:
        a = np.abs(r.acc_abs[j])
        psa = float(a.max())
        psd = float(np.abs(r.disp[j]).max())
        teq = 2.0 * math.pi * math.sqrt(psd / psa) if psa > 0.0 else EQ2_KNOTS[0]
        teq = min(max(teq, EQ2_KNOTS[0]), EQ2_KNOTS[-1])
        a_lim = lim.alpha_lim(teq)
        t_lim = lim.theta_lim_mrad(speed_kmh, str(kinds[j])) * 1e-3
        idx = (a / a_lim) ** lim.a + (np.abs(th[j - lo]) / t_lim) ** lim.b
        k = int(np.argmax(idx))
        if idx[k] > best:
            best, t_best, n_best = float(idx[k]), k * line.dt, int(j)
    return t_best, n_best, best


def _fade(tau: np.ndarray, fade: float) -> tuple[np.ndarray, np.ndarray]:
    if fade <= 0.0:
        return np.ones_like(tau), np.zeros_like(tau)
    x = np.clip(tau / fade, 0.0, 1.0)
    ramp = 0.5 - 0.5 * np.cos(np.pi * x)
    rate = np.where(tau < fade, 0.5 * np.pi / fade * np.sin(np.pi * x), 0.0)
    return ramp, rate


def check_inputs(line: LoadedLine, i: int, offset: float, scale: float, speed_m_s: float,
                 t_before: float = 4.0, t_after: float = 2.0, fade: float = 2.0,
                 limits: Limits | None = None, multiple_within: float = 40.0,
                 response=None, passage: tuple[float, int] | None = None) -> dict:
    """Arguments of :func:`models.simulate.simulate` (without vehicle and contact) for one case.

    ``response`` replaces the line's responses at ``scale`` and ``passage`` = (t_peak [s],
    node) the strongest shaking (both for :func:`coupling_effect`).

    Returns
    -------
    dict
        ``structure`` (None), ``ground_acc`` [m/s^2], ``dt_input`` [s], ``speed_m_s``,
        ``track`` (:class:`~models.track_field.TrackField`), ``t_end`` [s], and for the record
        ``t_pass`` (record time the car centre passes ``x_pass``), ``x_pass`` [m], ``t_start``.
    """
    from models.units import M_S_TO_KMH

    dt = line.dt
    if passage is None:
        t_peak, node, _ = strongest_shaking(line, i, scale, speed_m_s * M_S_TO_KMH, limits,
                                            multiple_within)
    else:
        t_peak, node = passage
    t_rec = line.duration
    t_pass = min(max(t_peak + float(offset), 0.0), t_rec - t_after)
    k0 = int(math.floor(max(t_pass - t_before, 0.0) / dt + 1e-9))
    k1 = int(math.ceil((t_pass + t_after) / dt - 1e-9))
    k1 = min(k1, line.ground.shape[1] - 1)
    t_start = k0 * dt
    x_pass = float(line.model.node_x[node])
    # chainage of the car centre at kernel time 0; nodes within reach of any wheel (+ cut-off)
    x_origin = x_pass - speed_m_s * (t_pass - t_start)
    reach = CAR_HALF_LENGTH + CUTOFF_BETA / line.model.params.beta + 20.0
    x_lo = x_origin - reach
    x_hi = x_pass + speed_m_s * (k1 * dt - t_pass) + reach
    nx = line.model.node_x
    lo = max(int(np.searchsorted(nx, x_lo)) - 1, 0)
    hi = min(int(np.searchsorted(nx, x_hi)) + 1, nx.size)
    r = line.respond(scale) if response is None else response
    tau = (np.arange(k0, k1 + 1) - k0) * dt
    ramp, rate = _fade(tau, fade)
    u = r.disp[lo:hi, k0:k1 + 1].T
    v = r.vel[lo:hi, k0:k1 + 1].T
    u_eff = np.ascontiguousarray(ramp[:, None] * u)
    v_eff = np.ascontiguousarray(ramp[:, None] * v + rate[:, None] * u)
    ref = {"dt": dt, "acc_abs": r.acc_abs[node], "acc_rel": r.acc_rel[node],
           "vel": r.vel[node], "disp": r.disp[node]}
    fld = TrackField(nx[lo:hi] - x_origin, u_eff, v_eff, dt=dt, t0=0.0,
                     beta=line.model.params.beta, reference=ref, x_origin=x_origin)
    g = int(line.model.node_ground[node])
    ag = np.ascontiguousarray(ramp * scale * line.ground[g, k0:k1 + 1])
    return {"structure": None, "ground_acc": ag, "dt_input": dt, "speed_m_s": float(speed_m_s),
            "track": fld, "t_end": (k1 - k0) * dt, "t_pass": t_pass, "x_pass": x_pass,
            "t_start": t_start, "x_origin": x_origin, "k0": k0, "node": node, "t_peak": t_peak}


def wheel_forces_on_nodes(model, x_origin: float, k0: int, n_t: int, x_wheelsets: np.ndarray,
                          speed_m_s: float, dt: float, q: np.ndarray) -> np.ndarray:
    """Lateral forces of a car's wheelsets on the line's node DOFs [N], (n_nodes, n_t).

    ``q`` (n_w, 8) outward wheel forces on the rails from :func:`models.simulate.simulate`
    histories (``Q``; NaN after derailment = 0), sampled every ``dt`` from record sample
    ``k0``; wheelset i pushes the track by ``Q[2i] - Q[2i+1]`` (+y) at chainage
    ``x_origin + x_i + V tau``, shared between the two nodes of the deck under it by the lever
    rule (exact for a rigid deck between two node DOFs).
    """
    nx = model.node_x
    out = np.zeros((nx.size, n_t))
    q = np.nan_to_num(np.asarray(q, float))
    tau = np.arange(q.shape[0]) * dt
    for i, xw in enumerate(x_wheelsets):
        f = q[:, 2 * i] - q[:, 2 * i + 1]
        x = x_origin + float(xw) + speed_m_s * tau
        j = np.searchsorted(nx, x, side="right") - 1
        inside = (j >= 0) & (j < nx.size - 1)
        jj = np.clip(j, 0, nx.size - 2)
        xi = (x - nx[jj]) / (nx[jj + 1] - nx[jj])
        k = k0 + np.arange(q.shape[0])
        ok = inside & (k < n_t)
        np.add.at(out, (jj[ok], k[ok]), f[ok] * (1.0 - xi[ok]))
        np.add.at(out, (jj[ok] + 1, k[ok]), f[ok] * xi[ok])
    return out


def coupling_effect(line: LoadedLine, i: int, offset: float, scale: float, vehicle, contact,
                    speed_m_s: float, **kw) -> dict:
    """One fixed-point iteration of two-way coupling at one location (a measurement).

    The one-way case is run with histories; its wheel forces act back on the structures
    (:func:`wheel_forces_on_nodes`, :func:`models.line.respond_line` with
    ``external_force``); the car runs again, at the same passage, on the track of the loaded
    structures. Returns the changes of the location's peak displacement and rotation and of
    the car's outcome.
    """
    from models.line import respond_line
    from models.simulate import simulate
    from models.vehicle import vehicle_model

    def run(a):
        return simulate(vehicle, contact, None, a["ground_acc"], a["dt_input"], a["speed_m_s"],
                        a["track"], t_end=a["t_end"], histories=True)

    a1 = check_inputs(line, i, offset, scale, speed_m_s, **kw)
    r1 = run(a1)
    xw = vehicle_model(vehicle, contact).x_wheelset
    n_t = line.ground.shape[1]
    fe = wheel_forces_on_nodes(line.model, a1["x_origin"], a1["k0"], n_t, xw, speed_m_s,
                               line.dt, r1.histories["Q"])
    base = line.respond(scale)
    loaded = respond_line(line.model, line.ground, line.dt, scale, external_force=fe)
    a2 = check_inputs(line, i, offset, scale, speed_m_s, response=loaded,
                      passage=(a1["t_peak"], a1["node"]), **kw)
    r2 = run(a2)
    nodes = line.model.nodes_of(i)
    lo, hi = max(int(nodes[0]) - 1, 0), min(int(nodes[-1]) + 2, line.model.n_nodes)
    th1 = np.abs(kink_angles(line.model.node_x[lo:hi], base.disp[lo:hi].T)).max()
    th2 = np.abs(kink_angles(line.model.node_x[lo:hi], loaded.disp[lo:hi].T)).max()
    u1 = np.abs(base.disp[nodes]).max()
    du = np.abs(loaded.disp[nodes] - base.disp[nodes]).max()
    return {"structure": line.file.ids[i], "scale": scale, "offset": offset,
            "peak_wheel_force_kN": float(np.abs(np.nan_to_num(r1.histories["Q"])).max() / 1e3),
            "psd_m": float(u1), "max_change_disp_m": float(du),
            "theta_r_mrad": float(th1 * 1e3), "theta_r_coupled_mrad": float(th2 * 1e3),
            "max_lateral_mm": float(r1.max_lateral * 1e3),
            "max_lateral_coupled_mm": float(r2.max_lateral * 1e3),
            "derailed": bool(r1.derailed), "derailed_coupled": bool(r2.derailed)}

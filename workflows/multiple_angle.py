"""The multiple-angle factor (issue 9, item 7): theory beside our model.

The paper (Tokunaga et al. 2021, §4.1) divides the single-angle limit theta_lim0 = 4700/V by 1.6
for multiple angular rotations, "the maximum value of 1.6 obtained by theoretical solution
assuming parallel movements". This script derives what a car crossing a parallel offset
(+theta, -theta after a span Lb) or a folding pattern (theta/2, -theta, theta/2) demands compared
with a single angle theta, at four levels, and sets the results beside our nonlinear model:

1. point mass following the track: a = V^2 y''(V t) (:func:`models.track.curvature`);
2. rigid car on two bogies 15 m apart, wheelsets 2.5 m apart in each bogie (kinematic
   bogie-centre filter: the body sees the mean of the track at its four wheelsets);
3. damped single-degree-of-freedom oscillator under the kink impulses (a body mode of natural
   frequency f and damping ratio zeta): peak ratio as a function of f Lb / V;
4. vehicle A's linear suspension (our 31-DOF matrices, :func:`models.vehicle.vehicle_model`)
   with the four wheelsets pinned to the track: body and bogies respond through the primary and
   secondary suspension, stoppers left out.

Model side: the per-shape limits of the paper-scale run (docs/reproduction/
differential-limits.zarr) and a small targeted set of runs of vehicle A at 260 and 360 km/h
(0.5 mrad ladder, five members that differ only by numerical perturbations, kink position and
step, to bracket chaotic near-limit outcomes). Writes docs/figures/multiple-angle.png,
docs/figures/multiple-angle-sdof.png and docs/multiple-angle.json::

    python workflows/multiple_angle.py              # theory + targeted runs (~2-3 CPU min)
    python workflows/multiple_angle.py --no-runs    # theory and stored limits only (seconds)
    python workflows/multiple_angle.py --procs 2
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from models.track import TrackParams, curvature, irregularity
from models.units import KMH_TO_M_S

ROOT = Path(__file__).resolve().parents[1]
FIG = ROOT / "docs" / "figures"
JSON_OUT = ROOT / "docs" / "multiple-angle.json"
LIMITS_STORE = ROOT / "docs" / "reproduction" / "differential-limits.zarr"

BOGIE_HALF = 7.5  # bogie-centre half distance a [m] (paper [R1] §2.3: bogie centres 15 m apart)
AXLE_HALF = 1.25  # axle half distance l1 [m] (axles 2.5 m apart)
THETA = 10.0  # reference angle [mrad]; every demand here is linear in theta, ratios do not depend on it
SPANS_THEORY = np.unique(np.concatenate([np.linspace(0.2, 5.0, 49), np.linspace(5.0, 200.0, 391)]))
SPANS_LINEAR = np.unique(np.concatenate([np.geomspace(0.2, 200.0, 80), [2.5, 12.5, 15.0, 17.5]]))
SPEEDS_THEORY = (260.0, 360.0)  # km/h
ZETAS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.3)

# targeted nonlinear runs
RUN_SPEEDS = (260.0, 360.0, 500.0)
RUN_PARALLEL = (2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 25.0, 30.0, 35.0, 40.0, 50.0, 60.0, 80.0, 100.0,
                130.0, 160.0)
RUN_FOLDING = (2.5, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 65.0, 80.0, 100.0, 130.0)
LADDER = np.round(np.arange(6.0, 50.0 + 1e-9, 0.5), 3)  # mrad
N_ABOVE = 4  # derailing steps run past the first one (monotonicity check)
LEAD = 15.0  # first kink this far ahead of the car centre [m] (as workflows/validate_vehicle.py)
RUN_OUT, CAR_LENGTH, SETTLE = 50.0, 25.0, 1.0  # as the differential study [m, m, s]
# members: (kink position offset [m], integrator step [s]) - numerical perturbations only
MEMBERS = ((0.0, 5e-4), (0.013, 5e-4), (0.029, 5e-4), (0.5, 5e-4), (0.0, 2.5e-4))


# ------------------------------------------------------------------------------------------
# 1-2. kinematic demands
# ------------------------------------------------------------------------------------------
def track(kind: str, span: float, theta_mrad: float = THETA, xb: float = 0.0) -> TrackParams:
    """The track shape ``kind`` (single, parallel, folding) with its first kink at ``xb`` [m]."""
    return TrackParams(shape=kind, angle_mrad=theta_mrad, span=span, boundary_position=xb)


def _grid(kind: str, span: float, margin: float = 30.0, dx: float = 0.01) -> np.ndarray:
    n_spans = {"single": 0, "parallel": 1, "folding": 2}[kind]
    return np.arange(-margin, n_spans * span + margin, dx)


def point_mass_demand(kind: str, span: float, speed: float, theta_mrad: float = THETA) -> dict:
    """Peak lateral acceleration [m/s^2] and velocity [m/s] of a point mass following the track.

    a(t) = V^2 y''(V t), v(t) = V y'(V t). The single kink's peaks are V^2 theta beta / 2 and
    V theta (times 1 + e^{-3 pi / 4} / 2 from the slope's overshoot).
    """
    p = track(kind, span, theta_mrad)
    x = _grid(kind, span)
    _, slope = irregularity(p, x)
    return {"acc": speed**2 * float(np.max(np.abs(curvature(p, x)))),
            "vel": speed * float(np.max(np.abs(slope)))}


def wheelset_offsets(a: float = BOGIE_HALF, l1: float = AXLE_HALF) -> np.ndarray:
    """Wheelset positions relative to the car centre [m], leading first."""
    return np.array([a + l1, a - l1, -a + l1, -a - l1])


def rigid_car_demand(kind: str, span: float, speed: float, theta_mrad: float = THETA,
                     a: float = BOGIE_HALF, l1: float = AXLE_HALF) -> dict:
    """Peak demands of a rigid car whose body follows the mean of the track at its wheelsets.

    Body-centre lateral offset y_b(x) = (1/4) sum_i y(x + d_i), body yaw
    psi(x) = [y_f(x) - y_r(x)] / (2 a) with y_f, y_r the bogie-centre means. Returns the peak
    body lateral acceleration V^2 |y_b''|, lateral velocity V |y_b'|, yaw acceleration
    V^2 |psi''| [rad/s^2] and yaw rate V |psi'| [rad/s]. The body is rigid and has no
    suspension: the curvature pulses of the four wheelsets pass through undiminished, at a
    quarter of their height each.
    """
    p = track(kind, span, theta_mrad)
    x = _grid(kind, span, margin=40.0)
    d = wheelset_offsets(a, l1)
    curv = np.array([curvature(p, x + di) for di in d])
    slope = np.array([irregularity(p, x + di)[1] for di in d])
    yb2, yb1 = curv.mean(0), slope.mean(0)
    psi2 = (0.5 * (curv[0] + curv[1]) - 0.5 * (curv[2] + curv[3])) / (2.0 * a)
    psi1 = (0.5 * (slope[0] + slope[1]) - 0.5 * (slope[2] + slope[3])) / (2.0 * a)
    return {"acc": speed**2 * float(np.max(np.abs(yb2))), "vel": speed * float(np.max(np.abs(yb1))),
            "yaw_acc": speed**2 * float(np.max(np.abs(psi2))),
            "yaw_rate": speed * float(np.max(np.abs(psi1)))}


# ------------------------------------------------------------------------------------------
# 3. damped oscillator under kink impulses
# ------------------------------------------------------------------------------------------
PATTERNS = {"single": (1.0,), "parallel": (1.0, -1.0), "folding": (0.5, -1.0, 0.5)}


def sdof_peak(kind: str, tau: float, zeta: float, n: int = 4000) -> float:
    """Peak |relative displacement| of a unit SDOF under the kink impulses of ``kind``.

    A kink theta that passes under a base-excited oscillator (natural frequency f, damping
    ratio zeta) is a base-velocity step V theta, i.e. a base-acceleration impulse. The relative
    displacement is z(t) = -V theta sum_k w_k h(t - k Lb / V) with the impulse response
    h(t) = e^{-zeta w t} sin(w_d t) / w_d, w = 2 pi f, and kink weights w_k = (1, -1) for a
    parallel offset, (1/2, -1, 1/2) for folding. Time is in periods (f = 1), ``tau`` = f Lb / V.
    The result is in units of V theta / w.
    """
    w = 2.0 * math.pi
    wd = w * math.sqrt(max(1.0 - zeta**2, 1e-12))
    weights = PATTERNS[kind]
    t_end = (len(weights) - 1) * tau + 3.0 + (0.0 if zeta == 0.0 else 0.0)
    t = np.linspace(0.0, t_end, n)
    z = np.zeros_like(t)
    for k, wk in enumerate(weights):
        s = t - k * tau
        on = s > 0.0
        z[on] += wk * np.exp(-zeta * w * s[on]) * np.sin(wd * s[on]) * w / wd
    return float(np.max(np.abs(z)))


def sdof_ratio(kind: str, tau: float, zeta: float) -> float:
    """Peak demand of ``kind`` over that of a single kink for the SDOF of :func:`sdof_peak`."""
    return sdof_peak(kind, tau, zeta) / sdof_peak("single", 0.0, zeta)


def sdof_worst(kind: str, zeta: float, taus: np.ndarray | None = None) -> tuple[float, float]:
    """Largest :func:`sdof_ratio` over f Lb / V and where it occurs (ratio, tau)."""
    taus = np.linspace(0.02, 3.0, 299) if taus is None else taus
    r = np.array([sdof_ratio(kind, float(t), zeta) for t in taus])
    i = int(np.argmax(r))
    return float(r[i]), float(taus[i])


def zeta_for_ratio(target: float, kind: str = "parallel") -> float:
    """Damping ratio at which the worst SDOF ratio equals ``target`` (bisection)."""
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if sdof_worst(kind, mid, np.linspace(0.3, 0.7, 81))[0] > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ------------------------------------------------------------------------------------------
# 4. vehicle A's linear suspension, wheelsets pinned to the track
# ------------------------------------------------------------------------------------------
@functools.cache
def _vehicle(vehicle: str = "A"):
    from sweep.config import compose

    c = compose([f"vehicle={vehicle}"])
    return c.vehicle, c.contact


@functools.cache
def linear_car(vehicle: str = "A"):
    """State-space pieces of the car with its wheelsets pinned to the track (linear, no stoppers).

    Free DOFs: body and both bogie frames (15). Prescribed: wheelset lateral y_i = y(x_i) and
    yaw psi_i = y'(x_i), vertical and roll zero. M q'' + C_ff q' + K_ff q = -K_fp u - C_fp u'.
    Returns (free, K, C, mass, wheelset y/psi indices, body modes as (f [Hz], zeta)).
    """
    from models.vehicle import vehicle_model

    veh, wr = _vehicle(vehicle)
    m = vehicle_model(veh, wr)
    n = m.K.shape[0]
    free = np.arange(15)
    ws_y = np.array([15, 19, 23, 27])
    ws_psi = ws_y + 3
    mf = m.mass[free]
    kff, cff = m.K[np.ix_(free, free)], m.C[np.ix_(free, free)]
    a_mat = np.block([[np.zeros((15, 15)), np.eye(15)], [-kff / mf[:, None], -cff / mf[:, None]]])
    ev = np.linalg.eigvals(a_mat)
    ev = ev[ev.imag > 1e-6]
    modes = sorted((float(abs(e) / (2 * math.pi)), float(-e.real / abs(e))) for e in ev)
    return free, np.asarray(m.K), np.asarray(m.C), np.asarray(m.mass), ws_y, ws_psi, modes, n


def suspended_car_demand(kind: str, span: float, speed: float, theta_mrad: float = THETA,
                         vehicle: str = "A", dt: float = 5e-4) -> dict:
    """Peak linear demands of the suspended car with its wheelsets pinned to the track.

    Returns the peak body lateral acceleration at the car-body centre and above the bogie
    centres (lateral plus yaw) [m/s^2], the peak
    lateral suspension force on any wheelset [N] (the primary's pull that the rail must add to
    the wheelset's own inertia, which is the point-mass demand) and the peak secondary lateral
    deflection (body minus bogie at the bogie centre) [m] and body roll [rad].
    """
    from scipy.signal import StateSpace, lsim

    free, k_all, c_all, mass, ws_y, ws_psi, _, n = linear_car(vehicle)
    p = track(kind, span, theta_mrad)
    d = wheelset_offsets()
    n_spans = {"single": 0, "parallel": 1, "folding": 2}[kind]
    t = np.arange(-(d[0] + 10.0) / speed, (n_spans * span - d[-1] + 5.0) / speed + 3.0, dt)
    u = np.zeros((t.size, n))
    ud = np.zeros((t.size, n))
    for i, di in enumerate(d):
        x = di + speed * t
        y, s = irregularity(p, x)
        u[:, ws_y[i]], u[:, ws_psi[i]] = y, s
        ud[:, ws_y[i]], ud[:, ws_psi[i]] = speed * s, speed**2 * curvature(p, x)
    pres = np.setdiff1d(np.arange(n), free)
    mf = mass[free]
    kff, cff = k_all[np.ix_(free, free)], c_all[np.ix_(free, free)]
    kfp, cfp = k_all[np.ix_(free, pres)], c_all[np.ix_(free, pres)]
    nf = free.size
    a_mat = np.block([[np.zeros((nf, nf)), np.eye(nf)], [-kff / mf[:, None], -cff / mf[:, None]]])
    b_mat = np.vstack([np.zeros((nf, 2 * pres.size)),
                       np.hstack([-kfp, -cfp]) / mf[:, None]])
    sys = StateSpace(a_mat, b_mat, np.eye(2 * nf), np.zeros((2 * nf, 2 * pres.size)))
    w = np.hstack([u[:, pres], ud[:, pres]])
    _, _, xs = lsim(sys, w, t - t[0])
    q = np.zeros((t.size, n))
    v = np.zeros((t.size, n))
    q[:, free], v[:, free] = xs[:, :nf], xs[:, nf:]
    q[:, pres], v[:, pres] = u[:, pres], ud[:, pres]
    acc_f = -(q @ k_all[free].T + v @ c_all[free].T) / mf
    f_ws = -(q @ k_all[ws_y].T + v @ c_all[ws_y].T)  # suspension force on each wheelset
    # secondary lateral deflection at the bogie centres (body point above minus bogie centre)
    defl = [q[:, 0] + q[:, 4] * xb - q[:, 5 + 5 * j] for j, xb in enumerate((BOGIE_HALF, -BOGIE_HALF))]
    ends = [acc_f[:, 0] + acc_f[:, 4] * xb for xb in (BOGIE_HALF, -BOGIE_HALF)]
    return {"body_acc": float(np.max(np.abs(acc_f[:, 0]))),
            "body_acc_end": float(np.max(np.abs(np.array(ends)))),
            "wheelset_force": float(np.max(np.abs(f_ws))),
            "body_roll": float(np.max(np.abs(q[:, 2]))),
            "sec_defl": float(np.max(np.abs(np.array(defl))))}


# ------------------------------------------------------------------------------------------
# theory tables
# ------------------------------------------------------------------------------------------
def theory(spans: np.ndarray = SPANS_THEORY, spans_linear: np.ndarray = SPANS_LINEAR,
           speeds=SPEEDS_THEORY) -> dict:
    """Demand ratios (shape / single) over span for each speed and level.

    Point mass and rigid car on ``spans``; vehicle A's linear suspension on ``spans_linear``.
    """
    out: dict = {"spans": [float(s) for s in spans], "spans_linear": [float(s) for s in spans_linear],
                 "speeds_kmh": list(speeds), "ratios": {}, "single_demands": {}}
    for vk in speeds:
        v = vk * KMH_TO_M_S
        ref = {"point": point_mass_demand("single", 10.0, v), "rigid": rigid_car_demand("single", 10.0, v),
               "linear": suspended_car_demand("single", 10.0, v)}
        for kind in ("parallel", "folding"):
            rows: dict[str, list[float]] = {}
            for lvl, fn, grid in (("point", point_mass_demand, spans), ("rigid", rigid_car_demand, spans),
                                  ("linear", suspended_car_demand, spans_linear)):
                for s in grid:
                    for q, val in fn(kind, float(s), v).items():
                        rows.setdefault(f"{lvl}.{q}", []).append(val / ref[lvl][q])
            out["ratios"][f"{kind}@{vk:g}"] = rows
        out["single_demands"][f"{vk:g}"] = ref
    return out


def sdof_table() -> dict:
    taus = np.linspace(0.02, 3.0, 299)
    out = {"tau": taus.tolist(), "curves": {}, "worst": {}}
    for kind in ("parallel", "folding"):
        for z in ZETAS:
            r = [sdof_ratio(kind, float(t), z) for t in taus]
            out["curves"][f"{kind}@{z:g}"] = r
            i = int(np.argmax(r))
            out["worst"][f"{kind}@{z:g}"] = {"ratio": r[i], "tau": float(taus[i])}
    out["zeta_for_1.6"] = {k: zeta_for_ratio(1.6, k) for k in ("parallel", "folding")}
    return out


# ------------------------------------------------------------------------------------------
# model side: stored paper-scale limits
# ------------------------------------------------------------------------------------------
def stored_ratios(path: Path = LIMITS_STORE) -> dict:
    """theta_lim(single)/theta_lim(shape) per vehicle, speed and shape from the limits store."""
    import xarray as xr

    d = xr.open_zarr(path, consolidated=False).load()
    t = d.theta_lim.where(~d.censored)
    r = t.sel(shape="single") / t
    out = {"speeds_kmh": d.speed_kmh.values.tolist(), "vehicles": d.vehicle.values.tolist(), "shapes": {}}
    for j, sh in enumerate(d.shape.values):
        kind = str(d.shape_kind.values[j])
        if kind == "single":
            continue
        out["shapes"][str(sh)] = {"kind": kind, "span": float(d.shape_span.values[j]),
                                  "ratio": np.where(np.isfinite(r.isel(shape=j).values),
                                                    r.isel(shape=j).values, np.nan).tolist()}
    out["theta_single_mrad"] = (t.sel(shape="single").values * 1e3).tolist()
    out["code_version"] = str(d.attrs.get("code_version"))
    return out


# ------------------------------------------------------------------------------------------
# model side: targeted runs (executed in worker processes)
# ------------------------------------------------------------------------------------------
def run_once(kind: str, span: float, speed_kmh: float, theta_mrad: float, member: int,
             vehicle: str = "A") -> bool:
    """One rigid-track run of ``vehicle``; True if it derails."""
    from models.simulate import simulate

    veh, wr = _vehicle(vehicle)
    off, dt = MEMBERS[member]
    v = speed_kmh * KMH_TO_M_S
    xb = LEAD + off
    n_spans = {"single": 0, "parallel": 1, "folding": 2}[kind]
    lead_axle = BOGIE_HALF + AXLE_HALF
    dur = (xb - lead_axle + n_spans * span + CAR_LENGTH + RUN_OUT) / v + SETTLE
    n = int(math.ceil(dur / 0.01)) + 1
    r = simulate(veh, wr, None, np.zeros(n), 0.01, v, track(kind, span, theta_mrad, xb), dt=dt)
    return bool(r.derailed)


def ladder_line(job: tuple) -> dict:
    """Smallest derailing angle of one (kind, span, speed, member) on the 0.5 mrad ladder."""
    kind, span, speed_kmh, member = job
    t0 = time.perf_counter()
    outcomes: dict[float, bool] = {}
    first = None
    for i, th in enumerate(LADDER):
        outcomes[float(th)] = run_once(kind, span, speed_kmh, float(th), member)
        if outcomes[float(th)] and first is None:
            first = i
        if first is not None and i >= first + N_ABOVE:
            break
    lim = float(LADDER[first]) if first is not None else float("nan")
    above = [outcomes[float(x)] for x in LADDER[first:first + N_ABOVE + 1]] if first is not None else []
    return {"kind": kind, "span": span, "speed_kmh": speed_kmh, "member": member, "limit": lim,
            "monotone": bool(all(above)), "first_safe_above": next(
                (float(x) for x in LADDER[first:first + N_ABOVE + 1] if not outcomes[float(x)]), None)
            if first is not None else None,
            "highest_safe": max((x for x, d in outcomes.items() if not d), default=None),
            "n_runs": len(outcomes), "wall_s": time.perf_counter() - t0}


def _warm(_=None):
    from models.simulate import warmup

    warmup()


def targeted_runs(procs: int = 1) -> list[dict]:
    jobs = []
    for vk in RUN_SPEEDS:
        shapes = [("single", 10.0)] + [("parallel", s) for s in RUN_PARALLEL]
        shapes += [("folding", s) for s in RUN_FOLDING]
        for kind, s in shapes:
            for mb in range(len(MEMBERS)):
                jobs.append((kind, s, vk, mb))
    if procs > 1:
        with Pool(procs) as pool:
            pool.map(_warm, range(procs))
            return pool.map(ladder_line, jobs, chunksize=4)
    _warm()
    return [ladder_line(j) for j in jobs]


def summarise_runs(rows: list[dict]) -> dict:
    """Per line: median and 10-90 % range of the members' limits; ratio to the single median."""
    lines: dict = {}
    for r in rows:
        lines.setdefault((r["kind"], r["span"], r["speed_kmh"]), []).append(r)
    out: dict = {}
    for vk in RUN_SPEEDS:
        single = np.array([r["limit"] for r in lines[("single", 10.0, vk)]])
        s_med = float(np.nanmedian(single))
        for (kind, span, sp), rr in sorted(lines.items()):
            if sp != vk:
                continue
            lim = np.array([r["limit"] for r in rr])
            med = float(np.nanmedian(lim))
            out[f"{kind}-{span:g}m@{vk:g}"] = {
                "kind": kind, "span": span, "speed_kmh": vk, "limits": lim.tolist(), "median": med,
                "p10": float(np.nanpercentile(lim, 10)), "p90": float(np.nanpercentile(lim, 90)),
                "non_monotone": int(sum(not r["monotone"] for r in rr)),
                "ratio_median": s_med / med, "ratio_lo": float(np.nanmin(single) / np.nanmax(lim)),
                "ratio_hi": float(np.nanmax(single) / np.nanmin(lim))}
    return out


# ------------------------------------------------------------------------------------------
# figures
# ------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _stored_at(stored: dict, kind: str, vk: float) -> list[tuple[float, str, np.ndarray]]:
    """(span, shape, ratio per vehicle) at the stored speeds within 25 km/h of ``vk``."""
    sp = np.array(stored["speeds_kmh"])
    cols = np.flatnonzero(np.abs(sp - vk) <= 25.0)
    out = []
    for sh, dd in stored["shapes"].items():
        if dd["kind"] == kind and cols.size:
            out.append((dd["span"], sh, np.array(dd["ratio"])[:, cols]))
    return out


def fig_main(th: dict, stored: dict, runs: dict | None, path: Path) -> None:
    plt = _plt()
    spans, spl = np.array(th["spans"]), np.array(th["spans_linear"])
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 9.0), sharex=True, sharey=True)
    sp = np.array(stored["speeds_kmh"])
    for col, kind in enumerate(("parallel", "folding")):
        for row, vk in enumerate(SPEEDS_THEORY):
            ax = axes[row, col]
            rr = th["ratios"][f"{kind}@{vk:g}"]
            ax.plot(spans, rr["point.acc"], color="0.55", lw=1.0, label="point mass: acceleration V²|y''|")
            ax.plot(spans, rr["rigid.vel"], color="C0", lw=1.0, ls="--",
                    label="rigid car (bogie-centre filter): body lateral velocity")
            ax.plot(spans, rr["rigid.yaw_acc"], color="C0", lw=0.6, alpha=0.6,
                    label="rigid car: body yaw acceleration")
            ax.plot(spl, rr["linear.wheelset_force"], color="C2", lw=1.4,
                    label="A linear (wheelsets pinned): suspension force on a wheelset")
            ax.plot(spl, rr["linear.body_acc_end"], color="C1", lw=1.4,
                    label="A linear: body lateral acceleration above a bogie")
            ax.plot(spl, rr["linear.body_roll"], color="C4", lw=1.4, ls=":",
                    label="A linear: body roll (lower-sway mode)")
            sel = (sp >= 120) & (sp <= 500)
            xs, ys = [], []
            for dd in stored["shapes"].values():
                if dd["kind"] == kind:
                    xs.append(dd["span"])
                    ys.append(np.nanmean(np.array(dd["ratio"])[:, sel]))
            o = np.argsort(xs)
            ax.plot(np.array(xs)[o], np.array(ys)[o], "-", color="C3", lw=0.9, alpha=0.7,
                    label="paper-scale run: mean of A/B/C over 140-500 km/h")
            for span, sh, vals in _stored_at(stored, kind, vk):
                for iv, mk in enumerate("o^D"):
                    lab = (f"paper-scale run: vehicle {stored['vehicles'][iv]}, stored speeds within 25 km/h"
                           if sh.endswith("-10m") else None)
                    ax.plot(np.full(vals.shape[1], span), vals[iv], mk, ms=4, mfc="none", color="C3",
                            alpha=0.7, label=lab)
            if runs:
                pts = sorted((v for v in runs.values() if v["kind"] == kind and v["speed_kmh"] == vk),
                             key=lambda p: p["span"])
                x = np.array([p["span"] for p in pts])
                y = np.array([p["ratio_median"] for p in pts])
                lo = np.array([p["ratio_lo"] for p in pts])
                hi = np.array([p["ratio_hi"] for p in pts])
                ax.errorbar(x, y, yerr=[y - lo, hi - y], fmt="s-", ms=4, color="k", capsize=2, lw=0.8,
                            label="targeted runs, A: ratio of the 5-member medians (bar: min-max bracket)")
            ax.axhline(1.6, color="k", ls="-.", lw=0.8, label="paper's factor 1.6")
            ax.axhline(1.0, color="0.3", lw=0.5)
            ax.set_title(f"{kind}, {vk:g} km/h")
            ax.set_xscale("log")
            ax.set_xlim(0.2, 200.0)
            ax.set_ylim(0.0, 2.2)
            ax.grid(alpha=0.3, which="both")
            if row == 1:
                ax.set_xlabel("span Lb [m]")
            if col == 0:
                ax.set_ylabel("shape / single (demand), θ_lim(single)/θ_lim(shape)")
    h, lab = axes[0, 0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=2, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_sdof(sd: dict, modes: list, stored: dict, runs: dict | None, path: Path) -> None:
    """SDOF ratio vs f Lb / V, and the model's parallel ratios on the same axis (f = lower sway)."""
    plt = _plt()
    tau = np.array(sd["tau"])
    f1, z1 = modes[0]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.3), sharey=True)
    for k, kind in enumerate(("parallel", "folding")):
        for z in ZETAS:
            ax[k].plot(tau, sd["curves"][f"{kind}@{z:g}"], label=f"ζ = {z:g}")
        ax[k].axhline(1.6, color="k", ls="-.", lw=0.8)
        ax[k].set_title(f"{kind}: damped oscillator under the kink impulses")
        ax[k].set_xlabel("f·Lb/V")
        ax[k].grid(alpha=0.3)
    ax[0].set_ylabel("peak response / single-kink peak")
    ax[0].legend(fontsize=8)
    a = ax[2]
    zc = min(ZETAS, key=lambda z: abs(z - z1))
    a.plot(tau, sd["curves"][f"parallel@{zc:g}"], color="0.5", lw=1.2,
           label=f"oscillator, ζ = {zc:g} (A's lower sway: {f1:.2f} Hz, ζ = {z1:.2f})")
    sp = np.array(stored["speeds_kmh"])
    cmap = plt.get_cmap("viridis")
    for j, vk in enumerate(sp):
        if not 120 <= vk <= 500 or not np.isfinite(np.array(stored["theta_single_mrad"])[:, j]).any():
            continue
        xs, ys = [], []
        for dd in stored["shapes"].values():
            if dd["kind"] == "parallel":
                xs.append(f1 * dd["span"] / (vk * KMH_TO_M_S))
                ys.append(np.nanmean(np.array(dd["ratio"])[:, j]))
        o = np.argsort(xs)
        a.plot(np.array(xs)[o], np.array(ys)[o], ".-", lw=0.5, ms=4, color=cmap((vk - 120) / 380),
               alpha=0.7, label="paper-scale run (mean A/B/C), 140-500 km/h" if vk == 140 else None)
    if runs:
        for vk, mk in zip(RUN_SPEEDS, "sDv", strict=False):
            pts = sorted((v for v in runs.values() if v["kind"] == "parallel" and v["speed_kmh"] == vk),
                         key=lambda p: p["span"])
            x = np.array([f1 * p["span"] / (vk * KMH_TO_M_S) for p in pts])
            a.plot(x, [p["ratio_median"] for p in pts], mk + "-", color="k", ms=5, lw=0.8,
                   mfc="none", label=f"targeted runs A, {vk:g} km/h (median)")
        a.plot(tau, sd["curves"][f"folding@{zc:g}"], color="C1", lw=1.0, alpha=0.6,
               label=f"oscillator, folding, ζ = {zc:g}")
        for vk, mk in zip(RUN_SPEEDS, "sDv", strict=False):
            pts = sorted((v for v in runs.values() if v["kind"] == "folding" and v["speed_kmh"] == vk),
                         key=lambda p: p["span"])
            x = np.array([f1 * p["span"] / (vk * KMH_TO_M_S) for p in pts])
            a.plot(x, [p["ratio_median"] for p in pts], mk + ":", color="C1", ms=4, lw=0.8, mfc="none",
                   label="targeted runs A, folding (median)" if vk == RUN_SPEEDS[0] else None)
    a.axhline(1.6, color="k", ls="-.", lw=0.8)
    a.set_xlim(0, 1.5)
    a.set_title("our model against f·Lb/V (folding in orange)")
    a.set_xlabel(f"f·Lb/V with f = {f1:.2f} Hz")
    a.grid(alpha=0.3)
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--procs", type=int, default=1)
    ap.add_argument("--no-runs", action="store_true", help="skip the targeted nonlinear runs "
                    "(keep those already in docs/multiple-angle.json)")
    ap.add_argument("--runs-json", type=Path, default=None,
                    help="reuse targeted runs saved as {'rows': [...], 'models_version': ...}")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    th = theory()
    sd = sdof_table()
    modes = linear_car("A")[6]
    stored = stored_ratios()
    res = {"theory": th, "sdof": sd, "modes_A": modes, "stored": stored}
    if args.runs_json is not None:
        saved = json.loads(args.runs_json.read_text())
        res["runs"], res["runs_models_version"] = saved["rows"], saved["models_version"]
        res["runs_summary"] = summarise_runs(saved["rows"])
    elif not args.no_runs:
        from sweep.engine.store import models_version

        t1 = time.perf_counter()
        res["runs"] = targeted_runs(args.procs)
        res["runs_wall_s"] = time.perf_counter() - t1
        res["runs_summary"] = summarise_runs(res["runs"])
        res["runs_models_version"] = models_version()
    elif JSON_OUT.exists():
        old = json.loads(JSON_OUT.read_text())
        for k in ("runs", "runs_summary", "runs_models_version"):
            if k in old:
                res[k] = old[k]
    FIG.mkdir(parents=True, exist_ok=True)
    fig_main(th, stored, res.get("runs_summary"), FIG / "multiple-angle.png")
    fig_sdof(sd, modes, stored, res.get("runs_summary"), FIG / "multiple-angle-sdof.png")
    res["wall_s"] = time.perf_counter() - t0
    JSON_OUT.write_text(json.dumps(res, indent=1, allow_nan=True))
    print(f"wrote {JSON_OUT.relative_to(ROOT)} and figures in {res['wall_s']:.0f} s")
    return res


if __name__ == "__main__":
    main()

"""Vehicle-model validation and calibration record (issue 3, items 6-7).

Runs every study of docs/validation-vehicle.md and writes its figures to ``docs/figures/`` and
its numbers to ``docs/validation-vehicle.json``::

    python workflows/validate_vehicle.py            # everything, ~1-2 min on 2 processes
    python workflows/validate_vehicle.py --procs 1  # one core
    python workflows/validate_vehicle.py --only sine,kink
    python workflows/validate_vehicle.py --set vehicle.axle_spin=inertial --out /tmp/vv.json

Studies
-------
0. calibration  vehicle A, linear structure feq = 10 Hz, 260 km/h, tapered sine at 0.5, 1.0,
                2.0 Hz: small scan of the open stopper/rail parameters (the calibration subset).
1. sine         limit amplitude of A (before and after calibration), B, C at 0.5-2.0 Hz on
                the same near-rigid structure, vs Eq. (2) at T = 1/f; PSA at the limit.
2. kink         single-angle theta_lim at 120-500 km/h for A, B, C vs 4700/V; fit c/V.
3. mechanism    time histories of two derailing runs (A at 0.5 and 2.0 Hz, at their limits).
4. convergence  0.5, 1.0 and 2.0 Hz limits of A at dt = 5e-4 (default), 2.5e-4 and 1.25e-4 s.
5. spot         nonlinear structure (feq = 1 Hz, khy = 0.3) under sines, and two seismic
                waves (synthetic-L2-spII-G3, p695-kobe-nishiakashi-000) scaled in PGA:
                PSA at the limit vs Eq. (2) at T'eq.

Limit search: a coarse ladder (sine/seismic 1 m/s^2, kink 2 mrad); the first derailing step is
checked for monotonicity by running the next two steps too; then bisection between the last
safe and the first derailing step down to 1/8 of the ladder step. Every ladder outcome is kept
in the JSON, so non-monotone cases are visible.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FIG = ROOT / "docs" / "figures"
JSON_OUT = ROOT / "docs" / "validation-vehicle.json"

V_REF_KMH = 260.0
SINE_FREQS = (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0)
CAL_FREQS = (0.5, 1.0, 2.0)
KINK_SPEEDS = (120.0, 160.0, 200.0, 260.0, 300.0, 360.0, 420.0, 500.0)
SINE_STEP, SINE_MAX = 1.0, 20.0  # m/s^2
KINK_STEP, KINK_MAX = 2.0, 80.0  # mrad
PGA_STEP, PGA_MAX = 1.0, 20.0  # m/s^2
STIFF = {"khy": "linear", "feq": 10.0}
NONLIN = {"khy": 0.3, "feq": 1.0}
SEISMIC = ("synthetic-L2-spII-G3", "p695-kobe-nishiakashi-000")
# values before calibration (the YAML now holds the calibrated ones)
BEFORE = {"vehicle": {"sec_lat_k": 2.0e6, "sec_lat_gap": 0.03}, "contact": {"rail_tilt_stiffness": 3.0e7}}
# calibration scan (vehicle A, calibration subset only)
SCAN_K = (2.0e6, 3.5e6, 5.0e6, 7.0e6)
SCAN_KT = (1.5e7, 3.0e7, 5.0e7)
SCAN_GAP = (0.025, 0.035)  # at the chosen k, kt
CHOSEN = {"sec_lat_k": 2.0e6, "rail_tilt_stiffness": 3.0e7, "sec_lat_gap": 0.03}  # = the defaults
TIE = 0.05  # rms log error treated as a tie in the calibration pick
DT_CHECK = 2.5e-4  # the calibration subset's 2 Hz limit must also hold at half the (5e-4 s) step


def eq2(T: float) -> float:
    """Paper Eq. (2): alpha_lim [m/s^2] at the predominant period T'eq [s] (0.1-5 s)."""
    if T < 0.4:
        return 7.22
    if T < 1.5:
        return 8.56 - 3.33 * T
    if T < 2.0:
        return 3.56
    return 1.48 + 1.04 * T


# ------------------------------------------------------------------------------------------
# single runs (executed in the worker processes)
# ------------------------------------------------------------------------------------------
# config overrides applied to every case (``--set``; e.g. ``vehicle.axle_spin=inertial``); set
# before the first case (``_base`` caches per process)
OVERRIDES: list[str] = []
# integrator step of every case that names none (``--dt``; e.g. 1.25e-4, the converged
# reference of docs/performance.md); None: the model's default
DT_OVERRIDE: list[float | None] = [None]


@functools.cache
def _base(vehicle: str):
    from sweep.config import compose

    c = compose([f"vehicle={vehicle}", *OVERRIDES])
    return c.vehicle, c.contact


def _params(vehicle: str, veh_over: tuple = (), wr_over: tuple = ()):
    v, w = _base(vehicle)
    return dataclasses.replace(v, **dict(veh_over)), dataclasses.replace(w, **dict(wr_over))


def _structure(spec):
    from models.structure import StructureParams

    return None if spec is None else StructureParams(**dict(spec))


@functools.cache
def _seismic(name: str):
    from sweep.config import compose
    from sweep.waves import load_wave

    rec = load_wave(compose([f"wave={name}"]).wave)
    return np.asarray(rec.acc, dtype=float), float(rec.dt), float(np.max(np.abs(rec.acc)))


def _sine(freq: float, amp: float):
    from models.excitation import SineWaveParams, sine_wave

    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=amp, dt=0.01))
    return ag, 0.01


def run_case(case: dict, x: float, histories: bool = False):
    """One simulate() call: case describes everything but the amplitude/angle ``x``."""
    from models.simulate import simulate
    from models.track import TrackParams

    veh, wr = _params(case["vehicle"], case.get("veh_over", ()), case.get("wr_over", ()))
    speed = case.get("speed_kmh", V_REF_KMH) / 3.6
    dt = case.get("dt") or DT_OVERRIDE[0]
    if case["kind"] == "sine":
        ag, dti = _sine(case["freq"], x)
        return simulate(veh, wr, _structure(case.get("structure", tuple(STIFF.items()))), ag, dti, speed,
                        dt=dt, histories=histories)
    if case["kind"] == "seismic":
        acc, dti, pga = _seismic(case["wave"])
        return simulate(veh, wr, _structure(case["structure"]), acc * (x / pga), dti, speed,
                        dt=dt, histories=histories, t_end=(acc.size - 1) * dti + 3.0)
    # kink on a rigid track: first kink 15 m ahead of the car centre, run 100 m past it
    tp = TrackParams(shape="single", angle_mrad=x, boundary_position=15.0)
    n = int((15.0 + 100.0) / speed / 0.01) + 1
    return simulate(veh, wr, None, np.zeros(n), 0.01, speed, tp, dt=dt, histories=histories)


def find_limit(case: dict) -> dict:
    """Smallest derailing x: coarse ladder (+2 monotonicity checks), then bisection."""
    step, xmax = {"sine": (SINE_STEP, SINE_MAX), "kink": (KINK_STEP, KINK_MAX),
                  "seismic": (PGA_STEP, PGA_MAX)}[case["kind"]]
    ladder = [step * (i + 1) for i in range(int(round(xmax / step)))]
    t0 = time.perf_counter()
    runs: dict[float, dict] = {}

    def outcome(x):
        r = run_case(case, x)
        runs[x] = {"derailed": r.derailed, "t_derail": r.t_derail, "max_lift": r.max_lift,
                   "max_lateral": r.max_lateral, "psa": r.psa, "teq_prime": r.teq_prime, "fs": r.fs,
                   "status": r.status}
        return r.derailed

    first = None
    for i, x in enumerate(ladder):
        d = outcome(x)
        if d and first is None:
            first = i
        if first is not None and i >= first + 2:
            break
    out = dict(case)
    out.pop("veh_over", None)
    out.pop("wr_over", None)
    out["ladder_step"] = step
    if first is None:
        out.update(limit=float("nan"), coarse_limit=float("nan"), monotone=True)
    else:
        above = [runs[x]["derailed"] for x in ladder[first:first + 3] if x in runs]
        lo = ladder[first - 1] if first > 0 else 0.0
        hi = ladder[first]
        while hi - lo > step / 8 * 1.0001:
            mid = 0.5 * (lo + hi)
            if outcome(mid):
                hi = mid
            else:
                lo = mid
        out.update(limit=hi, coarse_limit=ladder[first], monotone=all(above), last_safe=lo)
        at = runs[hi]
        out.update(psa=at["psa"], teq_prime=at["teq_prime"], fs=at["fs"], t_derail=at["t_derail"])
    out["runs"] = {f"{k:.4g}": v for k, v in sorted(runs.items())}
    out["n_runs"] = len(runs)
    out["wall_s"] = time.perf_counter() - t0
    return out


def _warm(_=None):
    from models.simulate import warmup

    warmup()


# ------------------------------------------------------------------------------------------
# study definitions
# ------------------------------------------------------------------------------------------
def _before(vehicle: str = "A") -> dict:
    return {"vehicle": vehicle, "veh_over": tuple(BEFORE["vehicle"].items()),
            "wr_over": tuple(BEFORE["contact"].items())}


def cases_calibration() -> list[dict]:
    out = []
    grid = [(k, kt, 0.03) for k in SCAN_K for kt in SCAN_KT]
    grid += [(CHOSEN["sec_lat_k"], CHOSEN["rail_tilt_stiffness"], g) for g in SCAN_GAP]
    for k, kt, gap in grid:
        for f, dt in [(f, None) for f in CAL_FREQS] + [(2.0, DT_CHECK)]:
            out.append({"study": "calibration", "kind": "sine", "vehicle": "A", "freq": f, "dt": dt,
                        "veh_over": (("sec_lat_k", k), ("sec_lat_gap", gap)),
                        "wr_over": (("rail_tilt_stiffness", kt),),
                        "sec_lat_k": k, "sec_lat_gap": gap, "rail_tilt_stiffness": kt})
    return out


def cases_sine() -> list[dict]:
    out = []
    for f in SINE_FREQS:
        out.append({"study": "sine", "kind": "sine", "label": "A (before)", "freq": f, **_before("A")})
        for v in "ABC":
            out.append({"study": "sine", "kind": "sine", "label": v, "vehicle": v, "freq": f})
    return out


def cases_kink() -> list[dict]:
    out = []
    for V in KINK_SPEEDS:
        out.append({"study": "kink", "kind": "kink", "label": "A (before)", "speed_kmh": V, **_before("A")})
        for v in "ABC":
            out.append({"study": "kink", "kind": "kink", "label": v, "vehicle": v, "speed_kmh": V})
    return out


def cases_convergence() -> list[dict]:
    return [{"study": "convergence", "kind": "sine", "label": "A", "vehicle": "A", "freq": f, "dt": dt}
            for f in CAL_FREQS for dt in (5e-4, 2.5e-4, 1.25e-4)]


def cases_spot() -> list[dict]:
    out = [{"study": "spot", "kind": "sine", "label": f"A sine {f:g} Hz, feq=1 khy=0.3", "vehicle": "A",
            "freq": f, "structure": tuple(NONLIN.items())} for f in CAL_FREQS]
    for w in SEISMIC:
        for name, st in (("feq=1 khy=0.3", NONLIN), ("feq=10 linear", STIFF)):
            out.append({"study": "spot", "kind": "seismic", "label": f"A {w}, {name}", "vehicle": "A",
                        "wave": w, "structure": tuple(st.items())})
    return out


STUDIES = {"calibration": cases_calibration, "sine": cases_sine, "kink": cases_kink,
           "convergence": cases_convergence, "spot": cases_spot}


# ------------------------------------------------------------------------------------------
# analysis and figures
# ------------------------------------------------------------------------------------------
def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def fit_c(speeds, thetas) -> float:
    """Least-squares c [mrad km/h] of theta = c / V."""
    v = np.asarray(speeds, float)
    th = np.asarray(thetas, float)
    ok = np.isfinite(th)
    return float(np.sum(th[ok] / v[ok]) / np.sum(1.0 / v[ok] ** 2))


def summarise(res: dict) -> dict:
    s: dict = {}
    if "calibration" in res:
        rows = res["calibration"]
        combos = {}
        for r in rows:
            key = (r["sec_lat_k"], r["rail_tilt_stiffness"], r["sec_lat_gap"])
            combos.setdefault(key, {})[(r["freq"], r["dt"])] = r["limit"]
        table = []
        for (k, kt, gap), lim in combos.items():
            ls = [lim[(f, None)] for f in CAL_FREQS]
            err = math.sqrt(np.mean([math.log(L / eq2(1 / f)) ** 2
                                     for L, f in zip(ls, CAL_FREQS, strict=True)]))
            half = lim[(2.0, DT_CHECK)]
            table.append({"sec_lat_k": k, "rail_tilt_stiffness": kt, "sec_lat_gap": gap,
                          "limits": dict(zip([str(f) for f in CAL_FREQS], ls, strict=True)),
                          "limit_2Hz_half_dt": half,
                          "dt_converged": abs(half - ls[-1]) < SINE_STEP, "rms_log_err_vs_eq2": err})
        s["calibration_scan"] = table
        # selection rule: smallest error among the dt-converged points of the stiffness scan
        ok = [r for r in table if r["dt_converged"] and r["sec_lat_gap"] == 0.03]
        best = None
        if ok:
            # ties (within TIE in rms log error, ~ the 2 Hz scatter) go to the point that
            # changes the fewest parameters from their pre-calibration values
            e0 = min(r["rms_log_err_vs_eq2"] for r in ok)
            near = [r for r in ok if r["rms_log_err_vs_eq2"] <= e0 + TIE]

            def n_changed(r):
                return sum(r[k] != v for k, v in {**BEFORE["vehicle"], **BEFORE["contact"]}.items())

            best = min(near, key=lambda r: (n_changed(r), r["rms_log_err_vs_eq2"]))
        s["calibration_rule_pick"] = best
        s["calibration_chosen"] = CHOSEN
    if "sine" in res:
        tab = {}
        for r in res["sine"]:
            tab.setdefault(r["label"], {})[str(r["freq"])] = {
                "limit": r["limit"], "psa": r.get("psa"), "monotone": r["monotone"],
                "eq2": eq2(1.0 / r["freq"]), "ratio_to_eq2": r["limit"] / eq2(1.0 / r["freq"])}
        s["sine_limits"] = tab
        # whole-curve agreement (all 7 frequencies; calibration and validation frequencies apart)
        s["sine_rms_log_err_vs_eq2"] = {
            lab: {part: math.sqrt(np.mean([math.log(v["ratio_to_eq2"]) ** 2 for f, v in rows.items()
                                           if (float(f) in CAL_FREQS) == (part == "calibration")]))
                  for part in ("calibration", "validation")}
            for lab, rows in tab.items()}
    if "kink" in res:
        tab, fits = {}, {}
        for r in res["kink"]:
            V = r["speed_kmh"]
            tab.setdefault(r["label"], {})[str(int(V))] = {
                "theta_lim_mrad": r["limit"], "monotone": r["monotone"], "bound_4700_over_V": 4700.0 / V,
                "V_theta_m_s": V / 3.6 * r["limit"] * 1e-3}
        for lab, rows in tab.items():
            sp = [float(k) for k in rows]
            th = [rows[k]["theta_lim_mrad"] for k in rows]
            fits[lab] = fit_c(sp, th)
        s["kink_limits"] = tab
        s["kink_fit_c"] = fits
    if "convergence" in res:
        s["convergence"] = [{"freq": r["freq"], "dt": r["dt"], "limit": r["limit"],
                             "coarse_limit": r["coarse_limit"]} for r in res["convergence"]]
    if "spot" in res:
        s["spot"] = [{"label": r["label"], "limit": r["limit"], "psa": r.get("psa"),
                      "teq_prime": r.get("teq_prime"),
                      "eq2_at_teq": eq2(r["teq_prime"]) if r.get("teq_prime") and
                      math.isfinite(r["teq_prime"]) else None} for r in res["spot"]]
    return s


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def fig_calibration(res):
    plt = _plt()
    rows = res["calibration"]
    kc, ktc = CHOSEN["sec_lat_k"], CHOSEN["rail_tilt_stiffness"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for j, f in enumerate(CAL_FREQS):
        for kt, ls in zip(SCAN_KT, (":", "-", "--"), strict=True):
            pts = sorted((r["sec_lat_k"], r["limit"]) for r in rows if r["freq"] == f and r["dt"] is None
                         and r["rail_tilt_stiffness"] == kt and r["sec_lat_gap"] == 0.03)
            x, y = zip(*pts, strict=True)
            ax[0].plot(np.array(x) / 1e6, y, ls, marker="os^"[j], color=f"C{j}",
                       label=f"{f:g} Hz, k_t = {kt / 1e6:g} MN/m")
        ax[0].axhline(eq2(1 / f), color=f"C{j}", lw=4, alpha=0.2)
    pts = sorted((r["sec_lat_k"], r["limit"]) for r in rows if r["dt"] == DT_CHECK
                 and r["rail_tilt_stiffness"] == ktc and r["sec_lat_gap"] == 0.03)
    x, y = zip(*pts, strict=True)
    ax[0].plot(np.array(x) / 1e6, y, "^", mfc="none", mec="k", ms=9,
               label=f"2 Hz, k_t = {ktc / 1e6:g} MN/m, dt = {DT_CHECK:g} s")
    ax[0].axvline(kc / 1e6, color="k", lw=0.8)
    ax[0].set_xlabel("secondary lateral stopper stiffness sec_lat_k [MN/m] (gap 30 mm)")
    ax[0].set_ylabel("sine limit amplitude [m/s²]")
    ax[0].set_title("calibration subset: A, feq=10 Hz linear, 260 km/h\n"
                    "(bands: Eq. (2) at T=1/f; vertical line: chosen)")
    ax[0].legend(fontsize=6)
    ax[0].grid(alpha=0.3)
    for j, f in enumerate(CAL_FREQS):
        pts = sorted((r["sec_lat_gap"], r["limit"]) for r in rows if r["freq"] == f and r["dt"] is None
                     and r["sec_lat_k"] == kc and r["rail_tilt_stiffness"] == ktc)
        x, y = zip(*pts, strict=True)
        ax[1].plot(np.array(x) * 1e3, y, marker="os^"[j], label=f"{f:g} Hz")
        ax[1].axhline(eq2(1 / f), color=f"C{j}", lw=4, alpha=0.2)
    ax[1].set_xlabel(f"stopper gap sec_lat_gap [mm] (k = {kc / 1e6:g} MN/m, k_t = {ktc / 1e6:g} MN/m)")
    ax[1].set_ylabel("sine limit amplitude [m/s²]")
    ax[1].set_title("gap sensitivity at the chosen stiffnesses")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-calibration-scan.png", dpi=100)
    plt.close(fig)


def fig_sine(res):
    plt = _plt()
    rows = res["sine"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ff = np.linspace(0.4, 2.2, 200)
    ax[0].plot(ff, [eq2(1 / f) for f in ff], "k-", lw=2, label="Eq. (2) at T = 1/f")
    style = {"A (before)": ("0.6", "x", ":"), "A": ("C0", "o", "-"), "B": ("C1", "s", "-"),
             "C": ("C2", "^", "-")}
    for lab, (c, m, ls) in style.items():
        pts = sorted((r["freq"], r["limit"], r.get("psa", np.nan), r["monotone"]) for r in rows
                     if r["label"] == lab)
        f, lim, psa, mono = map(np.array, zip(*pts, strict=True))
        ax[0].plot(f, lim, ls, color=c, marker=m, label=f"{lab}")
        nm = ~mono.astype(bool)
        if nm.any():
            ax[0].plot(f[nm], lim[nm], "o", mfc="none", mec="r", ms=11)
        if lab != "A (before)":
            ax[1].plot(1 / f, psa, ls, color=c, marker=m, label=f"{lab}: PSA at the limit")
    for f in CAL_FREQS:
        ax[0].axvline(f, color="k", lw=0.5, alpha=0.3)
    ax[0].set_xlabel("sine frequency f [Hz]")
    ax[0].set_ylabel("limit input amplitude [m/s²]")
    ax[0].set_title("sine limits, feq=10 Hz linear structure, 260 km/h\n"
                    "(thin lines: calibration frequencies, A only; red ring: non-monotone ladder)")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    TT = np.linspace(0.3, 2.5, 300)
    ax[1].plot(TT, [eq2(t) for t in TT], "k-", lw=2, label="Eq. (2)")
    ax[1].set_xlabel("T = 1/f [s] (≈ T'eq for a near-rigid structure)")
    ax[1].set_ylabel("PSA at the limit [m/s²]")
    ax[1].set_title("structure-top PSA at the limit vs Eq. (2)")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-sine-limits.png", dpi=100)
    plt.close(fig)


def fig_kink(res, summary):
    plt = _plt()
    rows = res["kink"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    VV = np.linspace(110, 510, 200)
    ax[0].plot(VV, 4700 / VV, "k-", lw=2, label="4700/V (paper)")
    ax[1].axhline(4700 / 3.6e3, color="k", lw=2, label="V·θ at 4700/V = 1.31 m/s")
    style = {"A (before)": ("0.6", "x", ":"), "A": ("C0", "o", "-"), "B": ("C1", "s", "-"),
             "C": ("C2", "^", "-")}
    for lab, (c, m, ls) in style.items():
        pts = sorted((r["speed_kmh"], r["limit"], r["monotone"]) for r in rows if r["label"] == lab)
        V, th, mono = map(np.array, zip(*pts, strict=True))
        cfit = summary["kink_fit_c"][lab]
        ax[0].plot(V, th, ls, color=c, marker=m, label=f"{lab}: fit c/V, c = {cfit:.0f}")
        ax[0].plot(VV, cfit / VV, "--", color=c, lw=0.7)
        nm = ~mono.astype(bool)
        if nm.any():
            ax[0].plot(V[nm], th[nm], "o", mfc="none", mec="r", ms=11)
        ax[1].plot(V, V / 3.6 * th * 1e-3, ls, color=c, marker=m, label=lab)
    ax[0].set_xlabel("V [km/h]")
    ax[0].set_ylabel("θ_lim [mrad]")
    ax[0].set_title("single-angle kink, rigid track (red ring: non-monotone ladder)")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    ax[1].set_xlabel("V [km/h]")
    ax[1].set_ylabel("V·θ_lim [m/s]")
    ax[1].set_title("lateral velocity step at the kink")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-kink-limits.png", dpi=100)
    plt.close(fig)


def mechanism(res) -> dict:
    """Histories of A at its 0.5 and 2.0 Hz limits; returns the event times."""
    plt = _plt()
    lims = {r["freq"]: r["limit"] for r in res["sine"] if r["label"] == "A"}
    wr_flange = _params("A")[1].flange_height
    fig, axes = plt.subplots(5, 2, figsize=(12, 12), sharex="col")
    events = {}
    for col, f in enumerate((0.5, 2.0)):
        amp = lims[f]
        r = run_case({"kind": "sine", "vehicle": "A", "freq": f}, amp, histories=True)
        h = r.histories
        t = h["time"]
        lift, lat = h["lift"], h["lateral"]
        maxlift = np.nanmax(np.where(np.isfinite(lift), lift, -np.inf), axis=1)
        maxlat = np.nanmax(np.where(np.isfinite(lat), np.abs(lat), -np.inf), axis=1)

        def first(mask, t=t):
            i = np.flatnonzero(mask)
            return float(t[i[0]]) if i.size else None

        ev = {"amplitude": amp, "derailed": r.derailed, "t_derail": r.t_derail,
              "t_lift_1mm": first(maxlift > 1e-3), "t_lift_flange": first(maxlift > wr_flange),
              "t_lateral_70mm": first(maxlat >= 0.07)}
        k = int(np.nanargmax(np.where(np.isfinite(lift), lift, -np.inf).max(axis=0)))
        ev["climbing_wheel"] = {"wheelset": k // 2, "side": "left" if k % 2 == 0 else "right"}
        events[f"{f:g} Hz"] = ev
        a = axes[:, col]
        a[0].plot(t, h["ground_acc"], "k", lw=0.7, label="ground")
        a[0].plot(t, h["structure_acc"], "C3", lw=0.7, label="structure top (abs.)")
        a[0].set_ylabel("acc. [m/s²]")
        a[0].set_title(f"vehicle A, {f:g} Hz sine at its limit {amp:g} m/s² (260 km/h, feq=10 Hz)")
        a[0].legend(fontsize=7, loc="upper left")
        a[1].plot(t, h["body_y"] * 1e3, "C0", lw=0.8, label="body y [mm]")
        ax2 = a[1].twinx()
        ax2.plot(t, np.degrees(h["body_roll"]), "C1", lw=0.8)
        ax2.set_ylabel("body roll [deg]", color="C1")
        a[1].set_ylabel("body y [mm]", color="C0")
        for w in range(8):
            a[2].plot(t, lift[:, w] * 1e3, lw=0.7, color=f"C{w // 2}", ls="-" if w % 2 == 0 else "--")
        a[2].axhline(wr_flange * 1e3, color="k", lw=0.8, ls=":")
        a[2].set_ylabel("wheel lift [mm]\n(solid L, dashed R)")
        for i in range(4):
            a[3].plot(t, lat[:, i] * 1e3, lw=0.8, color=f"C{i}", label=f"wheelset {i}")
        a[3].axhline(70, color="k", lw=0.8, ls=":")
        a[3].axhline(-70, color="k", lw=0.8, ls=":")
        a[3].set_ylabel("wheel-rail lateral [mm]")
        a[3].legend(fontsize=7, loc="upper left")
        Q, P = h["Q"][:, k], h["P"][:, k]
        with np.errstate(divide="ignore", invalid="ignore"):
            qp = np.where(P > 1e3, Q / P, np.nan)
        a[4].plot(t, P / 1e3, "C0", lw=0.7, label=f"P, wheel {k} [kN]")
        a[4].plot(t, Q / 1e3, "C3", lw=0.7, label=f"Q, wheel {k} [kN]")
        a[4].set_ylabel("force [kN]")
        a[4].set_xlabel("time [s]")
        ax3 = a[4].twinx()
        ax3.plot(t, qp, "k", lw=0.5, alpha=0.5)
        ax3.set_ylim(-3, 3)
        ax3.set_ylabel("Q/P (P > 1 kN)")
        a[4].legend(fontsize=7, loc="upper left")
        for ai in a:
            for key, c in (("t_lift_flange", "m"), ("t_lateral_70mm", "r")):
                if ev[key] is not None:
                    ai.axvline(ev[key], color=c, lw=0.8, alpha=0.7)
        lo = (ev["t_lift_1mm"] or 0.0) - 2.0 / f
        a[0].set_xlim(max(0.0, lo), (ev["t_derail"] if math.isfinite(ev["t_derail"]) else t[-1]) + 0.5)
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-derailment-sequence.png", dpi=100)
    plt.close(fig)
    return events


def fig_convergence(res):
    plt = _plt()
    rows = res["convergence"]
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for f, m in zip(CAL_FREQS, "^os", strict=True):
        pts = sorted((r["dt"], r["limit"]) for r in rows if r["freq"] == f)
        dt, lim = zip(*pts, strict=True)
        ax.errorbar(np.array(dt) * 1e4, lim, yerr=SINE_STEP / 8, marker=m, capsize=3, label=f"{f:g} Hz")
    ax.set_xlabel("dt [1e-4 s]")
    ax.set_ylabel("limit amplitude [m/s²]")
    ax.set_title("time-step convergence (A, feq=10 Hz, 260 km/h)\nerror bars: bisection resolution")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-dt-convergence.png", dpi=100)
    plt.close(fig)


def fig_spot(res):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    TT = np.linspace(0.1, 5.0, 400)
    ax.plot(TT, [eq2(t) for t in TT], "k-", lw=2, label="Eq. (2)")
    for r in res["sine"]:
        if r["label"] == "A" and r.get("teq_prime") is not None:
            ax.plot(r["teq_prime"], r["psa"], "o", color="C0", ms=4)
    ax.plot([], [], "o", color="C0", ms=4, label="A sine, feq=10 Hz linear (study 1)")
    marks = {"sine": "s", "synthetic-L2-spII-G3": "^", "p695-kobe-nishiakashi-000": "v"}
    for i, r in enumerate(res["spot"]):
        if not math.isfinite(r["limit"]):
            continue
        m = marks["sine"] if r["kind"] == "sine" else marks[r["wave"]]
        ax.plot(r["teq_prime"], r["psa"], m, ms=8, color=f"C{i + 1}", label=r["label"])
    ax.set_xscale("log")
    ax.set_xlabel("T'eq = 2π sqrt(PSD/PSA) at the limit [s]")
    ax.set_ylabel("PSA at the limit [m/s²]")
    ax.set_title("spot checks: nonlinear structure and seismic waves (A, 260 km/h)")
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(FIG / "vehicle-spot-checks.png", dpi=100)
    plt.close(fig)


# ------------------------------------------------------------------------------------------
def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--procs", type=int, default=2)
    ap.add_argument("--only", default=",".join(STUDIES), help="comma list of " + ", ".join(STUDIES))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="config override for every case (repeatable), e.g. "
                         "vehicle.axle_spin=inertial; the record then goes to --out only, "
                         "without figures")
    ap.add_argument("--dt", type=float, default=None,
                    help="integrator step [s] of every case that names none (a convergence "
                         "reference, e.g. 1.25e-4); the record then goes to --out only")
    ap.add_argument("--out", default=None, help=f"JSON record (default {JSON_OUT.relative_to(ROOT)})")
    args = ap.parse_args(argv)
    OVERRIDES[:] = args.set
    DT_OVERRIDE[0] = args.dt
    json_out = Path(args.out) if args.out else JSON_OUT
    if (args.set or args.dt) and not args.out:
        ap.error("--set and --dt need --out (the default record is the default configuration's)")
    if args.set:
        _base("A")  # a bad override fails here, before any run
    only = [s for s in args.only.split(",") if s]
    if "sine" not in only and any(s in only for s in ("spot",)):
        only.insert(0, "sine")
    t0 = time.perf_counter()
    cases = [c for s in only for c in STUDIES[s]()]
    # longest first, for load balance
    cases.sort(key=lambda c: (c["kind"] != "seismic", c.get("dt") is None, c["kind"] == "kink"))
    with Pool(args.procs) as pool:
        pool.map(_warm, range(args.procs))
        results = pool.map(find_limit, cases, chunksize=1)
    res: dict = {}
    for r in results:
        res.setdefault(r["study"], []).append(r)
    summary = summarise(res)
    if not (args.set or args.dt):  # figures and the mechanism histories are the default record's
        FIG.mkdir(parents=True, exist_ok=True)
        if "calibration" in res:
            fig_calibration(res)
        if "sine" in res:
            fig_sine(res)
            summary["mechanism"] = mechanism(res)
        if "kink" in res:
            fig_kink(res, summary)
        if "convergence" in res:
            fig_convergence(res)
        if "spot" in res:
            fig_spot(res)
    out = {"summary": summary, "studies": res, "wall_s": time.perf_counter() - t0,
           "n_runs": int(sum(r["n_runs"] for r in results)),
           "settings": {"speed_kmh": V_REF_KMH, "sine": "3+5+3 cycles, linear taper, tail 2 s, dt_in 0.01 s",
                        "ladders": {"sine": SINE_STEP, "kink_mrad": KINK_STEP, "pga": PGA_STEP},
                        "refine": "bisection to ladder/8", "before": BEFORE,
                        "overrides": list(args.set), "dt": args.dt}}
    if json_out.exists() and set(only) != set(STUDIES):
        old = json.loads(json_out.read_text())  # partial rerun: keep the other studies
        old["studies"].update(_jsonable(res))
        old["summary"].update(_jsonable(summary))
        old["wall_s_partial"] = out["wall_s"]
        out = old
    json_out.write_text(json.dumps(_jsonable(out), indent=1))
    print(json.dumps(_jsonable(summary), indent=1))
    print(f"{out.get('n_runs')} runs, {time.perf_counter() - t0:.0f} s")
    return out


if __name__ == "__main__":
    main()

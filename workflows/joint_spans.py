"""Joint-span doglegs against the multiple-angle rule (issue 19, item 4).

The screening of the shipped line calls every rotation ``multiple`` (another node within
40 m), so its limit is theta_lim0 / 1.6 = 4700 / V / 1.6 (9.2 mrad at 320 km/h). On the line
most of those nodes are the ends of the 6 m joint spans between 24 m rigid-frame blocks: a
block that moves sideways by d relative to its neighbours makes the kinks (+t, -t) at the joint
before it and (-t, +t) at the joint after it (t = d / 6 m), a short dogleg at each end. This
workflow runs vehicle C at 320 km/h (the line's car) on a rigid track over

* a single kink (the reference: theta_lim0 of our model);
* kink pairs (+t, -t), "parallel", at spans 2.5-40 m (the paper's multiple-angle patterns);
* the frame bump: (+t, -t) at 0 and 6 m, then (-t, +t) at 30 and 36 m (one 24 m block
  displaced between two 6 m joint spans, as on the line);
* the frame step: (+t, -t, 0 ...) a joint dogleg followed by a second one of the same sign 30 m
  later (two blocks moved in turn: a staircase).

and finds each pattern's limit angle t (smallest derailing, 0.25 mrad ladder, bisection) for
five members that differ only by numerical perturbations (kink position +-13/29 mm, time step
2.5e-4 s), to bracket the chaotic near-limit outcomes. Writes ``docs/joint-spans.json`` and
``docs/figures/joint-spans.png``::

    python workflows/joint_spans.py              # ~2 CPU min on 2 processes
"""

from __future__ import annotations

import argparse
import json
import math
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "docs" / "joint-spans.json"
FIG = ROOT / "docs" / "figures" / "joint-spans.png"
SPEED_KMH = 320.0
VEHICLE = "C"
LADDER = np.round(np.arange(2.0, 40.0 + 1e-9, 0.25), 3)  # mrad
LEAD = 15.0  # first kink this far ahead of the car centre [m]
RUN_OUT, CAR_LENGTH, SETTLE = 50.0, 25.0, 1.0  # as the differential study [m, m, s]
MEMBERS = ((0.0, 5e-4), (0.013, 5e-4), (0.029, 5e-4), (0.5, 5e-4), (0.0, 2.5e-4))
SPANS = (2.5, 5.0, 6.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0)


def patterns() -> dict[str, list[tuple[float, float]]]:
    """Name -> kinks (x [m] from the first, weight of t)."""
    out = {"single": [(0.0, 1.0)]}
    for s in SPANS:
        out[f"parallel-{s:g}m"] = [(0.0, 1.0), (s, -1.0)]
    out["frame bump (6 | 24 | 6 m)"] = [(0.0, 1.0), (6.0, -1.0), (30.0, -1.0), (36.0, 1.0)]
    out["frame step (6 | 24 | 6 m)"] = [(0.0, 1.0), (6.0, -1.0), (30.0, 1.0), (36.0, -1.0)]
    return out


def _derails(args) -> bool:
    from models.simulate import simulate
    from models.track_field import field_from_kinks
    from models.units import KMH_TO_M_S

    name, theta_mrad, member = args
    shift, dt = MEMBERS[member]
    cfg = _cfg()
    kinks = [(LEAD + shift + x, w * theta_mrad * 1e-3) for x, w in patterns()[name]]
    v = SPEED_KMH * KMH_TO_M_S
    x_last = kinks[-1][0]
    t_end = (x_last + RUN_OUT + CAR_LENGTH) / v + SETTLE
    fld = field_from_kinks(kinks, x_last + RUN_OUT + CAR_LENGTH + v * t_end + 100.0,
                           cfg.track.beta)
    r = simulate(cfg.vehicle, cfg.contact, None, np.zeros(int(t_end / 0.01) + 2), 0.01, v, fld,
                 dt=dt, t_end=t_end)
    if r.status != "ok":
        raise RuntimeError(f"{name} {theta_mrad} mrad member {member}: {r.reason}")
    return bool(r.derailed)


_CFG = []


def _cfg():
    if not _CFG:
        from sweep.config import compose

        _CFG.append(compose([f"vehicle={VEHICLE}"]))
    return _CFG[0]


def limit(name: str, member: int) -> float:
    """Smallest derailing angle of ``LADDER`` [mrad] by bisection (NaN: none up to the top)."""
    from sweep.engine.search import first_derailing

    k = first_derailing(lambda i: _derails((name, float(LADDER[i]), member)), LADDER.size)
    return float(LADDER[k]) if k >= 0 else math.nan


def _job(args):
    return args, limit(*args)


def run(procs: int) -> dict:
    jobs = [(name, m) for name in patterns() for m in range(len(MEMBERS))]
    t = time.perf_counter()
    with Pool(procs) as pool:
        res = dict(pool.map(_job, jobs))
    wall = time.perf_counter() - t
    out = {"vehicle": VEHICLE, "speed_kmh": SPEED_KMH, "ladder_mrad": [float(LADDER[0]),
           float(LADDER[-1]), 0.25], "members": [list(m) for m in MEMBERS], "wall_s": wall,
           "procs": procs, "patterns": {}}
    single = np.nanmedian([res[("single", m)] for m in range(len(MEMBERS))])
    for name in patterns():
        lims = [res[(name, m)] for m in range(len(MEMBERS))]
        med = float(np.nanmedian(lims)) if np.isfinite(lims).any() else math.nan
        out["patterns"][name] = {"limits_mrad": lims, "median_mrad": med,
                                 "single_over_this": float(single / med) if med else math.nan}
    out["theta_lim0_mrad_paper"] = 4700.0 / SPEED_KMH
    out["theta_lim_multiple_mrad_paper"] = 4700.0 / SPEED_KMH / 1.6
    return out


def figure(d: dict) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    spans = list(SPANS)
    p = d["patterns"]
    med = [p[f"parallel-{s:g}m"]["median_mrad"] for s in spans]
    lo = [np.nanmin(p[f"parallel-{s:g}m"]["limits_mrad"]) for s in spans]
    hi = [np.nanmax(p[f"parallel-{s:g}m"]["limits_mrad"]) for s in spans]
    ax.fill_between(spans, lo, hi, color="tab:red", alpha=0.2, lw=0, label="kink pair: member range")
    ax.plot(spans, med, "o-", color="tab:red", label="kink pair (+t, -t): median limit")
    s1 = p["single"]["median_mrad"]
    ax.axhline(s1, color="k", lw=1, label=f"single kink (our model): {s1:.2f} mrad")
    ax.axhline(d["theta_lim0_mrad_paper"], color="k", ls=":", lw=1,
               label=f"paper theta_lim0 = 4700/V = {d['theta_lim0_mrad_paper']:.1f} mrad")
    ax.axhline(d["theta_lim_multiple_mrad_paper"], color="tab:blue", ls="--", lw=1,
               label=f"paper multiple: theta_lim0/1.6 = {d['theta_lim_multiple_mrad_paper']:.1f} mrad")
    for name, mk in (("frame bump (6 | 24 | 6 m)", "s"), ("frame step (6 | 24 | 6 m)", "D")):
        ax.plot([6.0], [p[name]["median_mrad"]], mk, color="tab:green", ms=7, label=f"{name}: "
                f"{p[name]['median_mrad']:.2f} mrad")
    ax.axvline(6.0, color="0.6", lw=0.8)
    ax.set_xlabel("span between the kinks of a pair (m)")
    ax.set_ylabel("limit angle t (mrad)")
    ax.set_title(f"vehicle {d['vehicle']} at {d['speed_kmh']:g} km/h on a rigid track "
                 "(5 numerical members)", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(FIG, dpi=120)
    plt.close(fig)
    return FIG


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--procs", type=int, default=2)
    a = ap.parse_args(argv)
    d = run(a.procs)
    JSON_OUT.write_text(json.dumps(d, indent=1))
    figure(d)
    for name, r in d["patterns"].items():
        print(f"{name:28s} {r['median_mrad']:6.2f} mrad  single/this {r['single_over_this']:.2f}  "
              f"{r['limits_mrad']}")
    print(f"wall {d['wall_s']:.0f} s on {a.procs} processes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

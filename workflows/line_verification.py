"""Line verification as the paper ran it (issue 19): the whole-line run, the window of the
per-location check, and the agreement of the RSI screening with both; writes
``docs/line-verification.md`` and ``.json`` and the figures under ``docs/figures/``.

    python workflows/line_verification.py                 # run what is missing, then the page
    python workflows/line_verification.py --report-only   # the page from the finished stores

Every run goes through ``railsweep line`` (the sweep engine: resumable, checksummed stores):

* the whole-line running analysis, ``railsweep line mode=running`` (all entry times), in
  ``results/line/synthetic-5km/`` beside the per-location check's ``line.zarr`` (which
  ``railsweep line`` writes; run it first if it is missing);
* the per-location check on a fixed subset of locations (every ``--every``-th structure,
  offset 0) for each window of :data:`WINDOWS`, in ``results/line-window/<name>/``.

The page compares the screening (the paper's constants, and ours fitted by the paper-scale run:
``docs/reproduction/report.json``) with the whole-line run and with the per-location check.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LINE_OUT = ROOT / "results" / "line" / "synthetic-5km"
WINDOW_OUT = ROOT / "results" / "line-window"
FITTED = ROOT / "docs" / "reproduction"  # report.json of the paper-scale run
# name -> (t_before [s], t_after [s], fade [s]); "default" is the shipped check's window
# (the strongest shaking is at 3.5-15 s, median 9.3 s, so t_before = 10 s already starts most
# windows at record time 0; "whole" starts every one there)
WINDOWS = {"default": (4.0, 2.0, 2.0), "fade 4 s": (4.0, 2.0, 4.0), "12 s": (10.0, 2.0, 2.0),
           "whole": (60.0, 2.0, 2.0), "whole + 10 s after": (60.0, 10.0, 2.0)}
NEAR_M = 100.0  # [m] a derailment "at the location": within this distance of its extent


def _folder(name: str) -> Path:
    return WINDOW_OUT / name.replace(" ", "").replace("+", "-")


def _railsweep(args: list[str]) -> float:
    t = time.perf_counter()
    cmd = [sys.executable, "-m", "sweep.cli", "line", *args, "--quiet"]
    print("+", " ".join(cmd[2:]), flush=True)
    subprocess.run(cmd, check=True, cwd=ROOT)
    return time.perf_counter() - t


def subset(every: int) -> list[str]:
    """Every ``every``-th structure id of the shipped line (from the first)."""
    from sweep.studies.line import LineGrid, line_file

    return list(line_file(LineGrid()).ids[::every])


def run_all(every: int) -> dict:
    """Run (or finish) every store; returns the wall times [s] of this sitting."""
    times = {}
    if not (LINE_OUT / "line.zarr").exists():
        times["per-location check (all)"] = _railsweep([f"out={LINE_OUT}"])
    times["whole-line"] = _railsweep(["mode=running", f"out={LINE_OUT}"])
    locs = "[" + ",".join(subset(every)) + "]"
    for name, (tb, ta, fade) in WINDOWS.items():
        times[f"window {name}"] = _railsweep([
            f"line.t_before={tb}", f"line.t_after={ta}", f"line.fade={fade}",
            "line.offsets_s=[0.0]", f"line.locations={locs}", f"out={_folder(name)}"])
    return times


JOINT_SPANS = ROOT / "docs" / "joint-spans.json"  # workflows/joint_spans.py
BUMP = "frame bump (6 | 24 | 6 m)"


def bump_factor() -> float:
    """theta_lim(single) / theta_lim(frame bump) of vehicle C at 320 km/h (joint_spans.py)."""
    return float(json.loads(JOINT_SPANS.read_text())["patterns"][BUMP]["single_over_this"])


SINGLE_JSON = ROOT / "results" / "line-window" / "single-structure.json"


def _single_limit(args) -> tuple[str, float]:
    """Smallest derailing factor of the line's ladder when the car rides structure ``sid``
    alone for the whole record (the vibration study's test; bisection, NaN: none)."""
    from models.line import _spring
    from models.simulate import simulate
    from models.units import KMH_TO_M_S
    from sweep.config import compose
    from sweep.studies.line import LineGrid, loaded_line

    sid, = args
    g = LineGrid()
    cfg = compose([f"vehicle={g.vehicle}"])
    line = loaded_line(g)
    st = line.file.structures[line.file.ids.index(sid)]
    sp = _spring(st, line.model.params, st.feq, st.length)
    from models.line import GROUND_TYPES

    ag = line.ground[GROUND_TYPES.index(st.ground)]
    ladder = g.ladder()

    def derails(k: int) -> bool:
        r = simulate(cfg.vehicle, cfg.contact, sp, ladder[k] * ag, line.dt,
                     g.speed_kmh * KMH_TO_M_S)
        return bool(r.derailed)

    from sweep.engine.search import first_derailing

    k = first_derailing(derails, ladder.size)
    return sid, float(ladder[k]) if k >= 0 else math.nan


def single_structure(every: int, procs: int = 2) -> dict:
    """The single-structure limit of every ``every``-th structure (not the embankments)."""
    from multiprocessing import Pool

    from sweep.studies.line import LineGrid, line_file

    lf = line_file(LineGrid())
    ids = [s.id for s in lf.structures[::every] if s.type != "embankment"]
    t = time.perf_counter()
    with Pool(procs) as pool:
        res = dict(pool.map(_single_limit, [(i,) for i in ids]))
    out = {"limits": res, "wall_s": time.perf_counter() - t, "procs": procs}
    SINGLE_JSON.parent.mkdir(parents=True, exist_ok=True)
    SINGLE_JSON.write_text(json.dumps(out, indent=1))
    return out


def _decomposition(screen, window_store) -> dict:
    """check / RSI = (check / single structure) x (single structure / RSI), per location."""
    from sweep.report.line import precise_limits

    single = json.loads(SINGLE_JSON.read_text())
    p = precise_limits(window_store)
    ids = list(np.asarray(screen["structure"].values).astype(str))
    from sweep.line.screening import crossing

    rsi1 = np.asarray(screen["limit_scale_interp"].values, float)
    scales = np.asarray(screen["scale"].values, float)
    vib = np.asarray(screen["vibration_contribution"].values, float)
    rows = []
    for sid, chk in zip(p["structure"], p["limit"], strict=True):
        one = single["limits"].get(str(sid), math.nan)
        i = ids.index(str(sid))
        r = rsi1[i]
        rv = crossing(scales, vib[i])[2]  # the vibration term alone reaches 1
        if all(math.isfinite(v) for v in (one, float(chk), r, rv)):
            rows.append((str(sid), float(r), float(rv), float(one), float(chk)))
    a = np.array([x[1:] for x in rows])

    def med(v):
        return {"median": float(np.median(v)), "min": float(v.min()), "max": float(v.max())}

    return {"n": len(rows), "single_over_rsi1": med(a[:, 2] / a[:, 0]),
            "single_over_rsi1_vibration": med(a[:, 2] / a[:, 1]),
            "check_over_single": med(a[:, 3] / a[:, 2]), "check_over_rsi1": med(a[:, 3] / a[:, 0]),
            "wall_s": single["wall_s"],
            "rows": [dict(zip(("id", "rsi1", "rsi1_vibration", "single", "check"), x,
                              strict=True)) for x in rows]}


def _screens(variants: bool = False):
    from sweep.analysis.rsi import Limits, fitted_limits
    from sweep.line.screening import screen
    from sweep.studies.line import LineGrid, loaded_line

    g = LineGrid()
    line = loaded_line(g)
    out = {}
    todo = [("paper", Limits()), ("fitted", fitted_limits(FITTED))]
    if variants:  # the multiple-angle rule for the line's joint-span doglegs (item 4)
        todo += [(f"paper, multiple factor {bump_factor():.2f} (frame bump)",
                  Limits(multiple_factor=bump_factor())),
                 ("paper, multiple factor 1 (every rotation single)", Limits(multiple_factor=1.0))]
    for label, lim in todo:
        out[label] = screen(line, g.ladder(), float(g.speed_kmh), lim, float(g.multiple_within),
                            attrs={"line_name": g.name, "vehicle": g.vehicle})
    return out


def _at_location(screen, store) -> float:
    """Share of the locations' limit derailments within NEAR_M of the location itself."""
    from sweep.report.line_running import distance, extents

    if "x_derail" not in store:  # a store from before issue 19
        return math.nan
    li = np.asarray(store["limit_index"].values)  # (structure, offset)
    xd = np.asarray(store["x_derail"].values, float)
    ids = np.asarray(store["structure"].values).astype(str)
    ext = extents(screen)
    n = at = 0
    for i, sid in enumerate(ids):
        for o in range(li.shape[1]):
            j = int(li[i, o])
            if j >= 0 and math.isfinite(xd[i, o, j]):
                n += 1
                at += distance(ext, float(xd[i, o, j]), sid) <= NEAR_M
    return at / n if n else math.nan


def _per_location_row(screen, store, n: int = 10) -> dict:
    from sweep.report.line import check_agreement, precise_limits

    p = precise_limits(store)
    a = check_agreement(screen, p, n)
    r = a["ratio_precise_over_screening"]
    return {"n_locations": a["n_locations"], "ratio_median": r["median"], "ratio_min": r["min"],
            "ratio_max": r["max"], "spearman": a["spearman"], "hits": len(a["hits"]),
            "n": a["n"], "share_at_weakest": len(a["hits"]) / a["n"] if a["n"] else math.nan,
            "at_location": _at_location(screen, store),
            "weakest_precise": a["weakest_precise"], "weakest_screening": a["weakest_screening"]}


def _whole_line_row(screen, store, n: int = 10) -> dict:
    from sweep.report.line_running import running_agreement, running_limits

    lim = running_limits(store, screen)
    a = running_agreement(screen, lim, n)
    r = a["ratio_limit_over_rsi1"]
    return {"n_locations": a["n_t0"], "ratio_median": r["median"], "ratio_min": r["min"],
            "ratio_max": r["max"], "spearman": a["spearman_sites"], "hits": len(a["hits"]),
            "n": a["n"], "share_at_weakest": a["share_at_weakest"],
            "share_near_weakest": a["share_near_weakest"], "line_limit": a["line_limit"],
            "line_ratio": a["line_ratio"], "derailment_sites": a["derailment_sites"],
            "weakest_screening": a["weakest_screening"], "n_derailing": a["n_t0_derailing"],
            "entries": [{"t0": float(lim["t0"][k]), "limit": float(lim["limit"][k]),
                         "site": lim["site"][k], "x_m": float(lim["x"][k]),
                         "t_record": float(lim["t_record"][k])} for k in range(lim["t0"].size)]}


def _wall(store) -> dict:
    wt = np.asarray(store["wall_time"].values, float)
    st = np.asarray(store["status"].values)
    return {"cases_run": int(np.sum(st == 1)), "case_time_s": float(np.nansum(wt))}


def report(times: dict | None = None) -> dict:
    """Collect the stores into ``docs/line-verification.json`` and ``.md`` (and figures)."""
    from sweep.engine.store import open_result
    from sweep.report.line_running import write_running_report

    screens = _screens(variants=JOINT_SPANS.exists())
    out = {"times_s": times or {}, "comparisons": {}, "windows": {}, "costs": {}}
    running = open_result(LINE_OUT / "line_running.zarr")
    check = open_result(LINE_OUT / "line.zarr")
    for label, sc in screens.items():
        out["comparisons"][f"whole-line/{label}"] = _whole_line_row(sc, running)
        out["comparisons"][f"per-location/{label}"] = _per_location_row(sc, check)
    screens = {k: screens[k] for k in ("paper", "fitted")}
    if SINGLE_JSON.exists() and (_folder("default") / "line.zarr").exists():
        out["decomposition"] = _decomposition(screens["paper"],
                                              open_result(_folder("default") / "line.zarr"))
    out["costs"]["whole-line"] = _wall(running)
    out["costs"]["per-location (all)"] = _wall(check)
    for name in WINDOWS:
        p = _folder(name) / "line.zarr"
        if not p.exists():
            continue
        st = open_result(p)
        out["windows"][name] = {label: _per_location_row(sc, st) for label, sc in screens.items()}
        out["windows"][name]["window"] = WINDOWS[name]
        out["costs"][f"window {name}"] = _wall(st)
    figs = ROOT / "docs" / "figures"
    tmp = ROOT / "results" / "line-verification"
    write_running_report(tmp, screens["paper"], running, check)
    shutil.copy(tmp / "line-running-fig11.png", figs / "line-running-fig11.png")
    (ROOT / "docs" / "line-verification.json").write_text(json.dumps(out, indent=1, default=float))
    (ROOT / "docs" / "line-verification.md").write_text(render(out))
    return out


def _f(x, fmt=".2f") -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def render(d: dict) -> str:
    """The markdown page from the collected figures."""
    L = ["# Line verification (issue 19): the whole-line run, the window, the agreement", "",
         "Written by `python workflows/line_verification.py` from the stores it names; the "
         "numbers are in `docs/line-verification.json`. Everything here is SYNTHETIC: the shipped "
         "5 km line and its ground motions (docs/line.md). Vehicle C at 320 km/h, the default "
         "creep law.", "",
         "## The whole-line running analysis (`railsweep line mode=running`)", "",
         "![whole-line Fig. 11](figures/line-running-fig11.png)", "",
         "The car enters the line at record time t0 (every 2 s from -50 to 28 s; negative: "
         "it is already on the line when the record starts) and runs all 5.05 km (57 s) while "
         "the record plays; the adaptive ladder finds, for each t0, the smallest factor at "
         "which it derails, and the store keeps where (chainage, structure), when and by which "
         "wheelset.", "",
         "| t0 [s] | limit factor | derails at | km | record time [s] |", "|---|---|---|---|---|"]
    wl = d["comparisons"]["whole-line/paper"]
    for e in wl["entries"]:
        L.append(f"| {e['t0']:g} | {_f(e['limit'], '.3g')} | {e['site'] or '—'} | "
                 f"{_f(e['x_m'] / 1000.0, '.3f')} | {_f(e['t_record'], '.1f')} |")
    L += ["", "## Agreement of the RSI screening with the running analyses", "",
          "Ratio: the running analysis's limit factor over the screening's RSI = 1 factor of the "
          "same location (whole line: of the structure where the car derails at each entry "
          "time's limit). Rank: Spearman's rho (per location: over the checked locations; whole "
          "line: over the entry times, the derailment site's RSI = 1 factor against the limit). "
          "Weakest 10: how many of the screening's 10 weakest are among the analysis's 10 "
          "weakest (whole line: the distinct derailment sites, by factor). Share: the share of "
          "the analysis's first derailments (per location: its 10 weakest; whole line: each entry "
          "time's limit) that fall on the screening's 10 weakest. At the location (per location): "
          f"the share of the check's limit derailments within {NEAR_M:g} m of the location it "
          "checks (the car runs about 355 m before and 180 m after it).", "",
          "| comparison | constants | n | ratio median | ratio range | rank rho | weakest 10 common "
          "| share at the RSI's weakest 10 | derails at the location |",
          "|---|---|---|---|---|---|---|---|---|"]
    for key, r in d["comparisons"].items():
        kind, label = key.split("/", 1)
        L.append(f"| {kind} | {label} | {r['n_locations']} | {_f(r['ratio_median'])} | "
                 f"{_f(r['ratio_min'])}–{_f(r['ratio_max'])} | {_f(r['spearman'])} | "
                 f"{r['hits']} of {r['n']} | {_f(r['share_at_weakest'], '.0%')} | "
                 f"{_f(r.get('at_location', math.nan), '.0%')} |")
    L += ["", "`paper`: the paper's constants (Eq. 2, 4700/V, 1/1.6, exponents 0.7/1.8); "
          "`fitted`: ours from the paper-scale run (docs/reproduction/report.json); the "
          "`multiple factor` rows: the paper's constants with the multiple-angle factor 1.6 "
          "replaced by what our car needs on the line's joint-span pattern (docs/joint-spans.md), "
          "or by 1 (a bound: every rotation treated as single).", ""]
    if d["windows"]:
        L += ["## Window of the per-location check", "",
              "The per-location check on every third structure at offset 0, with the running "
              "window before the passage lengthened up to the whole record (`whole`: from record "
              "time 0). At a location: the share of the limit derailments within "
              f"{NEAR_M:g} m of the location itself (a long window also runs the car over the "
              "structures before it).", "",
              "| window | t_before / t_after / fade [s] | constants | ratio median | ratio range | "
              "rank rho | weakest 10 common | at the location |",
              "|---|---|---|---|---|---|---|---|"]
        for name, w in d["windows"].items():
            tb, ta, fade = w["window"]
            for label in ("paper", "fitted"):
                r = w[label]
                L.append(f"| {name} | {tb:g} / {ta:g} / {fade:g} | {label} | "
                         f"{_f(r['ratio_median'])} | {_f(r['ratio_min'])}–{_f(r['ratio_max'])} | "
                         f"{_f(r['spearman'])} | {r['hits']} of {r['n']} | "
                         f"{_f(r['at_location'], '.0%')} |")
        L.append("")
    dc = d.get("decomposition")
    if dc:
        def m(x):
            return f"{x['median']:.2f} ({x['min']:.2f}–{x['max']:.2f})"

        L += ["## The same structures alone (the test behind α_lim)", "",
              "Every third structure (not the embankments) as the vibration study tests it: its "
              "own SDOF (the line's skeleton, mass and damping), its ground type's wave, the car "
              "riding it for the whole 30 s record at 320 km/h, no kink, bisected on the line's "
              f"ladder ({dc['wall_s']:.0f} s on 2 processes). Per location, median (range) over "
              f"{dc['n']} locations:", "",
              "| ratio | median (range) | reads |", "|---|---|---|",
              f"| per-location check / RSI = 1 factor | {m(dc['check_over_rsi1'])} | the gap |",
              f"| single structure / RSI = 1 factor | {m(dc['single_over_rsi1'])} | |",
              "| single structure / the factor where the RSI's vibration term alone reaches 1 "
              f"| {m(dc['single_over_rsi1_vibration'])} | Eq. (2) against our car on the same "
              "structure (no kink on either side) |",
              f"| per-location check / single structure | {m(dc['check_over_single'])} | what "
              "the line (passing over many different structures) changes |", ""]
    L += ["## Cost", "", "| store | cases run | case time [core-s] |", "|---|---|---|"]
    for k, c in d["costs"].items():
        L.append(f"| {k} | {c['cases_run']} | {c['case_time_s']:.0f} |")
    if d.get("times_s"):
        L += ["", "Wall times of the last sitting (2 workers): " + ", ".join(
            f"{k} {v:.0f} s" for k, v in d["times_s"].items())]
    return "\n".join(L) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--report-only", action="store_true", help="no runs; the page from the stores")
    ap.add_argument("--every", type=int, default=3, help="window subset: every N-th structure")
    a = ap.parse_args(argv)
    times = None if a.report_only else run_all(a.every)
    if not a.report_only:
        times["single structures"] = single_structure(a.every)["wall_s"]
    report(times)
    print("wrote docs/line-verification.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Measure the numbers the README and docs quote, and write ``docs/performance.md``.

    python workflows/measure_performance.py              # benchmarks, quick run, test suite
    python workflows/measure_performance.py --skip tests # keep the stored test-suite figures

Run it from the repository root on the machine whose figures you want, with nothing else
running. Three parts, each stored in ``docs/performance.json`` (a part that is skipped keeps its
previous figures, with their date and machine) and rendered to ``docs/performance.md``:

* ``benchmarks``: ``pytest benchmarks/test_bench_simulate.py benchmarks/test_bench_sweep.py
  --benchmark-enable`` (pytest-benchmark; the minimum over rounds, as the benchmarks report);
* ``quick``: the README's main job, ``railsweep run`` of the quick preset on a LocalCluster, in
  a fresh folder (Numba cache warm), wall time and cases; the per-study cost per simulated
  second measured from the stores' ``wall_time`` against the nominal layout cost
  (``sweep.plan.COST_PER_SIM_SECOND``); and ``railsweep plan``'s prediction made before the run
  (``sweep.cost``, from this machine's record of earlier runs) against the measured wall time;
* ``tests``: the README's test command, ``pytest``, with its counts and wall time (JUnit XML).

Hand-entered parts (``profile``, ``levers``, ``kernel31``, ``paper``: measurements made by the
workflows they name) are kept in the JSON as they are and rendered with the rest.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PARTS = ("benchmarks", "quick", "tests")
BENCHMARKS = ("benchmarks/test_bench_simulate.py", "benchmarks/test_bench_sweep.py")


def machine() -> dict:
    """CPU model, cores, Python and the versions that shape speed."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import numpy

    from models._jit import compile_target
    from sweep.provenance import code_version

    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "numba": numba.__version__, "numpy": numpy.__version__,
            "numba_target": compile_target()["cpu_name"], "code_version": code_version(),
            "date": dt.date.today().isoformat()}


def run_benchmarks() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        js = Path(tmp) / "bench.json"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pytest", *BENCHMARKS, "--benchmark-enable",
                        f"--benchmark-json={js}", "-q", "-p", "no:cacheprovider"], cwd=ROOT,
                       check=True)
        data = json.loads(js.read_text())
    rows = [{"name": b["fullname"].split("::", 1)[1], "min_s": b["stats"]["min"],
             "median_s": b["stats"]["median"], "rounds": b["stats"]["rounds"],
             "extra": b.get("extra_info", {})} for b in data["benchmarks"]]
    return {"rows": rows, "wall_s": time.perf_counter() - t0}


def run_quick() -> dict:
    import numpy as np

    from sweep.backends.base import default_workers
    from sweep.cost import estimate
    from sweep.engine.run import build
    from sweep.engine.store import open_result
    from sweep.schema import FAILED, OK, UNSTABLE

    _, plan0, _ = build([])
    est = estimate(plan0, default_workers())  # the plan's prediction, before the run
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "quick"
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "sweep.cli", "run", f"out={out}", "--quiet"],
                       cwd=ROOT, check=True)
        wall = time.perf_counter() - t0
        _, plan, _ = build([f"out={out}"])
        studies = {}
        for name, sp in plan.studies.items():
            ds = open_result(out / f"{name}.zarr")
            ran = np.isin(ds["status"].values, (OK, UNSTABLE, FAILED))
            wt = ds["wall_time"].values[ran]
            from sweep.plan import COST_PER_SIM_SECOND

            ratio = float(wt.mean()) / sp.case_seconds
            studies[name] = {"cases_run": int(ran.sum()), "case_s_mean": float(wt.mean()),
                             "plan_case_s": sp.case_seconds,
                             "cost_per_sim_second": COST_PER_SIM_SECOND[name] * ratio,
                             "cost_per_sim_second_before": COST_PER_SIM_SECOND[name]}
    return {"wall_s": wall, "cases": plan.n_cases, "studies": studies,
            "plan": {"wall_s": est.wall_seconds, "core_s": est.core_seconds, "source": est.source,
                     "studies": {k: v["core_s"] for k, v in est.studies.items()}}}


def run_tests() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        xml = Path(tmp) / "junit.xml"
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                            f"--junitxml={xml}"], cwd=ROOT)
        wall = time.perf_counter() - t0
        suite = ET.parse(xml).getroot()
        suite = suite if suite.tag == "testsuite" else suite.find("testsuite")
        n = {k: int(suite.get(k, 0)) for k in ("tests", "failures", "errors", "skipped")}
    return {"wall_s": wall, "exit_code": r.returncode, **n,
            "passed": n["tests"] - n["failures"] - n["errors"] - n["skipped"]}


def _num(v) -> str:
    if not isinstance(v, float):
        return str(v)
    return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.4g}"


def render(data: dict) -> str:
    """docs/performance.md from the stored measurements."""
    out = ["# Performance (measured)", "",
           "Written by `python workflows/measure_performance.py` from the measurements in "
           "`docs/performance.json`; the README and docs quote these figures. Each part names "
           "the machine and the date it was measured on.", ""]

    def head(title: str, part: dict) -> None:
        m = part["machine"]
        load = (f" 1-minute load average before the part {m['load_before']} (above ~0.5 "
                "something else was running and the times are high)."
                if "load_before" in m else "")
        out.extend([f"## {title}", "", f"Measured {m['date']} on {m['cpu']} ({m['cores']} cores, "
                    f"Numba target {m['numba_target']}), Python {m['python']}, numba "
                    f"{m['numba']}, numpy {m['numpy']}, code `{m['code_version']}`.{load}", ""])

    if "tests" in data:
        t = data["tests"]
        head("Test suite (`pytest`)", t)
        out.extend(["| tests | passed | skipped | failed | errors | wall |", "|---|---|---|---|---|---|",
                    f"| {t['tests']} | {t['passed']} | {t['skipped']} | {t['failures']} | "
                    f"{t['errors']} | {t['wall_s'] / 60:.1f} min |", ""])
    if "quick" in data:
        q = data["quick"]
        head("Main job (`railsweep run`, quick preset, LocalCluster)", q)
        out.extend([f"{q['cases']:,} cases in {q['wall_s']:.0f} s ({q['wall_s'] / 60:.1f} min) "
                    "wall, Numba cache warm, analysis included.", "",
                    "| study | cases run | mean case [s] | plan's estimate [s] | cost per simulated "
                    "second, measured [s/s] | constant before [s/s] |", "|---|---|---|---|---|---|"])
        for name, s in q["studies"].items():
            out.append(f"| {name} | {s['cases_run']:,} | {s['case_s_mean']:.3f} | "
                       f"{s['plan_case_s']:.3f} | {s['cost_per_sim_second']:.4f} | "
                       f"{s['cost_per_sim_second_before']:.4f} |")
        out.append("")
        if "plan" in q:
            pl = q["plan"]
            core = sum(s["cases_run"] * s["case_s_mean"] for s in q["studies"].values())
            out.extend(["`railsweep plan` before the run (sweep.cost), against the run:", "",
                        "| | plan | measured | plan / measured |", "|---|---|---|---|",
                        f"| wall [s] | {pl['wall_s']:.0f} | {q['wall_s']:.0f} | "
                        f"{pl['wall_s'] / q['wall_s']:.2f} |",
                        f"| case time [core-s] | {pl['core_s']:.0f} | {core:.0f} | "
                        f"{pl['core_s'] / core:.2f} |", "",
                        f"The plan's figures: {pl['source']}.", ""])
    if "profile" in data:
        pr = data["profile"]
        out.extend(["## Step profile (issue 17)", "", pr["how"], "",
                    "| | " + " | ".join(c["name"] for c in pr["columns"]) + " |",
                    "|---|" + "---|" * len(pr["columns"])])
        for row in pr["rows"]:
            out.append(f"| {row} | " + " | ".join(_num(c[row]) for c in pr["columns"]) + " |")
        out.extend(["", pr["reading"], ""])
    def text_table(title: str, part: dict, columns: dict[str, str]) -> None:
        """A hand-entered part: its ``how``, a table of ``rows`` and its ``reading``."""
        out.extend([f"## {title}", "", part["how"], "", "| " + " | ".join(columns.values()) + " |",
                    "|" + "---|" * len(columns)])
        for r in part["rows"]:
            out.append("| " + " | ".join(str(r[c]) for c in columns) + " |")
        out.extend(["", part["reading"], ""])

    if "levers" in data:
        text_table("Levers (issue 17), each measured", data["levers"],
                   {"lever": "lever", "ratio": "kernel ratio", "ladders": "limit ladders",
                    "verdict": "verdict"})
    if "kernel31" in data:
        text_table("Kernel work (issue 31), each measured", data["kernel31"],
                   {"what": "what", "measured": "measured", "reading": "reading"})
    if "paper" in data:
        pa = data["paper"]
        out.extend(["## Paper scale (`railsweep run preset=paper search=adaptive`)", "", pa["how"],
                    "", "| study | cases simulated | case time [core-h] | wall [s] | plan: cases "
                    "| plan: core-h |", "|---|---|---|---|---|---|"])
        for r in pa["rows"]:
            out.append(f"| {r['study']} | {r['cases']:,} | {r['core_h']:.3f} | "
                       f"{r['wall_s'] if r['wall_s'] is not None else '-'} | "
                       f"{r['plan_cases']:,.0f} | {r['plan_core_h']:.3f} |")
        out.extend(["", pa["reading"], ""])
    if "benchmarks" in data:
        b = data["benchmarks"]
        head("Benchmarks (pytest-benchmark, minimum over rounds)", b)
        out.extend(["| benchmark | min [s] | median [s] | rounds |", "|---|---|---|---|"])
        for r in b["rows"]:
            out.append(f"| `{r['name']}` | {r['min_s']:.4g} | {r['median_s']:.4g} | {r['rounds']} |")
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip", default="", help=f"comma-separated parts to keep as stored: {PARTS}")
    ap.add_argument("--json", default="docs/performance.json")
    ap.add_argument("--md", default="docs/performance.md")
    args = ap.parse_args(argv)
    skip = {s for s in args.skip.split(",") if s}
    if skip - set(PARTS):
        print(f"measure_performance: error: --skip={args.skip}: valid parts are "
              f"{', '.join(PARTS)}", file=sys.stderr)
        return 2
    path = ROOT / args.json
    data = json.loads(path.read_text()) if path.exists() else {}
    here = machine()
    for part, fn in (("benchmarks", run_benchmarks), ("quick", run_quick), ("tests", run_tests)):
        if part in skip:
            continue
        print(f"measure_performance: {part} ...", file=sys.stderr)
        load0 = os.getloadavg()[0]
        res = fn()
        data[part] = {**res, "machine": {**here, "load_before": round(load0, 2),
                                         "load_after": round(os.getloadavg()[0], 2)}}
    path.write_text(json.dumps(data, indent=1) + "\n")
    (ROOT / args.md).write_text(render(data) + "\n")
    print(f"measure_performance: wrote {args.json} and {args.md}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

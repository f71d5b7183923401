"""Did a kernel change move a limit, or only a limit's round-off? (issue 17's ladder comparison)

    # 1. the validation record before and after the change (workflows/validate_vehicle.py)
    # 2. this, with the two code trees:
    python workflows/compare_ladders.py BEFORE.json AFTER.json \\
        --before-src /path/to/old/src --after-src src --out docs/ladder-comparison.json
    # or one code tree, two configurations (validate_vehicle.py --set for the record after):
    python workflows/compare_ladders.py docs/validation-vehicle.json AFTER.json --before-src src \\
        --after-set vehicle.axle_spin=inertial --out docs/ladder-comparison-spin.json

Near-limit runs are chaotic: a relative change of 1e-10 in the running speed can flip a case at
the limit (tests/models/test_regression_vehicle_limits.py). So "the same limit step" is the
wrong test for a change that is not bit-for-bit: a change that only moves round-off moves limits
too. This workflow lists every line whose limit (or last safe step) moved between the two
records and runs, with each code tree, the line's boundary amplitudes (both limits and both last
safe steps) at speed x (1 + e) for the seven ``e`` of :data:`E`. A moved limit is explained by
round-off when each code's own outcome flips under those perturbations at the amplitudes between
the two limits; the table and the JSON give the counts, and the summed counts show whether the
change shifts derailment one way.

Settings are those of ``workflows/validate_vehicle.py`` (its case builders and ``run_case``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from multiprocessing import Pool
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
E = (0.0, 1e-10, -1e-10, 1e-9, -1e-9, 3e-9, -3e-9)
STUDIES = ("sine", "kink", "spot", "convergence")


def key(r: dict) -> str:
    """One line of the validation record, as text."""
    parts = (r["study"], r["label"], r.get("freq"), r.get("speed_kmh"), r.get("dt"),
             r.get("wave"), json.dumps(r.get("structure")))
    return " | ".join(str(p) for p in parts if p is not None and p != "null")


def moved(before: dict, after: dict) -> list[tuple[str, list[float]]]:
    """Lines whose (limit, last safe) differ, with their boundary amplitudes (the "before
    calibration" duplicates of vehicle A are left out)."""
    old = {key(r): r for s in STUDIES for r in before["studies"].get(s, [])}
    out = []
    for s in STUDIES:
        for r in after["studies"].get(s, []):
            o = old.get(key(r))
            if o is None or "(before)" in r["label"]:
                continue
            if (o["limit"], o.get("last_safe")) != (r["limit"], r.get("last_safe")):
                amps = {o["limit"], o.get("last_safe"), r["limit"], r.get("last_safe")}
                out.append((key(r), sorted(a for a in amps if a is not None)))
    return out


def _one(job):
    k, case, x, e = job
    sys.path.insert(0, str(ROOT / "workflows"))
    import validate_vehicle as vv

    c = dict(case)
    c["speed_kmh"] = case.get("speed_kmh", vv.V_REF_KMH) * (1.0 + e)
    return k, x, int(bool(vv.run_case(c, x).derailed))


def outcomes(lines: list[tuple[str, list[float]]], procs: int) -> dict:
    """Derailing count per line and amplitude over the perturbations, with this process's code."""
    sys.path.insert(0, str(ROOT / "workflows"))
    import validate_vehicle as vv

    cases = {key(c): c for s in STUDIES for c in vv.STUDIES[s]()}
    jobs = [(k, cases[k], x, e) for k, amps in lines for x in amps for e in E]
    with Pool(procs) as pool:
        res = pool.map(_one, jobs, chunksize=1)
    out: dict = {}
    for k, x, d in res:
        out.setdefault(k, {}).setdefault(str(x), 0)
        out[k][str(x)] += d
    return out


def render(lines: list, counts: dict, n_same: int) -> list[str]:
    """The markdown table of the counts."""
    md = [f"{n_same} lines unchanged, {len(lines)} moved. Derailing runs out of {len(E)} "
          f"perturbations (speed x (1 + e), e in {', '.join(f'{e:g}' for e in E)}) at each moved "
          "line's boundary amplitudes (both limits, both last safe steps), with the code before "
          "and after:", "", "| line | amplitude | before | after |", "|---|---|---|---|"]
    tot = [0, 0]
    for k, amps in lines:
        label = k.split(" | [")[0].replace(" | ", ", ")  # the structure is in the label
        for x in amps:
            b, a = counts["before"][k][str(x)], counts["after"][k][str(x)]
            tot[0] += b
            tot[1] += a
            md.append(f"| {label} | {x:g} | {b}/{len(E)} | {a}/{len(E)} |")
    md.append(f"| all | | {tot[0]} | {tot[1]} |")
    return md


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--before-src", required=True, help="src/ folder of the code before")
    ap.add_argument("--after-src", default=str(ROOT / "src"), help="src/ folder of the code after")
    ap.add_argument("--procs", type=int, default=2)
    ap.add_argument("--out", default=None, help="JSON of the counts (default: print only)")
    ap.add_argument("--md", default=None, help="markdown page of the table")
    ap.add_argument("--title", default="Limit ladders before and after a kernel change")
    ap.add_argument("--before-set", action="append", default=[], metavar="KEY=VALUE",
                    help="config override of the runs before (validate_vehicle.py --set)")
    ap.add_argument("--after-set", action="append", default=[], metavar="KEY=VALUE",
                    help="config override of the runs after, e.g. vehicle.axle_spin=inertial")
    ap.add_argument("--_lines", help=argparse.SUPPRESS)  # the child's input
    ap.add_argument("--_set", action="append", default=[], help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._lines:  # child: count outcomes with the code on PYTHONPATH
        sys.path.insert(0, str(ROOT / "workflows"))
        import validate_vehicle as vv

        vv.OVERRIDES[:] = args._set
        print(json.dumps(outcomes(json.loads(Path(args._lines).read_text()), args.procs)))
        return 0
    before, after = (json.loads(Path(p).read_text()) for p in (args.before, args.after))
    lines = moved(before, after)
    n_same = sum(1 for s in STUDIES for r in after["studies"].get(s, [])
                 if "(before)" not in r["label"]) - len(lines)
    tmp = Path(args.out or "ladder-lines.json").with_suffix(".lines.json")
    tmp.write_text(json.dumps(lines))
    counts = {}
    for side, src, sets in (("before", args.before_src, args.before_set),
                            ("after", args.after_src, args.after_set)):
        env = {**os.environ, "PYTHONPATH": str(Path(src).resolve())}
        r = subprocess.run([sys.executable, __file__, args.before, args.after, "--before-src",
                            args.before_src, "--procs", str(args.procs), "--_lines", str(tmp),
                            *(f"--_set={x}" for x in sets)],
                           env=env, capture_output=True, text=True, check=True, cwd=ROOT)
        counts[side] = json.loads(r.stdout.strip().splitlines()[-1])
    tmp.unlink()
    md = render(lines, counts, n_same)
    print("\n".join(md))
    if args.md:
        Path(args.md).write_text(f"# {args.title}\n\nWritten by `python workflows/compare_ladders.py`"
                                 f" ({args.before} -> {args.after}).\n\n" + "\n".join(md) + "\n")
    if args.out:
        Path(args.out).write_text(json.dumps({"perturbations": list(E), "unchanged": n_same,
                                              "moved": lines, "counts": counts}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

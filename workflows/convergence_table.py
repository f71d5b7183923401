"""Limit ladders against a converged reference: issue 31's acceptance table.

Every validation line (sine 0.5-2 Hz, kinks 120-500 km/h; vehicles A, B, C) of one or more
records of ``workflows/validate_vehicle.py`` against a reference record run at a small step
(``--dt 1.25e-4``). A line passes when its limit lies within 3 % of the reference's limit plus
one bisection step (the ladder step / 8: 0.125 m/s^2, 0.25 mrad), issue 31's criterion for a
new integrator::

    python workflows/validate_vehicle.py --only sine,kink --set vehicle.axle_spin=inertial \\
        --dt 1.25e-4 --out docs/ladder-records/issue31-reference-inertial-dt1.25e-4.json
    python workflows/convergence_table.py \\
        docs/ladder-records/issue31-reference-inertial-dt1.25e-4.json \\
        "explicit 5e-4=docs/validation-vehicle-inertial-spin.json" \\
        --md docs/convergence.md --out docs/convergence.json

Each candidate is ``LABEL=PATH`` (or a path, labelled by its file name). The "(before
calibration)" duplicates of vehicle A are left out.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

STUDIES = ("sine", "kink")
REL_TOL = 0.03  # issue 31: within 3 % of the reference's limit ...
REFINE = 8  # ... plus one bisection step, the ladder step / 8 (validate_vehicle's refinement)
UNIT = {"sine": "m/s^2", "kink": "mrad"}


def lines(record: dict) -> dict[tuple, dict]:
    """``(study, vehicle, freq or speed) -> line`` of a validation record."""
    out = {}
    for s in STUDIES:
        for r in record["studies"].get(s, []):
            if "(before)" in r["label"]:
                continue
            out[(s, r["label"], r.get("freq") if s == "sine" else r.get("speed_kmh"))] = r
    return out


def tolerance(ref_limit: float, ladder_step: float) -> float:
    """The admissible distance from the reference limit [the line's unit]."""
    return REL_TOL * abs(ref_limit) + ladder_step / REFINE


def table(reference: dict, candidates: dict[str, dict]) -> dict:
    """Per line: the reference limit, each candidate's limit, its distance and the verdict."""
    ref = lines(reference)
    cand = {label: lines(rec) for label, rec in candidates.items()}
    rows = []
    for k in sorted(ref, key=lambda k: (STUDIES.index(k[0]), k[1], k[2])):
        r = ref[k]
        row = {"study": k[0], "vehicle": k[1], "at": k[2], "unit": UNIT[k[0]],
               "reference": r["limit"], "tolerance": tolerance(r["limit"], r["ladder_step"])}
        for label, c in cand.items():
            x = c.get(k, {}).get("limit", math.nan)
            d = x - r["limit"]
            row[label] = {"limit": x, "diff": d, "within": bool(abs(d) <= row["tolerance"])}
        rows.append(row)
    summary = {}
    for label in cand:
        ds = [row[label] for row in rows if math.isfinite(row[label]["limit"])]
        summary[label] = {
            "lines": len(rows), "compared": len(ds),
            "within": int(sum(d["within"] for d in ds)),
            "max_abs_diff": {s: max((abs(row[label]["diff"]) for row in rows
                                     if row["study"] == s and math.isfinite(row[label]["diff"])),
                                    default=math.nan) for s in STUDIES},
            "mean_diff": {s: sum(row[label]["diff"] for row in rows if row["study"] == s
                                 and math.isfinite(row[label]["diff"]))
                          / max(1, sum(row["study"] == s for row in rows)) for s in STUDIES}}
    return {"rows": rows, "summary": summary,
            "criterion": f"|limit - reference| <= {REL_TOL:g} reference + ladder step/{REFINE}"}


def markdown(res: dict, ref_label: str) -> str:
    labels = list(res["summary"])
    head = ["line", "unit", ref_label, *labels]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in res["rows"]:
        at = f"{row['at']:g} Hz" if row["study"] == "sine" else f"{row['at']:g} km/h"
        cells = [f"{row['study']} {row['vehicle']} {at}", row["unit"], f"{row['reference']:g}"]
        for label in labels:
            c = row[label]
            mark = "" if c["within"] else " **x**"
            cells.append(f"{c['limit']:g} ({c['diff']:+g}){mark}")
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    out.append(f"Criterion: {res['criterion']}; **x**: outside.")
    out.append("")
    for label, s in res["summary"].items():
        out.append(f"- {label}: {s['within']} of {s['compared']} lines within; largest "
                   f"|difference| {s['max_abs_diff']['sine']:g} m/s^2 (sine), "
                   f"{s['max_abs_diff']['kink']:g} mrad (kink); mean difference "
                   f"{s['mean_diff']['sine']:+.3f} m/s^2, {s['mean_diff']['kink']:+.3f} mrad")
    return "\n".join(out) + "\n"


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference", help="validation record at the reference step")
    ap.add_argument("candidates", nargs="+", help="LABEL=PATH (or PATH) of the records compared")
    ap.add_argument("--reference-label", default="reference")
    ap.add_argument("--out", default=None, help="JSON of the table")
    ap.add_argument("--md", default=None, help="markdown table")
    args = ap.parse_args(argv)
    reference = json.loads(Path(args.reference).read_text())
    cands = {}
    for c in args.candidates:
        label, _, path = c.rpartition("=") if "=" in c else (Path(c).stem, "", c)
        cands[label] = json.loads(Path(path).read_text())
    res = table(reference, cands)
    res["reference_record"] = {"path": args.reference, "settings": reference.get("settings")}
    res["candidate_records"] = {label: rec.get("settings") for label, rec in cands.items()}
    md = markdown(res, args.reference_label)
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=1))
    if args.md:
        Path(args.md).write_text(md)
    print(md)
    return res


if __name__ == "__main__":
    main()

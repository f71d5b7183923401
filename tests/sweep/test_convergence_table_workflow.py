"""``workflows/convergence_table.py``: issue 31's acceptance test against a converged reference."""

from __future__ import annotations

import json
import math


def _rec(rows):
    return {"studies": {"sine": [r for r in rows if r["study"] == "sine"],
                        "kink": [r for r in rows if r["study"] == "kink"]}}


def _line(study, label, at, limit):
    step = 1.0 if study == "sine" else 2.0
    where = {"freq": at} if study == "sine" else {"speed_kmh": at}
    return {"study": study, "label": label, **where, "limit": limit, "ladder_step": step}


def test_lines_within_three_percent_plus_one_bisection_step(workflow):
    wf = workflow("convergence_table")
    ref = _rec([_line("sine", "A", 1.0, 4.0), _line("kink", "A", 260.0, 20.0),
                _line("sine", "A (before)", 1.0, 9.0)])
    # sine: 0.03 * 4 + 1/8 = 0.245 m/s^2; kink: 0.03 * 20 + 2/8 = 0.85 mrad
    ok = _rec([_line("sine", "A", 1.0, 4.24), _line("kink", "A", 260.0, 19.2)])
    off = _rec([_line("sine", "A", 1.0, 4.25), _line("kink", "A", 260.0, 20.875)])
    res = wf.table(ref, {"ok": ok, "off": off})
    assert [r["study"] for r in res["rows"]] == ["sine", "kink"]  # "(before)" left out
    assert [r["ok"]["within"] for r in res["rows"]] == [True, True]
    assert [r["off"]["within"] for r in res["rows"]] == [False, False]
    assert math.isclose(res["rows"][0]["tolerance"], 0.245)
    assert res["summary"]["ok"]["within"] == 2 and res["summary"]["off"]["within"] == 0
    assert math.isclose(res["summary"]["off"]["max_abs_diff"]["kink"], 0.875)


def test_a_line_missing_from_a_candidate_is_not_counted(workflow, tmp_path):
    wf = workflow("convergence_table")
    ref = _rec([_line("sine", "B", 0.5, 3.0), _line("sine", "C", 0.5, 2.75)])
    cand = _rec([_line("sine", "B", 0.5, 3.0)])
    paths = []
    for name, rec in (("ref", ref), ("cand", cand)):
        p = tmp_path / f"{name}.json"
        p.write_text(json.dumps(rec))
        paths.append(str(p))
    md = tmp_path / "t.md"
    res = wf.main([paths[0], f"5e-4={paths[1]}", "--md", str(md)])
    assert res["summary"]["5e-4"]["compared"] == 1 and res["summary"]["5e-4"]["within"] == 1
    assert "sine C 0.5 Hz" in md.read_text()

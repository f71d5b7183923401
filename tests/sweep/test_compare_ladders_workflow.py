"""``workflows/compare_ladders.py``: which lines moved between two validation records."""

from __future__ import annotations


def _rec(rows):
    return {"studies": {"sine": [r for r in rows if r["study"] == "sine"],
                        "kink": [r for r in rows if r["study"] == "kink"]}}


def test_only_moved_lines_are_listed_with_their_boundary_amplitudes(workflow):
    wf = workflow("compare_ladders")
    a1 = {"study": "sine", "label": "A", "freq": 1.0, "limit": 4.25, "last_safe": 4.125}
    b1 = {"study": "sine", "label": "B", "freq": 1.0, "limit": 4.625, "last_safe": 4.5}
    k1 = {"study": "kink", "label": "A", "speed_kmh": 360.0, "limit": 14.5, "last_safe": 14.25}
    before = _rec([a1, b1, k1, {**a1, "label": "A (before)"}])
    after = _rec([{**a1, "limit": 4.375, "last_safe": 4.25}, b1,
                  {**k1, "limit": 15.5, "last_safe": 15.25},
                  {**a1, "label": "A (before)", "limit": 4.375}])
    moved = dict(wf.moved(before, after))
    assert moved == {"sine | A | 1.0": [4.125, 4.25, 4.375],
                     "kink | A | 360.0": [14.25, 14.5, 15.25, 15.5]}
    assert wf.moved(before, before) == []

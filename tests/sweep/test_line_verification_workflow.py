"""workflows/line_verification.py and workflows/joint_spans.py (issue 19): the pieces that
make their tables, checked on small inputs (the workflows are loaded from their files).

* the joint-span patterns are the ones the page describes (a displaced block between two 6 m
  joint spans: kinks +t, -t, -t, +t at 0, 6, 30, 36 m), and the bisection finds the same limit
  as walking the ladder;
* the per-location row counts a derailment "at the location" only within NEAR_M of it;
* the page renders every comparison and window row from a made-up record.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "workflows" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def js():
    return _load("joint_spans")


@pytest.fixture(scope="module")
def lv():
    return _load("line_verification")


def test_joint_span_patterns(js):
    p = js.patterns()
    assert p["single"] == [(0.0, 1.0)]
    assert p["parallel-6m"] == [(0.0, 1.0), (6.0, -1.0)]
    assert p["frame bump (6 | 24 | 6 m)"] == [(0.0, 1.0), (6.0, -1.0), (30.0, -1.0), (36.0, 1.0)]
    assert sum(w for _, w in p["frame step (6 | 24 | 6 m)"]) == 0.0  # straight again after it


def test_joint_span_bisection_equals_the_ladder_walk(js, monkeypatch):
    calls = []

    def fake(args):  # a monotone pattern with its limit at 12.6 mrad
        calls.append(args[1])
        return args[1] >= 12.6

    monkeypatch.setattr(js, "_derails", fake)
    assert js.limit("single", 0) == float(js.LADDER[np.argmax(js.LADDER >= 12.6)]) == 12.75
    assert len(calls) <= 1 + math.ceil(math.log2(js.LADDER.size))
    monkeypatch.setattr(js, "_derails", lambda args: False)
    assert math.isnan(js.limit("single", 0))


def test_at_location_counts_only_derailments_near_the_location(lv):
    screen = xr.Dataset(coords={"structure": ["A", "B"], "chainage": ("structure", [0.0, 500.0]),
                                "length": ("structure", [24.0, 24.0])})
    store = xr.Dataset(
        {"limit_index": (("structure", "offset"), np.array([[0], [0]], np.int32)),
         "x_derail": (("structure", "offset", "scale"), np.array([[[30.0]], [[900.0]]]))},
        coords={"structure": ["A", "B"], "offset": [0.0], "scale": [0.3]})
    assert lv._at_location(screen, store) == 0.5
    assert math.isnan(lv._at_location(screen, store.drop_vars("x_derail")))


def test_the_page_renders_every_row(lv):
    row = {"n_locations": 3, "ratio_median": 2.0, "ratio_min": 1.0, "ratio_max": 3.0,
           "spearman": 0.5, "hits": 1, "n": 3, "share_at_weakest": 1 / 3, "at_location": 0.9}
    whole = {**row, "entries": [{"t0": -2.0, "limit": 0.3, "site": "RF001", "x_m": 120.0,
                                 "t_record": 9.5}]}
    d = {"comparisons": {"whole-line/paper": whole, "per-location/paper": row,
                         "per-location/paper, multiple factor 1.24 (frame bump)": row},
         "windows": {"whole": {"paper": row, "fitted": row, "window": (60.0, 2.0, 2.0)}},
         "costs": {"whole-line": {"cases_run": 5, "case_time_s": 7.0}}, "times_s": {"x": 1.0}}
    r3 = {"median": 0.88, "min": 0.5, "max": 1.3}
    d["decomposition"] = {"n": 4, "wall_s": 54.0, "check_over_rsi1": r3, "single_over_rsi1": r3,
                          "single_over_rsi1_vibration": r3, "check_over_single": r3}
    md = lv.render(d)
    assert "| per-location check / single structure | 0.88 (0.50–1.30) |" in md
    assert "| -2 | 0.3 | RF001 | 0.120 | 9.5 |" in md
    assert "| per-location | paper, multiple factor 1.24 (frame bump) | 3 | 2.00 |" in md
    assert "| whole | 60 / 2 / 2 | fitted |" in md and "| whole-line | 5 | 7 |" in md

"""The whole-line running analysis (issue 19): inputs, study, report, `railsweep line mode=running`.

* one case's inputs: the field covers every node at its line chainage, the car passes the first
  node at t0, the record is at rest before time 0 and padded with free vibration after it, and
  the ground acceleration felt by the car is its deck's ground type, blended over the deck;
* the study's grid refuses the per-location keys and bad entry times in one line;
* the report's limits, sites and agreement on a hand-made store;
* `railsweep line mode=running` runs through the engine, stores the derailment position per
  (t0, factor), resumes with nothing left to run, and writes the report and the figure.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from models.params import ParameterError
from sweep.cli import main
from sweep.line.check import CAR_HALF_LENGTH
from sweep.line.running import RUN_OUT, ground_weights, running_inputs
from sweep.report.line_running import APPROACH, EXIT, running_agreement, running_limits, site_of
from sweep.studies.line import LineGrid, loaded_line
from sweep.studies.line_running import LineRunningGrid

V = 320.0 / 3.6


@pytest.fixture(scope="module")
def line():
    return loaded_line(LineGrid())


def test_one_case_covers_the_whole_line_from_t0(line):
    nx = line.model.node_x
    a = running_inputs(line, 10.0, 0.3, V, lead_in=4.0, fade=2.0)
    fld = a["track"]
    np.testing.assert_allclose(fld.x + fld.x_origin, nx, rtol=0, atol=1e-9)
    # the car centre is at the first node at t0: run time t0 - t_start
    assert a["t_start"] == pytest.approx(6.0)
    assert fld.x_origin + V * (10.0 - a["t_start"]) == pytest.approx(nx[0], abs=1e-9)
    # and runs until its rear is RUN_OUT past the last node
    assert fld.x_origin + V * a["t_end"] >= nx[-1] + CAR_HALF_LENGTH + RUN_OUT - V * line.dt
    # the responses are the line's, faded in over 2 s, then as computed
    r = line.respond(0.3)
    k = int(round(8.5 / line.dt))  # run time 2.5 s: past the fade
    np.testing.assert_allclose(fld.u[k - 600], r.disp[:, k].T, rtol=0, atol=0)
    # beyond the record (30 s) the structures vibrate freely, the ground is at rest
    assert a["t_start"] + a["t_end"] > line.duration + 30.0
    tail = a["ground_acc"][int(round((line.duration - a["t_start"]) / line.dt)) + 2:]
    assert np.all(tail == 0.0) and np.abs(fld.u[-1]).max() > 0.0


def test_before_the_record_everything_is_at_rest(line):
    a = running_inputs(line, -30.0, 1.0, V)
    k_rec0 = int(round(-a["t_start"] / line.dt))
    assert np.all(a["ground_acc"][:k_rec0] == 0.0) and np.all(a["track"].u[:k_rec0] == 0.0)
    assert np.abs(a["ground_acc"][k_rec0 + 500:]).max() > 0.0


def test_the_car_feels_the_ground_of_its_deck():
    nx = np.array([0.0, 10.0, 20.0, 30.0])
    g = np.array([2, 2, 4, 4])
    w = ground_weights(nx, g, np.array([-5.0, 5.0, 12.5, 15.0, 20.0, 40.0]), 5)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    np.testing.assert_allclose(w[:, 2], [1.0, 1.0, 0.75, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(w[:, 4], [0.0, 0.0, 0.25, 0.5, 1.0, 1.0])


@pytest.mark.parametrize("key, value, match", [
    ("offsets_s", [0.0], "offsets_s=.*is a key of the per-location check"),
    ("locations", ["RF034"], "locations=.*is a key of the per-location check"),
    ("t0_s", [1.0, 1.0], "t0_s=.*distinct entry times"),
    ("t0_s", [-700.0], r"t0_s.*\[-600, 600\] s"),
    ("fade", 5.0, "fade=5.0.*lead_in=4.0 s"),
])
def test_the_grid_refuses_bad_keys_in_one_line(key, value, match):
    with pytest.raises(ParameterError, match=match) as e:
        LineRunningGrid(**{key: value})
    assert "\n" not in str(e.value)


def _screen(ids, x0, length, rsi1):
    return xr.Dataset(
        {"limit_scale_interp": ("structure", np.asarray(rsi1, float))},
        coords={"structure": np.asarray(ids), "chainage": ("structure", np.asarray(x0, float)),
                "length": ("structure", np.asarray(length, float))})


def test_sites_and_agreement_on_a_hand_made_store():
    sc = _screen(["E0", "A", "B", "C", "E1"], [0, 56, 86, 116, 146], [50, 24, 24, 24, 50],
                 [np.nan, 0.2, 0.1, 0.4, np.nan])
    assert site_of(sc, -3.0) == APPROACH and site_of(sc, 300.0) == EXIT
    assert site_of(sc, 60.0) == "A" and site_of(sc, 81.0) == "A" and site_of(sc, 84.0) == "B"
    scales = np.array([0.1, 0.2, 0.4, 0.8])
    t0 = np.array([0.0, 2.0, 4.0])
    der = np.array([[0, 0, 1, 1], [0, 1, 1, 0], [0, 0, 0, 0]], bool)
    xd = np.where(der, np.array([[0, 0, 90.0, 60.0], [0, 0, 120.0, 0], [0, 0, 0, 0]])
                  + np.array([[0, 0, 0, 0], [0, 65.0, 0, 0], [0, 0, 0, 0]]), np.nan)
    td = np.where(der, 3.0, np.nan)
    store = xr.Dataset(
        {"derailed": (("t0", "scale"), der), "x_derail": (("t0", "scale"), xd),
         "t_derail": (("t0", "scale"), td),
         "derail_wheelset": (("t0", "scale"), np.where(der, 0.0, np.nan)),
         "status": (("t0", "scale"), np.ones((3, 4), np.uint8)),
         "limit_index": ("t0", np.array([2, 1, -1], np.int32))},
        coords={"t0": t0, "scale": scales})
    lim = running_limits(store, sc)
    np.testing.assert_allclose(lim["limit"], [0.4, 0.2, np.nan])
    assert lim["site"][:2] == ["B", "A"] and lim["t_record"][1] == pytest.approx(2.0 - 4.0 + 3.0)
    assert len(lim["cases"]) == 4  # (0, 0.4), (0, 0.8), (2, 0.2), (2, 0.4)
    a = running_agreement(sc, lim, n=2)
    assert a["weakest_screening"] == ["B", "A"] and a["derailment_sites"] == ["A", "B"]
    assert a["hits"] == ["B", "A"] and a["n_t0_derailing"] == 2
    assert a["ratio_limit_over_rsi1"]["median"] == pytest.approx(np.median([4.0, 1.0]))
    assert a["line_limit"] == 0.2 and a["line_ratio"] == pytest.approx(2.0)
    assert a["share_at_weakest"] == 1.0
    assert a["share_at_weakest_all_cases"] == pytest.approx(3 / 4)  # one case derails at C


@pytest.mark.slow
def test_railsweep_line_mode_running_runs_resumes_and_reports(tmp_path):
    from sweep.engine.store import open_result

    out = tmp_path / "r"
    args = ["line", "mode=running", "line.t0_s=[-20.0,6.0]", "line.steps=5",
            "line.scale_min=0.2", "line.scale_max=1.6", "cluster=sync", f"out={out}", "--quiet"]
    assert main(args) == 0
    ds = open_result(out / "line_running.zarr")
    assert dict(ds.sizes) == {"t0": 2, "scale": 5}
    st, der = ds.status.values, ds.derailed.values
    assert np.all((st == 1) | (st == 4))
    lim = ds.limit_index.values
    assert np.all(lim >= 0)  # the ladder's top (1.6 x the L2 waves) derails at both entries
    for k in range(2):
        j = lim[k]
        x = float(ds.x_derail.values[k, j])
        assert der[k, j] and math.isfinite(x) and -500.0 < x < 5200.0
        assert ds.derail_wheelset.values[k, j] in (0, 1, 2, 3)
    ran = st == 1
    assert np.all(np.isnan(ds.x_derail.values[ran & ~der]))
    before = {k: ds[k].values.copy() for k in ("derailed", "x_derail", "status")}
    assert main(args) == 0  # resume: nothing left, the same store
    again = open_result(out / "line_running.zarr")
    for k, v in before.items():
        np.testing.assert_array_equal(again[k].values, v)
    rep = json.loads((out / "line-running-report.json").read_text())
    assert len(rep["entries"]) == 2 and rep["agreement"]["n_t0_derailing"] == 2
    assert (out / "line-running-fig11.png").stat().st_size > 20_000
    assert "# Whole-line running analysis" in (out / "line-running-report.md").read_text()
    assert not (out / "line.zarr").exists()
    # beside a per-location check in the same folder: the report's line-verification entry
    assert main(["line", "line.locations=[RF034,RF050]", "line.offsets_s=[0.0]", "line.steps=5",
                 "line.scale_min=0.2", "line.scale_max=1.6", "cluster=sync", f"out={out}",
                 "--quiet"]) == 0
    from sweep.report.build import _line_verification

    entry, (screen, lim, precise) = _line_verification(
        open_result(out / "line-screening.zarr").load(), open_result(out / "line.zarr").load(),
        open_result(out / "line_running.zarr").load(), out.name)
    assert entry["whole_line"]["n_t0"] == 2 and entry["per_location"]["n_locations"] == 2
    assert list(precise["structure"]) == ["RF034", "RF050"]
    assert main(args) == 0  # mode=running again: the figure now draws the check's limits too


def test_mode_is_checked_in_one_line(capsys, tmp_path):
    assert main(["line", "mode=walking", f"out={tmp_path}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "mode='walking': valid values are location, running" in err


@pytest.mark.parametrize("module", ["sweep.line.running", "sweep.engine.search"])
def test_docstring_examples_run(module):
    import doctest
    import importlib

    res = doctest.testmod(importlib.import_module(module),
                          optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 0 and res.failed == 0

"""Line files, the screening and its RSI, the line study through the sweep engine, `railsweep line`.

* every kind of bad line file fails with one line naming the place, key, value, unit and range;
* the shipped example is valid, labelled SYNTHETIC and of the kind the issue asks for;
* the screening's RSI is the analysis function's (sweep.analysis.rsi.rsi) on the stored inputs,
  and its limits follow from its RSI;
* the line study runs through the same stores and resume as the other studies;
* `railsweep line precise=false` writes the screening store, the report and the figure.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from sweep.analysis.rsi import rsi
from sweep.cli import main
from sweep.config import conf_dir
from sweep.line.linefile import COLUMNS, LineFileError, read_line_file
from sweep.report.line import agreement
from sweep.studies.line import LineGrid

SHIPPED = conf_dir() / "line" / "synthetic-5km.csv"
HEADER = ",".join(COLUMNS)
E0 = "E0,embankment,0,50,0,,,,,G3,,6,"
RF1 = "RF1,rigid_frame,56,24,8,0.5,0.65,2.0,,G3,,6,"
RF2 = "RF2,rigid_frame,86,24,9,0.6,,,0.45,G4,,6,"
E1 = "E1,embankment,116,50,0,,,,,G4,,,"


def _write(tmp_path: Path, *rows: str, header: str = HEADER) -> Path:
    p = tmp_path / "line.csv"
    p.write_text("\n".join(["# test line", header, *rows]) + "\n")
    return p


def test_a_good_file_reads(tmp_path):
    lf = read_line_file(_write(tmp_path, E0, RF1, RF2, E1))
    assert lf.ids == ["E0", "RF1", "RF2", "E1"]
    assert lf.structures[2].feq == pytest.approx(1 / 0.45)
    assert lf.structures[1].khmax == 0.65 and lf.structures[2].khmax is None
    assert lf.comments == ("test line",)


@pytest.mark.parametrize("rows, match", [
    # overlaps and gaps name both structures and the expected chainage
    ([E0, RF1.replace(",56,", ",50,"), RF2, E1],
     r"line.csv:4: id=RF1: start_m=50 m overlaps id=E0 by 6.000 m; start_m must equal 0 \+ 50 "
     r"\+ joint_m 6 = 56 m"),
    ([E0, RF1, RF2.replace(",86,", ",90,"), E1],
     r"line.csv:5: id=RF2: start_m=90 m leaves a gap of 4.000 m after id=RF1"),
    # impossible values: key, value, unit and range
    ([E0, RF1.replace(",0.5,0.65,", ",-0.2,0.65,"), RF2, E1],
     r"line.csv:4: id=RF1: khy=-0.2 1 is out of range; valid range is \(0, 5\] 1"),
    ([E0, RF1.replace(",2.0,", ",25,"), RF2, E1],
     r"id=RF1: feq_hz=25 Hz is out of range; valid range is \(0, 20\] Hz"),
    ([E0, RF1.replace(",24,8,", ",0,8,"), RF2, E1],
     r"id=RF1: length_m=0 m is out of range; valid range is \(0, 5000\] m"),
    ([E0, RF1.replace(",24,8,", ",24,-3,"), RF2, E1],
     r"id=RF1: height_m=-3 m is out of range; valid range is \[0, 100\] m"),
    ([E0, RF1.replace(",0.5,0.65,", ",0.5,0.4,"), RF2, E1],
     r"id=RF1: khmax=0.4: must be >= khy=0.5 \[1\]"),
    ([E0, RF1.replace(",0.5,", ",abc,"), RF2, E1],
     r"id=RF1: khy='abc' is not a number \[1\]"),
    ([E0, RF1.replace(",2.0,,", ",2.0,0.4,"), RF2, E1],
     r"id=RF1: feq_hz=2.0 Hz and teq_s=0.4 s disagree"),
    ([E0, RF1.replace(",2.0,,", ",,,"), RF2, E1], r"id=RF1: feq_hz is empty; a rigid_frame needs it"),
    ([E0.replace(",,,,,G3", ",0.5,,,,G3"), RF1, RF2, E1],
     r"id=E0: khy=0.5: an embankment has no khy"),
    ([E0, RF1.replace(",6,", ",0,"), RF2, E1], r"id=RF1: joint_m=0 m is out of range"),
    # unknown types and grounds
    ([E0, RF1.replace("rigid_frame", "arch"), RF2, E1],
     r"id=RF1: type='arch' is unknown; valid types are rigid_frame, girder, overpass, "
     r"embankment"),
    ([E0, RF1.replace(",G3,", ",G7,"), RF2, E1], r"id=RF1: ground='G7' is unknown"),
    # girders: a whole number of spans
    ([E0, "GB,girder,56,70,12,0.4,,0.8,,G3,30,6,", "E1,embankment,132,50,0,,,,,G3,,,"],
     r"id=GB: span_m=30.0: length=70.0 m must be a whole number of spans"),
    ([E0, "GB,girder,56,60,12,0.4,,0.8,,G3,,6,", "E1,embankment,122,50,0,,,,,G3,,,"],
     r"id=GB: span_m=None: required for a girder: girder span in \(0, 500\] m"),
    # the chain
    ([RF1.replace(",56,", ",0,"), "E1,embankment,30,50,0,,,,,G3,,,"],
     r"id=RF1: type='rigid_frame'; the first structure must be an embankment"),
    ([E0, RF1, RF2, "E1,embankment,116,50,0,,,,,G4,,5,"], r"id=E1: joint_m=5 m; the last structure"),
    ([E0, RF1, RF1.replace(",56,", ",86,"), E1], r"id=RF1: duplicate id \(first at line 4\)"),
])
def test_bad_line_files_fail_with_one_line(tmp_path, rows, match):
    with pytest.raises(LineFileError, match=match) as exc:
        read_line_file(_write(tmp_path, *rows))
    assert "\n" not in str(exc.value)


def test_bad_headers_fail_with_one_line(tmp_path):
    with pytest.raises(LineFileError, match="unknown column 'khz'"):
        read_line_file(_write(tmp_path, E0, header=HEADER.replace("khy", "khz")))
    with pytest.raises(LineFileError, match="missing column 'ground'"):
        read_line_file(_write(tmp_path, header="id,type,start_m,length_m,height_m,joint_m"))
    with pytest.raises(LineFileError, match="fields; the header has"):
        read_line_file(_write(tmp_path, E0 + ",extra"))
    with pytest.raises(FileNotFoundError):
        read_line_file(tmp_path / "none.csv")


def test_the_shipped_line_is_a_synthetic_5km_line_like_fig11():
    lf = read_line_file(SHIPPED)
    assert any("SYNTHETIC" in c for c in lf.comments)
    sts = lf.structures
    assert 4800 <= sts[-1].end <= 5200
    built = [s for s in sts if s.type != "embankment"]
    h = [s.height for s in built]
    assert 5.0 <= min(h) and max(h) <= 15.0
    assert {s.ground for s in sts} == {"G2", "G3", "G4", "G5"}
    assert {s.type for s in sts} == {"rigid_frame", "girder", "overpass", "embankment"}
    from sweep.line.synthetic import synthetic_line

    assert tuple(synthetic_line(0)) == sts  # the file is the generator's output


def test_grid_defaults_are_the_shipped_line_yaml():
    data = yaml.safe_load((conf_dir() / "line" / "synthetic-5km.yaml").read_text())
    g = LineGrid()
    for k, v in data.items():
        if k != "path":
            assert getattr(g, k) == v, k


@pytest.fixture(scope="module")
def screening():
    from sweep.line.inputs import load_line
    from sweep.line.screening import screen

    line = load_line(SHIPPED)
    return screen(line, np.geomspace(0.05, 2.0, 12), 320.0)


def test_screening_rsi_is_the_analysis_function(screening):
    ds = screening
    rng = np.random.default_rng(1)
    for i in rng.choice(ds.sizes["structure"], 25, replace=False):
        for k in (0, 5, 11):
            sel = ds.isel(structure=int(i), scale=k)
            ref = rsi(float(sel.alpha_r), float(sel.teq_prime_used), float(sel.theta_r) * 1e3,
                      320.0, str(sel.rotation.values))
            assert float(sel.rsi) == ref["rsi"]
            assert float(sel.vibration_contribution) == ref["vibration_contribution"]
            assert float(sel.differential_contribution) == ref["differential_contribution"]
            assert float(sel.alpha_lim) == ref["alpha_lim"]
    # its inputs are the node peaks: alpha_r the governing node's PSA, theta_r the largest peak
    nodes = ds.node_structure.values == ds.structure.values[3]
    assert float(ds.theta_r[3, 4]) == float(ds.theta_peak.values[nodes, 4].max())
    assert float(ds.alpha_r[3, 4]) in set(ds.psa.values[nodes, 4].tolist())


def test_screening_limits_follow_from_its_rsi(screening):
    ds = screening
    r = ds.rsi.values
    for i in range(ds.sizes["structure"]):
        k = int(ds.limit_index[i])
        if k < 0:
            assert np.all(r[i] < 1)
        else:
            assert r[i, k] >= 1 and np.all(r[i, :k] < 1)
            lo = ds.scale.values[max(k - 1, 0)]
            assert lo <= float(ds.limit_scale_interp[i]) <= float(ds.limit_scale[i])
    assert np.all(r[:, -1] > r[:, 0])  # (not monotone in between: the responses are nonlinear)
    for v in ds.data_vars.values():
        assert "units" in v.attrs and "long_name" in v.attrs


def test_agreement_table():
    ids = ["a", "b", "c", "d", "e"]
    s = [0.1, 0.2, 0.3, 0.4, np.nan]
    p = [0.2, 0.1, 0.5, np.nan, 0.9]
    agr = agreement(ids, s, p, n=2)
    assert agr["weakest_screening"] == ["a", "b"] and agr["weakest_precise"] == ["b", "a"]
    assert agr["hits"] == ["a", "b"] and agr["misses_screening"] == []
    assert agr["n_precise_limit"] == 4
    assert agreement(ids, s, s, n=3)["spearman"] == pytest.approx(1.0)
    assert agreement(ids, s, [0.5, 0.4, 0.3, 0.2, 0.1], n=3)["spearman"] < 0


def test_line_command_refuses_bad_input_in_one_line(tmp_path, capsys):
    assert main(["line", "line=nowhere", f"out={tmp_path}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "line=nowhere: unknown line" in err
    bad = _write(tmp_path, E0, RF1.replace("rigid_frame", "arch"), RF2, E1)
    assert main(["line", f"line.path={bad}", "precise=false", f"out={tmp_path}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "type='arch' is unknown" in err
    assert main(["line", "line.speed_kmh=50", "precise=false", f"out={tmp_path}"]) == 2
    assert "valid range is [120, 500] km/h" in capsys.readouterr().err
    assert main(["line", "multiple_factor=0.5", "precise=false", f"out={tmp_path}"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "multiple_factor='0.5': out of range; valid range is [1, 3]" in err


def test_line_command_screening_only(tmp_path):
    out = tmp_path / "s"
    assert main(["line", "precise=false", "line.steps=8", f"out={out}"]) == 0
    from sweep.engine.store import open_result

    ds = open_result(out / "line-screening.zarr")
    assert ds.sizes["scale"] == 8 and ds.attrs["line_sha256"] == read_line_file(SHIPPED).sha256
    assert "config_yaml" in ds.attrs
    rep = json.loads((out / "line-report.json").read_text())
    assert len(rep["locations"]) == ds.sizes["structure"]
    assert (out / "line-fig11.png").stat().st_size > 20_000
    assert not (out / "line.zarr").exists()
    # an explicit multiple-angle factor (docs/joint-spans.md) lowers the RSI of multiple rotations
    out2 = tmp_path / "m"
    assert main(["line", "precise=false", "line.steps=8", "multiple_factor=1.24",
                 f"out={out2}"]) == 0
    ds2 = open_result(out2 / "line-screening.zarr")
    assert "multiple_factor=1.24" in ds2.attrs["limits"]
    dif, dif2 = ds["differential_contribution"].values, ds2["differential_contribution"].values
    np.testing.assert_allclose(dif2, dif * (1.24 / 1.6) ** 1.8, rtol=1e-12)


@pytest.mark.slow
def test_line_check_runs_and_resumes_through_the_engine(tmp_path):
    """Two locations, one offset, a short ladder: store, limits, resume, report."""
    from sweep.engine.store import open_result

    out = tmp_path / "c"
    args = ["line", "line.locations=[RF034,RF050]", "line.offsets_s=[0.0]", "line.steps=6",
            "line.scale_min=0.2", "line.scale_max=1.2", "cluster=sync", f"out={out}", "--quiet"]
    assert main(args) == 0
    ds = open_result(out / "line.zarr")
    assert dict(ds.sizes) == {"structure": 2, "offset": 1, "scale": 6}
    lim = ds.limit_index.values[:, 0]
    assert np.all(lim >= 0)  # both derail on this ladder
    st = ds.status.values
    assert np.all((st == 1) | (st == 4))
    derailed = ds.derailed.values[:, 0, :]
    for i in range(2):
        assert derailed[i, lim[i]] and not derailed[i, :lim[i]][st[i, 0, :lim[i]] == 1].any()
    # the derailment position is a line chainage, inside the running window around the location
    for i in range(2):
        x = float(ds.x_derail.values[i, 0, lim[i]])
        assert -400.0 < x - float(ds.chainage.values[i]) < 250.0
    # the structure indices of the passed location are stored
    ok = st == 1
    assert np.all(np.isfinite(ds.psa.values[ok])) and np.all(ds.psa.values[ok] > 0)
    before = {k: ds[k].values.copy() for k in ("derailed", "max_lateral", "status")}
    assert main(args) == 0  # resume: nothing left to run, same store
    again = open_result(out / "line.zarr")
    for k, v in before.items():
        np.testing.assert_array_equal(again[k].values, v)
    rep = json.loads((out / "line-report.json").read_text())
    assert rep["agreement"]["n_locations"] == 2
    assert "running check" in rep["timings_s"]
    # P(derail) along the line (issue 18): per location over the passages, and the figure
    assert rep["fragility"]["n_locations"] == 2 and rep["fragility"]["p_line"][-1] == 1.0
    assert (out / rep["fragility_figure"]).stat().st_size > 20_000
    # another config is refused on resume
    assert main([*args[:-2], "line.seed=1", f"out={out}", "--quiet"]) == 2


def test_a_changed_line_file_is_refused():
    """The line file's sha256 is part of study.line (railsweep line sets it)."""
    from models.params import ParameterError
    from sweep.studies.line import line_file

    assert line_file(LineGrid()).sha256 == read_line_file(SHIPPED).sha256
    with pytest.raises(ParameterError, match="it changed since the config was written"):
        line_file(LineGrid(csv_sha256="0123456789abcdef"))


def test_wheel_forces_are_shared_by_the_lever_rule():
    from models.line import LineModel
    from sweep.line.check import wheel_forces_on_nodes

    lf = read_line_file(SHIPPED)
    model = LineModel(lf.structures)
    q = np.zeros((5, 8))
    q[:, 0] = 1000.0  # wheelset 0 pushes the track +y by 1 kN ...
    q[:, 3] = 500.0  # ... wheelset 1 by -0.5 kN
    x0 = float(model.node_x[5]) + 1.0
    fe = wheel_forces_on_nodes(model, x0, 10, 40, np.array([0.0, -2.5]), 50.0, 0.01, q)
    np.testing.assert_allclose(fe.sum(axis=0)[10:15], 500.0)
    assert np.all(fe[:, :10] == 0.0) and np.all(fe[:, 15:] == 0.0)
    # at tau = 0: each wheelset's force shared by the two nodes of the piece under it
    expect = np.zeros(model.n_nodes)
    for xw, f in ((x0, 1000.0), (x0 - 2.5, -500.0)):
        j = int(np.searchsorted(model.node_x, xw, side="right") - 1)
        xi = (xw - model.node_x[j]) / (model.node_x[j + 1] - model.node_x[j])
        expect[j] += f * (1 - xi)
        expect[j + 1] += f * xi
    np.testing.assert_allclose(fe[:, 10], expect, rtol=1e-12, atol=1e-9)

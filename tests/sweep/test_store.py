"""Zarr stores: template, labelled cube with units, resume, hash refusal, failures kept."""

import json

import numpy as np
import pytest
import xarray as xr

from sweep.config import ConfigError
from sweep.engine.run import build, run
from sweep.engine.store import VARIABLES, open_result, open_store, read_reasons, study_hash
from sweep.engine.worker import make_payloads, run_batch

MODEL = "surrogate_model:simulate"
BASE = ["preset=smoke", "study=vibration", "cluster=sync", "study.vibration.khy=[linear]",
        "study.vibration.feq=[1.0,1.7,2.3,2.8]", "study.vibration.max_duration=4"]


def test_store_is_a_labelled_cube_with_units_and_provenance(tmp_path):
    assert run([*BASE, f"out={tmp_path}"], quiet=True, model=MODEL) == 0
    ds = xr.open_zarr(tmp_path / "vibration.zarr", consolidated=False)
    assert ds["derailed"].dims == ("vehicle", "khy", "feq", "wave", "step")
    assert ds["amplitude"].dims == ("wave", "step")
    for name in [*VARIABLES, "limit_index", "monotone", *ds.coords]:
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
    assert ds["derailed"].dtype == bool and ds["status"].dtype == np.uint8
    one = ds.sel(feq=1.0, khy=np.inf).isel(vehicle=0, wave=0)
    assert one["psa"].shape == (5,) and np.isfinite(one["psa"]).all()
    assert "study:" in ds.attrs["config_yaml"] and len(ds.attrs["config_hash"]) == 16
    assert json.loads(ds.attrs["package_versions"])["zarr"].startswith("3")
    assert ds.attrs["code_version"]


def test_failed_and_unstable_cases_keep_status_and_reason(tmp_path):
    assert run([*BASE, f"out={tmp_path}"], quiet=True, model=MODEL) == 0
    ds = open_result(tmp_path / "vibration.zarr")
    st = ds["status"].isel(vehicle=0, khy=0, wave=0)
    assert (st.sel(feq=1.7) == 3).all() and (st.sel(feq=2.3) == 2).all()
    assert (st.sel(feq=1.0) == 1).all()
    assert np.isfinite(ds["wall_time"]).all()  # every case is timed, failed ones too
    reasons = read_reasons(tmp_path / "vibration.zarr")
    assert len(reasons) == 10
    failed = [r for r in reasons if r["status"] == "failed"]
    assert {r["case"]["feq"] for r in failed} == {1.7}
    assert "RuntimeError: surrogate failure" in failed[0]["reason"]


@pytest.mark.slow
def test_resume_runs_only_missing_blocks_and_refuses_other_config(tmp_path, capsys):
    out = f"out={tmp_path}"
    cfg, p, ctx = build([*BASE, out])
    sp = p.studies["vibration"]
    store = open_store(tmp_path / "vibration.zarr", sp, cfg)
    payloads = make_payloads(sp, ctx["vibration"].__class__(**{**ctx["vibration"].__dict__,
                                                                "model": MODEL}))
    store.write(run_batch(payloads[0]))  # one batch done "before a crash"
    done = int(payloads[0].valid.sum())
    assert len(store.missing_blocks()) == len(payloads) - 1
    capsys.readouterr()
    assert run([*BASE, out], quiet=True, model=MODEL) == 0
    err = capsys.readouterr().err
    assert f"{sp.n_cases - done} cases in {len(payloads) - 1} batches to run" in err
    assert run([*BASE, out], quiet=True, model=MODEL) == 0
    assert "0 cases in 0 batches to run" in capsys.readouterr().err
    # a different grid into the same store is refused with what to do
    with pytest.raises(ConfigError, match="overwrite=true.*out="):
        run([*BASE, out, "study.vibration.steps=6"], quiet=True, model=MODEL)
    # overwrite replaces the store; cluster and out do not enter the hash
    assert run([*BASE, out, "overwrite=true", "study.vibration.steps=6"], quiet=True,
               model=MODEL) == 0
    assert open_result(tmp_path / "vibration.zarr").sizes["step"] == 6
    a = study_hash(build([*BASE, out])[0], "vibration")
    b = study_hash(build([*BASE, "out=/elsewhere", "cluster=local"])[0], "vibration")
    c = study_hash(build([*BASE, out, "contact.mu=0.25"])[0], "vibration")
    assert a == b != c


@pytest.mark.slow
def test_study_all_reuses_single_study_store(tmp_path, capsys):
    """study=all after study=differential runs no differential case: the store is left as it
    was (its per-case wall_time is unchanged) and only the other two studies' cases ran."""
    out = f"out={tmp_path}"
    assert run(["preset=smoke", "study=differential", "cluster=sync", out], quiet=True,
               model=MODEL) == 0
    before = open_result(tmp_path / "differential.zarr").load()
    assert np.isfinite(before["wall_time"]).all()
    capsys.readouterr()
    assert run(["preset=smoke", "study=all", "cluster=sync", out], quiet=True, model=MODEL) == 0
    err = capsys.readouterr().err
    after = open_result(tmp_path / "differential.zarr").load()
    for name in before.data_vars:  # wall_time too: a recomputed case is never timed alike
        np.testing.assert_array_equal(after[name].values, before[name].values, err_msg=name)
    studies = build(["preset=smoke", "study=all", "cluster=sync", out])[1].studies
    others = studies["vibration"].n_cases + studies["coupled"].n_cases
    assert f"{others:,} cases in" in err and f"simulated {others:,} cases" in err, err
    assert "differential  ok=10" in err


def test_region_writes_must_be_whole_chunks(tmp_path):
    cfg, p, ctx = build([*BASE, f"out={tmp_path}"])
    sp = p.studies["vibration"]
    store = open_store(tmp_path / "v.zarr", sp, cfg)
    r = run_batch(make_payloads(sp, ctx["vibration"].__class__(
        **{**ctx["vibration"].__dict__, "model": MODEL}))[0])
    r.slices = tuple(slice(s.start + 1, s.stop + 1) if i == sp.dims.index("feq") else s
                     for i, s in enumerate(r.slices))
    with pytest.raises(ValueError, match="not one whole chunk"):
        store.write(r)

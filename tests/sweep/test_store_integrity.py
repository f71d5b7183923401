"""Store integrity (issue 11): models versions, one driver per store, CRC32C chunks, verify."""

import json
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import zarr

import models._jit
from sweep.cli import main
from sweep.config import ConfigError
from sweep.engine.lock import LockError, StoreLock, _proc_start, lock_path
from sweep.engine.store import describe_versions, models_version, open_result, read_reasons
from sweep.engine.verify import check_store
from sweep.engine.worker import run_batch
from sweep.schema import MODEL_VERSION

CLI = [sys.executable, "-m", "sweep.cli"]
# real model, 24 batches: long enough that a second driver starts while the first runs
LONG_GRID = ["preset=smoke", "study=differential", "cluster=sync",
             "study.differential.vehicles=[A,B,C]", "study.differential.speed_kmh=[300,400,500]",
             "study.differential.shapes=[single,parallel-5m,parallel-10m,parallel-20m,"
             "folding-5m,folding-10m,folding-20m,parallel-30m]"]
# the surrogate fixture (tests/sweep/conftest.py): the vibration grid on the surrogate model,
# 3 blocks (one per khy) x 3 feq x 5 steps; feq 1.7 fails and 2.3 is unstable in the surrogate


@pytest.fixture(scope="module")
def clean(tmp_path_factory, surrogate):
    """An undamaged, finished store of the surrogate grid (read-only for the tests: copy it)."""
    out = tmp_path_factory.mktemp("clean")
    assert surrogate.run(out) == 0
    return out


def _chunk(store, var, block):
    arr = zarr.open_array(str(store / var), mode="r")
    return store / var / arr.metadata.encode_chunk_key(block)


def _assert_same_results(a_store, b_store):
    a = open_result(a_store).load()
    b = open_result(b_store).load()
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        if name != "wall_time":
            xr.testing.assert_identical(a[name], b[name])
    key = lambda r: json.dumps(r["index"])  # noqa: E731
    assert sorted(read_reasons(a_store), key=key) == sorted(read_reasons(b_store), key=key)


# -- checksums --------------------------------------------------------------------------------

def test_every_array_is_crc32c_checksummed_and_corruption_raises_on_read(clean, tmp_path,
                                                                         surrogate):
    out = surrogate.copy(clean, tmp_path / "s")
    group = zarr.open_group(str(out / surrogate.store), mode="r")
    names = list(group.array_keys())
    assert {"psa", "status", "derailed", "limit_index", MODEL_VERSION, "feq", "wave"} <= set(names)
    for name in names:
        codecs = [c["name"] for c in
                  json.loads((out / surrogate.store / name / "zarr.json").read_text())["codecs"]]
        assert codecs[-1] == "crc32c", (name, codecs)
    f = _chunk(out / surrogate.store, "psa", (0, 1, 0, 0, 0))
    raw = bytearray(f.read_bytes())
    raw[len(raw) // 2] ^= 0x01  # one flipped bit
    f.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="checksum"):
        open_result(out / surrogate.store)["psa"].values  # noqa: B018
    # the other blocks still read, and equal the undamaged store
    xr.testing.assert_identical(open_result(out / surrogate.store)["psa"].isel(khy=[0, 2]).load(),
                                open_result(clean / surrogate.store)["psa"].isel(khy=[0, 2]).load())


# -- models version ---------------------------------------------------------------------------

@pytest.mark.slow
def test_models_change_is_refused_on_resume_and_recorded_when_allowed(tmp_path, monkeypatch,
                                                                      capsys, surrogate):
    out = tmp_path / "s"
    store, payloads = surrogate.one_batch(out)
    store.write(run_batch(payloads[0]))
    old = models_version()
    new = "feedface" + old[8:] if not old.startswith("feedface") else "0" * 16
    monkeypatch.setattr(models._jit, "SOURCE_HASH", new)
    with pytest.raises(ConfigError) as err:
        surrogate.run(out)
    msg = str(err.value)
    assert "\n" not in msg and old in msg and new in msg
    for way in ("overwrite=true", "out=", "allow_model_change=true"):
        assert way in msg
    assert not lock_path(out / surrogate.store).exists()  # released although the run failed
    capsys.readouterr()
    assert surrogate.run(out, "allow_model_change=true") == 0
    ds = open_result(out / surrogate.store)
    assert list(ds.attrs["model_versions"]) == [old, new]
    assert len(ds.attrs["code_versions"]) == 2
    mv = ds[MODEL_VERSION]
    assert (mv.isel(khy=0) == 0).all() and (mv.isel(khy=[1, 2]) == 1).all()
    line = describe_versions(out / surrogate.store)
    assert f"{old} (15 cases)" in line and f"{new} (30 cases)" in line
    assert check_store(out / surrogate.store).faults == []
    capsys.readouterr()
    assert main(["plan", *surrogate.grid, f"out={out}"]) == 0
    assert f"existing vibration.zarr: models {old} (15 cases), {new} (30 cases)" in \
        capsys.readouterr().out
    # the extra key does not enter the config hash: a plain resume with the new code goes on
    assert surrogate.run(out) == 0


def test_a_batch_from_another_models_version_is_not_written(tmp_path, surrogate):
    out = tmp_path / "s"
    store, payloads = surrogate.one_batch(out)
    r = run_batch(payloads[0])
    assert r.model_version == models_version()
    r.model_version = "0123456789abcdef"  # a worker with another install
    with pytest.raises(ConfigError, match="0123456789abcdef.*same models code"):
        store.write(r)
    assert (store.status() == 0).all()
    assert not [f for f in (out / surrogate.store / "psa").rglob("*") if f.name != "zarr.json"]


def test_cli_refuses_a_models_change_with_exit_2_and_one_line(clean, tmp_path, monkeypatch,
                                                              capsys, surrogate):
    out = surrogate.copy(clean, tmp_path / "s")
    monkeypatch.setattr(models._jit, "SOURCE_HASH", "0" * 16)
    capsys.readouterr()
    assert main(["run", *surrogate.grid, f"out={out}", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "allow_model_change=true" in err[0]


# -- one driver per store ---------------------------------------------------------------------

def _write_lock(store, **info):
    lp = lock_path(store)
    lp.parent.mkdir(parents=True, exist_ok=True)
    lp.write_text(json.dumps({"host": socket.gethostname(), "started": "2026-01-01T00:00:00+00:00",
                              "command": "railsweep run preset=smoke", "token": "x", **info}))
    return lp


def test_a_second_driver_is_refused_naming_the_holder(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    with StoreLock(out / surrogate.store, command="railsweep run (first driver)"):
        with pytest.raises(LockError, match=f"pid {os.getpid()} on {socket.gethostname()}"):
            surrogate.run(out)
        capsys.readouterr()
        assert main(["run", *surrogate.grid, f"out={out}", "--quiet"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "in use by running pid" in err[0] and "first driver" in err[0]
        assert not (out / surrogate.store).exists()  # the second driver touched nothing
    assert not lock_path(out / surrogate.store).exists()
    assert surrogate.run(out) == 0
    assert not lock_path(out / surrogate.store).exists()


@pytest.mark.slow
def test_two_real_drivers_on_one_store_second_is_refused(tmp_path, capsys):
    """The issue's case: two ``railsweep run`` on one out=, a moment apart."""
    out = tmp_path / "s"
    store = out / "differential.zarr"
    first = subprocess.Popen([*CLI, "run", *LONG_GRID, f"out={out}", "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 120
        while not (store / "status" / "zarr.json").exists() and first.poll() is None \
                and time.time() < deadline:
            time.sleep(0.02)
        if first.poll() is not None:
            pytest.skip("the first driver finished before the second started")
        capsys.readouterr()
        rc = main(["run", *LONG_GRID, f"out={out}", "--quiet"])
        err = capsys.readouterr().err
        still_running = first.poll() is None
    finally:
        first.wait(timeout=600)
    if rc == 0 and not still_running:
        pytest.skip("the first driver finished during the second's start")
    assert rc == 2 and f"in use by running pid {first.pid}" in err, err
    assert first.returncode == 0
    assert not lock_path(store).exists()
    st = open_result(store)["status"]
    assert int((st == 0).sum()) == 0


def test_a_live_process_on_this_host_holds_the_lock(tmp_path, surrogate):
    out = tmp_path / "s"
    holder = subprocess.Popen(["sleep", "60"])
    try:
        _write_lock(out / surrogate.store, pid=holder.pid, pid_start=_proc_start(holder.pid))
        with pytest.raises(LockError, match=f"in use by running pid {holder.pid}"):
            surrogate.run(out)
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="process start times need /proc")
@pytest.mark.slow
def test_a_stale_lock_is_taken_over_with_a_note(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    gone = subprocess.Popen(["true"])
    gone.wait()  # its pid now names no process
    _write_lock(out / surrogate.store, pid=gone.pid, pid_start=1.0)
    capsys.readouterr()
    assert surrogate.run(out) == 0
    err = capsys.readouterr().err
    assert "taking over stale lock" in err and f"pid {gone.pid}" in err
    assert not lock_path(out / surrogate.store).exists()
    # a reused pid (alive, but started after the lock was taken) is stale as well
    _write_lock(out / surrogate.store, pid=os.getpid(), pid_start=1.0)
    assert surrogate.run(out) == 0
    assert "taking over stale lock" in capsys.readouterr().err


def test_a_lock_of_another_host_needs_force_unlock(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    _write_lock(out / surrogate.store, host="compute-node-17", pid=4242)
    with pytest.raises(LockError, match="compute-node-17.*force_unlock=true"):
        surrogate.run(out)
    assert lock_path(out / surrogate.store).exists()
    capsys.readouterr()
    assert surrogate.run(out, "force_unlock=true") == 0
    assert "taking over forced lock" in capsys.readouterr().err
    assert not lock_path(out / surrogate.store).exists()


def test_an_unreadable_lock_is_not_guessed_at(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    lp = lock_path(out / surrogate.store)
    lp.parent.mkdir(parents=True)
    lp.write_text("")  # a creator killed between create and write
    with pytest.raises(LockError, match="unreadable.*force_unlock=true"):
        surrogate.run(out)
    assert surrogate.run(out, "force_unlock=true") == 0
    assert not lp.exists()


# -- verify and repair ------------------------------------------------------------------------

@pytest.mark.slow
def test_verify_finds_a_deleted_and_a_corrupt_chunk_and_repair_recomputes_them(clean, tmp_path,
                                                                               capsys, surrogate):
    out = surrogate.copy(clean, tmp_path / "damaged")
    _chunk(out / surrogate.store, "psa", (0, 1, 0, 0, 0)).unlink()
    _chunk(out / surrogate.store, "derailed", (0, 2, 0, 0, 0)).write_bytes(
        b"not a zstd frame, not a crc")
    capsys.readouterr()
    assert main(["verify", f"out={out}"]) == 1
    text = capsys.readouterr().out
    assert "block (0, 1, 0, 0, 0): psa: missing chunk" in text
    assert "block (0, 2, 0, 0, 0): derailed: corrupt chunk" in text
    assert main(["verify", f"out={out}", "repair=true"]) == 0
    assert "reset 2 damaged block(s)" in capsys.readouterr().out
    st = open_result(out / surrogate.store)["status"]
    assert (st.isel(khy=[1, 2]) == 0).all() and (st.isel(khy=0) != 0).all()
    assert main(["verify", f"out={out}"]) == 0
    capsys.readouterr()
    assert surrogate.run(out) == 0
    assert "30 cases in 2 batches to run" in capsys.readouterr().err  # exactly those two
    assert main(["verify", f"out={out}"]) == 0
    _assert_same_results(out / surrogate.store, clean / surrogate.store)


def test_a_resume_resets_done_blocks_with_missing_chunk_files(clean, tmp_path, capsys, surrogate):
    out = surrogate.copy(clean, tmp_path / "damaged")
    # t_derail would read as "no derailment"
    _chunk(out / surrogate.store, "t_derail", (0, 0, 0, 0, 0)).unlink()
    _chunk(out / surrogate.store, "monotone", (0, 2, 0, 0)).unlink()  # a per-line variable
    capsys.readouterr()
    assert surrogate.run(out) == 0
    err = capsys.readouterr().err
    assert "2 done block(s) with missing chunk files" in err
    assert "30 cases in 2 batches to run" in err
    _assert_same_results(out / surrogate.store, clean / surrogate.store)


@pytest.mark.parametrize("damage, kind", [
    ("wall_time", "wall_time: status/data"),   # an ok case that was never timed
    ("status", "status: status/data"),         # a missing cell inside a written block
    ("model_version", "model_version: model version"),
    ("reasons", "reasons: reasons"),           # failed/unstable cases without their reason
])
def test_verify_checks_status_data_versions_and_reasons(clean, tmp_path, capsys, damage, kind,
                                                        surrogate):
    out = surrogate.copy(clean, tmp_path / "s")
    if damage == "wall_time":
        surrogate.set(out, "wall_time", np.nan, (0, 1, 0, 0, 2))  # feq 1.0: ok
    elif damage == "status":
        surrogate.set(out, "status", 0, (0, 1, 0, 0, 2))
    elif damage == "model_version":
        surrogate.set(out, "model_version", 7, (0, 1, 0, 0, 2))
    else:
        (out / "vibration.reasons.jsonl").unlink()
    report = check_store(out / surrogate.store)
    capsys.readouterr()
    assert main(["verify", f"out={out}"]) == 1
    assert kind in capsys.readouterr().out
    expect = [(0, b, 0, 0, 0) for b in range(3)] if damage == "reasons" else [(0, 1, 0, 0, 0)]
    assert report.damaged_blocks == expect
    assert main(["verify", f"out={out}", "repair=true"]) == 0
    assert surrogate.run(out) == 0
    _assert_same_results(out / surrogate.store, clean / surrogate.store)


def test_verify_notes_torn_reason_lines_without_a_fault(clean, tmp_path, surrogate):
    out = surrogate.copy(clean, tmp_path / "s")
    with open(out / "vibration.reasons.jsonl", "a") as f:
        f.write('{"index": [0, 0, 1')  # a kill mid-append
    report = check_store(out / surrogate.store)
    assert report.faults == [] and any("unparseable" in n for n in report.notes)


def test_verify_bad_out_is_one_line_exit_2(tmp_path, capsys):
    assert main(["verify", f"out={tmp_path / 'nothing'}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such folder" in err[0]


def test_run_rejects_repair(tmp_path, surrogate):
    with pytest.raises(ConfigError, match="repair=true.*railsweep verify"):
        surrogate.run(tmp_path, "repair=true")


def test_a_store_from_before_model_versions_is_resumed_and_upgraded(clean, tmp_path, surrogate):
    out = surrogate.copy(clean, tmp_path / "s")
    # make it look like a format-1 store: no model_version array, no version attrs
    shutil.rmtree(out / surrogate.store / MODEL_VERSION)
    meta_path = out / surrogate.store / "zarr.json"
    meta = json.loads(meta_path.read_text())
    for k in ("model_versions", "code_versions", "store_format", "chunk_checksum"):
        meta["attributes"].pop(k)
    meta.pop("consolidated_metadata", None)
    meta_path.write_text(json.dumps(meta))
    shutil.rmtree(out / surrogate.store / "status" / "c" / "0" / "2")  # one block still to run
    assert "before per-case" in describe_versions(out / surrogate.store)
    assert surrogate.run(out) == 0
    ds = open_result(out / surrogate.store)
    assert list(ds.attrs["model_versions"]) == [models_version()]
    assert (ds[MODEL_VERSION] == 0).all()
    assert check_store(out / surrogate.store).faults == []


def test_a_store_from_before_the_derailment_position_is_resumed_and_upgraded(clean, tmp_path,
                                                                             surrogate):
    """Issue 19 added x_derail and derail_wheelset: an older store gets them (NaN) on resume."""
    out = surrogate.copy(clean, tmp_path / "p")
    for var in ("x_derail", "derail_wheelset"):
        shutil.rmtree(out / surrogate.store / var)
    meta_path = out / surrogate.store / "zarr.json"
    meta = json.loads(meta_path.read_text())
    meta.pop("consolidated_metadata", None)
    meta_path.write_text(json.dumps(meta))
    shutil.rmtree(out / surrogate.store / "status" / "c" / "0" / "2")  # one block still to run
    assert "x_derail" not in zarr.open_group(str(out / surrogate.store), mode="r")
    assert surrogate.run(out) == 0
    ds = open_result(out / surrogate.store)
    assert ds["x_derail"].attrs["units"] == "m" and ds["x_derail"].shape == ds["status"].shape
    assert "derail_wheelset" in ds and check_store(out / surrogate.store).faults == []
    assert "before the variable existed" in ds["x_derail"].attrs["note"]
    ref = open_result(clean / surrogate.store)
    for k in ("derailed", "status", "max_lateral", "limit_index"):
        xr.testing.assert_identical(ds[k], ref[k])

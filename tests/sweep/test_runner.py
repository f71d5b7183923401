"""The real ``railsweep run`` command: smoke sweep, kill-and-resume, bad input."""

import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import zarr

from sweep.store import open_result

CLI = [sys.executable, "-m", "sweep.cli"]
# enough batches (3 vehicles x 8 shapes) that a kill lands mid-sweep
KILL_GRID = ["preset=smoke", "study=differential", "cluster=sync",
             "study.differential.vehicles=[A,B,C]", "study.differential.speed_kmh=[300,400,500]",
             "study.differential.shapes=[single,parallel-5m,parallel-10m,parallel-20m,"
             "folding-5m,folding-10m,folding-20m,parallel-30m]"]


def _cli(args, timeout=600):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout)


def _to_run(stderr: str) -> int:
    m = re.search(r"([\d,]+) cases in \d+ batches to run", stderr)
    assert m, stderr
    return int(m.group(1).replace(",", ""))


def test_smoke_run_through_the_real_cli(tmp_path):
    out = _cli(["run", "preset=smoke", "cluster=sync", f"out={tmp_path}", "--quiet"])
    assert out.returncode == 0, out.stderr
    for study, n in {"vibration": 20, "differential": 10, "coupled": 10}.items():
        ds = open_result(tmp_path / f"{study}.zarr")
        assert int(np.isin(ds["status"], [1, 2, 3]).sum()) == n
        assert int((ds["status"] == 0).sum()) == 0
        assert ds.attrs["preset"] == "smoke"
    again = _cli(["run", "preset=smoke", "cluster=sync", f"out={tmp_path}", "--quiet"])
    assert again.returncode == 0 and _to_run(again.stderr) == 0


def test_driver_kill_then_rerun_finishes_only_missing_cases(tmp_path):
    out_a, out_b = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.Popen([*CLI, "run", *KILL_GRID, f"out={out_a}", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    status_path = out_a / "differential.zarr" / "status"
    deadline = time.time() + 300
    done = 0
    try:
        while time.time() < deadline and proc.poll() is None:
            if (status_path / "zarr.json").exists():
                st = np.asarray(zarr.open_array(str(status_path), mode="r")[...])
                done = int((st != 0).sum())
                if done >= 45:  # at least three batches on disk
                    break
            time.sleep(0.02)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
        proc.wait()
    if proc.returncode == 0:
        pytest.skip("the sweep finished before the kill (machine too fast for this grid)")
    assert proc.returncode == -signal.SIGKILL
    st = np.asarray(zarr.open_array(str(status_path), mode="r")[...])
    missing = int((st == 0).sum())
    assert 0 < missing < st.size
    rerun = _cli(["run", *KILL_GRID, f"out={out_a}", "--quiet"])
    assert rerun.returncode == 0, rerun.stderr
    assert _to_run(rerun.stderr) == missing  # only the missing cases ran
    clean = _cli(["run", *KILL_GRID, f"out={out_b}", "--quiet"])
    assert clean.returncode == 0, clean.stderr
    a = open_result(out_a / "differential.zarr").load()
    b = open_result(out_b / "differential.zarr").load()
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        if name == "wall_time":
            continue
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    for name in a.coords:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["config_hash"] == b.attrs["config_hash"]


def test_bad_input_exits_2_with_one_line_through_the_cli(tmp_path):
    out = _cli(["run", "preset=smoke", "cluster=sync", f"out={tmp_path}",
                "study.differential.vehicles=[A,Q]"])
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "Q" in out.stderr
    assert not os.listdir(tmp_path)


def test_plan_cli_default_is_quick():
    out = _cli(["plan"])
    assert out.returncode == 0, out.stderr
    assert "preset=quick" in out.stdout and "results/quick" in out.stdout

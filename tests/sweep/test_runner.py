"""The real ``railsweep run`` command: smoke sweep, kill-and-resume, bad input."""

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import zarr

from sweep.engine.run import build
from sweep.engine.store import open_result
from sweep.engine.worker import make_payloads

CLI = [sys.executable, "-m", "sweep.cli"]
HERE = Path(__file__).resolve().parent
# several batches (one per vehicle x speed, here): the kill lands in the third
KILL_GRID = ["preset=smoke", "study=differential", "cluster=sync",
             "study.differential.vehicles=[A,B]", "study.differential.speed_kmh=[300,400,500]",
             "study.differential.shapes=[single,parallel-10m,folding-10m,parallel-30m]"]


def _cli(args, timeout=600):
    return subprocess.run([*CLI, *args], capture_output=True, text=True, timeout=timeout)


def _to_run(stderr: str) -> int:
    m = re.search(r"([\d,]+) cases in \d+ batches to run", stderr)
    assert m, stderr
    return int(m.group(1).replace(",", ""))


@pytest.mark.slow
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


@pytest.mark.slow
def test_driver_kill_then_rerun_finishes_only_missing_cases(tmp_path):
    """A driver SIGKILLed mid-sweep (by its own model at a chosen case: deterministic on any
    machine), then the same ``railsweep run``: only the missing cases run, and the store equals
    an uninterrupted run's in every variable but wall_time."""
    out_a, out_b = tmp_path / "killed", tmp_path / "clean"
    _, p, ctx = build([*KILL_GRID, f"out={out_a}"])
    sizes = [int(pl.valid.sum()) for pl in make_payloads(p.studies["differential"],
                                                          ctx["differential"])]
    assert len(sizes) >= 4, sizes
    kill_at = sizes[0] + sizes[1] + 1  # the first case of the third batch
    driver = ("import sys; from sweep.engine.run import run; "
              "sys.exit(run(sys.argv[1:], quiet=True, model='killing_model:simulate'))")
    env = {**os.environ, "RAILSWEEP_TEST_KILL_AT": str(kill_at),
           "PYTHONPATH": os.pathsep.join([str(HERE), *filter(None, [os.environ.get("PYTHONPATH")])])}
    killed = subprocess.run([sys.executable, "-c", driver, *KILL_GRID, f"out={out_a}"], env=env,
                            capture_output=True, text=True, timeout=600)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    st = np.asarray(zarr.open_array(str(out_a / "differential.zarr" / "status"), mode="r")[...])
    assert int((st != 0).sum()) == sizes[0] + sizes[1]  # exactly the two finished batches
    missing = int((st == 0).sum())
    rerun = _cli(["run", *KILL_GRID, f"out={out_a}", "--quiet"])
    assert rerun.returncode == 0, rerun.stderr
    assert _to_run(rerun.stderr) == missing == sum(sizes[2:])  # only the missing cases ran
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

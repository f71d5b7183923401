"""Compile-target provenance of the stores (issue 20).

Numba compiles for the host CPU, and the maths library picks CPU-specific code paths, so round-off
can differ between machines and a chaotic near-limit case can end differently. A store records
the target of every case (``compile_target`` into the attrs ``compile_targets``); a resume on
another target, or a batch from a worker of another target, is accepted with a one-line warning;
``railsweep verify`` lists the targets and notes a store written on more than one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import zarr

from models._jit import compile_target, compile_target_label
from sweep.cli import main
from sweep.engine.store import open_result, stored_targets
from sweep.engine.verify import check_store
from sweep.engine.worker import compile_target_json, run_batch
from sweep.schema import COMPILE_TARGET, UNKNOWN_TARGET

HERE = Path(__file__).resolve().parent
OTHER = json.dumps({"cpu_name": "generic", "cpu_features": "", "numba": "0", "llvm": "0"},
                   sort_keys=True)


def test_compile_target_names_numba_cpu_and_features():
    t = compile_target()
    assert t["cpu_name"] and t["cpu_name"] != "host"
    assert json.loads(compile_target_json()) == t
    assert compile_target_label(t).startswith(t["cpu_name"] + " #")


def test_a_store_records_the_target_of_every_case(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    assert surrogate.run(out) == 0
    assert "warning" not in capsys.readouterr().err
    ds = open_result(out / surrogate.store)
    assert list(ds.attrs["compile_targets"]) == [compile_target_json()]
    assert ds[COMPILE_TARGET].attrs["long_name"].startswith("index into the attrs compile_targets")
    done = ds.status.isin([1, 2, 3, 4])
    assert (ds[COMPILE_TARGET].where(done) == 0).all()
    report = check_store(out / surrogate.store)
    assert report.faults == [] and not [n for n in report.notes if "compile targets" in n]
    assert main(["verify", f"out={out}"]) == 0
    row = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith(surrogate.store)][0]
    assert compile_target()["cpu_name"] in row


@pytest.mark.slow
def test_a_store_written_on_two_targets_warns_and_verify_reports_it(tmp_path, capsys, surrogate):
    # the first batch comes from a worker whose Numba compiled for the generic x86-64 target
    out = tmp_path / "s"
    env = {**os.environ, "NUMBA_CPU_NAME": "generic",
           "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])}
    # the subprocess opens the store of the surrogate grid as surrogate.one_batch does, with the
    # public API, and writes the first batch (surrogate_model imports from PYTHONPATH)
    code = ("import dataclasses; from pathlib import Path; "
            "from sweep.engine.run import build; from sweep.engine.store import open_store; "
            "from sweep.engine.worker import make_payloads, run_batch; "
            f"out = Path({str(out)!r}); "
            f"cfg, p, ctx = build({[*surrogate.grid, f'out={out}']!r}); "
            "sp = p.studies['vibration']; "
            f"store = open_store(out / {surrogate.store!r}, sp, cfg); "
            f"context = dataclasses.replace(ctx['vibration'], model={surrogate.model!r}); "
            "store.write(run_batch(make_payloads(sp, context)[0]))")
    subprocess.run([sys.executable, "-c", code], env=env, cwd=HERE, check=True,
                   capture_output=True, text=True, timeout=300)
    first = stored_targets(out / surrogate.store)
    assert [json.loads(t)["cpu_name"] for t in first] == ["generic"]
    capsys.readouterr()
    assert surrogate.run(out) == 0  # resumed here, on the host target
    err = capsys.readouterr().err
    warn = [ln for ln in err.splitlines() if ln.startswith("railsweep: warning:")]
    assert warn and all("near-limit cases can differ across targets" in w for w in warn)
    here = compile_target()["cpu_name"]
    assert "CPU target(s) generic #" in warn[0] and f"compiled for {here} #" in warn[0]
    ds = open_result(out / surrogate.store)
    assert len(ds.attrs["compile_targets"]) == 2
    ct = ds[COMPILE_TARGET].values
    assert (ct[:, 0] == 0).all() and (ct[:, 1:] == 1).all()  # block khy=linear: generic
    report = check_store(out / surrogate.store)
    assert report.faults == []
    note = [n for n in report.notes if "compile targets" in n]
    assert len(note) == 1 and "generic #" in note[0] and f"{here} #" in note[0]
    assert "(15 cases)" in note[0] and "(30 cases)" in note[0]
    assert main(["verify", f"out={out}"]) == 0  # mixed targets are reported, not a fault
    text = capsys.readouterr().out
    assert f"generic,{here}" in text and "written on 2 compile targets" in text
    print(text)  # the must-show output: pytest -s shows it


def test_a_worker_batch_of_another_target_is_written_with_a_warning(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    store, payloads = surrogate.one_batch(out)
    store.write(run_batch(payloads[0]))
    r = run_batch(payloads[1])
    assert r.compile_target == compile_target_json()
    r.compile_target = OTHER  # a node of a heterogeneous cluster
    capsys.readouterr()
    store.write(r)
    assert "now gets cases compiled for generic #" in capsys.readouterr().err
    assert stored_targets(out / surrogate.store) == [compile_target_json(), OTHER]
    assert (zarr.open_array(str(out / surrogate.store / COMPILE_TARGET))[0, 1] == 1).all()


def test_a_resume_on_another_target_warns_before_any_case_runs(tmp_path, capsys, surrogate):
    out = tmp_path / "s"
    store, payloads = surrogate.one_batch(out)
    r = run_batch(payloads[0])
    r.compile_target = OTHER  # the store was started on another machine type
    store.write(r)
    capsys.readouterr()
    assert surrogate.run(out) == 0
    err = capsys.readouterr().err.splitlines()
    first_warning = next(i for i, ln in enumerate(err) if ln.startswith("railsweep: warning:"))
    plan_line = next(i for i, ln in enumerate(err) if "batches to run" in ln)
    assert first_warning < plan_line


@pytest.mark.slow
def test_verify_faults_a_compile_target_index_outside_the_attrs(tmp_path, capsys, surrogate):
    clean = tmp_path / "clean"
    assert surrogate.run(clean) == 0
    out = surrogate.copy(clean, tmp_path / "s")
    surrogate.set(out, COMPILE_TARGET, 3, (0, 1, 0, 0, 2))
    report = check_store(out / surrogate.store)
    assert report.damaged_blocks == [(0, 1, 0, 0, 0)]
    capsys.readouterr()
    assert main(["verify", f"out={out}"]) == 1
    assert "compile_target: compile target: index [0, 3] outside the 1 compile_targets" in \
        capsys.readouterr().out
    assert main(["verify", f"out={out}", "repair=true"]) == 0
    assert surrogate.run(out) == 0 and check_store(out / surrogate.store).faults == []


@pytest.mark.slow
def test_a_store_from_before_compile_targets_is_upgraded_on_resume(tmp_path, capsys, surrogate):
    import shutil

    out = tmp_path / "s"
    assert surrogate.run(out) == 0
    shutil.rmtree(out / surrogate.store / COMPILE_TARGET)
    meta_path = out / surrogate.store / "zarr.json"
    meta = json.loads(meta_path.read_text())
    meta["attributes"].pop("compile_targets")
    meta.pop("consolidated_metadata", None)
    meta_path.write_text(json.dumps(meta))
    shutil.rmtree(out / surrogate.store / "status" / "c" / "0" / "2")  # one block still to run
    notes = check_store(out / surrogate.store).notes
    assert any("before per-case compile targets" in n for n in notes)
    capsys.readouterr()
    assert surrogate.run(out) == 0
    assert "now gets cases compiled for" in capsys.readouterr().err  # unknown -> this target
    targets = stored_targets(out / surrogate.store)
    assert targets == [UNKNOWN_TARGET, compile_target_json()]
    ct = open_result(out / surrogate.store)[COMPILE_TARGET].values
    assert (ct[:, :2] == 0).all() and (ct[:, 2] == 1).all()
    assert check_store(out / surrogate.store).faults == []

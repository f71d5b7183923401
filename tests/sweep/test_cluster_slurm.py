"""kind=slurm against a real single-node SLURM started by ci/slurm/start.sh.

Needs root and Debian's ``slurm-wlm`` + ``munge``. The daemons are stopped by the fixture
finalizer. Without the SLURM packages the tests skip with the reason. With them but SLURM unable
to start (not root, a daemon that fails, a node that never gets idle), the tests skip with the
tail of the daemon logs on a developer machine, and *fail* in CI (environment ``CI=true``, as
``.ci/run`` runs), so CI cannot go green without a working SLURM.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from sweep.backends import BackendError, ClusterSpec, open_backend

ROOT = Path(__file__).resolve().parents[2]
START, STOP = ROOT / "ci" / "slurm" / "start.sh", ROOT / "ci" / "slurm" / "stop.sh"

pytestmark = pytest.mark.cluster


def in_ci() -> bool:
    """True under CI (``CI`` set to true/1/yes, as GitHub Actions, GitLab and ``.ci/run`` do)."""
    return os.environ.get("CI", "").strip().lower() in ("true", "1", "yes")


def cannot_start(reason: str) -> None:
    """SLURM is installed but cannot run here: a failure in CI, a skip elsewhere."""
    if in_ci():
        pytest.fail(f"CI=true and SLURM cannot start: {reason}", pytrace=False)
    pytest.skip(reason)


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    """A running single-node SLURM; yields its state folder with SLURM_CONF exported."""
    missing = [exe for exe in ("slurmctld", "slurmd", "munged", "sbatch") if not shutil.which(exe)]
    if missing:
        pytest.skip(f"SLURM not installed ({', '.join(missing)} missing): "
                    "apt-get install -y slurm-wlm munge")
    if os.geteuid() != 0:
        cannot_start("the single-node SLURM needs root (SlurmUser=root)")
    folder = tmp_path_factory.mktemp("slurm")
    try:
        proc = subprocess.run(["bash", str(START), str(folder)], capture_output=True, text=True,
                              timeout=90)
    except subprocess.TimeoutExpired as exc:
        subprocess.run(["bash", str(STOP), str(folder)], timeout=60)
        cannot_start(f"ci/slurm/start.sh timed out: {exc.stderr!s:.2000}")
    if proc.returncode != 0:
        subprocess.run(["bash", str(STOP), str(folder)], timeout=60)
        print(proc.stdout, proc.stderr)
        cannot_start(f"SLURM did not start: {proc.stderr[-2000:]}")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SLURM_CONF", str(folder / "slurm.conf"))
        # the jobs inherit this environment (sbatch --export=ALL): tests/sweep importable there
        # (the worker_funcs fixture's functions travel by value and need no import)
        mp.setenv("PYTHONPATH", os.pathsep.join(
            [str(Path(__file__).parent), *filter(None, [os.environ.get("PYTHONPATH")])]))
        try:
            yield folder
        finally:
            subprocess.run(["bash", str(STOP), str(folder)], timeout=60)


def test_single_node_slurm_runs_sbatch(slurm, tmp_path):
    out = tmp_path / "job.out"
    job = subprocess.run(["sbatch", "--parsable", "-t", "1", "-o", str(out),
                          "--wrap", "echo ran-$SLURM_JOB_ID"], capture_output=True, text=True,
                         timeout=60, cwd=tmp_path)
    assert job.returncode == 0, job.stderr
    expected = f"ran-{job.stdout.strip().split(';')[0]}"
    deadline = time.monotonic() + 60  # (sbatch --wait polls only every 10 s)
    while time.monotonic() < deadline and not (out.exists() and out.read_text().strip()):
        time.sleep(0.2)
    assert out.read_text().strip() == expected


def test_map_through_slurm_jobs(slurm, tmp_path, monkeypatch, worker_funcs):
    monkeypatch.chdir(tmp_path)  # the jobs' slurm-<id>.out files land here
    spec = ClusterSpec(kind="slurm", n_workers=2, cores=1, memory="1GiB", walltime="00:10:00",
                       dashboard=False, start_timeout=120.0)
    with open_backend(spec) as be:
        assert be.n_workers == 2
        got: dict[int, list] = {}
        be.map_batches(worker_funcs.square_with_env, list(range(12)),
                       lambda i, r: got.setdefault(i, []).append(r))
    assert sorted(got) == list(range(12))
    assert all(len(v) == 1 and v[0][0] == i * i for i, v in got.items())
    job_ids = {v[0][1] for v in got.values()}
    assert None not in job_ids  # every batch ran inside a SLURM job
    assert len({v[0][2] for v in got.values()}) <= 2
    # closing the backend cancelled the jobs (they leave the queue after completing)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        queue = subprocess.run(["squeue", "-h", "-o", "%i"], capture_output=True, text=True,
                               timeout=30)
        if not set(queue.stdout.split()) & job_ids:
            break
        time.sleep(0.5)
    assert not set(queue.stdout.split()) & job_ids


def test_slurm_refused_job_script_fails_fast_in_slurms_words(slurm, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = ClusterSpec(kind="slurm", n_workers=1, cores=1, memory="1GiB", walltime="00:05:00",
                       queue="no-such-partition", dashboard=False, start_timeout=60.0)
    t0 = time.monotonic()
    with pytest.raises(BackendError, match=r"^cluster.kind=slurm: sbatch refuses") as err:
        open_backend(spec)
    print(err.value)
    assert time.monotonic() - t0 < 30  # not the 60 s start_timeout
    assert "\n" not in str(err.value) and "partition" in str(err.value).lower()


def test_slurm_workers_that_never_start_give_one_line(slurm, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = ClusterSpec(kind="slurm", n_workers=1, cores=1, memory="1GiB", walltime="00:05:00",
                       python=str(tmp_path / "no-such-python"), dashboard=False,
                       start_timeout=5.0)
    with pytest.raises(BackendError, match=r"^cluster.kind=slurm: 0 of 1 worker") as err:
        open_backend(spec)
    print(err.value)
    assert "\n" not in str(err.value)

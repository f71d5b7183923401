"""Execution backends: same results everywhere, worker deaths survived, failures reported."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from models.params import ParameterError
from sweep.backends import KINDS, BackendError, ClusterSpec, jobqueue_cluster, open_backend

FEQS = [[0.5, 0.8], [1.0, 1.3], [1.7], [2.2, 2.9, 3.0], [0.3]]


def _collect(backend, func, payloads, **kw) -> dict[int, list]:
    """Run a map and return every index's results (a list, to catch duplicates)."""
    got: dict[int, list] = {}
    backend.map_batches(func, payloads, lambda i, r: got.setdefault(i, []).append(r), **kw)
    return got


@pytest.fixture(scope="module")
def local():
    with open_backend(ClusterSpec(kind="local", n_workers=2, dashboard=False)) as be:
        yield be


@pytest.fixture(scope="module")
def ray_backend():
    pytest.importorskip("ray")
    with open_backend(ClusterSpec(kind="ray", n_workers=2, dashboard=False)) as be:
        yield be


@pytest.fixture(scope="module")
def dask_scheduler():
    """An external Dask cluster to attach to with kind=address."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster:
        yield cluster


@pytest.fixture
def backend(request, local, dask_scheduler):
    kind = request.param
    if kind == "sync":
        with open_backend(ClusterSpec(kind="sync")) as be:
            yield be
    elif kind == "local":
        yield local
    elif kind == "ray":
        yield request.getfixturevalue("ray_backend")
    else:
        spec = ClusterSpec(kind="address", address=dask_scheduler.scheduler_address,
                           n_workers=2, start_timeout=30.0)
        with open_backend(spec) as be:
            yield be


ALL = ["sync", "local", "ray", "address"]


# --- results ------------------------------------------------------------------------------


@pytest.mark.parametrize("backend", ALL, indirect=True)
def test_every_kind_gives_the_serial_results_bit_for_bit(backend, worker_funcs):
    backend.warmup(worker_funcs.compile_structure)
    got = _collect(backend, worker_funcs.peak_drifts, FEQS)
    assert sorted(got) == list(range(len(FEQS)))
    for i, feqs in enumerate(FEQS):
        assert len(got[i]) == 1
        # same bits as in-process
        np.testing.assert_array_equal(got[i][0], worker_funcs.peak_drifts(feqs))
    assert np.all(got[3][0] > 0.0)


@pytest.mark.parametrize("backend", ALL, indirect=True)
def test_empty_map_and_workers(backend, worker_funcs):
    assert backend.n_workers == (1 if backend.kind == "sync" else 2)
    backend.map_batches(worker_funcs.peak_drifts, [], lambda i, r: pytest.fail("no payloads"))


def test_address_backend_leaves_the_external_cluster_running(dask_scheduler, worker_funcs):
    spec = ClusterSpec(kind="address", address=dask_scheduler.scheduler_address, dashboard=False)
    with open_backend(spec) as be:
        assert _collect(be, worker_funcs.sleepy, [(3, 0.0)])[0][0][0] == 9
    assert len(dask_scheduler.scheduler.workers) == 2


def test_address_backend_unreachable_scheduler_is_one_line():
    spec = ClusterSpec(kind="address", address="tcp://127.0.0.1:1", start_timeout=2.0)
    with pytest.raises(BackendError, match=r"cluster.address='tcp://127.0.0.1:1'") as err:
        open_backend(spec)
    assert "\n" not in str(err.value)


def test_map_stops_when_no_workers_are_left(worker_funcs):
    """All workers gone (e.g. every SLURM job ended): a one-line error, not a hang."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as ext:
        spec = ClusterSpec(kind="address", address=ext.scheduler_address, start_timeout=2.0)
        with open_backend(spec) as be:

            def on_done(i, r):
                if i == 0:
                    ext.scale(0)

            t0 = time.monotonic()
            with pytest.raises(BackendError, match=r"no workers connected for 2 s") as err:
                be.map_batches(worker_funcs.sleepy, [(0, 0.0)] + [(i, 1.0) for i in range(1, 6)],
                               on_done)
            assert time.monotonic() - t0 < 20
            assert "\n" not in str(err.value) and "payload(s) unfinished" in str(err.value)


def _profiler_enabled() -> bool:
    import dask

    return bool(dask.config.get("distributed.worker.profile.enabled"))


def test_local_workers_run_without_the_profiler_unless_asked(local):
    assert set(local.client.run(_profiler_enabled).values()) == {False}
    with open_backend(ClusterSpec(kind="local", n_workers=1, dashboard=False, profile=True)) as be:
        assert set(be.client.run(_profiler_enabled).values()) == {True}


def test_in_flight_tasks_are_bounded(local, worker_funcs):
    submitted = []
    done = []
    real_submit = local.client.submit

    def counting_submit(*args, **kwargs):
        submitted.append(1)
        return real_submit(*args, **kwargs)

    local.client.submit = counting_submit
    try:
        in_flight = []

        def on_done(i, r):
            done.append(i)
            in_flight.append(len(submitted) - len(done) + 1)

        local.map_batches(worker_funcs.sleepy, [(i, 0.0) for i in range(60)], on_done)
    finally:
        del local.client.submit
    assert sorted(done) == list(range(60))
    assert max(in_flight) <= local._limit() < 60


# --- worker deaths ------------------------------------------------------------------------


def test_sigkill_a_dask_worker_mid_sweep(tmp_path, worker_funcs):
    """A worker killed while batches run: its batch reruns, every result arrives exactly once."""
    spec = ClusterSpec(kind="local", n_workers=2, dashboard=False)
    with open_backend(spec) as be:
        be.warmup(worker_funcs.MarkPid(str(tmp_path)))
        pids = be.client.run(os.getpid)
        assert set(worker_funcs.warm_pids(str(tmp_path))) == set(pids.values())
        victim = next(iter(pids.values()))
        payloads = [(i, 0.4) for i in range(12)]
        got: dict[int, list] = {}

        def on_done(i, result):
            if not got:  # both workers are busy with their next batch now
                os.kill(victim, signal.SIGKILL)
            got.setdefault(i, []).append(result)

        be.map_batches(worker_funcs.sleepy, payloads, on_done)
        assert sorted(got) == list(range(12))
        assert all(len(v) == 1 for v in got.values())
        assert all(v[0][0] == i * i for i, v in got.items())
        with pytest.raises(ProcessLookupError):
            os.kill(victim, 0)
        # the nanny's replacement worker ran the warmup plugin, exactly once per process
        deadline = time.monotonic() + 30
        while len(be.client.nthreads()) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        new = set(be.client.run(os.getpid).values())
        assert victim not in new
        warm = worker_funcs.warm_pids(str(tmp_path))
        assert new <= set(warm) and set(warm.values()) == {1}


def test_killed_worker_is_resubmitted_then_reported(tmp_path, worker_funcs):
    """KilledWorker (a batch whose workers keep dying): resubmitted, then one line."""
    import dask
    import distributed  # noqa: F401  (loads its config defaults before we override one)

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        be = open_backend(ClusterSpec(kind="local", n_workers=2, dashboard=False))
    with be:
        once, always = tmp_path / "once", tmp_path / "always"
        once.mkdir()
        always.mkdir()
        got = _collect(be, worker_funcs.suicidal,
                       [(i, str(once), 1 if i == 2 else 0) for i in range(4)], retries=1)
        assert got == {i: [i] for i in range(4)}
        assert worker_funcs.calls(str(once), 2) == 2
        # With allowed-failures=0 a task merely queued on the dying worker is killed too, so the
        # always-dying payload goes alone: which bystander fails first would be a race.
        with pytest.raises(BackendError) as err:
            _collect(be, worker_funcs.suicidal, [(7, str(always), 99)], retries=1)
        msg = str(err.value)
        assert "\n" not in msg
        assert "payload 0 of 1 failed after 2 attempt(s)" in msg and "KilledWorker" in msg
        assert worker_funcs.calls(str(always), 7) == 2


def test_sigkill_a_ray_worker_mid_sweep(ray_backend, worker_funcs):
    got: dict[int, list] = {}
    killed = []

    def on_done(i, result):
        if not killed:  # the process that returned this result is running the next batch
            killed.append(result[1])
            os.kill(result[1], signal.SIGKILL)
        got.setdefault(i, []).append(result)

    ray_backend.map_batches(worker_funcs.sleepy, [(i, 0.4) for i in range(10)], on_done)
    assert sorted(got) == list(range(10))
    assert all(len(v) == 1 and v[0][0] == i * i for i, v in got.items())
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)


def test_ray_warmup_runs_once_in_every_process_that_runs_a_batch(ray_backend, tmp_path,
                                                                 worker_funcs):
    ray_backend.warmup(worker_funcs.MarkPid(str(tmp_path)))
    got = _collect(ray_backend, worker_funcs.sleepy, [(i, 0.05) for i in range(8)])
    pids = {v[0][1] for v in got.values()}
    warm = worker_funcs.warm_pids(str(tmp_path))
    assert pids <= set(warm)
    assert set(warm.values()) == {1}


# --- failures in func ---------------------------------------------------------------------


@pytest.mark.parametrize("backend", ["sync", "local", "ray"], indirect=True)
def test_exception_is_retried_then_succeeds(backend, tmp_path, worker_funcs):
    folder = str(tmp_path)
    payloads = [(i, folder, 2 if i == 1 else 0) for i in range(3)]
    got = _collect(backend, worker_funcs.flaky, payloads, retries=2)
    assert {i: v for i, v in got.items()} == {0: [0], 1: [1], 2: [2]}
    assert [worker_funcs.calls(folder, i) for i in range(3)] == [1, 3, 1]


@pytest.mark.parametrize("backend", ["sync", "local", "ray"], indirect=True)
def test_exception_after_retries_is_one_line_naming_the_payload(backend, tmp_path, worker_funcs):
    folder = str(tmp_path)
    payloads = [(i, folder, 99 if i == 3 else 0) for i in range(5)]
    with pytest.raises(BackendError) as err:
        _collect(backend, worker_funcs.flaky, payloads, retries=1)
    msg = str(err.value)
    assert "\n" not in msg
    assert "payload 3 of 5 failed after 2 attempt(s)" in msg
    assert "ValueError: boom 3" in msg
    assert worker_funcs.calls(folder, 3) == 2
    # the backend is still usable afterwards
    assert _collect(backend, worker_funcs.flaky, [(7, folder, 0)])[0] == [7]


def test_exception_in_on_done_propagates(local, worker_funcs):
    def on_done(i, r):
        raise KeyError("driver side")

    with pytest.raises(KeyError, match="driver side"):
        local.map_batches(worker_funcs.sleepy, [(i, 0.0) for i in range(30)], on_done)
    assert _collect(local, worker_funcs.sleepy, [(2, 0.0)])[0][0][0] == 4


# --- configuration ------------------------------------------------------------------------


def test_unknown_kind_is_one_line_listing_valid_kinds():
    with pytest.raises(ParameterError) as err:
        ClusterSpec(kind="foo")
    msg = str(err.value)
    assert msg.startswith("cluster.kind='foo'")
    assert "valid kinds are " + ", ".join(KINDS) in msg
    assert "\n" not in msg


def test_config_groups_compose():
    from sweep.config import ConfigError, compose

    assert compose(["cluster=sync"]).cluster == ClusterSpec(kind="sync", retries=0)
    assert compose([]).cluster.kind == "local"
    ray = compose(["cluster=ray", "cluster.n_workers=3"]).cluster
    assert (ray.kind, ray.n_workers) == ("ray", 3)
    with pytest.raises(ParameterError, match=r"^cluster.kind='foo': .*valid kinds are sync"):
        compose(["cluster.kind=foo"])
    with pytest.raises(ConfigError, match="valid options are address, local, pbs, ray, slurm"):
        compose(["cluster=foo"])
    with pytest.raises(ParameterError, match=r"cluster.address=None: .*tcp://"):
        compose(["cluster=address"])
    addr = compose(["cluster=address", "cluster.address=tcp://10.0.0.1:8786"]).cluster
    assert addr.address == "tcp://10.0.0.1:8786"


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"kind": "address"}, "cluster.address=None"),
        ({"kind": "address", "address": "host:8786"}, "cluster.address='host:8786'"),
        ({"n_workers": 0}, "cluster.n_workers=0"),
        ({"threads_per_worker": 1.5}, "cluster.threads_per_worker=1.5"),
        ({"retries": -1}, "cluster.retries=-1"),
        ({"kind": "slurm", "memory": "lots"}, "cluster.memory='lots'"),
        ({"kind": "pbs", "walltime": "1 hour"}, "cluster.walltime='1 hour'"),
        ({"kind": "slurm", "cores": 3, "threads_per_worker": 2}, "cluster.cores=3"),
    ],
)
def test_bad_specs_fail_in_one_line(kwargs, key):
    with pytest.raises(ParameterError) as err:
        ClusterSpec(**kwargs)
    assert str(err.value).startswith(key)
    assert "\n" not in str(err.value)


def test_pbs_job_script():
    """PBS is not installable here: check the generated job script (untested on a real PBS)."""
    spec = ClusterSpec(kind="pbs", cores=4, threads_per_worker=2, memory="8GiB",
                       walltime="02:00:00", queue="workq", account="proj42",
                       job_extra_directives=["-l place=scatter"], python="/opt/py/bin/python",
                       dashboard=False)
    cluster = jobqueue_cluster(spec)
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    lines = script.splitlines()
    assert lines[0].startswith("#!")
    for expected in ("#PBS -q workq", "#PBS -A proj42", "#PBS -l select=1:ncpus=4:mem=8192MB",
                     "#PBS -l walltime=02:00:00", "#PBS -l place=scatter"):
        assert expected in lines
    worker = lines[-1].split()
    assert worker[:3] == ["/opt/py/bin/python", "-m", "distributed.cli.dask_worker"]
    assert worker[3].startswith("tcp://")
    assert worker[worker.index("--nthreads") + 1] == "2"
    assert worker[worker.index("--nworkers") + 1] == "2"  # 4 cores / 2 threads per worker


def test_slurm_job_script():
    spec = ClusterSpec(kind="slurm", cores=2, memory="3GiB", walltime="00:20:00",
                       queue="short", job_extra_directives=["--constraint=cpu"], dashboard=False)
    cluster = jobqueue_cluster(spec)
    try:
        lines = cluster.job_script().splitlines()
    finally:
        cluster.close()
    for expected in ("#SBATCH -p short", "#SBATCH --cpus-per-task=2", "#SBATCH -t 00:20:00",
                     "#SBATCH --constraint=cpu"):
        assert expected in lines
    assert any(line.startswith("#SBATCH --mem=") for line in lines)
    assert "--nworkers 2" in lines[-1] and "--nthreads 1" in lines[-1]

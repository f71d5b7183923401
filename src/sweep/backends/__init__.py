"""Execution backends: run batches of cases on a laptop, an existing scheduler, SLURM/PBS or Ray.

One small interface hides every backend (docs/architecture.md, docs/clusters.md)::

    with open_backend(ClusterSpec(kind="local")) as be:
        be.warmup(compile_kernels)                    # once in every worker process
        be.map_batches(run_batch, batches, on_done)   # on_done(index, result) in the driver

Kinds (config group ``cluster``, ``conf/cluster/<kind>.yaml``):

``sync``
    In-process loop, for debugging (breakpoints and tracebacks work).
``local``
    A Dask ``LocalCluster`` of worker processes (one per core, one thread each). The default.
``address``
    Attach to a running Dask scheduler (``cluster.address=tcp://host:8786``).
``slurm`` / ``pbs``
    dask-jobqueue: every job is one worker (``cluster.cores // cluster.threads_per_worker``
    processes); ``cluster.n_workers`` jobs are submitted.
``ray``
    Ray tasks (``ray.remote`` with ``max_retries``; not Dask-on-Ray), on a local Ray started
    here or on ``cluster.address``.

A payload is a batch of cases (seconds of work), never one case: a no-op task costs about 3 ms
on Dask and 0.8 ms on Ray on the 2-core CI machine (benchmarks/test_bench_dispatch.py), and the
scheduler holds every future in memory. At most
``max(16, 2 x worker threads)`` payloads are in flight, so a 210,000-case sweep does not flood
it.

Failures: an exception in ``func`` is retried ``retries`` times (Dask ``retries=``, Ray
``max_retries`` with ``retry_exceptions``); a worker that dies mid-task (SIGKILL, out of memory)
is replaced by its nanny (Dask) or raylet (Ray) and the task reruns elsewhere. A Dask task whose
workers keep dying ends as ``KilledWorker``; the driver resubmits it up to ``retries`` times.
After that :class:`BackendError` names the payload index in one line. Every index reaches
``on_done`` exactly once.
"""


from __future__ import annotations

import contextlib
import sys

from sweep.backends.base import (  # noqa: F401 - the public interface
    KINDS,
    Backend,
    BackendError,
    ClusterSpec,
    SyncBackend,
    _one_line,
    default_workers,
)
from sweep.backends.dask_cluster import DaskBackend, _wait_for_workers  # noqa: F401
from sweep.backends.jobqueue import _sbatch_refusal, jobqueue_cluster  # noqa: F401
from sweep.backends.ray_tasks import RayBackend  # noqa: F401


def open_backend(spec: ClusterSpec) -> Backend:
    """Start (or attach to) the workers described by ``spec``.

    Parameters
    ----------
    spec : ClusterSpec
        The ``cluster`` config group.

    Returns
    -------
    Backend
        Use as ``with open_backend(spec) as be: ...``; leaving the block closes what was started.

    Raises
    ------
    BackendError
        One line when the cluster cannot start or workers do not connect in time.
    """
    if spec.kind == "sync":
        return SyncBackend(retries=spec.retries)
    if spec.kind == "ray":
        return _announce(RayBackend(spec))
    from distributed import Client, LocalCluster

    if spec.kind == "local":
        import dask

        n = int(spec.n_workers or default_workers())
        # the nannies hand this config to every worker process they (re)start
        with dask.config.set({"distributed.worker.profile.enabled": bool(spec.profile)}):
            cluster = LocalCluster(
                n_workers=n, threads_per_worker=int(spec.threads_per_worker), processes=True,
                dashboard_address=":8787" if spec.dashboard else None,
                # no dashboard: its HTTP server (health checks) still listens; any free port does
                scheduler_kwargs=None if spec.dashboard else {"dashboard_address": ":0"},
            )
        client = Client(cluster)
        return _announce(DaskBackend(client, cluster, kind="local", retries=spec.retries,
                                     stall_timeout=spec.start_timeout))
    if spec.kind == "address":
        try:
            client = Client(spec.address, timeout=spec.start_timeout)
        except (OSError, TimeoutError) as exc:
            raise BackendError(
                f"cluster.address={spec.address!r}: cannot connect to a Dask scheduler "
                f"({_one_line(exc)})"
            ) from exc
        try:
            _wait_for_workers(client, int(spec.n_workers or 1), spec,
                              "start workers with: dask worker " + str(spec.address))
        except BackendError:
            client.close()
            raise
        return _announce(DaskBackend(client, None, kind="address", retries=spec.retries,
                                     stall_timeout=spec.start_timeout))
    # slurm / pbs
    cluster = jobqueue_cluster(spec)
    refusal = _sbatch_refusal(cluster) if spec.kind == "slurm" else None
    if refusal:
        with contextlib.suppress(Exception):
            cluster.close()
        raise BackendError(f"cluster.kind=slurm: sbatch refuses the job script: {refusal}")
    jobs = int(spec.n_workers or 1)
    per_job = max(1, int(spec.cores) // int(spec.threads_per_worker))
    try:
        cluster.scale(jobs=jobs)
        client = Client(cluster)
        queue_cmd = "squeue" if spec.kind == "slurm" else "qstat"
        _wait_for_workers(client, jobs * per_job, spec,
                          f"check the jobs with {queue_cmd} and their output files")
    except BaseException:
        with contextlib.suppress(Exception):
            cluster.close()
        raise
    return _announce(DaskBackend(client, cluster, kind=spec.kind, retries=spec.retries,
                                 stall_timeout=spec.start_timeout))


def _announce(backend: Backend) -> Backend:
    if backend.dashboard_link:
        print(f"railsweep: {backend.kind} dashboard at {backend.dashboard_link}", file=sys.stderr)
    return backend

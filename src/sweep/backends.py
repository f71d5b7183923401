"""Execution backends: run batches of cases on a laptop, an existing scheduler, SLURM/PBS or Ray.

One small interface hides every backend (DESIGN §3)::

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

import abc
import asyncio
import collections
import contextlib
import os
import re
import sys
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Optional

from models.params import Validated, quantity

KINDS: tuple[str, ...] = ("sync", "local", "address", "slurm", "pbs", "ray")

_WALLTIME = re.compile(r"^(\d+-)?\d{1,3}(:\d{2}){0,2}$")


class BackendError(RuntimeError):
    """A cluster could not start, or a payload failed after its retries; the message is one line."""


@dataclass(frozen=True)
class ClusterSpec(Validated):
    """Where and how the batches of a sweep run (config group ``cluster``).

    Attributes
    ----------
    kind : str
        ``sync``, ``local``, ``address``, ``slurm``, ``pbs`` or ``ray``.
    n_workers : int or None
        ``local``: worker processes (None = number of cores); ``ray``: CPUs of a local Ray
        (None = number of cores); ``slurm``/``pbs``: jobs to submit (None = 1); ``address``:
        workers to wait for before starting (None = at least one).
    threads_per_worker : int
        Threads per worker process [1] (kernels release the GIL); Ray: CPUs per task.
    address : str or None
        ``address``: the Dask scheduler, e.g. ``tcp://host:8786`` (required); ``ray``: a running
        Ray cluster (``auto``, ``host:6379``, ``ray://host:10001``); None starts a local Ray.
    cores : int
        ``slurm``/``pbs``: cores per job [1].
    memory : str
        ``slurm``/``pbs``: memory per job, e.g. ``2GiB``.
    walltime : str
        ``slurm``/``pbs``: job time limit ``[D-]HH:MM:SS``.
    queue, account : str or None
        ``slurm``/``pbs``: partition/queue and account/project (None = the site default or
        ``~/.config/dask/jobqueue.yaml``).
    job_extra_directives : list of str
        ``slurm``/``pbs``: extra ``#SBATCH``/``#PBS`` lines, e.g. ``["--constraint=cpu"]``.
    python : str or None
        ``slurm``/``pbs``: Python executable on the compute nodes (None = this interpreter).
    dashboard : bool
        Start the Dask/Ray dashboard (needs ``bokeh`` for Dask) and print its link.
    profile : bool
        ``local``: run Dask's statistical profiler in the workers (the dashboard's Profile page).
        Off by default: it samples every thread 100 times a second, and on a laptop the workers
        share the cores with the driver and the scheduler.
    retries : int
        Reruns of a failed payload before the sweep stops [1].
    start_timeout : float
        ``slurm``/``pbs``/``address``: how long to wait for workers to connect [s]; on Dask
        backends a map also stops when no worker has been connected for this long.
    """

    _prefix = "cluster."

    kind: str = "local"
    n_workers: Optional[int] = quantity(None, "1", 1, None, doc="workers (local), jobs (slurm/pbs)")  # noqa: UP045
    threads_per_worker: int = quantity(1, "1", 1, None, doc="threads per worker process")
    address: Optional[str] = None  # noqa: UP045
    cores: int = quantity(1, "1", 1, None, doc="cores per job (slurm/pbs)")
    memory: str = "2GiB"
    walltime: str = "01:00:00"
    queue: Optional[str] = None  # noqa: UP045
    account: Optional[str] = None  # noqa: UP045
    job_extra_directives: list[str] = field(default_factory=list)
    python: Optional[str] = None  # noqa: UP045
    dashboard: bool = True
    profile: bool = False
    retries: int = quantity(2, "1", 0, None, doc="reruns of a failed payload")
    start_timeout: float = quantity(300.0, "s", 0.0, None, lo_open=True,
                                    doc="wait for workers to connect")

    def _check(self) -> None:
        super()._check()
        if self.kind not in KINDS:
            self.fail("kind", self.kind, f"unknown cluster kind; valid kinds are {', '.join(KINDS)}")
        for name in ("n_workers", "threads_per_worker", "cores", "retries"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or int(value) != value):
                self.fail(name, value, "must be a whole number")
        if self.kind == "address" and not self.address:
            self.fail("address", self.address,
                      "cluster.kind=address needs the scheduler address, e.g. "
                      "cluster.address=tcp://host:8786")
        if self.kind == "address" and "://" not in str(self.address):
            self.fail("address", self.address, "expected a Dask address like tcp://host:8786")
        if self.kind in ("slurm", "pbs"):
            from dask.utils import parse_bytes

            try:
                if parse_bytes(self.memory) <= 0:
                    raise ValueError
            except (ValueError, TypeError):
                self.fail("memory", self.memory, "expected a size like 2GiB or 4000MB")
            if not _WALLTIME.match(str(self.walltime)):
                self.fail("walltime", self.walltime, "expected [D-]HH:MM:SS, e.g. 01:00:00")
            if self.cores % self.threads_per_worker:
                self.fail("cores", self.cores,
                          f"must be a multiple of cluster.threads_per_worker={self.threads_per_worker}")


def default_workers() -> int:
    """Cores this process may use (affinity and cgroup quotas respected) [1]."""
    from dask.system import CPU_COUNT

    return max(1, int(CPU_COUNT))


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    first = text.splitlines()[0] if text else ""
    return f"{type(exc).__name__}: {first}" if first else type(exc).__name__


class Backend(abc.ABC):
    """Runs batches of cases on workers; use as a context manager (closes the cluster).

    Attributes
    ----------
    dashboard_link : str or None
        URL of the Dask/Ray dashboard, or None.
    n_workers : int
        Worker processes (Ray: task slots) available when the backend opened.
    retries : int
        Default reruns of a failed payload.
    kind : str
        The ``ClusterSpec.kind`` this backend implements.
    """

    kind: str = ""

    def __init__(self, n_workers: int, retries: int = 2, dashboard_link: str | None = None):
        self.n_workers = int(n_workers)
        self.retries = int(retries)
        self.dashboard_link = dashboard_link
        self._closed = False

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} kind={self.kind} n_workers={self.n_workers}>"

    def close(self) -> None:
        """Release the workers (idempotent)."""
        self._closed = True

    @abc.abstractmethod
    def warmup(self, func: Callable[[], Any]) -> None:
        """Run ``func()`` once in every worker process before the sweep (e.g. Numba compiles).

        Parameters
        ----------
        func : callable
            No-argument function; its return value is ignored.
        """

    @abc.abstractmethod
    def map_batches(
        self,
        func: Callable[[Any], Any],
        payloads: Sequence[Any],
        on_done: Callable[[int, Any], None],
        retries: int | None = None,
    ) -> None:
        """Run ``func(payload)`` for every payload on the workers.

        Parameters
        ----------
        func : callable
            Importable (or picklable) function of one payload (a batch of cases).
        payloads : sequence
            The batches; index ``i`` is reported back to ``on_done``.
        on_done : callable
            ``on_done(index, result)``, called in the driver as each result arrives (completion
            order), exactly once per index. An exception in it stops the map and propagates.
        retries : int, optional
            Reruns of a failed payload (exception or dead worker); default ``self.retries``.

        Raises
        ------
        BackendError
            One line naming the payload index, once a payload has failed ``retries + 1`` times.
        """

    def _fail(self, index: int, total: int, attempts: int, exc: BaseException) -> BackendError:
        return BackendError(
            f"payload {index} of {total} failed after {attempts} attempt(s) on the "
            f"{self.kind} backend: {_one_line(exc)}"
        )

    def _limit(self) -> int:
        # enough to hide the scheduler round trip (~2 ms), few enough not to flood it
        return max(16, 2 * self.n_workers)


class SyncBackend(Backend):
    """In-process loop: no workers, no pickling; for debugging and tiny runs."""

    kind = "sync"

    def __init__(self, retries: int = 2):
        super().__init__(n_workers=1, retries=retries)

    def warmup(self, func: Callable[[], Any]) -> None:  # noqa: D102
        func()

    def map_batches(self, func, payloads, on_done, retries=None) -> None:  # noqa: D102
        retries = self.retries if retries is None else int(retries)
        for i, payload in enumerate(payloads):
            for attempt in range(1, retries + 2):
                try:
                    result = func(payload)
                    break
                except Exception as exc:  # retried like on a cluster
                    if attempt > retries:
                        raise self._fail(i, len(payloads), attempt, exc) from exc
            on_done(i, result)


class _WarmupPlugin:
    """Dask worker plugin: run ``func`` in every worker process, including replacements.

    Runs in a thread so a long compile does not block the worker's heartbeats.
    """

    def __init__(self, func: Callable[[], Any]):
        self.func = func

    async def setup(self, worker: Any) -> None:
        await asyncio.get_running_loop().run_in_executor(None, self.func)


def _make_dask_warmup() -> type:
    from distributed.diagnostics.plugin import WorkerPlugin

    class _DaskWarmup(_WarmupPlugin, WorkerPlugin):
        """Worker plugin running the warmup function (see :class:`_WarmupPlugin`)."""

    _DaskWarmup.__module__, _DaskWarmup.__qualname__ = __name__, "_DaskWarmup"
    return _DaskWarmup


def _dask_warmup_class() -> type:
    if "_DaskWarmup" not in globals():
        globals()["_DaskWarmup"] = _make_dask_warmup()
    return globals()["_DaskWarmup"]


def __getattr__(name: str) -> Any:
    # the Dask plugin class is built on first use (importing distributed costs ~0.5 s, and
    # the config layer imports this module); workers unpickling it find it here too
    if name == "_DaskWarmup":
        return _dask_warmup_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class DaskBackend(Backend):
    """Batches as Dask futures on a ``distributed.Client`` (local, address, slurm, pbs).

    Parameters
    ----------
    client : distributed.Client
        Connected client.
    cluster : object, optional
        A cluster object closed with the backend (None for ``address``: the external
        scheduler and its workers are left running).
    kind : str
        The ClusterSpec kind, for messages.
    retries : int
        Default reruns of a failed payload.
    stall_timeout : float
        A map stops with :class:`BackendError` when no worker has been connected for this long
        [s] (all jobs ended, or the workers cannot unpickle the function).
    """

    def __init__(self, client: Any, cluster: Any = None, kind: str = "local", retries: int = 2,
                 stall_timeout: float = 300.0):
        self.client = client
        self.stall_timeout = float(stall_timeout)
        self.cluster = cluster
        self.kind = kind
        link = None
        with contextlib.suppress(Exception):
            import importlib.util

            if importlib.util.find_spec("bokeh") is not None:
                link = client.dashboard_link
        super().__init__(n_workers=len(client.nthreads()), retries=retries, dashboard_link=link)
        self._threads = sum(client.nthreads().values()) or 1
        self._plugins = 0

    def _limit(self) -> int:
        return max(16, 2 * self._threads)

    def close(self) -> None:  # noqa: D102
        if self._closed:
            return
        super().close()
        with contextlib.suppress(Exception):
            self.client.close()
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close()

    def warmup(self, func: Callable[[], Any]) -> None:
        """Register a worker plugin that runs ``func()`` in each worker process once.

        Workers that join later (a nanny restart after a crash, a new SLURM job) run it when
        they start. Existing workers run it now; this call waits for them.
        """
        self._plugins += 1
        name = f"railsweep-warmup-{self._plugins}-{getattr(func, '__name__', 'func')}"
        try:
            self.client.register_plugin(_dask_warmup_class()(func), name=name)
        except Exception as exc:
            raise BackendError(f"warmup {name} failed on a {self.kind} worker: {_one_line(exc)}") from exc

    def map_batches(self, func, payloads, on_done, retries=None) -> None:  # noqa: D102
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        retries = self.retries if retries is None else int(retries)
        total = len(payloads)
        if total == 0:
            return
        self._threads = sum(self.client.nthreads().values()) or self._threads
        limit, refreshed = self._limit(), time.monotonic()
        token = uuid.uuid4().hex[:10]
        name = getattr(func, "__name__", "batch")
        queue = collections.deque(range(total))
        submits = [0] * total  # driver-side submissions (KilledWorker resubmits)
        running: dict[str, tuple[int, Any]] = {}
        done = [False] * total
        stream = as_completed(with_results=True, raise_errors=False)

        def submit(i: int) -> None:
            submits[i] += 1
            fut = self.client.submit(
                func, payloads[i], key=f"{name}-{token}-{i}-{submits[i]}", retries=retries,
                pure=False,
            )
            running[fut.key] = (i, fut)
            stream.add(fut)

        def fill() -> None:
            nonlocal limit, refreshed
            if time.monotonic() - refreshed > 5.0:  # workers may join (jobqueue, address)
                self._threads = sum(self.client.nthreads().values()) or self._threads
                limit, refreshed = self._limit(), time.monotonic()
            while queue and len(running) < limit:
                submit(queue.popleft())

        watchdog = _Watchdog(self.client, self.stall_timeout, lambda: list(running.values()))
        try:
            fill()
            for fut, result in stream:
                if watchdog.message:
                    raise BackendError(
                        f"cluster.kind={self.kind}: {watchdog.message}; "
                        f"{total - sum(done)} of {total} payload(s) unfinished"
                    )
                i, _ = running.pop(fut.key)
                if fut.status == "finished":
                    fut.release()
                    if not done[i]:
                        done[i] = True
                        on_done(i, result)
                else:
                    exc = _future_error(fut)
                    fut.release()
                    if isinstance(exc, KilledWorker) and submits[i] <= retries:
                        queue.appendleft(i)
                    else:
                        attempts = submits[i] if isinstance(exc, KilledWorker) else retries + 1
                        raise self._fail(i, total, attempts, exc)
                fill()
        finally:
            watchdog.stop()
            if running:
                with contextlib.suppress(Exception):
                    self.client.cancel([f for _, f in running.values()], force=True)
            stream.clear()


class _Watchdog:
    """Cancel a map's futures when the cluster has had no workers for ``timeout`` seconds.

    Without it a map would wait forever once every SLURM/PBS job has ended (jobqueue does not
    resubmit them) or when workers die at start (e.g. they cannot import the function).
    """

    def __init__(self, client: Any, timeout: float, running: Callable[[], list]):
        import threading

        self.client, self.timeout, self.running = client, timeout, running
        self.message: str | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, name="railsweep-watchdog", daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        seen = time.monotonic()
        while not self._stop.wait(1.0):
            try:
                if self.client.nthreads():
                    seen = time.monotonic()
                    continue
            except Exception:  # scheduler unreachable counts as no workers
                pass
            if time.monotonic() - seen > self.timeout:
                self.message = (f"no workers connected for {self.timeout:g} s "
                                "(cluster.start_timeout); the jobs ended or the workers failed "
                                "at start: see their logs")
                for _ in range(3):
                    try:
                        self.client.cancel([f for _, f in self.running()], force=True)
                        break
                    except RuntimeError:  # the map mutated its dict meanwhile
                        continue
                    except Exception:
                        break
                return

    def stop(self) -> None:
        self._stop.set()


def _future_error(fut: Any) -> BaseException:
    """The exception of a failed (erred, cancelled, lost) Dask future."""
    try:
        exc = fut.exception(timeout=10)
    except BaseException as err:  # cancelled futures raise instead of returning
        return err
    return exc if isinstance(exc, BaseException) else RuntimeError(f"future {fut.status}")


_WARMED: set[str] = set()


def _ensure_warm(warmups: Sequence[tuple[str, Callable[[], Any]]]) -> None:
    """Run each warmup function not yet run in this process (Ray worker side)."""
    for token, func in warmups:
        if token not in _WARMED:
            func()
            _WARMED.add(token)


def _with_warmup(func: Callable[[Any], Any], warmups: tuple) -> Callable[[Any], Any]:
    def run_batch(payload: Any) -> Any:
        _ensure_warm(warmups)
        return func(payload)

    run_batch.__name__ = getattr(func, "__name__", "run_batch")
    return run_batch


def _warm_task(warmups: tuple) -> int:
    _ensure_warm(warmups)
    return os.getpid()


class RayBackend(Backend):
    """Batches as Ray tasks (``ray.remote`` with ``max_retries`` and ``retry_exceptions``).

    Warmup: Ray reuses a pool of worker processes that is not addressable one by one, so every
    task first runs the registered warmup functions not yet run in its process (a per-process
    flag); :meth:`warmup` also launches one task per CPU so compilation normally happens before
    the sweep starts.

    Parameters
    ----------
    spec : ClusterSpec
        ``address`` (None = start a local Ray with ``n_workers`` CPUs), ``threads_per_worker``
        (CPUs per task), ``dashboard``, ``retries``.
    """

    kind = "ray"

    def __init__(self, spec: ClusterSpec):
        try:
            import ray
        except ModuleNotFoundError as exc:
            raise BackendError(
                "cluster.kind=ray needs Ray: pip install 'ray[default]' (or railsweep[ray])"
            ) from exc
        self._ray = ray
        self._owns = not ray.is_initialized()
        link = None
        if self._owns:
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            kwargs: dict[str, Any] = {"include_dashboard": bool(spec.dashboard),
                                      "log_to_driver": True, "logging_level": "WARNING"}
            if spec.address:
                kwargs["address"] = spec.address
            else:
                kwargs["num_cpus"] = int(spec.n_workers or default_workers())
            try:
                ctx = ray.init(**kwargs)
            except Exception as exc:
                raise BackendError(f"cluster.kind=ray: Ray did not start: {_one_line(exc)}") from exc
            url = getattr(ctx, "dashboard_url", None)
            if spec.dashboard and url:
                link = url if "://" in url else f"http://{url}"
        self._cpus_per_task = int(spec.threads_per_worker)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        super().__init__(n_workers=max(1, cpus // self._cpus_per_task), retries=spec.retries,
                         dashboard_link=link)
        self._warmups: tuple = ()

    def close(self) -> None:  # noqa: D102
        if self._closed:
            return
        super().close()
        if self._owns:
            with contextlib.suppress(Exception):
                self._ray.shutdown()

    def warmup(self, func: Callable[[], Any]) -> None:  # noqa: D102
        self._warmups = (*self._warmups, (uuid.uuid4().hex, func))
        task = self._ray.remote(num_cpus=self._cpus_per_task, max_retries=1)(_warm_task)
        try:
            self._ray.get([task.remote(self._warmups) for _ in range(self.n_workers)])
        except Exception as exc:
            raise BackendError(f"warmup failed on a ray worker: {_one_line(_ray_cause(exc))}") from exc

    def map_batches(self, func, payloads, on_done, retries=None) -> None:  # noqa: D102
        ray = self._ray
        retries = self.retries if retries is None else int(retries)
        total = len(payloads)
        if total == 0:
            return
        task = ray.remote(num_cpus=self._cpus_per_task, max_retries=retries,
                          retry_exceptions=True)(_with_warmup(func, self._warmups))
        queue = collections.deque(range(total))
        running: dict[Any, int] = {}
        limit = self._limit()
        try:
            while queue or running:
                while queue and len(running) < limit:
                    i = queue.popleft()
                    running[task.remote(payloads[i])] = i
                refs = list(running)
                ready, rest = ray.wait(refs, num_returns=1)
                if rest:  # collect whatever else is already done in the same round trip
                    more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
                    ready += more
                for ref in ready:
                    i = running.pop(ref)
                    try:
                        result = ray.get(ref)
                    except Exception as exc:
                        raise self._fail(i, total, retries + 1, _ray_cause(exc)) from exc
                    on_done(i, result)
        finally:
            for ref in running:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)


def _ray_cause(exc: BaseException) -> BaseException:
    """The user's exception inside a ``RayTaskError`` (else ``exc``)."""
    cause = getattr(exc, "cause", None)
    return cause if isinstance(cause, BaseException) else exc


def jobqueue_cluster(spec: ClusterSpec) -> Any:
    """The dask-jobqueue ``SLURMCluster``/``PBSCluster`` for ``spec``, not yet scaled.

    Every job runs ``cores // threads_per_worker`` worker processes of ``threads_per_worker``
    threads. Options left None fall back to dask-jobqueue's config
    (``~/.config/dask/jobqueue.yaml``); ``cluster.job_script()`` shows the script.
    """
    try:
        import dask_jobqueue
    except ModuleNotFoundError as exc:
        raise BackendError(
            f"cluster.kind={spec.kind} needs dask-jobqueue: pip install dask-jobqueue"
        ) from exc
    cls = dask_jobqueue.SLURMCluster if spec.kind == "slurm" else dask_jobqueue.PBSCluster
    kwargs: dict[str, Any] = {
        "cores": int(spec.cores),
        "processes": max(1, int(spec.cores) // int(spec.threads_per_worker)),
        "memory": spec.memory,
        "walltime": spec.walltime,
        "scheduler_options": {"dashboard": bool(spec.dashboard),
                              "dashboard_address": ":8787" if spec.dashboard else ":0"},
    }
    for name in ("queue", "account", "python"):
        if getattr(spec, name):
            kwargs[name] = getattr(spec, name)
    if spec.job_extra_directives:
        kwargs["job_extra_directives"] = list(spec.job_extra_directives)
    try:
        return cls(**kwargs)
    except Exception as exc:
        raise BackendError(f"cluster.kind={spec.kind}: {_one_line(exc)}") from exc


def _sbatch_refusal(cluster: Any) -> str | None:
    """sbatch's own error for this cluster's job script (``sbatch --test-only``), or None.

    Nothing is submitted. A script SLURM would refuse (an unknown partition or account, a
    walltime over the partition's limit) then fails in a second with SLURM's words, instead of
    as workers that never connect. None also when sbatch is missing or does not answer.
    """
    import subprocess
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".sh", delete=False) as fh:
        fh.write(cluster.job_script())
    try:
        done = subprocess.run(["sbatch", "--test-only", fh.name], capture_output=True,
                              text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    finally:
        os.unlink(fh.name)
    if done.returncode == 0:
        return None
    lines = [ln.strip() for ln in (done.stderr + done.stdout).splitlines() if ln.strip()]
    errors = [ln for ln in lines if "error" in ln.lower()]
    return (errors or lines or [f"exit code {done.returncode}"])[-1]


def _wait_for_workers(client: Any, n: int, spec: ClusterSpec, hint: str) -> None:
    try:
        client.wait_for_workers(n, timeout=spec.start_timeout)
    except (TimeoutError, OSError) as exc:
        have = len(client.nthreads())
        raise BackendError(
            f"cluster.kind={spec.kind}: {have} of {n} worker(s) connected within "
            f"cluster.start_timeout={spec.start_timeout:g} s; {hint} ({_one_line(exc)})"
        ) from exc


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

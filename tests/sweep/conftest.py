"""Fixtures of the sweep tests (markers and the shared fixtures: tests/conftest.py).

``surrogate``
    The small vibration grid on the surrogate model (tests/sweep/surrogate_model.py, loaded by
    the engine as ``"surrogate_model:simulate"``) and helpers on its store.
``worker_funcs``
    Functions shipped to the workers of the execution backends (Dask, Ray, SLURM jobs).
``workflow``
    ``workflow(name)`` imports ``workflows/<name>.py`` (a script, not a package) as a module.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest
import zarr

from sweep.engine.run import build
from sweep.engine.run import run as run_sweep
from sweep.engine.store import StudyStore, open_store
from sweep.engine.worker import make_payloads
from sweep.plan import BatchPayload

# -- the surrogate vibration grid ---------------------------------------------------------------


class SurrogateVibration:
    """The vibration grid of the store tests on the surrogate model, and its store.

    3 blocks (one per khy) x 3 feq x 5 steps; feq 1.7 fails and 2.3 is unstable in the surrogate.
    Used by test_store_integrity.py and test_compile_target.py.
    """

    model = "surrogate_model:simulate"
    grid = ["preset=smoke", "study=vibration", "cluster=sync", "study.vibration.khy=[linear,0.3,0.7]",
            "study.vibration.feq=[1.0,1.7,2.3]", "study.vibration.max_duration=4"]
    store = "vibration.zarr"  # the store's name inside out=

    def run(self, out: Path, *extra: str) -> int:
        """``railsweep run`` of the grid into ``out`` (quiet, the surrogate model): exit code."""
        return run_sweep([*self.grid, f"out={out}", *extra], quiet=True, model=self.model)

    def one_batch(self, out: Path) -> tuple[StudyStore, list[BatchPayload]]:
        """Open a fresh store of the grid and its payloads, no batch written (a run killed
        before its first write: write ``payloads[0]`` for a run killed after one batch)."""
        cfg, p, ctx = build([*self.grid, f"out={out}"])
        sp = p.studies["vibration"]
        store = open_store(out / self.store, sp, cfg)
        payloads = make_payloads(sp, dataclasses.replace(ctx["vibration"], model=self.model))
        return store, payloads

    @staticmethod
    def copy(src: Path, dest: Path) -> Path:
        """Copy the run folder ``src`` (e.g. a clean finished run) to ``dest``; returns ``dest``."""
        shutil.copytree(src, dest)
        return dest

    def set(self, out: Path, var: str, value, where) -> None:
        """Overwrite ``var[where]`` of the store in ``out`` with ``value`` (damage it)."""
        arr = zarr.open_array(str(out / self.store / var), mode="r+")
        arr[where] = value


@pytest.fixture(scope="session")
def surrogate() -> SurrogateVibration:
    """The small vibration grid on the surrogate model and helpers on its store."""
    return SurrogateVibration()


# -- functions run on the backends' workers -----------------------------------------------------


def _make_worker_funcs() -> SimpleNamespace:
    """Build the worker-side test functions.

    They are defined inside this function on purpose: ``pickle`` cannot find a local object by
    name, so Dask falls back to cloudpickle and Ray uses it anyway, and both ship the functions
    *by value*. Workers (Ray workers, SLURM jobs) do not have the test folders on ``sys.path``,
    and by reference a module named ``conftest`` would be ambiguous there.
    """
    import os
    import time

    import numpy as np

    def record(n: int = 1500, dt: float = 0.01) -> np.ndarray:
        """A 1 Hz, 3 m/s^2 sine base acceleration [m/s^2] (nonlinear response for khy=0.3)."""
        t = np.arange(n) * dt
        return 3.0 * np.sin(2.0 * np.pi * t)

    def peak_drifts(feqs: list[float]) -> np.ndarray:
        """Peak |displacement| [m] of a Takeda structure per yield frequency (a real kernel)."""
        from models.structure import StructureParams, respond

        ag = record()
        return np.array([np.abs(respond(StructureParams(feq=f, khy=0.3), ag, 0.01).disp).max()
                         for f in feqs])

    def compile_structure() -> None:
        """Warmup: compile (or load from cache) the structure kernel."""
        peak_drifts([1.0])

    def sleepy(payload: tuple[int, float]) -> tuple[int, int]:
        """Sleep ``payload[1]`` s and return ``(payload[0] ** 2, pid)``."""
        i, seconds = payload
        time.sleep(seconds)
        return i * i, os.getpid()

    def flaky(payload: tuple[int, str, int]) -> int:
        """Fail the first ``payload[2]`` calls for index ``payload[0]``, counting calls in a file."""
        i, folder, fail_times = payload
        counter = Path(folder) / f"calls-{i}"
        with counter.open("a") as fh:
            fh.write("x")
        calls = len(counter.read_text())
        if calls <= fail_times:
            raise ValueError(f"boom {i} (call {calls})\nsecond line of the message")
        return i

    def calls(folder: str, i: int) -> int:
        """How many times :func:`flaky` (or :func:`suicidal`) ran for index ``i``."""
        path = Path(folder) / f"calls-{i}"
        return len(path.read_text()) if path.exists() else 0

    def mark_pid(folder: str) -> None:
        """Warmup: append this process id to ``folder/warm-<pid>``."""
        with (Path(folder) / f"warm-{os.getpid()}").open("a") as fh:
            fh.write("x")

    def warm_pids(folder: str) -> dict[int, int]:
        """Process id -> number of warmup runs recorded by :func:`mark_pid`."""
        return {int(p.name.split("-")[1]): len(p.read_text())
                for p in Path(folder).glob("warm-*")}

    def square_with_env(x: int) -> tuple[int, str | None, int]:
        """``(x ** 2, SLURM_JOB_ID or None, pid)``."""
        return x * x, os.environ.get("SLURM_JOB_ID"), os.getpid()

    class MarkPid:
        """Picklable warmup callable bound to a folder."""

        def __init__(self, folder: str):
            self.folder = folder

        def __call__(self) -> None:
            mark_pid(self.folder)

    def suicidal(payload: tuple[int, str, int]) -> int:
        """SIGKILL its own worker process on the first ``payload[2]`` calls for ``payload[0]``."""
        import signal

        i, folder, kill_times = payload
        counter = Path(folder) / f"calls-{i}"
        with counter.open("a") as fh:
            fh.write("x")
        if len(counter.read_text()) <= kill_times:
            os.kill(os.getpid(), signal.SIGKILL)
        return i

    return SimpleNamespace(
        record=record, peak_drifts=peak_drifts, compile_structure=compile_structure,
        sleepy=sleepy, flaky=flaky, calls=calls, mark_pid=mark_pid, warm_pids=warm_pids,
        square_with_env=square_with_env, MarkPid=MarkPid, suicidal=suicidal)


@pytest.fixture(scope="session")
def worker_funcs() -> SimpleNamespace:
    """Worker-side test functions, shipped by value to Dask, Ray and SLURM workers.

    ``peak_drifts(feqs)`` (a real structure kernel) and its warmup ``compile_structure()``;
    ``sleepy((i, seconds))``; ``flaky((i, folder, fail_times))`` and ``calls(folder, i)``;
    ``suicidal((i, folder, kill_times))`` (SIGKILLs its worker); the warmup ``MarkPid(folder)``
    and ``warm_pids(folder)``; ``square_with_env(x)`` (SLURM_JOB_ID of the job).
    """
    return _make_worker_funcs()


@pytest.fixture(scope="session")
def workflow():
    """``workflow(name)``: the module of ``workflows/<name>.py`` (loaded once per name)."""
    root = Path(__file__).resolve().parents[2] / "workflows"
    cache: dict[str, object] = {}

    def load(name: str):
        if name not in cache:
            spec = importlib.util.spec_from_file_location(name, root / f"{name}.py")
            mod = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(mod)
            cache[name] = mod
        return cache[name]

    return load

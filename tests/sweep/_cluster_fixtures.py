"""Shared helpers for the backend tests (not a conftest: it must not collide with others).

Worker-side functions live here and are pickled by value, because Ray workers and SLURM jobs do
not have the test folders on ``sys.path``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np


def pickle_by_value(module_name: str) -> None:
    """Ship ``module_name``'s functions by value to Dask and Ray workers."""
    import cloudpickle

    module = sys.modules[module_name]
    cloudpickle.register_pickle_by_value(module)
    try:
        import ray.cloudpickle

        ray.cloudpickle.register_pickle_by_value(module)
    except ModuleNotFoundError:
        pass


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
    """How many times :func:`flaky` ran for index ``i``."""
    path = Path(folder) / f"calls-{i}"
    return len(path.read_text()) if path.exists() else 0


def mark_pid(folder: str) -> None:
    """Warmup: append this process id to ``folder/warm-<pid>``."""
    with (Path(folder) / f"warm-{os.getpid()}").open("a") as fh:
        fh.write("x")


def warm_pids(folder: str) -> dict[int, int]:
    """Process id -> number of warmup runs recorded by :func:`mark_pid`."""
    return {int(p.name.split("-")[1]): len(p.read_text()) for p in Path(folder).glob("warm-*")}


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

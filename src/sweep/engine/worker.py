"""Run one batch of cases in a worker: :func:`run_batch` (a top-level, picklable function).

A batch is one store chunk: a few whole limit lines (see :mod:`sweep.studies.grid`). The worker builds
each case's inputs from the small, picklable :class:`StudyContext` (frozen parameter objects and
the grid spec) and the block's coordinates, calls :func:`models.simulate.simulate`, and returns
the per-case scalars as chunk-shaped arrays in a :class:`BatchResult`. Workers never write to the
store; the driver does, as results arrive.

Each case is timed (``wall_time``, includes building its input). An exception in one case does
not stop the batch: the case gets status ``failed`` and the exception text as its reason; a
simulation that reports ``status='unstable'`` gets status ``unstable``. Along each line the
search (:mod:`sweep.engine.search`) decides which cases run; the others are marked ``skipped``.
"""

from __future__ import annotations

import importlib
import math
import os
import socket
import time
from typing import Any

import numpy as np

from sweep import studies
from sweep.plan import DEFAULT_MODEL, BatchPayload, BatchResult, StudyContext, StudyPlan
from sweep.schema import (
    ABSENT,
    FAILED,
    FLOAT_VARS,
    OK,
    SKIPPED,
    UNSTABLE,
)

_WARM = False


def load_model(path: str):
    """Import ``"module:function"``."""
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


def warmup(model: str = DEFAULT_MODEL) -> None:
    """Compile the model's kernels once in this process (no-op after the first call)."""
    global _WARM
    if _WARM:
        return
    module = importlib.import_module(model.split(":")[0])
    warm = getattr(module, "warmup", None)
    if warm is not None:
        warm()
    _WARM = True


def lead_axle_position(vehicle: Any, contact: Any) -> float:
    """Position of the leading wheelset at t = 0 along the track [m] (the car runs in +x)."""
    from models.vehicle import vehicle_model

    return float(np.max(vehicle_model(vehicle, contact).x_wheelset))


def case_inputs(p: BatchPayload, idx: tuple[int, ...]) -> dict:
    """Arguments of :func:`models.simulate.simulate` for the cell ``idx`` of the block.

    Delegates to the study's own module (:mod:`sweep.studies`).
    """
    return studies.get(p.context.study).case_inputs(p, idx)


def run_case(p: BatchPayload, idx: tuple[int, ...], model) -> tuple[dict, int, str]:
    """Simulate one cell; returns (outputs, status code, reason). Never raises."""
    t0 = time.perf_counter()
    out: dict[str, Any] = {"derailed": False, **{k: math.nan for k in FLOAT_VARS}}
    try:
        args = case_inputs(p, idx)
        dt = p.context.solver.dt
        r = model(args.pop("vehicle"), args.pop("wheel_rail"), args.pop("structure"),
                  args.pop("ground_acc"), args.pop("dt_input"), args.pop("speed_m_s"),
                  args.pop("track"), dt=dt, t_end=args.pop("t_end"), histories=False,
                  **args)  # optional keywords of a study (e.g. initial_lateral_offset)
        out["derailed"] = bool(r.derailed)
        for k in FLOAT_VARS:
            if k != "wall_time":
                v = getattr(r, k, math.nan)
                out[k] = math.nan if v is None else float(v)
        status = OK if getattr(r, "status", "ok") == "ok" else UNSTABLE
        reason = "" if status == OK else (str(getattr(r, "reason", "")) or "unstable")
    except Exception as exc:  # noqa: BLE001 - one failing case must not stop the batch
        status, reason = FAILED, f"{type(exc).__name__}: {exc}".strip().splitlines()[0]
    out["wall_time"] = time.perf_counter() - t0
    return out, status, reason


def run_batch(payload: BatchPayload) -> BatchResult:
    """Run the cases of one block (one store chunk of whole limit lines).

    Parameters
    ----------
    payload : BatchPayload
        The block and its context.

    Returns
    -------
    BatchResult
        Chunk-shaped outputs; skipped and padding cells hold NaN / False.
    """
    from sweep.engine.search import walk_line

    ctx = payload.context
    warmup(ctx.model)
    model = load_model(ctx.model)
    shape = payload.valid.shape
    la = payload.dims.index(payload.line_dim)
    derailed = np.zeros(shape, bool)
    values = {k: np.full(shape, np.nan) for k in FLOAT_VARS}
    status = np.where(payload.valid, SKIPPED, ABSENT).astype(np.uint8)
    line_shape = shape[:la] + shape[la + 1:]
    limit = np.full(line_shape, -1, np.int32)
    monotone = np.ones(line_shape, bool)
    reasons: list = []
    n_run = 0
    guess = None
    for line in np.ndindex(*line_shape):
        def cell(i: int, line=line) -> tuple[int, ...]:
            return line[:la] + (i,) + line[la:]

        steps = [i for i in range(shape[la]) if payload.valid[cell(i)]]

        def evaluate(k: int, steps=steps, cell=cell) -> bool:
            nonlocal n_run
            idx = cell(steps[k])
            out, code, reason = run_case(payload, idx, model)
            n_run += 1
            derailed[idx] = out["derailed"]
            for name in FLOAT_VARS:
                values[name][idx] = out[name]
            status[idx] = code
            if code != OK:
                reasons.append((idx, code, reason))
            return bool(out["derailed"]) and code == OK

        if not steps:
            continue
        lim, mono = walk_line(len(steps), evaluate, ctx.search, guess=guess)
        limit[line] = steps[lim] if lim >= 0 else -1
        monotone[line] = mono
        guess = lim if lim >= 0 else len(steps) - 1
    from models._jit import SOURCE_HASH

    return BatchResult(ctx.study, payload.block, payload.slices, derailed, values, status, limit,
                       monotone, reasons, n_run, f"{socket.gethostname()}:{os.getpid()}",
                       str(SOURCE_HASH), compile_target_json())


def compile_target_json() -> str:
    """This process's Numba CPU target (:func:`models._jit.compile_target`) as sorted JSON."""
    import json

    from models._jit import compile_target

    return json.dumps(compile_target(), sort_keys=True)


def make_payloads(plan: StudyPlan, context: StudyContext,
                  blocks: list[tuple[int, ...]] | None = None) -> list[BatchPayload]:
    """One payload per block (default: every block of the plan)."""
    out = []
    amp = plan.aux_coords.get("amplitude")
    for b in plan.blocks() if blocks is None else blocks:
        sl = plan.block_slices(b)
        coords = {d: plan.coords[d][s] for d, s in zip(plan.dims, sl, strict=True)}
        a = None
        if amp is not None:
            adims, avals, _ = amp
            a = avals[tuple(sl[plan.dims.index(d)] for d in adims)]
        out.append(BatchPayload(context, b, sl, plan.dims, plan.line_dim, coords, a,
                                plan.valid[sl]))
    return out

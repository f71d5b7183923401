"""The objects that pass between the stages of a sweep (a leaf: it imports no other stage).

config -> :class:`Plan` (one :class:`StudyPlan` per study, from :func:`sweep.studies.grid.plan`)
-> :class:`BatchPayload` (one block of a study, with its :class:`StudyContext`) -> the worker
(:func:`sweep.engine.worker.run_batch`) -> :class:`BatchResult` -> the store
(:mod:`sweep.engine.store`). The studies (:mod:`sweep.studies`), the engine and the analysis
all import these from here, so none of them has to import another to name them.

The nominal costs that size the batches (store chunks) live here too
(:data:`COST_PER_SIM_SECOND`, :data:`BATCH_TARGET_S`); the measured time estimate of
``railsweep plan`` is :mod:`sweep.cost`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

DEFAULT_MODEL = "models.simulate:simulate"

# Nominal cost of one case [s per simulated second]: it fixes the chunk layout of a store
# (lines_per_chunk), so it must not depend on the machine or the physics of the day (a store
# resumes anywhere with the same chunks). It is NOT a time estimate: the kernel of issue 16 runs
# 4-11x slower than these figures from before it. railsweep plan predicts time by sweep.cost,
# which scales these by measured factors.
COST_PER_SIM_SECOND: dict[str, float] = {"vibration": 0.0019, "differential": 0.0026,
                                         "coupled": 0.0012}
BATCH_TARGET_S = 20.0  # aim for batches of ~5-60 s of work

@dataclass(frozen=True)
class PlanSettings:
    """What a plan needs from outside its own grid.

    Attributes
    ----------
    known_vehicles : list of str or None
        Valid vehicle options; None = do not check.
    default_span : float
        Span of a shape label without one [m] (``track.span``).
    boundary : float
        Position of the first kink along the track [m] (``track.boundary_position``).
    """

    known_vehicles: list[str] | None = None
    default_span: float = 10.0
    boundary: float = 100.0


@dataclass(frozen=True)
class StudyPlan:
    """The cube of one study: dims, coordinates, validity, chunks and batches.

    Attributes
    ----------
    name : str
        Study name.
    dims : tuple of str
        Dimension names, in store order.
    coords : dict
        Dimension coordinates (SI units; labels as str).
    aux_coords : dict
        Non-dimension coordinates: name -> (dims, values, attrs).
    valid : ndarray of bool
        Cells that are cases (False = padding, e.g. steps beyond a sine ladder).
    line_dim : str
        Dimension of the limit lines.
    batch_dim : str
        Dimension along which a chunk holds several lines.
    chunks : tuple of int
        Chunk shape (whole lines; ``lines_per_chunk`` along ``batch_dim``, 1 elsewhere).
    case_seconds : float
        Estimated cost of one case [s].
    """

    name: str
    dims: tuple[str, ...]
    coords: dict[str, np.ndarray]
    aux_coords: dict[str, tuple[tuple[str, ...], np.ndarray, dict]]
    valid: np.ndarray
    line_dim: str
    batch_dim: str
    chunks: tuple[int, ...]
    case_seconds: float

    @property
    def shape(self) -> tuple[int, ...]:
        """Cube shape."""
        return tuple(len(self.coords[d]) for d in self.dims)

    @property
    def n_cases(self) -> int:
        """Number of cases (valid cells)."""
        return int(self.valid.sum())

    @property
    def line_axis(self) -> int:
        """Axis number of :attr:`line_dim`."""
        return self.dims.index(self.line_dim)

    @property
    def n_lines(self) -> int:
        """Number of limit lines."""
        return int(np.prod(self.shape)) // self.shape[self.line_axis]

    def blocks(self) -> list[tuple[int, ...]]:
        """Chunk-grid indices of every block, in C order (one batch per block)."""
        grid = [range(math.ceil(n / c)) for n, c in zip(self.shape, self.chunks, strict=True)]
        return list(itertools.product(*grid))

    def block_slices(self, block: tuple[int, ...]) -> tuple[slice, ...]:
        """Index slices of one block (the last block along a dim may be short)."""
        return tuple(slice(b * c, min((b + 1) * c, n))
                     for b, c, n in zip(block, self.chunks, self.shape, strict=True))

    def block_cases(self, block: tuple[int, ...]) -> int:
        """Number of valid cases in a block."""
        return int(self.valid[self.block_slices(block)].sum())

    def coord(self, dim: str, i: int) -> Any:
        """Coordinate value of index ``i`` along ``dim``."""
        return self.coords[dim][i].item()

    @property
    def core_seconds(self) -> float:
        """Estimated cost of the full grid [core-s]."""
        return self.n_cases * self.case_seconds


@dataclass(frozen=True)
class StudyContext:
    """What a worker needs besides the block coordinates (small and picklable).

    Attributes
    ----------
    study : str
        Study name.
    grid : Any
        The study's grid spec (:mod:`sweep.studies.grid`).
    vehicles : dict
        Vehicle option name -> frozen ``VehicleParams``.
    contact, structure, track, wave, solver : Any
        Frozen base parameter objects of the config (``WheelRailParams``, ``StructureParams``,
        ``TrackParams``, ``WaveSpec``, ``SolverSpec``).
    search : str
        ``'grid'`` or ``'adaptive'``.
    model : str
        ``"module:function"`` with the signature of :func:`models.simulate.simulate`.
    lead_axle : dict
        Vehicle name -> position of its leading wheelset at t = 0 along the track [m].
    """

    study: str
    grid: Any
    vehicles: dict
    contact: Any
    structure: Any
    track: Any
    wave: Any
    solver: Any
    search: str = "grid"
    model: str = DEFAULT_MODEL
    lead_axle: dict = field(default_factory=dict)


@dataclass(frozen=True)
class BatchPayload:
    """One batch: the context, the block index and the block's coordinates.

    Attributes
    ----------
    context : StudyContext
        Shared parameters.
    block : tuple of int
        Chunk-grid index of the block.
    slices : tuple of slice
        Index ranges of the block in the cube.
    dims : tuple of str
        Cube dims.
    line_dim : str
        Dimension of the limit lines.
    coords : dict
        Coordinates of the block (dim -> 1-D array).
    amplitude : ndarray or None
        Vibration: amplitude(wave, step) of the block [m/s^2]; coupled: amplitude(step).
    valid : ndarray of bool
        Which cells of the block are cases.
    """

    context: StudyContext
    block: tuple[int, ...]
    slices: tuple[slice, ...]
    dims: tuple[str, ...]
    line_dim: str
    coords: dict
    amplitude: np.ndarray | None
    valid: np.ndarray


@dataclass
class BatchResult:
    """Outputs of one batch, chunk-shaped.

    Attributes
    ----------
    study : str
        Study name.
    block : tuple of int
        Chunk-grid index.
    slices : tuple of slice
        Index ranges in the cube.
    derailed : ndarray of bool
        Derailment flags.
    values : dict
        Float outputs (:data:`FLOAT_VARS`) [SI units], NaN where not run.
    status : ndarray of uint8
        Status codes (:data:`STATUS_NAMES`).
    limit_index : ndarray of int32
        Per line: smallest derailing step index, -1 if none.
    monotone : ndarray of bool
        Per line: the evaluated cases are consistent with a monotone line.
    reasons : list
        ``(index tuple within the block, status code, reason)`` of every unstable/failed case.
    n_run : int
        Cases simulated.
    host : str
        Worker host and pid.
    model_version : str
        The worker's models source hash (``models._jit.SOURCE_HASH``): the code that ran it.
    compile_target : str
        The worker's Numba CPU target (:func:`models._jit.compile_target`, as sorted JSON).
    """

    study: str
    block: tuple[int, ...]
    slices: tuple[slice, ...]
    derailed: np.ndarray
    values: dict
    status: np.ndarray
    limit_index: np.ndarray
    monotone: np.ndarray
    reasons: list = field(default_factory=list)
    n_run: int = 0
    host: str = ""
    model_version: str = ""
    compile_target: str = ""


@dataclass(frozen=True)
class Plan:
    """Everything ``railsweep run`` will do: one :class:`StudyPlan` per study."""

    studies: dict[str, StudyPlan]
    search: str
    preset: str

    @property
    def n_cases(self) -> int:
        """Total number of cases."""
        return sum(s.n_cases for s in self.studies.values())

    @property
    def core_hours(self) -> float:
        """Estimated cost of all grids [core-h] (adaptive search needs fewer cases)."""
        return sum(s.core_seconds for s in self.studies.values()) / 3600.0

    def describe(self) -> str:
        """Human summary: per-study dims, counts, chunks and the cost estimate."""
        lines = [f"preset={self.preset} search={self.search}"]
        for s in self.studies.values():
            dims = " x ".join(f"{d}({n})" for d, n in zip(s.dims, s.shape, strict=True))
            lines.append(f"{s.name:<13}{s.n_cases:>9,} cases = {dims}")
            lines.append(f"{'':13}line={s.line_dim}  chunk={s.chunks}  batches={len(s.blocks())}"
                         f"  ~{s.case_seconds:.2g} s/case  ~{s.core_seconds / 3600:.3g} core-h")
        lines.append(f"{'total':<13}{self.n_cases:>9,} cases  ~{self.core_hours:.3g} core-h "
                     "(nominal: all cases, pre-issue-16 kernel; the time estimate follows)")
        return "\n".join(lines)

"""What every study provides (:class:`Study`) and the helpers studies share.

The cube layout a study plans (:class:`sweep.plan.StudyPlan`) lives in :mod:`sweep.plan`.

A study is one module of :mod:`sweep.studies` that defines ``STUDY``, an instance of a
:class:`Study` subclass. The study owns, in one place:

* its grid schema (``grid_schema``: a frozen, validated dataclass; the Hydra schema of
  ``study.<name>``, options in ``conf/study/<name>.yaml``);
* its plan (:meth:`Study.plan`: dims, coordinates, validity, chunks, aux coordinates);
* the vehicles and cross-group checks it needs (:meth:`Study.vehicles`, :meth:`Study.check`);
* the inputs of one case (:meth:`Study.case_inputs`: the arguments of
  :func:`models.simulate.simulate`).

The stores, the dispatch and the search are generic: they see only the plan and the case
inputs. Adding a study means one new module here and one config file in ``conf/study``.
"""

from __future__ import annotations

import abc
import dataclasses
import math
import zlib
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from models.params import ParameterError
from models.units import MRAD_TO_RAD
from sweep.plan import BATCH_TARGET_S, BatchPayload, PlanSettings, StudyContext, StudyPlan

if TYPE_CHECKING:  # pragma: no cover
    from sweep.plan import BatchPayload, StudyContext

# Ensemble members (grid key ``members``; docs/sweep.md "Ensemble members"): member 0 is the
# unperturbed case, member k > 0 draws its perturbation from a Generator seeded by
# (MEMBER_SEED, crc32(study), k), the same draw for every line of the study.
MEMBER_SEED = 20211
MEMBER_LATERAL_OFFSET = 0.5e-3  # half-width of the initial lateral offset draw [m]
MEMBERS_MAX = 1000


class Study(abc.ABC):
    """One study of the sweep engine (subclass it in a module of :mod:`sweep.studies`)."""

    #: study name (the config key ``study.<name>`` and the store ``<name>.zarr``)
    name: ClassVar[str]
    #: frozen, validated grid dataclass: the Hydra schema of ``study.<name>``
    grid_schema: ClassVar[type]
    #: one line for docs and ``railsweep plan``
    title: ClassVar[str] = ""

    @abc.abstractmethod
    def plan(self, grid: Any, settings: PlanSettings) -> StudyPlan:
        """The cube of this study for ``grid`` (pure; raise ParameterError on a bad grid)."""

    @abc.abstractmethod
    def vehicles(self, grid: Any) -> set[str]:
        """Vehicle options the grid uses."""

    def check(self, grid: Any, cfg: Any) -> None:  # noqa: B027 - optional hook
        """Cross-group validation against the composed config (e.g. structures); default none."""

    @abc.abstractmethod
    def case_inputs(self, payload: BatchPayload, idx: tuple[int, ...]) -> dict:
        """Keyword arguments of :func:`models.simulate.simulate` for cell ``idx`` of a block."""


@dataclass(frozen=True)
class Perturbation:
    """What one ensemble member changes in every case of a study.

    Attributes
    ----------
    phase : float
        Start phase of a sine input's carrier [rad], in [0, 2π) (envelope unchanged).
    kink_fraction : float
        Shift of the first kink along the track in units of half an axle spacing
        (``VehicleParams.axle_half_distance``) [1], in [-1, 1).
    lateral_offset : float
        Initial rigid lateral offset of the car relative to the track [m], in
        ±:data:`MEMBER_LATERAL_OFFSET`.
    """

    phase: float = 0.0
    kink_fraction: float = 0.0
    lateral_offset: float = 0.0


def member_perturbation(study: str, member: int) -> Perturbation:
    """The perturbation of ensemble member ``member`` of study ``study`` (0: none).

    Member k > 0 draws three uniforms from ``numpy.random.default_rng((MEMBER_SEED,
    crc32(study), k))`` in a fixed order (phase, kink, offset), whatever the study uses, so a
    member's draw never depends on the solver, the grid or the other members.
    """
    if member == 0:
        return Perturbation()
    rng = np.random.default_rng([MEMBER_SEED, zlib.crc32(study.encode()), int(member)])
    u = rng.random(3)
    return Perturbation(phase=2.0 * math.pi * float(u[0]), kink_fraction=2.0 * float(u[1]) - 1.0,
                        lateral_offset=(2.0 * float(u[2]) - 1.0) * MEMBER_LATERAL_OFFSET)


def member_of(p: BatchPayload, idx: tuple[int, ...]) -> int:
    """Ensemble member of cell ``idx`` of a block (0 when the plan has no ``member`` dim)."""
    if "member" not in p.dims:
        return 0
    return int(p.coords["member"][idx[p.dims.index("member")]])


def with_members(plan: StudyPlan, members: int) -> StudyPlan:
    """``plan`` with a ``member`` dim (chunk 1) just before its line dim; unchanged for 1."""
    if members == 1:
        return plan
    la = plan.line_axis
    dims = plan.dims[:la] + ("member",) + plan.dims[la:]
    coords = {**plan.coords, "member": np.arange(int(members))}
    shape = plan.shape[:la] + (int(members),) + plan.shape[la:]
    valid = np.broadcast_to(np.expand_dims(plan.valid, la), shape).copy()
    chunks = plan.chunks[:la] + (1,) + plan.chunks[la:]
    return dataclasses.replace(plan, dims=dims, coords=coords, valid=valid, chunks=chunks)


def members_key(doc: str = "ensemble members per case (1: no ensemble)") -> Any:
    """The ``members`` grid key of every study schema (1..:data:`MEMBERS_MAX`)."""
    from models.params import quantity

    return quantity(1, "1", 1, MEMBERS_MAX, doc=doc)


def lateral_offset_arg(pert: Perturbation) -> dict:
    """``initial_lateral_offset`` for the model, only when it is not 0 (custom models)."""
    return {"initial_lateral_offset": pert.lateral_offset} if pert.lateral_offset else {}


# ------------------------------------------------------------------------------------------
# helpers shared by the studies
# ------------------------------------------------------------------------------------------
def parse_shape(label: str) -> tuple[str, float | None]:
    """Split a shape label ``'single'``, ``'parallel-10m'``, ``'folding-7.5m'`` into (kind, span [m])."""
    kind, _, span = label.partition("-")
    if kind not in ("single", "parallel", "folding", "straight"):
        raise ParameterError(
            f"shape {label!r} is unknown; write single, parallel-<span>m or folding-<span>m")
    if not span:
        return kind, None
    try:
        value = float(span.removesuffix("m"))
    except ValueError:
        raise ParameterError(f"shape {label!r}: span {span!r} is not a length like 10m") from None
    if not (value > 0 and math.isfinite(value)):
        raise ParameterError(f"shape {label!r}: span must be > 0 m")
    return kind, value


def shape_coords(labels: list[str], default_span: float) -> tuple[tuple[str, ...], list[float]]:
    """Kinds and spans [m] of shape labels (a label without a span takes ``default_span``)."""
    kinds, spans = zip(*(parse_shape(s) for s in labels), strict=True)
    return kinds, [default_span if s is None else s for s in spans]


def shape_aux(kinds: tuple[str, ...], spans: list[float]) -> dict:
    """The ``shape_kind`` and ``shape_span`` aux coordinates."""
    return {
        "shape_kind": (("shape",), np.array(kinds, dtype=str),
                       {"units": "1", "long_name": "track shape kind"}),
        "shape_span": (("shape",), np.array([np.nan if k == "single" else s
                                             for k, s in zip(kinds, spans, strict=True)]),
                       {"units": "m", "long_name": "span between kinks"}),
    }


def list_field(default: list) -> Any:
    """A dataclass field whose default is a fresh copy of ``default`` (grid axes)."""
    return dataclasses.field(default_factory=lambda: list(default))


def khy_value(k: Any) -> float:
    """khy as a number [1]; ``'linear'`` -> inf (never yields)."""
    if isinstance(k, str) and k.strip().lower() == "linear":
        return math.inf
    return float(k)


def lines_per_chunk(n_batch: int, line_cases: int, case_s: float) -> int:
    """Lines per chunk so that one batch is about :data:`BATCH_TARGET_S` of work."""
    line_s = max(line_cases * case_s, 1e-6)
    return int(max(1, min(n_batch, round(BATCH_TARGET_S / line_s))))


def check_nonempty(spec: Any, names: list[str]) -> None:
    """Refuse empty grid axes (one line naming the key)."""
    for n in names:
        if len(getattr(spec, n)) == 0:
            raise ParameterError(f"{spec._prefix}{n}=[]: empty axis; the grid has no cases")


def check_vehicles(prefix: str, names: list[str], known: list[str] | None) -> None:
    """Refuse vehicle options that do not exist."""
    if known is None:
        return
    for v in names:
        if v not in known:
            raise ParameterError(f"{prefix}={v!r}: unknown vehicle; valid vehicles are "
                                 f"{', '.join(known)}")


def phased_sine(params: Any, phase: float) -> np.ndarray:
    """:func:`models.excitation.sine_wave` with the carrier started at ``phase`` [rad].

    ``acc = amplitude · e(s) · sin(2π f s + phase)``: the same envelope ``e`` (buffers, lead
    and tail) and samples, only the carrier shifted; ``phase = 0`` equals ``sine_wave``.
    """
    p = params
    n = int(math.floor(p.duration / p.dt + 1e-9)) + 1
    s = np.arange(n, dtype=np.float64) * p.dt - p.lead
    per = p.period
    tf, tm, tw = p.front_cycles * per, p.main_cycles * per, p.wave_duration

    def ramp(x: np.ndarray) -> np.ndarray:
        x = np.clip(x, 0.0, 1.0)
        return 0.5 - 0.5 * np.cos(np.pi * x) if p.taper == "cosine" else x

    env = np.ones(n)
    if p.front_cycles > 0:
        env = np.where(s < tf, ramp(s / tf), env)
    if p.rear_cycles > 0:
        env = np.where(s > tf + tm, ramp((tw - s) / (p.rear_cycles * per)), env)
    active = (s >= 0.0) & (s <= tw)
    return np.where(active, p.amplitude * env * np.sin(2.0 * np.pi * p.frequency * s + phase),
                    0.0)


def sine_input(ctx: StudyContext, frequency: float, amplitude: float, phase: float = 0.0):
    """A tapered sine of the ``wave`` group's buffers: (SineWaveParams, Record).

    ``phase`` [rad]: start phase of the carrier (ensemble members); 0 = today's wave.
    """
    from models.excitation import SineWaveParams, sine_record

    w = ctx.wave
    params = SineWaveParams(frequency=float(frequency), amplitude=float(amplitude),
                            front_cycles=int(w.front_cycles), main_cycles=int(w.main_cycles),
                            rear_cycles=int(w.rear_cycles), taper=w.taper,
                            dt=min(float(w.dt), 0.1 / float(frequency)), lead=float(w.lead),
                            tail=float(w.tail))
    rec = sine_record(params, name=f"sine-{frequency:g}Hz")
    if phase != 0.0:
        rec = dataclasses.replace(rec, acc=phased_sine(params, phase),
                                  meta={**rec.meta, "start_phase_rad": float(phase)})
    return params, rec


def track_for(ctx: StudyContext, label: str, angle_rad: float, boundary: float | None = None):
    """The ``track`` group with the shape, angle and (optionally) first-kink position of a case."""
    kind, span = parse_shape(label)
    changes: dict[str, Any] = {"shape": kind, "angle_mrad": float(angle_rad) / MRAD_TO_RAD}
    if span is not None:
        changes["span"] = span
    if boundary is not None:
        changes["boundary_position"] = boundary
    return dataclasses.replace(ctx.track, **changes)


def capped_t_end(ctx: StudyContext, duration: float | None) -> float | None:
    """Simulated duration [s]: the case's own, capped by ``solver.t_end``."""
    t = duration
    if ctx.solver.t_end is not None:
        t = ctx.solver.t_end if t is None else min(t, ctx.solver.t_end)
    return t

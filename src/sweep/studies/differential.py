"""Paper §3.2: differential displacement. A car on a rigid track kinked at structure boundaries.

Cube (vehicle, speed, shape, angle); the limit line is the angle ladder ``angle``.

Table 1: vehicle(A, B, C) x speed(14: 20..540 km/h) x shape(20: single + 10 parallel + 9
folding spans) x angle(18: 0..40 mrad) = 15,120 cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.params import Validated, quantity
from models.units import KMH_TO_M_S, MRAD_TO_RAD
from sweep.plan import COST_PER_SIM_SECOND, PlanSettings, StudyPlan
from sweep.studies.base import (
    Study,
    capped_t_end,
    check_nonempty,
    check_vehicles,
    lateral_offset_arg,
    lines_per_chunk,
    list_field,
    member_of,
    member_perturbation,
    members_key,
    parse_shape,
    shape_aux,
    shape_coords,
    track_for,
    with_members,
)
from sweep.studies.vibration import SPEED_MAX_KMH

# 18 angles, 0..40 mrad, denser where the high-speed limits lie (4700/V: 9 mrad at 500 km/h).
DEFAULT_ANGLES: list[float] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0,
                               18.0, 20.0, 25.0, 30.0, 35.0, 40.0]
DEFAULT_SHAPES: list[str] = [
    "single",
    *(f"parallel-{s:g}m" for s in (2.5, 5, 7.5, 10, 12.5, 15, 20, 25, 30, 40)),
    *(f"folding-{s:g}m" for s in (2.5, 5, 7.5, 10, 12.5, 15, 20, 25, 30)),
]
INPUT_DT = 0.01  # sampling of the (zero) ground input of differential cases [s]
CAR_LENGTH = 25.0  # car length the track must run past [m] (Tokunaga et al. 2021 §2.3)


@dataclass(frozen=True)
class DifferentialGrid(Validated):
    """Schema of ``study.differential`` (paper §3.2, Table 1).

    Attributes
    ----------
    vehicles : list of str
        Vehicle options.
    speed_kmh : list of float
        Train speeds [km/h] (Table 1: 14, 20..540).
    shapes : list of str
        Track shapes: ``single``, ``parallel-<span>m``, ``folding-<span>m`` (20 by default).
    angle_mrad : list of float
        Angular rotations [mrad], ascending (the limit line; Table 1: 18, 0..40).
    run_out : float
        Track run after the last kink before the case ends [m].
    settle_time : float
        Extra simulated time after the run-out [s].
    members : int
        Ensemble members per case [1] (1..1000; 1 = no ``member`` dim, the paper's cube).
        Members shift the kink within ±half an axle spacing and give the car a sub-millimetre
        initial lateral offset (docs/sweep.md "Ensemble members").
    """

    _prefix = "study.differential."

    vehicles: list[str] = list_field(["A", "B", "C"])
    speed_kmh: list[float] = quantity([20.0 + 40.0 * i for i in range(14)], "km/h", 0.0,
                                      SPEED_MAX_KMH, lo_open=True, doc="train speeds")
    shapes: list[str] = list_field(DEFAULT_SHAPES)
    angle_mrad: list[float] = quantity(DEFAULT_ANGLES, "mrad", 0.0, 100.0, doc="angles")
    run_out: float = quantity(50.0, "m", 0.0, 10000.0, doc="track after the last kink")
    settle_time: float = quantity(1.0, "s", 0.0, 600.0, doc="time after the run-out")
    members: int = members_key()

    def _check(self) -> None:
        super()._check()
        for s in self.shapes:
            parse_shape(s)
        if list(self.angle_mrad) != sorted(self.angle_mrad):
            self.fail("angle_mrad", list(self.angle_mrad), "angles must be ascending [mrad]")


def differential_duration(g: DifferentialGrid, speed_ms: float, kind: str, span: float,
                          boundary: float, car_length: float = CAR_LENGTH) -> float:
    """Simulated time [s] of a differential case: reach and pass the kinks, run out, settle."""
    n_spans = {"single": 0, "straight": 0, "parallel": 1, "folding": 2}[kind]
    length = boundary + n_spans * span + car_length + g.run_out
    return length / speed_ms + g.settle_time


class DifferentialStudy(Study):
    """Paper §3.2: angular-rotation limits along angle ladders."""

    name = "differential"
    grid_schema = DifferentialGrid
    title = "differential displacement (paper §3.2)"

    def vehicles(self, grid: DifferentialGrid) -> set[str]:
        return set(grid.vehicles)

    def plan(self, g: DifferentialGrid, settings: PlanSettings) -> StudyPlan:
        check_nonempty(g, ["vehicles", "speed_kmh", "shapes", "angle_mrad"])
        check_vehicles(g._prefix + "vehicles", list(g.vehicles), settings.known_vehicles)
        speeds = np.asarray(g.speed_kmh, float) * KMH_TO_M_S
        kinds, spans = shape_coords(list(g.shapes), settings.default_span)
        dims = ("vehicle", "speed", "shape", "angle")
        coords = {"vehicle": np.array(g.vehicles, dtype=str), "speed": speeds,
                  "shape": np.array(g.shapes, dtype=str),
                  "angle": np.asarray(g.angle_mrad, float) * MRAD_TO_RAD}
        shape = tuple(len(coords[d]) for d in dims)
        mean_t = float(np.mean([differential_duration(g, v, k, s, settings.boundary)
                                for v in speeds for k, s in zip(kinds, spans, strict=True)]))
        case_s = COST_PER_SIM_SECOND["differential"] * mean_t
        k = lines_per_chunk(len(speeds), len(g.angle_mrad), case_s)
        aux = {
            "speed_kmh": (("speed",), np.asarray(g.speed_kmh, float),
                          {"units": "km/h", "long_name": "train speed (display units)"}),
            "angle_mrad": (("angle",), np.asarray(g.angle_mrad, float),
                           {"units": "mrad", "long_name": "angular rotation (display units)"}),
            **shape_aux(kinds, spans),
        }
        return with_members(StudyPlan("differential", dims, coords, aux, np.ones(shape, bool),
                                      "angle", "speed", (1, k, 1, len(g.angle_mrad)), case_s),
                            g.members)

    def case_inputs(self, p, idx):
        ctx, g = p.context, p.context.grid
        c = {d: p.coords[d][i] for d, i in zip(p.dims, idx, strict=True)}
        v = float(c["speed"])
        pert = member_perturbation(self.name, member_of(p, idx))
        vehicle = ctx.vehicles[str(c["vehicle"])]
        boundary = None
        if pert.kink_fraction:
            boundary = float(ctx.track.boundary_position) + pert.kink_fraction * float(
                vehicle.axle_half_distance)
        track = track_for(ctx, str(c["shape"]), float(c["angle"]), boundary=boundary)
        kind, _ = parse_shape(str(c["shape"]))
        lead = ctx.lead_axle[str(c["vehicle"])]
        t = differential_duration(g, v, kind, float(track.span),
                                  float(track.boundary_position) - lead)
        n = int(math.ceil(t / INPUT_DT)) + 1
        return dict(vehicle=vehicle, wheel_rail=ctx.contact,
                    structure=None, ground_acc=np.zeros(n), dt_input=INPUT_DT, speed_m_s=v,
                    track=track, t_end=capped_t_end(ctx, (n - 1) * INPUT_DT),
                    **lateral_offset_arg(pert))


STUDY = DifferentialStudy()

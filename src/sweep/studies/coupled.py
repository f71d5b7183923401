"""Paper §3.3: vibration and differential displacement together (sine + kinks).

Cube (speed, shape, angle, frequency, phase, step); the limit line is the sine amplitude
ladder ``step``. The structure is quasi-rigid by default (a linear 20 Hz structure whose top
follows the ground, so the sine acts at the track), or the base ``structure`` group. The first
kink is placed so that the leading wheelset crosses it in main cycle ``kink_cycle`` (-1: the
last; paper Fig. 4 "almost end of the sinusoidal wave") at phase ``phase`` of that cycle.

Table 1: speed(260, 300, 360 km/h) x shape(single, parallel, folding) x angle(18) x
frequency(5: 0.5..2.0 Hz) x phase(7) x step(21: 0..2000 gal) = 119,070 cases.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from models.params import Validated, quantity
from models.units import GAL_TO_M_S2, KMH_TO_M_S, MRAD_TO_RAD
from sweep.plan import COST_PER_SIM_SECOND, PlanSettings, StudyPlan
from sweep.studies.base import (
    Study,
    capped_t_end,
    check_nonempty,
    check_vehicles,
    lateral_offset_arg,
    lines_per_chunk,
    member_of,
    member_perturbation,
    members_key,
    parse_shape,
    shape_aux,
    shape_coords,
    sine_input,
    track_for,
    with_members,
)
from sweep.studies.differential import DEFAULT_ANGLES
from sweep.studies.vibration import SPEED_MAX_KMH

# Stiff linear structure of the coupled study with `structure: false`: its top follows the
# ground (dynamic amplification 1.01 at 2 Hz), so the sine acts at the track.
QUASI_RIGID_FEQ = 20.0
CASE_SECONDS = 20.0  # typical simulated duration of a coupled case, for the cost estimate [s]


@dataclass(frozen=True)
class CoupledGrid(Validated):
    """Schema of ``study.coupled`` (paper §3.3, Table 1).

    Attributes
    ----------
    vehicle : str
        Vehicle option (Table 1: A).
    speed_kmh : list of float
        Train speeds [km/h] (Table 1: 260, 300, 360).
    shapes : list of str
        Track shapes (Table 1: single, parallel, folding).
    angle_mrad : list of float
        Angular rotations [mrad].
    frequency : list of float
        Sine frequencies [Hz] (0.5..2.0, 5).
    phase_deg : list of float
        Sine phase at the kink [deg] (7).
    amplitude_max_gal : float
        Sine ladder top [gal] (0..2000).
    steps : int
        Sine ladder steps [1] (21).
    structure : bool
        Put the base ``structure`` under the track (false: quasi-rigid 20 Hz linear structure).
    kink_cycle : int
        Main cycle at whose phase the first kink is crossed (-1 = last).
    members : int
        Ensemble members per case [1] (1..1000; 1 = no ``member`` dim, the paper's cube).
        Members perturb the sine's start phase (the kink is still crossed at ``phase`` of the
        carrier), shift the kink within ±half an axle spacing and give the car a
        sub-millimetre initial lateral offset (docs/sweep.md "Ensemble members").
    """

    _prefix = "study.coupled."

    vehicle: str = "A"
    speed_kmh: list[float] = quantity([260.0, 300.0, 360.0], "km/h", 0.0, SPEED_MAX_KMH,
                                      lo_open=True, doc="train speeds")
    shapes: list[str] = field(default_factory=lambda: ["single", "parallel-10m", "folding-10m"])
    angle_mrad: list[float] = quantity(DEFAULT_ANGLES, "mrad", 0.0, 100.0, doc="angles")
    frequency: list[float] = quantity([0.5, 0.875, 1.25, 1.625, 2.0], "Hz", 0.05, 20.0,
                                      doc="sine frequencies")
    phase_deg: list[float] = quantity([round(360.0 * i / 7, 4) for i in range(7)], "deg",
                                      0.0, 360.0, hi_open=True, doc="phases")
    amplitude_max_gal: float = quantity(2000.0, "gal", 0.0, 1e5, lo_open=True,
                                        doc="sine ladder top")
    steps: int = quantity(21, "1", 2, 10000, doc="sine ladder steps")
    structure: bool = False
    kink_cycle: int = quantity(-1, "1", -1000, 1000, doc="main cycle of the kink")
    members: int = members_key()

    def _check(self) -> None:
        super()._check()
        for s in self.shapes:
            parse_shape(s)

    def ladder(self) -> np.ndarray:
        """Sine amplitudes [m/s^2], linear from 0."""
        return np.linspace(0.0, self.amplitude_max_gal, self.steps) * GAL_TO_M_S2


def kink_time(p, idx: tuple[int, ...]) -> float:
    """Time at which the leading wheelset crosses the first kink of cell ``idx`` [s]."""
    args = STUDY.case_inputs(p, idx)
    lead = p.context.lead_axle[p.context.grid.vehicle]
    return (float(args["track"].boundary_position) - lead) / float(args["speed_m_s"])


class CoupledStudy(Study):
    """Paper §3.3: sine limits with a kink crossed at a given sine phase."""

    name = "coupled"
    grid_schema = CoupledGrid
    title = "vibration + differential displacement (paper §3.3)"

    def vehicles(self, grid: CoupledGrid) -> set[str]:
        return {grid.vehicle}

    def plan(self, g: CoupledGrid, settings: PlanSettings) -> StudyPlan:
        check_nonempty(g, ["speed_kmh", "shapes", "angle_mrad", "frequency", "phase_deg"])
        check_vehicles(g._prefix + "vehicle", [g.vehicle], settings.known_vehicles)
        kinds, spans = shape_coords(list(g.shapes), settings.default_span)
        dims = ("speed", "shape", "angle", "frequency", "phase", "step")
        coords = {"speed": np.asarray(g.speed_kmh, float) * KMH_TO_M_S,
                  "shape": np.array(g.shapes, dtype=str),
                  "angle": np.asarray(g.angle_mrad, float) * MRAD_TO_RAD,
                  "frequency": np.asarray(g.frequency, float),
                  "phase": np.deg2rad(np.asarray(g.phase_deg, float)),
                  "step": np.arange(g.steps)}
        shape = tuple(len(coords[d]) for d in dims)
        case_s = COST_PER_SIM_SECOND["coupled"] * CASE_SECONDS
        k = lines_per_chunk(len(g.angle_mrad), g.steps, case_s)
        aux = {
            "amplitude": (("step",), g.ladder(), {"units": "m/s^2",
                                                  "long_name": "sine amplitude"}),
            "speed_kmh": (("speed",), np.asarray(g.speed_kmh, float),
                          {"units": "km/h", "long_name": "train speed (display units)"}),
            "angle_mrad": (("angle",), np.asarray(g.angle_mrad, float),
                           {"units": "mrad", "long_name": "angular rotation (display units)"}),
            "phase_deg": (("phase",), np.asarray(g.phase_deg, float),
                          {"units": "deg", "long_name": "sine phase at the kink (display units)"}),
            **shape_aux(kinds, spans),
        }
        return with_members(StudyPlan("coupled", dims, coords, aux, np.ones(shape, bool), "step",
                                      "angle", (1, 1, k, 1, 1, g.steps), case_s), g.members)

    def case_inputs(self, p, idx):
        from models.excitation import main_phase_window

        ctx, g = p.context, p.context.grid
        c = {d: p.coords[d][i] for d, i in zip(p.dims, idx, strict=True)}
        v = float(c["speed"])
        f = float(c["frequency"])
        amp = float(p.amplitude[idx[p.dims.index("step")]])
        pert = member_perturbation(self.name, member_of(p, idx))
        params, rec = sine_input(ctx, f, amp, phase=pert.phase)
        t0, _ = main_phase_window(params)
        cycle = int(g.kink_cycle) % int(params.main_cycles)
        frac = float(c["phase"]) / (2 * math.pi)
        if pert.phase:  # the carrier starts at pert.phase: cross the kink at carrier phase c
            frac = ((float(c["phase"]) - pert.phase) / (2 * math.pi)) % 1.0
        t_kink = t0 + (cycle + frac) / f
        boundary = ctx.lead_axle[g.vehicle] + v * t_kink
        if pert.kink_fraction:
            boundary += pert.kink_fraction * float(ctx.vehicles[g.vehicle].axle_half_distance)
        track = track_for(ctx, str(c["shape"]), float(c["angle"]), boundary=boundary)
        structure = ctx.structure if g.structure else dataclasses.replace(
            ctx.structure, feq=QUASI_RIGID_FEQ, khy="linear", khmax=None)
        return dict(vehicle=ctx.vehicles[g.vehicle], wheel_rail=ctx.contact,
                    structure=structure, ground_acc=rec.acc, dt_input=rec.dt, speed_m_s=v,
                    track=track, t_end=capped_t_end(ctx, rec.duration),
                    **lateral_offset_arg(pert))


STUDY = CoupledStudy()

"""Paper §4.2 as the paper ran it: the car runs the whole line while the earthquake goes on.

Cube (t0, scale); the limit line is the amplitude-factor ladder ``scale``. One case runs the
car (type C at 320 km/h by default) along the whole line, entering it at record time ``t0``
(:mod:`sweep.line.running`); the case stores whether and where it derails (``x_derail`` [m]
chainage, ``t_derail``, ``derail_wheelset``). The line's limit for an entry time is the
smallest factor whose run derails; ``railsweep line mode=running`` runs it with the screening
and writes the Fig. 11-style comparison.

The grid is :class:`sweep.studies.line.LineGrid` plus the entry times and the lead-in. The
per-location keys of that grid (``offsets_s``, ``t_before``, ``t_after``, ``locations``) do
not apply here: a value other than their default is refused in one line.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from models.params import ParameterError, quantity
from models.units import KMH_TO_M_S
from sweep.plan import PlanSettings, StudyPlan
from sweep.studies.base import Study, capped_t_end, check_vehicles, lines_per_chunk
from sweep.studies.line import LineGrid, line_file, loaded_line

# Nominal cost of one case [s] for the chunk layout (sweep.cost measures the real one): a case
# that runs the whole 5 km line simulates ~61 s (1.5-2 s on this 2-core machine, plus ~0.3 s
# building its inputs); the shipped line's adaptive run measured 0.95 s per case on average,
# since derailing cases stop early.
CASE_SECONDS = 3.0
# keys of LineGrid that only the per-location check reads
LOCATION_ONLY = ("offsets_s", "t_before", "t_after", "locations")


@dataclass(frozen=True)
class LineRunningGrid(LineGrid):
    """Schema of ``study.line_running``: :class:`~sweep.studies.line.LineGrid` and

    Attributes
    ----------
    t0_s : list of float
        Record times at which the car centre passes the line's first node [s]; negative: the
        car is on the line before the record starts. Default every 2 s from -50 to 28 s: the
        5 km run takes 57 s at 320 km/h, so every part of the line is passed during the
        strong motion (about 5-20 s of the 30 s spectrum II waves) at several timings.
    lead_in : float
        Run on the entry embankment before ``t0`` [s] (the fade-in ``fade`` lies inside it).
    """

    _prefix = "study.line_running."

    t0_s: list[float] = quantity([float(t) for t in range(-50, 29, 2)], "s", -600.0, 600.0,
                                 doc="entry times of the car into the line")
    lead_in: float = quantity(4.0, "s", 0.0, 60.0, doc="run-in on the entry embankment")

    def _check_window(self) -> None:
        if len(set(self.t0_s)) != len(self.t0_s) or not self.t0_s:
            self.fail("t0_s", list(self.t0_s), "need one or more distinct entry times [s]")
        if self.fade > self.lead_in:
            self.fail("fade", self.fade, f"must be <= {self._prefix}lead_in={self.lead_in} s")
        base = {f.name: f for f in dataclasses.fields(LineGrid)}
        for k in LOCATION_ONLY:
            f = base[k]
            default = f.default_factory() if f.default is dataclasses.MISSING else f.default
            if getattr(self, k) != default:
                self.fail(k, getattr(self, k), "is a key of the per-location check (mode="
                          "location); the whole-line run does not use it")


class LineRunningStudy(Study):
    """Paper §4.2: the car runs the whole line through the record (Fig. 11's precise check)."""

    name = "line_running"
    grid_schema = LineRunningGrid
    title = "whole-line running analysis (paper §4.2, Fig. 11)"

    def vehicles(self, grid: LineRunningGrid) -> set[str]:
        return {grid.vehicle}

    def check(self, grid: LineRunningGrid, cfg: Any) -> None:
        """Read and validate the line file now (one-line errors before any case runs)."""
        line_file(grid)
        grid.line_params(getattr(cfg, "track", None))

    def plan(self, g: LineRunningGrid, settings: PlanSettings) -> StudyPlan:
        check_vehicles(g._prefix + "vehicle", [g.vehicle], settings.known_vehicles)
        lf = line_file(g)
        if not lf.structures:  # pragma: no cover - the reader refuses empty lines
            raise ParameterError(f"{g._prefix}path: the line has no structures")
        dims = ("t0", "scale")
        coords = {"t0": np.asarray(g.t0_s, float), "scale": g.ladder()}
        k = lines_per_chunk(len(g.t0_s), g.steps, CASE_SECONDS)
        return StudyPlan(self.name, dims, coords, {}, np.ones((len(g.t0_s), g.steps), bool),
                         "scale", "t0", (k, g.steps), CASE_SECONDS)

    def case_inputs(self, p, idx):
        from sweep.line.running import running_inputs

        ctx, g = p.context, p.context.grid
        t0 = float(p.coords["t0"][idx[0]])
        scale = float(p.coords["scale"][idx[1]])
        line = loaded_line(g, ctx.track)
        a = running_inputs(line, t0, scale, float(g.speed_kmh) * KMH_TO_M_S,
                           lead_in=float(g.lead_in), fade=float(g.fade))
        return dict(vehicle=ctx.vehicles[g.vehicle], wheel_rail=ctx.contact, structure=None,
                    ground_acc=a["ground_acc"], dt_input=a["dt_input"],
                    speed_m_s=a["speed_m_s"], track=a["track"],
                    t_end=capped_t_end(ctx, a["t_end"]))


STUDY = LineRunningStudy()

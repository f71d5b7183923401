"""Paper §4.2 (Fig. 11): the full running check of a line section.

Cube (structure, offset, scale); the limit line is the amplitude-factor ladder ``scale``. One
case runs the car (type C at 320 km/h by default) along the moving track of the line, passing
location ``structure`` at the time of its strongest shaking plus ``offset`` (see
:mod:`sweep.line.check`); the derailment limit of a location is the smallest factor whose run
derails, over all offsets. The screening (proposed method) of the same line is not a case
study: ``railsweep line`` computes it in seconds (:mod:`sweep.line.screening`).

The line file (``path``, or ``conf/line/<name>.csv``) is read at plan time, so a bad file
fails before any case runs; ``railsweep line`` also puts the file's sha256 into
``csv_sha256``, so that resuming a store computed from another version of the file is refused.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from models.params import ParameterError, Validated, quantity
from models.units import KMH_TO_M_S
from sweep.plan import PlanSettings, StudyPlan
from sweep.studies.base import Study, capped_t_end, lines_per_chunk

# Measured cost of one case on this shared 2-core machine (car over ~6 s of the line; the
# factor's line responses are cached per worker, a miss costs ~0.1-0.2 s more) [s].
CASE_SECONDS = 0.08
SPECTRA = ("I", "II")


@dataclass(frozen=True)
class LineGrid(Validated):
    """Schema of ``study.line`` (paper §4.2; defaults = ``conf/line/synthetic-5km.yaml``).

    Attributes
    ----------
    name : str
        Line name; ``conf/line/<name>.csv`` when ``path`` is not given.
    path : str or None
        Line CSV (a relative path is looked up in the working folder, then in ``conf/line``).
    csv_sha256 : str or None
        sha256 (16 hex digits) the line file must have (set by ``railsweep line``).
    vehicle : str
        Vehicle option (paper: type C).
    speed_kmh : float
        Train speed [km/h] (paper: 320).
    spectrum : str
        L2 spectrum of the synthetic ground motions, ``I`` or ``II``.
    seed : int
        Their seed (the same for every ground type: coherent waves).
    dt : float
        Sampling step of the ground motions and structure responses [s].
    scale_min, scale_max : float
        Amplitude-factor ladder ends [1] (factor 1 = the synthetic L2 waves as generated).
    steps : int
        Ladder steps [1] (geometric).
    offsets_s : list of float
        Time offsets of the car's passage from the strongest shaking [s].
    t_before, t_after : float
        Running window before and after the passage [s].
    fade : float
        Fade-in of the track field and the ground acceleration felt by the car [s].
    locations : list of str
        Structure ids to check; empty = every structure.
    multiple_within : float
        A rotation is ``multiple`` when another node lies within this distance [m].
    mass_per_length : float
        Superstructure mass per unit length [kg/m] (paper: 36 t/m).
    damping_ratio : float
        Modal damping ratio [1] (paper: 5 %).
    steps_per_period : int
        Structure integration steps per period [1].
    """

    _prefix = "study.line."

    name: str = "synthetic-5km"
    path: str | None = None
    csv_sha256: str | None = None
    vehicle: str = "C"
    speed_kmh: float = quantity(320.0, "km/h", 120.0, 500.0, doc="train speed",
                                source="Tokunaga et al. 2021 §4.2 (320 km/h)")
    spectrum: str = "II"
    seed: int = quantity(0, "1", 0, 2**31 - 1, doc="synthetic-wave seed")
    dt: float = quantity(0.01, "s", 0.0, 0.02, lo_open=True, doc="ground-motion sampling step")
    scale_min: float = quantity(0.05, "1", 0.0, 100.0, lo_open=True, doc="ladder start")
    scale_max: float = quantity(2.0, "1", 0.0, 100.0, lo_open=True, doc="ladder end")
    steps: int = quantity(30, "1", 2, 1000, doc="ladder steps")
    offsets_s: list[float] = quantity([-1.0, 0.0, 1.0], "s", -30.0, 30.0,
                                      doc="passage offsets from the strongest shaking")
    t_before: float = quantity(4.0, "s", 0.5, 60.0, doc="window before the passage")
    t_after: float = quantity(2.0, "s", 0.0, 60.0, doc="window after the passage")
    fade: float = quantity(2.0, "s", 0.0, 60.0, doc="fade-in of the moving track")
    locations: list[str] = field(default_factory=list)
    multiple_within: float = quantity(40.0, "m", 0.0, 1000.0, doc="multiple-rotation distance")
    mass_per_length: float = quantity(36e3, "kg/m", 0.0, None, lo_open=True,
                                      doc="superstructure mass per length",
                                      source="Tokunaga et al. 2021 §2.2 (36 t/m)")
    damping_ratio: float = quantity(0.05, "1", 0.0, 1.0, hi_open=True, doc="modal damping")
    steps_per_period: int = quantity(50, "1", 10, 10000, doc="structure steps per period")

    def _check(self) -> None:
        super()._check()
        if self.spectrum not in SPECTRA:
            self.fail("spectrum", self.spectrum, f"unknown spectrum; valid values are "
                      f"{', '.join(SPECTRA)}")
        if not self.scale_max > self.scale_min:
            self.fail("scale_max", self.scale_max,
                      f"must be > study.line.scale_min={self.scale_min} [1]")
        self._check_window()

    def _check_window(self) -> None:
        """The per-location check's passage offsets and window (a subclass may run another)."""
        if len(set(self.offsets_s)) != len(self.offsets_s) or not self.offsets_s:
            self.fail("offsets_s", list(self.offsets_s), "need one or more distinct offsets [s]")
        if self.fade > self.t_before:
            self.fail("fade", self.fade, f"must be <= study.line.t_before={self.t_before} s")

    def ladder(self) -> np.ndarray:
        """Amplitude factors [1], geometric from ``scale_min`` to ``scale_max``."""
        return np.geomspace(self.scale_min, self.scale_max, self.steps)

    def line_params(self, track: Any = None):
        """:class:`models.line.LineParams` of this grid (rail constants from ``track``)."""
        from models.line import LineParams

        extra = {}
        if track is not None:
            extra = {"foundation_modulus": float(track.foundation_modulus),
                     "rail_bending_stiffness": float(track.rail_bending_stiffness)}
        return LineParams(mass_per_length=float(self.mass_per_length),
                          damping_ratio=float(self.damping_ratio),
                          steps_per_period=int(self.steps_per_period), **extra)


def resolve_path(grid: LineGrid) -> Path:
    """The line file of ``grid``: ``path`` (working folder, then conf/line) or conf/line/<name>.csv."""
    from sweep.config import conf_dir

    if grid.path is None:
        p = conf_dir() / "line" / f"{grid.name}.csv"
        if not p.is_file():
            raise FileNotFoundError(f"study.line.name={grid.name!r}: no line file {p}; give "
                                    "line.path=<csv> or a name of conf/line/*.csv")
        return p
    p = Path(grid.path).expanduser()
    if p.is_file() or p.is_absolute():
        return p
    alt = conf_dir() / "line" / p
    return alt if alt.is_file() else p


@functools.lru_cache(maxsize=4)
def _line_file(path: str, mtime: int):
    from sweep.line.linefile import read_line_file

    return read_line_file(path)


def line_file(grid: LineGrid):
    """The validated line file of ``grid`` (cached per file version)."""
    p = resolve_path(grid)
    if not p.is_file():
        raise FileNotFoundError(f"study.line.path={grid.path!r}: line file {p} not found")
    lf = _line_file(str(p.resolve()), p.stat().st_mtime_ns)
    if grid.csv_sha256 is not None and lf.sha256 != grid.csv_sha256:
        raise ParameterError(f"study.line.csv_sha256={grid.csv_sha256!r}: the line file {p} has "
                             f"sha256 {lf.sha256}; it changed since the config was written")
    return lf


def loaded_line(grid: LineGrid, track: Any = None):
    """The line of ``grid`` with its model and ground motions (cached per process)."""
    from sweep.line.inputs import load_line

    line_file(grid)  # validation and the sha check
    return load_line(resolve_path(grid), grid.spectrum, int(grid.seed), float(grid.dt),
                     grid.line_params(track))


def locations(grid: LineGrid) -> list[str]:
    """Structure ids to check (``locations`` or every structure), in line order."""
    ids = line_file(grid).ids
    if not grid.locations:
        return ids
    unknown = [s for s in grid.locations if s not in ids]
    if unknown:
        raise ParameterError(f"study.line.locations: {unknown[0]!r} is not a structure of the "
                             f"line ({len(ids)} structures, e.g. {', '.join(ids[:3])})")
    want = set(grid.locations)
    return [s for s in ids if s in want]


class LineStudy(Study):
    """Paper §4.2: derailment limits along a line by running the car over it."""

    name = "line"
    grid_schema = LineGrid
    title = "line-section running check (paper §4.2, Fig. 11)"

    def vehicles(self, grid: LineGrid) -> set[str]:
        return {grid.vehicle}

    def check(self, grid: LineGrid, cfg: Any) -> None:
        """Read and validate the line file now (one-line errors before any case runs)."""
        locations(grid)
        grid.line_params(getattr(cfg, "track", None))

    def plan(self, g: LineGrid, settings: PlanSettings) -> StudyPlan:
        from sweep.studies.base import check_vehicles

        check_vehicles(g._prefix + "vehicle", [g.vehicle], settings.known_vehicles)
        lf = line_file(g)
        ids = locations(g)
        by_id = {s.id: s for s in lf.structures}
        sts = [by_id[i] for i in ids]
        dims = ("structure", "offset", "scale")
        coords = {"structure": np.array(ids, dtype=str),
                  "offset": np.asarray(g.offsets_s, float), "scale": g.ladder()}
        shape = (len(ids), len(g.offsets_s), g.steps)
        k = lines_per_chunk(len(ids), g.steps, CASE_SECONDS)
        nan = math.nan
        aux = {
            "chainage": (("structure",), np.array([s.start for s in sts], float),
                         {"units": "m", "long_name": "start chainage"}),
            "length": (("structure",), np.array([s.length for s in sts], float),
                       {"units": "m", "long_name": "length along the line"}),
            "type": (("structure",), np.array([s.type for s in sts], dtype=str),
                     {"units": "1", "long_name": "structure type"}),
            "height": (("structure",), np.array([s.height for s in sts], float),
                       {"units": "m", "long_name": "structure height"}),
            "khy": (("structure",), np.array([nan if s.khy is None else s.khy for s in sts]),
                    {"units": "1", "long_name": "yield seismic coefficient"}),
            "feq": (("structure",), np.array([nan if s.feq is None else s.feq for s in sts]),
                    {"units": "Hz", "long_name": "yield natural frequency"}),
            "ground": (("structure",), np.array([s.ground for s in sts], dtype=str),
                       {"units": "1", "long_name": "ground type"}),
        }
        return StudyPlan("line", dims, coords, aux, np.ones(shape, bool), "scale", "structure",
                         (k, 1, g.steps), CASE_SECONDS)

    def case_inputs(self, p, idx):
        from sweep.line.check import check_inputs

        ctx, g = p.context, p.context.grid
        sid = str(p.coords["structure"][idx[0]])
        offset = float(p.coords["offset"][idx[1]])
        scale = float(p.coords["scale"][idx[2]])
        line = loaded_line(g, ctx.track)
        i = line.file.ids.index(sid)
        a = check_inputs(line, i, offset, scale, float(g.speed_kmh) * KMH_TO_M_S,
                         t_before=float(g.t_before), t_after=float(g.t_after),
                         fade=float(g.fade), multiple_within=float(g.multiple_within))
        return dict(vehicle=ctx.vehicles[g.vehicle], wheel_rail=ctx.contact, structure=None,
                    ground_acc=a["ground_acc"], dt_input=a["dt_input"],
                    speed_m_s=a["speed_m_s"], track=a["track"],
                    t_end=capped_t_end(ctx, a["t_end"]))


STUDY = LineStudy()

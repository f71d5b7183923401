"""Paper §3.1: structure vibration. A car on a straight, rigid track on an SDOF structure.

Cube (vehicle, khy, feq, wave, step); the limit line is the amplitude ladder ``step``.
``amplitude(wave, step)`` is a 2-D coordinate: sine and seismic waves have different ladders,
and the cells beyond a (shorter) sine ladder are not cases (``absent``).

Table 1: vehicle(A) x khy(linear, 0.3, 0.7) x feq(0.1..3.0 Hz, 30) x wave(14: 6 synthetic
design-type + 8 recorded) x step(50..6400 gal, 60 geometric) = 75,600 cases (+ optional sine
waves 0.5..2.0 Hz, 21 steps 0..2000 gal, outside the count).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from models.params import ParameterError, Validated, quantity
from models.simulate import SPEED_MAX
from models.units import GAL_TO_M_S2, KMH_TO_M_S, M_S_TO_KMH
from sweep.plan import COST_PER_SIM_SECOND, PlanSettings, StudyPlan
from sweep.studies.base import (
    Study,
    capped_t_end,
    check_nonempty,
    check_vehicles,
    khy_value,
    lateral_offset_arg,
    lines_per_chunk,
    list_field,
    member_of,
    member_perturbation,
    members_key,
    sine_input,
    with_members,
)

SPEED_MAX_KMH = SPEED_MAX * M_S_TO_KMH

# Design-type (6) and recorded (8) waves of the catalogue in sweep.waves (paper: 6 design waves
# + 8 observed records; ours are substitutes, see sweep.waves).
DEFAULT_WAVES: list[str] = [
    *(f"synthetic-L2-sp{sp}-{g}" for sp in ("I", "II") for g in ("G1", "G3", "G5")),
    "p695-kobe-nishiakashi-000", "p695-kobe-shinosaka-000", "p695-northridge-rinaldi-032",
    "p695-chichi-tcu045-n", "p695-chichi-chy101-n", "p695-lomaprieta-capitola-000",
    "p695-duzce-bolu-090", "p695-landers-lucerne-329",
]
WAVE_SECONDS = 60.0  # typical simulated duration of a seismic case, for the cost estimate [s]


def sine_label(f: float) -> str:
    """Wave label of an extra sine wave of frequency ``f`` [Hz]."""
    return f"sine-{f:g}Hz"


@dataclass(frozen=True)
class VibrationGrid(Validated):
    """Schema of ``study.vibration`` (paper §3.1, Table 1).

    Attributes
    ----------
    vehicles : list of str
        Vehicle options (``conf/vehicle``).
    speed_kmh : float
        Train speed [km/h] (Table 1: 260).
    khy : list
        Yield seismic coefficients [1], or ``'linear'``.
    feq : list of float
        Yield natural frequencies [Hz].
    waves : list of str
        Seismic waves (``sweep.waves`` names), each scaled to the amplitude ladder (PGA).
    amplitude_min_gal, amplitude_max_gal : float
        Seismic amplitude ladder ends [gal] (Table 1: 50..6400).
    steps : int
        Seismic ladder steps [1] (geometric; Table 1: 60).
    sine_frequencies : list of float
        Extra sine waves [Hz] (Table 1: 0.5..2.0; outside the paper count, empty by default).
    sine_amplitude_max_gal : float
        Sine ladder top [gal] (linear from 0; Table 1: 2000).
    sine_steps : int
        Sine ladder steps [1] (Table 1: 21).
    max_duration : float or None
        Cap on the simulated duration of a case [s]; None = the whole wave.
    members : int
        Ensemble members per case [1] (1..1000; 1 = no ``member`` dim, the paper's cube).
        Members perturb the sine waves' start phase and the car's initial lateral offset
        (docs/sweep.md "Ensemble members").
    """

    _prefix = "study.vibration."

    vehicles: list[str] = list_field(["A"])
    speed_kmh: float = quantity(260.0, "km/h", 0.0, SPEED_MAX_KMH, lo_open=True,
                                doc="train speed")
    khy: list[Any] = list_field(["linear", 0.3, 0.7])
    feq: list[float] = quantity([round(0.1 * i, 1) for i in range(1, 31)], "Hz", 0.0, 20.0,
                                lo_open=True, doc="yield natural frequencies")
    waves: list[str] = list_field(DEFAULT_WAVES)
    amplitude_min_gal: float = quantity(50.0, "gal", 0.0, 1e5, lo_open=True, doc="ladder start")
    amplitude_max_gal: float = quantity(6400.0, "gal", 0.0, 1e5, lo_open=True, doc="ladder end")
    steps: int = quantity(60, "1", 1, 10000, doc="seismic ladder steps")
    sine_frequencies: list[float] = quantity([], "Hz", 0.05, 20.0, doc="extra sine waves")
    sine_amplitude_max_gal: float = quantity(2000.0, "gal", 0.0, 1e5, lo_open=True,
                                             doc="sine ladder top")
    sine_steps: int = quantity(21, "1", 2, 10000, doc="sine ladder steps")
    max_duration: float | None = quantity(None, "s", 0.0, None, lo_open=True,
                                          doc="cap on simulated duration")
    members: int = members_key()

    def _check(self) -> None:
        super()._check()
        for k in self.khy:
            v = khy_value(k) if not isinstance(k, bool) else -1.0
            if not (v == math.inf or 0.0 < v <= 5.0):
                self.fail("khy", list(self.khy), "each khy must be 'linear' or in (0, 5] [1]")
        if self.amplitude_max_gal < self.amplitude_min_gal:
            self.fail("amplitude_max_gal", self.amplitude_max_gal,
                      f"must be >= study.vibration.amplitude_min_gal={self.amplitude_min_gal} gal")

    def seismic_ladder(self) -> np.ndarray:
        """Seismic amplitudes [m/s^2] (PGA), geometric from min to max."""
        if self.steps == 1:
            return np.array([self.amplitude_min_gal * GAL_TO_M_S2])
        return np.geomspace(self.amplitude_min_gal, self.amplitude_max_gal,
                            self.steps) * GAL_TO_M_S2

    def sine_ladder(self) -> np.ndarray:
        """Sine amplitudes [m/s^2], linear from 0 to the top."""
        return np.linspace(0.0, self.sine_amplitude_max_gal, self.sine_steps) * GAL_TO_M_S2


class VibrationStudy(Study):
    """Paper §3.1: vibration limits along amplitude ladders."""

    name = "vibration"
    grid_schema = VibrationGrid
    title = "structure vibration (paper §3.1)"

    def vehicles(self, grid: VibrationGrid) -> set[str]:
        return set(grid.vehicles)

    def check(self, grid: VibrationGrid, cfg: Any) -> None:
        """Build every structure of the grid (so e.g. ``khmax < khy`` fails now); known waves."""
        from sweep.waves import list_waves

        known = [w for w in list_waves() if w not in ("sine", "file")]  # not ladder waves
        for w in grid.waves:
            if w not in known:
                raise ParameterError(f"study.vibration.waves: {w!r} is not a built-in seismic "
                                     f"wave; valid waves are {', '.join(known)} (sine waves: "
                                     "study.vibration.sine_frequencies)")
        for k in grid.khy:
            v = khy_value(k)
            for f in grid.feq:
                dataclasses.replace(cfg.structure, feq=float(f),
                                    khy="linear" if math.isinf(v) else v)

    def plan(self, g: VibrationGrid, settings: PlanSettings) -> StudyPlan:
        check_nonempty(g, ["vehicles", "khy", "feq"])
        if not g.waves and not g.sine_frequencies:
            check_nonempty(g, ["waves"])
        check_vehicles(g._prefix + "vehicles", list(g.vehicles), settings.known_vehicles)
        seismic, sine = g.seismic_ladder(), g.sine_ladder()
        waves = [*g.waves, *(sine_label(f) for f in g.sine_frequencies)]
        if len(set(waves)) != len(waves):
            raise ParameterError(f"{g._prefix}waves={list(waves)}: duplicate wave names")
        n_step = max(len(seismic) if g.waves else 0, len(sine) if g.sine_frequencies else 0)
        amp = np.full((len(waves), n_step), np.nan)
        for i in range(len(waves)):
            lad = sine if i >= len(g.waves) else seismic
            amp[i, : len(lad)] = lad
        kind = np.array(["sine" if i >= len(g.waves) else "seismic" for i in range(len(waves))])
        sine_f = np.array([np.nan] * len(g.waves) + [float(f) for f in g.sine_frequencies])
        khy = np.array([khy_value(k) for k in g.khy])
        if len(set(khy.tolist())) != len(khy):
            raise ParameterError(f"{g._prefix}khy={list(g.khy)}: duplicate values")
        dims = ("vehicle", "khy", "feq", "wave", "step")
        coords = {"vehicle": np.array(g.vehicles, dtype=str), "khy": khy,
                  "feq": np.asarray(g.feq, float), "wave": np.array(waves, dtype=str),
                  "step": np.arange(n_step)}
        valid_ws = np.isfinite(amp)
        valid = np.broadcast_to(valid_ws, (len(g.vehicles), len(khy), len(g.feq),
                                           *amp.shape)).copy()
        dur = WAVE_SECONDS if g.max_duration is None else min(WAVE_SECONDS, g.max_duration)
        case_s = COST_PER_SIM_SECOND["vibration"] * dur
        k = lines_per_chunk(len(g.feq), n_step, case_s)
        aux = {
            "amplitude": (("wave", "step"), amp,
                          {"units": "m/s^2", "long_name": "input amplitude (PGA of the wave)"}),
            "wave_kind": (("wave",), kind, {"units": "1", "long_name": "seismic or sine"}),
            "sine_frequency": (("wave",), sine_f, {"units": "Hz", "long_name": "sine frequency"}),
        }
        return with_members(StudyPlan("vibration", dims, coords, aux, valid, "step", "feq",
                                      (1, 1, k, 1, n_step), case_s), g.members)

    def case_inputs(self, p, idx):
        from sweep.waves import WaveSpec, load_wave

        ctx, g = p.context, p.context.grid
        c = {d: p.coords[d][i] for d, i in zip(p.dims, idx, strict=True)}
        khy = float(c["khy"])
        structure = dataclasses.replace(ctx.structure, feq=float(c["feq"]),
                                        khy="linear" if math.isinf(khy) else khy)
        amp = float(p.amplitude[idx[p.dims.index("wave")], idx[p.dims.index("step")]])
        wave = str(c["wave"])
        pert = member_perturbation(self.name, member_of(p, idx))
        if wave.startswith("sine-"):
            _, rec = sine_input(ctx, float(wave.removeprefix("sine-").removesuffix("Hz")), amp,
                                phase=pert.phase)
        else:
            rec = load_wave(WaveSpec(name=wave)).scaled(amp)
        duration = rec.duration if g.max_duration is None else min(rec.duration, g.max_duration)
        return dict(vehicle=ctx.vehicles[str(c["vehicle"])], wheel_rail=ctx.contact,
                    structure=structure, ground_acc=rec.acc, dt_input=rec.dt,
                    speed_m_s=float(g.speed_kmh) * KMH_TO_M_S, track=None,
                    t_end=capped_t_end(ctx, duration), **lateral_offset_arg(pert))


STUDY = VibrationStudy()

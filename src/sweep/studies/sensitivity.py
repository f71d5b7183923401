"""Issue 9 item 6: Morris screening of vehicle A's limits over its open parameters.

Cube (sample, target, step); the limit line is the ladder ``step``.

* ``sample``: the points of a Morris design (SALib ``sample.morris``, ``num_trajectories`` r
  trajectories of k + 1 points over k parameters, ``num_levels`` levels, ``seed``). The
  parameter values of every sample are aux coordinates ``param_<group>.<field>`` (sample) with
  their bounds in the attrs; ``trajectory`` (sample) carries the SALib settings.
* ``target``: the limit lines screened, ``sine-<f>Hz`` (tapered sine of the ``wave`` group's
  buffers on a linear structure of ``feq`` = 10 Hz at ``speed_kmh``, as the calibration subset
  of docs/validation-vehicle.md) and ``kink-<V>`` (single angle on a rigid track at
  ``speed_kmh``, as the differential study's ``single`` line).
* ``step``: a geometric ladder ``nominal x geomspace(ladder_low, ladder_high, steps)`` around
  each target's nominal limit (``amplitude(target, step)``: m/s^2 for a sine, rad for a kink).
  The ratio between steps (1.055 by default) is the resolution of every limit.

Defaults: vehicle A, 11 parameters over their published ranges (docs/references.md; see
docs/sensitivity.md), r = 8, 4 levels: 96 samples x 4 targets x 29 steps (adaptive search).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.metadata
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from models.params import ParameterError, Validated, quantity
from models.units import GAL_TO_M_S2, KMH_TO_M_S, MRAD_TO_RAD
from sweep.plan import PlanSettings, StudyPlan
from sweep.studies.base import (
    Study,
    capped_t_end,
    check_nonempty,
    check_vehicles,
    lines_per_chunk,
    list_field,
    sine_input,
    track_for,
)
from sweep.studies.differential import INPUT_DT, differential_duration
from sweep.studies.vibration import SPEED_MAX_KMH, sine_label

# Cost of one case [s], measured: the default grid (search=adaptive, 2 LocalCluster workers on
# this shared 2-core machine) ran 2,253 cases at 0.052-0.069 s per case (sines of 24 / 13 / 7.5 s,
# kink ~3.5 s at 260 km/h; a sample's first case also builds its contact table, ~0.1 s).
CASE_SECONDS = 0.07
GROUPS = ("vehicle", "contact")

# The open parameters and their ranges (docs/references.md §3, docs/sensitivity.md "Ranges").
DEFAULT_PARAMETERS: list[tuple[str, float, float]] = [
    ("vehicle.body_cg_height", 1.50, 1.80),   # assumed 1.7; ~1.59 derived from R8; +-0.1 m
    ("vehicle.body_ix", 8.456e4, 1.243e5),    # R8, R7
    ("vehicle.air_spring_ky", 1.79e5, 2.0e5),  # R7, R8 (A: 0.18 MN/m)
    ("vehicle.air_spring_kz", 2.0e5, 6.1e5),  # R8, R6, R2, R7 (secondary roll stiffness)
    ("vehicle.anti_roll_k", 0.0, 1.2e6),      # none (A) .. B/C's assumed bars
    ("vehicle.lateral_damper_c", 3.0e4, 5.48e4),  # R8, R7
    ("vehicle.yaw_damper_c", 1.4e5, 3.0e5),   # A's 200 kN s/m -30 % .. R8's 300
    ("vehicle.sec_lat_gap", 0.021, 0.039),    # assumed 30 mm +-30 %
    ("contact.rail_tilt_stiffness", 1.0e7, 1.0e8),  # assumed; plausible 10-100 MN/m
    ("contact.mu", 0.21, 0.39),               # assumed 0.3 +-30 %
    ("contact.flange_angle_deg", 60.0, 75.0),  # assumed 65; plausible range (ours)
]


def kink_label(speed_kmh: float) -> str:
    """Target label of the single-kink limit at ``speed_kmh`` [km/h]."""
    return f"kink-{speed_kmh:g}"


@dataclass(frozen=True)
class SensitivityGrid(Validated):
    """Schema of ``study.sensitivity`` (Morris screening, issue 9 item 6).

    Attributes
    ----------
    vehicle : str
        Vehicle option whose parameters are varied (``conf/vehicle``).
    speed_kmh : float
        Train speed of every target [km/h] (260).
    feq : float
        Natural frequency of the linear structure under the sines [Hz] (10: the calibration
        subset of docs/validation-vehicle.md).
    sine_frequencies : list of float
        Sine targets [Hz] (0.5, 1, 2).
    sine_nominal_gal : list of float
        Ladder centre of each sine target [gal] (the vehicle's limit at its own parameters).
    kink : bool
        Screen the single-kink limit at ``speed_kmh`` too.
    kink_nominal_mrad : float
        Ladder centre of the kink target [mrad].
    ladder_low, ladder_high : float
        Ladder ends as factors of the nominal [1].
    steps : int
        Ladder steps [1] (geometric; the step ratio is the resolution of a limit).
    run_out, settle_time : float
        Track after the kink [m] and extra simulated time [s] of a kink case (as
        ``study.differential``).
    parameters : list of str
        Parameters varied, ``vehicle.<field>`` or ``contact.<field>``.
    lower, upper : list of float
        Their ranges [SI units of each field], one pair per parameter.
    num_trajectories : int
        Morris trajectories r [1] (samples = r (k + 1)).
    num_levels : int
        Morris grid levels p [1] (even; the step is p / (2 (p - 1)) of each range).
    seed : int
        Seed of the Morris design [1].
    """

    _prefix = "study.sensitivity."

    vehicle: str = "A"
    speed_kmh: float = quantity(260.0, "km/h", 0.0, SPEED_MAX_KMH, lo_open=True,
                                doc="train speed")
    feq: float = quantity(10.0, "Hz", 0.0, 50.0, lo_open=True, doc="linear structure frequency")
    sine_frequencies: list[float] = quantity([0.5, 1.0, 2.0], "Hz", 0.05, 20.0,
                                             doc="sine targets")
    sine_nominal_gal: list[float] = quantity([240.0, 420.0, 650.0], "gal", 0.0, 1e5,
                                             lo_open=True, doc="sine ladder centres")
    kink: bool = True
    kink_nominal_mrad: float = quantity(22.0, "mrad", 0.0, 100.0, lo_open=True,
                                        doc="kink ladder centre")
    ladder_low: float = quantity(0.4, "1", 0.0, 1.0, lo_open=True, doc="ladder bottom factor")
    ladder_high: float = quantity(1.8, "1", 1.0, 100.0, doc="ladder top factor")
    steps: int = quantity(29, "1", 2, 1000, doc="ladder steps")
    run_out: float = quantity(50.0, "m", 0.0, 10000.0, doc="track after the kink")
    settle_time: float = quantity(1.0, "s", 0.0, 600.0, doc="time after the run-out")
    parameters: list[str] = list_field([p for p, _, _ in DEFAULT_PARAMETERS])
    lower: list[float] = list_field([lo for _, lo, _ in DEFAULT_PARAMETERS])
    upper: list[float] = list_field([hi for _, _, hi in DEFAULT_PARAMETERS])
    num_trajectories: int = quantity(8, "1", 2, 1000, doc="Morris trajectories r")
    num_levels: int = quantity(4, "1", 2, 100, doc="Morris levels p")
    seed: int = quantity(9, "1", 0, 2**31 - 1, doc="seed of the Morris design")

    def _check(self) -> None:
        super()._check()
        if len(self.sine_nominal_gal) != len(self.sine_frequencies):
            self.fail("sine_nominal_gal", list(self.sine_nominal_gal),
                      f"needs one value per sine frequency ({len(self.sine_frequencies)}) [gal]")
        if not (len(self.lower) == len(self.upper) == len(self.parameters)):
            self.fail("lower", list(self.lower), f"lower ({len(self.lower)}) and upper "
                      f"({len(self.upper)}) need one value per parameter "
                      f"({len(self.parameters)})")
        if len(set(self.parameters)) != len(self.parameters):
            self.fail("parameters", list(self.parameters), "duplicate parameters")
        for name, lo, hi in zip(self.parameters, self.lower, self.upper, strict=True):
            group, _, fname = str(name).partition(".")
            if group not in GROUPS or not fname:
                self.fail("parameters", name, "write vehicle.<field> or contact.<field>")
            if not (math.isfinite(float(lo)) and math.isfinite(float(hi)) and lo < hi):
                self.fail("upper", hi, f"{name}: the range must be finite with lower={lo} < "
                          f"upper={hi}")
        if self.num_levels % 2:
            self.fail("num_levels", self.num_levels, "must be even (Morris levels, e.g. 4)")
        if not self.sine_frequencies and not self.kink:
            self.fail("sine_frequencies", [], "no target (and kink=false)")

    def ladder(self) -> np.ndarray:
        """Ladder factors [1] (geometric, ``ladder_low`` .. ``ladder_high``)."""
        return np.geomspace(self.ladder_low, self.ladder_high, self.steps)

    def targets(self) -> list[tuple[str, str, float, float]]:
        """(label, kind, sine frequency [Hz] or NaN, nominal [SI: m/s^2 or rad]) per target."""
        out = [(sine_label(f), "sine", float(f), float(a) * GAL_TO_M_S2)
               for f, a in zip(self.sine_frequencies, self.sine_nominal_gal, strict=True)]
        if self.kink:
            out.append((kink_label(self.speed_kmh), "kink", math.nan,
                        float(self.kink_nominal_mrad) * MRAD_TO_RAD))
        return out

    def problem(self) -> dict:
        """The SALib problem dict (names, bounds)."""
        return {"num_vars": len(self.parameters), "names": list(self.parameters),
                "bounds": [[float(lo), float(hi)]
                           for lo, hi in zip(self.lower, self.upper, strict=True)]}


@functools.lru_cache(maxsize=8)
def _morris(names: tuple, bounds: tuple, r: int, levels: int, seed: int) -> np.ndarray:
    from SALib.sample import morris

    problem = {"num_vars": len(names), "names": list(names), "bounds": [list(b) for b in bounds]}
    x = morris.sample(problem, int(r), num_levels=int(levels), seed=int(seed))
    x.setflags(write=False)
    return x


def morris_plan(g: SensitivityGrid) -> np.ndarray:
    """The Morris sample matrix of ``g`` [SI units of each parameter], shape (r (k + 1), k).

    ``SALib.sample.morris.sample(g.problem(), g.num_trajectories, num_levels=g.num_levels,
    seed=g.seed)`` (cached, read-only). SALib >= 1.6 draws from ``default_rng(seed)``; the
    design of a seed may differ between SALib versions (``trajectory`` attrs record it).
    """
    p = g.problem()
    return _morris(tuple(p["names"]), tuple(tuple(b) for b in p["bounds"]),
                   int(g.num_trajectories), int(g.num_levels), int(g.seed))


def _field_meta(group: str, name: str) -> dict:
    from models.vehicle import VehicleParams
    from models.wheel_rail import WheelRailParams

    cls = VehicleParams if group == "vehicle" else WheelRailParams
    fields = {f.name: f for f in dataclasses.fields(cls)}
    if name not in fields:
        raise ParameterError(f"study.sensitivity.parameters: {group}.{name} is not a field of "
                             f"{group}; valid fields are {', '.join(fields)}")
    return dict(fields[name].metadata)


def sample_params(vehicle: Any, contact: Any, g: SensitivityGrid, sample: int) -> tuple:
    """(VehicleParams, WheelRailParams) of Morris point ``sample`` (validated)."""
    x = morris_plan(g)[int(sample)]
    changes: dict[str, dict] = {"vehicle": {}, "contact": {}}
    for name, value in zip(g.parameters, x, strict=True):
        group, _, fname = name.partition(".")
        changes[group][fname] = float(value)
    return (dataclasses.replace(vehicle, **changes["vehicle"]),
            dataclasses.replace(contact, **changes["contact"]))


class SensitivityStudy(Study):
    """Morris screening of the sine and kink limits over a vehicle's open parameters."""

    name = "sensitivity"
    grid_schema = SensitivityGrid
    title = "Morris screening of the open vehicle parameters (issue 9)"

    def vehicles(self, grid: SensitivityGrid) -> set[str]:
        return {grid.vehicle}

    def check(self, grid: SensitivityGrid, cfg: Any) -> None:
        """Every parameter is a field; both ends of every range are valid parameter values."""
        base = {"vehicle": cfg.vehicle, "contact": cfg.contact}
        for name, lo, hi in zip(grid.parameters, grid.lower, grid.upper, strict=True):
            group, _, fname = name.partition(".")
            _field_meta(group, fname)
            for v in (lo, hi):
                try:
                    dataclasses.replace(base[group], **{fname: float(v)})
                except ParameterError as exc:
                    raise ParameterError(f"study.sensitivity: {name} range [{lo}, {hi}]: "
                                         f"{exc}") from None

    def plan(self, g: SensitivityGrid, settings: PlanSettings) -> StudyPlan:
        check_nonempty(g, ["parameters"])
        check_vehicles(g._prefix + "vehicle", [g.vehicle], settings.known_vehicles)
        x = morris_plan(g)
        n, k = x.shape
        targets = g.targets()
        factors = g.ladder()
        amp = np.array([nom * factors for _, _, _, nom in targets])
        dims = ("sample", "target", "step")
        coords = {"sample": np.arange(n), "target": np.array([t[0] for t in targets], dtype=str),
                  "step": np.arange(g.steps)}
        valid = np.ones((n, len(targets), g.steps), bool)
        aux: dict[str, tuple] = {
            "amplitude": (("target", "step"), amp,
                          {"units": "m/s^2 (sine) or rad (kink)",
                           "long_name": "ladder value: sine amplitude or kink angle"}),
            "ladder_factor": (("step",), factors,
                              {"units": "1", "long_name": "ladder value / target nominal"}),
            "target_kind": (("target",), np.array([t[1] for t in targets], dtype=str),
                            {"units": "1", "long_name": "sine or kink"}),
            "sine_frequency": (("target",), np.array([t[2] for t in targets]),
                               {"units": "Hz", "long_name": "sine frequency"}),
            "target_nominal": (("target",), np.array([t[3] for t in targets]),
                               {"units": "m/s^2 (sine) or rad (kink)",
                                "long_name": "ladder centre (nominal limit)"}),
            "trajectory": (("sample",), np.arange(n) // (k + 1),
                           {"units": "1", "long_name": "Morris trajectory",
                            "num_trajectories": int(g.num_trajectories),
                            "num_levels": int(g.num_levels), "seed": int(g.seed),
                            "vehicle": str(g.vehicle), "parameters": list(g.parameters),
                            "salib_version": importlib.metadata.version("SALib")}),
        }
        for j, name in enumerate(g.parameters):
            group, _, fname = name.partition(".")
            meta = _field_meta(group, fname)
            aux[f"param_{name}"] = (("sample",), np.array(x[:, j]),
                                    {"units": meta.get("unit", ""),
                                     "long_name": meta.get("doc", name),
                                     "lower": float(g.lower[j]), "upper": float(g.upper[j])})
        lines = lines_per_chunk(n, g.steps, CASE_SECONDS)
        return StudyPlan("sensitivity", dims, coords, aux, valid, "step", "sample",
                         (lines, 1, g.steps), CASE_SECONDS)

    def case_inputs(self, p, idx):
        ctx, g = p.context, p.context.grid
        c = {d: p.coords[d][i] for d, i in zip(p.dims, idx, strict=True)}
        vehicle, contact = sample_params(ctx.vehicles[g.vehicle], ctx.contact, g,
                                         int(c["sample"]))
        value = float(p.amplitude[idx[p.dims.index("target")], idx[p.dims.index("step")]])
        label = str(c["target"])
        v = float(g.speed_kmh) * KMH_TO_M_S
        if label.startswith("sine-"):
            _, rec = sine_input(ctx, float(label.removeprefix("sine-").removesuffix("Hz")), value)
            structure = dataclasses.replace(ctx.structure, feq=float(g.feq), khy="linear")
            return dict(vehicle=vehicle, wheel_rail=contact, structure=structure,
                        ground_acc=rec.acc, dt_input=rec.dt, speed_m_s=v, track=None,
                        t_end=capped_t_end(ctx, rec.duration))
        track = track_for(ctx, "single", value)
        lead = ctx.lead_axle[g.vehicle]
        t = differential_duration(g, v, "single", float(track.span),
                                  float(track.boundary_position) - lead)
        n = int(math.ceil(t / INPUT_DT)) + 1
        return dict(vehicle=vehicle, wheel_rail=contact, structure=None, ground_acc=np.zeros(n),
                    dt_input=INPUT_DT, speed_m_s=v, track=track,
                    t_end=capped_t_end(ctx, (n - 1) * INPUT_DT))


STUDY = SensitivityStudy()

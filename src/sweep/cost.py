"""The measured cost model behind ``railsweep plan``: what a sweep will take on this machine.

A store's chunk layout is fixed by the nominal per-case costs of :mod:`sweep.plan`
(:data:`~sweep.plan.COST_PER_SIM_SECOND` times a case's planned simulated time, the
:attr:`~sweep.plan.StudyPlan.case_seconds` of a plan). Those constants stay put on purpose: a
store must have the same chunks on every machine, so that it resumes anywhere. They are not a
time estimate. This module turns them into one, from measurements:

``time_factor``
    measured mean wall time of a case / its nominal ``case_seconds``, per study and search.
    It carries the machine's speed, the physics of the day and the share of cases that derail
    and stop early.
``cases_per_line``
    cases simulated per limit line of the blocks run, for ``search=adaptive``
    (:mod:`sweep.engine.search`: about ``ADAPTIVE_MARGIN + 1`` plus the gallop, nearly
    independent of the ladder's length, so a figure measured on the quick preset's ladders
    carries to the paper's). ``search=grid`` runs every case.
``parallel_efficiency``, ``startup_s``, ``analysis_s``
    summed case time / (sweep wall time x workers), the seconds before the first batch
    (composing, opening stores, starting the cluster, compiling or loading the kernels; kept
    apart for a cold and a warm Numba cache, :func:`kernels_cached`) and the analysis of the
    run's preset.

Every ``railsweep run`` that simulates at least :data:`MIN_CASES` cases writes its figures into
a per-machine record (:func:`record_path`; one entry per machine label, study and search), and
``railsweep plan`` reads them (:func:`estimate`). Physics choices that change the kernel's
cost (:data:`COST_KEYS`, e.g. ``vehicle.axle_spin=inertial``) keep entries of their own
(:func:`cost_class`); the defaults' entries are keyed as before. A machine without a record gets the
reference machine's figures (:data:`REFERENCE`, measured by the runs named there), and the plan
says so.

Examples
--------
>>> fig = CostFigure(time_factor=5.0, cases_per_line=6.5)
>>> round(fig.case_time(0.04), 3), fig.simulated(n_cases=2100, n_lines=100)
(0.2, 650.0)
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import math
import os
import platform
from dataclasses import asdict, dataclass
from pathlib import Path

RECORD_FORMAT = 1
MIN_CASES = 50  # a run that simulates fewer cases measures start-up more than cases

__all__ = ["CostFigure", "Estimate", "estimate", "machine_label", "record_path", "record_run"]


@dataclass(frozen=True)
class CostFigure:
    """Measured cost of one study under one search, on one machine.

    Attributes
    ----------
    time_factor : float
        Mean wall time of a simulated case over its nominal ``case_seconds`` [1].
    cases_per_line : float or None
        Cases simulated per limit line (``search=adaptive``); None: every case (grid).
    cases : int
        Cases the figure was measured on.
    models : str
        ``models`` source hash of the code that ran them.
    measured : str
        When (ISO date) and by what (preset), for the plan's output.
    """

    time_factor: float
    cases_per_line: float | None = None
    cases: int = 0
    models: str = ""
    measured: str = ""

    def case_time(self, nominal: float) -> float:
        """Predicted wall time of one simulated case [s] from its nominal cost [s]."""
        return self.time_factor * nominal

    def simulated(self, n_cases: int, n_lines: int) -> float:
        """Predicted number of simulated cases of a grid of ``n_cases`` cases on ``n_lines``
        limit lines."""
        if self.cases_per_line is None:
            return float(n_cases)
        return min(float(n_cases), self.cases_per_line * n_lines)


# The reference machine: AMD EPYC, 2 cores (Numba target znver3), Python 3.11, LocalCluster of 2
# workers, default creep law. time_factor = summed case wall_time / (cases x case_seconds).
# grid: the README's `railsweep run` (quick preset) in a fresh virtual environment, 2026-12-17.
# adaptive: the paper-scale stores (results/paper, `workflows/reproduce_paper.py`, 2026-12-17,
# models e7352cc3; the shipped physics is the same, bit for bit); cases_per_line = cases run /
# limit lines (8,470 / 1,260; 4,625 / 840; 23,471 / 5,670).
REFERENCE_LABEL = "reference machine (AMD EPYC, 2 cores, znver3; docs/performance.md)"
REFERENCE: dict[tuple[str, str], CostFigure] = {
    ("vibration", "grid"): CostFigure(5.592, None, 1584, "bc8ce393",
                                      "fresh-venv quick run, 2026-12-17"),
    ("differential", "grid"): CostFigure(4.271, None, 1134, "bc8ce393",
                                         "fresh-venv quick run, 2026-12-17"),
    ("coupled", "grid"): CostFigure(4.342, None, 2520, "bc8ce393", "fresh-venv quick run, 2026-12-17"),
    ("vibration", "adaptive"): CostFigure(7.477, 6.722, 8470, "e7352cc3", "paper stores, 2026-12-17"),
    ("differential", "adaptive"): CostFigure(7.115, 5.506, 4625, "e7352cc3",
                                             "paper stores, 2026-12-17"),
    ("coupled", "adaptive"): CostFigure(11.40, 4.140, 23471, "e7352cc3", "paper stores, 2026-12-17"),
}
# that fresh run: parallel efficiency (summed case time / (sweep wall x 2 workers)), start-up with
# a cold Numba cache (a machine without a record has not compiled yet: 46 s; 12 s warm) and the
# analysis; paper analysis from docs/reproduction/report.md (45.3 s)
REFERENCE_RUN = {"parallel_efficiency": 0.993, "startup_s": {"cold": 46.0, "warm": 12.1},
                 "analysis_s": {"quick": 9.5, "paper": 45.3}}


# physics choices that change the kernel's cost per simulated second by more than the noise
# (docs/performance.md: the creep law 2.7x, the axle spin 1.4-1.7x, the damper law); a run
# with other than their default values keeps figures of its own
COST_KEYS: tuple[tuple[str, str], ...] = (("vehicle", "axle_spin"), ("contact", "creep_law"),
                                          ("contact", "creep_table"), ("vehicle", "damper_model"))


def cost_class(cfg) -> str:
    """The :data:`COST_KEYS` of ``cfg`` (a composed config) that differ from their defaults,
    as ``"group.key=value"`` joined by commas; ``""`` with the defaults.

    Examples
    --------
    >>> from sweep.config import compose
    >>> cost_class(compose([])), cost_class(compose(["vehicle.axle_spin=inertial"]))
    ('', 'vehicle.axle_spin=inertial')
    """
    parts = []
    for group, key in COST_KEYS:
        params = getattr(cfg, group)
        value = getattr(params, key)
        if value != {f.name: f.default for f in dataclasses.fields(params)}[key]:
            parts.append(f"{group}.{key}={value}")
    return ",".join(parts)


def _entry_key(study: str, search: str, physics: str) -> str:
    return f"{study}/{search}" + (f"/{physics}" if physics else "")


def kernels_cached() -> bool:
    """Whether this code version's time loop is already compiled here (the Numba cache folder of
    :func:`models._jit.cache_dir` holds its index file): a run then starts in seconds, not a
    minute."""
    from models._jit import cache_dir

    try:
        return any(Path(cache_dir()).rglob("simulate._run-*.nbi"))
    except OSError:
        return False


def record_path() -> Path:
    """The per-machine record: ``$RAILSWEEP_COST_FILE``, else ``~/.cache/railsweep/cost.json``."""
    env = os.environ.get("RAILSWEEP_COST_FILE")
    return Path(env) if env else Path.home() / ".cache" / "railsweep" / "cost.json"


def _shown(path: Path) -> str:
    """``path`` for printing: under the home folder as ``~/...`` (no user's folder in a report)."""
    try:
        return "~/" + path.resolve().relative_to(Path.home().resolve()).as_posix()
    except ValueError:
        return str(path)


def machine_label() -> str:
    """This machine: host name, core count and the Numba CPU target (``"vm 2c znver3 #1a2b"``)."""
    from models._jit import compile_target, compile_target_label

    return f"{platform.node() or '?'} {os.cpu_count() or 0}c {compile_target_label(compile_target())}"


def _load() -> dict:
    path = record_path()
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return {"format": RECORD_FORMAT, "machines": {}}
    if not isinstance(data, dict) or data.get("format") != RECORD_FORMAT:
        return {"format": RECORD_FORMAT, "machines": {}}
    data.setdefault("machines", {})
    return data


def record_run(studies: dict[str, dict], search: str, preset: str, workers: int,
               sweep_wall_s: float, startup_s: float, analysis_s: float | None,
               models: str, warm: bool = True, physics: str = "") -> Path | None:
    """Write one run's measured figures into this machine's record.

    Parameters
    ----------
    studies : dict
        Study name -> ``{"cases": simulated cases, "case_time": their summed wall time [s],
        "nominal": their summed nominal case_seconds [s], "lines": limit lines of the blocks
        run}``.
    search, preset : str
        The run's search and preset.
    workers : int
        Workers of the backend.
    sweep_wall_s : float
        Wall time of the dispatch phase [s].
    startup_s : float
        Seconds from the start of the command to the first dispatch [s].
    warm : bool
        Whether the kernels were compiled before the run started (:func:`kernels_cached`).
    analysis_s : float or None
        Seconds of the analysis step, None when it did not run.
    models : str
        The models source hash.
    physics : str
        :func:`cost_class` of the run's config (``""``: the default physics).

    Returns
    -------
    Path or None
        The record written, or None when the run simulated fewer than :data:`MIN_CASES` cases
        (or the record cannot be written: a plan is no reason to fail a run).
    """
    n = sum(s["cases"] for s in studies.values())
    if n < MIN_CASES or sweep_wall_s <= 0.0:
        return None
    data = _load()
    entry = data["machines"].setdefault(machine_label(), {})
    today = _dt.date.today().isoformat()
    for name, s in studies.items():
        if s["cases"] <= 0 or s["nominal"] <= 0.0:
            continue
        per_line = s["cases"] / s["lines"] if search != "grid" and s["lines"] else None
        entry[_entry_key(name, search, physics)] = asdict(CostFigure(
            time_factor=s["case_time"] / s["nominal"], cases_per_line=per_line,
            cases=int(s["cases"]), models=models, measured=f"{preset} preset run, {today}"))
    total = sum(s["case_time"] for s in studies.values())
    run = entry.setdefault("_run", {"analysis_s": {}})
    run["parallel_efficiency"] = min(1.0, total / (sweep_wall_s * max(workers, 1)))
    if not isinstance(run.get("startup_s"), dict):
        run["startup_s"] = {}
    run["startup_s"]["warm" if warm else "cold"] = startup_s
    if analysis_s is not None:
        run.setdefault("analysis_s", {})[preset] = analysis_s
    path = record_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1, sort_keys=True))
        os.replace(tmp, path)
    except OSError:
        return None
    return path


@dataclass(frozen=True)
class Estimate:
    """What a plan will take: per study and in total.

    Attributes
    ----------
    studies : dict
        Study name -> ``{"cases": predicted simulated cases, "core_s": their core-seconds,
        "source": where the figure comes from}``.
    workers : int
        Workers assumed.
    parallel_efficiency : float
        Summed case time over (sweep wall x workers) [1].
    startup_s, analysis_s : float
        Fixed parts of the wall time [s].
    source : str
        The machine whose figures were used.
    """

    studies: dict
    workers: int
    parallel_efficiency: float
    startup_s: float
    analysis_s: float
    source: str

    @property
    def core_seconds(self) -> float:
        """Predicted summed case time [core-s]."""
        return sum(s["core_s"] for s in self.studies.values())

    @property
    def wall_seconds(self) -> float:
        """Predicted wall time of the whole command [s]."""
        return (self.startup_s + self.core_seconds / (self.workers * self.parallel_efficiency)
                + self.analysis_s)

    def describe(self) -> str:
        """The plan's lines about time."""
        out = [f"{'time':<13}~{self.wall_seconds / 60:.3g} min wall on {self.workers} worker(s) "
               f"(~{self.core_seconds / 3600:.3g} core-h of cases, parallel efficiency "
               f"{self.parallel_efficiency:.2f}, start-up {self.startup_s:.0f} s, analysis "
               f"{self.analysis_s:.0f} s)", f"{'cost model':<13}{self.source}"]
        for name, s in self.studies.items():
            out.append(f"{'':13}{name}: ~{s['cases']:,.0f} cases simulated, "
                       f"~{s['core_s'] / 3600:.3g} core-h ({s['source']})")
        return "\n".join(out)


def estimate(plan, workers: int | None = None, physics: str = "") -> Estimate:
    """Predict the wall time of ``plan`` (a :class:`sweep.plan.Plan`) on this machine.

    Parameters
    ----------
    plan : sweep.plan.Plan
        The plan (its studies' ``n_cases`` and nominal ``case_seconds``, its ``search``).
    workers : int, optional
        Workers of the backend (default: the number of cores).
    physics : str
        :func:`cost_class` of the config to run. Without figures of its own on this machine
        the default physics' figures are used, and the source says so.

    Returns
    -------
    Estimate
    """
    workers = int(workers or os.cpu_count() or 1)
    label = machine_label()
    mine = _load()["machines"].get(label, {})
    here = f"measured on this machine ({label}) by its railsweep runs, {_shown(record_path())}"
    studies, used_ref = {}, False
    for name, sp in plan.studies.items():
        raw = mine.get(_entry_key(name, plan.search, physics))
        note = ""
        if physics and raw is None:  # not measured with these choices: the defaults' figure
            raw, note = mine.get(_entry_key(name, plan.search, "")), f" (not measured with {physics})"
        try:
            fig = CostFigure(**raw) if isinstance(raw, dict) else None
        except TypeError:  # an entry of another record layout: as if not measured
            fig = None
        if fig is not None:
            src = f"this machine, {fig.measured}, {fig.cases:,} cases{note}"
        elif (name, plan.search) in REFERENCE:
            fig, used_ref = REFERENCE[(name, plan.search)], True
            src = f"reference machine, {fig.measured}"
        else:  # a study the reference runs do not cover (line, sensitivity)
            fig, used_ref = CostFigure(REFERENCE[("vibration", "grid")].time_factor), True
            src = "not measured: the vibration study's time factor"
        n = fig.simulated(sp.n_cases, sp.n_lines)
        studies[name] = {"cases": n, "core_s": n * fig.case_time(sp.case_seconds),
                         "source": src}
    run = mine.get("_run") or REFERENCE_RUN
    analysis = run.get("analysis_s", {}).get(plan.preset,
                                             REFERENCE_RUN["analysis_s"].get(plan.preset, 0.0))
    source = here if not used_ref else (REFERENCE_LABEL if not mine else
                                        f"{here}; the rest from the {REFERENCE_LABEL}")
    eff = run.get("parallel_efficiency", REFERENCE_RUN["parallel_efficiency"])
    state = "warm" if kernels_cached() else "cold"
    starts = run.get("startup_s")
    starts = starts if isinstance(starts, dict) else {}
    startup = starts.get(state, REFERENCE_RUN["startup_s"][state])
    return Estimate(studies, workers, eff if math.isfinite(eff) and eff > 0 else 1.0,
                    float(startup), float(analysis), source)

"""Study grids (paper Table 1) -> :class:`sweep.plan.Plan`: dims, coordinates, counts, batches.

Pure: no I/O, no simulation. ``railsweep plan`` prints what :func:`plan` returns. Each study's
grid schema, cube and case inputs live in its own module of :mod:`sweep.studies`; this module
assembles the ``study`` and ``preset`` config groups and the plan of all selected studies.

Config groups (see ``conf/study`` and ``conf/preset``):

* ``study`` (:class:`StudySpec`) holds the grids of all registered studies and ``names``, the
  studies to run. ``conf/study/<name>.yaml`` spells out the full paper Table 1 axes of one
  study; ``conf/study/all.yaml`` merges them.
* ``preset`` (:class:`PresetSpec`) is a ``# @package _global_`` overlay applied *after* the
  study: ``paper`` keeps Table 1, ``quick`` and ``smoke`` shrink the axes. Command-line
  overrides (``study.vibration.feq=[1.0,2.0]``) come last and win.

Every study is a set of *limit lines* along one dimension (``line_dim``). A store chunk holds
whole lines, ``lines_per_chunk`` of them along ``batch_dim``; one batch is one chunk, so a
finished batch always completes whole chunks and a line is never split between workers.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from models.params import ParameterError, Validated
from sweep import studies
from sweep.plan import Plan, PlanSettings

SEARCHES: tuple[str, ...] = ("grid", "adaptive")
STUDIES: tuple[str, ...] = studies.names()


def _check_names(self) -> None:
    Validated._check(self)
    for n in self.names:
        if n not in STUDIES:
            self.fail("names", list(self.names),
                      f"unknown study {n!r}; valid studies are {', '.join(STUDIES)}")
    if not self.names:
        self.fail("names", [], "no study selected")


def _study_spec() -> type:
    fields: list = [("names", list[str], field(default_factory=lambda: list(STUDIES)))]
    for name, st in studies.registry().items():
        fields.append((name, st.grid_schema, field(default_factory=st.grid_schema)))
    doc = ("Schema of the ``study`` group: the grids of every registered study "
           f"({', '.join(STUDIES)}) and ``names``, the studies to run.")
    return dataclasses.make_dataclass(
        "StudySpec", fields, bases=(Validated,), frozen=True,
        namespace={"_prefix": "study.", "_check": _check_names, "__doc__": doc,
                   "__module__": __name__})


StudySpec = _study_spec()


@dataclass(frozen=True)
class PresetSpec:
    """Schema of the ``preset`` group (an overlay on the study grids).

    Attributes
    ----------
    name : str
        Preset name; the default output folder is ``results/<name>``.
    description : str
        One line for ``railsweep plan``.
    """

    name: str = "paper"
    description: str = ""


def plan(study: Any, search: str = "grid", preset: str = "paper",
         known_vehicles: list[str] | None = None, default_span: float = 10.0,
         boundary: float = 100.0) -> Plan:
    """Turn the study grids into a :class:`Plan` (pure).

    Parameters
    ----------
    study : StudySpec
        The grids and the studies to run.
    search : str
        ``'grid'`` or ``'adaptive'``.
    preset : str
        Preset name (for display).
    known_vehicles : list of str, optional
        Valid vehicle options; unknown vehicles in a grid are refused.
    default_span : float
        Span of a shape label without one [m] (the ``track.span`` default).
    boundary : float
        Position of the first kink [m] (``track.boundary_position``).

    Raises
    ------
    ParameterError
        One line naming the key: empty axis, unknown vehicle, bad shape, unknown search.
    """
    if search not in SEARCHES:
        raise ParameterError(f"search={search!r}: unknown search; valid values are "
                             f"{', '.join(SEARCHES)}")
    settings = PlanSettings(known_vehicles=known_vehicles, default_span=float(default_span),
                            boundary=float(boundary))
    out = {name: studies.get(name).plan(getattr(study, name), settings) for name in study.names}
    return Plan(out, search, preset)


def replace_grid(study: Any, name: str, **changes: Any) -> Any:
    """A copy of ``study`` with fields of one grid changed (for tests and notebooks)."""
    grid = dataclasses.replace(getattr(study, name), **changes)
    return dataclasses.replace(study, **{name: grid})

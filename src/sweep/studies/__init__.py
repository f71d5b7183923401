"""The study registry: one module per study, found by discovery.

Every module of this package that defines ``STUDY`` (an instance of
:class:`sweep.studies.base.Study`) is a study: the paper's ``vibration`` (§3.1),
``differential`` (§3.2) and ``coupled`` (§3.3), and ``sensitivity`` (Morris screening) and
``line`` (the running check of a line section). The ``study`` config group's schema
(:class:`sweep.studies.grid.StudySpec`, in :mod:`sweep.studies.grid` with the ``preset``
schema and :func:`~sweep.studies.grid.plan`) gets one field per registered study, with the study's
``grid_schema``; ``conf/study/<name>.yaml`` holds its Table 1 axes.

To add a study: write ``sweep/studies/<name>.py`` with a grid schema and a ``Study`` subclass
(plan, vehicles, case inputs), set ``STUDY = MyStudy()``, and add ``conf/study/<name>.yaml``.
The stores, dispatch, search, resume and ``railsweep plan/run`` need no change.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from sweep.studies.base import Study

__all__ = ["Study", "get", "names", "registry"]

# modules of this package that are not studies
_NOT_STUDIES = ("base", "grid")

# the paper's order first; any other study module follows alphabetically
_ORDER = ("vibration", "differential", "coupled")


@functools.cache
def registry() -> dict[str, Study]:
    """Name -> study, for every module of this package that defines ``STUDY``."""
    found: dict[str, Study] = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_") or info.name in _NOT_STUDIES:
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        study = getattr(module, "STUDY", None)
        if isinstance(study, Study):
            if study.name in found:
                raise RuntimeError(f"two study modules define the study {study.name!r}")
            found[study.name] = study
    order = [n for n in _ORDER if n in found] + sorted(n for n in found if n not in _ORDER)
    return {n: found[n] for n in order}


def names() -> tuple[str, ...]:
    """Registered study names, in the paper's order."""
    return tuple(registry())


def get(name: str) -> Study:
    """The study called ``name`` (KeyError with the valid names otherwise)."""
    reg = registry()
    if name not in reg:
        raise KeyError(f"unknown study {name!r}; valid studies are {', '.join(reg)}")
    return reg[name]

"""Parameter machinery shared by every physics component.

Parameters are frozen dataclasses. Each numeric field carries its unit, valid range, a short
description and its source in the field metadata (see :func:`quantity`). ``__post_init__``
checks every range and raises :class:`ParameterError`, whose message is one line naming the
field, the value, the unit and the valid range. The same classes are registered as Hydra
structured-config schemas by :mod:`sweep.config`, so a bad YAML fails at compose time.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import field
from typing import Any


class ParameterError(ValueError):
    """A parameter is outside its valid range; the message is a single line.

    Examples
    --------
    >>> from models.structure import StructureParams
    >>> try:
    ...     StructureParams(feq=-1.0)
    ... except ParameterError as exc:
    ...     print(exc)
    structure.feq=-1.0 Hz is out of range; valid range is (0, 20] Hz
    """


def quantity(
    default: Any,
    unit: str,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    hi_open: bool = False,
    doc: str = "",
    source: str = "",
) -> Any:
    """A dataclass field with a unit, a valid range ``[lo, hi]`` and provenance.

    Parameters
    ----------
    default
        Default value, in ``unit``.
    unit
        SI unit string, e.g. ``"m"``, ``"kg/m"``, ``"Hz"``, ``"1"`` for dimensionless.
    lo, hi
        Valid range; ``None`` means unbounded on that side.
    lo_open, hi_open
        Whether the bound itself is excluded.
    doc
        One-line description.
    source
        Where the default comes from: a citation (a reference id ``[Rn]`` of
        ``docs/references.bib``) or a label (``"assumed"``, ``"derived: ..."``,
        ``"numerical choice"``, ``"calibrated"``); ``tests/test_references.py`` checks it.

    Examples
    --------
    >>> import dataclasses
    >>> @dataclasses.dataclass(frozen=True)
    ... class Spring(Validated):
    ...     k: float = quantity(1e6, "N/m", 0.0, None, lo_open=True, doc="stiffness",
    ...                         source="assumed")
    >>> meta = dataclasses.fields(Spring)[0].metadata
    >>> meta["unit"], meta["source"], range_text(meta)
    ('N/m', 'assumed', '(0, inf) N/m')
    """
    meta = {
        "unit": unit,
        "lo": lo,
        "hi": hi,
        "lo_open": lo_open,
        "hi_open": hi_open,
        "doc": doc,
        "source": source,
    }
    if isinstance(default, list | dict):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def range_text(meta: dict) -> str:
    """Human text for a field's valid range, e.g. ``(0, 50] Hz``.

    Examples
    --------
    >>> range_text({"unit": "Hz", "lo": 0.0, "hi": 50.0, "lo_open": True})
    '(0, 50] Hz'
    >>> range_text({"unit": "m"})
    '(-inf, inf) m'
    """
    lo, hi = meta.get("lo"), meta.get("hi")
    left = "(" if (lo is None or meta.get("lo_open")) else "["
    right = ")" if (hi is None or meta.get("hi_open")) else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}{right} {meta.get('unit', '')}".rstrip()


def check_value(name: str, value: Any, meta: dict, prefix: str = "") -> None:
    """Raise :class:`ParameterError` unless ``value`` is a finite number inside ``meta``'s range.

    Examples
    --------
    >>> meta = {"unit": "1", "lo": 0.0, "hi": 1.0}
    >>> check_value("mu", 0.3, meta, "contact.")  # inside: returns None
    >>> try:
    ...     check_value("mu", float("nan"), meta, "contact.")
    ... except ParameterError as exc:
    ...     print(exc)
    contact.mu=nan 1 is out of range; valid range is [0, 1] 1
    """
    key = f"{prefix}{name}"
    unit = meta.get("unit", "")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{key}={value!r} is not a number; expected a value in {range_text(meta)}"
        ) from None
    lo, hi = meta.get("lo"), meta.get("hi")
    bad = not math.isfinite(x)
    if lo is not None:
        bad |= x <= lo if meta.get("lo_open") else x < lo
    if hi is not None:
        bad |= x >= hi if meta.get("hi_open") else x > hi
    if bad:
        raise ParameterError(f"{key}={value!r} {unit} is out of range; valid range is {range_text(meta)}")


class Validated:
    """Mixin: range-check every :func:`quantity` field after construction.

    Subclasses may override :meth:`_check` for cross-field rules (call ``super()._check()``).
    The class attribute ``_prefix`` names the config group in error messages (``structure.``).

    Examples
    --------
    >>> import dataclasses
    >>> @dataclasses.dataclass(frozen=True)
    ... class Damper(Validated):
    ...     _prefix = "damper."
    ...     c: float = quantity(1e4, "N*s/m", 0.0, 1e7, doc="damping", source="assumed")
    >>> Damper().c
    10000.0
    >>> try:
    ...     Damper(c=-1.0)
    ... except ParameterError as exc:
    ...     print(exc)
    damper.c=-1.0 N*s/m is out of range; valid range is [0, 1e+07] N*s/m
    >>> [row["name"] for row in Damper.describe()]
    ['c']
    """

    _prefix: str = ""

    def __post_init__(self) -> None:
        self._check()

    def _check(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            meta = f.metadata
            if "unit" not in meta or (meta.get("lo") is None and meta.get("hi") is None):
                continue
            value = getattr(self, f.name)
            if isinstance(value, list | tuple):
                for v in value:
                    check_value(f.name, v, meta, self._prefix)
            elif value is not None and not isinstance(value, str):
                check_value(f.name, value, meta, self._prefix)

    def fail(self, name: str, value: Any, why: str) -> None:
        """Raise a one-line :class:`ParameterError` for a cross-field rule."""
        raise ParameterError(f"{self._prefix}{name}={value!r}: {why}")

    @classmethod
    def describe(cls) -> list[dict]:
        """Rows of (name, default, unit, range, doc, source) for docs and calibration tables."""
        rows = []
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            m = f.metadata
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()  # type: ignore[misc]
            rows.append(
                {
                    "name": f.name,
                    "default": default,
                    "unit": m.get("unit", ""),
                    "range": range_text(m) if "unit" in m else "",
                    "doc": m.get("doc", ""),
                    "source": m.get("source", ""),
                }
            )
        return rows

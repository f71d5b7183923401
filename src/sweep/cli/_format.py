"""Output helpers shared by the commands."""

from __future__ import annotations

import math

import numpy as np

from models.params import ParameterError


def jsonable(d: dict) -> dict:
    """``d`` with NumPy scalars as Python numbers and non-finite floats as None (JSON-safe)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, float) and not math.isfinite(v):
            v = None
        out[k] = v
    return out


def parse_pairs(items: list[str], valid: tuple[str, ...] | list[str], command: str) -> dict:
    """``['k=v', ...]`` -> ``{k: v}``; unknown keys and malformed items raise ParameterError."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip().lstrip("+")
        if not sep or not key:
            raise ParameterError(f"{item!r}: write key=value; valid keys of {command} are "
                                 f"{', '.join(valid)}")
        if key not in valid:
            raise ParameterError(f"{key}={value}: unknown key; valid keys of {command} are "
                                 f"{', '.join(valid)}")
        out[key] = value.strip()
    return out

"""``railsweep analyze``: limits, statistics, fits, figures and report of a folder of stores.

    railsweep analyze out=results/quick [n_boot=200] [seed=0] [report=<dir>]

key=value arguments are parsed here (no Hydra). Bad input (unknown key, a missing or negative
value) raises
:class:`models.params.ParameterError`; the CLI prints it as one line and exits with code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from models.params import ParameterError
from sweep.cli._format import parse_pairs

ANALYZE_KEYS: dict[str, str] = {"out": "results/quick", "n_boot": "200", "seed": "0",
                                "tau_eq2": "0.05", "tau_interaction": "0.1", "figures": "true", "report": ""}


def _int(key: str, value: str, lo: int) -> int:
    try:
        v = int(value)
    except ValueError:
        raise ParameterError(f"{key}={value!r}: not an integer") from None
    if v < lo:
        raise ParameterError(f"{key}={v} is out of range; valid range is >= {lo}")
    return v


def _fraction(key: str, value: str) -> float:
    try:
        v = float(value)
    except ValueError:
        raise ParameterError(f"{key}={value!r}: not a number [1]") from None
    if not 0.0 < v < 1.0:
        raise ParameterError(f"{key}={v} [1] is out of range; valid range is (0, 1)")
    return v


def analyze_command(overrides: list[str], args: argparse.Namespace | None = None) -> int:
    """``railsweep analyze out=<dir>``: write the limits, figures and report of a folder."""
    from sweep.report.build import analyze, summary

    kv = {**ANALYZE_KEYS, **parse_pairs(overrides, list(ANALYZE_KEYS), "analyze")}
    out = Path(kv["out"]).expanduser()
    if not out.is_dir():
        raise FileNotFoundError(f"out={out}: no such folder; run `railsweep run out={out}` "
                                "first")
    if kv["figures"].lower() not in ("true", "false"):
        raise ParameterError(f"figures={kv['figures']!r}: write true or false")
    rep = analyze(out, n_boot=_int("n_boot", kv["n_boot"], 0), seed=_int("seed", kv["seed"], 0),
                  tau_eq2=_fraction("tau_eq2", kv["tau_eq2"]),
                  tau_interaction=_fraction("tau_interaction", kv["tau_interaction"]),
                  figures=kv["figures"].lower() == "true",
                  report_dir=Path(kv["report"]).expanduser() if kv["report"] else None)
    print(summary(rep))
    return 0

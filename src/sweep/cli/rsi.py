"""``railsweep rsi``: the Running Safety Index of one location as JSON.

    railsweep rsi alpha_r=3.0 teq_prime=1.0 theta_r_mrad=5 speed_kmh=320 rotation=multiple
    railsweep rsi ... limits=results/quick          # our fitted limits instead of the paper's

Bad input (unknown key, a missing value, an unreadable ``limits`` folder) raises
:class:`models.params.ParameterError`; the CLI prints it as one line and exits with code 2.
"""

from __future__ import annotations

import argparse
import json

from models.params import ParameterError
from sweep.cli._format import parse_pairs

RSI_KEYS: tuple[str, ...] = ("alpha_r", "teq_prime", "theta_r_mrad", "speed_kmh", "rotation",
                             "limits")


def rsi_command(overrides: list[str], args: argparse.Namespace | None = None) -> int:
    """``railsweep rsi alpha_r=.. teq_prime=.. theta_r_mrad=.. speed_kmh=.. [rotation=..]
    [limits=<out>]``: print the Running Safety Index as JSON."""
    from sweep.analysis.rsi import Limits, fitted_limits, rsi

    kv = parse_pairs(overrides, RSI_KEYS, "rsi")
    units = {"alpha_r": "m/s^2", "teq_prime": "s", "theta_r_mrad": "mrad", "speed_kmh": "km/h"}
    for key, unit in units.items():
        if key not in kv or kv[key] == "":
            raise ParameterError(f"{key} is missing [{unit}]; write {key}=<value>")
    limits = fitted_limits(kv["limits"]) if kv.get("limits") else Limits()
    res = rsi(kv["alpha_r"], kv["teq_prime"], kv["theta_r_mrad"], kv["speed_kmh"],
              kv.get("rotation", "single"), limits)
    print(json.dumps(res, indent=1, ensure_ascii=False))
    return 0

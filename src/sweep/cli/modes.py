"""``railsweep modes``: the car's linear modes about its static state and its critical speed.

    railsweep modes vehicle=A speed_kmh=260            # a table: name, frequency, damping
    railsweep modes vehicle=B speed_kmh=320 --json     # {"modes": [...], "critical_speed_kmh": ...}

The car is linearised with the force function the time loop integrates
(:func:`models.modes.car_modes`); the critical speed is the lowest speed up to
:data:`V_MAX_KMH` (the paper's top speed) where a mode's damping ratio turns negative.
"""

from __future__ import annotations

import argparse
import json

V_MAX_KMH = 540.0  # the paper's running speeds reach 540 km/h


def modes_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the modes of the configured vehicle at ``speed_kmh`` and its critical speed."""
    from models.modes import car_modes, critical_speed
    from models.units import KMH_TO_M_S
    from sweep.config import compose

    cfg = compose(overrides)
    v = float(cfg.speed_kmh) * KMH_TO_M_S
    modes = car_modes(cfg.vehicle, cfg.contact, v)
    vc = critical_speed(cfg.vehicle, cfg.contact, V_MAX_KMH * KMH_TO_M_S)
    vc_kmh = None if vc is None else round(vc / KMH_TO_M_S, 1)
    if args.json:
        print(json.dumps({"vehicle": cfg.choices.get("vehicle"), "speed_kmh": float(cfg.speed_kmh),
                          "modes": [{"name": m.name, "frequency_hz": round(m.frequency_hz, 4),
                                     "damping_ratio": round(m.damping_ratio, 4)} for m in modes],
                          "critical_speed_kmh": vc_kmh}, indent=1))
        return 0
    print(f"vehicle {cfg.choices.get('vehicle')} at {float(cfg.speed_kmh):g} km/h, linearised about "
          "its static state (dashpots linear, creep in its linear range)")
    print(f"{'mode':<36} {'frequency [Hz]':>15} {'damping ratio':>14}")
    for m in modes:
        print(f"{m.name:<36} {m.frequency_hz:>15.3f} {m.damping_ratio:>14.3f}")
    print("linear critical speed: " + (f"{vc_kmh:g} km/h" if vc_kmh is not None
                                       else f"none below {V_MAX_KMH:g} km/h"))
    return 0


def modes_command_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")

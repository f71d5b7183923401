"""Vehicle A's sine and kink limits under each creep law (a first look for issue 16's attribution).

    python workflows/creep_law_ladders.py                  # she and default
    python workflows/creep_law_ladders.py --laws she,default,polach

Settings of ``workflows/validate_vehicle.py``: vehicle A, default contact, 260 km/h on the stiff
linear structure (feq = 10 Hz), tapered sine 3 + 5 + 3 cycles at input dt 0.01 s; kinks on a
rigid track, the kink 15 m ahead, 100 m run past it. The limit is the smallest derailing step
found by bisection on a 0.125 m/s^2 (sine) or 0.25 mrad (kink) grid, which assumes the line is
monotone: near-limit lines are not always (docs/validation-vehicle.md), so a limit can sit a step
or two off the first derailing step of a full ladder. Only ``contact.creep_law`` changes between
the columns. Prints a markdown table and writes ``--json``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

FREQS = (0.5, 1.0, 1.5, 1.75, 2.0)
SPEEDS = (260.0, 360.0)


def _limit(fun, lo: float, hi: float, step: float) -> float | None:
    grid = np.arange(lo, hi + 1e-9, step)
    if not fun(grid[-1]):
        return None
    i, j = -1, len(grid) - 1
    while j - i > 1:
        m = (i + j) // 2
        if fun(grid[m]):
            j = m
        else:
            i = m
    return float(grid[j])


def ladders(law: str) -> dict[str, float | None]:
    from models.excitation import SineWaveParams, sine_wave
    from models.simulate import simulate
    from models.structure import StructureParams
    from models.track import TrackParams
    from models.units import KMH_TO_M_S
    from models.vehicle import VehicleParams
    from models.wheel_rail import WheelRailParams

    wr, veh = WheelRailParams(creep_law=law), VehicleParams()
    stiff = StructureParams(khy="linear", feq=10.0)

    def sine(f: float, a: float) -> bool:
        _, ag = sine_wave(SineWaveParams(frequency=f, amplitude=a, dt=0.01))
        return simulate(veh, wr, stiff, ag, 0.01, 260.0 * KMH_TO_M_S).derailed

    def kink(theta: float, kmh: float) -> bool:
        v = kmh * KMH_TO_M_S
        tp = TrackParams(shape="single", angle_mrad=theta, boundary_position=15.0)
        n = int((15.0 + 100.0) / v / 0.01) + 1
        return simulate(veh, wr, None, np.zeros(n), 0.01, v, tp).derailed

    out: dict[str, float | None] = {}
    for f in FREQS:
        out[f"sine {f:g} Hz [m/s2]"] = _limit(lambda a, f=f: sine(f, a), 1.0, 14.0, 0.125)
    for kmh in SPEEDS:
        out[f"kink {kmh:g} km/h [mrad]"] = _limit(lambda t, k=kmh: kink(t, k), 5.0, 60.0, 0.25)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--laws", default="she,default")
    ap.add_argument("--json", default="docs/creep-ladders.json")
    args = ap.parse_args(argv)
    from models.wheel_rail import CREEP_LAWS

    laws = [s for s in args.laws.split(",") if s]
    bad = [s for s in laws if s not in CREEP_LAWS]
    if bad:
        print(f"creep_law_ladders: error: --laws={args.laws}: valid laws are "
              f"{', '.join(CREEP_LAWS)}", file=sys.stderr)
        return 2
    res, t0 = {}, time.perf_counter()
    for law in laws:
        res[law] = ladders(law)
        print(f"creep_law_ladders: {law} done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    keys = list(res[laws[0]])
    print("| limit | " + " | ".join(laws) + " |")
    print("|---|" + "---|" * len(laws))
    for k in keys:
        print(f"| {k} | " + " | ".join("none" if res[s][k] is None else f"{res[s][k]:g}"
                                       for s in laws) + " |")
    with open(args.json, "w") as f:
        json.dump({"laws": res, "wall_s": round(time.perf_counter() - t0, 1)}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

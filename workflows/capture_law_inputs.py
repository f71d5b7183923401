"""Capture the creep-law inputs the time loop really evaluates (issue 31 item 4).

Runs a few near-limit cases of vehicle A with the time loop's chain of kernels swapped for
their Python originals (``py_func``: ``_run`` -> ``_forces`` -> the rail solve and the spin
step -> the creep-law call), so that :func:`models.contact.law_forces` can be wrapped to record
every call's inputs ``(N, a, b, f11, f22, f23, f33, xi_x, xi_y, phi, mu)``; the tables and every
other kernel stay compiled, and the arithmetic is the same. The cases cover the regimes the car
meets: tread running, flange impacts at kinks (260 and 420 km/h near their limits) and
sway and rocking under near-limit sines (0.5, 1 and 2 Hz on the stiff structure), with the inertial axle spin
(issue 31's default) and the quasi-static one. A seeded subsample is written to
``tests/data/law_inputs.npz``, which ``tests/models/test_creep.py`` reads to compare the
multilinear reading of the FASTSIM table with the cubic one::

    python workflows/capture_law_inputs.py            # a few minutes (the loop in Python)
    python workflows/capture_law_inputs.py --rows 4000 --out /tmp/law.npz
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "data" / "law_inputs.npz"
COLUMNS = ("normal_force", "a", "b", "f11", "f22", "f23", "f33", "xi_x", "xi_y", "phi", "mu")

# (label, kind, speed [km/h], amplitude [m/s^2] or angle [mrad], frequency [Hz], axle spin,
#  simulated window [s]); amplitudes and angles just below the limits of
#  docs/validation-vehicle-inertial-spin.json, so the flange and the saturated creep are met
CASES = (
    ("kink 260 km/h 22 mrad", "kink", 260.0, 22.0, None, "inertial", 0.8),
    ("kink 420 km/h 13 mrad", "kink", 420.0, 13.0, None, "quasi_static", 0.6),
    ("sine 0.5 Hz 2 m/s2", "sine", 260.0, 2.0, 0.5, "inertial", 22.0),
    ("sine 1 Hz 4 m/s2", "sine", 260.0, 4.0, 1.0, "inertial", 11.0),
    ("sine 2 Hz 6 m/s2", "sine", 260.0, 6.0, 2.0, "quasi_static", 5.5),
)


def _case_run(kind, speed_kmh, x, freq, spin, window):
    from models.excitation import SineWaveParams, sine_wave
    from models.structure import StructureParams
    from models.track import TrackParams
    from sweep.config import compose

    c = compose(["vehicle=A", f"vehicle.axle_spin={spin}"])
    speed = speed_kmh / 3.6
    if kind == "kink":
        from models.simulate import simulate

        # the first kink 3 m ahead of the leading wheelset's reach: the window covers its passage
        tp = TrackParams(shape="single", angle_mrad=x, boundary_position=12.0)
        n = int(window / 0.01) + 1
        return simulate(c.vehicle, c.contact, None, np.zeros(n), 0.01, speed, tp)
    from models.simulate import simulate

    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=x, dt=0.01))
    return simulate(c.vehicle, c.contact, StructureParams(khy="linear", feq=10.0), ag, 0.01,
                    speed, t_end=window)


def main(argv=None) -> Path:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=10000, help="rows kept (seeded subsample)")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    import models.contact as contact
    import models.simulate as simulate

    for _label, kind, v, x, f, spin, _window in CASES:  # compile every kernel first
        _case_run(kind, v, x, f, spin, 0.05)
    rows: list[tuple] = []
    law_forces = contact.law_forces

    def recording(law, fn, a, b, f11, f22, f23, f33, xix, xiy, phi, mu, ctab):
        rows.append((fn, a, b, f11, f22, f23, f33, xix, xiy, phi, mu))
        return law_forces(law, fn, a, b, f11, f22, f23, f33, xix, xiy, phi, mu, ctab)

    # Python originals look their callees up in their modules' globals at call time
    swapped = [(simulate, n) for n in ("_run", "_forces", "rail_solve", "spin_step", "spin_balance")]
    swapped += [(contact, n) for n in ("_wheel_eval", "creep_forces", "spin_update")]
    saved = [(mod, n, getattr(mod, n)) for mod, n in swapped]
    for mod, n, f in saved:
        setattr(mod, n, f.py_func)
    contact.law_forces = recording
    counts = []
    for label, kind, v, x, f, spin, window in CASES:
        t0 = time.perf_counter()
        n0 = len(rows)
        r = _case_run(kind, v, x, f, spin, window)
        counts.append(len(rows) - n0)
        print(f"{label}: {counts[-1]} law calls, derailed={r.derailed}, "
              f"max lateral {r.max_lateral * 1e3:.1f} mm, {time.perf_counter() - t0:.0f} s")
    contact.law_forces = law_forces
    for mod, n, f in saved:
        setattr(mod, n, f)
    data = np.asarray(rows, dtype=np.float64)
    # the same share of rows from every case, so no regime swamps the others
    rng = np.random.default_rng(31)
    per = args.rows // len(CASES)
    keep, start = [], 0
    for n in counts:
        idx = np.arange(start, start + n)
        keep.append(rng.choice(idx, size=min(per, n), replace=False))
        start += n
    sel = np.sort(np.concatenate(keep))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, inputs=data[sel], columns=np.array(COLUMNS),
                        cases=np.array([c[0] for c in CASES]),
                        case_of_row=np.searchsorted(np.cumsum(counts), sel, side="right"))
    print(f"{sel.size} of {data.shape[0]} law inputs -> {out}")
    return out


if __name__ == "__main__":
    main()

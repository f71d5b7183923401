"""The quasi-static flange-climb L/V of one wheelset against angle of attack, every creep law.

    python workflows/climb_ratio_figure.py        # docs/figures/climb-ratio.png, docs/climb-ratio.json

One wheelset of vehicle A (default profiles, rigid rail head, static axle load) pushed into the
left rail at a fixed angle of attack: :func:`models.wheelset.climb_ratio` for each law, with
Nadal's limit [R35] for the profile's largest flange angle and for the contact angle at the
onset. A second panel takes the friction coefficient toward zero at 10 mrad, where every law
must approach ``tan delta``. Prints a markdown table (docs/vehicle-model.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAWS = ("she", "default", "fastsim", "polach")
AOA_MRAD = (-10.0, -5.0, 0.0, 2.5, 5.0, 7.5, 10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0)
MUS = (0.3, 0.2, 0.1, 0.05, 0.02, 0.01)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=str(ROOT / "docs" / "climb-ratio.json"))
    ap.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "climb-ratio.png"))
    ap.add_argument("--laws", default=",".join(LAWS))
    args = ap.parse_args(argv)
    from models.wheelset import climb_path, max_contact_angle, nadal_limit

    laws = args.laws.split(",")
    delta = max_contact_angle()
    t0 = time.perf_counter()
    rows: dict[str, list[dict]] = {}
    for law in laws:
        rows[law] = []
        for aoa in AOA_MRAD:
            p = climb_path(aoa * 1e-3, creep_law=law)
            k = p.onset
            rows[law].append({"aoa_mrad": aoa, "l_over_v": float(p.l_over_v[k]),
                              "contact_angle_deg": math.degrees(p.contact_angle[k]),
                              "lift_mm": 1e3 * float(p.lift[k]), "xi_y": float(p.xi_y[k]),
                              "spin_per_m": float(p.spin[k])})
    mu_rows: dict[str, list[dict]] = {}
    for law in laws:
        mu_rows[law] = []
        for mu in MUS:
            p = climb_path(0.01, mu=mu, creep_law=law)
            k = p.onset
            mu_rows[law].append({"mu": mu, "l_over_v": float(p.l_over_v[k]),
                                 "tan_contact_angle": math.tan(p.contact_angle[k])})
    out = {"flange_angle_deg": math.degrees(delta), "nadal_mu_0.3": nadal_limit(delta, 0.3),
           "tan_flange_angle": math.tan(delta), "by_aoa": rows, "by_mu_at_10_mrad": mu_rows,
           "seconds": time.perf_counter() - t0}
    Path(args.json).write_text(json.dumps(out, indent=1) + "\n")

    nad = nadal_limit(delta, 0.3)
    print(f"| aoa [mrad] | {' | '.join(laws)} |")
    print("|---|" + "---|" * len(laws))
    for i, aoa in enumerate(AOA_MRAD):
        cells = [f"{rows[law][i]['l_over_v']:.3f} ({rows[law][i]['l_over_v'] / nad - 1:+.0%})"
                 for law in laws]
        print(f"| {aoa:g} | " + " | ".join(cells) + " |")
    print(f"\nNadal at {math.degrees(delta):.1f} deg, mu 0.3: {nad:.3f}; tan delta {math.tan(delta):.3f}")
    print(f"| mu | {' | '.join(laws)} | Nadal |")
    for i, mu in enumerate(MUS):
        print(f"| {mu:g} | " + " | ".join(f"{mu_rows[law][i]['l_over_v']:.3f}" for law in laws)
              + f" | {nadal_limit(delta, mu):.3f} |")
    print(f"({out['seconds']:.0f} s)", file=sys.stderr)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [2, 1]})
    for law in laws:
        ax.plot(AOA_MRAD, [r["l_over_v"] for r in rows[law]], "o-", ms=3, label=law)
        bx.plot(MUS, [r["l_over_v"] for r in mu_rows[law]], "o-", ms=3, label=law)
    ax.axhline(nad, color="k", lw=1, ls="--", label=f"Nadal, {math.degrees(delta):.0f}°, μ = 0.3")
    ax.axhline(1.15 * nad, color="0.6", lw=0.8, ls=":", label="Nadal + 15 %")
    ax.set_xlabel("angle of attack [mrad] (+: flange leads)")
    ax.set_ylabel("L/V of the flanging wheel at climbing onset")
    ax.set_title("One wheelset of vehicle A, quasi-static, rigid rail, push at rail level")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    mus = [m / 100 for m in range(1, 31)]
    bx.plot(mus, [nadal_limit(delta, m) for m in mus], "k--", lw=1, label="Nadal")
    bx.set_xlabel("friction coefficient μ")
    bx.set_title("at 10 mrad: μ → 0 gives tan δ")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=120)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

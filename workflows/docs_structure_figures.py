"""Regenerate docs/figures/structure-hysteresis.png (skeleton and Takeda-type loops)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from models.structure import G, StructureParams, push  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "figures" / "structure-hysteresis.png"


def main() -> Path:
    p = StructureParams(feq=1.0, khy=0.3)
    dy = p.skeleton_points()[0]
    pts = [0.0]
    for a in (1.5, 3, 6, 10):
        pts += [a * dy, -a * dy]
    pts.append(0.0)
    u = np.concatenate([np.linspace(pts[i], pts[i + 1], 500) for i in range(len(pts) - 1)])
    f = push(p, u)
    mono = np.linspace(0.0, 12 * dy, 600)
    skel = push(p, mono)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    w = p.mass * G
    ax.plot(np.r_[-mono[::-1], mono] * 1e3, np.r_[-skel[::-1], skel] / w, "k--", lw=0.8, label="skeleton")
    ax.plot(u * 1e3, f / w, lw=1.0, label="cyclic push (1.5, 3, 6, 10 dy)")
    ax.set_xlabel("relative displacement [mm]")
    ax.set_ylabel("kh = F/(M g) [-]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Takeda-type trilinear: feq=1 Hz, khy=0.3, khmax=0.45")
    fig.tight_layout()
    fig.savefig(OUT, dpi=100)
    return OUT


if __name__ == "__main__":
    print(main())

"""Figures for single runs and studies (matplotlib, Agg backend; display units at this edge)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GAL = 100.0  # m/s^2 -> gal


def plot_response(resp, indices, path: str | Path, title: str = "") -> Path:
    """Hysteresis loop and time histories of a structure response.

    Parameters
    ----------
    resp : models.structure.StructureResponse
        The response.
    indices : models.indices.Indices
        Its indices (annotated on the figure).
    path : str or Path
        PNG to write.
    """
    fig = plt.figure(figsize=(11, 7), constrained_layout=True)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.6, 1])
    t = resp.time
    ax = fig.add_subplot(gs[0, 0])
    ax.plot(t, resp.ground_acc * GAL, lw=0.7, label="ground")
    ax.plot(t, resp.acc_abs * GAL, lw=0.7, label="top (absolute)")
    ax.set_ylabel("acceleration [gal]")
    ax.legend(loc="upper right", fontsize=8)
    ax = fig.add_subplot(gs[1, 0], sharex=ax)
    ax.plot(t, resp.vel, lw=0.7, color="C2")
    ax.set_ylabel("relative velocity [m/s]")
    ax = fig.add_subplot(gs[2, 0], sharex=ax)
    ax.plot(t, resp.disp * 1e3, lw=0.7, color="C3")
    ax.set_ylabel("relative displacement [mm]")
    ax.set_xlabel("time [s]")
    ax = fig.add_subplot(gs[:, 1])
    ax.plot(resp.disp * 1e3, resp.seismic_coefficient, lw=0.7, color="k")
    ax.set_xlabel("relative displacement [mm]")
    ax.set_ylabel("seismic coefficient kh = F/(M g) [-]")
    ax.grid(alpha=0.3)
    d = indices.as_dict()
    text = "\n".join(
        [
            f"PSA {d['psa']:.2f} m/s²  (rel {d['psa_rel']:.2f})",
            f"PSV {d['psv']:.3f} m/s   PSD {d['psd'] * 1e3:.1f} mm",
            f"SI {d['si']:.3f} m/s   fs {d['fs']:.2f} Hz",
            f"T'eq {d['teq_prime']:.2f} s   residual {d['residual'] * 1e3:.1f} mm",
        ]
    )
    ax.text(0.02, 0.98, text, transform=ax.transAxes, va="top", fontsize=8, family="monospace")
    p = resp.params
    fig.suptitle(f"{title}  |  feq={p.feq:g} Hz, khy={p.khy}, khmax={p.khmax_value:g}")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

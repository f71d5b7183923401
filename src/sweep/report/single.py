"""Figures of single runs: ``respond --plot`` and ``simulate --plot`` (matplotlib, Agg backend;
display units at this edge)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from models.units import M_S2_TO_GAL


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
    ax.plot(t, resp.ground_acc * M_S2_TO_GAL, lw=0.7, label="ground")
    ax.plot(t, resp.acc_abs * M_S2_TO_GAL, lw=0.7, label="top (absolute)")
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


def plot_simulation(result, path: str | Path, title: str = "",
                    derailment_displacement: float = 0.070) -> Path:
    """Wheel lateral displacement, wheel lift and body roll of one simulate run (PNG).

    ``derailment_displacement`` [m] is the run's ``contact.derailment_displacement``, drawn as
    the derailment lines.
    """
    h = result.histories
    if h is None:
        raise ValueError("the run has no histories; call simulate(..., histories=True)")
    t = h["time"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True, constrained_layout=True)
    ax = axes[0]
    ax.plot(t, h["structure_acc"] * M_S2_TO_GAL if "structure_acc" in h else t * 0, lw=0.7, color="0.3")
    ax.set_ylabel("structure top\nacc. [gal]")
    ax = axes[1]
    lat = np.asarray(h["lateral"])
    for i in range(lat.shape[1]):
        ax.plot(t, lat[:, i] * 1e3, lw=0.8, label=f"wheelset {i + 1}")
    lim_mm = derailment_displacement * 1e3
    ax.axhline(lim_mm, color="r", ls="--", lw=0.8)
    ax.axhline(-lim_mm, color="r", ls="--", lw=0.8, label=f"±{lim_mm:g} mm derailment")
    ax.set_ylabel("wheel–rail lateral\n[mm]")
    ax.legend(fontsize=7, ncol=5, loc="upper left")
    ax = axes[2]
    lift = np.asarray(h["lift"])
    for i in range(lift.shape[1]):
        ax.plot(t, lift[:, i] * 1e3, lw=0.7, label=f"{i // 2 + 1}{'LR'[i % 2]}")
    ax.set_ylabel("wheel lift [mm]")
    ax.legend(fontsize=7, ncol=8, loc="upper left")
    ax = axes[3]
    ax.plot(t, np.degrees(np.asarray(h["body_roll"])), lw=0.8, color="C4")
    ax.set_ylabel("body roll [deg]")
    ax.set_xlabel("time [s]")
    if result.derailed:
        for a in axes:
            a.axvline(result.t_derail, color="r", lw=0.8, alpha=0.6)
    state = f"derailed at {result.t_derail:.2f} s" if result.derailed else "no derailment"
    fig.suptitle(f"{title}  |  {state}  |  max lateral {result.max_lateral * 1e3:.0f} mm, "
                 f"max lift {result.max_lift * 1e3:.0f} mm")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

"""Figure of the Morris sensitivity study: the tornado of mu* per limit (docs/sensitivity.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr


def tornado_figure(ind: xr.Dataset, path: str | Path) -> Path:
    """Tornado chart of :func:`morris_indices`: mu* (bar) and sigma (line) per target.

    Both as a percentage of the target's mean limit, parameters sorted by mu* per panel.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    targets = [str(t) for t in ind["target"].values]
    p = int(ind.attrs.get("num_levels", 4))
    delta = p / (2 * (p - 1))  # the Morris step [fraction of each range]
    n = len(targets)
    cols = 2 if n > 1 else 1
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 0.32 * ind.sizes["parameter"] * rows
                                                  + 1.2 * rows), squeeze=False)
    for ax, t in zip(axes.flat, targets, strict=False):
        m = 100 * ind["mu_star_rel"].sel(target=t).values
        s = 100 * ind["sigma_rel"].sel(target=t).values
        c = 100 * ind["mu_star_conf"].sel(target=t).values / float(ind["mean_limit"].sel(target=t))
        names = [str(p).split(".", 1)[-1] for p in ind["parameter"].values]
        order = np.argsort(m)
        yy = np.arange(len(order))
        ax.barh(yy, m[order], xerr=c[order], color="C0", alpha=0.8, label="μ* (95 % CI)",
                error_kw={"lw": 0.8, "capsize": 2})
        ax.plot(s[order], yy, "D", color="C3", ms=4, label="σ")
        ax.set_yticks(yy, [names[i] for i in order], fontsize=8)
        unit = str(ind["target_units"].sel(target=t).values)
        ax.set_title(f"{t}: mean limit {float(ind['mean_limit'].sel(target=t)):.3g} {unit}",
                     fontsize=9)
        ax.set_xlabel(f"change of the limit per {delta:.2g} of the range [% of the mean limit]",
                      fontsize=8)
        ax.grid(axis="x", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=8, loc="lower right")
    fig.suptitle(f"Morris screening (r = {ind.attrs.get('num_trajectories')}, "
                 f"{ind.attrs.get('num_levels')} levels): μ* and σ of the elementary effects",
                 fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

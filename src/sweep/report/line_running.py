"""The whole-line running analysis against the screening (paper §4.2, Fig. 11).

* :func:`running_limits` — per entry time ``t0`` of a ``line_running.zarr`` store: the line's
  limit factor (smallest derailing ladder step), where (chainage, structure), when and by which
  wheelset the car derails there; and every derailing case;
* :func:`site_of` — the structure (location) at a chainage;
* :func:`running_agreement` — the screening's RSI = 1 factors against those derailments:
  ratios, rank correlation, overlap of the weakest locations and the share of derailments at
  the screening's weak points;
* :func:`fig11_running` — the Fig. 11-style figure: derailment position and factor over the
  RSI = 1 factor along the line, and where and when each run derails;
* :func:`write_running_report` — ``line-running-report.md``/``.json`` and
  ``line-running-fig11.png``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from sweep.report.line import _f, precise_limits

__all__ = ["distance", "extents", "fig11_running", "running_agreement", "running_limits",
           "site_of", "write_running_report"]

APPROACH, EXIT = "(approach)", "(exit)"  # derailments before the first / after the last node
NEAR_M = 100.0  # [m] "near a weak point": within this distance of its extent


def extents(screen) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Ids and the start and end chainages [m] of the structures of a screening store."""
    x0 = np.asarray(screen["chainage"].values, float)
    return (list(np.asarray(screen["structure"].values).astype(str)), x0,
            x0 + np.asarray(screen["length"].values, float))


def site_of(screen, x: float, ext=None) -> str:
    """Id of the structure whose extent holds chainage ``x`` [m]; in a joint span the nearer
    neighbour; :data:`APPROACH` / :data:`EXIT` before the line's first or after its last one.
    ``ext``: :func:`extents` of ``screen``, when the caller has them."""
    if not math.isfinite(x):
        return ""
    ids, x0, x1 = extents(screen) if ext is None else ext
    if x < x0[0]:
        return APPROACH
    if x > x1[-1]:
        return EXIT
    d = np.maximum(x0 - x, 0.0) + np.maximum(x - x1, 0.0)
    return ids[int(np.argmin(d))]


def distance(ext, x: float, sid: str) -> float:
    """Distance [m] of chainage ``x`` from the extent of structure ``sid`` (``ext``: :func:`extents`)."""
    ids, x0, x1 = ext
    i = ids.index(sid)
    return max(float(x0[i]) - x, 0.0, x - float(x1[i]))


def running_limits(store, screen) -> dict:
    """Limits of a ``line_running.zarr`` store (see the module docstring).

    Returns
    -------
    dict
        ``t0`` [s]; per t0: ``limit`` [1] (NaN: no derailment on the ladder), ``x`` [m],
        ``site``, ``t_record`` [s] (record time of the derailment), ``wheelset``; ``complete``
        (every case of the line done); ``cases``: a list of every derailing case
        ``(t0, scale, x, site)``.
    """
    t0 = np.asarray(store["t0"].values, float)
    scales = np.asarray(store["scale"].values, float)
    li = np.asarray(store["limit_index"].values)
    xd = np.asarray(store["x_derail"].values, float)
    td = np.asarray(store["t_derail"].values, float)
    wd = np.asarray(store["derail_wheelset"].values, float)
    der = np.asarray(store["derailed"].values, bool)
    status = np.asarray(store["status"].values)
    lead = float(_grid_value(store, "lead_in", 4.0))
    ext = extents(screen)
    lim, x, site, trec, ws = [], [], [], [], []
    for k in range(t0.size):
        j = int(li[k])
        if j < 0:
            lim.append(math.nan), x.append(math.nan), site.append(""), trec.append(math.nan)
            ws.append(math.nan)
            continue
        lim.append(float(scales[j]))
        x.append(float(xd[k, j]))
        site.append(site_of(screen, float(xd[k, j]), ext))
        trec.append(float(t0[k]) - lead + float(td[k, j]))
        ws.append(float(wd[k, j]))
    cases = [(float(t0[k]), float(scales[j]), float(xd[k, j]),
              site_of(screen, float(xd[k, j]), ext))
             for k, j in zip(*np.nonzero(der & (status == 1)), strict=True)]
    return {"t0": t0, "limit": np.array(lim), "x": np.array(x), "site": site,
            "t_record": np.array(trec), "wheelset": np.array(ws),
            "complete": np.all(status != 0, axis=1), "cases": cases, "lead_in": lead}


def _grid_value(store, key: str, default: float) -> float:
    """A key of ``study.line_running`` from the store's resolved config (its default otherwise)."""
    import yaml

    try:
        cfg = yaml.safe_load(store.attrs.get("config_yaml", "")) or {}
        return float(cfg["study"]["line_running"][key])
    except (KeyError, TypeError, ValueError, yaml.YAMLError):
        return default


def running_agreement(screen, lim: dict, n: int = 10) -> dict:
    """The screening's RSI = 1 factors against the whole-line derailments.

    Per entry time with a derailment on the line: the ratio of its limit factor to the RSI = 1
    factor of the structure where it derails; the line's ratio (its smallest limit over the
    screening's smallest RSI = 1 factor); Spearman's rank correlation of the limit factor and
    the RSI = 1 factor of the site over the entry times; the weakest ``n`` by the screening
    against the distinct derailment sites (ordered by their smallest factor); and the share of
    the limit derailments (and of every derailing case) at, or within :data:`NEAR_M` of, the
    screening's weakest ``n``.
    """
    from scipy.stats import spearmanr

    ext = extents(screen)
    ids = ext[0]
    s_lim = np.asarray(screen["limit_scale_interp"].values, float)
    rsi1 = dict(zip(ids, s_lim, strict=True))
    n = int(min(n, len(ids)))
    top_s = [ids[i] for i in np.argsort(np.where(np.isnan(s_lim), np.inf, s_lim), kind="stable")[:n]]
    have = [k for k in range(lim["t0"].size) if math.isfinite(lim["limit"][k])]
    on_line = [k for k in have if lim["site"][k] in rsi1]
    ratio = np.array([lim["limit"][k] / rsi1[lim["site"][k]] for k in on_line
                      if math.isfinite(rsi1[lim["site"][k]])])
    rho = math.nan
    if len(on_line) > 2:
        a = [rsi1[lim["site"][k]] for k in on_line]
        b = [lim["limit"][k] for k in on_line]
        if np.ptp(a) > 0 and np.ptp(b) > 0:
            rho = float(spearmanr(a, b).statistic)
    first: dict[str, float] = {}
    for k in sorted(have, key=lambda k: lim["limit"][k]):
        first.setdefault(lim["site"][k], lim["limit"][k])
    top_r = list(first)[:n]
    hits = [s for s in top_s if s in top_r]

    def share(sites_x: list[tuple[str, float]]) -> tuple[float, float]:
        if not sites_x:
            return math.nan, math.nan
        at = sum(s in top_s for s, _ in sites_x)
        near = sum(any(distance(ext, x, s2) <= NEAR_M for s2 in top_s)
                   for s, x in sites_x if math.isfinite(x))
        return at / len(sites_x), near / len(sites_x)

    at_lim, near_lim = share([(lim["site"][k], lim["x"][k]) for k in have])
    at_all, near_all = share([(c[3], c[2]) for c in lim["cases"]])
    line_limit = float(np.nanmin(lim["limit"])) if have else math.nan
    return {
        "n": n, "weakest_screening": top_s, "derailment_sites": top_r, "hits": hits,
        "n_t0": int(lim["t0"].size), "n_t0_derailing": len(have),
        "n_off_structures": len(have) - len(on_line),
        "ratio_limit_over_rsi1": {
            "median": float(np.median(ratio)) if ratio.size else math.nan,
            "min": float(ratio.min()) if ratio.size else math.nan,
            "max": float(ratio.max()) if ratio.size else math.nan, "n": int(ratio.size)},
        "line_limit": line_limit,
        "line_ratio": line_limit / float(np.nanmin(s_lim)) if have else math.nan,
        "spearman_sites": rho,
        "share_at_weakest": at_lim, "share_near_weakest": near_lim,
        "share_at_weakest_all_cases": at_all, "share_near_weakest_all_cases": near_all,
        "n_derailing_cases": len(lim["cases"]),
    }


def fig11_running(screen, lim: dict, path: str | Path, precise: dict | None = None) -> Path:
    """Draw the whole-line Fig. 11-style figure to ``path``.

    Top: the limit factor along the line: the screening's RSI = 1 factor, the per-location
    check's limits (``precise``, from :func:`sweep.report.line.precise_limits`, if given),
    every derailing whole-line case (small dots) and each entry time's limit (large markers).
    Bottom: the car's runs in (chainage, record time), each entry time's derailment point.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sweep.report.line import shade_grounds

    x0 = np.asarray(screen["chainage"].values) / 1000.0
    length = np.asarray(screen["length"].values) / 1000.0
    xc = x0 + 0.5 * length
    speed = float(screen.attrs.get("speed_kmh", 320.0)) / 3.6
    fig, axes = plt.subplots(2, 1, figsize=(11, 8), sharex=True,
                             gridspec_kw={"height_ratios": [1.4, 1]})
    shade_grounds(axes, screen)
    ax = axes[0]
    ax.plot(xc, screen["limit_scale_interp"].values, "-", color="tab:blue", lw=1,
            label="proposed method: RSI = 1 factor")
    if precise is not None:
        ids = list(np.asarray(screen["structure"].values).astype(str))
        pos = [ids.index(s) for s in precise["structure"]]
        ax.plot(xc[pos], precise["limit"], "v", ms=3, color="0.45",
                label="per-location running check: limit")
    cmap = plt.get_cmap("viridis")
    t0 = lim["t0"]
    norm = matplotlib.colors.Normalize(vmin=float(t0.min()), vmax=float(max(t0.max(), t0.min() + 1)))
    if lim["cases"]:
        c = np.array([(a, b, x) for a, b, x, _ in lim["cases"]])
        ax.scatter(c[:, 2] / 1000.0, c[:, 1], s=8, c=cmap(norm(c[:, 0])), alpha=0.5,
                   label="whole-line run: derails here (every derailing case)")
    ok = np.isfinite(lim["limit"])
    sc = ax.scatter(lim["x"][ok] / 1000.0, lim["limit"][ok], s=70, marker="*",
                    c=t0[ok], cmap=cmap, norm=norm, edgecolors="k", linewidths=0.5,
                    label="whole-line run: limit of each entry time", zorder=5)
    ax.set_yscale("log")
    ax.set_ylabel("amplitude factor at\nthe derailment limit")
    ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(sc, ax=axes, label="entry time t0 (s)", pad=0.01)
    ax = axes[1]
    lead = float(lim.get("lead_in", 4.0))
    for k, t in enumerate(t0):
        ts = float(t) - lead
        xa = float(x0[0] * 1000.0) - speed * (float(t) - ts)
        tt = np.array([ts, ts + (float(x0[-1] + length[-1]) * 1000.0 + 40.0 - xa) / speed])
        xs = xa + speed * (tt - ts)
        ax.plot(xs / 1000.0, tt, "-", lw=0.6, color=cmap(norm(float(t))))
        if ok[k]:
            ax.plot(lim["x"][k] / 1000.0, lim["t_record"][k], "*", ms=10,
                    color=cmap(norm(float(t))), mec="k", mew=0.5)
    ax.set_ylabel("record time (s)")
    ax.set_xlabel("location (km)")
    ax.set_title("the car's runs (lines) and where and when it derails at each limit (stars)",
                 fontsize=9)
    fig.suptitle(f"{screen.attrs.get('line_name', 'line')}: SYNTHETIC line, whole-line running "
                 f"analysis, type {screen.attrs.get('vehicle', '')} at "
                 f"{screen.attrs.get('speed_kmh', 0):g} km/h (cf. Tokunaga et al. 2021 Fig. 11)",
                 fontsize=10)
    p = Path(path)
    fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return p


def write_running_report(out: str | Path, screen, store, check=None, n: int = 10,
                         timings: dict | None = None) -> dict:
    """Write ``line-running-report.md``/``.json`` and ``line-running-fig11.png`` into ``out``.

    ``check``: the per-location check's store of the same line (``line.zarr``), drawn in the
    figure when given.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lim = running_limits(store, screen)
    precise = precise_limits(check) if check is not None else None
    fig = fig11_running(screen, lim, out / "line-running-fig11.png", precise)
    agr = running_agreement(screen, lim, n)
    rows = [{"t0": float(lim["t0"][k]), "limit": float(lim["limit"][k]),
             "x_m": float(lim["x"][k]), "site": lim["site"][k],
             "t_record": float(lim["t_record"][k]), "wheelset": float(lim["wheelset"][k]),
             "complete": bool(lim["complete"][k])} for k in range(lim["t0"].size)]
    rep = {"line": screen.attrs.get("line_file"), "speed_kmh": screen.attrs.get("speed_kmh"),
           "limits": screen.attrs.get("limits"), "figure": fig.name, "agreement": agr,
           "entries": rows, "timings_s": timings or {}}
    (out / "line-running-report.json").write_text(json.dumps(rep, indent=1, default=float))
    (out / "line-running-report.md").write_text(_markdown(rep, screen))
    return rep


def _markdown(rep: dict, screen) -> str:
    agr = rep["agreement"]
    ids = list(np.asarray(screen["structure"].values).astype(str))
    rsi1 = dict(zip(ids, np.asarray(screen["limit_scale_interp"].values, float), strict=True))
    r = agr["ratio_limit_over_rsi1"]
    lines = [f"# Whole-line running analysis: {rep['line']}", "",
             "SYNTHETIC line and SYNTHETIC ground motions (see docs/line.md). The car runs the "
             "whole line, entering it at record time t0, while the record plays.", "",
             "![Fig. 11](line-running-fig11.png)", "",
             "| t0 [s] | limit factor | derails at | km | record time [s] | wheelset | RSI = 1 "
             "factor there | ratio |", "|---|---|---|---|---|---|---|---|"]
    for e in rep["entries"]:
        s = e["site"]
        q = rsi1.get(s, math.nan)
        lines.append(f"| {e['t0']:g} | {_f(e['limit'])} | {s or '—'} | "
                     f"{_f(e['x_m'] / 1000.0, '.3f')} | {_f(e['t_record'], '.2f')} | "
                     f"{_f(e['wheelset'], '.0f')} | {_f(q)} | {_f(e['limit'] / q)} |")
    lines += ["", f"Line limit (smallest over {agr['n_t0']} entry times): {_f(agr['line_limit'])}"
              f" = {_f(agr['line_ratio'])} × the screening's smallest RSI = 1 factor. Limit / "
              f"RSI = 1 factor of the derailment site: median {_f(r['median'])}, range "
              f"{_f(r['min'])}–{_f(r['max'])} ({r['n']} entry times; "
              f"{agr['n_off_structures']} derail off the structures). Spearman (site's RSI = 1 "
              f"factor vs the limit, over entry times): {_f(agr['spearman_sites'], '.2f')}.",
              f"Weakest {agr['n']} by the screening: {', '.join(agr['weakest_screening'])}; "
              f"derailment sites by factor: {', '.join(agr['derailment_sites']) or '—'}; common: "
              f"{', '.join(agr['hits']) or '—'}. Limit derailments at one of the screening's "
              f"weakest {agr['n']}: {_f(agr['share_at_weakest'], '.0%')} (within "
              f"{NEAR_M:g} m: {_f(agr['share_near_weakest'], '.0%')}); of all "
              f"{agr['n_derailing_cases']} derailing cases: "
              f"{_f(agr['share_at_weakest_all_cases'], '.0%')} "
              f"({_f(agr['share_near_weakest_all_cases'], '.0%')}).", ""]
    if rep.get("timings_s"):
        lines += ["Wall times: " + ", ".join(f"{k} {v:.1f} s" for k, v in rep["timings_s"].items())]
    return "\n".join(lines) + "\n"

"""The Fig. 11-style figure and the agreement table of a line (screening vs running check).

* :func:`precise_limits` — the running check's limit factor per location (the smallest
  derailing factor over the offsets; NaN where no factor of the ladder derails);
* :func:`agreement` — the weakest ``n`` locations by each method, hits (in both top-``n``
  lists) and misses, and Spearman's rank correlation of the two limit factors over every
  checked location (a location without a limit ranks after all others, ties averaged);
* :func:`fig11` — height; khy and Teq; the two RSI contributions stacked along the line at one
  factor; the limit factor by both methods;
* :func:`write_report` — ``line-report.md``, ``line-report.json`` and ``line-fig11.png``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["agreement", "check_agreement", "fig11", "precise_limits", "shade_grounds",
           "write_report"]

TYPE_COLORS = {"rigid_frame": "tab:blue", "girder": "tab:green", "overpass": "tab:red",
               "embankment": "0.6"}
GROUND_COLORS = {"G1": "#f7f7f7", "G2": "#e0ecf4", "G3": "#ccebc5", "G4": "#fde0c5",
                 "G5": "#fbb4ae"}


def precise_limits(check) -> dict[str, np.ndarray]:
    """Per location of a ``line.zarr`` store: limit factor (min over offsets), per offset, ids."""
    lim = np.asarray(check["limit_index"].values)  # (structure, offset)
    scales = np.asarray(check["scale"].values, float)
    per = np.where(lim >= 0, scales[np.clip(lim, 0, None)], np.nan)
    with np.errstate(all="ignore"):
        best = np.where(np.all(np.isnan(per), axis=1), np.nan, np.nanmin(
            np.where(np.isnan(per), np.inf, per), axis=1))
    best = np.where(np.isinf(best), np.nan, best)
    done = np.asarray(check["status"].values) != 0
    complete = np.all(done.reshape(done.shape[0], -1), axis=1)
    top = float(scales[-1]) * 1.5  # a line without a limit counts as beyond the ladder
    with np.errstate(all="ignore"):
        mean = np.nanmean(np.where(np.isnan(per), top, per), axis=1)
    return {"structure": np.asarray(check["structure"].values).astype(str), "limit": best,
            "per_offset": per, "complete": complete, "mean_over_offsets": mean}


def _ranks(values: np.ndarray) -> np.ndarray:
    from scipy.stats import rankdata

    v = np.where(np.isnan(values), np.inf, values)
    return rankdata(v)


def agreement(ids, screen_limit, precise_limit, n: int = 10, precise_tiebreak=None) -> dict:
    """Weakest-``n`` lists by each method, hits/misses and the rank correlation.

    Parameters
    ----------
    ids : array_like of str
        Location ids.
    screen_limit, precise_limit : array_like
        Limit factors [1] by the proposed method and the running check (NaN: none).
    n : int
        Length of the weakest lists.
    precise_tiebreak : array_like, optional
        Orders locations with the same ``precise_limit`` (e.g. the mean limit over the
        offsets); the ladder gives many ties.
    """
    from scipy.stats import spearmanr

    ids = np.asarray(ids).astype(str)
    s = np.asarray(screen_limit, float)
    p = np.asarray(precise_limit, float)
    n = int(min(n, ids.size))
    tb = np.zeros(ids.size) if precise_tiebreak is None else np.asarray(precise_tiebreak, float)
    top_s = [str(x) for x in ids[np.argsort(np.where(np.isnan(s), np.inf, s), kind="stable")][:n]]
    top_p = [str(x) for x in ids[np.lexsort((tb, np.where(np.isnan(p), np.inf, p)))][:n]]
    hits = [x for x in top_s if x in top_p]
    rho = float(spearmanr(_ranks(s), _ranks(p)).statistic) if ids.size > 2 else math.nan
    both = ~np.isnan(s) & ~np.isnan(p)
    ratio = p[both] / s[both]
    weakest_s = top_s[0] if top_s else None
    weakest_p = top_p[0] if top_p else None
    return {
        "n": n, "weakest_screening": top_s, "weakest_precise": top_p, "hits": hits,
        "misses_screening": [x for x in top_s if x not in top_p],
        "misses_precise": [x for x in top_p if x not in top_s],
        "spearman": rho, "n_locations": int(ids.size),
        "n_precise_limit": int(np.sum(~np.isnan(p))),
        "ratio_precise_over_screening": {
            "median": float(np.median(ratio)) if ratio.size else math.nan,
            "min": float(ratio.min()) if ratio.size else math.nan,
            "max": float(ratio.max()) if ratio.size else math.nan},
        "same_weakest": weakest_s == weakest_p,
    }


def check_agreement(screen, precise: dict, n: int = 10) -> dict:
    """:func:`agreement` of a running check (:func:`precise_limits`) with the screening's RSI = 1
    crossing, the check's ties ordered by the mean over its offsets."""
    ids = list(np.asarray(screen["structure"].values).astype(str))
    pos = [ids.index(s) for s in precise["structure"]]
    s_lim = np.asarray(screen["limit_scale_interp"].values, float)[pos]
    return agreement(precise["structure"], s_lim, precise["limit"], n,
                     precise["mean_over_offsets"])


def shade_grounds(axes, screen) -> None:
    """Shade each structure's extent [km] by its ground type on every axis of ``axes``."""
    x0 = np.asarray(screen["chainage"].values) / 1000.0
    length = np.asarray(screen["length"].values) / 1000.0
    grounds = np.asarray(screen["ground"].values).astype(str)
    for ax in axes:
        for g, c in GROUND_COLORS.items():
            for a, w in zip(x0[grounds == g], length[grounds == g], strict=True):
                ax.axvspan(a, a + w + 0.006, color=c, lw=0, zorder=0)


def reference_step(screen) -> int:
    """Ladder step at which the weakest location first reaches RSI >= 1 (for the stacked panel)."""
    li = np.asarray(screen["limit_index"].values)
    ok = li[li >= 0]
    return int(ok.min()) if ok.size else int(screen.sizes["scale"]) - 1


def fig11(screen, precise: dict | None, path: str | Path, step: int | None = None) -> Path:
    """Draw the Fig. 11-style figure (see module docstring) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    step = reference_step(screen) if step is None else int(step)
    x0 = np.asarray(screen["chainage"].values) / 1000.0
    length = np.asarray(screen["length"].values) / 1000.0
    xc = x0 + 0.5 * length
    types = np.asarray(screen["type"].values).astype(str)
    grounds = np.asarray(screen["ground"].values).astype(str)
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1.3, 1.4]})
    shade_grounds(axes, screen)
    ax = axes[0]
    for t, c in TYPE_COLORS.items():
        m = types == t
        ax.bar(xc[m], np.asarray(screen["height"].values)[m], width=length[m], color=c,
               label=t.replace("_", " "), align="center")
    ax.set_ylabel("height (m)")
    ax.legend(loc="upper left", ncol=4, fontsize=8)
    starts = [0]
    for k in range(1, grounds.size):
        if grounds[k] != grounds[k - 1]:
            starts.append(k)
    for k in starts:  # ground types above the first panel
        ax.text(x0[k], 1.01, grounds[k], fontsize=8, va="bottom", transform=ax.get_xaxis_transform())
    ax = axes[1]
    ax.plot(xc, screen["khy"].values, "o", ms=3, color="tab:purple", label="khy")
    ax.set_ylabel("yield coefficient khy")
    ax2 = ax.twinx()
    ax2.plot(xc, screen["teq"].values, "s", ms=3, color="tab:orange", label="Teq")
    ax2.set_ylabel("Teq (s)")
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    ax = axes[2]
    vib = np.asarray(screen["vibration_contribution"].values)[:, step]
    dif = np.asarray(screen["differential_contribution"].values)[:, step]
    scale = float(screen["scale"].values[step])
    ax.bar(xc, vib, width=length, color="tab:blue", label=r"vibration $(\alpha_r/\alpha_{lim})^{0.7}$")
    ax.bar(xc, dif, width=length, bottom=vib, color="tab:red",
           label=r"differential $(\theta_r/\theta_{lim})^{1.8}$")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_ylabel(f"RSI contributions\n(factor {scale:.3g})")
    ax.legend(loc="upper left", fontsize=8)
    ax = axes[3]
    ax.plot(xc, screen["limit_scale_interp"].values, "-", color="tab:blue", lw=1,
            label="limit by proposed method (RSI = 1)")
    if precise is not None:
        ids = list(np.asarray(screen["structure"].values).astype(str))
        pos = [ids.index(s) for s in precise["structure"]]
        lim = precise["limit"]
        ax.plot(xc[pos], lim, "v", ms=4, color="tab:red", label="limit by running check")
        none = np.isnan(lim) & precise["complete"]
        if none.any():
            ax.plot(xc[pos][none], np.full(none.sum(), float(screen["scale"].values[-1])), "^",
                    ms=4, color="tab:red", mfc="none", label="no derailment up to the ladder top")
    ax.set_yscale("log")
    ax.set_ylabel("amplitude factor at\nthe derailment limit")
    ax.set_xlabel("location (km)")
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(f"{screen.attrs.get('line_name', 'line')}: SYNTHETIC line (ground types on "
                 "top, shaded), type "
                 f"{screen.attrs.get('vehicle', '')} at {screen.attrs.get('speed_kmh', 0):g} km/h "
                 f"(cf. Tokunaga et al. 2021 Fig. 11)", fontsize=10)
    fig.tight_layout()
    p = Path(path)
    fig.savefig(p, dpi=120)
    plt.close(fig)
    return p


def _share_at_limit(screen, i: int) -> float:
    k = int(screen["limit_index"].values[i])
    if k < 0:
        return math.nan
    v = float(screen["vibration_contribution"].values[i, k])
    d = float(screen["differential_contribution"].values[i, k])
    return d / (v + d) if v + d > 0 else math.nan


def write_report(out: str | Path, screen, check=None, n: int = 10, timings: dict | None = None
                 ) -> dict:
    """Write ``line-report.md``, ``line-report.json`` and ``line-fig11.png`` into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ids_all = list(np.asarray(screen["structure"].values).astype(str))
    s_lim = np.asarray(screen["limit_scale_interp"].values, float)
    s_step = np.asarray(screen["limit_scale"].values, float)
    precise = precise_limits(check) if check is not None else None
    fig = fig11(screen, precise, out / "line-fig11.png")
    rep: dict = {"line": screen.attrs.get("line_file"), "line_sha256": screen.attrs.get("line_sha256"),
                 "speed_kmh": screen.attrs.get("speed_kmh"), "limits": screen.attrs.get("limits"),
                 "figure": fig.name, "timings_s": timings or {}}
    rows = []
    if precise is not None:
        pos = [ids_all.index(s) for s in precise["structure"]]
        # weakest lists: the screening's interpolated RSI = 1 crossing; the check's smallest
        # derailing step over the offsets (ties ordered by the mean over the offsets)
        agr = check_agreement(screen, precise, n)
        agr_step = agreement(precise["structure"], s_step[pos], precise["limit"], n)
        rep["agreement"] = agr
        rep["spearman_steps"] = agr_step["spearman"]
        rep["n_incomplete"] = int(np.sum(~precise["complete"]))
        plim = dict(zip(precise["structure"], precise["limit"], strict=True))
        from sweep.report.fragility import line_figure, line_summary

        rep["fragility"], lf = line_summary(screen, check, n)
        rep["fragility_figure"] = line_figure(screen, lf, out / "line-fragility.png").name
    else:
        plim = {}
    order = np.argsort(np.where(np.isnan(s_lim), np.inf, s_lim), kind="stable")
    for i in order:
        sid = ids_all[i]
        rows.append({"id": sid, "km": float(screen["chainage"].values[i]) / 1000.0,
                     "type": str(screen["type"].values[i]), "ground": str(screen["ground"].values[i]),
                     "screening_limit": float(s_lim[i]), "screening_step_limit": float(s_step[i]),
                     "differential_share": _share_at_limit(screen, int(i)),
                     "precise_limit": float(plim.get(sid, math.nan))})
    rep["locations"] = rows
    (out / "line-report.json").write_text(json.dumps(rep, indent=1, default=float))
    md = _markdown(rep, n)
    (out / "line-report.md").write_text(md)
    return rep


def _f(x: float, fmt: str = ".3g") -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def _markdown(rep: dict, n: int) -> str:
    lines = [f"# Line screening report: {rep['line']}", "",
             "SYNTHETIC line and SYNTHETIC ground motions (see docs/line.md).", "",
             "![Fig. 11](line-fig11.png)", ""]
    agr = rep.get("agreement")
    if agr:
        lines += [f"Weakest {agr['n']} locations by each method (limit amplitude factor: the "
                  "proposed method's RSI = 1 crossing, the running check's smallest derailing "
                  "ladder step over the offsets, ties by their mean; hit = in both lists):", "",
                  "| rank | proposed method | factor | hit | running check | factor | hit |",
                  "|---|---|---|---|---|---|---|"]
        by_id = {r["id"]: r for r in rep["locations"]}
        for k in range(agr["n"]):
            a, b = agr["weakest_screening"][k], agr["weakest_precise"][k]
            lines.append(f"| {k + 1} | {a} ({by_id[a]['type']}, km {by_id[a]['km']:.2f}) | "
                         f"{_f(by_id[a]['screening_limit'])} | "
                         f"{'yes' if a in agr['hits'] else 'no'} | {b} ({by_id[b]['type']}, km "
                         f"{by_id[b]['km']:.2f}) | {_f(by_id[b]['precise_limit'])} | "
                         f"{'yes' if b in agr['hits'] else 'no'} |")
        ratio = agr["ratio_precise_over_screening"]
        lines += ["", f"Hits: {len(agr['hits'])} of {agr['n']} ({', '.join(agr['hits']) or '—'}); "
                  f"misses of the proposed method: {', '.join(agr['misses_screening']) or '—'}; "
                  f"missed by it: {', '.join(agr['misses_precise']) or '—'}.",
                  f"Spearman rank correlation over {agr['n_locations']} locations: "
                  f"{agr['spearman']:.3f} (RSI = 1 crossing vs the check's limit step; "
                  f"{rep['spearman_steps']:.3f} with the screening's ladder step). "
                  "Running-check limit / screening limit: median "
                  f"{_f(ratio['median'])}, range {_f(ratio['min'])}–{_f(ratio['max'])}; "
                  f"{agr['n_precise_limit']} of {agr['n_locations']} locations derail on the ladder.",
                  ""]
    fr = rep.get("fragility")
    if fr:
        from sweep.report.fragility import line_paragraph

        lines += ["## P(derail) along the line", "", f"![P(derail)]({rep['fragility_figure']})",
                  "", line_paragraph(fr), ""]
    lines += ["| id | km | type | ground | screening limit (RSI = 1) | differential share at it "
              "| running-check limit |", "|---|---|---|---|---|---|---|"]
    for r in rep["locations"][: max(n, 20)]:
        lines.append(f"| {r['id']} | {r['km']:.3f} | {r['type']} | {r['ground']} | "
                     f"{_f(r['screening_limit'])} | {_f(r['differential_share'], '.0%')} | "
                     f"{_f(r['precise_limit'])} |")
    if rep.get("timings_s"):
        lines += ["", "Wall times: " + ", ".join(f"{k} {v:.1f} s" for k, v in rep["timings_s"].items())]
    return "\n".join(lines) + "\n"

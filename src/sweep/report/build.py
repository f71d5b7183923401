"""``analyze(out_dir)``: limits stores, statistics, fits, figures and report.md/html/json.

The report puts every headline number beside the paper's (Tokunaga et al. 2021) with the
difference and a one-line reading. Our vehicle, structure and contact models are our own, so
the numbers are expected to differ; the report says by how much.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import re
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sweep.analysis import fit as F
from sweep.analysis.limits import open_study, study_limits, write_limits
from sweep.analysis.stats import (
    FS_RANGES,
    INDICES,
    cluster_weights,
    interval,
    limit_table,
    variation_stats,
    weighted_cov,
    weighted_mean,
)
from sweep.schema import STATUS_NAMES

STUDIES = ("vibration", "differential", "coupled")
RANGE_LABELS = ("fs<0.5", "0.5<=fs<1.6", "fs>=1.6")


def _num(x: Any) -> Any:
    """JSON-safe number: floats rounded to 6 significant digits, NaN/inf -> None."""
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_num(v) for v in x]
    if isinstance(x, dict):
        return {k: _num(v) for k, v in x.items()}
    if isinstance(x, (np.integer, int)) and not isinstance(x, bool):
        return int(x)
    if isinstance(x, (np.floating, float)):
        return float(f"{float(x):.6g}") if math.isfinite(float(x)) else None
    if isinstance(x, (xr.DataArray, np.generic)):
        return _num(np.asarray(x).tolist())
    return x


def store_summary(ds: xr.Dataset, lim: xr.Dataset, path: Path) -> dict:
    """Grid, case counts by status, provenance and line counts of one study store."""
    st = np.asarray(ds["status"].values)
    counts = {name: int(np.sum(st == code)) for code, name in STATUS_NAMES.items()}
    return {
        "path": path.name, "search": ds.attrs.get("search"), "preset": ds.attrs.get("preset"),
        "config_hash": ds.attrs.get("config_hash"), "code_version": ds.attrs.get("code_version"),
        "grid": {d: int(n) for d, n in ds["status"].sizes.items()},
        "status_counts": counts, "n_lines": int(lim["censored"].size),
        "n_censored": int(lim["censored"].sum()), "n_non_monotone": int((~lim["monotone"]).sum()),
        "n_uncertain": int(lim["uncertain"].sum()),
    }


def relabel_out(config_yaml: str, label: str) -> str:
    r"""``config_yaml`` with its top-level ``out:`` value replaced by ``label``.

    ``out`` is where the run wrote, a path of that machine; the config hash leaves it out
    (:data:`sweep.engine.store.HASH_EXCLUDE`), so a committed report may name it by a label.

    Examples
    --------
    >>> relabel_out("cluster: local\nout: runs/paper\nsearch: adaptive\n", "paper")
    'cluster: local\nout: paper\nsearch: adaptive\n'
    """
    return re.sub(r"(?m)^out: .*$", lambda _: f"out: {label}", config_yaml)


def load_limits(out_dir: Path, dest: Path | None = None, out_label: str | None = None
                ) -> tuple[dict, dict, list[str]]:
    """Compute the limits of every study store in ``out_dir``; write them to ``dest``.

    With ``out_label``, the written cubes' ``config_yaml`` names the results folder by that
    label (:func:`relabel_out`) and carry ``out_relabelled``.

    Returns
    -------
    limits : dict
        study -> limits dataset.
    studies : dict
        study -> :func:`store_summary` (``{'present': False}`` for a missing store).
    notes : list of str
        What could not be done, and why.
    """
    limits, studies, notes = {}, {}, []
    for name in ("differential", "vibration", "coupled"):  # coupled needs the differential
        path = out_dir / f"{name}.zarr"
        if not path.exists():
            studies[name] = {"present": False}
            notes.append(f"{name} study: no store at {path}; its results are missing below")
            continue
        ds = open_study(path)
        lim = study_limits(ds, limits.get("differential"))
        if out_label is not None and "config_yaml" in lim.attrs:
            lim.attrs["config_yaml"] = relabel_out(lim.attrs["config_yaml"], out_label)
            lim.attrs["out_relabelled"] = f"config_yaml's out is the label {out_label!r}"
        write_limits(lim, (dest or out_dir) / f"{name}-limits.zarr")
        limits[name] = lim
        studies[name] = {"present": True, **store_summary(ds, lim, path)}
        if lim.attrs.get("notes"):
            notes.append(f"{name} study: {lim.attrs['notes']}")
    return limits, studies, notes


def vibration_headlines(vlim: xr.Dataset, n_boot: int, seed: int, tau: float) -> tuple[dict, dict]:
    """Headline numbers of the vibration study and the objects its figures need."""
    table = limit_table(vlim)
    out: dict[str, Any] = {"n_seismic_limits": int(table.sizes["line"])}
    if table.sizes["line"] == 0:
        return out, {"table": table}
    stats = variation_stats(table)
    ranges = variation_stats(table, edges=FS_RANGES)
    fs = table["fs"].values
    low = fs < 0.5
    w = cluster_weights(table["wave"].values, n_boot, seed)
    for var in ("psa", "psa_rel"):
        x = np.where(low, table[var].values, np.nan)
        key = "psa_level_fs_below_0_5" if var == "psa" else "psa_rel_level_fs_below_0_5"
        out[key] = float(np.nanmean(x)) if low.any() else math.nan
        out[f"{key}_ci"] = interval(weighted_mean(x, w))
    out["n_fs_below_0_5"] = int(low.sum())
    out["cov"] = {v: dict(zip(stats["fs_bin"].values.tolist(),
                              stats[v].sel(khy_group="all", stat="cov").values.tolist(),
                              strict=True)) for v in INDICES}
    out["cov_by_khy"] = {v: {g: dict(zip(stats["fs_bin"].values.tolist(),
                                         stats[v].sel(khy_group=g, stat="cov").values.tolist(),
                                         strict=True))
                             for g in stats["khy_group"].values.tolist()} for v in INDICES}
    out.update(cov_summary(table, stats, ranges, w))
    eq2 = F.fit_eq2(table, tau=tau, n_boot=n_boot, seed=seed)
    lowo = F.leave_one_wave_out(table, tau=tau)
    out.update(share_below_eq2=float(eq2["share_below_paper"]),
               share_below_eq2_fit=float(eq2["share_below_fit"]),
               lowo_share_below=dict(zip(lowo["wave"].values.tolist(), lowo.values.tolist(),
                                         strict=True)),
               lowo_mean=float(np.nanmean(lowo.values)) if lowo.size else math.nan)
    fits = {f"eq2_{k}": float(eq2[k]) for k in ("c1", "c3", "s4")}
    fits.update({f"eq2_{k}_ci": eq2[f"{k}_ci"].values.tolist() for k in ("c1", "c3", "s4")})
    fits.update(eq2_tau=tau, eq2_n=eq2.attrs["n"], eq2_n_waves=eq2.attrs["n_waves"],
                eq2_teq_range=[eq2.attrs["teq_min"], eq2.attrs["teq_max"]],
                eq2_n_outside_range=eq2.attrs["n_outside_range"])
    out["fits"] = fits
    out["stats_psa_all"] = {s: stats["psa"].sel(khy_group="all", stat=s).values.tolist()
                            for s in ("count", "mean", "q05", "q95")}
    return out, {"table": table, "stats": stats, "eq2": eq2}


def cov_summary(table: xr.Dataset, stats: xr.Dataset, ranges: xr.Dataset, w: np.ndarray
                ) -> dict:
    """COV per paper fs range: the median of the per-bin COVs (Fig. 7 reading) with a CI.

    Bins with at least 3 limits count; a bin belongs to the range holding its mid-point. Also
    returned: the COV pooled over each range (``cov_ranges_pooled``) and the median over all
    bins (``cov_bin_median``).
    """
    fs = table["fs"].values
    lo_b, hi_b = stats["fs_lo"].values, stats["fs_hi"].values
    mid = 0.5 * (lo_b + hi_b)
    out: dict[str, dict] = {"cov_ranges": {}, "cov_ranges_ci": {}, "cov_ranges_pooled": {},
                            "cov_bin_median": {}}
    for v in INDICES:
        s = stats[v].sel(khy_group="all")
        cov, enough = s.sel(stat="cov").values, s.sel(stat="count").values >= 3
        boot = np.stack([weighted_cov(np.where((fs >= a) & (fs < b), table[v].values, np.nan),
                                      w) for a, b in zip(lo_b, hi_b, strict=True)], axis=1)
        med, ci = {}, {}
        for lab, a, b in zip(RANGE_LABELS, FS_RANGES[:-1], FS_RANGES[1:], strict=True):
            sel = enough & (mid >= a) & (mid < b)
            med[lab] = float(np.nanmedian(cov[sel])) if sel.any() else math.nan
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN resamples
                ci[lab] = interval(np.nanmedian(boot[:, sel], axis=1)) if sel.any() else \
                    [math.nan, math.nan]
        out["cov_ranges"][v], out["cov_ranges_ci"][v] = med, ci
        out["cov_ranges_pooled"][v] = dict(zip(RANGE_LABELS, ranges[v].sel(
            khy_group="all", stat="cov").values.tolist(), strict=True))
        out["cov_bin_median"][v] = float(np.nanmedian(cov[enough])) if enough.any() else math.nan
    return out


def differential_headlines(dlim: xr.Dataset, n_boot: int, seed: int) -> tuple[dict, dict]:
    """θ_lim0 = C/V fits and the multiple-angle factor."""
    out: dict[str, Any] = {}
    theta = None
    if "single" in dlim["shape_kind"].values:
        theta = F.fit_theta_c(dlim, n_boot=n_boot, seed=seed)
        for k in ("c_lower", "c_lsq"):
            name = "theta_c_lower" if k == "c_lower" else "theta_c_lsq"
            out[name] = float(theta[k].sel(group="all"))
            out[f"{name}_ci"] = theta[f"{k}_ci"].sel(group="all").values.tolist()
            out[f"{name}_by_vehicle"] = {g: float(theta[k].sel(group=g))
                                         for g in theta["group"].values if g != "all"}
        out["theta_n"] = int(theta["n"].sel(group="all"))
        out["theta_n_censored"] = int(theta["n_censored"].sel(group="all"))
    mf = F.multiple_factor(dlim, n_boot=n_boot, seed=seed)
    if "max_factor" in mf:
        out["multiple_factor"] = float(mf["max_factor"])
        out["multiple_factor_ci"] = mf["max_factor_ci"].values.tolist()
        out["multiple_factor_shape"] = mf.attrs["max_shape"]
        out["multiple_factor_by_shape"] = dict(zip(mf["shape"].values.tolist(),
                                                   mf["factor"].values.tolist(), strict=True))
    return out, {"theta": theta}


def coupled_headlines(clim: xr.Dataset, n_boot: int, seed: int, tau: float) -> tuple[dict, dict]:
    """Interaction exponents and exceedance probabilities."""
    inter = F.fit_interaction(clim, tau=tau, n_boot=n_boot, seed=seed)
    out = {"interaction_a": float(inter["a"]), "interaction_a_ci": inter["a_ci"].values.tolist(),
           "interaction_b": float(inter["b"]), "interaction_b_ci": inter["b_ci"].values.tolist(),
           "exceedance_paper_curve": float(inter["exceedance_paper"]),
           "exceedance_fitted_curve": float(inter["exceedance_fit"]),
           "interaction_n": inter.attrs.get("n", 0), "interaction_tau": tau}
    return out, {"points": F.interaction_points(clim), "inter": inter}


# ------------------------------------------------------------------------------------------
# comparison with the paper
# ------------------------------------------------------------------------------------------
def _diff(ours: float | None, paper: float | tuple[float, float]) -> float | None:
    """ours - paper; for a paper range, the distance outside it (0 inside)."""
    if not isinstance(ours, (int, float)) or not math.isfinite(ours):
        return None
    if isinstance(paper, tuple):
        lo, hi = paper
        return 0.0 if lo <= ours <= hi else (ours - hi if ours > hi else ours - lo)
    return ours - paper


def _row(quantity: str, paper: Any, ours: Any, unit: str, reading: str,
         ci: list | None = None) -> dict:
    return {"quantity": quantity, "paper": paper, "ours": ours, "ours_ci": ci, "unit": unit,
            "difference": _diff(ours, paper), "reading": reading}


def _side(d: float | None, tol: float, unit: str, paper: Any = None, ci: list | None = None
          ) -> str:
    """One-line verdict: agrees / consistent within our CI / above or below by how much."""
    if d is None:
        return "not available from these stores"
    if abs(d) <= tol:
        return "agrees with the paper"
    if ci and ci[0] is not None and paper is not None and not isinstance(paper, str):
        lo, hi = (paper, paper) if not isinstance(paper, tuple) else paper
        if lo <= ci[1] and hi >= ci[0]:
            return "consistent with the paper: its value lies inside our 90 % CI"
    u = "" if unit in ("1", "") else f" {unit}"
    return f"{'above' if d > 0 else 'below'} the paper by {abs(d):.3g}{u}"


def comparison(h: dict) -> list[dict]:
    """Rows: each headline number beside the paper's, the difference and a one-line reading."""
    P, rows = F.PAPER, []
    g = h.get
    lvl = g("psa_level_fs_below_0_5")
    rows.append(_row("PSA limit level, fs < 0.5 Hz (absolute PSA)", P["psa_level_fs_below_0_5"],
                     lvl, "m/s^2", _side(_diff(lvl, P["psa_level_fs_below_0_5"]), 0.0, "m/s^2",
                                         P["psa_level_fs_below_0_5"],
                                         g("psa_level_fs_below_0_5_ci")),
                     g("psa_level_fs_below_0_5_ci")))
    rel = g("psa_rel_level_fs_below_0_5")
    rows.append(_row("PSA limit level, fs < 0.5 Hz (PSA relative to the base)",
                     P["psa_level_fs_below_0_5"], rel, "m/s^2",
                     _side(_diff(rel, P["psa_level_fs_below_0_5"]), 0.0, "m/s^2",
                           P["psa_level_fs_below_0_5"], g("psa_rel_level_fs_below_0_5_ci"))
                     + " (the paper's wording: relative to the input point)",
                     g("psa_rel_level_fs_below_0_5_ci")))
    cr = g("cov_ranges") or {}
    bands = [("psa", "fs<0.5", (0.05, 0.10)), ("psa", "0.5<=fs<1.6", (0.10, 0.20)),
             ("psa", "fs>=1.6", (0.30, 0.50)), ("si", "fs>=1.6", (0.15, 0.25))]
    for var, rng, band in bands:  # "about 20 %" read as 15-25 %
        v = (cr.get(var) or {}).get(rng)
        ci = ((g("cov_ranges_ci") or {}).get(var) or {}).get(rng)
        rows.append(_row(f"COV of {var.upper()} at the limit, {rng} Hz (median of bins)",
                         band, v, "1",
                         _side(_diff(v, band), 0.0, "1", band, ci), ci))
    for var in ("psv", "psd"):  # "about 50 %" read as 45-55 %
        v = (g("cov_bin_median") or {}).get(var)
        rows.append(_row(f"COV of {var.upper()} at the limit, median over the 0.25 Hz fs bins",
                         (0.45, 0.55), v, "1", _side(_diff(v, (0.45, 0.55)), 0.0, "1")))
    mid = {v: (cr.get(v) or {}).get("0.5<=fs<1.6") for v in INDICES if v != "psa_rel"}
    finite = {k: v for k, v in mid.items() if v is not None and math.isfinite(v)}
    smallest = min(finite, key=finite.get) if finite else None
    rows.append(_row("index with the smallest COV in 0.5 < fs < 1.6 Hz", "psa", smallest, "",
                     "same as the paper" if smallest == "psa" else
                     f"differs: {smallest} varies least in our limits" if smallest else
                     "not available"))
    for key, label, unit, ref, tol in (
            ("share_below_eq2", "share of seismic limits with PSA below Eq. (2)", "1", 0.0, 0.0),
            ("theta_c_lower", "C of θ_lim0 = C/V, lower envelope", "mrad km/h", P["theta_c"], 0),
            ("theta_c_lsq", "C of θ_lim0 = C/V, least squares", "mrad km/h", P["theta_c"], 0),
            ("multiple_factor", "multiple-angle factor θ_lim(single)/θ_lim(multiple), max over "
             "shapes", "1", P["multiple_factor"], 0.0),
            ("interaction_a", "interaction exponent a (A^a)", "1", P["interaction_a"], 0.0),
            ("interaction_b", "interaction exponent b (Θ^b)", "1", P["interaction_b"], 0.0),
            ("exceedance_paper_curve", "exceedance of the paper's curve (single angle)", "1",
             P["exceedance"], 0.005),
            ("exceedance_fitted_curve", "exceedance of our fitted curve (single angle)", "1",
             P["exceedance"], 0.0)):
        v = g(key)
        d = _diff(v, ref)
        ci = g(f"{key}_ci")
        reading = _side(d, tol, unit, ref, ci)
        if key == "share_below_eq2" and v is not None:
            reading = (f"{100 * v:.3g} % of our limits lie below the paper's almost-lower "
                       "limit (the paper: about none)")
        elif key == "theta_c_lower" and v is not None:
            reading = ("the paper's 4700/V is " + ("below" if v >= ref else "above") +
                       " all our single-angle limits in 120-500 km/h")
        elif key == "multiple_factor" and v is not None:
            reading += ("; multiple angles are milder than one in our model" if v < 1 else
                        f"; worst shape {g('multiple_factor_shape')}")
        elif key == "exceedance_fitted_curve" and v is not None:
            reading = (f"near 1 - tau = {1 - h.get('interaction_tau', 0.1):.2g} by construction "
                       "(a low-quantile fit)")
        rows.append(_row(label, 0.0 if key == "share_below_eq2" else ref, v, unit, reading, ci))
    return rows


# ------------------------------------------------------------------------------------------
# writers
# ------------------------------------------------------------------------------------------
def _fmt(x: Any, unit: str = "") -> str:
    if x is None:
        return "n/a"
    if isinstance(x, (tuple, list)):
        return "-".join(_fmt(v, unit) for v in x)
    if isinstance(x, float):
        if not math.isfinite(x):
            return "n/a"
        return f"{x:.3g}" if unit != "mrad km/h" else f"{x:.0f}"
    return str(x)


def _blocks(rep: dict) -> list[tuple]:
    """The report as blocks: ('h', level, text), ('p', text), ('table', header, rows),
    ('fig', path, caption)."""
    b: list[tuple] = [("h", 1, "railsweep reproduction report"),
                      ("p", f"Output folder `{rep['out_dir']}`, analysed {rep['created']} in "
                       f"{rep['timing_s']:.1f} s (bootstrap: {rep['settings']['n_boot']} "
                       f"resamples, seed {rep['settings']['seed']}). Reference: Tokunaga, "
                       "Narita, Goto, QR of RTRI 62(2), 2021. Our vehicle, structure and "
                       "contact models are our own (see docs/vehicle-model.md), so the numbers "
                       "differ from the paper's; the table says by how much.")]
    codes = rep.get("code_versions") or []
    if len(codes) == 1:
        b.append(("p", f"Code version of every store: `{codes[0]}`."))
    prov = rep.get("provenance") or {}
    if prov.get("command"):
        b.append(("p", f"Made by `{prov['command']}`."))
    if prov.get("analysis_code_version"):
        b.append(("p", f"Analysed (no case run) by the analysis code of "
                  f"`{prov['analysis_code_version']}`; the cases' summed wall time is "
                  f"{prov.get('case_wall_time_s', 0) / 3600:.2f} core-hours."))
    if prov.get("dirty_diff_sha256"):
        b.append(("p", "**Made from an uncommitted tree** (diff SHA-256 "
                  f"`{prov['dirty_diff_sha256'][:16]}`): these numbers are not those of any "
                  "commit."))
    for n in rep["notes"]:
        b.append(("p", f"Note: {n}"))
    b.append(("h", 2, "Headline numbers beside the paper"))
    rows = [[r["quantity"], _fmt(r["paper"], r["unit"]),
             _fmt(r["ours"], r["unit"]) + (f" [{_fmt(r['ours_ci'][0], r['unit'])}, "
                                           f"{_fmt(r['ours_ci'][1], r['unit'])}]"
                                           if r.get("ours_ci") and r["ours_ci"][0] is not None
                                           else ""),
             _fmt(r["difference"], r["unit"]), r["unit"], r["reading"]]
            for r in rep["comparison"]]
    b.append(("table", ["quantity", "paper", "ours [90 % CI]", "difference", "unit", "reading"],
              rows))
    b.append(("p", "PSA is the absolute peak acceleration of the structure top (what the train "
              "rides on, and what α_r in Eq. 1 is measured as); the same statistics with PSA "
              "relative to the base are in report.json (`psa_rel_level_fs_below_0_5`, "
              "`cov_ranges.psa_rel`). Fractions are 0-1. Censored lines (no derailment inside "
              "the ladder) are counted, not used; see docs/analysis.md for every definition."))
    f = rep.get("fits") or {}
    if f:
        b.append(("h", 2, "Fitted limits"))
        b.append(("p", f"Eq. (2) refitted as the {f.get('eq2_tau')} quantile of PSA at the limit "
                  f"({f.get('eq2_n')} limits of {f.get('eq2_n_waves')} waves): plateau c1 = "
                  f"{_fmt(f.get('eq2_c1'))} m/s² (paper 7.22) on 0.1-0.4 s, plateau c3 = "
                  f"{_fmt(f.get('eq2_c3'))} m/s² (paper 3.56) on 1.5-2.0 s, slope s4 = "
                  f"{_fmt(f.get('eq2_s4'))} m/s³ (paper 1.04) beyond 2.0 s (our limits span T'eq "
                  f"{_fmt((f.get('eq2_teq_range') or [None])[0])}-"
                  f"{_fmt((f.get('eq2_teq_range') or [None, None])[1])} s); share of our "
                  f"limits below it {_fmt(rep.get('share_below_eq2_fit'))}, out of sample "
                  f"(leave one wave out) {_fmt(rep.get('lowo_mean'))} on average."))
    if rep.get("multiple_factor_by_shape"):
        b.append(("table", ["shape", "θ_lim(single)/θ_lim(shape)"],
                  [[k, _fmt(v)] for k, v in rep["multiple_factor_by_shape"].items()]))
    if (rep.get("fragility") or {}).get("classes") is not None:
        from sweep.report.fragility import fragility_blocks

        b += fragility_blocks(rep["fragility"])
    ln = (rep.get("fragility") or {}).get("line")
    if ln:
        from sweep.report.fragility import line_paragraph

        b.append(("h", 3, "P(derail) along the line"))
        b.append(("p", f"Line `{ln['folder']}`. " + line_paragraph(ln)))
    lv = rep.get("line_verification")
    if lv:
        w, c = lv["whole_line"], lv["per_location"]
        b.append(("h", 3, "Line verification: the whole-line running analysis"))
        b.append(("p", f"Line `{lv['folder']}` (SYNTHETIC; docs/line-verification.md). The car "
                  f"runs the whole line through the record, entering it at {w['n_t0']} times: "
                  f"the line's limit is factor {_fmt(w['line_limit'])}, {_fmt(w['line_ratio'])}× "
                  "the screening's smallest RSI = 1 factor; each entry's limit over the RSI = 1 "
                  "factor of the structure where it derails: median "
                  f"{_fmt(w['ratio_limit_over_rsi1']['median'])} (range "
                  f"{_fmt(w['ratio_limit_over_rsi1']['min'])}–"
                  f"{_fmt(w['ratio_limit_over_rsi1']['max'])}); {len(w['hits'])} of the "
                  f"screening's {w['n']} weakest among the derailment sites, "
                  f"{_fmt(w['share_at_weakest'])} of the limit derailments at them. The "
                  "per-location check: median ratio "
                  f"{_fmt(c['ratio_precise_over_screening']['median'])} (range "
                  f"{_fmt(c['ratio_precise_over_screening']['min'])}–"
                  f"{_fmt(c['ratio_precise_over_screening']['max'])}), Spearman "
                  f"{_fmt(c['spearman'])} over {c['n_locations']} locations, "
                  f"{len(c['hits'])} of {c['n']} weakest common."))
    b.append(("h", 2, "Figures"))
    for path, cap in rep["figures"]:
        b.append(("fig", path, cap))
    b.append(("h", 2, "Stores"))
    srows = []
    for name, s in rep["studies"].items():
        if not s.get("present"):
            srows.append([name, "missing", "", "", "", "", ""])
            continue
        grid = " × ".join(f"{d}({n})" for d, n in s["grid"].items())
        counts = ", ".join(f"{k} {v:,}" for k, v in s["status_counts"].items() if v)
        srows.append([name, f"{s['search']} / {s['preset']}", grid, counts,
                      f"{s['n_lines']} ({s['n_censored']} censored, {s['n_non_monotone']} "
                      f"non-monotone, {s['n_uncertain']} uncertain)", s["config_hash"],
                      s["code_version"]])
    b.append(("table", ["study", "search / preset", "grid", "cases by status", "limit lines",
                        "config hash", "code version"], srows))
    return b


def write_markdown(rep: dict, path: Path) -> Path:
    """report.md (figures linked by relative path)."""
    lines = []
    for blk in _blocks(rep):
        if blk[0] == "h":
            lines += ["#" * blk[1] + " " + blk[2], ""]
        elif blk[0] == "p":
            lines += [blk[1], ""]
        elif blk[0] == "table":
            lines.append("| " + " | ".join(blk[1]) + " |")
            lines.append("|" + "---|" * len(blk[1]))
            lines += ["| " + " | ".join(str(c).replace("|", "/") for c in r) + " |"
                      for r in blk[2]]
            lines.append("")
        else:
            lines += [f"![{blk[2]}]({blk[1]})", "", f"*{blk[2]}*", ""]
    path.write_text("\n".join(lines))
    return path


def write_html(rep: dict, path: Path) -> Path:
    """report.html, self-contained (PNG figures embedded as data URIs)."""
    e = html.escape
    body = []
    for blk in _blocks(rep):
        if blk[0] == "h":
            body.append(f"<h{blk[1]}>{e(blk[2])}</h{blk[1]}>")
        elif blk[0] == "p":
            body.append(f"<p>{e(blk[1])}</p>")
        elif blk[0] == "table":
            head = "".join(f"<th>{e(h)}</th>" for h in blk[1])
            rows = "".join("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in r) + "</tr>"
                           for r in blk[2])
            body.append(f"<table><tr>{head}</tr>{rows}</table>")
        else:
            data = base64.b64encode((path.parent / blk[1]).read_bytes()).decode()
            body.append(f'<figure><img alt="{e(blk[2])}" src="data:image/png;base64,{data}">'
                        f"<figcaption>{e(blk[2])}</figcaption></figure>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:"
             "collapse;font-size:0.85em}td,th{border:1px solid #ccc;padding:3px 6px;"
             "vertical-align:top}img{max-width:100%}")
    path.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>railsweep "
                    f"report</title><style>{style}</style></head><body>{''.join(body)}"
                    "</body></html>")
    return path


def _figures(out_dir: Path, parts: dict, limits: dict) -> list[tuple[str, str]]:
    from sweep.report import figures as G

    folder = out_dir / "figures"
    made: list[tuple[str, str]] = []

    def add(fig, name: str, caption: str) -> None:
        G.save(fig, folder, name)
        made.append((f"figures/{name}.png", caption))

    if "stats" in parts:
        add(G.fig6(parts["table"], parts["stats"]), "fig6-limits-vs-fs",
            "Fig. 6: PSA, PSV, PSD and SI at the limit vs fs, by khy; mean and 90 % band")
        add(G.fig7(parts["stats"]), "fig7-cov-vs-fs",
            "Fig. 7: coefficient of variation of the limit values vs fs")
        add(G.fig_eq2(parts["table"], parts["eq2"]), "eq2-refit",
            "Eq. (2): PSA at the limit vs T'eq, the paper's curve and our refit (90 % CI)")
    if "differential" in limits:
        add(G.fig8(limits["differential"], parts.get("theta")), "fig8-theta-vs-speed",
            "Fig. 8: θ_lim vs V per vehicle and shape, with 4700/V and 4700/(1.6 V)")
    if "points" in parts:
        add(G.fig9(parts["points"], parts["inter"]), "fig9-interaction",
            "Fig. 9: A vs Θ of the single-angle coupled limits, the paper's curve and ours")
    if "fragility" in parts:
        from sweep.report.fragility import fragility_figures

        made += fragility_figures(parts["fragility"], parts["fragility_im"], folder, G.save)
    if "line_fragility" in parts:
        from sweep.report.fragility import line_figure

        folder.mkdir(parents=True, exist_ok=True)
        line_figure(*parts["line_fragility"], folder / "line-fragility.png")
        made.append(("figures/line-fragility.png", "P(derail | amplitude factor) along the "
                     "line from the running check, beside the RSI = 1 factor (Fig. 11 style)"))
    if "line_running" in parts:
        from sweep.report.line_running import fig11_running

        folder.mkdir(parents=True, exist_ok=True)
        screen, lim, precise = parts["line_running"]
        fig11_running(screen, lim, folder / "line-running-fig11.png", precise)
        made.append(("figures/line-running-fig11.png", "the whole-line running analysis: where "
                     "and at which factor the car derails for each entry time, over the RSI = 1 "
                     "factor (Fig. 11 style)"))
    return made


def _line_verification(screen, check, running, folder: str) -> tuple[dict, tuple]:
    """The whole-line analysis and the per-location check against the screening."""
    from sweep.report.line import check_agreement, precise_limits
    from sweep.report.line_running import running_agreement, running_limits

    lim = running_limits(running, screen)
    p = precise_limits(check)
    entry = {"folder": folder, "whole_line": running_agreement(screen, lim),
             "per_location": check_agreement(screen, p)}
    return entry, (screen, lim, p)


def analyze(out_dir: Path | str, n_boot: int = 200, seed: int = 0, tau_eq2: float = 0.05,
            tau_interaction: float = 0.10, figures: bool = True,
            report_dir: Path | str | None = None, out_label: str | None = None,
            provenance: dict | None = None, fragility: bool = True,
            fragility_im: str = "psa", fragility_by: tuple[str, ...] = ("khy", "feq"),
            line_dir: Path | str | None = None) -> dict:
    """Analyse the study stores in ``out_dir``: limits, statistics, fits, figures, report.

    Writes ``<out_dir>/<study>-limits.zarr`` for each study store found, ``figures/*.png|svg``,
    ``report.md``, ``report.html`` (self-contained) and ``report.json``. Missing studies are
    tolerated: their numbers are ``null`` and the report says so.

    Parameters
    ----------
    out_dir : Path or str
        Folder with ``vibration.zarr``, ``differential.zarr``, ``coupled.zarr`` (any subset).
    n_boot : int
        Bootstrap resamples of every confidence interval.
    seed : int
        Seed of the bootstrap.
    tau_eq2, tau_interaction : float
        Quantile levels of the Eq. (2) and interaction fits [1].
    figures : bool
        Draw the figures.
    report_dir : Path or str, optional
        Where the limits stores, figures and report go (default ``out_dir``; e.g. to keep a
        read-only results folder untouched).
    out_label : str, optional
        How the report names ``out_dir`` (default: the path as given). A committed report uses
        a label, so it names no folder of one machine.
    provenance : dict, optional
        Extra provenance for the report's header (e.g. the command that made it and the hash
        of an uncommitted diff), stored under ``"provenance"`` in report.json.
    fragility : bool
        Fit the fragilities of the vibration study (``fragility.zarr`` and a report section;
        :mod:`sweep.report.fragility`).
    fragility_im : str
        The IM the fragility table, curves and map show (every IM is fitted and ranked).
    fragility_by : tuple of str
        Fragility classes beside vehicle (``khy``, ``feq``, ``feq_band``).
    line_dir : Path or str, optional
        A ``railsweep line`` output folder (``line.zarr`` and ``line-screening.zarr``): adds
        P(derail) along the line to the fragility section.

    Returns
    -------
    dict
        The report (as in report.json).

    Raises
    ------
    FileNotFoundError
        ``out_dir`` holds none of the three stores.
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    if not any((out_dir / f"{s}.zarr").exists() for s in STUDIES):
        raise FileNotFoundError(f"out={out_dir}: no study store (vibration.zarr, "
                                "differential.zarr, coupled.zarr) to analyse")
    dest = Path(report_dir) if report_dir is not None else out_dir
    dest.mkdir(parents=True, exist_ok=True)
    limits, studies, notes = load_limits(out_dir, dest, out_label)
    head: dict[str, Any] = {}
    parts: dict[str, Any] = {}
    fits: dict[str, Any] = {}
    if "vibration" in limits:
        h, p = vibration_headlines(limits["vibration"], n_boot, seed, tau_eq2)
        fits.update(h.pop("fits", {}))
        head.update(h)
        parts.update(p)
        if not h.get("n_seismic_limits"):
            notes.append("vibration study: no seismic limit line derails; no statistics or "
                         "Eq. (2) fit")
    vib = open_study(out_dir / "vibration.zarr") if "vibration" in limits else None
    if fragility and vib is not None and "member" in vib.dims:
        notes.append("fragility: not fitted, the vibration store has ensemble members "
                     "(not built yet for ensembles)")
    elif fragility and vib is not None and head.get("n_seismic_limits"):
        from sweep.report.fragility import fragility_report

        entry, p = fragility_report(vib, limits["vibration"],
                                    dest, fragility_im, tuple(fragility_by), n_boot, seed,
                                    head.get("cov_ranges"))
        head["fragility"] = entry
        parts["fragility"] = p
        parts["fragility_im"] = fragility_im
    if line_dir is not None:
        ld = Path(line_dir)
        screen, check = (open_study(ld / "line-screening.zarr"), open_study(ld / "line.zarr"))
        if fragility:
            from sweep.report.fragility import line_summary

            line_entry, lf = line_summary(screen.load(), check.load())
            line_entry["folder"] = ld.name
            head.setdefault("fragility", {})["line"] = line_entry
            parts["line_fragility"] = (screen, lf)
        if (ld / "line_running.zarr").exists():  # the whole-line analysis (issue 19)
            head["line_verification"], parts["line_running"] = _line_verification(
                screen.load(), check.load(), open_study(ld / "line_running.zarr").load(), ld.name)
    if "differential" in limits:
        h, p = differential_headlines(limits["differential"], n_boot, seed)
        head.update(h)
        parts.update(p)
    if "coupled" in limits:
        h, p = coupled_headlines(limits["coupled"], n_boot, seed, tau_interaction)
        head.update(h)
        parts.update(p)
    keys = ("share_below_eq2", "psa_level_fs_below_0_5", "cov", "theta_c_lower", "theta_c_lsq",
            "multiple_factor", "interaction_a", "interaction_b", "exceedance_paper_curve",
            "exceedance_fitted_curve")
    for k in keys:
        head.setdefault(k, None)
    codes = sorted({str(st.get("code_version")) for st in studies.values() if st.get("present")})
    if len(codes) > 1:
        notes.append(f"the stores were written by {len(codes)} code versions ({'; '.join(codes)}); "
                     "rerun them from one clean commit to compare like with like")
    rep: dict[str, Any] = {
        "out_dir": out_label if out_label is not None else str(out_dir),
        "report_dir": "." if out_label is not None else str(dest),  # "." : beside this file
        "code_versions": codes,
        "provenance": provenance or {},
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "settings": {"n_boot": n_boot, "seed": seed, "tau_eq2": tau_eq2,
                     "tau_interaction": tau_interaction, "ci_level": F.CI_LEVEL,
                     "headline_psa": "absolute (psa)"},
        "paper": {k: v for k, v in F.PAPER.items()},
        "studies": studies, "missing_studies": [s for s in STUDIES if s not in limits],
        "notes": notes, **head, "fits": fits,
    }
    rep["comparison"] = comparison(rep)
    rep["figures"] = _figures(dest, parts, limits) if figures else []
    rep["timing_s"] = time.perf_counter() - t0
    rep = _num(rep)
    (dest / "report.json").write_text(json.dumps(rep, indent=1, ensure_ascii=False))
    write_markdown(rep, dest / "report.md")
    write_html(rep, dest / "report.html")
    return rep


def summary(rep: dict) -> str:
    """A few lines for the terminal: the headline numbers beside the paper's."""
    lines = [f"railsweep analyze: {rep['out_dir']} ({rep['timing_s']:.1f} s)"]
    for r in rep["comparison"]:
        ours = "n/a" if r["ours"] is None else (f"{r['ours']:.3g}" if isinstance(r["ours"], float)
                                                else str(r["ours"]))
        paper = r["paper"] if not isinstance(r["paper"], list) else \
            "-".join(f"{p:g}" for p in r["paper"])
        lines.append(f"  {r['quantity']:<66} ours {ours:>8}  paper {paper}")
    fr = rep.get("fragility") or {}
    for r in fr.get("ranking") or []:
        lines.append(f"  fragility {r['vehicle']} {r['band']:<13} IMs best first (LOWO log-loss): "
                     f"{', '.join(r['order'])}")
    if (fr.get("line") or {}).get("factor_p_line_half") is not None:
        ln = fr["line"]
        lines.append(f"  line: P(derail somewhere) reaches 1/2 at factor "
                     f"{ln['factor_p_line_half']:.3g}; the RSI's {ln['n_weakest']} weakest carry "
                     f"{ln['share_of_p_on_rsi_weakest']:.2g} of P there")
    for n in rep["notes"]:
        lines.append(f"  note: {n}")
    lines.append(f"  report: {Path(rep['report_dir']) / 'report.html'} (.md, .json)")
    return "\n".join(lines)

"""Which modelling assumption moves each headline (issue 16 item 4): one switch at a time.

    python workflows/attribution.py                        # every variant, then docs/fidelity.json
    python workflows/attribution.py --variants baseline,she --out results/attribution
    python workflows/attribution.py --analyze-only         # tables from the existing stores

Each variant is the baseline with one assumption switched (:data:`VARIANTS`: Hydra overrides).
Each runs through the sweep engine (``railsweep run`` semantics, ``search=adaptive``) on the
``attribution`` preset (conf/preset/attribution.yaml: 14 seismic waves and the sine ladder
0.5–2 Hz on khy linear, 0.3 and 0.7 at feq 0.5, 1, 1.5, 2, 3 and 10 Hz; kinks of four shapes
at 120/260/400 km/h; a coupled slice at 260 and 360 km/h). Every variant writes its own stores under
``--out/<variant>/``, so a rerun resumes whatever is missing.

The baseline is the default: ``contact.creep_law=default`` (FASTSIM tabulated, docs/creep.md),
everything else as configured.

Headlines per variant (:func:`headlines`). The three seismic shares and medians carry a 90 %
bootstrap CI of the difference to the baseline that resamples whole waves, the same resample
for both sides (paired); the fitted headlines carry their own 90 % CI (the report's bootstraps):

* ``share_below_eq2``: share of the seismic limits whose PSA lies below the paper's Eq. (2) at
  their T'eq;
* ``median_psa_over_eq2``: the median of PSA / Eq. (2) over those limits;
* ``psa_fs_below_0.5``: the median PSA at the limit of the lines with fs < 0.5 Hz;
* ``eq2_c1``, ``eq2_c3``: the plateaus of Eq. (2) refitted as the 5 % quantile of PSA at the
  limit (:func:`sweep.analysis.fit.fit_eq2`, wave bootstrap) [m/s^2];
* ``sine_<f>hz``: the sine limit [m/s^2] at feq = 10 Hz, khy = 0.3 (one line each: no CI;
  resolution one ladder step, 1 m/s^2 at 21 steps to 2000 gal);
* ``kink_c``: C of θ_lim = C / V, the median of θ_lim V over the speeds that derail within
  the Table 1 angles (up to 40 mrad) [rad m/s]; ``kink_theta_<v>kmh`` each θ_lim [rad];
* ``multiple_factor``: the largest shape mean of θ_lim(single) / θ_lim(shape)
  (:func:`sweep.analysis.fit.multiple_factor`);
* ``interaction_a``, ``interaction_b``: A^a + Θ^b = 1 fitted as the 10 % quantile of the
  coupled limits (:func:`sweep.analysis.fit.fit_interaction`, line bootstrap).

Writes ``--json`` (default docs/fidelity.json) and prints the markdown table of
docs/fidelity.md.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASE = ("contact.creep_law=default",)
# name -> (overrides on top of the baseline, what it switches)
VARIANTS: dict[str, tuple[tuple[str, ...], str]] = {
    "baseline": ((), "creep law default (FASTSIM table), as configured otherwise"),
    "she": (("contact.creep_law=she",), "creep law: SHE-saturated linear Kalker with spin"),
    "polach": (("contact.creep_law=polach",), "creep law: Polach 1999 with spin"),
    "constant": (("contact.creep_law=she", "contact.contact_mechanics=constant"),
                 "contact mechanics: constant stiffness and creep coefficients (SHE)"),
    "linear_dampers": (("vehicle.damper_model=linear",), "dampers: linear dashpots"),
    "unrolled_table": (("contact.roll_range=0",), "contact table: no roll axis (legacy 1-D)"),
    "cg_1.59": (("vehicle.body_cg_height=1.59",), "body CG height 1.59 m (sum of cited heights)"),
    "flange_70": (("contact.flange_angle_deg=70",), "flange angle 70 deg"),
    "mu_0.25": (("contact.mu=0.25",), "friction 0.25"),
    "mu_0.35": (("contact.mu=0.35",), "friction 0.35"),
    "khmax_1.2": (("structure.khmax_ratio=1.2",), "khmax rule: khmax = 1.2 khy (1.5 khy)"),
    "khmax_2.0": (("structure.khmax_ratio=2.0",), "khmax rule: khmax = 2.0 khy (1.5 khy)"),
    "derail_0.05": (("contact.derailment_displacement=0.05",),
                    "derailment threshold 50 mm of lateral displacement (70 mm)"),
    "spin_inertial": (("vehicle.axle_spin=inertial",),
                      "axle spin: a state with the wheelset's inertia (quasi-static balance)"),
}
STUDIES = ("vibration", "differential", "coupled")
SINE_FEQ = 10.0
SINE_KHY = 0.3
TAU_EQ2, TAU_INTERACTION = 0.05, 0.10  # the report's quantile levels (sweep.report.build)
CI = 0.90


def run_variant(name: str, out: Path, quiet: bool = True) -> float:
    """Run (or resume) one variant's studies; returns the wall time [s]."""
    from sweep.engine.run import run

    t0 = time.perf_counter()
    for study in STUDIES:
        run([f"study={study}", "preset=attribution", "search=adaptive", f"out={out / name}",
             "analyze=false", *BASE, *VARIANTS[name][0]], quiet=quiet)
    return time.perf_counter() - t0


def _seismic(folder: Path):
    from sweep.analysis.fit import eq2_paper
    from sweep.analysis.limits import open_study, vibration_limits
    from sweep.analysis.stats import limit_table

    vlim = vibration_limits(open_study(folder / "vibration.zarr"))
    tab = limit_table(vlim, "seismic")
    key = [f"{w}|{f:g}|{k:g}" for w, f, k in zip(tab["wave"].values, tab["feq"].values,
                                                  tab["khy"].values, strict=True)]
    psa = np.asarray(tab["psa"].values, float)
    ratio = psa / eq2_paper(np.asarray(tab["teq_prime"].values, float))
    fs = np.asarray(tab["fs"].values, float)
    sine = vlim.sel(wave=vlim["wave_kind"].values == "sine")
    return dict(zip(key, zip(ratio, psa, fs, strict=True), strict=True)), sine, tab


def _stats(rows: dict, waves: list[str], keys: list[str], w: np.ndarray | None = None) -> dict:
    ratio = np.array([rows[k][0] if k in rows else np.nan for k in keys])
    psa = np.array([rows[k][1] if k in rows else np.nan for k in keys])
    fs = np.array([rows[k][2] if k in rows else np.nan for k in keys])
    w = np.ones(len(keys)) if w is None else w
    ok = np.isfinite(ratio) & (w > 0)
    out = {"share_below_eq2": float(np.sum(w[ok] * (ratio[ok] < 1.0)) / np.sum(w[ok]))
           if ok.any() else math.nan,
           "median_psa_over_eq2": _wmedian(ratio[ok], w[ok]),
           "n_limits": int(np.sum(ok & (w > 0)))}
    low = ok & (fs < 0.5)
    out["psa_fs_below_0.5"] = _wmedian(psa[low], w[low]) if low.any() else math.nan
    return out


def _wmedian(x: np.ndarray, w: np.ndarray) -> float:
    if not len(x):
        return math.nan
    o = np.argsort(x)
    c = np.cumsum(w[o])
    return float(x[o][np.searchsorted(c, 0.5 * c[-1])])


def _fitted(out: dict, name: str, value, ci) -> None:
    out[name] = float(value)
    out[f"{name}_ci"] = [float(c) for c in np.asarray(ci).ravel()]


def headlines(folder: Path, n_boot: int = 200) -> dict:
    """The headline numbers of one variant's stores (module docstring)."""
    from sweep.analysis import fit as F
    from sweep.analysis.limits import coupled_limits, differential_limits, open_study

    rows, sine, tab = _seismic(folder)
    keys = sorted(rows)
    out = _stats(rows, [k.split("|")[0] for k in keys], keys)
    eq2 = F.fit_eq2(tab, tau=TAU_EQ2, n_boot=n_boot)
    for k in ("c1", "c3"):
        _fitted(out, f"eq2_{k}", eq2[k].values, eq2[f"{k}_ci"].values)
    lim = sine["amplitude_lim"].sel(feq=SINE_FEQ, khy=SINE_KHY)
    for wv in sine["wave"].values:
        f = float(sine["sine_frequency"].sel(wave=wv)) if "sine_frequency" in sine else math.nan
        out[f"sine_{f:g}hz"] = float(lim.sel(wave=wv).values.ravel()[0])
    dl = differential_limits(open_study(folder / "differential.zarr"))
    th = dl["theta_lim"].sel(vehicle="A", shape="single").squeeze(drop=True)
    v = np.asarray(th["speed"].values, float)  # [m/s] (the cube's unit)
    if th["speed"].attrs.get("units", "m/s") == "km/h":
        v = v / 3.6
    prod = np.asarray(th.values, float) * v
    out["kink_c"] = float(np.nanmedian(prod)) if np.isfinite(prod).any() else math.nan
    for sp, t in zip(v * 3.6, np.asarray(th.values, float), strict=True):
        out[f"kink_theta_{round(sp):d}kmh"] = float(t)
    mf = F.multiple_factor(dl, n_boot=n_boot)
    if "max_factor" in mf:
        _fitted(out, "multiple_factor", mf["max_factor"].values, mf["max_factor_ci"].values)
        out["multiple_factor_shape"] = str(mf.attrs["max_shape"])
    cpath = folder / "coupled.zarr"
    if cpath.exists():
        inter = F.fit_interaction(coupled_limits(open_study(cpath), dl), tau=TAU_INTERACTION,
                                  n_boot=n_boot)
        for k in ("a", "b"):
            _fitted(out, f"interaction_{k}", inter[k].values, inter[f"{k}_ci"].values)
        out["interaction_n"] = int(inter.attrs.get("n", 0))
    return out


def paired_ci(base: Path, other: Path, n_boot: int = 400, seed: int = 0) -> dict:
    """90 % CI of (other - baseline) for the seismic headlines, resampling whole waves."""
    rb = _seismic(base)[0]
    ro = _seismic(other)[0]
    keys = sorted(set(rb) | set(ro))
    waves = sorted({k.split("|")[0] for k in keys})
    idx = {w: i for i, w in enumerate(waves)}
    lab = np.array([idx[k.split("|")[0]] for k in keys])
    rng = np.random.default_rng(seed)
    diffs: dict[str, list[float]] = {}
    for _ in range(n_boot):
        counts = rng.multinomial(len(waves), np.full(len(waves), 1.0 / len(waves)))
        w = counts[lab].astype(float)
        sb, so = _stats(rb, waves, keys, w), _stats(ro, waves, keys, w)
        for k in ("share_below_eq2", "median_psa_over_eq2", "psa_fs_below_0.5"):
            diffs.setdefault(k, []).append(so[k] - sb[k])
    lo, hi = (1 - CI) / 2, (1 + CI) / 2
    return {k: [float(np.nanquantile(v, lo)), float(np.nanquantile(v, hi))]
            if np.isfinite(v).any() else [math.nan, math.nan] for k, v in diffs.items()}


def _fmt(x: float, digits: int = 2) -> str:
    return "–" if not math.isfinite(x) else f"{x:.{digits}f}"


def _paired(h: dict, base: dict, ci: dict, key: str, name: str) -> str:
    """Value, difference to the baseline and its paired CI; bold where the CI excludes 0."""
    v = h.get(key, math.nan)
    if name == "baseline" or not math.isfinite(v):
        return _fmt(v)
    d = v - base.get(key, math.nan)
    c = ci.get(key)
    if not c or not all(math.isfinite(x) for x in c):
        return f"{_fmt(v)} ({d:+.2f})"
    s = f"{_fmt(v)} ({d:+.2f}, CI {c[0]:+.2f}..{c[1]:+.2f})"
    return f"**{s}**" if c[0] > 0.005 or c[1] < -0.005 else s  # beyond the shown digits


def _own_ci(h: dict, base: dict, key: str, name: str, digits: int = 2) -> str:
    """Value and its own CI; bold where it does not overlap the baseline's CI."""
    v, c = h.get(key, math.nan), h.get(f"{key}_ci")
    if not math.isfinite(v):
        return "–"
    s = _fmt(v, digits)
    if c and all(math.isfinite(x) for x in c):
        s += f" [{c[0]:.{digits}f}, {c[1]:.{digits}f}]"
    bc = base.get(f"{key}_ci")
    if name != "baseline" and c and bc and (c[0] > bc[1] or c[1] < bc[0]):
        s = f"**{s}**"
    return s


def _ladder(h: dict, base: dict, keys: list[str], name: str, scale: float = 1.0) -> str:
    """Single-line limits, bold where one moved by a ladder step or more."""
    cells = []
    for k in keys:
        v = h.get(k, math.nan) * scale
        b = base.get(k, math.nan) * scale
        txt = "–" if not math.isfinite(v) else f"{v:.3g}"
        moved = name != "baseline" and (math.isfinite(v) != math.isfinite(b) or
                                        (math.isfinite(v) and abs(v - b) > 1e-9 * abs(b)))
        cells.append(f"**{txt}**" if moved else txt)
    return " / ".join(cells)


def table(res: dict) -> str:
    """Markdown: one row per variant (the layout of docs/fidelity.md)."""
    base = res["baseline"]["headlines"]
    sines = sorted((k for k in base if k.startswith("sine_")),
                   key=lambda k: float(k[5:-2]))
    head = ["variant (one switch)", "share below Eq. (2)", "median PSA / Eq. (2)",
            "PSA at fs < 0.5 Hz [m/s²]", "Eq. (2) refit c1 [m/s²]", "Eq. (2) refit c3 [m/s²]",
            "sine " + " / ".join(k[5:-2] for k in sines) + " Hz [m/s²]",
            "θ_lim 260 / 400 km/h [mrad]", "C of θ = C/V [rad m/s]",
            "multiple-angle factor", "interaction a", "interaction b"]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for name, r in res.items():
        h, ci = r["headlines"], r.get("ci", {})
        label = f"**{name}**" if name == "baseline" else name
        cells = [label, _paired(h, base, ci, "share_below_eq2", name),
                 _paired(h, base, ci, "median_psa_over_eq2", name),
                 _paired(h, base, ci, "psa_fs_below_0.5", name),
                 _own_ci(h, base, "eq2_c1", name), _own_ci(h, base, "eq2_c3", name),
                 _ladder(h, base, sines, name),
                 _ladder(h, base, ["kink_theta_260kmh", "kink_theta_400kmh"], name, 1e3),
                 _ladder(h, base, ["kink_c"], name),
                 _own_ci(h, base, "multiple_factor", name),
                 _own_ci(h, base, "interaction_a", name),
                 _own_ci(h, base, "interaction_b", name)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/attribution", help="stores (default results/attribution)")
    ap.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated subset")
    ap.add_argument("--json", default=str(ROOT / "docs" / "fidelity.json"))
    ap.add_argument("--analyze-only", action="store_true", help="no runs: tables from the stores")
    ap.add_argument("--n-boot", type=int, default=400)
    args = ap.parse_args(argv)
    names = [n for n in args.variants.split(",") if n]
    unknown = [n for n in names if n not in VARIANTS]
    if unknown:
        print(f"attribution: error: unknown variant {unknown[0]!r}; valid variants are "
              f"{', '.join(VARIANTS)}", file=sys.stderr)
        return 2
    if "baseline" not in names:
        names.insert(0, "baseline")
    out = Path(args.out)
    walls = {}
    if not args.analyze_only:
        for n in names:
            walls[n] = run_variant(n, out)
            print(f"attribution: {n} done in {walls[n]:.0f} s", file=sys.stderr)
    res = {}
    for n in names:
        r = {"overrides": [*BASE, *VARIANTS[n][0]], "switch": VARIANTS[n][1],
             "headlines": headlines(out / n, args.n_boot)}
        if n in walls:
            r["wall_s"] = round(walls[n], 1)
        if n != "baseline":
            r["ci"] = paired_ci(out / "baseline", out / n, args.n_boot)
        res[n] = r
    Path(args.json).write_text(json.dumps({"preset": "attribution", "search": "adaptive",
                                           "ci_level": CI, "variants": res}, indent=1) + "\n")
    print(table(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

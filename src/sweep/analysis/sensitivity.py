"""Morris screening of a ``sensitivity`` store: limits per sample, then mu*, sigma per target.

xarray in, xarray out (no dispatch imports). The store's cube is (sample, target, step); the
Morris design is in the aux coordinates ``param_<group>.<field>`` (sample) and the SALib
settings in the attrs of ``trajectory`` (docs/sensitivity.md). A line's limit is its smallest
derailing step with status ok (:func:`sweep.analysis.limits.limit_index`, any search), in display
units: m/s^2 for a sine target, mrad for a kink target.

A line that does not derail up to the ladder top is *censored above*: its limit is taken one
ladder step above the top. A line that derails at the bottom step is *censored below*: its limit
is the bottom. Both are counted per target (``n_censored_above``, ``n_censored_below``); a
screening with many of them needs a wider ladder.

Elementary effects are SALib's (``SALib.analyze.morris.analyze``, unscaled): the change of the
limit when one parameter moves by Δ = p / (2 (p - 1)) of its range (2/3 for p = 4 levels), so
mu* is in the target's unit per Δ of the range, comparable between parameters of one target.
``mu_star_rel`` divides by the target's mean limit over the samples, for comparisons between
targets.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from models.units import RAD_TO_MRAD
from sweep.analysis.limits import limit_index
from sweep.schema import MISSING

PARAM_PREFIX = "param_"


def parameter_names(ds: xr.Dataset) -> list[str]:
    """Parameters of the Morris design, in the grid's order (``trajectory`` attrs)."""
    names = list(ds["trajectory"].attrs.get("parameters") or [])
    have = [str(c).removeprefix(PARAM_PREFIX) for c in ds.coords if str(c).startswith(PARAM_PREFIX)]
    return names if names and sorted(names) == sorted(have) else sorted(have)


def design(ds: xr.Dataset) -> tuple[dict, np.ndarray, int]:
    """(SALib problem, sample matrix X (sample, parameter) [SI], num_levels) of a store."""
    names = parameter_names(ds)
    if not names:
        raise ValueError("not a sensitivity store: no param_* coordinates")
    x = np.column_stack([np.asarray(ds[PARAM_PREFIX + n].values, float) for n in names])
    bounds = [[float(ds[PARAM_PREFIX + n].attrs["lower"]), float(ds[PARAM_PREFIX + n].attrs["upper"])]
              for n in names]
    levels = int(ds["trajectory"].attrs.get("num_levels", 4))
    return {"num_vars": len(names), "names": names, "bounds": bounds}, x, levels


def morris_limits(ds: xr.Dataset) -> xr.Dataset:
    """Limit of every (sample, target) line in display units, with its censoring flag.

    Parameters
    ----------
    ds : xarray.Dataset
        A finished ``sensitivity`` store (``open_study``).

    Returns
    -------
    xarray.Dataset
        ``limit`` (sample, target) [m/s^2 for sine targets, mrad for kink targets] and
        ``censored`` (sample, target) [1]: -1 derails at the ladder bottom, +1 no derailment up
        to the top, 0 inside.

    Raises
    ------
    ValueError
        Cases are still missing (finish the run first).
    """
    n_missing = int((ds["status"] == MISSING).sum())
    if n_missing:
        raise ValueError(f"{n_missing} cases of the sensitivity store are still missing; rerun "
                         "`railsweep run study=sensitivity ...` to finish them")
    idx = limit_index(ds, "step").transpose("sample", "target")
    amp = ds["amplitude"].transpose("target", "step").values.astype(float)
    kind = ds["target_kind"].values.astype(str)
    scale = np.where(kind == "kink", RAD_TO_MRAD, 1.0)[:, None]
    amp = amp * scale
    ratio = amp[:, -1] / amp[:, -2]
    i = idx.values
    j = np.arange(amp.shape[0])[None, :]
    lim = np.where(i >= 0, amp[j, np.clip(i, 0, None)], (amp[:, -1] * ratio)[None, :])
    cens = np.where(i < 0, 1, np.where(i == 0, -1, 0)).astype(np.int8)
    units = np.where(kind == "kink", "mrad", "m/s^2")
    return xr.Dataset(
        {"limit": (("sample", "target"), lim,
                   {"units": "m/s^2 (sine) or mrad (kink)", "long_name": "derailment limit"}),
         "censored": (("sample", "target"), cens,
                      {"units": "1", "long_name": "-1 derails at the ladder bottom, +1 none "
                       "up to the top, 0 inside"})},
        coords={"sample": ds["sample"].values, "target": ds["target"].values,
                "target_units": ("target", units)})


def morris_indices(ds: xr.Dataset, num_resamples: int = 1000, conf_level: float = 0.95,
                   seed: int = 0) -> xr.Dataset:
    """Morris mu, mu*, sigma of every parameter for every target of a sensitivity store.

    Parameters
    ----------
    ds : xarray.Dataset
        A finished ``sensitivity`` store.
    num_resamples : int
        Bootstrap resamples of the mu* confidence interval (SALib).
    conf_level : float
        Confidence level of ``mu_star_conf`` [1].
    seed : int
        Seed of the bootstrap.

    Returns
    -------
    xarray.Dataset
        Over (target, parameter): ``mu``, ``mu_star``, ``sigma``, ``mu_star_conf`` [target
        units per Δ of the range], ``mu_star_rel``, ``sigma_rel`` [1] (over the target's mean
        limit), ``rank`` [1] (1 = largest mu*); over target: ``mean_limit``,
        ``n_censored_above``, ``n_censored_below``; plus ``limit`` and ``censored``.
    """
    from SALib.analyze import morris

    problem, x, levels = design(ds)
    lim = morris_limits(ds)
    targets = [str(t) for t in lim["target"].values]
    k = len(problem["names"])
    out = {v: np.full((len(targets), k), np.nan) for v in ("mu", "mu_star", "sigma",
                                                           "mu_star_conf")}
    for t, name in enumerate(targets):
        y = lim["limit"].sel(target=name).values.astype(float)
        res = morris.analyze(problem, x, y, num_resamples=num_resamples, conf_level=conf_level,
                             num_levels=levels, seed=seed)
        for v in out:
            out[v][t] = np.asarray(res[v], float)
    mean = lim["limit"].mean("sample").values
    rank = (-out["mu_star"]).argsort(axis=1).argsort(axis=1) + 1
    units = "target units per Δ of the range (m/s^2 or mrad)"
    dims = ("target", "parameter")
    ind = xr.Dataset(
        {"mu": (dims, out["mu"], {"units": units, "long_name": "mean elementary effect"}),
         "mu_star": (dims, out["mu_star"],
                     {"units": units, "long_name": "mean absolute elementary effect"}),
         "sigma": (dims, out["sigma"],
                   {"units": units, "long_name": "std of the elementary effects"}),
         "mu_star_conf": (dims, out["mu_star_conf"],
                          {"units": units, "long_name": f"{conf_level:.0%} bootstrap half-width "
                           "of mu*"}),
         "mu_star_rel": (dims, out["mu_star"] / mean[:, None],
                         {"units": "1", "long_name": "mu* / mean limit of the target"}),
         "sigma_rel": (dims, out["sigma"] / mean[:, None],
                       {"units": "1", "long_name": "sigma / mean limit of the target"}),
         "rank": (dims, rank.astype(np.int16), {"units": "1", "long_name": "rank by mu*"}),
         "mean_limit": (("target",), mean, {"units": "m/s^2 (sine) or mrad (kink)",
                                            "long_name": "mean limit over the samples"}),
         "n_censored_above": (("target",), (lim["censored"] > 0).sum("sample").values),
         "n_censored_below": (("target",), (lim["censored"] < 0).sum("sample").values),
         "limit": lim["limit"], "censored": lim["censored"]},
        coords={"target": targets, "parameter": problem["names"],
                "target_units": ("target", lim["target_units"].values),
                "lower": ("parameter", [b[0] for b in problem["bounds"]]),
                "upper": ("parameter", [b[1] for b in problem["bounds"]])},
        attrs={"num_levels": levels, "num_samples": int(x.shape[0]),
               "num_trajectories": int(x.shape[0] // (k + 1)), "method": "Morris (SALib)"})
    return ind

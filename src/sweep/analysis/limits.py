"""Derailment limits of every limit line of a study cube (xarray in, xarray out).

A *limit line* is the ladder of one study along which derailment is sought (``step`` for the
vibration and coupled studies, ``angle`` for the differential study; see :mod:`sweep.engine.search`).
Definitions used everywhere in the analysis:

* **limit** of a line: its smallest ladder step whose case derailed *with status ok*
  (:func:`limit_index`). Skipped (adaptive search), absent, missing, unstable and failed cases
  never count, so grid and adaptive stores of the same config give the same limits.
* **censored**: no ok case of the line derails inside the ladder. Such a line is kept, with NaN
  limit values and ``censored=True``: its limit lies above the top of the ladder. It is never
  dropped and never set to the ladder top.
* **monotone**: every ok case at or above the limit derails (recomputed from the cube, the same
  rule as the store's ``monotone`` flag).
* **uncertain**: a case below the limit (anywhere, for a censored line) is missing, unstable or
  failed, so a lower limit cannot be excluded.

The values at the limit (PSA, PSV, ... of the vibration study) are those of the limit run itself.

**Ensemble members** (a ``member`` dim, grid key ``members`` > 1; docs/sweep.md): the limit of a
line is computed per member, then the line keeps its *median member* — members ranked by limit,
censored members above every finite limit, ties by member number, the member of rank
``(n - 1) // 2`` (the median for odd ``n``, the lower median for even ``n``). Every variable of
the line (limit, ``limit_index``, flags, values at the limit) is that member's, so a line is
censored when its median member is; ``<limit>_q10`` and ``<limit>_q90`` are the members of rank
``round(q (n - 1))`` (NaN where that member is censored), beside ``median_member`` and
``censored_members``. Every statistic and fit downstream therefore uses the median.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from sweep.schema import FAILED, MISSING, OK, UNSTABLE, VARIABLES

INDEX_VARS: tuple[str, ...] = ("psa", "psa_rel", "psv", "psd", "si", "fs", "teq_prime")
PROVENANCE_ATTRS: tuple[str, ...] = ("study", "search", "preset", "config_hash",
                                     "config_hash_full", "code_version", "package_versions",
                                     "created", "config_yaml")


def limit_index(ds: xr.Dataset, dim: str) -> xr.DataArray:
    """Smallest index along ``dim`` whose case derailed with status ok; -1 where none.

    Parameters
    ----------
    ds : xarray.Dataset
        A study cube with ``derailed`` and ``status`` (from any search).
    dim : str
        The line dimension (``'step'`` or ``'angle'``).

    Returns
    -------
    xarray.DataArray
        int32 [1], over the other dims.
    """
    hit = (ds["derailed"] & (ds["status"] == OK)).load()
    out = hit.argmax(dim).where(hit.any(dim), -1).astype(np.int32)
    out.name = "limit_index"
    out.attrs = {"units": "1", "long_name": f"index along {dim} of the smallest derailing case "
                 "(-1: none)"}
    return out


def _at(da: xr.DataArray, idx: xr.DataArray, dim: str) -> xr.DataArray:
    """``da`` at index ``idx`` along ``dim`` (NaN where ``idx < 0``)."""
    da = da.reset_coords(drop=True).drop_vars(dim, errors="ignore")
    full = da.broadcast_like(idx).load() if set(idx.dims) - set(da.dims) else da.load()
    return full.isel({dim: idx.clip(0)}).where(idx >= 0).reset_coords(drop=True)


def line_limits(ds: xr.Dataset, dim: str, value: xr.DataArray, name: str,
                attrs: dict, extra: tuple[str, ...] = ()) -> xr.Dataset:
    """Limits of every line of ``ds`` along ``dim`` (the generic part of each study).

    Parameters
    ----------
    ds : xarray.Dataset
        The cube.
    dim : str
        Line dimension.
    value : xarray.DataArray
        The ladder value of each case (amplitude [m/s^2] or angle [rad]); any shape that
        broadcasts against the cube.
    name : str
        Name of the limit variable (``amplitude_lim``, ``theta_lim``, ``alpha_lim``).
    attrs : dict
        Its ``units`` and ``long_name``.
    extra : tuple of str
        Per-case variables to take at the limit run.

    Returns
    -------
    xarray.Dataset
        Over the line dims: ``name``, ``limit_index``, ``censored``, ``monotone``, ``uncertain``,
        ``n_ok`` and each of ``extra``.
    """
    status = ds["status"].load()
    derailed = ds["derailed"].load()
    idx = limit_index(ds, dim)
    pos = xr.DataArray(np.arange(ds.sizes[dim]), dims=dim)
    ok = status == OK
    above = pos >= idx
    censored = idx < 0
    monotone = ~(ok & ~derailed & above & ~censored).any(dim)
    bad = status.isin([MISSING, UNSTABLE, FAILED])
    uncertain = (bad & ((pos < idx) | censored)).any(dim)
    out = xr.Dataset({
        name: _at(value, idx, dim).assign_attrs(attrs),
        "limit_index": idx,
        "censored": censored.assign_attrs(units="1", long_name="no ok case of the line derails "
                                          "inside the ladder (limit above the top)"),
        "monotone": monotone.assign_attrs(units="1", long_name="every ok case at or above the "
                                          "limit derails"),
        "uncertain": uncertain.assign_attrs(units="1", long_name="a missing, unstable or failed "
                                            "case lies below the limit"),
        "n_ok": ok.sum(dim).astype(np.int32).assign_attrs(units="1",
                                                          long_name="ok cases on the line"),
    })
    for v in extra:
        units, long_name = VARIABLES[v]
        out[v] = _at(ds[v], idx, dim).assign_attrs(units=units,
                                                   long_name=f"{long_name}, at the limit")
    keep = {c: ds[c] for c in ds.coords if dim not in ds[c].dims}
    if "member" in out.dims:
        out = member_median(out, name)
        keep = {c: v for c, v in keep.items() if "member" not in v.dims}
    out = out.assign_coords(keep)
    out.attrs = {k: ds.attrs[k] for k in PROVENANCE_ATTRS if k in ds.attrs}
    out.attrs.update(line_dim=dim, source_study=ds.attrs.get("study", ""),
                     definition="limit = smallest ladder step derailing with status ok; "
                     "censored lines kept with NaN values")
    if "member" in ds.dims:
        out.attrs.update(members=int(ds.sizes["member"]),
                         ensemble="per-line values of the median member; <limit>_q10/_q90 "
                         "over members")
    return out


def member_median(lim: xr.Dataset, name: str) -> xr.Dataset:
    """Reduce per-member line limits over ``member`` to the median member (module docstring).

    Parameters
    ----------
    lim : xarray.Dataset
        Per-line limits with a ``member`` dim (as :func:`line_limits` builds them).
    name : str
        The limit variable ranking the members.

    Returns
    -------
    xarray.Dataset
        Without ``member``: every variable of the median member, plus ``<name>_q10``,
        ``<name>_q90`` (same units), ``median_member`` and ``censored_members`` [1].
    """
    n = lim.sizes["member"]
    key = lim[name].where(~lim["censored"], np.inf).transpose(..., "member")
    line_dims = key.dims[:-1]
    order = np.argsort(key.values, axis=-1, kind="stable")
    ranked = np.take_along_axis(key.values, order, axis=-1)
    med = order[..., (n - 1) // 2]
    out = xr.Dataset(attrs=lim.attrs)
    for v, da in lim.data_vars.items():
        if "member" not in da.dims:
            out[v] = da
            continue
        d = da.transpose(*line_dims, "member")
        vals = np.take_along_axis(d.values, med[..., None], axis=-1)[..., 0]
        out[v] = xr.DataArray(vals, dims=line_dims, attrs=da.attrs)
    attrs = lim[name].attrs
    for q in (0.1, 0.9):
        val = ranked[..., int(round(q * (n - 1)))]
        out[f"{name}_q{round(q * 100)}"] = xr.DataArray(
            np.where(np.isfinite(val), val, np.nan), dims=line_dims,
            attrs={"units": attrs.get("units", ""), "long_name": f"{round(q * 100)} % quantile "
                   f"over ensemble members of {attrs.get('long_name', name)} (NaN: censored)"})
    out["median_member"] = xr.DataArray(
        med.astype(np.int32), dims=line_dims,
        attrs={"units": "1", "long_name": "ensemble member whose limit is the line's median"})
    out["censored_members"] = lim["censored"].sum("member").astype(np.int32).assign_attrs(
        units="1", long_name="ensemble members of the line that are censored")
    coords = {c: lim[c] for c in lim.coords if c != "member" and "member" not in lim[c].dims}
    out = out.assign_coords(coords)
    out.attrs["members"] = int(n)
    return out


def vibration_limits(ds: xr.Dataset) -> xr.Dataset:
    """Vibration study: the smallest derailing amplitude of each vehicle-khy-feq-wave line.

    Parameters
    ----------
    ds : xarray.Dataset
        The ``vibration`` cube (vehicle, khy, feq, wave, step).

    Returns
    -------
    xarray.Dataset
        Over (vehicle, khy, feq, wave): ``amplitude_lim`` [m/s^2] (input PGA of the limit run),
        the response indices of that run (``psa``, ``psa_rel`` [m/s^2], ``psv`` [m/s], ``psd``
        [m], ``si`` [m/s], ``fs`` [Hz], ``teq_prime`` [s]) and the line flags.
    """
    return line_limits(ds, "step", ds["amplitude"], "amplitude_lim",
                       {"units": "m/s^2", "long_name": "input amplitude (PGA) at the limit"},
                       INDEX_VARS)


def differential_limits(ds: xr.Dataset) -> xr.Dataset:
    """Differential study: the smallest derailing angle θ_lim of each vehicle-speed-shape line.

    Returns
    -------
    xarray.Dataset
        Over (vehicle, speed, shape): ``theta_lim`` [rad] and the line flags.
    """
    return line_limits(ds, "angle", ds["angle"], "theta_lim",
                       {"units": "rad", "long_name": "angular rotation at the limit θ_lim"})


def theta_lim0(dlim: xr.Dataset, speed: np.ndarray, vehicle: str = "A") -> xr.DataArray:
    """Single-angle limit θ_lim0 at given speeds, interpolated from a differential study.

    The interpolation is linear in speed on C(V) = θ_lim0(V)·V (exact for θ ∝ 1/V); beyond the
    speeds of the study C is held at its end value. Censored speeds are left out.

    Parameters
    ----------
    dlim : xarray.Dataset
        :func:`differential_limits` output with a ``single`` shape and ``vehicle``.
    speed : array_like
        Speeds [m/s].
    vehicle : str
        Vehicle whose limits are used.

    Returns
    -------
    xarray.DataArray
        θ_lim0 [rad] over ``speed`` (all NaN when no speed of the study derails).
    """
    speed = np.asarray(speed, float)
    th = dlim["theta_lim"].sel(vehicle=vehicle, shape="single")
    v = th["speed"].values
    keep = np.isfinite(th.values)
    if not keep.any():
        vals = np.full(speed.shape, np.nan)
    else:
        c = th.values[keep] * v[keep]
        vals = np.interp(speed, v[keep], c) / speed
    return xr.DataArray(vals, dims="speed", coords={"speed": speed}, name="theta_lim0",
                        attrs={"units": "rad", "long_name": "single-angle limit θ_lim0 "
                               f"(vehicle {vehicle}, differential study, interpolated in speed)"})


def coupled_limits(ds: xr.Dataset, dlim: xr.Dataset | None = None) -> xr.Dataset:
    """Coupled study: α_lim of each speed-shape-angle-frequency-phase line, with A and Θ.

    ``A = α_lim/α_lim0`` with α_lim0 the limit of the same speed, shape, frequency and phase at
    angle 0; ``Θ = θ/θ_lim0`` with θ_lim0 the single-angle limit of the coupled study's vehicle
    at that speed from the differential study (:func:`theta_lim0`). Without a differential
    study (or without angle 0 in the grid) the missing ratio is NaN and the attrs say why.

    Parameters
    ----------
    ds : xarray.Dataset
        The ``coupled`` cube (speed, shape, angle, frequency, phase, step).
    dlim : xarray.Dataset, optional
        :func:`differential_limits` of the matching differential study.

    Returns
    -------
    xarray.Dataset
        ``alpha_lim`` [m/s^2], ``psa`` [m/s^2] at the limit, ``alpha_lim0`` [m/s^2], ``A`` [1],
        ``theta_lim0`` [rad], ``Theta`` [1] and the line flags.
    """
    out = line_limits(ds, "step", ds["amplitude"], "alpha_lim",
                      {"units": "m/s^2", "long_name": "sine amplitude at the limit α_lim"},
                      ("psa",))
    notes = []
    if np.any(out["angle"].values == 0.0):
        a0 = out["alpha_lim"].sel(angle=0.0, drop=True)
        out["alpha_lim0"] = a0.assign_attrs(units="m/s^2", long_name="α_lim at angle 0 (same "
                                            "speed, shape, frequency, phase)")
        out["A"] = (out["alpha_lim"] / a0).assign_attrs(units="1", long_name="A = α_lim/α_lim0")
    else:
        notes.append("no angle 0 in the grid: A not available")
        out["alpha_lim0"] = out["alpha_lim"].isel(angle=0, drop=True) * np.nan
        out["A"] = out["alpha_lim"] * np.nan
    vehicle = _coupled_vehicle(ds)
    if dlim is not None and vehicle in dlim["vehicle"].values and \
            "single" in dlim["shape"].values:
        t0 = theta_lim0(dlim, out["speed"].values, vehicle)
        vmin, vmax = float(dlim["speed"].min()), float(dlim["speed"].max())
        if np.any((out["speed"].values < vmin) | (out["speed"].values > vmax)):
            notes.append("coupled speeds outside the differential speeds: θ_lim0 extrapolated "
                         "as C/V with the end value of C")
    else:
        notes.append(f"no differential study with vehicle {vehicle} and a single shape: "
                     "θ_lim0 and Θ not available")
        t0 = xr.DataArray(np.full(out.sizes["speed"], np.nan), dims="speed",
                          coords={"speed": out["speed"].values}, name="theta_lim0")
    out["theta_lim0"] = t0.assign_attrs(units="rad", long_name=f"single-angle limit θ_lim0 of "
                                        f"vehicle {vehicle} (differential study)")
    out["Theta"] = (out["angle"] / out["theta_lim0"]).assign_attrs(units="1",
                                                                   long_name="Θ = θ/θ_lim0")
    out.attrs["vehicle"] = vehicle
    out.attrs["notes"] = "; ".join(notes)
    return out


def _coupled_vehicle(ds: xr.Dataset) -> str:
    """Vehicle of a coupled store (from its config YAML; 'A' by default)."""
    import yaml

    try:
        cfg = yaml.safe_load(ds.attrs.get("config_yaml", "")) or {}
        return str(cfg["study"]["coupled"]["vehicle"])
    except (yaml.YAMLError, KeyError, TypeError):
        return "A"


def study_limits(ds: xr.Dataset, dlim: xr.Dataset | None = None) -> xr.Dataset:
    """Limits of any study cube, dispatched on its ``study`` attr (or its dims)."""
    study = ds.attrs.get("study") or ("vibration" if "khy" in ds.dims else
                                      "coupled" if "frequency" in ds.dims else "differential")
    if study == "vibration":
        return vibration_limits(ds)
    if study == "differential":
        return differential_limits(ds)
    if study == "coupled":
        return coupled_limits(ds, dlim)
    raise ValueError(f"study={study!r}: no limits defined; valid studies are vibration, "
                     "differential, coupled")


def write_limits(lim: xr.Dataset, path: str | Path) -> Path:
    """Write a limits dataset to a small Zarr v3 store (replacing one that exists).

    Parameters
    ----------
    lim : xarray.Dataset
        Output of one of the ``*_limits`` functions.
    path : str or Path
        ``<out>/<study>-limits.zarr``.
    """
    path = Path(path)
    lim = lim.copy()
    for v in lim.variables.values():
        v.encoding = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zarr: fixed-length strings have no v3 spec yet
        lim.to_zarr(path, mode="w", consolidated=False, zarr_format=3)
    return path


def open_study(path: str | Path) -> xr.Dataset:
    """Open a study store as a lazily indexed cube (no dask; ``consolidated=False``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return xr.open_zarr(path, consolidated=False, chunks=None)


def open_limits(path: str | Path) -> xr.Dataset:
    """Open a ``*-limits.zarr`` store (loaded into memory; they are small)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return xr.open_zarr(path, consolidated=False).load()

"""Single runs: one wave on one structure (:func:`respond_run`), one vehicle-structure run
(:func:`simulate_run`) and its time histories as xarray (:func:`histories_dataset`).

The commands ``railsweep respond`` and ``railsweep simulate`` (:mod:`sweep.cli`) print these.
"""

from __future__ import annotations

import numpy as np

from models.units import KMH_TO_M_S
from sweep.config import RailsweepConfig


def load_input(cfg: RailsweepConfig):
    """The wave record of ``cfg`` (a :class:`models.records.Record`)."""
    from sweep.waves import load_wave

    return load_wave(cfg.wave)


def respond_run(cfg: RailsweepConfig):
    """Structure response and indices for the wave and structure of ``cfg``."""
    from models.indices import structure_indices
    from models.structure import respond

    rec = load_input(cfg)
    resp = respond(cfg.structure, rec.acc, rec.dt)
    idx = structure_indices(resp.dt, resp.acc_abs, resp.acc_rel, resp.vel, resp.disp)
    return rec, resp, idx


def simulate_run(cfg: RailsweepConfig, histories: bool = False):
    """One vehicle-structure run for ``cfg``; returns ``(record, Result)``."""
    from models.simulate import simulate

    rec = load_input(cfg)
    structure = None if cfg.rigid_track else cfg.structure
    result = simulate(
        cfg.vehicle, cfg.contact, structure, rec.acc, rec.dt, cfg.speed_kmh * KMH_TO_M_S, cfg.track,
        dt=cfg.solver.dt, t_end=cfg.solver.t_end, histories=histories,
    )
    return rec, result


SIMULATE_KEYS = ("derailed", "t_derail", "x_derail", "derail_wheelset", "max_lateral",
                 "max_lift", "psa", "psa_rel", "psv",
                 "psd", "si", "fs", "teq_prime", "duration", "n_steps", "wall_time")


def histories_dataset(result, cfg=None):
    """Time histories of a simulate run as an :class:`xarray.Dataset` (SI units).

    Parameters
    ----------
    result : models.simulate.Result
        A run made with ``histories=True``.
    cfg : sweep.config.RailsweepConfig, optional
        Its config; the resolved YAML and hash go into the attributes.
    """
    import xarray as xr

    from sweep.provenance import provenance_attrs

    h = result.histories
    if h is None:
        raise ValueError("the run has no histories; call simulate(..., histories=True)")
    t = h["time"]
    spec = {
        "lateral": (("time", "wheelset"), "m", "wheel-rail lateral relative displacement"),
        "lift": (("time", "wheel"), "m", "wheel lift off the rail"),
        "Q": (("time", "wheel"), "N", "wheel-rail lateral force"),
        "P": (("time", "wheel"), "N", "wheel-rail vertical force"),
        "body_y": (("time",), "m", "car body lateral displacement"),
        "body_roll": (("time",), "rad", "car body roll angle"),
        "body_z": (("time",), "m", "car body vertical displacement"),
        "structure_disp": (("time",), "m", "structure top displacement relative to the base"),
        "structure_acc": (("time",), "m/s2", "structure top absolute acceleration"),
    }
    data = {}
    for name, (dims, units, long_name) in spec.items():
        if name in h:
            data[name] = xr.Variable(dims, np.asarray(h[name]), {"units": units, "long_name": long_name})
    ds = xr.Dataset(data, coords={"time": ("time", t, {"units": "s", "long_name": "time"})})
    if "wheelset" in ds.dims:
        ds = ds.assign_coords(wheelset=np.arange(1, ds.sizes["wheelset"] + 1))
    if "wheel" in ds.dims:
        n = ds.sizes["wheel"]
        ds = ds.assign_coords(wheel=[f"{i // 2 + 1}{'LR'[i % 2]}" for i in range(n)])
    scalars = {k: (float(v) if isinstance(v, float | int | np.floating) else str(v))
               for k, v in result.scalars().items()}
    ds.attrs.update({f"result_{k}": v for k, v in scalars.items()})
    if cfg is not None:
        ds.attrs.update(provenance_attrs(cfg))
    return ds

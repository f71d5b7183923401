"""``railsweep line``: screen a line section, run the full check, write the Fig. 11 report.

::

    railsweep line                          # the shipped SYNTHETIC line: screening + running check
    railsweep line precise=false            # the screening alone (seconds)
    railsweep line line=<name>              # conf/line/<name>.yaml (and its CSV)
    railsweep line line.path=my-line.csv    # another line file with the shipped settings
    railsweep line line.offsets_s=[0.0] line.locations=[RF034,BR068] cluster=sync
    railsweep line mode=running             # the car runs the whole line through the record

Keys of this command: ``line=<name>`` (a ``conf/line/*.yaml``; default ``synthetic-5km``),
``line.<key>=<value>`` (any key of ``study.line``, :class:`sweep.studies.line.LineGrid`),
``precise=true|false`` (run the running check; default true), ``limits=<out dir>`` (fitted
RSI constants from ``railsweep analyze``; default the paper's), ``multiple_factor=<x>`` (the
screening's divisor of theta_lim0 for multiple rotations instead of the paper's 1.6 or the
fitted one; docs/joint-spans.md), ``mode=location|running``
(``location``, the default: the car passes each location at its strongest shaking, study
``line``; ``running``: the car runs the whole line entering it at each ``line.t0_s``, study
``line_running``, :mod:`sweep.line.running`). Everything else is passed to
the sweep engine as for ``railsweep run`` (``cluster=``, ``out=``, ``search=``,
``overwrite=`` ...); ``search`` defaults to ``adaptive`` and ``out`` to
``results/line/<name>``.

Outputs in ``out``: ``line-screening.zarr`` (the proposed method, recomputed every time),
``line.zarr`` (the running check, resumable like every study store), ``line-report.md``,
``line-report.json`` and ``line-fig11.png``; with ``mode=running`` ``line_running.zarr``,
``line-running-report.md``, ``line-running-report.json`` and ``line-running-fig11.png``
(the per-location check's limits are drawn too when ``line.zarr`` is in the same folder).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

__all__ = ["line_command", "line_overrides"]

COMMAND_KEYS = ("line", "precise", "limits", "mode", "multiple_factor")
MULTIPLE_FACTOR_RANGE = (1.0, 3.0)
MODES = {"location": "line", "running": "line_running"}  # mode -> study


def _value(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list | tuple):
        return "[" + ",".join(_value(x) for x in v) + "]"
    return str(v)


def line_overrides(overrides: list[str]) -> tuple[list[str], dict]:
    """Split ``railsweep line`` arguments into sweep overrides and the command's own keys.

    Returns
    -------
    overrides : list of str
        ``study=line``, the selected ``conf/line/<name>.yaml`` as ``study.line.*`` overrides,
        the user's ``line.*`` keys (mapped to ``study.line.*``), the line file's sha256 and
        the rest, in that order (later wins).
    keys : dict
        ``line`` (name), ``precise`` (bool), ``limits`` (str or None), ``mode``
        (``location`` or ``running``) and ``study`` (its study name).
    """
    import yaml

    from sweep.config import ConfigError, conf_dir

    keys: dict = {"line": "synthetic-5km", "precise": True, "limits": None, "mode": "location",
                  "multiple_factor": None}
    for ov in overrides:
        if ov.startswith("mode="):
            keys["mode"] = ov.split("=", 1)[1]
            if keys["mode"] not in MODES:
                raise ConfigError(f"mode={keys['mode']!r}: valid values are {', '.join(MODES)}")
    study = keys["study"] = MODES[keys["mode"]]
    rest, mapped, user_keys = [], [], set()
    for ov in overrides:
        if "=" not in ov:
            raise ConfigError(f"'{ov}' is not an override; write key=value (e.g. precise=false)")
        k, v = ov.split("=", 1)
        if k == "line":
            keys["line"] = v
        elif k == "precise":
            if v.lower() not in ("true", "false"):
                raise ConfigError(f"precise={v!r}: valid values are true, false")
            keys["precise"] = v.lower() == "true"
        elif k == "limits":
            keys["limits"] = v
        elif k == "multiple_factor":
            lo, hi = MULTIPLE_FACTOR_RANGE
            try:
                f = float(v)
            except ValueError:
                f = math.nan
            if not lo <= f <= hi:
                raise ConfigError(f"multiple_factor={v!r}: out of range; valid range is "
                                  f"[{lo:g}, {hi:g}] (1, the divisor of theta_lim0 for multiple "
                                  "rotations; paper 1.6)")
            keys["multiple_factor"] = f
        elif k == "mode":
            continue
        elif k.startswith("line."):
            mapped.append(f"study.{study}.{k[5:]}={v}")
            user_keys.add(k[5:])
        elif k in ("study", "study.names"):
            raise ConfigError(f"{k}={v}: railsweep line runs study=line (mode=running: "
                              "study=line_running); use railsweep run for other studies")
        else:
            rest.append(ov)
    folder = conf_dir() / "line"
    yml = folder / f"{keys['line']}.yaml"
    if not yml.is_file():
        names = sorted(p.stem for p in folder.glob("*.yaml"))
        raise ConfigError(f"line={keys['line']}: unknown line; valid lines are {', '.join(names)} "
                          "(conf/line/*.yaml), or give line.path=<csv>")
    data = yaml.safe_load(yml.read_text()) or {}
    if not isinstance(data, dict):
        raise ConfigError(f"{yml}: expected a mapping of study.line keys")
    skip: tuple = ()
    if study == "line_running":
        from sweep.studies.line_running import LOCATION_ONLY as skip
    from_yaml = [f"study.{study}.{k}={_value(v)}" for k, v in data.items() if k not in skip]
    if "path" in user_keys and "name" not in user_keys:
        stem = next(o for o in mapped if o.startswith(f"study.{study}.path=")).split("=", 1)[1]
        mapped.append(f"study.{study}.name={Path(stem).stem}")
    out = [f"study={study}", *from_yaml, *mapped]
    if not any(o.startswith("search=") for o in rest):
        out.append("search=adaptive")
    from sweep.config import SCALARS

    if "analyze" in SCALARS and not any(o.startswith("analyze=") for o in rest):
        out.append("analyze=false")  # railsweep run's analysis is for the paper studies
    return out + rest, keys


def line_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Screening, running check and report of one line (see the module docstring)."""
    from sweep.analysis.rsi import Limits, fitted_limits
    from sweep.config import out_dir
    from sweep.engine.run import build, run
    from sweep.engine.store import open_result
    from sweep.line.screening import screen
    from sweep.report.line import write_report
    from sweep.studies.line import line_file, loaded_line

    t_all = time.perf_counter()
    ovs, keys = line_overrides(list(overrides))
    study = keys["study"]
    cfg, _, _ = build(ovs)  # validates everything, reads the line file
    grid = getattr(cfg.study, study)
    lf = line_file(grid)
    ovs.append(f"study.{study}.csv_sha256={lf.sha256}")
    if not any(o.startswith("out=") for o in ovs):
        ovs.append(f"out={Path('results') / 'line' / grid.name}")
    cfg, _, _ = build(ovs)
    grid = getattr(cfg.study, study)
    out = out_dir(cfg)
    limits = fitted_limits(keys["limits"]) if keys["limits"] else Limits()
    if keys["multiple_factor"] is not None:  # an explicit choice, recorded in the screening store
        limits = dataclasses.replace(limits, multiple_factor=keys["multiple_factor"],
                                     source=f"{limits.source}; multiple_factor="
                                            f"{keys['multiple_factor']:g} (railsweep line)")
    t0 = time.perf_counter()
    line = loaded_line(grid, cfg.track)
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    ds = screen(line, grid.ladder(), float(grid.speed_kmh), limits,
                float(grid.multiple_within),
                attrs={"line_name": grid.name, "vehicle": grid.vehicle,
                       "config_yaml": cfg.yaml, "note": "SYNTHETIC line and ground motions"})
    t_screen = time.perf_counter() - t0
    out.mkdir(parents=True, exist_ok=True)
    import shutil
    import warnings

    spath = out / "line-screening.zarr"
    if spath.exists():
        shutil.rmtree(spath)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds.to_zarr(spath, mode="w", consolidated=False, zarr_format=3)
    n_lim = int((ds["limit_index"].values >= 0).sum())
    print(f"railsweep line: {grid.name}: {len(lf.structures)} structures, "
          f"{line.model.n_nodes} nodes, {lf.structures[-1].end / 1000:.2f} km; screening "
          f"{grid.steps} factors in {t_screen:.1f} s (+{t_load:.1f} s loading) -> {spath}",
          file=sys.stderr)
    print(f"  RSI reaches 1 at {n_lim} of {len(lf.structures)} structures within the ladder "
          f"({grid.scale_min:g}..{grid.scale_max:g})", file=sys.stderr)
    timings = {"screening": t_screen, "loading": t_load}
    check = None
    if study == "line_running":
        return _running(ovs, keys, out, ds, timings, t_all, args)
    if keys["precise"]:
        t0 = time.perf_counter()
        run(ovs, quiet=bool(getattr(args, "quiet", False)))
        timings["running check"] = time.perf_counter() - t0
        check = open_result(out / "line.zarr")
    timings["total"] = time.perf_counter() - t_all
    rep = write_report(out, ds, check, timings=timings)
    agr = rep.get("agreement")
    if agr:
        print(f"  weakest by the proposed method: {', '.join(agr['weakest_screening'][:5])}; by "
              f"the running check: {', '.join(agr['weakest_precise'][:5])}; hits "
              f"{len(agr['hits'])}/{agr['n']}, Spearman {agr['spearman']:.2f}", file=sys.stderr)
    print(f"  report -> {out / 'line-report.md'} ({out / 'line-fig11.png'}); total "
          f"{timings['total']:.1f} s", file=sys.stderr)
    return 0


def _running(ovs: list[str], keys: dict, out: Path, screen, timings: dict, t_all: float,
             args: argparse.Namespace) -> int:
    """``mode=running``: the whole-line study, then its report against the screening."""
    from sweep.engine.run import run
    from sweep.engine.store import open_result
    from sweep.report.line_running import write_running_report

    if not keys["precise"]:
        print("  mode=running precise=false: the screening alone (written above)", file=sys.stderr)
        return 0
    t0 = time.perf_counter()
    run(ovs, quiet=bool(getattr(args, "quiet", False)))
    timings["whole-line running analysis"] = time.perf_counter() - t0
    store = open_result(out / "line_running.zarr")
    check = open_result(out / "line.zarr") if (out / "line.zarr").exists() else None
    timings["total"] = time.perf_counter() - t_all
    rep = write_running_report(out, screen, store, check, timings=timings)
    agr = rep["agreement"]
    r = agr["ratio_limit_over_rsi1"]
    print(f"  whole line: {agr['n_t0_derailing']} of {agr['n_t0']} entry times derail on the "
          f"ladder; line limit {agr['line_limit']:.3g} = {agr['line_ratio']:.2f} x the smallest "
          f"RSI = 1 factor; limit / RSI = 1 at the site: median {r['median']:.2f}",
          file=sys.stderr)
    print(f"  report -> {out / 'line-running-report.md'} ({out / 'line-running-fig11.png'}); "
          f"total {timings['total']:.1f} s", file=sys.stderr)
    return 0


def line_command_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bar")

"""``railsweep simulate``: one vehicle-structure run, derailment and indices as JSON (SI units)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sweep.cli._format import jsonable
from sweep.config import compose
from sweep.engine.single import SIMULATE_KEYS, simulate_run


def simulate_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the outcome of one vehicle-structure run as JSON (SI units)."""
    cfg = compose(overrides)
    want = bool(args.netcdf or args.plot)
    rec, result = simulate_run(cfg, histories=want)
    scalars = result.scalars()
    out = {k: scalars[k] for k in SIMULATE_KEYS}
    if result.status != "ok":
        out["status"], out["reason"] = result.status, result.reason
    print(json.dumps(jsonable(out), indent=2))
    if args.netcdf:
        from sweep.engine.single import histories_dataset

        histories_dataset(result, cfg).to_netcdf(args.netcdf)
        print(f"wrote {args.netcdf}", file=sys.stderr)
    if args.plot:
        from sweep.report.single import plot_simulation

        plot_simulation(result, args.plot, title=f"vehicle {cfg.choices.get('vehicle')} on {rec.name}",
                        derailment_displacement=cfg.contact.derailment_displacement)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def simulate_command_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--netcdf", type=Path, help="write the time histories to this NetCDF file")
    parser.add_argument("--plot", type=Path, help="write wheel lateral, lift and body roll (PNG)")

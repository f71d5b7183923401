"""``railsweep respond``: one wave on one structure, response indices as JSON (SI units)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sweep.cli._format import jsonable
from sweep.config import compose
from sweep.engine.single import respond_run


def respond_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the response indices of one structure under one wave as JSON (SI units)."""
    cfg = compose(overrides)
    rec, resp, idx = respond_run(cfg)
    print(json.dumps(jsonable(idx.as_dict()), indent=2))
    if args.plot:
        from sweep.report.single import plot_response

        plot_response(resp, idx, args.plot, title=rec.name)
        print(f"wrote {args.plot}", file=sys.stderr)
    return 0


def respond_command_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--plot", type=Path, help="write the hysteresis loop and time histories to this PNG")

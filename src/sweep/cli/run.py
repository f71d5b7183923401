"""``railsweep run``: run or resume the sweep of the selected studies (:mod:`sweep.engine.run`).

``railsweep run`` with no arguments runs the ``quick`` preset of all three studies on a Dask
LocalCluster and writes ``results/quick/{vibration,differential,coupled}.zarr``, then analyses
them (``analyze=false`` stops after the stores).
"""

from __future__ import annotations

import argparse


def run_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Run (or resume) the sweep of the selected studies; print a summary."""
    from sweep.engine.run import run

    return run(overrides, quiet=bool(getattr(args, "quiet", False)))


def run_command_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bar")

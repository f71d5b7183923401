"""``railsweep config``: the resolved config tree and its hash."""

from __future__ import annotations

import argparse

from sweep.config import compose


def config_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the resolved config and its hash."""
    cfg = compose(overrides)
    print(cfg.yaml, end="")
    print(f"# hash: {cfg.hash}")
    return 0

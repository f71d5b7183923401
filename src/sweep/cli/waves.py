"""``railsweep waves``: list the built-in waves (sine, synthetic, recorded)."""

from __future__ import annotations

import argparse


def waves_command(overrides: list[str], args: argparse.Namespace) -> int:
    """List the built-in waves."""
    from sweep.waves import list_waves

    for name in list_waves():
        print(name)
    return 0

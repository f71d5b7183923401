"""``railsweep verify out=DIR [repair=true] [force_unlock=true]``: check (and repair) the stores.

See :mod:`sweep.engine.verify` for what is checked; exit code 0 when no fault is left, 1
otherwise, 2 for bad input.
"""

from __future__ import annotations

import argparse


def verify_command(overrides: list[str], args: argparse.Namespace) -> int:
    """``railsweep verify out=DIR [repair=true] [force_unlock=true]``: check the stores."""
    from sweep.config import compose, out_dir
    from sweep.engine.verify import verify

    cfg = compose(overrides)
    return verify(out_dir(cfg), repair=bool(cfg.repair), force_unlock=bool(cfg.force_unlock))

"""``railsweep plan``: per-study dims, case counts, batches and a core-hour estimate."""

from __future__ import annotations

import argparse


def plan_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the per-study dims, case counts, batches and a core-hour estimate."""
    from sweep.config import out_dir
    from sweep.engine.run import build
    from sweep.engine.store import describe_versions

    cfg, p, _ = build(overrides)
    print(p.describe())
    print(f"stores under {out_dir(cfg)}/ : " + ", ".join(f"{n}.zarr" for n in p.studies))
    existing = sorted(out_dir(cfg).glob("*.zarr")) if out_dir(cfg).is_dir() else []
    for path in existing:
        try:
            print(f"  existing {describe_versions(path)}")
        except Exception:  # noqa: BLE001 - plan only reports; verify diagnoses
            print(f"  existing {path.name}: not a readable store")
    return 0

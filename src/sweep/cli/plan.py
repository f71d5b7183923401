"""``railsweep plan``: per-study dims, case counts, batches and the measured time estimate."""

from __future__ import annotations

import argparse


def plan_command(overrides: list[str], args: argparse.Namespace) -> int:
    """Print the per-study dims, case counts, batches and the time estimate (:mod:`sweep.cost`)."""
    from sweep.backends.base import default_workers
    from sweep.config import out_dir
    from sweep.cost import cost_class, estimate
    from sweep.engine.run import build
    from sweep.engine.store import describe_versions

    cfg, p, _ = build(overrides)
    print(p.describe())
    workers = int(cfg.cluster.n_workers or default_workers()) if cfg.cluster.kind != "sync" else 1
    print(estimate(p, workers, cost_class(cfg)).describe())
    print(f"stores under {out_dir(cfg)}/ : " + ", ".join(f"{n}.zarr" for n in p.studies))
    existing = sorted(out_dir(cfg).glob("*.zarr")) if out_dir(cfg).is_dir() else []
    for path in existing:
        try:
            print(f"  existing {describe_versions(path)}")
        except Exception:  # noqa: BLE001 - plan only reports; verify diagnoses
            print(f"  existing {path.name}: not a readable store")
    return 0

"""The sweep driver behind ``railsweep run``: config -> plan -> batches on a backend -> stores.

``railsweep run`` with no arguments runs the ``quick`` preset of all three studies on a Dask
LocalCluster and writes ``results/quick/{vibration,differential,coupled}.zarr``. Keys::

    study=vibration|differential|coupled|all   preset=smoke|quick|paper   search=grid|adaptive
    cluster=sync|local|address|slurm|pbs|ray    out=PATH (default results/<preset>)
    overwrite=true                              (replace stores instead of resuming them)
    allow_model_change=true                     (resume a store of another models version)
    force_unlock=true                           (take over a lock held on another host)

Everything is validated before the first case runs (unknown vehicle, feq <= 0, khmax < khy, an
empty axis, an unknown cluster ... give one line and exit code 2). Rerunning the same command
resumes: only blocks with missing cases run, and the final stores equal an uninterrupted run.
A run holds ``<study>.zarr.lock`` of each store it writes (:mod:`sweep.engine.lock`), refuses a store
written by another models version unless ``allow_model_change=true``, and on resume resets done
blocks whose chunk files are missing (:mod:`sweep.engine.verify`) so they are recomputed.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

from sweep import studies
from sweep.config import RailsweepConfig, compose, group_options, out_dir
from sweep.engine.worker import lead_axle_position
from sweep.plan import DEFAULT_MODEL, Plan, StudyContext
from sweep.schema import FAILED, OK, SKIPPED, UNSTABLE
from sweep.studies.grid import plan


def _vehicle_params(cfg: RailsweepConfig, overrides: list[str], names: set[str]) -> dict:
    """Frozen VehicleParams for every vehicle option a grid uses (user vehicle.* kept)."""
    out = {}
    chosen = cfg.choices.get("vehicle")
    rest = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") != "vehicle"]
    for name in sorted(names):
        if name == chosen:
            out[name] = cfg.vehicle
        else:
            out[name] = compose([*rest, f"vehicle={name}"]).vehicle
    return out


def build(overrides: list[str]) -> tuple[RailsweepConfig, Plan, dict[str, StudyContext]]:
    """Compose, validate and plan; returns (config, plan, study contexts). No I/O.

    Each selected study (:mod:`sweep.studies`) plans its cube, names the vehicles it needs and
    checks its grid against the other groups (e.g. every structure of the vibration grid is
    built, so ``khmax < khy`` fails here).
    """
    cfg = compose(overrides)
    known = group_options("vehicle") or None
    p = plan(cfg.study, search=cfg.search, preset=cfg.preset.name, known_vehicles=known,
             default_span=float(cfg.track.span), boundary=float(cfg.track.boundary_position))
    used: set[str] = set()
    for name in p.studies:
        grid = getattr(cfg.study, name)
        studies.get(name).check(grid, cfg)
        used |= studies.get(name).vehicles(grid)
    vehicles = _vehicle_params(cfg, overrides, used)
    lead = {n: lead_axle_position(v, cfg.contact) for n, v in vehicles.items()}
    contexts = {}
    for name in p.studies:
        contexts[name] = StudyContext(
            study=name, grid=getattr(cfg.study, name), vehicles=vehicles,
            contact=cfg.contact, structure=cfg.structure, track=cfg.track,
            wave=cfg.wave, solver=cfg.solver, search=cfg.search, model=DEFAULT_MODEL,
            lead_axle=lead)
    return cfg, p, contexts


def run(overrides: list[str], quiet: bool = False, model: str | None = None) -> int:
    """Run the sweep described by ``overrides`` (``railsweep run``, :mod:`sweep.cli.run`).

    Parameters
    ----------
    overrides : list of str
        Hydra-style overrides.
    quiet : bool
        Suppress the progress bar.
    model : str, optional
        ``"module:function"`` replacing :func:`models.simulate.simulate` (tests).
    """
    from tqdm import tqdm

    from sweep.backends import open_backend
    from sweep.config import ConfigError
    from sweep.cost import kernels_cached
    from sweep.engine.lock import StoreLock
    from sweep.engine.store import open_store
    from sweep.engine.verify import check_store, reset_blocks
    from sweep.engine.worker import make_payloads, run_batch

    t_start = time.perf_counter()
    warm = kernels_cached()  # for the cost record: a cold start compiles for a minute
    cfg, p, contexts = build(overrides)
    if cfg.repair:
        raise ConfigError("repair=true: a railsweep verify key; run `railsweep verify out=DIR "
                          "repair=true`, then rerun this command")
    if model is not None:
        contexts = {k: dataclasses.replace(c, model=model) for k, c in contexts.items()}
    out = out_dir(cfg)
    locks: list[StoreLock] = []
    try:
        for name in sorted(p.studies):  # one order for every driver
            locks.append(StoreLock(out / f"{name}.zarr", force=bool(cfg.force_unlock)).acquire())
        stores = {name: open_store(out / f"{name}.zarr", sp, cfg, search=cfg.search,
                                   preset=cfg.preset.name, overwrite=bool(cfg.overwrite),
                                   allow_model_change=bool(cfg.allow_model_change))
                  for name, sp in p.studies.items()}
        for store in stores.values():  # the cheap integrity check of a resume
            damaged = check_store(store.path, deep=False).damaged_blocks
            if damaged:
                print(f"railsweep run: {store.path.name}: {len(damaged)} done block(s) with "
                      "missing chunk files; resetting them to recompute (railsweep verify "
                      "for details)", file=sys.stderr)
                reset_blocks(store.path, damaged)
        payloads, owners = [], []
        todo = 0
        for name, store in stores.items():
            blocks = store.missing_blocks()
            for pl in make_payloads(p.studies[name], contexts[name], blocks):
                payloads.append(pl)
                owners.append(name)
                todo += int(pl.valid.sum())
        total = p.n_cases
        print(f"railsweep run: preset={cfg.preset.name} search={cfg.search} "
              f"studies={','.join(p.studies)} -> {out}/", file=sys.stderr)
        print(f"  {total:,} cases in {sum(len(s.blocks()) for s in p.studies.values())} "
              f"batches; {todo:,} cases in {len(payloads)} batches to run", file=sys.stderr)
        stats = {"run": 0, "skipped": 0, "failed": 0, "unstable": 0, "case_time": 0.0}
        # per study, for the cost record (sweep.cost): cases run, their time and nominal cost
        by_study = {name: {"cases": 0, "case_time": 0.0, "nominal": 0.0, "lines": 0}
                    for name in stores}
        for pl, name in zip(payloads, owners, strict=True):
            by_study[name]["lines"] += int(pl.valid.any(axis=pl.dims.index(pl.line_dim)).sum())
        workers, t_dispatch, t_done = 0, math.nan, math.nan
        if payloads:
            model_path = contexts[owners[0]].model
            with open_backend(cfg.cluster) as backend:
                if hasattr(backend, "warmup"):
                    backend.warmup(_Warmup(model_path))
                workers = int(getattr(backend, "n_workers", 0) or 1)
                t_dispatch = time.perf_counter()
                bar = tqdm(total=todo, unit="case", disable=quiet, file=sys.stderr,
                           smoothing=0.1, desc="cases")

                def on_done(i: int, result) -> None:
                    stores[owners[i]].write(result)
                    st = result.status
                    stats["run"] += result.n_run
                    stats["skipped"] += int((st == SKIPPED).sum())
                    stats["failed"] += int((st == FAILED).sum())
                    stats["unstable"] += int((st == UNSTABLE).sum())
                    wt = result.values["wall_time"]
                    case_time = float(wt[wt == wt].sum())
                    stats["case_time"] += case_time
                    pst = by_study[owners[i]]
                    pst["cases"] += result.n_run
                    pst["case_time"] += case_time
                    pst["nominal"] += result.n_run * p.studies[owners[i]].case_seconds
                    bar.set_postfix(run=stats["run"], skipped=stats["skipped"], refresh=False)
                    bar.update(int(((st == OK) | (st == SKIPPED) | (st == FAILED)
                                    | (st == UNSTABLE)).sum()))

                backend.map_batches(run_batch, payloads, on_done)
                t_done = time.perf_counter()
                bar.close()
        wall = time.perf_counter() - t_start
        for name, store in stores.items():
            store.consolidate()
            c = store.counts()
            print(f"  {name:<13} ok={c['ok']:,} unstable={c['unstable']:,} "
                  f"failed={c['failed']:,} skipped={c['skipped']:,} missing={c['missing']:,}  "
                  f"-> {store.path}", file=sys.stderr)
    finally:
        for lock in reversed(locks):
            lock.release()
    per = stats["case_time"] / stats["run"] if stats["run"] else float("nan")
    print(f"  simulated {stats['run']:,} cases ({per:.3g} s/case), wall {wall:.1f} s",
          file=sys.stderr)
    analysis_s = None
    if cfg.analyze and set(stores) & set(ANALYZED_STUDIES):
        t_an = time.perf_counter()
        if _analyze(out, missing=sum(s.counts()["missing"] for s in stores.values())):
            analysis_s = time.perf_counter() - t_an
    if math.isfinite(t_done) and contexts[owners[0]].model == DEFAULT_MODEL:
        try:  # the record only feeds railsweep plan: a failure here must not fail a finished run
            from models._jit import SOURCE_HASH
            from sweep.cost import cost_class, record_run

            record_run(by_study, cfg.search, cfg.preset.name, workers, t_done - t_dispatch,
                       t_dispatch - t_start, analysis_s, str(SOURCE_HASH), warm=warm,
                       physics=cost_class(cfg))
        except Exception as exc:  # noqa: BLE001
            print(f"railsweep run: the cost record was not updated ({type(exc).__name__}: "
                  f"{exc})".splitlines()[0], file=sys.stderr)
    return 0


# the studies the paper's analysis and report cover (line and sensitivity have their own)
ANALYZED_STUDIES: tuple[str, ...] = ("vibration", "differential", "coupled")


def _analyze(out: Path, missing: int) -> bool:
    """The analysis step of ``railsweep run`` (``analyze=false`` skips it); True if it ran."""
    if missing:
        print(f"  analysis skipped: {missing:,} cases are still missing; rerun to finish them "
              f"(or `railsweep analyze out={out}` on what is there)", file=sys.stderr)
        return False
    from sweep.report import analyze
    from sweep.report.build import summary

    print(summary(analyze(out)), file=sys.stderr)
    return True


@dataclasses.dataclass(frozen=True)
class _Warmup:
    """Picklable warm-up callable for the backends (compiles the kernels once per worker)."""

    model: str

    def __call__(self) -> None:
        from sweep.engine.worker import warmup

        warmup(self.model)

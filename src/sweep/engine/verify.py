"""Check (and repair) the result stores under ``out=`` (the engine of ``railsweep verify``).

A block (one chunk of whole limit lines, one batch) is *done* once its ``status`` chunk exists:
the driver writes the data chunks first, then the reasons, then ``status``
(:meth:`sweep.engine.store.StudyStore.write`). For every done block of every ``*.zarr`` under ``out=``
the check finds:

* **missing chunk**: a per-case or per-line variable has no chunk file (Zarr would silently read
  its fill value: NaN or False). Since store format 2 every chunk of a written block is stored,
  fill-valued or not; format-1 stores (before issue 11) are not checked for this;
* **corrupt chunk**: the chunk does not decode (CRC32C mismatch, bad Zstd frame, wrong size);
* **status/data**: a status code outside 1..5 in a written block; a simulated case (ok, unstable,
  failed) without a finite ``wall_time``; a skipped or absent cell with a ``wall_time`` or
  ``derailed``; a ``limit_index`` outside ``-1 .. n-1``;
* **model version**: a case whose ``model_version`` does not index the attrs ``model_versions``;
* **compile target**: a case whose ``compile_target`` does not index the attrs
  ``compile_targets``. A store written on more than one Numba CPU target is not a fault (its
  cases are what those targets computed) but is reported with the cases per target: near-limit
  outcomes can differ across targets;
* **reasons**: an unstable or failed case of a done block with no matching entry in
  ``<study>.reasons.jsonl`` (unparseable lines, e.g. torn by a kill, are only noted).

Coordinates are decoded too (a fault there cannot be repaired: rerun with ``overwrite=true``).
``repair=true`` (under the store's driver lock) deletes every chunk of each damaged block,
``status`` first, and drops the block's entries from the reasons file, so the block reads as
missing and the next ``railsweep run`` recomputes exactly those blocks. ``railsweep run`` does the
cheap part (chunk files of done blocks exist) on every resume and resets what it finds.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from sweep.config import ConfigError
from sweep.engine.store import reasons_path, stored_targets, stored_versions, target_label
from sweep.schema import (
    ABSENT,
    COMPILE_TARGET,
    FAILED,
    LINE_VARIABLES,
    MISSING,
    MODEL_VERSION,
    OK,
    SKIPPED,
    STATUS_NAMES,
    UNSTABLE,
    VARIABLES,
)

RUN_CODES = (OK, UNSTABLE, FAILED)
MAX_SHOWN = 12  # fault lines printed per store


@dataclasses.dataclass(frozen=True)
class Fault:
    """One problem found in a store.

    Attributes
    ----------
    block : tuple of int or None
        Chunk-grid index of the damaged block (None: not tied to a block, not repairable).
    variable : str
        The array (or ``reasons``).
    kind : str
        ``missing chunk``, ``corrupt chunk``, ``status/data``, ``model version``, ``reasons``,
        ``unreadable``.
    detail : str
        What exactly.
    """

    block: tuple[int, ...] | None
    variable: str
    kind: str
    detail: str


@dataclasses.dataclass
class StoreReport:
    """Result of :func:`check_store` for one store."""

    path: Path
    counts: dict[str, int]
    n_blocks: int
    done_blocks: int
    versions: list[str]
    store_format: int
    faults: list[Fault]
    notes: list[str]
    deep: bool
    targets: list[str] = dataclasses.field(default_factory=list)

    @property
    def damaged_blocks(self) -> list[tuple[int, ...]]:
        """Blocks with at least one fault (repairable by a reset)."""
        return sorted({f.block for f in self.faults if f.block is not None})

    @property
    def unrepairable(self) -> list[Fault]:
        """Faults not tied to a block (a coordinate, the store itself)."""
        return [f for f in self.faults if f.block is None]


@dataclasses.dataclass(frozen=True)
class _Layout:
    dims: tuple[str, ...]
    shape: tuple[int, ...]
    chunks: tuple[int, ...]
    line_axis: int
    case_vars: tuple[str, ...]
    line_vars: tuple[str, ...]
    coord_vars: tuple[str, ...]

    @property
    def grid(self) -> tuple[int, ...]:
        return tuple(math.ceil(n / c) for n, c in zip(self.shape, self.chunks, strict=True))

    def blocks(self) -> list[tuple[int, ...]]:
        return list(np.ndindex(*self.grid))

    def slices(self, block: tuple[int, ...]) -> tuple[slice, ...]:
        return tuple(slice(b * c, min((b + 1) * c, n))
                     for b, c, n in zip(block, self.chunks, self.shape, strict=True))

    def line_block(self, block: tuple[int, ...]) -> tuple[int, ...]:
        return block[:self.line_axis] + block[self.line_axis + 1:]


def _layout(group: Any) -> _Layout:
    status = group["status"]
    dims = tuple(status.metadata.dimension_names)
    line_dim = group.attrs.get("line_dim")
    if line_dim not in dims:
        raise ConfigError(f"line_dim={line_dim!r} of the store attrs is not one of {dims}")
    la = dims.index(line_dim)
    line_dims = dims[:la] + dims[la + 1:]
    names = set(group.array_keys())
    case_known = [*VARIABLES, MODEL_VERSION, COMPILE_TARGET]
    case_vars = tuple(n for n in case_known if n in names and
                      tuple(group[n].metadata.dimension_names) == dims)
    line_vars = tuple(n for n in LINE_VARIABLES if n in names and
                      tuple(group[n].metadata.dimension_names) == line_dims)
    coord_vars = tuple(sorted(names - set(case_vars) - set(line_vars)))
    return _Layout(dims, tuple(status.shape), tuple(status.chunks), la, case_vars, line_vars,
                   coord_vars)


def _chunk_file(path: Path, array: Any, block: tuple[int, ...]) -> Path:
    return path / array.basename / array.metadata.encode_chunk_key(block)


def _done_blocks(path: Path, group: Any, lay: _Layout) -> list[tuple[int, ...]]:
    status = group["status"]
    return [b for b in lay.blocks() if _chunk_file(path, status, b).exists()]


def _read(array: Any, lay: _Layout, blocks: list[tuple[int, ...]], line: bool,
          faults: list[Fault], done: set) -> np.ndarray:
    """Decode an array; on failure decode block by block and record the corrupt done blocks."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return np.asarray(array[...])
    except Exception:  # noqa: BLE001 - locate the chunk(s) below
        pass
    out = np.full(array.shape, array.metadata.fill_value, dtype=array.dtype)
    for b in blocks:
        key = lay.line_block(b) if line else b
        sl = lay.slices(b)
        sl = sl[:lay.line_axis] + sl[lay.line_axis + 1:] if line else sl
        try:
            out[sl] = np.asarray(array.blocks[key])
        except Exception as exc:  # noqa: BLE001
            if b in done:
                msg = str(exc).strip().splitlines()[0][:90] if str(exc).strip() else ""
                faults.append(Fault(b, array.basename, "corrupt chunk",
                                    f"does not decode ({type(exc).__name__}: {msg})"))
    return out


def _reason_index(path: Path, notes: list[str]) -> dict[tuple[int, ...], str]:
    rp = reasons_path(path)
    if not rp.exists():
        return {}
    out: dict[tuple[int, ...], str] = {}
    bad = 0
    for line in rp.read_text().splitlines():
        try:
            rec = json.loads(line)
            out[tuple(int(i) for i in rec["index"])] = str(rec["status"])
        except (ValueError, KeyError, TypeError):
            bad += 1
    if bad:
        notes.append(f"{rp.name}: {bad} unparseable line(s) ignored (torn by a kill?)")
    return out


def check_store(path: str | Path, deep: bool = True) -> StoreReport:
    """Check one store (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The ``.zarr`` directory.
    deep : bool
        Decode every chunk and check status/data/versions/reasons; False: only that the chunk
        files of done blocks exist (the cheap check of ``railsweep run``).

    Returns
    -------
    StoreReport
    """
    import zarr

    path = Path(path)
    try:
        group = zarr.open_group(str(path), mode="r")
        attrs = dict(group.attrs)
        lay = _layout(group)
    except Exception as exc:  # noqa: BLE001 - report, do not crash the table
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return StoreReport(path, {}, 0, 0, [], 0, [Fault(None, "-", "unreadable", msg)], [],
                           deep)
    fmt = int(attrs.get("store_format", 1))
    versions, legacy = stored_versions(path, attrs)
    targets = stored_targets(path, attrs)
    faults: list[Fault] = []
    notes: list[str] = []
    blocks = lay.blocks()
    done = _done_blocks(path, group, lay)
    done_set = set(done)
    if fmt >= 2:
        for name in lay.case_vars + lay.line_vars:
            arr = group[name]
            line = name in lay.line_vars
            for b in done:
                if not _chunk_file(path, arr, lay.line_block(b) if line else b).exists():
                    faults.append(Fault(b, name, "missing chunk", "chunk file missing"))
    else:
        notes.append("store format 1 (before checksums): chunk files of fill-valued chunks "
                     "are not stored, so missing chunks cannot be told apart")
    status = np.asarray(group["status"][...]) if not deep else None
    if deep:
        data = {n: _read(group[n], lay, blocks, n in lay.line_vars, faults, done_set)
                for n in lay.case_vars + lay.line_vars}
        for n in lay.coord_vars:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    np.asarray(group[n][...])
            except Exception as exc:  # noqa: BLE001
                faults.append(Fault(None, n, "corrupt chunk",
                                    f"coordinate does not decode ({type(exc).__name__}); "
                                    "rerun with overwrite=true"))
        status = data["status"]
        _check_blocks(lay, data, done, versions, faults, targets)
        if COMPILE_TARGET in data:
            _note_targets(data[COMPILE_TARGET], status, targets, notes)
        _check_reasons(path, lay, status, done, faults, notes)
    if legacy:
        notes.append("written before per-case model versions")
    if COMPILE_TARGET not in lay.case_vars:
        notes.append("written before per-case compile targets (issue 20)")
    counts = {name: int(np.sum(status == code)) for code, name in STATUS_NAMES.items()}
    faults = _dedupe(faults)
    return StoreReport(path, counts, len(blocks), len(done), versions, fmt, faults, notes, deep,
                       targets)


def _dedupe(faults: list[Fault]) -> list[Fault]:
    seen, out = set(), []
    for f in faults:
        key = (f.block, f.variable, f.kind)
        if key not in seen:
            seen.add(key)
            out.append(f)
    return out


def _note_targets(ct: np.ndarray, status: np.ndarray, targets: list[str],
                  notes: list[str]) -> None:
    """Note a store written on more than one compile target, with its cases per target."""
    ran = np.isin(status, RUN_CODES)
    used = [(i, int(((ct == i) & ran).sum())) for i in range(len(targets))]
    used = [(i, n) for i, n in used if n]
    if len(used) > 1:
        parts = ", ".join(f"{target_label(targets[i])} ({n:,} cases)" for i, n in used)
        notes.append(f"written on {len(used)} compile targets: {parts}; near-limit outcomes "
                     "can differ across targets (round-off), read them through ensemble members")


def _check_blocks(lay: _Layout, data: dict, done: list, versions: list[str],
                  faults: list[Fault], targets: list[str] | None = None) -> None:
    status = data["status"]
    wall = data.get("wall_time")
    derailed = data.get("derailed")
    mv = data.get(MODEL_VERSION)
    limit = data.get("limit_index")
    n_line = lay.shape[lay.line_axis]
    for b in done:
        sl = lay.slices(b)
        st = status[sl]
        bad = ~np.isin(st, [OK, UNSTABLE, FAILED, SKIPPED, ABSENT])
        if bad.any():
            codes = sorted({int(c) for c in st[bad]})
            faults.append(Fault(b, "status", "status/data",
                                f"{int(bad.sum())} cell(s) with status {codes} in a written "
                                "block"))
        ran = np.isin(st, RUN_CODES)
        not_run = np.isin(st, [SKIPPED, ABSENT])
        if wall is not None:
            w = wall[sl]
            if (ran & ~np.isfinite(w)).any():
                faults.append(Fault(b, "wall_time", "status/data",
                                    f"{int((ran & ~np.isfinite(w)).sum())} simulated case(s) "
                                    "without a finite wall_time"))
            if (not_run & np.isfinite(w)).any():
                faults.append(Fault(b, "wall_time", "status/data",
                                    "skipped/absent cell(s) with a wall_time"))
        if derailed is not None and (not_run & derailed[sl]).any():
            faults.append(Fault(b, "derailed", "status/data", "skipped/absent cell(s) derailed"))
        if mv is not None:
            m = mv[sl][st != MISSING]
            if ((m < 0) | (m >= len(versions))).any():
                faults.append(Fault(b, MODEL_VERSION, "model version",
                                    f"index {sorted({int(x) for x in m})} outside the "
                                    f"{len(versions)} model_versions of the attrs"))
        ct = data.get(COMPILE_TARGET)
        if ct is not None and targets is not None:
            m = ct[sl][np.isin(st, RUN_CODES)]
            if ((m < 0) | (m >= len(targets))).any():
                faults.append(Fault(b, COMPILE_TARGET, "compile target",
                                    f"index {sorted({int(x) for x in m})} outside the "
                                    f"{len(targets)} compile_targets of the attrs"))
        if limit is not None:
            lsl = sl[:lay.line_axis] + sl[lay.line_axis + 1:]
            li = limit[lsl]
            if ((li < -1) | (li >= n_line)).any():
                faults.append(Fault(b, "limit_index", "status/data",
                                    f"limit_index outside -1..{n_line - 1}"))


def _check_reasons(path: Path, lay: _Layout, status: np.ndarray, done: list,
                   faults: list[Fault], notes: list[str]) -> None:
    reasons = _reason_index(path, notes)
    for b in done:
        sl = lay.slices(b)
        st = status[sl]
        for code in (UNSTABLE, FAILED):
            for idx in np.argwhere(st == code):
                gidx = tuple(int(s.start + i) for s, i in zip(sl, idx, strict=True))
                if reasons.get(gidx) != STATUS_NAMES[code]:
                    faults.append(Fault(b, "reasons", "reasons",
                                        f"{STATUS_NAMES[code]} case {list(gidx)} has no reason "
                                        f"in {reasons_path(path).name}"))
                    break


def reset_blocks(path: str | Path, blocks: list[tuple[int, ...]]) -> int:
    """Make ``blocks`` missing again: delete their chunks (``status`` first) and their reasons.

    The caller holds the store's driver lock. Returns the number of chunk files deleted.
    """
    import zarr

    path = Path(path)
    if not blocks:
        return 0
    group = zarr.open_group(str(path), mode="r")
    lay = _layout(group)
    n = 0
    names = ["status", *[v for v in lay.case_vars if v != "status"], *lay.line_vars]
    for b in blocks:  # status first: a kill in between leaves a missing block, never a stale one
        for name in names:
            arr = group[name]
            f = _chunk_file(path, arr, lay.line_block(b) if name in lay.line_vars else b)
            if f.exists():
                f.unlink()
                n += 1
    _drop_reasons(path, lay, blocks)
    return n


def _drop_reasons(path: Path, lay: _Layout, blocks: list[tuple[int, ...]]) -> None:
    """Rewrite the reasons file without the reset blocks' entries (and unparseable lines)."""
    rp = reasons_path(path)
    if not rp.exists():
        return
    ranges = [lay.slices(b) for b in blocks]
    keep = []
    for line in rp.read_text().splitlines():
        try:
            idx = [int(i) for i in json.loads(line)["index"]]
        except (ValueError, KeyError, TypeError):
            continue
        if not any(all(s.start <= i < s.stop for s, i in zip(r, idx, strict=True))
                   for r in ranges):
            keep.append(line)
    tmp = rp.with_name(rp.name + ".tmp")
    tmp.write_text("".join(f"{line}\n" for line in keep))
    os.replace(tmp, rp)


def find_stores(out: Path) -> list[Path]:
    """The stores to check: ``out`` itself if it is a store, else every study store in it.

    A study store is a ``*.zarr`` with a per-case ``status`` array; derived stores such as the
    analysis's ``<study>-limits.zarr`` (rebuilt by ``railsweep analyze``) are not checked.
    """
    if out.suffix == ".zarr" and (out / "zarr.json").exists():
        return [out]
    if not out.is_dir():
        raise ConfigError(f"out={out}: no such folder")
    stores = sorted(p for p in out.glob("*.zarr") if p.is_dir() and (p / "status").is_dir())
    if not stores:
        raise ConfigError(f"out={out}: no .zarr stores in this folder")
    return stores


def _row(r: StoreReport, repaired: int | None) -> str:
    c = r.counts
    models = ",".join(v[:8] for v in r.versions) or "-"
    targets = ",".join(target_label(t).split()[0] for t in r.targets) or "-"
    state = "ok" if not r.faults else f"{len(r.faults)} fault(s)"
    if repaired is not None and r.damaged_blocks:
        state += f", reset {len(r.damaged_blocks)} block(s)"
    return (f"{r.path.name:<18} {r.done_blocks:>5}/{r.n_blocks:<5} {c.get('ok', 0):>8,} "
            f"{c.get('unstable', 0):>8,} {c.get('failed', 0):>7,} {c.get('skipped', 0):>8,} "
            f"{c.get('missing', 0):>8,}  {models:<17} {targets:<14} {state}")


def verify(out: str | Path, repair: bool = False, force_unlock: bool = False,
           file: Any = None) -> int:
    """Check every store under ``out``, print a table; return 0 (no faults left) or 1.

    Parameters
    ----------
    out : str or Path
        A folder of stores (``railsweep run`` ``out=``), or one ``.zarr``.
    repair : bool
        Reset the damaged blocks (under each store's driver lock) so ``run`` recomputes them.
    force_unlock : bool
        With ``repair``: take a lock held on another host.
    file : file, optional
        Where the table goes (stdout).
    """
    from sweep.engine.lock import StoreLock, lock_path, read_lock

    file = file or sys.stdout
    out = Path(out)
    stores = find_stores(out)
    print(f"railsweep verify: {out} ({len(stores)} store(s))", file=file)
    print(f"{'store':<18} {'blocks done':>11} {'ok':>8} {'unstable':>8} {'failed':>7} "
          f"{'skipped':>8} {'missing':>8}  {'models':<17} {'cpu targets':<14} state", file=file)
    left = 0
    details = []
    for path in stores:
        repaired = None
        if repair:
            with StoreLock(path, force=force_unlock):
                report = check_store(path)
                if report.damaged_blocks:
                    reset_blocks(path, report.damaged_blocks)
                    repaired = len(report.damaged_blocks)
        else:
            report = check_store(path)
            if lock_path(path).exists():
                info = read_lock(lock_path(path)) or {}
                report.notes.append(f"locked by pid {info.get('pid')} on {info.get('host')} "
                                    "(a run may be in progress)")
        print(_row(report, repaired), file=file)
        left += len(report.unrepairable) if repaired is not None else len(report.faults)
        for f in report.faults[:MAX_SHOWN]:
            where = "store" if f.block is None else f"block {f.block}"
            details.append(f"  {path.name} {where}: {f.variable}: {f.kind}: {f.detail}")
        if len(report.faults) > MAX_SHOWN:
            details.append(f"  {path.name}: ... and {len(report.faults) - MAX_SHOWN} more")
        details += [f"  {path.name}: note: {n}" for n in report.notes]
        if repaired:
            cases = "the next railsweep run with the same keys recomputes them"
            details.append(f"  {path.name}: reset {repaired} damaged block(s) to missing; {cases}")
    for line in details:
        print(line, file=file)
    return 1 if left else 0

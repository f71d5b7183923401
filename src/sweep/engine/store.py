"""One Zarr v3 result store per study and run: template, whole-chunk writes, resume, provenance.

Layout of ``<out>/<study>.zarr`` (written with ``consolidated=False``; consolidated metadata is
added at the end of each run for readers)::

    dims      vibration (vehicle, khy, feq, wave, step) · differential (vehicle, speed, shape,
              angle) · coupled (speed, shape, angle, frequency, phase, step)
    per case  derailed, t_derail, max_lateral, max_lift, psa, psa_rel, psv, psd, si, fs,
              teq_prime, residual, wall_time, status (0 missing, 1 ok, 2 unstable, 3 failed,
              4 skipped by the adaptive search, 5 absent: not a case, e.g. beyond a sine ladder)
    per line  limit_index (smallest derailing step, -1 none), monotone
    per case  model_version: index into the attrs ``model_versions`` (models source hashes) of
              the models code that computed the case (meaningful where status is not missing)
    per case  compile_target: index into the attrs ``compile_targets`` (JSON of the Numba CPU
              name and features, :func:`models._jit.compile_target`) of the worker that ran it
    attrs     resolved config YAML, config hashes, search, preset, package and code versions,
              model_versions / code_versions (one entry per models version present),
              compile_targets (one entry per CPU target present),
              store_format (2: CRC32C-checksummed chunks, every chunk of a done block written)

``<out>/<study>.reasons.jsonl`` keeps the reason of every unstable or failed case (one JSON
object a line; :func:`read_reasons`).

Life cycle: :func:`open_store` writes the template first (a lazily defined dataset,
``to_zarr(compute=False)``: metadata only) or reopens an existing store after checking its
config hash and layout. The driver then writes each finished batch with :meth:`StudyStore.write`:
whole chunks only (checked), data first, the reasons next, ``status`` last, each chunk file
written atomically by Zarr. So a case counts as done only once all its outputs are on disk: a
crash or kill loses no finished batch, and rerunning the same command runs only the blocks that
still have missing cases (:meth:`StudyStore.missing_blocks`).

Integrity (issue 11): every array is written with a CRC32C codec after Zstd, so a corrupt chunk
raises on read instead of returning data; every chunk of a written block is stored, even when it
holds only fill values (``write_empty_chunks=True``), so a chunk file missing from a done block
is a fault that :mod:`sweep.engine.verify` can see; a store records the models version of every case and
refuses a resume by a different one unless ``allow_model_change=true``; one driver per store
(:mod:`sweep.engine.lock`).

Compile targets (issue 20): Numba compiles for the host CPU, and round-off differs between CPU
targets, so a chaotic near-limit case can derail a step earlier or later on another target.
"Identical on resume" therefore means: the same models code *and* the same compile target. A
store records the target of every case; a resume on another target, or a batch from a worker of
another target, is accepted with a warning, and ``railsweep verify`` reports a store written on
more than one target. Across targets read near-limit lines through the ensemble members.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import re
import shutil
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from sweep.config import ConfigError, RailsweepConfig
from sweep.engine.worker import compile_target_json
from sweep.plan import BatchResult, StudyPlan
from sweep.provenance import code_version, package_versions
from sweep.schema import (
    COMPILE_TARGET,
    COMPILE_TARGET_ATTRS,
    COORD_ATTRS,
    FAILED,
    FLOAT_VARS,
    LINE_VARIABLES,
    MISSING,
    MODEL_VERSION,
    MODEL_VERSION_ATTRS,
    OK,
    SKIPPED,
    STATUS_NAMES,
    UNKNOWN_TARGET,
    UNSTABLE,
    VARIABLES,
)

# run-control keys that cannot alter a result (the store's config hash leaves them out)
RUN_KEYS: tuple[str, ...] = ("overwrite", "allow_model_change", "force_unlock", "repair",
                             "analyze")
HASH_EXCLUDE: tuple[str, ...] = ("cluster", "out", "study", "preset", *RUN_KEYS)
STORE_FORMAT = 2  # 1: before issue 11 (no checksums, fill-valued chunks not stored)


def models_version() -> str:
    """The models source hash (``models._jit.SOURCE_HASH``: a hash of every models source)."""
    import models._jit

    return str(models._jit.SOURCE_HASH)


def chunk_codecs() -> tuple:
    """Bytes-to-bytes codecs of every array: Zstd (level 0, Zarr's default), then CRC32C."""
    from zarr.codecs import Crc32cCodec, ZstdCodec

    return (ZstdCodec(level=0), Crc32cCodec())


def study_hash(cfg: RailsweepConfig, study: str) -> str:
    """Config hash of one study's store.

    The resolved config without ``cluster`` and ``out`` (``cfg.hash_without``), without the
    study/preset selection and without the other studies' grids, plus this study's grid: so
    ``study=vibration`` and ``study=all`` of the same preset share the vibration store, and any
    change that can alter this study's results (a grid axis, a model parameter, the search, the
    solver) gives a different hash.
    """
    import yaml

    data = yaml.safe_load(cfg.yaml)
    grid = (data.get("study") or {}).get(study)
    base = cfg.hash_without(*HASH_EXCLUDE)
    text = base + "\n" + yaml.safe_dump(grid, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def reasons_path(path: str | Path) -> Path:
    """The reason file that belongs to a store."""
    p = Path(path)
    return p.with_name(p.name.removesuffix(".zarr") + ".reasons.jsonl")


def read_reasons(path: str | Path) -> list[dict]:
    """Reasons of unstable/failed cases of a store (the last entry per case wins)."""
    rp = reasons_path(path)
    if not rp.exists():
        return []
    out: dict[str, dict] = {}
    for line in rp.read_text().splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:  # a torn last line after a kill
            continue
        out[json.dumps(rec.get("index"), sort_keys=True)] = rec
    return list(out.values())


def _template(plan: StudyPlan, attrs: dict):
    import dask.array as da
    import xarray as xr

    shape, chunks = plan.shape, plan.chunks
    la = plan.line_axis
    line_dims = plan.dims[:la] + plan.dims[la + 1:]
    line_shape = shape[:la] + shape[la + 1:]
    line_chunks = chunks[:la] + chunks[la + 1:]
    data: dict[str, Any] = {
        "derailed": (plan.dims, da.zeros(shape, dtype=bool, chunks=chunks)),
        "status": (plan.dims, da.zeros(shape, dtype=np.uint8, chunks=chunks)),
        "limit_index": (line_dims, da.full(line_shape, -1, dtype=np.int32, chunks=line_chunks)),
        "monotone": (line_dims, da.zeros(line_shape, dtype=bool, chunks=line_chunks)),
        MODEL_VERSION: (plan.dims, da.zeros(shape, dtype=np.int16, chunks=chunks)),
        COMPILE_TARGET: (plan.dims, da.zeros(shape, dtype=np.int16, chunks=chunks)),
    }
    for k in FLOAT_VARS:
        data[k] = (plan.dims, da.full(shape, np.nan, chunks=chunks))
    coords: dict[str, Any] = {d: (d, plan.coords[d]) for d in plan.dims}
    for name, (dims, values, a) in plan.aux_coords.items():
        coords[name] = xr.Variable(dims, values, attrs=a)
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    for k, (u, ln) in {**VARIABLES, **LINE_VARIABLES}.items():
        ds[k].attrs.update(units=u, long_name=ln)
    ds["status"].attrs.update(flag_values=list(STATUS_NAMES),
                              flag_meanings=" ".join(STATUS_NAMES.values()))
    ds["derailed"].attrs["flag_meanings"] = "false true"
    ds[MODEL_VERSION].attrs.update(MODEL_VERSION_ATTRS)
    ds[COMPILE_TARGET].attrs.update(COMPILE_TARGET_ATTRS)
    for d in plan.dims:
        ds[d].attrs.update(COORD_ATTRS.get((plan.name, d), COORD_ATTRS.get(d, {})))
    return ds




class StudyStore:
    """An open result store of one study (driver side).

    Parameters
    ----------
    path : Path
        The ``.zarr`` directory.
    plan : StudyPlan
        Its plan (layout).
    allow_model_change : bool
        Accept batches computed by a models version the store does not hold yet (it is added to
        the attrs ``model_versions``); otherwise :meth:`write` refuses them.
    """

    def __init__(self, path: Path, plan: StudyPlan, allow_model_change: bool = False):
        self.path = Path(path)
        self.plan = plan
        self.allow_model_change = bool(allow_model_change)
        self._versions: list[str] | None = None
        self._targets: list[str] | None = None

    def model_versions(self) -> list[str]:
        """The models versions (source hashes) present, in the order cases index them."""
        if self._versions is None:
            self._versions = stored_versions(self.path)[0]
        return list(self._versions)

    def _version_index(self, version: str) -> int:
        versions = self.model_versions()
        if version in versions:
            return versions.index(version)
        if not self.allow_model_change:
            raise ConfigError(
                f"{self.path}: a batch was computed by models version {version}, but the store "
                f"holds {', '.join(versions)}; install the same models code on every worker, or "
                "pass allow_model_change=true to mix versions (each case records its own)")
        import zarr

        group = zarr.open_group(str(self.path), mode="r+")
        codes = list(group.attrs.get("code_versions", []))
        codes += [""] * (len(versions) - len(codes))
        if version == models_version():
            codes.append(code_version())
        else:
            codes.append(f"models {version} (a worker's)")
        group.attrs.update({"model_versions": [*versions, version], "code_versions": codes})
        self._versions = [*versions, version]
        print(f"railsweep: {self.path.name} now holds models versions "
              f"{', '.join(self._versions)} (allow_model_change=true)", file=sys.stderr)
        self.consolidate()  # readers of consolidated metadata must see the new list at once
        return len(versions)

    def compile_targets(self) -> list[str]:
        """The compile targets present (JSON strings), in the order cases index them."""
        if self._targets is None:
            self._targets = stored_targets(self.path)
        return list(self._targets)

    def _target_index(self, target: str) -> int:
        targets = self.compile_targets()
        if target in targets:
            return targets.index(target)
        import zarr

        group = zarr.open_group(str(self.path), mode="r+")
        group.attrs.update({"compile_targets": [*targets, target]})
        self._targets = [*targets, target]
        if targets:
            warn_targets(self.path, targets, target)
        self.consolidate()
        return len(targets)

    def status(self) -> np.ndarray:
        """The per-case status array as stored."""
        import zarr

        return np.asarray(zarr.open_array(str(self.path / "status"), mode="r")[...])

    def missing_blocks(self) -> list[tuple[int, ...]]:
        """Blocks with at least one valid case still missing (in plan order)."""
        st = self.status()
        out = []
        for b in self.plan.blocks():
            sl = self.plan.block_slices(b)
            if np.any((st[sl] == MISSING) & self.plan.valid[sl]):
                out.append(b)
        return out

    def _check_aligned(self, slices: tuple[slice, ...]) -> None:
        for s, c, n, d in zip(slices, self.plan.chunks, self.plan.shape, self.plan.dims,
                              strict=True):
            if s.start % c != 0 or not (s.stop % c == 0 or s.stop == n) or s.stop - s.start > c:
                raise ValueError(f"{self.path.name}: region {d}[{s.start}:{s.stop}] is not one "
                                 f"whole chunk (chunk {c}, size {n})")

    def write(self, r: BatchResult) -> None:
        """Write one finished batch: whole chunks; data, then reasons, then status.

        The batch's models version and compile target (``r.model_version``,
        ``r.compile_target``, stamped by the worker's :func:`sweep.engine.worker.run_batch`;
        this process's if absent) are recorded per case with the data.

        Raises
        ------
        ConfigError
            The batch comes from a models version the store does not hold and
            ``allow_model_change`` is off (nothing is written).
        """
        import xarray as xr

        plan = self.plan
        self._check_aligned(r.slices)
        version = getattr(r, "model_version", None) or models_version()
        vidx = self._version_index(version)
        tidx = self._target_index(getattr(r, "compile_target", None) or compile_target_json())
        la = plan.line_axis
        line_dims = plan.dims[:la] + plan.dims[la + 1:]
        region = {d: s for d, s in zip(plan.dims, r.slices, strict=True)}
        data = {"derailed": (plan.dims, r.derailed),
                "limit_index": (line_dims, r.limit_index.astype(np.int32)),
                "monotone": (line_dims, r.monotone.astype(bool))}
        for k in FLOAT_VARS:
            data[k] = (plan.dims, r.values[k])
        data[MODEL_VERSION] = (plan.dims, np.full(r.status.shape, vidx, np.int16))
        data[COMPILE_TARGET] = (plan.dims, np.full(r.status.shape, tidx, np.int16))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            xr.Dataset(data).to_zarr(self.path, region=region, consolidated=False,
                                     zarr_format=3, write_empty_chunks=True)
        if r.reasons:
            lines = []
            for idx, code, reason in r.reasons:
                gidx = tuple(int(s.start + i) for s, i in zip(r.slices, idx, strict=True))
                key = {d: _jsonable(plan.coords[d][i]) for d, i in
                       zip(plan.dims, gidx, strict=True)}
                lines.append(json.dumps({"index": list(gidx), "case": key,
                                         "status": STATUS_NAMES[code], "reason": reason}))
            with open(reasons_path(self.path), "a") as f:
                f.write("\n".join(lines) + "\n")
                f.flush()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            xr.Dataset({"status": (plan.dims, r.status)}).to_zarr(
                self.path, region=region, consolidated=False, zarr_format=3,
                write_empty_chunks=True)

    def consolidate(self) -> None:
        """Write consolidated metadata so a plain ``xr.open_zarr(path)`` opens quietly and fast.

        The driver itself always reads and writes with ``consolidated=False``, so stale
        consolidated metadata can never hide a written chunk; it only carries the (fixed) array
        metadata and attrs.
        """
        import zarr

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "consolidated metadata is not part of the v3 spec"
            zarr.consolidate_metadata(str(self.path))

    def counts(self) -> dict[str, int]:
        """Number of cells per status name."""
        st = self.status()
        return {name: int(np.sum(st == code)) for code, name in STATUS_NAMES.items()}


def _jsonable(v: Any) -> Any:
    v = v.item() if isinstance(v, np.generic) else v
    return None if isinstance(v, float) and not np.isfinite(v) else v


def provenance(cfg: RailsweepConfig, plan: StudyPlan, search: str, preset: str) -> dict:
    """Store attrs: resolved config, hashes, versions, layout."""
    return {
        "title": f"railsweep {plan.name} study",
        "study": plan.name,
        "search": search,
        "preset": preset,
        "config_hash": study_hash(cfg, plan.name),
        "config_hash_full": cfg.hash_without("cluster", "out", *RUN_KEYS),
        "config_yaml": cfg.yaml,
        "line_dim": plan.line_dim,
        "n_cases": plan.n_cases,
        "status_codes": json.dumps(STATUS_NAMES),
        "reasons_file": reasons_path(Path(plan.name + ".zarr")).name,
        "package_versions": json.dumps(package_versions()),
        "code_version": code_version(),
        "model_versions": [models_version()],
        "code_versions": [code_version()],
        "compile_targets": [],  # filled by the first batch of each worker target
        "store_format": STORE_FORMAT,
        "chunk_checksum": "crc32c",
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "reference": "Tokunaga, Narita, Goto, QR of RTRI 62(2), 2021, Table 1",
    }


def _refuse(path: Path, why: str) -> ConfigError:
    return ConfigError(f"{path} {why}; rerun with overwrite=true to replace it, or choose "
                       "another out=PATH")


def stored_versions(path: str | Path, attrs: dict | None = None) -> tuple[list[str], bool]:
    """(models versions of a store, legacy): from the attrs ``model_versions``.

    A store written before per-case versions (legacy) has only ``code_version``
    ("... (models <hash>)"); its one hash is returned with ``legacy=True``.
    """
    if attrs is None:
        import zarr

        attrs = dict(zarr.open_group(str(path), mode="r").attrs)
    versions = attrs.get("model_versions")
    if versions:
        return [str(v) for v in versions], False
    m = re.search(r"\(models ([0-9a-f]+)\)", str(attrs.get("code_version", "")))
    return ([m.group(1)] if m else ["unknown"]), True


def stored_targets(path: str | Path, attrs: dict | None = None) -> list[str]:
    """The compile targets of a store (JSON strings; ``[]`` before its first batch)."""
    if attrs is None:
        import zarr

        attrs = dict(zarr.open_group(str(path), mode="r").attrs)
    return [str(t) for t in attrs.get("compile_targets") or []]


def target_label(target: str) -> str:
    """Short label (``"znver3 #1a2b3c4d"``) of a stored compile target JSON string."""
    from models._jit import compile_target_label

    try:
        return compile_target_label(json.loads(target))
    except (ValueError, TypeError, AttributeError):
        return "unreadable"


def warn_targets(path: Path, have: list[str], new: str) -> None:
    """One stderr line: ``path`` now mixes cases of several compile targets."""
    print(f"railsweep: warning: {Path(path).name} was written for CPU target(s) "
          f"{', '.join(target_label(t) for t in have)} and now gets cases compiled for "
          f"{target_label(new)}; near-limit cases can differ across targets (round-off), so a "
          "resumed store is identical to an uninterrupted run only on one target "
          "(railsweep verify lists the targets)", file=sys.stderr)


def describe_versions(path: str | Path) -> str:
    """One line: which models version(s) wrote a store, with case counts when mixed."""
    import zarr

    path = Path(path)
    group = zarr.open_group(str(path), mode="r")
    versions, legacy = stored_versions(path, dict(group.attrs))
    if legacy or MODEL_VERSION not in group:
        return f"{path.name}: models {versions[0]} (store from before per-case versions)"
    if len(versions) == 1:
        return f"{path.name}: models {versions[0]}"
    mv = np.asarray(group[MODEL_VERSION][...])
    done = np.isin(np.asarray(group["status"][...]), (OK, UNSTABLE, FAILED, SKIPPED))
    parts = [f"{v} ({int(((mv == i) & done).sum()):,} cases)" for i, v in enumerate(versions)]
    return f"{path.name}: models " + ", ".join(parts)


def _model_change(path: Path, have: list[str], now: str) -> ConfigError:
    return ConfigError(
        f"{path} was written by models version {', '.join(have)} and this is models version "
        f"{now}; rerun with overwrite=true to replace it, out=PATH for a new store, or "
        "allow_model_change=true to add cases of the new version (each case records its own)")


def _add_compile_target(path: Path, plan: StudyPlan) -> None:
    """Give a store from before issue 20 a ``compile_target`` array: its done cases get the
    entry ``UNKNOWN_TARGET`` (index 0). Every chunk is written, so the chunk-file check of a
    format-2 store sees no missing chunk in the done blocks."""
    import zarr

    group = zarr.open_group(str(path), mode="r+")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arr = group.create_array(COMPILE_TARGET, shape=plan.shape, chunks=plan.chunks,
                                 dtype=np.int16, fill_value=0, compressors=chunk_codecs(),
                                 dimension_names=plan.dims, attributes=COMPILE_TARGET_ATTRS,
                                 config={"write_empty_chunks": True})
        arr[...] = np.zeros(plan.shape, np.int16)  # every chunk stored: format 2 checks them
    done = np.isin(np.asarray(group["status"][...]), (OK, UNSTABLE, FAILED, SKIPPED))
    group.attrs.update({"compile_targets": [UNKNOWN_TARGET] if done.any() else []})


def _add_float_vars(path: Path, plan: StudyPlan, names: list[str]) -> None:
    """Give a store from before a per-case output existed (``x_derail`` and
    ``derail_wheelset``, issue 19) those arrays, NaN for every case (not computed then)."""
    import zarr

    group = zarr.open_group(str(path), mode="r+")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k in names:
            units, long_name = VARIABLES[k]
            arr = group.create_array(k, shape=plan.shape, chunks=plan.chunks, dtype=np.float64,
                                     fill_value=np.nan, compressors=chunk_codecs(),
                                     dimension_names=plan.dims,
                                     attributes={"units": units, "long_name": long_name,
                                                 "note": "NaN for cases computed before the "
                                                         "variable existed"},
                                     config={"write_empty_chunks": True})
            arr[...] = np.full(plan.shape, np.nan)  # every chunk stored: format 2 checks them


def _add_model_version(path: Path, plan: StudyPlan, version: str) -> None:
    """Give a legacy store a ``model_version`` array: its done cases get ``version`` (index 0,
    the fill value, so no chunk is written)."""
    import zarr

    group = zarr.open_group(str(path), mode="r+")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        group.create_array(MODEL_VERSION, shape=plan.shape, chunks=plan.chunks, dtype=np.int16,
                           fill_value=0, compressors=chunk_codecs(), dimension_names=plan.dims,
                           attributes=MODEL_VERSION_ATTRS)
    group.attrs.update({"model_versions": [version],
                        "code_versions": [str(group.attrs.get("code_version", ""))]})


def open_store(path: str | Path, plan: StudyPlan, cfg: RailsweepConfig, search: str = "grid",
               preset: str = "", overwrite: bool = False,
               allow_model_change: bool = False) -> StudyStore:
    """Create the template of a store, or reopen one written with the same config.

    Parameters
    ----------
    path : str or Path
        ``<out>/<study>.zarr``.
    plan : StudyPlan
        The study's plan.
    cfg : RailsweepConfig
        The resolved config (provenance, hash).
    search, preset : str
        For the attrs.
    overwrite : bool
        Replace an existing store (and its reasons file).
    allow_model_change : bool
        Resume a store written by another models version (:func:`models_version`); the new
        version is added to its ``model_versions`` at the first write.

    Raises
    ------
    ConfigError
        The store exists with a different config hash, layout or models version (one line
        saying what to do).
    """
    import zarr

    path = Path(path)
    want = study_hash(cfg, plan.name)
    if path.exists() and overwrite:
        shutil.rmtree(path)
        reasons_path(path).unlink(missing_ok=True)
    if path.exists():
        try:
            group = zarr.open_group(str(path), mode="r")
            attrs = dict(group.attrs)
        except Exception:  # noqa: BLE001 - anything unreadable is "not our store"
            raise _refuse(path, "exists and is not a readable railsweep store") from None
        have = attrs.get("config_hash")
        if have != want:
            raise _refuse(path, f"was written with a different config (hash {have}, now {want})")
        status = group.get("status")
        if status is None or tuple(status.shape) != plan.shape or \
                tuple(status.chunks) != plan.chunks:
            raise _refuse(path, "has a different layout (dims or chunks) than this plan")
        have, legacy = stored_versions(path, attrs)
        now = models_version()
        if now not in have and not allow_model_change:
            raise _model_change(path, have, now)
        if MODEL_VERSION not in group:
            _add_model_version(path, plan, have[0])
        if COMPILE_TARGET not in group:
            _add_compile_target(path, plan)
        if any(k not in group for k in FLOAT_VARS):
            _add_float_vars(path, plan, [k for k in FLOAT_VARS if k not in group])
        targets = stored_targets(path)
        here = compile_target_json()
        if targets and here not in targets:  # early word; each worker's batch is checked too
            warn_targets(path, targets, here)
        return StudyStore(path, plan, allow_model_change=allow_model_change)
    path.parent.mkdir(parents=True, exist_ok=True)
    reasons_path(path).unlink(missing_ok=True)
    ds = _template(plan, provenance(cfg, plan, search, preset))
    encoding = {name: {"compressors": chunk_codecs()} for name in ds.variables}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zarr: fixed-length strings have no v3 spec yet
        ds.to_zarr(path, mode="w", compute=False, consolidated=False, zarr_format=3,
                   encoding=encoding, write_empty_chunks=True)
    return StudyStore(path, plan, allow_model_change=allow_model_change)


def open_result(path: str | Path):
    """Open a study store as a labelled cube (``xr.open_zarr``, no consolidated metadata)."""
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return xr.open_zarr(path, consolidated=False)

"""All Numba options for the physics kernels live here, so they change in one place.

Every kernel is compiled with ``njit`` (nopython mode, no object-mode fallback), ``nogil`` (Dask
threads and Ray workers can run kernels side by side), ``cache`` (compile once per machine, not
per process) and IEEE-exact maths (``fastmath`` off, so results are reproducible bit for bit
between a serial loop and a distributed sweep).

Cache invalidation: Numba keys a cached kernel on the timestamp of the file that defines it only,
but our time loops inline helpers from other modules (contact, structure, track). So the on-disk
cache lives in a folder keyed by a hash of *all* ``models`` sources: editing any physics file
starts a fresh cache instead of silently running stale machine code. The folder is
``$RAILSWEEP_NUMBA_CACHE`` or ``$NUMBA_CACHE_DIR`` or ``~/.cache/railsweep/numba``, plus the hash.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba.core import config as _numba_config

JIT_OPTIONS: dict = {"nogil": True, "cache": True, "fastmath": False}


def _source_hash() -> str:
    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


SOURCE_HASH = _source_hash()


def cache_dir() -> str:
    """The folder holding this code version's compiled kernels."""
    base = (
        os.environ.get("RAILSWEEP_NUMBA_CACHE")
        or os.environ.get("NUMBA_CACHE_DIR")
        or str(Path.home() / ".cache" / "railsweep" / "numba")
    )
    return str(Path(base) / SOURCE_HASH)


def _jit(func, **extra):
    # Numba picks the cache locator when the dispatcher is created, so point it at our folder
    # for the duration of the decoration only (other libraries' caches are left alone).
    old = _numba_config.CACHE_DIR
    _numba_config.CACHE_DIR = cache_dir()
    try:
        return numba.njit(**extra, **JIT_OPTIONS)(func)
    finally:
        _numba_config.CACHE_DIR = old


def kernel(func):
    """Compile ``func`` as a physics kernel with the project's Numba options."""
    return _jit(func)


def inline_kernel(func):
    """Compile a small helper that kernels call in their inner loop (inlined into the caller's IR)."""
    return _jit(func, inline="always")


def compile_target() -> dict[str, str]:
    """The CPU target Numba compiles this process's kernels for.

    Numba compiles for the host CPU unless ``NUMBA_CPU_NAME`` / ``NUMBA_CPU_FEATURES`` say
    otherwise. Instruction selection and vector width differ between targets, so the round-off
    of a kernel can differ too, and a chaotic near-limit run can end a step earlier or later on
    another target. Stores record this per batch (``sweep.engine.store``) next to the models version.

    Returns
    -------
    dict
        ``cpu_name`` (LLVM's name, e.g. ``znver3``, ``skylake-avx512``, ``generic``),
        ``cpu_features`` (LLVM's ``+feat,-feat`` string), ``numba`` and ``llvm`` versions.

    Examples
    --------
    >>> t = compile_target()
    >>> sorted(t)
    ['cpu_features', 'cpu_name', 'llvm', 'numba']
    """
    import llvmlite.binding as ll
    from numba.core.codegen import get_host_cpu_features

    name = _numba_config.CPU_NAME or ll.get_host_cpu_name()
    features = _numba_config.CPU_FEATURES
    if features is None:
        features = get_host_cpu_features()
    return {"cpu_name": str(name), "cpu_features": str(features),
            "numba": numba.__version__, "llvm": ".".join(map(str, ll.llvm_version_info))}


def compile_target_label(target: dict[str, str]) -> str:
    """One short label of a :func:`compile_target`: ``"znver3 #1a2b3c4d"`` (features hashed)."""
    h = hashlib.sha256(target.get("cpu_features", "").encode()).hexdigest()[:8]
    return f"{target.get('cpu_name', '?')} #{h}"

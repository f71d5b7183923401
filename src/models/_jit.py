"""All Numba options for the physics kernels live here, so they change in one place.

Every kernel is compiled with ``njit`` (nopython mode, no object-mode fallback), ``nogil`` (Dask threads
and Ray workers can run kernels side by side), ``cache`` (compile once per machine, not per
process) and IEEE-exact maths (``fastmath`` off, so results are reproducible bit for bit
between a serial loop and a distributed sweep).
"""

from __future__ import annotations

import numba

JIT_OPTIONS: dict = {"nogil": True, "cache": True, "fastmath": False}


def kernel(func):
    """Compile ``func`` as a physics kernel with the project's Numba options."""
    return numba.njit(**JIT_OPTIONS)(func)


def inline_kernel(func):
    """Compile a small helper that kernels call in their inner loop (inlined by LLVM)."""
    return numba.njit(inline="always", **JIT_OPTIONS)(func)

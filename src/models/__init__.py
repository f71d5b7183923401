"""railsweep physics layer: parameter dataclasses and Numba kernels (numpy/numba/scipy only)."""

__version__ = "0.1.0"

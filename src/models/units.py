"""Physical constants and unit conversions: one home, names that say the direction.

Storage and kernels use SI (m, s, kg, N, rad). Display units (gal, km/h, mrad, deg, g) appear
only at the edges (CLI, configs, plots, reports) and are converted with these factors:
multiply a value in the unit on the left of ``_TO_`` by the factor to get the unit on the right.

    GAL_TO_M_S2 = 0.01        1 gal = 1 cm/s^2
    M_S2_TO_GAL = 100.0
    KMH_TO_M_S  = 1/3.6
    M_S_TO_KMH  = 3.6
    MRAD_TO_RAD = 1e-3
    RAD_TO_MRAD = 1e3
    G_TO_M_S2   = STANDARD_GRAVITY

References
----------
[R28] BIPM, *The International System of Units (SI)*, 9th ed., 2019: standard acceleration of
gravity g_n = 9.80665 m/s^2 (exact, by definition).

Examples
--------
Each factor and its inverse multiply to one; 1 g is 980.665 gal:

>>> from models.units import GAL_TO_M_S2, G_TO_M_S2, KMH_TO_M_S, M_S2_TO_GAL, M_S_TO_KMH
>>> GAL_TO_M_S2 * M_S2_TO_GAL, round(KMH_TO_M_S * M_S_TO_KMH, 12)
(1.0, 1.0)
>>> round(G_TO_M_S2 * M_S2_TO_GAL, 3)
980.665
>>> round(320 * KMH_TO_M_S, 2)  # 320 km/h in m/s
88.89
"""

from __future__ import annotations

import math

STANDARD_GRAVITY: float = 9.80665  # g_n [m/s^2], exact by definition (CGPM 1901) [R28]

GAL_TO_M_S2: float = 0.01
M_S2_TO_GAL: float = 100.0
KMH_TO_M_S: float = 1.0 / 3.6
M_S_TO_KMH: float = 3.6
MRAD_TO_RAD: float = 1e-3
RAD_TO_MRAD: float = 1e3
DEG_TO_RAD: float = math.pi / 180.0
RAD_TO_DEG: float = 180.0 / math.pi
G_TO_M_S2: float = STANDARD_GRAVITY

__all__ = ["STANDARD_GRAVITY", "GAL_TO_M_S2", "M_S2_TO_GAL", "KMH_TO_M_S", "M_S_TO_KMH",
           "MRAD_TO_RAD", "RAD_TO_MRAD", "DEG_TO_RAD", "RAD_TO_DEG", "G_TO_M_S2"]

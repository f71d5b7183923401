"""31-DOF railway vehicle: parameters, DOF layout and the assembly of the linear suspension.

Frames and signs
----------------
``x`` forward (running direction), ``y`` lateral to the left, ``z`` up; roll ``phi`` about x
(positive lifts the left side), pitch ``theta`` about y (positive lowers the front), yaw
``psi`` about z (positive turns the nose left). All coordinates are small displacements from
the static equilibrium, relative to the ground (the vehicle sees the ground acceleration as an
inertial force ``-m a_g`` on every body).

DOFs (index: name)
------------------
* 0–4   car body: y, z, phi, theta, psi
* 5–9   front bogie frame, 10–14 rear bogie frame: y, z, phi, theta, psi
* 15–30 wheelsets 0..3 (front to rear): y, z, phi, psi (4 each)

Suspension
----------
Every spring and damper joins a point of one body to the same point of another. A point at
``(xa, ya, za)`` from a body's centre of gravity moves by (small angles)

    dx = za theta - ya psi,   dy = y - za phi + xa psi,   dz = z + ya phi - xa theta,

so each scalar element ``k`` along one axis adds ``k g g^T`` to K, with ``g`` the difference of
the two points' rows. Gravity and the spring preloads cancel at the static equilibrium; what they
leave is the second-order (geometric) stiffness ``sum F_z za`` of each body in roll and pitch
(destabilising for a body on springs below its centre of gravity). Bilinear stoppers act on a
relative coordinate ``d = g q``: force ``-k_s (|d| - gap) sign(d)`` beyond the gap.

Dampers: Maxwell elements by default since issue 9 (``damper_model="maxwell"``; linear dashpots
in C with ``damper_model="linear"``). With ``damper_model="maxwell"`` the yaw and secondary
lateral dampers leave C and act on their strokes
``d = g q`` as Maxwell elements (relief-valve dashpot in series with a spring, :class:`DamperSet`,
:func:`maxwell_step`), whose dashpot elongations are internal states of the kernel, not DOFs.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from models._jit import inline_kernel
from models.params import Validated, quantity
from models.units import STANDARD_GRAVITY
from models.wheel_rail import WheelRailParams

__all__ = [
    "AXLE_SPIN_MODELS",
    "DAMPER_MODELS",
    "DOF_NAMES",
    "DamperSet",
    "GRAVITY",
    "N_DOF",
    "VehicleModel",
    "VehicleParams",
    "maxwell_step",
    "maxwell_table",
    "vehicle_model",
]

GRAVITY = STANDARD_GRAVITY  # [m/s^2], models.units
N_DOF = 31
BODY = 0
BOGIE = (5, 10)
WHEELSET = (15, 19, 23, 27)


def _names() -> list[str]:
    names = [f"body.{c}" for c in ("y", "z", "phi", "theta", "psi")]
    for j in range(2):
        names += [f"bogie{j}.{c}" for c in ("y", "z", "phi", "theta", "psi")]
    for i in range(4):
        names += [f"wheelset{i}.{c}" for c in ("y", "z", "phi", "psi")]
    return names


DOF_NAMES: tuple[str, ...] = tuple(_names())

# Sources cite the reference ids of docs/references.md ([R1]...[R19]); "assumed" values give the
# range published for comparable cars there. No value is calibrated since issue 9 (the first
# calibration changed only sec_lat_k; docs/validation-vehicle.md).
# yaw damper data: "Numerical Investigation into the Critical Speed and Frequency of the Hunting
# Motion in Railway Vehicle System", Math. Probl. Eng. 2019, 7163732, Table 2
# (https://www.hindawi.com/journals/mpe/2019/7163732/)
_MPE2019 = "[R8] Math. Probl. Eng. 2019:7163732 Table 2"
DAMPER_MODELS = ("linear", "maxwell")
AXLE_SPIN_MODELS = ("quasi_static", "inertial")


@dataclass(frozen=True)
class VehicleParams(Validated):
    """One car: masses, inertias, geometry and suspension (per element unless stated).

    The defaults are vehicle A: the one home of A's values, each field citing its source (a
    reference id of ``docs/references.bib``) or labelled assumed; vehicles B and C are declared
    in :mod:`models.parameter_sets`. No value is calibrated since issue 9
    (``docs/validation-vehicle.md``).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.3 and Table 1 (car length, bogie and axle distances,
    46 t).
    [R2], [R6], [R7], [R8] published values of comparable cars (ranges in
    ``docs/references.md`` §3).

    Examples
    --------
    >>> v = VehicleParams()
    >>> v.name, v.total_mass, v.mass_vector.shape
    ('A', 46000.0, (31,))
    >>> VehicleParams(body_mass=34e3).total_mass
    47200.0
    """

    _prefix = "vehicle."

    name: str = quantity("A", "", doc="vehicle label", source="[R1] Tokunaga et al. 2021 Table 1")
    # masses and inertias
    body_mass: float = quantity(32.8e3, "kg", 5e3, 80e3, doc="car body mass",
                                source="[R1] 46 t total minus 2 x 3.0 t bogies, 4 x 1.8 t "
                                       "wheelsets (split ours)")
    body_ix: float = quantity(1.0e5, "kg*m^2", 1e3, 1e7, doc="body roll inertia",
                             source="assumed; published 0.85e5-1.24e5 [R8, R7]")
    body_iy: float = quantity(1.7e6, "kg*m^2", 1e4, 1e8, doc="body pitch inertia",
                             source="assumed; published 1.56e6-2.08e6 [R7, R2, R6]")
    body_iz: float = quantity(1.7e6, "kg*m^2", 1e4, 1e8, doc="body yaw inertia",
                             source="assumed (= Iy); above published 1.10e6-1.52e6 [R8, R7], "
                                    "docs/references.md §4")
    bogie_mass: float = quantity(3.0e3, "kg", 500.0, 10e3, doc="bogie frame mass",
                                source="assumed; published 2615-3500 kg [R2, R8, R6, R7]")
    bogie_ix: float = quantity(1.8e3, "kg*m^2", 10.0, 1e5, doc="bogie roll inertia",
                               source="assumed; below published 2106-2522 [R8, R7], docs/references.md §4")
    bogie_iy: float = quantity(2.2e3, "kg*m^2", 10.0, 1e5, doc="bogie pitch inertia",
                               source="assumed; published 1476-3930 [R2, R7, R6]")
    bogie_iz: float = quantity(3.0e3, "kg*m^2", 10.0, 1e5, doc="bogie yaw inertia",
                               source="assumed; published 2600-3100 [R8, R7]")
    wheelset_mass: float = quantity(1.8e3, "kg", 500.0, 5e3, doc="wheelset mass",
                                   source="assumed; published 1780-2400 kg [R6, R2, R7, R8]")
    wheelset_ix: float = quantity(1.0e3, "kg*m^2", 10.0, 1e4, doc="wheelset roll inertia",
                                  source="assumed; published 730 [R7] (one value)")
    wheelset_iz: float = quantity(1.0e3, "kg*m^2", 10.0, 1e4, doc="wheelset yaw inertia",
                                  source="assumed; published 990-1029 [R7, R8]")
    wheelset_iy: float = quantity(112.0, "kg*m^2", 0.0, 1e3,
                                  doc="wheelset spin (polar) inertia, for the gyroscopic moments",
                                  source="assumed: Manchester benchmark wheelset (1 813 kg) value "
                                         "112 kg m^2 [R2] (as recalled); 84 kg m^2 in [R7]")
    axle_spin: str = quantity("quasi_static", "", doc="axle spin: 'quasi_static' (torque balance "
                              "each step) or 'inertial' (a state with wheelset_iy; issue 17: "
                              "1.4-1.7x faster, moves limits)",
                              source="numerical choice: docs/vehicle-model.md 'Axle spin' and "
                                     "'Inertial axle spin'; docs/ladder-comparison-spin.md")
    # geometry
    bogie_half_distance: float = quantity(7.5, "m", 1.0, 15.0, doc="half bogie-centre distance",
                                          source="[R1] Tokunaga et al. 2021 §2.3 (15 m)")
    axle_half_distance: float = quantity(1.25, "m", 0.5, 2.0, doc="half axle distance",
                                         source="[R1] Tokunaga et al. 2021 §2.3 (2.5 m)")
    body_cg_height: float = quantity(1.7, "m", 0.8, 2.5, doc="body CG above rail top",
                                     source="assumed; no public Shinkansen value; ~1.59 m derived "
                                            "from [R8], docs/references.md §3.2")
    bogie_cg_height: float = quantity(0.65, "m", 0.3, 1.2, doc="bogie frame CG above rail",
                                      source="assumed; ~0.58 m derived from [R8]")
    primary_height: float = quantity(0.55, "m", 0.3, 1.0, doc="primary spring action height",
                                     source="assumed (no public value found)")
    primary_half_span: float = quantity(1.0, "m", 0.5, 1.5, doc="half lateral axle-box span",
                                        source="[R8] (1.0 m)")
    air_spring_height: float = quantity(0.95, "m", 0.5, 1.5, doc="air spring height",
                                        source="assumed; ~0.74 m derived from [R8]")
    air_spring_half_span: float = quantity(1.23, "m", 0.6, 1.6, doc="half air-spring span",
                                           source="[R8] (1.23 m)")
    lateral_damper_height: float = quantity(0.75, "m", 0.3, 1.5, doc="lateral damper height",
                                            source="assumed; ~0.62 m derived from [R8]")
    yaw_damper_half_span: float = quantity(1.35, "m", 0.5, 1.6, doc="half yaw-damper span",
                                           source="[R8] (1.35 m)")
    yaw_damper_height: float = quantity(0.75, "m", 0.3, 1.5, doc="yaw damper height",
                                        source="assumed (no public value found)")
    stopper_height: float = quantity(0.75, "m", 0.3, 1.5, doc="secondary lateral stopper height",
                                     source="assumed (no public value found)")
    # primary suspension (per axle box)
    primary_kx: float = quantity(10e6, "N/m", 0.0, 1e9, doc="primary longitudinal stiffness",
                                 source="assumed; below published 11.68-85 MN/m [R7, R8], "
                                        "docs/references.md §4")
    primary_ky: float = quantity(6e6, "N/m", 0.0, 1e9, doc="primary lateral stiffness",
                                 source="assumed; below published 7.4-15 MN/m [R7, R8], "
                                        "docs/references.md §4")
    primary_kz: float = quantity(1.0e6, "N/m", 1e4, 1e8, doc="primary vertical stiffness",
                                 source="assumed; published 0.59-1.2 MN/m per box [R6, R8, R7, R2]")
    primary_cy: float = quantity(0.0, "N*s/m", 0.0, 1e7, doc="primary lateral damping",
                                 source="assumed (no lateral axle-box damper); [R8] has 10 kN s/m")
    primary_cz: float = quantity(15e3, "N*s/m", 0.0, 1e7, doc="primary vertical damping",
                                 source="assumed; published 4-20 kN s/m per box [R2, R7, R6, R8]")
    # secondary suspension (per air spring, per damper)
    air_spring_kz: float = quantity(0.4e6, "N/m", 1e4, 1e8, doc="air spring vertical stiffness",
                                    source="assumed; published 0.2-0.61 MN/m [R8, R6, R2, R7]")
    air_spring_ky: float = quantity(0.18e6, "N/m", 1e3, 1e8,
                                    doc="air spring lateral (= longitudinal) stiffness",
                                    source="assumed; published 0.179-0.2 MN/m [R7, R8]")
    air_spring_cz: float = quantity(30e3, "N*s/m", 0.0, 1e7,
                                    doc="air spring vertical damping (orifice)",
                                    source="assumed; published 9.8-45 kN s/m [R7, R8, R2, R6]")
    air_spring_cy: float = quantity(5e3, "N*s/m", 0.0, 1e7, doc="air spring lateral damping",
                                    source="assumed (no public value found)")
    lateral_damper_c: float = quantity(40e3, "N*s/m", 0.0, 1e7,
                                       doc="secondary lateral damper (one per bogie)",
                                       source="assumed; published 30-54.8 kN s/m [R8, R7]")
    yaw_damper_c: float = quantity(200e3, "N*s/m", 0.0, 1e7,
                                   doc="yaw damper (two per bogie, longitudinal)",
                                   source="assumed; published 300 kN s/m [R8] (one value)")
    anti_roll_k: float = quantity(0.0, "N*m/rad", 0.0, 1e8, doc="anti-roll bar per bogie",
                                  source="none: A has a bolster bogie without anti-roll bar, "
                                         "docs/references.md §2")
    # stoppers (bilinear)
    sec_lat_gap: float = quantity(0.03, "m", 0.0, 0.2, doc="secondary lateral stopper gap",
                                  source="assumed; calibration scan (25/30/35 mm) kept it, "
                                         "docs/validation-vehicle.md")
    sec_lat_k: float = quantity(2.0e6, "N/m", 0.0, 1e9, doc="secondary lateral stopper stiffness",
                                source="assumed 2 MN/m; the calibration rule kept it under the "
                                       "issue-9 contact (3.5 MN/m before), "
                                       "docs/validation-vehicle.md; no public value")
    prim_lat_gap: float = quantity(0.005, "m", 0.0, 0.1, doc="primary lateral stopper gap",
                                   source="assumed (no public value found)")
    prim_lat_k: float = quantity(10e6, "N/m", 0.0, 1e9, doc="primary lateral stopper stiffness",
                                 source="assumed (no public value found)")
    sec_vert_gap: float = quantity(0.04, "m", 0.0, 0.2, doc="air spring bump stop gap",
                                   source="assumed (no public value found)")
    sec_vert_k: float = quantity(5e6, "N/m", 0.0, 1e9, doc="air spring bump stop stiffness",
                                 source="assumed (no public value found)")
    prim_vert_gap: float = quantity(0.03, "m", 0.0, 0.2, doc="primary bump stop gap",
                                    source="assumed (no public value found)")
    prim_vert_k: float = quantity(5e6, "N/m", 0.0, 1e9, doc="primary bump stop stiffness",
                                  source="assumed (no public value found)")
    # damper law of the yaw and secondary lateral dampers ("linear": the pre-issue-9 dashpots)
    damper_model: str = quantity("maxwell", "", doc="yaw/lateral damper law: 'maxwell' (relief "
                                 "valve + series stiffness) or 'linear' dashpot",
                                 source="yaw damper law " + _MPE2019 + "; docs/vehicle-model.md "
                                        "'Damper law'")
    yaw_damper_relief_force: float = quantity(
        3e3, "N", 0.0, 1e6, lo_open=True, doc="yaw damper relief (blow-off) force (maxwell)",
        source=_MPE2019 + ": blow-off 3 kN (at 0.01 m/s with 300 kN s/m; A: 1.5 cm/s)")
    yaw_damper_c2: float = quantity(
        20e3, "N*s/m", 0.0, 1e7, lo_open=True,
        doc="yaw damper slope beyond the relief force (maxwell)",
        source=_MPE2019 + ": second-stage damping 20 kN s/m")
    yaw_damper_series_k: float = quantity(
        10e6, "N/m", 0.0, 1e10, lo_open=True,
        doc="yaw damper series stiffness: end bushes + oil (maxwell)",
        source=_MPE2019 + ": series stiffness 10 MN/m (oil + rubber: Huang & Zeng, VSD 56(12), 2018)")
    lateral_damper_relief_force: float = quantity(
        10e3, "N", 0.0, 1e6, lo_open=True,
        doc="secondary lateral damper relief force (maxwell)",
        source="assumed (10-20 kN class; no public data found; relief at 0.25 m/s with 40 kN s/m)")
    lateral_damper_c2: float = quantity(
        3e3, "N*s/m", 0.0, 1e7, lo_open=True,
        doc="secondary lateral damper slope beyond the relief force (maxwell)",
        source="assumed (c/13: the post/pre-relief ratio 20/300 of the yaw damper of " + _MPE2019 + ")")
    lateral_damper_series_k: float = quantity(
        5e6, "N/m", 0.0, 1e10, lo_open=True,
        doc="secondary lateral damper series stiffness (maxwell)",
        source="assumed (half the yaw damper's 10 MN/m of " + _MPE2019 + ")")

    def _check(self) -> None:
        super()._check()
        if self.bogie_cg_height >= self.body_cg_height:
            self.fail("bogie_cg_height", self.bogie_cg_height,
                      f"must be below vehicle.body_cg_height={self.body_cg_height} m")
        if self.axle_spin not in AXLE_SPIN_MODELS:
            self.fail("axle_spin", self.axle_spin, f"must be one of {', '.join(AXLE_SPIN_MODELS)}")
        if self.axle_spin == "inertial" and self.wheelset_iy <= 0.0:
            self.fail("wheelset_iy", self.wheelset_iy, "kg*m^2 must be > 0 with "
                      "vehicle.axle_spin=inertial (the spin's inertia)")
        if self.damper_model not in DAMPER_MODELS:
            self.fail("damper_model", self.damper_model, f"must be one of {', '.join(DAMPER_MODELS)}")
        if self.damper_model == "maxwell":
            for kind in ("yaw", "lateral"):
                c, c2 = getattr(self, f"{kind}_damper_c"), getattr(self, f"{kind}_damper_c2")
                if c > 0.0 and c2 > c:
                    self.fail(f"{kind}_damper_c2", c2, f"N*s/m must not exceed vehicle.{kind}_damper_c"
                              f"={c:g} N*s/m (the slope beyond the relief force is the smaller one)")

    @property
    def total_mass(self) -> float:
        """Mass of the whole car [kg]."""
        return self.body_mass + 2.0 * self.bogie_mass + 4.0 * self.wheelset_mass

    @property
    def mass_vector(self) -> np.ndarray:
        """Diagonal of the mass matrix [kg, kg*m^2] in DOF order."""
        body = [self.body_mass, self.body_mass, self.body_ix, self.body_iy, self.body_iz]
        bog = [self.bogie_mass, self.bogie_mass, self.bogie_ix, self.bogie_iy, self.bogie_iz]
        ws = [self.wheelset_mass, self.wheelset_mass, self.wheelset_ix, self.wheelset_iz]
        return np.array(body + bog + bog + ws * 4, dtype=np.float64)


@dataclass(frozen=True)
class VehicleModel:
    """Assembled vehicle for the kernel.

    Attributes
    ----------
    mass : np.ndarray
        (31,) diagonal mass [kg, kg m^2].
    K, C : np.ndarray
        (31, 31) linear stiffness [N/m ...] and damping [N s/m ...] (geometric stiffness in K).
    stop_idx : np.ndarray
        (ns, 6) int DOF indices of each stopper's relative coordinate (-1 = unused).
    stop_coef : np.ndarray
        (ns, 6) coefficients of those DOFs.
    stop_par : np.ndarray
        (ns, 2) gap [m] and stiffness [N/m].
    stop_names : tuple[str, ...]
    x_wheelset : np.ndarray
        (4,) longitudinal wheelset positions from the car centre [m], front first.
    wheelset_load : float
        Static vertical load of one wheelset on the rails [N].

    Examples
    --------
    >>> m = vehicle_model(VehicleParams(), WheelRailParams())
    >>> m.K.shape, m.x_wheelset.tolist()
    ((31, 31), [8.75, 6.25, -6.25, -8.75])
    >>> len(m.stop_names), m.stop_names[:2]
    (18, ('sec_vert0L', 'sec_vert0R'))
    """

    mass: np.ndarray
    K: np.ndarray
    C: np.ndarray
    stop_idx: np.ndarray
    stop_coef: np.ndarray
    stop_par: np.ndarray
    stop_names: tuple
    x_wheelset: np.ndarray
    wheelset_load: float
    dampers: DamperSet | None = None


@dataclass(frozen=True)
class DamperSet:
    """Yaw and secondary lateral dampers as nonlinear Maxwell elements (``damper_model="maxwell"``).

    Each element acts on its stroke ``d = g q`` (the same relative coordinate as a linear element
    ``c g g^T``): a dashpot with a bilinear relief law in series with a spring ``k_s``. The
    dashpot force is ``c v`` up to the relief force ``F_r`` (relief velocity ``v_r = F_r / c``)
    and ``sign(v) (F_r + c2 (|v| - v_r))`` beyond; the spring carries the same force
    ``F = k_s (d - x)``, with ``x`` the dashpot elongation (an internal state of the kernel, not
    a DOF).

    Attributes
    ----------
    idx : np.ndarray
        (nd, 6) int DOF indices of each stroke (-1 = unused).
    coef : np.ndarray
        (nd, 6) coefficients of those DOFs.
    par : np.ndarray
        (nd, 4) series stiffness k_s [N/m], damping c [N s/m], relief force F_r [N], slope
        beyond the relief c2 [N s/m].
    names : tuple[str, ...]
        ``yaw{j}L``/``yaw{j}R`` (bogie j, left/right), ``lateral{j}``.

    References
    ----------
    [R8] Math. Probl. Eng. 2019, 7163732, Table 2 (yaw damper: 300 kN s/m, 10 MN/m series
    stiffness, 3 kN blow-off).

    Examples
    --------
    >>> d = vehicle_model(VehicleParams(), WheelRailParams()).dampers
    >>> d.names
    ('lateral0', 'yaw0L', 'yaw0R', 'lateral1', 'yaw1L', 'yaw1R')
    >>> d.par[1].tolist()  # yaw damper: k_s, c, F_r, c2
    [10000000.0, 200000.0, 3000.0, 20000.0]
    >>> vehicle_model(VehicleParams(damper_model="linear"), WheelRailParams()).dampers is None
    True
    """

    idx: np.ndarray
    coef: np.ndarray
    par: np.ndarray
    names: tuple


def maxwell_table(par: np.ndarray, dt: float) -> np.ndarray:
    """Per-step coefficients of the Maxwell dampers for the kernel (exact for a stroke linear in t).

    Parameters
    ----------
    par : np.ndarray
        (nd, 4) k_s [N/m], c [N s/m], F_r [N], c2 [N s/m] (:class:`DamperSet`).
    dt : float
        Integrator step [s].

    Returns
    -------
    np.ndarray
        (nd, 8): k_s, F_r, v_r = F_r / c, e1, a1, e2, a2, b2 with ``tau1 = c / k_s``,
        ``e1 = exp(-dt / tau1)``, ``a1 = tau1 (1 - e1)``, the same with ``tau2 = c2 / k_s`` and
        ``b2 = (F_r / k_s) (1 - e2)`` (see :func:`maxwell_step`).

    Examples
    --------
    >>> tab = maxwell_table(np.array([[1e7, 3e5, 3e3, 2e4]]), 1e-3)
    >>> tab.shape, tab[0, :3].tolist()  # k_s, F_r, v_r = F_r / c
    ((1, 8), [10000000.0, 3000.0, 0.01])
    >>> bool(np.isclose(tab[0, 3], np.exp(-1e-3 / 0.03)))  # e1, tau1 = c / k_s = 30 ms
    True
    """
    ks, c, fr, c2 = (par[:, i] for i in range(4))
    tau1, tau2 = c / ks, c2 / ks
    e1, e2 = np.exp(-dt / tau1), np.exp(-dt / tau2)
    out = np.column_stack([ks, fr, fr / c, e1, tau1 * (1.0 - e1), e2, tau2 * (1.0 - e2),
                           fr / ks * (1.0 - e2)])
    return np.ascontiguousarray(out)


@inline_kernel
def maxwell_step(p, st, i, d, inv_dt):
    """Advance Maxwell damper ``i`` by one step to the stroke ``d`` [m]; returns its force [N].

    ``p`` is the table of :func:`maxwell_table`; row ``i`` of ``st`` (nd, 3) holds the stroke of
    the previous step [m], the spring elongation ``s = d - x`` [m] and the force ``k_s s`` [N]
    (updated). Within a step the
    stroke rate ``v = (d - d_prev) / dt`` is constant, and on each branch of the relief law the
    spring elongation obeys ``ds/dt = b - s / tau``, solved exactly:
    below the relief ``s = s_n e1 + a1 v``; beyond it (sign ``sg``)
    ``s = s_n e2 + a2 (v - sg v_r) + sg b2``. A step that crosses back below the relief force
    within the step ends on it (first-order error in those steps only). Unconditionally stable
    (for any k_s; k_s -> inf gives the dashpot ``c v``).

    References
    ----------
    [R8] Math. Probl. Eng. 2019, 7163732, Table 2 (relief-valve yaw damper with series
    stiffness).

    Examples
    --------
    A stroke at a constant 5 mm/s, below the relief velocity 10 mm/s: after many time
    constants ``c / k_s`` (30 ms) the force is the dashpot's ``c v``; at 0.1 m/s the relief
    law ``F_r + c2 (v - v_r)`` holds:

    >>> p = maxwell_table(np.array([[1e7, 3e5, 3e3, 2e4]]), 1e-3)
    >>> for v in (0.005, 0.1):
    ...     st = np.zeros((1, 3))
    ...     for k in range(1, 401):
    ...         f = maxwell_step(p, st, 0, v * k * 1e-3, 1e3)
    ...     print(round(f, 1))
    1500.0
    4800.0
    """
    ks = p[i, 0]
    fr = p[i, 1]
    v = (d - st[i, 0]) * inv_dt
    s_n = st[i, 1]
    s = s_n * p[i, 3] + p[i, 4] * v
    if abs(ks * s) > fr:
        sg = 1.0 if s > 0.0 else -1.0
        s = s_n * p[i, 5] + p[i, 6] * (v - sg * p[i, 2]) + sg * p[i, 7]
        if sg * ks * s < fr:
            s = sg * fr / ks
    f = ks * s
    st[i, 0] = d
    st[i, 1] = s
    st[i, 2] = f
    return f


def _row(base: int, xa: float, ya: float, za: float, axis: str, wheelset: bool) -> np.ndarray:
    """Displacement of a body point along ``axis`` as a 31-vector over the DOFs."""
    g = np.zeros(N_DOF)
    iy, iz, iphi = base, base + 1, base + 2
    ith = -1 if wheelset else base + 3
    ipsi = base + 3 if wheelset else base + 4
    if axis == "x":
        if ith >= 0:
            g[ith] += za
        g[ipsi] += -ya
    elif axis == "y":
        g[iy] += 1.0
        g[iphi] += -za
        g[ipsi] += xa
    else:
        g[iz] += 1.0
        g[iphi] += ya
        if ith >= 0:
            g[ith] += -xa
    return g


@functools.lru_cache(maxsize=32)
def vehicle_model(v: VehicleParams, wr: WheelRailParams) -> VehicleModel:
    """Assemble the linear suspension matrices and the stopper list (cached).

    Parameters
    ----------
    v : VehicleParams
    wr : WheelRailParams
        Supplies the wheel radius (axle height) [m].

    Returns
    -------
    VehicleModel

    References
    ----------
    [R3] Iwnicki (ed.) 2006, ch. 3 (suspension elements of bolster and bolsterless bogies).

    Examples
    --------
    The stiffness and damping matrices are symmetric; the four wheelsets carry the whole car:

    >>> v = VehicleParams()
    >>> m = vehicle_model(v, WheelRailParams())
    >>> bool(np.array_equal(m.K, m.K.T)), bool(np.array_equal(m.C, m.C.T))
    (True, True)
    >>> round(4.0 * m.wheelset_load / (v.total_mass * GRAVITY), 12)
    1.0
    >>> vehicle_model(v, WheelRailParams()) is m  # cached
    True
    """
    r0 = wr.wheel_radius
    hb, ht = v.body_cg_height, v.bogie_cg_height
    a, l1 = v.bogie_half_distance, v.axle_half_distance
    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))
    stops: list[tuple[str, np.ndarray, float, float]] = []
    maxwell = v.damper_model == "maxwell"
    dampers: list[tuple] = []

    def add(g: np.ndarray, k: float, c: float) -> None:
        K[:, :] += k * np.outer(g, g)
        C[:, :] += c * np.outer(g, g)

    def pair(b1, p1, ws1, b2, p2, ws2, axis):
        return _row(b2, *p2, axis, ws2) - _row(b1, *p1, axis, ws1)

    xb = (a, -a)
    x_ws = np.array([a + l1, a - l1, -a + l1, -a - l1])
    load_body_spring = v.body_mass * GRAVITY / 4.0  # per air spring
    load_box = (v.body_mass / 2.0 + v.bogie_mass) * GRAVITY / 4.0  # per axle box
    geo = np.zeros(N_DOF)
    for j in range(2):
        bj = BOGIE[j]
        # air springs (and their bump stops)
        for side in (1.0, -1.0):
            yb = side * v.air_spring_half_span
            pb = (xb[j], yb, v.air_spring_height - hb)
            pt = (0.0, yb, v.air_spring_height - ht)
            for ax, k, c in (("x", v.air_spring_ky, 0.0), ("y", v.air_spring_ky, v.air_spring_cy),
                             ("z", v.air_spring_kz, v.air_spring_cz)):
                add(pair(bj, pt, False, BODY, pb, False, ax), k, c)
            stops.append((f"sec_vert{j}{'L' if side > 0 else 'R'}",
                           pair(bj, pt, False, BODY, pb, False, "z"), v.sec_vert_gap, v.sec_vert_k))
            geo[BODY + 2] += load_body_spring * pb[2]
            geo[BODY + 3] += load_body_spring * pb[2]
            geo[bj + 2] += -load_body_spring * pt[2]
            geo[bj + 3] += -load_body_spring * pt[2]
        # lateral damper and secondary lateral stopper at the bogie centre
        g_lat = pair(bj, (0.0, 0.0, v.lateral_damper_height - ht), False,
                     BODY, (xb[j], 0.0, v.lateral_damper_height - hb), False, "y")
        if maxwell:
            if v.lateral_damper_c > 0.0:
                dampers.append((f"lateral{j}", g_lat, v.lateral_damper_series_k, v.lateral_damper_c,
                                v.lateral_damper_relief_force, v.lateral_damper_c2))
        else:
            add(g_lat, 0.0, v.lateral_damper_c)
        stops.append((f"sec_lat{j}", pair(bj, (0.0, 0.0, v.stopper_height - ht), False,
                                         BODY, (xb[j], 0.0, v.stopper_height - hb), False, "y"),
                       v.sec_lat_gap, v.sec_lat_k))
        # yaw dampers
        for side in (1.0, -1.0):
            yd = side * v.yaw_damper_half_span
            g_yaw = pair(bj, (0.0, yd, v.yaw_damper_height - ht), False,
                         BODY, (xb[j], yd, v.yaw_damper_height - hb), False, "x")
            if maxwell:
                if v.yaw_damper_c > 0.0:
                    dampers.append((f"yaw{j}{'L' if side > 0 else 'R'}", g_yaw,
                                    v.yaw_damper_series_k, v.yaw_damper_c,
                                    v.yaw_damper_relief_force, v.yaw_damper_c2))
            else:
                add(g_yaw, 0.0, v.yaw_damper_c)
        # anti-roll bar
        g = np.zeros(N_DOF)
        g[BODY + 2], g[bj + 2] = 1.0, -1.0
        add(g, v.anti_roll_k, 0.0)
        # primary suspension
        for k_ax in range(2):
            i = 2 * j + k_ax
            wi = WHEELSET[i]
            xa = x_ws[i] - xb[j]
            for side in (1.0, -1.0):
                yb = side * v.primary_half_span
                pt = (xa, yb, v.primary_height - ht)
                pw = (0.0, yb, v.primary_height - r0)
                for ax, k, c in (("x", v.primary_kx, 0.0), ("y", v.primary_ky, v.primary_cy),
                                 ("z", v.primary_kz, v.primary_cz)):
                    add(pair(wi, pw, True, bj, pt, False, ax), k, c)
                stops.append((f"prim_vert{i}{'L' if side > 0 else 'R'}",
                               pair(wi, pw, True, bj, pt, False, "z"),
                               v.prim_vert_gap, v.prim_vert_k))
                geo[bj + 2] += load_box * pt[2]
                geo[bj + 3] += load_box * pt[2]
            stops.append((f"prim_lat{i}", pair(wi, (0.0, 0.0, 0.0), True,
                                              bj, (xa, 0.0, r0 - ht), False, "y"),
                           v.prim_lat_gap, v.prim_lat_k))
    K[np.diag_indices(N_DOF)] += geo
    ns = len(stops)
    idx = -np.ones((ns, 6), dtype=np.int64)
    coef = np.zeros((ns, 6))
    par = np.zeros((ns, 2))
    for s, (_, g, gap, k) in enumerate(stops):
        nz = np.flatnonzero(g)
        if nz.size > 6:
            raise RuntimeError("stopper row has more than 6 entries")
        idx[s, : nz.size] = nz
        coef[s, : nz.size] = g[nz]
        par[s] = gap, k
    for arr in (K, C, idx, coef, par, x_ws):
        arr.setflags(write=False)
    return VehicleModel(
        mass=v.mass_vector, K=K, C=C, stop_idx=idx, stop_coef=coef, stop_par=par,
        stop_names=tuple(s[0] for s in stops), x_wheelset=x_ws,
        wheelset_load=v.total_mass * GRAVITY / 4.0,
        dampers=_damper_set(dampers) if maxwell and dampers else None,
    )


def _damper_set(dampers: list[tuple]) -> DamperSet:
    nd = len(dampers)
    idx = -np.ones((nd, 6), dtype=np.int64)
    coef = np.zeros((nd, 6))
    par = np.zeros((nd, 4))
    for s, (_, g, ks, c, fr, c2) in enumerate(dampers):
        nz = np.flatnonzero(g)
        if nz.size > 6:
            raise RuntimeError("damper row has more than 6 entries")
        idx[s, : nz.size] = nz
        coef[s, : nz.size] = g[nz]
        par[s] = ks, c, fr, c2
    for arr in (idx, coef, par):
        arr.setflags(write=False)
    return DamperSet(idx=idx, coef=coef, par=par, names=tuple(d[0] for d in dampers))

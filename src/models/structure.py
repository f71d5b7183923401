"""Transverse SDOF structure with a trilinear skeleton and degrading Takeda-type hysteresis.

The paper (Tokunaga et al. 2021 [R1], §2.2 and Fig. 2) models each structure as a single degree of
freedom in the transverse direction: mass ``m`` per unit length (100 t/m), a trilinear skeleton
set by the yield frequency ``feq``, the yield seismic coefficient ``khy`` and the maximum seismic
coefficient ``khmax``, "standard" (degrading) hysteresis and 5% modal damping, shaken at its base.

Skeleton (force per unit length ``f``, seismic coefficient ``kh = f / (m g)``)::

    K1 = m (2 pi feq)^2             initial stiffness, up to the yield point   (dy, fy = khy m g)
    K2 = K1 / 10                    second slope, up to the maximum point      (dm, fm = khmax m g)
    K3 = 0                          plateau beyond dm

Hysteresis rules implemented here (a Takeda-type degrading trilinear model; Takeda, Sozen &
Nielsen 1970 [R20], as adopted in a simplified form by the Japanese railway design standards):

1. Until the yield displacement ``dy`` is first exceeded the spring is linear elastic (K1).
2. Loading beyond the largest excursion on that side follows the skeleton; the peak
   (``d+``, ``f+``) or (``d-``, ``f-``) on that side is updated.
3. On reversal the spring unloads linearly with ``Kr = K1 (Dm/dy)^(-alpha)``, ``alpha = 0.4``,
   where ``Dm`` is the largest excursion on the side the force currently acts (at least ``dy``).
4. When the unloading line reaches zero force, the spring reloads along the straight line from
   that zero-force point to the peak on the opposite side (or to the yield point if that side has
   never yielded), and continues on the skeleton beyond it.
5. A reversal on a reloading line starts a new unloading line (rule 3) from that point.
   A reversal on an unloading line (before zero force) starts a reloading line from the current
   point toward the peak on the side of motion; if the unloading started on the skeleton this
   retraces the unloading line exactly (simplified inner loops: the line does not return to an
   intermediate reloading branch).

``linear`` (``khy='linear'``) replaces all of this with K1. Damping is viscous with a constant
coefficient ``c = 2 h m (2 pi feq)`` (5% of critical for the initial stiffness).

Forces and masses in the kernels are totals for the participating length ``L`` of structure that
carries one car (``M = m L``), so a vehicle's wheel forces [N] can act back on it directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from models._jit import inline_kernel, kernel
from models.params import ParameterError, Validated, check_value, quantity
from models.units import STANDARD_GRAVITY

G = STANDARD_GRAVITY  # [m/s^2], models.units

# kernel parameter vector
P_M, P_C, P_K1, P_K2, P_DY, P_FY, P_DM, P_FM, P_ALPHA, P_LINEAR = range(10)
N_PARAMS = 10

# state vector
S_U, S_V, S_A, S_F = 0, 1, 2, 3  # rel. displacement, velocity, acceleration, restoring force
S_MODE = 4  # 0 virgin elastic, 1 skeleton, 2 unloading line, 3 reloading line
S_U0, S_F0, S_K = 5, 6, 7  # current line: anchor point and slope
S_UT, S_FT = 8, 9  # current line: target point (the line ends on the skeleton there)
S_DPOS, S_FPOS, S_DNEG, S_FNEG = 10, 11, 12, 13  # peaks reached on each side
S_EH = 14  # cumulative work of the restoring force, integral of f du [J]
S_ED = 15  # cumulative damping work [J]
N_STATE = 16

_KHY_RANGE = {"unit": "1", "lo": 0.0, "hi": 5.0, "lo_open": True}


@dataclass(frozen=True)
class StructureParams(Validated):
    """One structure under one car: SDOF, transverse, trilinear skeleton.

    Attributes
    ----------
    feq : float
        Yield (equivalent) natural frequency, ``1/Teq`` [Hz]; K1 = m (2 pi feq)^2.
    khy : float or 'linear'
        Yield seismic coefficient [1] (yield force / (m g)), or ``'linear'``.
    khmax : float or None
        Maximum seismic coefficient [1]; ``None`` means ``khmax_ratio * khy`` (assumed: the paper
        does not publish khmax).
    khmax_ratio : float
        The khmax rule, khmax / khy where ``khmax`` is not given [1] (default 1.5, assumed).
    damping_ratio : float
        Viscous damping ratio for the initial stiffness [1] (paper: 5%).
    mass_per_length : float
        Structure mass per unit length [kg/m] (paper: 100 t/m).
    participating_length : float
        Length of structure carrying one car [m]; with the default 25 m the structure mass is
        2500 t, about 54 times a 46 t car (paper: "about 50 times").
    unloading_exponent : float
        Takeda unloading-stiffness exponent alpha in ``K1 (Dm/dy)^-alpha`` [1].
    second_slope_ratio : float
        K2/K1 [1] (paper Fig. 2: 1/10).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2, §2.3, Fig. 2 and Table 1.
    [R20] Takeda, Sozen & Nielsen 1970 (unloading exponent).

    Examples
    --------
    The defaults: 100 t/m over 25 m, yield at 0.3 g and 1 Hz, ``khmax = 1.5 khy``:

    >>> p = StructureParams()
    >>> p.mass, round(p.khmax_value, 6), f"{p.k1:.4e}"
    (2500000.0, 0.45, '9.8696e+07')
    >>> dy, fy, dm, fm = p.skeleton_points()
    >>> round(dy, 4), round(fy / (p.mass * G), 6), round(fm / (p.mass * G), 6)
    (0.0745, 0.3, 0.45)
    >>> StructureParams(khy="linear").is_linear
    True
    """

    _prefix = "structure."

    feq: float = quantity(1.0, "Hz", 0.0, 20.0, lo_open=True, doc="yield natural frequency 1/Teq",
                          source="Tokunaga et al. 2021 Table 1 (0.1-3.0 Hz)")
    khy: Any = quantity(0.3, "1", doc="yield seismic coefficient, or 'linear'",
                        source="Tokunaga et al. 2021 Table 1 (linear, 0.3, 0.7)")
    khmax: Any = quantity(None, "1", doc="maximum seismic coefficient; None = khmax_ratio khy",
                          source="assumed (not published)")
    khmax_ratio: float = quantity(1.5, "1", 1.0, 5.0, doc="khmax / khy where khmax is not given "
                                  "(the khmax rule; 1: no hardening branch)",
                                  source="assumed (not published); switched in docs/fidelity.md")
    damping_ratio: float = quantity(0.05, "1", 0.0, 1.0, hi_open=True, doc="damping ratio",
                                    source="Tokunaga et al. 2021 §2.2")
    mass_per_length: float = quantity(100e3, "kg/m", 0.0, None, lo_open=True,
                                      doc="structure mass per unit length",
                                      source="Tokunaga et al. 2021 §2.2 (100 t/m)")
    participating_length: float = quantity(25.0, "m", 0.0, None, lo_open=True,
                                           doc="structure length under one car",
                                           source="car length, Tokunaga et al. 2021 §2.3")
    unloading_exponent: float = quantity(0.4, "1", 0.0, 1.0, doc="Takeda unloading exponent",
                                         source="Takeda et al. 1970 [R20]")
    second_slope_ratio: float = quantity(0.1, "1", 0.0, 1.0, lo_open=True, doc="K2/K1",
                                         source="Tokunaga et al. 2021 Fig. 2")

    def _check(self) -> None:
        super()._check()
        if self.is_linear:
            if self.khmax is not None and not _is_linear_word(self.khmax):
                check_value("khmax", self.khmax, _KHY_RANGE, self._prefix)
            return
        check_value("khy", self.khy, _KHY_RANGE, self._prefix)
        if self.khmax is not None:
            check_value("khmax", self.khmax, _KHY_RANGE, self._prefix)
            if float(self.khmax) < float(self.khy):
                self.fail("khmax", self.khmax, f"must be >= structure.khy={self.khy} [1]")

    @property
    def is_linear(self) -> bool:
        """True when the structure is linear elastic (``khy='linear'``)."""
        return _is_linear_word(self.khy)

    @property
    def mass(self) -> float:
        """Structure mass under one car [kg]."""
        return self.mass_per_length * self.participating_length

    @property
    def khmax_value(self) -> float:
        """Maximum seismic coefficient actually used [1] (inf when linear)."""
        if self.is_linear:
            return math.inf
        return self.khmax_ratio * float(self.khy) if self.khmax is None else float(self.khmax)

    @property
    def k1(self) -> float:
        """Initial stiffness [N/m] for the participating mass."""
        return self.mass * (2.0 * math.pi * self.feq) ** 2

    def skeleton_points(self) -> tuple[float, float, float, float]:
        """Yield and maximum points ``(dy [m], fy [N], dm [m], fm [N])`` (inf when linear)."""
        if self.is_linear:
            return math.inf, math.inf, math.inf, math.inf
        fy = float(self.khy) * self.mass * G
        fm = self.khmax_value * self.mass * G
        dy = fy / self.k1
        dm = dy + (fm - fy) / (self.second_slope_ratio * self.k1)
        return dy, fy, dm, fm


def _is_linear_word(value: Any) -> bool:
    return isinstance(value, str) and value.strip().lower() == "linear"


def structure_arrays(params: StructureParams) -> np.ndarray:
    """Kernel parameter vector for ``params`` (indices ``P_*``).

    Examples
    --------
    >>> p = structure_arrays(StructureParams())
    >>> p.shape == (N_PARAMS,), round(float(p[P_K2] / p[P_K1]), 6), float(p[P_LINEAR])
    (True, 0.1, 0.0)
    >>> round(float(p[P_C]) / (2.0 * math.sqrt(p[P_M] * p[P_K1])), 6)  # damping ratio
    0.05
    """
    p = np.zeros(N_PARAMS)
    omega = 2.0 * math.pi * params.feq
    p[P_M] = params.mass
    p[P_C] = 2.0 * params.damping_ratio * params.mass * omega
    p[P_K1] = params.k1
    p[P_K2] = params.second_slope_ratio * params.k1
    dy, fy, dm, fm = params.skeleton_points()
    p[P_DY], p[P_FY], p[P_DM], p[P_FM] = dy, fy, dm, fm
    p[P_ALPHA] = params.unloading_exponent
    p[P_LINEAR] = 1.0 if params.is_linear else 0.0
    return p


def structure_state() -> np.ndarray:
    """A structure at rest, before first yield.

    Examples
    --------
    >>> s = structure_state()
    >>> s.shape == (N_STATE,), bool(s.any())
    (True, False)
    """
    return np.zeros(N_STATE)


@inline_kernel
def skeleton_force(p, u):
    """Skeleton force [N] at displacement ``u`` [m] (symmetric trilinear).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 2 (trilinear skeleton, K2 = K1/10).

    Examples
    --------
    Linear (K1) up to the yield point, odd in ``u``, flat at ``fm`` beyond the maximum point:

    >>> sp = StructureParams()
    >>> p = structure_arrays(sp)
    >>> dy, fy, dm, fm = sp.skeleton_points()
    >>> round(skeleton_force(p, 0.5 * dy) / (0.5 * dy * sp.k1), 9)
    1.0
    >>> skeleton_force(p, -0.3) == -skeleton_force(p, 0.3)
    True
    >>> skeleton_force(p, 2.0 * dm) == fm
    True
    """
    au = abs(u)
    sgn = 1.0 if u >= 0.0 else -1.0
    if au <= p[P_DY]:
        return p[P_K1] * u
    if au <= p[P_DM]:
        return sgn * (p[P_FY] + p[P_K2] * (au - p[P_DY]))
    return sgn * p[P_FM]


@inline_kernel
def _unload_slope(p, s, force_sign):
    dmax = s[S_DPOS] if force_sign > 0.0 else -s[S_DNEG]
    if dmax < p[P_DY]:
        dmax = p[P_DY]
    return p[P_K1] * (dmax / p[P_DY]) ** (-p[P_ALPHA])


@inline_kernel
def _start_reload(p, s, u0, f0, direction):
    """Line from (u0, f0) toward the peak on the side of ``direction``; mode 3."""
    if direction > 0.0:
        ut, ft = (s[S_DPOS], s[S_FPOS]) if s[S_DPOS] > p[P_DY] else (p[P_DY], p[P_FY])
    else:
        ut, ft = (s[S_DNEG], s[S_FNEG]) if -s[S_DNEG] > p[P_DY] else (-p[P_DY], -p[P_FY])
    if (ut - u0) * direction <= 1e-15:
        s[S_MODE] = 1.0  # already beyond the peak: back on the skeleton
        return
    s[S_MODE] = 3.0
    s[S_U0], s[S_F0] = u0, f0
    s[S_UT], s[S_FT] = ut, ft
    s[S_K] = (ft - f0) / (ut - u0)


@inline_kernel
def hysteresis_force(p, s, u_new):
    """Advance the hysteresis state to displacement ``u_new`` [m]; return the force [N].

    Uses and updates ``s[S_U]`` (previous displacement) and ``s[S_F]`` (previous force); the
    increment is split at branch changes (zero force, target reached) so the rules apply exactly.
    The caller stores ``u_new`` and the returned force in ``s[S_U]``, ``s[S_F]`` (as
    :func:`structure_step` and :func:`push` do).

    References
    ----------
    [R20] Takeda, Sozen & Nielsen 1970 (degrading hysteresis, rules 1-5 of the module docstring).

    Examples
    --------
    Before first yield the spring is elastic (K1):

    >>> sp = StructureParams()
    >>> p, s = structure_arrays(sp), structure_state()
    >>> dy = sp.skeleton_points()[0]
    >>> round(hysteresis_force(p, s, 0.5 * dy) / (0.5 * dy * sp.k1), 9)
    1.0
    """
    if p[P_LINEAR] > 0.5:
        return p[P_K1] * u_new
    u = s[S_U]
    f = s[S_F]
    for _ in range(8):
        du = u_new - u
        if du == 0.0:
            break
        direction = 1.0 if du > 0.0 else -1.0
        mode = s[S_MODE]
        if mode == 0.0:  # virgin
            if abs(u_new) <= p[P_DY]:
                u, f = u_new, p[P_K1] * u_new
                continue
            s[S_MODE] = 1.0
            continue
        if mode == 1.0:  # on the skeleton
            outward = (u >= 0.0 and direction > 0.0) or (u <= 0.0 and direction < 0.0)
            if outward:
                u, f = u_new, skeleton_force(p, u_new)
                if u > s[S_DPOS]:
                    s[S_DPOS], s[S_FPOS] = u, f
                if u < s[S_DNEG]:
                    s[S_DNEG], s[S_FNEG] = u, f
                continue
            # reversal: unload from the current point
            fsgn = 1.0 if f >= 0.0 else -1.0
            s[S_MODE] = 2.0
            s[S_U0], s[S_F0] = u, f
            s[S_K] = _unload_slope(p, s, fsgn)
            continue
        if mode == 2.0:  # unloading toward zero force
            heading = -1.0 if s[S_F0] > 0.0 else 1.0  # direction that reduces |f|
            if direction != heading:
                _start_reload(p, s, u, f, direction)
                continue
            u_zero = s[S_U0] - s[S_F0] / s[S_K]
            if (u_new - u_zero) * direction < 0.0:
                u, f = u_new, s[S_F0] + s[S_K] * (u_new - s[S_U0])
                continue
            u, f = u_zero, 0.0
            _start_reload(p, s, u_zero, 0.0, direction)
            continue
        # mode 3: reloading line toward the target peak
        toward = (s[S_UT] - u) * direction > 0.0
        if not toward:
            if f == 0.0:
                _start_reload(p, s, u, 0.0, direction)
                continue
            s[S_MODE] = 2.0
            s[S_U0], s[S_F0] = u, f
            s[S_K] = _unload_slope(p, s, 1.0 if f > 0.0 else -1.0)
            continue
        if (s[S_UT] - u_new) * direction > 0.0:
            u, f = u_new, s[S_F0] + s[S_K] * (u_new - s[S_U0])
            continue
        u, f = s[S_UT], s[S_FT]
        s[S_MODE] = 1.0
    return f


@inline_kernel
def structure_step(p, s, ag, f_ext, dt):
    """Advance the structure state ``s`` in place by ``dt`` [s].

    Equation of motion for the relative displacement ``u`` of the top::

        M u'' + c u' + F(u) = -M ag + f_ext

    integrated with velocity Verlet; the damping term is taken implicitly at the end of the step
    so the scheme stays second-order accurate.

    Parameters
    ----------
    p : ndarray
        Kernel parameters from :func:`structure_arrays`.
    s : ndarray
        State (``S_*`` indices), modified in place.
    ag : float
        Ground acceleration at the end of the step [m/s^2].
    f_ext : float
        External lateral force on the structure at the end of the step [N].
    dt : float
        Time step [s].

    Examples
    --------
    From rest, a ground acceleration of 1 m/s^2 accelerates the top by about -1 m/s^2 relative
    to the base (the damping of the first step takes a little):

    >>> p, s = structure_arrays(StructureParams()), structure_state()
    >>> structure_step(p, s, 1.0, 0.0, 1e-3)
    >>> round(float(s[S_A]), 3), float(s[S_U])
    (-1.0, 0.0)
    """
    m = p[P_M]
    c = p[P_C]
    v_half = s[S_V] + 0.5 * dt * s[S_A]
    u_old = s[S_U]
    f_old = s[S_F]
    u_new = u_old + dt * v_half
    f_new = hysteresis_force(p, s, u_new)
    a_new = (-m * ag + f_ext - f_new - c * v_half) / (m + 0.5 * c * dt)
    v_new = v_half + 0.5 * dt * a_new
    s[S_EH] += 0.5 * (f_old + f_new) * (u_new - u_old)
    s[S_ED] += c * v_half * v_half * dt
    s[S_U] = u_new
    s[S_V] = v_new
    s[S_A] = a_new
    s[S_F] = f_new


@kernel
def _respond_kernel(p, ag, dt_in, nsub, f_ext, out_u, out_v, out_a, out_f, out_e):
    s = np.zeros(N_STATE)
    m = p[P_M]
    s[S_A] = (-m * ag[0] + f_ext[0] - p[P_C] * 0.0) / m
    n = ag.shape[0]
    out_a[0] = s[S_A]
    h = dt_in / nsub
    for i in range(1, n):
        a0, a1 = ag[i - 1], ag[i]
        g0, g1 = f_ext[i - 1], f_ext[i]
        for j in range(1, nsub + 1):
            w = j / nsub
            structure_step(p, s, a0 + w * (a1 - a0), g0 + w * (g1 - g0), h)
        out_u[i] = s[S_U]
        out_v[i] = s[S_V]
        out_a[i] = s[S_A]
        out_f[i] = s[S_F]
        out_e[i] = s[S_EH]


@dataclass(frozen=True)
class StructureResponse:
    """Time histories of a structure response, sampled like the input.

    Attributes
    ----------
    time : ndarray
        Time [s].
    ground_acc : ndarray
        Base (ground) acceleration [m/s^2].
    disp, vel, acc_rel : ndarray
        Top displacement [m], velocity [m/s] and acceleration [m/s^2] relative to the base.
    acc_abs : ndarray
        Absolute top acceleration [m/s^2].
    force : ndarray
        Restoring force [N] (for the participating mass).
    work : ndarray
        Cumulative work of the restoring force, integral of F du [J].
    params : StructureParams
        The structure.

    Examples
    --------
    >>> r = respond(StructureParams(), np.zeros(11), 0.01)
    >>> r.dt, float(r.time[-1]), float(r.seismic_coefficient.max())
    (0.01, 0.1, 0.0)
    """

    time: np.ndarray
    ground_acc: np.ndarray
    disp: np.ndarray
    vel: np.ndarray
    acc_rel: np.ndarray
    acc_abs: np.ndarray
    force: np.ndarray
    work: np.ndarray
    params: StructureParams

    @property
    def dt(self) -> float:
        """Sampling step [s]."""
        return float(self.time[1] - self.time[0])

    @property
    def seismic_coefficient(self) -> np.ndarray:
        """Restoring force as a seismic coefficient kh = F/(M g) [1]."""
        return self.force / (self.params.mass * G)


def substeps_for(params: StructureParams, dt_in: float, max_step: float = 0.002) -> int:
    """Number of integration substeps per input sample (step <= T/200 and <= ``max_step``).

    Examples
    --------
    >>> substeps_for(StructureParams(feq=1.0), 0.01)  # 2 ms steps
    5
    >>> substeps_for(StructureParams(feq=3.0), 0.01)  # T/200 = 1.67 ms
    6
    """
    h = min(max_step, 1.0 / (200.0 * params.feq), dt_in)
    return max(1, int(math.ceil(dt_in / h - 1e-9)))


def respond(
    params: StructureParams,
    ground_acc: np.ndarray,
    dt: float,
    external_force: np.ndarray | None = None,
    substeps: int | None = None,
) -> StructureResponse:
    """Response of the structure to a base acceleration record.

    Parameters
    ----------
    params : StructureParams
        The structure.
    ground_acc : ndarray
        Ground acceleration [m/s^2], uniformly sampled, starting at rest.
    dt : float
        Sampling step of ``ground_acc`` [s].
    external_force : ndarray, optional
        External lateral force on the structure [N], sampled like ``ground_acc``.
    substeps : int, optional
        Integration substeps per sample; default from :func:`substeps_for`.

    Returns
    -------
    StructureResponse

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2 (SDOF structure, 5 % damping, base excitation).
    [R20] Takeda, Sozen & Nielsen 1970 (hysteresis).

    Examples
    --------
    A constant ground acceleration of 1 m/s^2 held for 20 s: the damped linear structure
    settles at the static displacement ``-ag / w^2`` and its top moves with the ground:

    >>> ag = np.full(2001, 1.0)
    >>> ag[0] = 0.0
    >>> r = respond(StructureParams(khy="linear"), ag, 0.01)
    >>> round(float(r.disp[-1]) * (2.0 * math.pi) ** 2, 2), round(float(r.acc_abs[-1]), 2)
    (-1.0, 1.0)
    """
    ag = np.ascontiguousarray(ground_acc, dtype=np.float64)
    if ag.ndim != 1 or ag.size < 2:
        raise ParameterError(f"ground_acc has shape {ag.shape}; expected a 1-D record of >= 2 samples")
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ParameterError(f"dt={dt!r} s is out of range; valid range is (0, inf) s")
    fe = np.zeros_like(ag) if external_force is None else np.ascontiguousarray(external_force, float)
    nsub = substeps_for(params, dt) if substeps is None else int(substeps)
    n = ag.size
    out = [np.zeros(n) for _ in range(5)]
    _respond_kernel(structure_arrays(params), ag, float(dt), nsub, fe, *out)
    u, v, a, f, e = out
    return StructureResponse(
        time=np.arange(n) * dt, ground_acc=ag, disp=u, vel=v, acc_rel=a, acc_abs=a + ag,
        force=f, work=e, params=params,
    )


@kernel
def _push_kernel(p, u_path, out_f):
    s = np.zeros(N_STATE)
    for i in range(u_path.shape[0]):
        f = hysteresis_force(p, s, u_path[i])
        s[S_U] = u_path[i]
        s[S_F] = f
        out_f[i] = f


def push(params: StructureParams, displacement: np.ndarray) -> np.ndarray:
    """Restoring force [N] along a prescribed displacement path [m] (quasi-static push).

    Used to draw skeletons and hysteresis loops and to test the rules.

    References
    ----------
    [R20] Takeda, Sozen & Nielsen 1970 (degrading unloading, reloading toward the peak).

    Examples
    --------
    Push to twice the yield displacement, back to zero, to the same peak on the other side and
    back: the skeleton is symmetric, and the unloading leaves a positive force at ``u = 0``:

    >>> sp = StructureParams()
    >>> dy, fy = sp.skeleton_points()[:2]
    >>> f = push(sp, np.array([0.0, 2.0 * dy, 0.0, -2.0 * dy, 0.0]))
    >>> [round(float(x), 3) for x in f / fy]
    [0.0, 1.1, -0.354, -1.1, 0.237]
    >>> bool(f[1] == -f[3])
    True
    """
    u = np.ascontiguousarray(displacement, dtype=np.float64)
    f = np.zeros_like(u)
    _push_kernel(structure_arrays(params), u, f)
    return f

"""Linear modes of the 31-DOF car about its static state, and its linear critical speed.

The car's equations of motion are ``q'' = acc(q, q')`` with ``acc`` the time loop's own force
function (:func:`models.simulate.car_accelerations`; no second model). About the static state
(``q = q' = 0`` on a rigid straight track at speed V) the first-order system
``x' = A x``, ``x = (q, q')``, has

    A = [[0, I], [d acc/d q, d acc/d q']]

from central finite differences. Each complex pair of eigenvalues ``lambda = -zeta w +- i w
sqrt(1 - zeta^2)`` is a mode of natural frequency ``w / (2 pi)`` [Hz] and damping ratio
``zeta = -Re(lambda)/|lambda|``; its name comes from the DOF group that carries most of its
kinetic energy ``m_j |w x_j|^2`` (body, bogies, wheelsets) and the motion within it, with the
second group named too where it holds more than 10 % ("body upper sway + bogie lateral"). The linear
critical speed is the lowest speed at which a mode's damping ratio turns negative.

Assumptions of the linearisation (see :func:`models.simulate.car_accelerations`): dampers as
their linear dashpots, the rail head's own velocity left out of the creepage, creep forces in
their small-creep (linear) range, contact on the tread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.vehicle import DOF_NAMES, N_DOF, VehicleParams, vehicle_model
from models.wheel_rail import WheelRailParams

__all__ = ["Mode", "car_modes", "critical_speed", "modal_properties", "state_matrix"]

STEP_Q = 1e-6  # displacement step of the finite differences [m, rad]: inside the linear range
STEP_V = 1e-4  # velocity step [m/s, rad/s]

_MOTION = {"y": "lateral", "z": "bounce", "phi": "roll", "theta": "pitch", "psi": "yaw"}


@dataclass(frozen=True)
class Mode:
    """One mode: ``name``, natural ``frequency_hz`` [Hz], ``damping_ratio`` [1], the shares of
    kinetic energy per DOF ``energy`` (sums to 1) and the complex displacement ``shape``.

    Examples
    --------
    >>> m = Mode("body bounce", 1.02, 0.21, np.ones(1), np.ones(1, complex))
    >>> f"{m.name}: {m.frequency_hz} Hz, zeta {m.damping_ratio}"
    'body bounce: 1.02 Hz, zeta 0.21'
    """

    name: str
    frequency_hz: float
    damping_ratio: float
    energy: np.ndarray
    shape: np.ndarray


def state_matrix(acc, n: int, step_q: float = STEP_Q, step_v: float = STEP_V) -> np.ndarray:
    """``A`` (2n, 2n) of ``x' = A x`` from ``acc(q, v)`` by central differences at rest.

    Examples
    --------
    One mass on a spring and dashpot, ``q'' = -(k q + c q')/m``:

    >>> a = state_matrix(lambda q, v: -(4.0 * q + 0.2 * v), 1)
    >>> np.round(a, 6).tolist()
    [[0.0, 1.0], [-4.0, -0.2]]
    """
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    z = np.zeros(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = step_q
        a[n:, j] = (acc(e, z) - acc(-e, z)) / (2.0 * step_q)
        e[j] = step_v
        a[n:, n + j] = (acc(z, e) - acc(z, -e)) / (2.0 * step_v)
    return a


def modal_properties(a: np.ndarray, mass: np.ndarray) -> list[tuple[float, float, np.ndarray,
                                                                    np.ndarray]]:
    """``(frequency [Hz], damping ratio, energy shares, shape)`` of every oscillating mode of
    ``A``, by increasing frequency (one per complex pair; real and critically damped pairs,
    ``Im(lambda) <= 1e-3 |lambda|``, are not modes).

    Examples
    --------
    Two masses ``m = 1`` between springs ``k = 1`` (wall-mass-mass-wall): ``w = 1`` (in phase)
    and ``sqrt(3)`` (in antiphase), undamped:

    >>> k = np.array([[2.0, -1.0], [-1.0, 2.0]])
    >>> a = state_matrix(lambda q, v: -k @ q, 2)
    >>> [(round(float(f) * 2 * np.pi, 6), abs(round(z, 6)))
    ...  for f, z, _, _ in modal_properties(a, np.ones(2))]
    [(1.0, 0.0), (1.732051, 0.0)]
    """
    n = mass.shape[0]
    lam, vec = np.linalg.eig(a)
    out = []
    for i in np.flatnonzero(lam.imag > 1e-3 * np.abs(lam)):  # oscillating: zeta < 0.9999995
        w = abs(lam[i])
        shape = vec[:n, i]
        e = mass * np.abs(shape) ** 2
        out.append((w / (2.0 * math.pi), float(-lam[i].real / w), e / e.sum(), shape))
    out.sort(key=lambda m: m[0])
    return out


def _name(energy: np.ndarray, shape: np.ndarray, k_y_phi: float) -> str:
    """A name from the dominant DOF group and motion (see the module docstring)."""
    groups = {"body": [], "bogie": [], "wheelset": []}
    for j, dof in enumerate(DOF_NAMES):
        groups[dof.split(".")[0].rstrip("0123")].append(j)
    top = max(groups, key=lambda g: energy[groups[g]].sum())
    idx = groups[top]
    motion = {}
    for j in idx:
        c = DOF_NAMES[j].split(".")[1]
        motion[c] = motion.get(c, 0.0) + energy[j]
    first = max(motion, key=motion.get)
    name = _base_name(top, first, motion, shape, k_y_phi)
    second = max((g for g in groups if g != top), key=lambda g: energy[groups[g]].sum())
    if energy[groups[second]].sum() > 0.1:  # a coupled mode: name the partner group too
        sub = {}
        for j in groups[second]:
            c = DOF_NAMES[j].split(".")[1]
            sub[c] = sub.get(c, 0.0) + energy[j]
        name += f" + {second} {_MOTION[max(sub, key=sub.get)]}"
    return name


def _base_name(top: str, first: str, motion: dict, shape: np.ndarray, k_y_phi: float) -> str:
    if top == "body" and first in ("y", "phi") and min(motion.get("y", 0), motion.get("phi", 0)) > 0.02:
        # roll centre: the height below the CG where the lateral motion vanishes; a spring
        # below the CG deflects by y + sign(K_y,phi) d phi at depth d
        y, phi = shape[DOF_NAMES.index("body.y")], shape[DOF_NAMES.index("body.phi")]
        depth = -(y / phi).real / math.copysign(1.0, k_y_phi) if abs(phi) > 0 else math.inf
        return "body lower sway" if depth > 0.0 else "body upper sway"
    if top == "wheelset" and min(motion.get("y", 0), motion.get("psi", 0)) > 0.1:
        return "wheelset hunting"
    return f"{top} {_MOTION[first]}"


def car_modes(vehicle: VehicleParams, wheel_rail: WheelRailParams, speed: float) -> list[Mode]:
    """The linear modes of the car at ``speed`` [m/s], by increasing frequency.

    References
    ----------
    [R3] Iwnicki (ed.) 2006, Handbook of Railway Vehicle Dynamics (modes of a bogie vehicle).

    Examples
    --------
    >>> from models.vehicle import VehicleParams
    >>> m = car_modes(VehicleParams(), WheelRailParams(), 72.2)  # doctest: +SKIP
    >>> [x.name for x in m][:2]  # doctest: +SKIP
    ['body lower sway', 'body yaw']
    """
    from models.simulate import car_accelerations

    acc = car_accelerations(vehicle, wheel_rail, speed)
    model = vehicle_model(vehicle, wheel_rail)
    a = state_matrix(acc, N_DOF)
    k_y_phi = float(model.K[DOF_NAMES.index("body.y"), DOF_NAMES.index("body.phi")])
    return [Mode(_name(e, s, k_y_phi), f, z, e, s)
            for f, z, e, s in modal_properties(a, np.asarray(model.mass, dtype=np.float64))]


def critical_speed(vehicle: VehicleParams, wheel_rail: WheelRailParams, v_max: float,
                   v_min: float = 10.0, step: float = 10.0, tol: float = 0.5) -> float | None:
    """Lowest speed [m/s] in ``[v_min, v_max]`` where a mode's damping ratio is negative, to
    ``tol`` [m/s] (a scan by ``step``, then bisection); None if none is.

    Examples
    --------
    >>> from models.vehicle import VehicleParams
    >>> critical_speed(VehicleParams(), WheelRailParams(), 150.0) is None  # doctest: +SKIP
    True
    """
    def unstable(v: float) -> bool:
        return any(m.damping_ratio < 0.0 for m in car_modes(vehicle, wheel_rail, v))

    lo = v_min
    if unstable(lo):
        return lo
    v = lo
    while v < v_max:
        hi = min(v + step, v_max)
        if unstable(hi):
            while hi - lo > tol:
                mid = 0.5 * (lo + hi)
                if unstable(mid):
                    hi = mid
                else:
                    lo = mid
            return hi
        lo = v = hi
    return None

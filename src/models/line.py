"""Structures of a line section (paper [R1] §2.2, Fig. 5; §4.2, Fig. 11) and their responses.

A line section is a chain of structures along the track, each shaken at its base by the ground
motion of its ground type (all scaled by one common amplitude factor):

* **pier** (girder sections and overpasses with rigid-frame piers): one nonlinear spring, i.e. a
  transverse SDOF under the deck mass it carries (half of each adjacent girder span);
* **rigid-frame viaduct** block: a rigid beam of length L on two nonlinear springs at its ends,
  transverse to the line, so it translates and rotates in plan (2 DOF: the end displacements
  u_a, u_b). Mass matrix of a uniform rigid bar ``M/6 [[2, 1], [1, 2]]`` (M = m L); each end
  spring carries the skeleton of half the block (K1 = (M/2)(2 pi feq)^2, fy = khy (M/2) g), so
  when both ends are alike the translation mode has exactly ``feq`` and the rotation mode
  sqrt(3) feq; a different far-end frequency ``feq_end`` makes the block rotate;
* **embankment**: moves with the ground (no relative displacement).

Every spring has the trilinear skeleton and Takeda-type hysteresis [R20] of :mod:`models.structure`
(the kernels :func:`~models.structure.structure_step` and :func:`~models.structure.hysteresis_force`
are called, not copied); superstructure mass 36 t/m (structure/vehicle about 20); 5 % modal
damping: piers as in :mod:`models.structure` (viscous, for the initial stiffness), frames with a
damping matrix giving 5 % in both initial-stiffness modes (``C = M Phi diag(2 h w_i) Phi^T M``
with mass-normalised modes).

Between consecutive structures a joint span (length ``joint``, a hanging girder resting on both
neighbours) joins the end of one to the start of the next; the girders of a girder section
join its piers. Every deck is rigid in plan, so the track support is piecewise linear between
the *nodes*: frame ends, piers, embankment ends. Their displacement histories feed the moving
track field of :mod:`models.track_field`; the angular rotation at every node is the change of
slope of the support there (:func:`models.track_field.kink_angles`).

All displacements are relative to the ground under each structure; the differential ground
displacement between ground types is neglected (the waves of the ground types share their
phases, see the sweep layer's line documentation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models._jit import kernel
from models.params import ParameterError, Validated, quantity
from models.structure import (
    N_STATE,
    P_C,
    P_M,
    S_A,
    S_F,
    S_U,
    S_V,
    StructureParams,
    hysteresis_force,
    structure_arrays,
    structure_step,
)
from models.track_field import kink_angles

__all__ = ["GROUND_TYPES", "STRUCTURE_TYPES", "LineModel", "LineParams", "LineResponse",
           "LineStructure", "respond_line"]

STRUCTURE_TYPES: tuple[str, ...] = ("rigid_frame", "girder", "overpass", "embankment")
GROUND_TYPES: tuple[str, ...] = ("G1", "G2", "G3", "G4", "G5")
SPAN_TYPES = ("girder", "overpass")
# node kinds
FIXED, PIER, FRAME_A, FRAME_B = 0, 1, 2, 3


@dataclass(frozen=True)
class LineStructure(Validated):
    """One structure of a line (one row of a line file).

    Attributes
    ----------
    id : str
        Name of the structure.
    type : str
        ``rigid_frame``, ``girder`` (girder on piers), ``overpass`` (girder on rigid-frame
        piers, modelled like ``girder``) or ``embankment``.
    start : float
        Chainage of its start [m].
    length : float
        Length along the line [m].
    height : float
        Height [m] (for display; 0 for an embankment).
    khy, khmax : float or None
        Yield and maximum seismic coefficients [1] (None: embankment; khmax None = 1.5 khy).
    feq : float or None
        Yield natural frequency 1/Teq [Hz] (None: embankment).
    ground : str
        Ground type ``G1`` ... ``G5``.
    span : float or None
        Girder span [m] (girder, overpass: ``length`` must be a whole number of spans).
    joint : float
        Length of the joint span after this structure [m] (0 only for the last structure).
    feq_end : float or None
        Rigid frame: yield natural frequency of the spring at its far end [Hz] (None = feq).

    Examples
    --------
    >>> s = LineStructure(id="G1", type="girder", start=0.0, length=60.0, khy=0.3, feq=2.0,
    ...                   span=20.0, joint=5.0)
    >>> s.end, s.n_spans, s.teq
    (60.0, 3, 0.5)
    >>> try:
    ...     LineStructure(id="G2", type="girder", length=50.0, khy=0.3, feq=2.0, span=20.0)
    ... except ValueError as exc:
    ...     print(exc)
    span=20.0: length=50.0 m must be a whole number of spans [m]
    """

    _prefix = ""

    id: str = "S1"
    type: str = "rigid_frame"
    start: float = quantity(0.0, "m", -1e7, 1e7, doc="start chainage")
    length: float = quantity(24.0, "m", 0.0, 5000.0, lo_open=True, doc="length along the line")
    height: float = quantity(8.0, "m", 0.0, 100.0, doc="height")
    khy: float | None = quantity(None, "1", 0.0, 5.0, lo_open=True, doc="yield seismic coefficient")
    khmax: float | None = quantity(None, "1", 0.0, 5.0, lo_open=True, doc="maximum seismic coefficient")
    feq: float | None = quantity(None, "Hz", 0.0, 20.0, lo_open=True, doc="yield natural frequency")
    ground: str = "G3"
    span: float | None = quantity(None, "m", 0.0, 500.0, lo_open=True, doc="girder span")
    joint: float = quantity(0.0, "m", 0.0, 200.0, doc="joint span after the structure")
    feq_end: float | None = quantity(None, "Hz", 0.0, 20.0, lo_open=True,
                                     doc="far-end spring frequency (rigid frame)")

    def _check(self) -> None:
        super()._check()
        if self.type not in STRUCTURE_TYPES:
            self.fail("type", self.type, f"unknown structure type; valid types are "
                      f"{', '.join(STRUCTURE_TYPES)}")
        if self.ground not in GROUND_TYPES:
            self.fail("ground", self.ground, f"unknown ground type; valid types are "
                      f"{', '.join(GROUND_TYPES)}")
        if self.type == "embankment":
            return
        for name in ("khy", "feq"):
            if getattr(self, name) is None:
                self.fail(name, None, f"required for a {self.type} (valid range "
                          f"{'(0, 5] [1]' if name == 'khy' else '(0, 20] Hz'})")
        if self.khmax is not None and self.khmax < self.khy:
            self.fail("khmax", self.khmax, f"must be >= khy={self.khy} [1]")
        if self.type in SPAN_TYPES:
            if self.span is None:
                self.fail("span", None, f"required for a {self.type}: girder span in (0, 500] m")
            n = self.length / self.span
            if self.span > self.length * (1 + 1e-9) or abs(n - round(n)) > 1e-6 * max(n, 1.0):
                self.fail("span", self.span, f"length={self.length} m must be a whole number of "
                          "spans [m]")
        elif self.span is not None:
            self.fail("span", self.span, f"only girder and overpass sections have a span; a "
                      f"{self.type} has none")
        if self.feq_end is not None and self.type != "rigid_frame":
            self.fail("feq_end", self.feq_end, "only a rigid_frame has a far-end spring")

    @property
    def end(self) -> float:
        """Chainage of its end [m]."""
        return self.start + self.length

    @property
    def n_spans(self) -> int:
        """Number of girder spans (girder, overpass), else 0."""
        return int(round(self.length / self.span)) if self.type in SPAN_TYPES else 0

    @property
    def teq(self) -> float:
        """Equivalent natural period 1/feq [s] (NaN for an embankment)."""
        return 1.0 / self.feq if self.feq else math.nan


@dataclass(frozen=True)
class LineParams(Validated):
    """Model constants shared by every structure of a line.

    Attributes
    ----------
    mass_per_length : float
        Superstructure mass per unit length [kg/m] (paper §2.2: 36 t/m).
    damping_ratio : float
        Modal damping ratio [1] (paper: 5 % for each mode).
    second_slope_ratio : float
        K2/K1 of the skeleton [1].
    unloading_exponent : float
        Takeda unloading exponent [1].
    foundation_modulus : float
        Rail support modulus k [N/m^2] (paper Fig. 3: 480 N/mm^2).
    rail_bending_stiffness : float
        Rail lateral bending stiffness EI [N m^2] (paper Fig. 3: 1.02 MN m^2).
    steps_per_period : int
        Integration steps per period of the highest initial-stiffness mode of each structure
        [1]; the step also never exceeds the input sampling step. 50 keeps the peak responses
        within 0.5 % of a 400-step reference (tests/models/test_line_structures.py) at a quarter of the
        cost of the single-structure default (T/200, <= 2 ms).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2 (36 t/m, 5 % damping), Fig. 2, Fig. 3.
    [R20] Takeda, Sozen & Nielsen 1970 (unloading exponent).

    Examples
    --------
    >>> lp = LineParams()
    >>> lp.mass_per_length, lp.damping_ratio, round(lp.beta, 2)
    (36000.0, 0.05, 3.29)
    """

    _prefix = "line."

    mass_per_length: float = quantity(36e3, "kg/m", 0.0, None, lo_open=True,
                                      doc="superstructure mass per length",
                                      source="Tokunaga et al. 2021 §2.2 (36 t/m)")
    damping_ratio: float = quantity(0.05, "1", 0.0, 1.0, hi_open=True, doc="modal damping ratio",
                                    source="Tokunaga et al. 2021 §2.2")
    second_slope_ratio: float = quantity(0.1, "1", 0.0, 1.0, lo_open=True, doc="K2/K1",
                                         source="Tokunaga et al. 2021 Fig. 2")
    unloading_exponent: float = quantity(0.4, "1", 0.0, 1.0, doc="Takeda unloading exponent",
                                         source="Takeda et al. 1970 [R20]")
    foundation_modulus: float = quantity(4.8e8, "N/m^2", 0.0, None, lo_open=True,
                                         doc="rail support modulus", source="paper Fig. 3")
    rail_bending_stiffness: float = quantity(1.02e6, "N*m^2", 0.0, None, lo_open=True,
                                             doc="rail bending stiffness", source="paper Fig. 3")
    steps_per_period: int = quantity(50, "1", 10, 10000, doc="integration steps per period",
                                     source="numerical choice (convergence test)")

    @property
    def beta(self) -> float:
        """Relative stiffness (k / 4 EI)^(1/4) [1/m]."""
        return (self.foundation_modulus / (4.0 * self.rail_bending_stiffness)) ** 0.25


def _spring(st: LineStructure, lp: LineParams, feq: float, length: float) -> StructureParams:
    return StructureParams(feq=float(feq), khy=float(st.khy),
                           khmax=None if st.khmax is None else float(st.khmax),
                           damping_ratio=lp.damping_ratio, mass_per_length=lp.mass_per_length,
                           participating_length=float(length),
                           unloading_exponent=lp.unloading_exponent,
                           second_slope_ratio=lp.second_slope_ratio)


def frame_matrices(mass: float, k_a: float, k_b: float, damping_ratio: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass and damping matrices [kg], [N s/m] and modal frequencies [Hz] of a rigid frame.

    DOFs are the end displacements (u_a, u_b) of a uniform rigid bar of total mass ``mass``
    on end springs ``k_a``, ``k_b`` [N/m] (initial stiffnesses).

    Examples
    --------
    Each end spring tuned to 1 Hz for half the block: translation at 1 Hz, rotation at
    sqrt(3) Hz, and 5 % damping in both modes:

    >>> mass = 36e3 * 24.0
    >>> k = 0.5 * mass * (2.0 * math.pi) ** 2
    >>> m, c, f = frame_matrices(mass, k, k, 0.05)
    >>> [round(float(x), 6) for x in f], round(float(f[1] / f[0]) ** 2, 9)
    ([1.0, 1.732051], 3.0)
    >>> bool(np.allclose(m, mass / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]]))), bool(np.allclose(c, c.T))
    (True, True)
    """
    m = mass / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    k = np.diag([float(k_a), float(k_b)])
    lm = np.linalg.cholesky(m)
    li = np.linalg.inv(lm)
    w2, z = np.linalg.eigh(li @ k @ li.T)
    phi = li.T @ z  # mass-normalised: phi^T m phi = I
    w = np.sqrt(w2)
    c = m @ phi @ np.diag(2.0 * damping_ratio * w) @ phi.T @ m
    c = 0.5 * (c + c.T)
    if k_a == k_b:  # alike ends: exactly symmetric, so the frame cannot rotate by round-off
        c[0, 0] = c[1, 1] = 0.5 * (c[0, 0] + c[1, 1])
    return m, c, w / (2.0 * math.pi)


class LineModel:
    """The structural model of a line: nodes, piers, frames (see module docstring).

    Parameters
    ----------
    structures : sequence of LineStructure
        In chainage order; the first and the last must be embankments, and each structure
        must start where the previous one ends plus its joint (checked).
    params : LineParams, optional
        Shared constants.

    Attributes
    ----------
    node_x : np.ndarray
        Node chainages [m] (increasing).
    node_owner : np.ndarray
        Index of the structure each node belongs to.
    node_kind : np.ndarray
        FIXED (embankment), PIER, FRAME_A, FRAME_B.
    node_ground : np.ndarray
        Index into :data:`GROUND_TYPES` of each node's ground.

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2, Fig. 5 (structures of a line section).

    Examples
    --------
    An embankment, a 24 m rigid-frame viaduct and an embankment, joined by 10 m joint spans:

    >>> line = [LineStructure(id="E1", type="embankment", start=0.0, length=10.0, height=0.0,
    ...                       joint=10.0),
    ...         LineStructure(id="F1", type="rigid_frame", start=20.0, length=24.0, khy=0.3,
    ...                       feq=1.0, joint=10.0),
    ...         LineStructure(id="E2", type="embankment", start=54.0, length=10.0, height=0.0)]
    >>> model = LineModel(line)
    >>> model.n_nodes, model.node_x.tolist(), model.nodes_of(1).tolist()
    (6, [0.0, 10.0, 20.0, 44.0, 54.0, 64.0], [2, 3])
    """

    def __init__(self, structures, params: LineParams | None = None) -> None:
        self.structures: tuple[LineStructure, ...] = tuple(structures)
        self.params = params or LineParams()
        sts = self.structures
        if len(sts) < 2:
            raise ParameterError(f"a line needs at least 2 structures; got {len(sts)}")
        for end, name in ((sts[0], "first"), (sts[-1], "last")):
            if end.type != "embankment":
                raise ParameterError(f"the {name} structure (id={end.id}) is a {end.type}; a line "
                                     "must start and end on an embankment (the track beyond it "
                                     "is fixed to the ground)")
        for a, b in zip(sts[:-1], sts[1:], strict=True):
            if not a.joint > 0.0:
                raise ParameterError(f"id={a.id}: joint={a.joint} m; every structure but the last "
                                     "needs a joint span in (0, 200] m to the next")
            gap = b.start - (a.end + a.joint)
            if abs(gap) > 1e-3:
                what = "gap" if gap > 0 else "overlap"
                raise ParameterError(f"id={b.id}: start={b.start} m leaves a {what} of "
                                     f"{abs(gap):.3f} m after id={a.id} (end {a.end} m + joint "
                                     f"{a.joint} m = {a.end + a.joint} m)")
        lp = self.params
        xs, owner, kind, ground = [], [], [], []
        piers: list[tuple[int, StructureParams]] = []
        frames: list[tuple[int, StructureParams, StructureParams, float]] = []
        for i, st in enumerate(sts):
            g = GROUND_TYPES.index(st.ground)
            if st.type == "embankment":
                pos, kinds = [st.start, st.end], [FIXED, FIXED]
            elif st.type == "rigid_frame":
                pos, kinds = [st.start, st.end], [FRAME_A, FRAME_B]
                half = 0.5 * st.length
                pa = _spring(st, lp, st.feq, half)
                pb = _spring(st, lp, st.feq if st.feq_end is None else st.feq_end, half)
                frames.append((len(xs), pa, pb, lp.mass_per_length * st.length))
            else:
                n = st.n_spans
                pos = [st.start + j * st.length / n for j in range(n + 1)]
                kinds = [PIER] * (n + 1)
                for j in range(n + 1):
                    trib = st.span * (0.5 if j in (0, n) else 1.0)
                    piers.append((len(xs) + j, _spring(st, lp, st.feq, trib)))
            xs += pos
            owner += [i] * len(pos)
            kind += kinds
            ground += [g] * len(pos)
        self.node_x = np.array(xs, dtype=np.float64)
        if np.any(np.diff(self.node_x) <= 0.0):  # pragma: no cover - guarded above
            raise ParameterError("line nodes are not strictly increasing in chainage")
        self.node_owner = np.array(owner, dtype=np.int64)
        self.node_kind = np.array(kind, dtype=np.int64)
        self.node_ground = np.array(ground, dtype=np.int64)
        self.pier_node = np.array([n for n, _ in piers], dtype=np.int64)
        self.pier_params = tuple(p for _, p in piers)
        self.pier_p = (np.array([structure_arrays(p) for p in self.pier_params])
                       if piers else np.zeros((0, 10)))
        self.frame_node = np.array([n for n, *_ in frames], dtype=np.int64)
        self.frame_pa = np.array([structure_arrays(f[1]) for f in frames]) if frames else np.zeros((0, 10))
        self.frame_pb = np.array([structure_arrays(f[2]) for f in frames]) if frames else np.zeros((0, 10))
        mats = [frame_matrices(f[3], f[1].k1, f[2].k1, lp.damping_ratio) for f in frames]
        self.frame_m = np.array([m for m, _, _ in mats]) if frames else np.zeros((0, 2, 2))
        self.frame_c = np.array([c for _, c, _ in mats]) if frames else np.zeros((0, 2, 2))
        self.frame_fmax = np.array([f.max() for _, _, f in mats]) if frames else np.zeros(0)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.node_x.size)

    def nodes_of(self, i: int) -> np.ndarray:
        """Node indices of structure ``i``."""
        return np.flatnonzero(self.node_owner == i)

    def substeps(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Integration substeps per input sample of piers and frames.

        The step is ``min(dt, T / steps_per_period)`` with T the period of the structure's
        highest initial-stiffness mode (piers: 1/feq; frames: the rotation or translation mode).
        """
        n = float(self.params.steps_per_period)
        fp = np.array([p.feq for p in self.pier_params], dtype=np.float64)

        def count(f: np.ndarray) -> np.ndarray:
            h = np.minimum(1.0 / (n * np.maximum(f, 1e-9)), dt)
            return np.maximum(1, np.ceil(dt / h - 1e-9)).astype(np.int64)

        return count(fp), count(self.frame_fmax)


@dataclass(frozen=True)
class LineResponse:
    """Node responses of a line to one scaled ground motion.

    Attributes
    ----------
    dt : float
        Sampling step [s].
    scale : float
        Amplitude factor applied to every ground motion [1].
    disp, vel, acc_rel : np.ndarray
        Node displacement [m], velocity [m/s] and acceleration [m/s^2] relative to the ground,
        shape (n_nodes, n_t).
    acc_abs : np.ndarray
        Absolute node acceleration [m/s^2], shape (n_nodes, n_t).

    Examples
    --------
    >>> line = [LineStructure(id="E1", type="embankment", start=0.0, length=10.0, height=0.0,
    ...                       joint=10.0),
    ...         LineStructure(id="F1", type="rigid_frame", start=20.0, length=24.0, khy=0.3,
    ...                       feq=1.0, joint=10.0),
    ...         LineStructure(id="E2", type="embankment", start=54.0, length=10.0, height=0.0)]
    >>> model = LineModel(line)
    >>> ag = np.zeros((len(GROUND_TYPES), 101))
    >>> r = respond_line(model, ag, 0.01)
    >>> r.disp.shape, float(np.abs(r.theta(model)).max())  # no shaking: no rotation
    ((6, 101), 0.0)
    """

    dt: float
    scale: float
    disp: np.ndarray
    vel: np.ndarray
    acc_rel: np.ndarray
    acc_abs: np.ndarray

    def theta(self, model: LineModel) -> np.ndarray:
        """Angular rotation at every node over time [rad], shape (n_nodes, n_t)."""
        return kink_angles(model.node_x, self.disp.T).T


@kernel
def _line_kernel(ag, scale, dt_in, pier_node, pier_ground, pier_p, pier_nsub, frame_node,
                 frame_ground, frame_pa, frame_pb, frame_m, frame_c, frame_nsub, fext, out_u,
                 out_v, out_a):
    """All piers (SDOF, :func:`structure_step`) and frames (2 DOF) of a line, one after another.

    ``ag`` (n_ground, n_t) unscaled ground accelerations; ``fext`` (n_nodes, n_t) external
    lateral forces on the node DOFs [N] or an empty (0, 0) array; outputs (n_nodes, n_t),
    relative.
    """
    n = ag.shape[1]
    has_f = fext.shape[0] > 0
    for k in range(pier_node.shape[0]):
        p = pier_p[k]
        g = pier_ground[k]
        node = pier_node[k]
        nsub = pier_nsub[k]
        h = dt_in / nsub
        s = np.zeros(N_STATE)
        m = p[P_M]
        f0 = fext[node, 0] if has_f else 0.0
        s[S_A] = (-m * (scale * ag[g, 0]) + f0 - p[P_C] * 0.0) / m
        out_a[node, 0] = s[S_A]
        for i in range(1, n):
            a0 = scale * ag[g, i - 1]
            a1 = scale * ag[g, i]
            e0 = fext[node, i - 1] if has_f else 0.0
            e1 = fext[node, i] if has_f else 0.0
            for j in range(1, nsub + 1):
                w = j / nsub
                structure_step(p, s, a0 + w * (a1 - a0), e0 + w * (e1 - e0), h)
            out_u[node, i] = s[S_U]
            out_v[node, i] = s[S_V]
            out_a[node, i] = s[S_A]
    for k in range(frame_node.shape[0]):
        pa = frame_pa[k]
        pb = frame_pb[k]
        na = frame_node[k]
        nb = na + 1
        g = frame_ground[k]
        nsub = frame_nsub[k]
        h = dt_in / nsub
        mm = frame_m[k]
        cc = frame_c[k]
        m0 = mm[0, 0] + mm[0, 1]
        m1 = mm[1, 0] + mm[1, 1]
        a00 = mm[0, 0] + 0.5 * h * cc[0, 0]
        a01 = mm[0, 1] + 0.5 * h * cc[0, 1]
        a10 = mm[1, 0] + 0.5 * h * cc[1, 0]
        a11 = mm[1, 1] + 0.5 * h * cc[1, 1]
        det = a00 * a11 - a01 * a10
        i00, i01, i10, i11 = a11 / det, -a01 / det, -a10 / det, a00 / det
        sa = np.zeros(N_STATE)
        sb = np.zeros(N_STATE)
        sa[S_A] = -scale * ag[g, 0]
        sb[S_A] = -scale * ag[g, 0]
        out_a[na, 0] = sa[S_A]
        out_a[nb, 0] = sb[S_A]
        for i in range(1, n):
            g0 = scale * ag[g, i - 1]
            g1 = scale * ag[g, i]
            fa0 = fext[na, i - 1] if has_f else 0.0
            fa1 = fext[na, i] if has_f else 0.0
            fb0 = fext[nb, i - 1] if has_f else 0.0
            fb1 = fext[nb, i] if has_f else 0.0
            for j in range(1, nsub + 1):
                w = j / nsub
                agn = g0 + w * (g1 - g0)
                ea = fa0 + w * (fa1 - fa0)
                eb = fb0 + w * (fb1 - fb0)
                vha = sa[S_V] + 0.5 * h * sa[S_A]
                vhb = sb[S_V] + 0.5 * h * sb[S_A]
                ua = sa[S_U] + h * vha
                ub = sb[S_U] + h * vhb
                fa = hysteresis_force(pa, sa, ua)
                fb = hysteresis_force(pb, sb, ub)
                r0 = -m0 * agn + ea - fa - (cc[0, 0] * vha + cc[0, 1] * vhb)
                r1 = -m1 * agn + eb - fb - (cc[1, 0] * vha + cc[1, 1] * vhb)
                acc_a = i00 * r0 + i01 * r1
                acc_b = i10 * r0 + i11 * r1
                sa[S_U] = ua
                sa[S_F] = fa
                sa[S_V] = vha + 0.5 * h * acc_a
                sa[S_A] = acc_a
                sb[S_U] = ub
                sb[S_F] = fb
                sb[S_V] = vhb + 0.5 * h * acc_b
                sb[S_A] = acc_b
            out_u[na, i] = sa[S_U]
            out_v[na, i] = sa[S_V]
            out_a[na, i] = sa[S_A]
            out_u[nb, i] = sb[S_U]
            out_v[nb, i] = sb[S_V]
            out_a[nb, i] = sb[S_A]


def respond_line(model: LineModel, ground_acc: np.ndarray, dt: float, scale: float = 1.0,
                 external_force: np.ndarray | None = None) -> LineResponse:
    """Responses of every node of the line to the ground motions scaled by ``scale``.

    Parameters
    ----------
    model : LineModel
        The line.
    ground_acc : np.ndarray
        Ground accelerations [m/s^2], shape (len(GROUND_TYPES), n_t): row g for ground type
        ``GROUND_TYPES[g]`` (rows of ground types the line does not use are ignored), sampled
        every ``dt``, starting at rest.
    dt : float
        Sampling step [s].
    scale : float
        Common amplitude factor [1] (>= 0).
    external_force : np.ndarray, optional
        Lateral forces on the node DOFs [N], shape (n_nodes, n_t), e.g. a car's wheel forces
        shared between the two nodes of the deck under each wheelset (lever rule); forces on
        embankment nodes are ignored.

    Returns
    -------
    LineResponse

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §2.2, §4.2.
    [R20] Takeda, Sozen & Nielsen 1970 (hysteresis of every spring).

    Examples
    --------
    One second of a 0.5 m/s^2 ground acceleration step: the embankments stay with the ground,
    the frame with alike ends translates without rotating, and the track support turns at the
    four deck ends by angles that cancel:

    >>> line = [LineStructure(id="E1", type="embankment", start=0.0, length=10.0, height=0.0,
    ...                       joint=10.0),
    ...         LineStructure(id="F1", type="rigid_frame", start=20.0, length=24.0, khy=0.3,
    ...                       feq=1.0, joint=10.0),
    ...         LineStructure(id="E2", type="embankment", start=54.0, length=10.0, height=0.0)]
    >>> model = LineModel(line)
    >>> ag = np.zeros((len(GROUND_TYPES), 101))
    >>> ag[:, 1:] = 1.0
    >>> r = respond_line(model, ag, 0.01, scale=0.5)
    >>> u = r.disp[:, -1]
    >>> float(u[0]), float(u[5]), bool(u[2] == u[3]), bool(u[2] < 0.0)
    (0.0, 0.0, True, True)
    >>> theta = r.theta(model)[:, -1]
    >>> bool(theta[1] < 0.0 < theta[2]), abs(float(theta.sum())) < 1e-15
    (True, True)
    """
    ag = np.ascontiguousarray(ground_acc, dtype=np.float64)
    if ag.ndim != 2 or ag.shape[0] != len(GROUND_TYPES) or ag.shape[1] < 2:
        raise ParameterError(f"ground_acc has shape {ag.shape}; expected ({len(GROUND_TYPES)}, "
                             "n_t >= 2): one row per ground type G1..G5")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ParameterError(f"dt={dt!r} s is out of range; valid range is (0, inf) s")
    if not (math.isfinite(scale) and scale >= 0.0):
        raise ParameterError(f"scale={scale!r} is out of range; valid range is [0, inf) [1]")
    n_t = ag.shape[1]
    nn = model.n_nodes
    u = np.zeros((nn, n_t))
    v = np.zeros((nn, n_t))
    a = np.zeros((nn, n_t))
    sp, sf = model.substeps(dt)
    if external_force is None:
        fe = np.zeros((0, 0))
    else:
        fe = np.ascontiguousarray(external_force, dtype=np.float64)
        if fe.shape != (nn, n_t) or not np.all(np.isfinite(fe)):
            raise ParameterError(f"external_force has shape {fe.shape}; expected finite "
                                 f"({nn}, {n_t}) [N]")
    _line_kernel(ag, float(scale), float(dt), model.pier_node, model.node_ground[model.pier_node],
                 model.pier_p, sp, model.frame_node, model.node_ground[model.frame_node],
                 model.frame_pa, model.frame_pb, model.frame_m, model.frame_c, sf, fe, u, v, a)
    a_abs = a + scale * ag[model.node_ground]
    return LineResponse(dt=float(dt), scale=float(scale), disp=u, vel=v, acc_rel=a, acc_abs=a_abs)

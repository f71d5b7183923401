"""The wheel–rail parameters (:class:`WheelRailParams`) and the contact-table layout.

A leaf of :mod:`models`: the contact geometry (:mod:`models.contact_geometry`, which builds the
tables) and the contact kernels (:mod:`models.contact`, which read them) both import from here,
so neither imports the other's types. ``WheelRailParams`` is also the Hydra schema of the
``contact`` config group.

Table columns (:func:`models.contact_geometry.contact_table` has columns 0..5, the 2-D tables of
:func:`models.contact_geometry.contact_table_2d` also 6..12): wheel rise, sin, cos and tan of the
contact angle, rolling radius, contact point on the wheel; then the Hertz constant, Kalker's
coefficient factors and the contact semi-axes per contact point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from models.params import Validated, quantity

__all__ = ["CONTACT_MECHANICS", "CREEP_LAWS", "CREEP_TABLE_READINGS", "RAIL_SECTIONS", "TREADS",
           "WheelRailParams"]

TREADS = ("cone", "arc")
RAIL_SECTIONS = ("jis60", "arc")
CONTACT_MECHANICS = ("hertz", "constant")
# tangential contact laws (models.creep.LAWS; the kernels use its codes)
CREEP_LAWS = ("she", "default", "fastsim", "polach")
# how the default law's FASTSIM table is read (models.creep: table_forces, table_forces_linear)
CREEP_TABLE_READINGS = ("cubic", "linear")

# Table columns
T_ZETA, T_SIN, T_COS, T_TAN, T_R, T_XI = range(6)
N_TCOLS = 6
T_G, T_K11, T_K22, T_K23, T_K33 = range(6, 11)
T_A1, T_B1 = 11, 12  # contact semi-axes per N^(1/3), rolling and lateral [m N^-1/3] (0: constant)
N_TCOLS2 = 13


@dataclass(frozen=True)
class WheelRailParams(Validated):
    """Wheel and rail profiles, Hertz and Kalker constants, friction and rail tilting.

    The defaults are the default contact set; every field cites its source (a reference id of
    ``docs/references.bib``) or is labelled (``docs/references.md`` §3.5).

    References
    ----------
    [R4] Kalker 1990; [R5] Shen, Hedrick & Elkins 1983; [R16] Johnson 1985 (contact law).
    [R8], [R10]-[R15] profiles and dimensions (``docs/references.md`` §3.5).

    Examples
    --------
    >>> p = WheelRailParams()
    >>> p.tread, p.rail_section, p.contact_mechanics, round(math.degrees(p.flange_angle), 6)
    ('cone', 'jis60', 'hertz', 65.0)
    >>> try:
    ...     WheelRailParams(tread="worn")
    ... except ValueError as exc:
    ...     print(exc)
    contact.tread='worn': valid treads are cone, arc
    """

    _prefix = "contact."

    tread: str = quantity("cone", "", doc="tread shape: cone (1/40) | arc",
                          source="assumed: 1/40 cone (older tread); arc tread of later "
                                 "Shinkansen bogies [R10], docs/references.md")
    wheel_radius: float = quantity(0.43, "m", 0.3, 0.6, doc="nominal rolling radius r0",
                                   source="[R11] 860 mm wheel (DT204A); [R7] 0.43 m")
    conicity: float = quantity(0.025, "1", 0.0, 0.2, doc="tread slope at the tape circle",
                               source="assumed (1/40 cone, see tread)")
    tread_arc_radius: float = quantity(0.5, "m", 0.05, 10.0,
                                       doc="arc tread: cross-section radius toward the flange",
                                       source="assumed (no public profile found)")
    flange_height: float = quantity(0.030, "m", 0.015, 0.045, doc="flange height above tread",
                                    source="assumed (no public Shinkansen profile found)")
    flange_angle_deg: float = quantity(65.0, "deg", 28.0, 83.0,
                                       doc="flange face angle from horizontal",
                                       source="assumed (no public Shinkansen profile found)")
    flange_root_radius: float = quantity(0.015, "m", 0.002, 0.03, doc="throat fillet radius",
                                         source="assumed (limits insensitive 10 vs 15 mm)")
    flange_tip_radius: float = quantity(0.010, "m", 0.002, 0.02, doc="flange tip radius",
                                        source="assumed (no public profile found)")
    flange_clearance: float = quantity(
        0.0075, "m", 0.001, 0.02,
        doc="lateral play per side between flange and gauge face (14 mm below rail top)",
        source="derived: (1435 - 1360 - 2 x 30 mm)/2 from gauge, back-to-back and an assumed "
               "30 mm flange thickness",
    )
    rail_half_width: float = quantity(0.0325, "m", 0.02, 0.04, doc="half width of rail head",
                                      source="[R12] JIS E 1101 60 kg rail, head 65 mm")
    rail_crown_radius: float = quantity(0.3, "m", 0.05, 2.0,
                                        doc="rail crown radius (centre arc; arc: the only one)",
                                        source="[R14] 60E1 R300 as proxy for JIS 60 kg (radii not "
                                               "found [R12]), docs/contact-geometry.md")
    rail_corner_radius: float = quantity(0.013, "m", 0.003, 0.03, doc="gauge corner radius",
                                         source="[R14] 60E1 R13 as proxy (JIS value not found "
                                                "[R12])")
    contact_half_distance: float = quantity(0.7465, "m", 0.6, 0.9,
                                            doc="lateral half distance of contact points b0",
                                            source="[R8] (0.7465 m), 1435 mm gauge")
    mu: float = quantity(0.3, "1", 0.0, 1.0, doc="wheel-rail friction coefficient",
                         source="assumed (usual dry-rail value)")
    hertz_g: float = quantity(5.18e-8, "m/N^(2/3)", 1e-9, 1e-6, lo_open=True,
                              doc="Hertz constant G: dn = G N^(2/3)",
                              source="[R13] 4.57e-8 R^-0.149 at R = 0.43 m; Hertz check "
                                     "4.93e-8, docs/references.md")
    creep_f11: float = quantity(1.0e7, "N", 0.0, 1e9, doc="Kalker longitudinal coefficient",
                                source="assumed; [R4] form G ab C11, implies C11 = 4.7 at "
                                       "56 kN, docs/references.md")
    creep_f22: float = quantity(0.9e7, "N", 0.0, 1e9, doc="Kalker lateral coefficient",
                                source="assumed; [R4] form G ab C22, implies C22 = 4.2 at "
                                       "56 kN, docs/references.md")
    creep_ref_load: float = quantity(56e3, "N", 1.0, 1e6, doc="load at which f11, f22 hold",
                                     source="derived: 46 t x g / 8 = 56.4 kN [R1]")
    rail_tilt_stiffness: float = quantity(3.0e7, "N/m", 1e5, 1e10,
                                          doc="lateral (rail-tilting) stiffness of a rail head",
                                          source="assumed (no public value); calibration scan (15/30/50 "
                                                 "MN/m) kept it, docs/validation-vehicle.md")
    rail_head_mass: float = quantity(
        0.0, "kg", 0.0, 200.0,
        doc="effective lateral mass of a rail head on its rail-tilting spring (0: massless)",
        source="0 (massless, the model of [R1] §2.1) by default; 28 kg = 1.5 m'/beta for a 60 kg/m "
               "rail (Rayleigh's method on the Winkler beam's static deflection shape, Hetenyi "
               "1946 [R41]; beta = 3.29 1/m), docs/vehicle-model.md")
    contact_damping: float = quantity(2.0e4, "N*s/m", 0.0, 1e7,
                                      doc="normal contact damping",
                                      source="assumed (no public value found)")
    table_step: float = quantity(1e-4, "m", 1e-5, 1e-3, doc="contact table resolution",
                                 source="numerical choice")
    table_range: float = quantity(0.095, "m", 0.075, 0.15,
                                  doc="contact table covers |e| <= this",
                                  source="numerical choice (> 70 mm derailment bound)")
    # --- issue 9 finding 2: rolled profiles, rail section, wheel edge, per-point Hertz/Kalker ---
    rail_section: str = quantity("jis60", "", doc="rail head: jis60 (crown, side and corner "
                                 "arcs, 65 mm head) | arc (one crown arc and corner arcs, "
                                 "pre-issue-9); both canted by rail_inclination",
                                 source="[R12] 65 mm head, [R14] 60E1 radii as proxy, crown arc "
                                        "over +-10 mm assumed, docs/contact-geometry.md")
    rail_inclination: float = quantity(0.025, "1", 0.0, 0.1,
                                       doc="rail cant toward the track centre (tan of the "
                                           "angle); the gauge point 14 mm below the head top "
                                           "stays at -rail_half_width",
                                       source="assumed: 1/40 rail inclination (conforms with the "
                                              "1/40 cone); 0 with arc: pre-issue-9 rail")
    rail_side_radius: float = quantity(0.08, "m", 0.02, 1.0,
                                       doc="jis60: side arc between crown and gauge/field corner",
                                       source="[R14] 60E1 R80 as proxy (JIS value not found [R12])")
    wheel_outer_edge: float = quantity(0.065, "m", 0.03, 1.0,
                                       doc="field-side edge of the wheel, outward from the tape "
                                           "circle, 5 mm rounding into an 80 deg face (>= 0.5 m: "
                                           "no edge, pre-issue-9)",
                                       source="[R15] 135 mm wide wheel, tape circle 70 mm from "
                                              "the back face (UIC/EN proxy; no Shinkansen value "
                                              "found)")
    contact_mechanics: str = quantity("hertz", "", doc="hertz: Hertz and Kalker (spin included) "
                                      "constants per contact point from the profile curvatures | "
                                      "constant: hertz_g, creep_f11, creep_f22 everywhere, no spin",
                                      source="[R4] Kalker's C11..C33 table, [R16] Hertz, "
                                             "docs/contact-geometry.md")
    creep_law: str = quantity("default", "", doc="tangential contact law: default (FASTSIM "
                              "tabulated) | she (Kalker linear with spin, Shen-Hedrick-Elkins "
                              "saturation; the law before issue 16) | fastsim (the reference, "
                              "slow) | polach; contact_mechanics=constant needs she",
                              source="[R33] FASTSIM tabulated; evidence: within 2.5 % of CONTACT's "
                                     "exact half-space case and 0.5 % of FASTSIM (docs/creep.md), "
                                     "where SHE is 12 % off and saturates pure spin at mu N")
    creep_table: str = quantity("cubic", "", doc="how creep_law=default reads its FASTSIM "
                                "table: cubic (Catmull-Rom in the two angles, 64 nodes) | linear "
                                "(multilinear, 16 nodes, polynomial atan2; 2x cheaper, within "
                                "1 % of mu N of cubic at p95 on kernel inputs; issue 31)",
                                source="numerical choice; accuracy: tests/models/test_creep.py "
                                       "on tests/data/law_inputs.npz, docs/creep.md")
    young_modulus: float = quantity(2.1e11, "Pa", 1e10, 1e12, doc="wheel and rail steel E",
                                    source="assumed: steel handbook value (no handbook read)")
    poisson_ratio: float = quantity(0.28, "1", 0.0, 0.5, hi_open=True,
                                    doc="wheel and rail steel Poisson ratio (Kalker table "
                                        "interpolated in nu between 0, 0.25, 0.5)",
                                    source="assumed: steel handbook value (no handbook read)")
    roll_range: float = quantity(0.07, "rad", 0.0, 0.15,
                                 doc="contact table covers wheelset roll |phi| <= this (the 80 deg "
                                     "wheel faces overhang beyond ~0.17 rad)",
                                 source="numerical choice (wheelset roll reaches 2-3 deg)")
    derailment_displacement: float = quantity(
        0.070, "m", 0.03, 0.14, doc="lateral wheel-rail displacement of a wheelset at which the "
        "car counts as derailed and its integration stops; below table_range",
        source="[R1] section 2.1: 70 mm")
    roll_step: float = quantity(0.0043633, "rad", 1e-4, 0.05,
                                doc="contact table resolution in roll (0.25 deg; the grid "
                                    "step is roll_range / round(roll_range / roll_step))",
                                source="numerical choice")

    @property
    def flange_angle(self) -> float:
        """Flange face angle from horizontal [rad] (the kernels' unit)."""
        return math.radians(self.flange_angle_deg)

    def _check(self) -> None:
        super()._check()
        if self.tread not in TREADS:
            self.fail("tread", self.tread, f"valid treads are {', '.join(TREADS)}")
        if self.rail_section not in RAIL_SECTIONS:
            self.fail("rail_section", self.rail_section,
                      f"valid rail sections are {', '.join(RAIL_SECTIONS)}")
        if self.contact_mechanics not in CONTACT_MECHANICS:
            self.fail("contact_mechanics", self.contact_mechanics,
                      f"valid choices are {', '.join(CONTACT_MECHANICS)}")
        if self.creep_law not in CREEP_LAWS:
            self.fail("creep_law", self.creep_law, f"valid laws are {', '.join(CREEP_LAWS)}")
        if self.creep_table not in CREEP_TABLE_READINGS:
            self.fail("creep_table", self.creep_table,
                      f"valid readings are {', '.join(CREEP_TABLE_READINGS)}")
        if self.derailment_displacement >= self.table_range:
            self.fail("derailment_displacement", self.derailment_displacement,
                      f"must be below contact.table_range={self.table_range} m (the contact "
                      "table must cover the wheel up to the derailment) [m]")
        if self.creep_law != "she" and self.contact_mechanics != "hertz":
            self.fail("creep_law", self.creep_law, "needs contact_mechanics=hertz (the contact "
                      "semi-axes); with contact_mechanics=constant set creep_law=she")

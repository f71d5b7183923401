"""Named parameter sets: the one home of every vehicle and contact parameter value.

Each value lives in exactly one place, with its source next to it (the PyBaMM way: a parameter
set is data with citations, not a config file that repeats the code):

* **Vehicle A** and the **default contact** are the defaults of
  :class:`models.vehicle.VehicleParams` and :class:`models.wheel_rail.WheelRailParams`; every
  field's ``source`` metadata cites where its value comes from
  (``VehicleParams.describe()`` lists them).
* **Vehicles B and C** are declared below as the fields in which they differ from A, each with
  its own source.

The config layer (:mod:`sweep.config`) registers every set here as a Hydra config option
(``vehicle=A|B|C``, ``contact=default``), so the resolved config of every run and store still
lists every number. A user's own car is a YAML file ``conf/vehicle/<name>.yaml`` holding the
fields that differ from A (the schema fills in the rest), or a :class:`ParameterSet` here.

Sources: every source string cites the reference ids [R1]...[R19] of ``docs/references.md``,
which lists each value of A, B, C and the contact with its source, or labels it assumed and gives
the range published for comparable cars (Tokunaga et al. 2021 [R1] gives only the car length
25 m, bogie centres 15 m, axles 2.5 m and 46 t for A and B, 49 t for C). Bogie types (A: bolster
bogie without anti-roll bar; B, C: bolsterless with anti-roll bar) and what the model lacks for
them: ``docs/references.md`` §2. Calibration record: ``docs/validation-vehicle.md``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams


@dataclass(frozen=True)
class ParameterSet:
    """A named parameter set: a schema class, the fields that differ from its defaults, sources.

    Attributes
    ----------
    name : str
        Option name (``vehicle=<name>``).
    schema : type
        The parameter dataclass (``VehicleParams``, ``WheelRailParams``).
    description : str
        One line.
    changes : dict
        Field -> (value in the field's unit, source) for every field that differs from the
        schema defaults.

    Examples
    --------
    >>> b = VEHICLES["B"]
    >>> b.params().body_mass, b.sources()["body_mass"][:4], b.sources()["bogie_half_distance"]
    (32400.0, '[R1]', '[R1] Tokunaga et al. 2021 §2.3 (15 m)')
    >>> b.params(body_mass=33e3).body_mass  # overrides win
    33000.0
    """

    name: str
    schema: type
    description: str
    changes: dict[str, tuple[Any, str]] = field(default_factory=dict)

    def params(self, **overrides: Any) -> Any:
        """The frozen, validated parameter object (``overrides`` win)."""
        values = {k: v for k, (v, _) in self.changes.items()}
        return self.schema(**{**values, **overrides})

    def values(self) -> dict[str, Any]:
        """Every field of the set, by name (defaults filled in)."""
        return dataclasses.asdict(self.params())

    def sources(self) -> dict[str, str]:
        """Field -> source of its value in this set."""
        out = {f.name: f.metadata.get("source", "") for f in dataclasses.fields(self.schema)}
        out.update({k: s for k, (_, s) in self.changes.items()})
        return out


VEHICLES: dict[str, ParameterSet] = {
    "A": ParameterSet(
        "A", VehicleParams,
        "older Shinkansen car of the displacement-limit standard (paper ref. [3]); 46 t; "
        "bolster bogie without anti-roll bar",
    ),
    "B": ParameterSet(
        "B", VehicleParams,
        "recent Shinkansen car, bolsterless bogie with anti-roll bar; 46 t",
        {
            "name": ("B", "[R1] Tokunaga et al. 2021 Table 1"),
            "body_mass": (32400.0, "[R1] 46 t total minus 2 x 3.3 t bogies, 4 x 1.75 t "
                                   "wheelsets (split ours)"),
            "body_ix": (95000.0, "assumed; published 0.85e5-1.24e5 [R8, R7]"),
            "body_iy": (1.6e6, "assumed; published 1.56e6-2.08e6 [R7, R2, R6]"),
            "body_iz": (1.6e6, "assumed (= Iy); above published 1.10e6-1.52e6 [R8, R7]"),
            "bogie_mass": (3300.0, "assumed; published 2615-3500 kg [R2, R8, R6, R7]"),
            "wheelset_mass": (1750.0, "assumed; 1.7 % below published 1780-2400 kg "
                                      "[R6, R2, R7, R8]"),
            "body_cg_height": (1.6, "assumed: aluminium body, lower than A; ~1.59 m derived "
                                    "from [R8]"),
            "air_spring_half_span": (1.2, "assumed; A has 1.23 m of [R8]"),
            "primary_kx": (12e6, "assumed; published 11.68-85 MN/m [R7, R8]"),
            "primary_ky": (8e6, "assumed; published 7.4-15 MN/m [R7, R8]"),
            "primary_kz": (1.1e6, "assumed; published 0.59-1.2 MN/m per box [R6, R8, R7, R2]"),
            "air_spring_kz": (0.3e6, "assumed; published 0.2-0.61 MN/m [R8, R6, R2, R7]"),
            "air_spring_ky": (0.12e6, "assumed; below published 0.179-0.2 MN/m [R7, R8]"),
            "lateral_damper_c": (50e3, "assumed; published 30-54.8 kN s/m [R8, R7]"),
            "yaw_damper_c": (400e3, "assumed; published 300 kN s/m [R8] (one value)"),
            "anti_roll_k": (1.0e6, "assumed (bolsterless bogie with anti-roll bar, "
                                   "docs/references.md §2); no public value"),
        },
    ),
    "C": ParameterSet(
        "C", VehicleParams,
        "recent Shinkansen car, heavier, bolsterless bogie with anti-roll bar; 49 t",
        {
            "name": ("C", "[R1] Tokunaga et al. 2021 Table 1"),
            "body_mass": (34800.0, "[R1] 49 t total minus 2 x 3.5 t bogies, 4 x 1.8 t "
                                   "wheelsets (split ours)"),
            "body_ix": (115000.0, "assumed; published 0.85e5-1.24e5 [R8, R7]"),
            "body_iy": (1.9e6, "assumed; published 1.56e6-2.08e6 [R7, R2, R6]"),
            "body_iz": (1.9e6, "assumed (= Iy); above published 1.10e6-1.52e6 [R8, R7]"),
            "bogie_mass": (3500.0, "assumed; published 2615-3500 kg [R2, R8, R6, R7]"),
            "body_cg_height": (1.65, "assumed; ~1.59 m derived from [R8]"),
            "air_spring_half_span": (1.2, "assumed; A has 1.23 m of [R8]"),
            "primary_kx": (12e6, "assumed; published 11.68-85 MN/m [R7, R8]"),
            "primary_ky": (10e6, "assumed; published 7.4-15 MN/m [R7, R8]"),
            "primary_kz": (1.2e6, "assumed; published 0.59-1.2 MN/m per box [R6, R8, R7, R2]"),
            "air_spring_kz": (0.35e6, "assumed; published 0.2-0.61 MN/m [R8, R6, R2, R7]"),
            "air_spring_ky": (0.15e6, "assumed; below published 0.179-0.2 MN/m [R7, R8]"),
            "lateral_damper_c": (55e3, "assumed; at the top of published 30-54.8 kN s/m "
                                       "[R8, R7]"),
            "yaw_damper_c": (400e3, "assumed; published 300 kN s/m [R8] (one value)"),
            "anti_roll_k": (1.2e6, "assumed (bolsterless bogie with anti-roll bar, "
                                   "docs/references.md §2); no public value"),
        },
    ),
}

CONTACTS: dict[str, ParameterSet] = {
    "default": ParameterSet(
        "default", WheelRailParams,
        "1/40 conical tread, 30 mm flange at 65 deg, JIS 60 kg rail head, mu 0.3; sources in "
        "docs/references.md §3.5",
    ),
}

SETS: dict[str, dict[str, ParameterSet]] = {"vehicle": VEHICLES, "contact": CONTACTS}


def vehicle(name: str = "A", **overrides: Any) -> VehicleParams:
    """Vehicle ``name`` (A, B, C) as frozen parameters, with optional field overrides.

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Table 1 (cars A, B, C: 46, 46 and 49 t).

    Examples
    --------
    >>> [vehicle(n).total_mass for n in ("A", "B", "C")]
    [46000.0, 46000.0, 49000.0]
    >>> vehicle("A") == vehicle()
    True
    """
    if name not in VEHICLES:
        raise KeyError(f"unknown vehicle {name!r}; valid vehicles are {', '.join(VEHICLES)}")
    return VEHICLES[name].params(**overrides)


def contact(name: str = "default", **overrides: Any) -> WheelRailParams:
    """Contact set ``name`` as frozen parameters, with optional field overrides.

    Examples
    --------
    >>> contact().mu, contact(mu=0.4).mu
    (0.3, 0.4)
    >>> try:
    ...     contact("wet")
    ... except KeyError as exc:
    ...     print(exc.args[0])
    unknown contact set 'wet'; valid sets are default
    """
    if name not in CONTACTS:
        raise KeyError(f"unknown contact set {name!r}; valid sets are {', '.join(CONTACTS)}")
    return CONTACTS[name].params(**overrides)

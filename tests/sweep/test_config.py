"""Config tree: every group composes, bad input fails at compose time with one line."""

import pytest

from models.params import ParameterError
from sweep.config import GROUPS, ConfigError, compose, group_options, schemas


def _all_group_options():
    for group in schemas():
        for option in group_options(group):
            yield group, option


# options that need a value with no sensible default
EXTRA = {("cluster", "address"): ["cluster.address=tcp://127.0.0.1:8786"]}


@pytest.mark.parametrize("group, option", list(_all_group_options()))
def test_every_group_option_composes(group, option):
    cfg = compose([f"{group}={option}", *EXTRA.get((group, option), [])])
    assert cfg.choices[group] == option
    assert isinstance(getattr(cfg, group), schemas()[group])


def test_every_registered_group_is_built_and_has_options():
    missing = [g for g in GROUPS if g not in schemas()]
    assert not missing, f"config groups without a schema module: {missing}"
    for group in schemas():
        assert group_options(group), f"conf/{group}/ has no options"


def test_defaults_compose_and_hash_is_stable():
    a, b = compose([]), compose([])
    assert a.hash == b.hash
    assert compose(["structure.feq=2.0"]).hash != a.hash


def test_axle_spin_defaults_to_the_balance_and_changes_the_hash():
    a = compose([])
    assert a.vehicle.axle_spin == "quasi_static"
    b = compose(["vehicle.axle_spin=inertial"])
    assert b.vehicle.axle_spin == "inertial" and b.hash != a.hash


def test_creep_table_defaults_to_cubic_and_reaches_the_kernel_code():
    from models.contact import C_LAW, contact_arrays
    from models.creep import LAWS

    a = compose([])
    assert a.contact.creep_table == "cubic"
    b = compose(["contact.creep_table=linear"])
    assert b.contact.creep_table == "linear" and b.hash != a.hash
    codes = [contact_arrays(c.contact, 1e-4, 0.0, 0.0, 0.43)[C_LAW] for c in (a, b)]
    assert codes == [LAWS["default"], LAWS["default_linear"]]
    # the reading is the default law's: another law ignores it
    she = compose(["contact.creep_law=she", "contact.creep_table=linear"]).contact
    assert contact_arrays(she, 1e-4, 0.0, 0.0, 0.43)[C_LAW] == LAWS["she"]


def test_khy_linear_and_overrides_reach_the_dataclass():
    cfg = compose(["structure.khy=linear", "structure.feq=2.5"])
    assert cfg.structure.is_linear
    assert cfg.structure.feq == 2.5


@pytest.mark.parametrize(
    "overrides, exc, fragments",
    [
        (["structure.feq=0"], ParameterError, ["structure.feq=0", "Hz", "(0, 20]"]),
        (["structure.feq=-1"], ParameterError, ["structure.feq=-1"]),
        (["structure.khy=0.5", "structure.khmax=0.3"], ParameterError, ["structure.khmax=0.3", "khy"]),
        (["structure.foo=1"], ConfigError, ["structure.foo", "unknown key", "feq"]),
        (["nonsense=1"], ConfigError, ["nonsense", "unknown key"]),
        (["vehicle=Z"], ConfigError, ["vehicle=Z", "unknown option", "A"]),
        (["structure.feq=abc"], ConfigError, ["structure.feq", "abc"]),
        (["feq"], ConfigError, ["key=value"]),
        (["contact.creep_law=nadal"], ParameterError, ["contact.creep_law='nadal'", "she",
                                                        "default", "fastsim", "polach"]),
        (["contact.creep_law=default", "contact.contact_mechanics=constant"], ParameterError,
         ["contact.creep_law='default'", "contact_mechanics=hertz"]),
        (["structure.khmax_ratio=0.5"], ParameterError, ["structure.khmax_ratio=0.5", "[1, 5]"]),
        (["contact.creep_table=cubic_spline"], ParameterError,
         ["contact.creep_table='cubic_spline'", "cubic", "linear"]),
        (["contact.rail_head_mass=-5"], ParameterError,
         ["contact.rail_head_mass=-5", "kg", "[0, 200]"]),
        (["vehicle.axle_spin=fast"], ParameterError, ["vehicle.axle_spin='fast'", "quasi_static",
                                                       "inertial"]),
        (["vehicle.axle_spin=inertial", "vehicle.wheelset_iy=0"], ParameterError,
         ["vehicle.wheelset_iy=0.0", "kg*m^2", "> 0", "axle_spin=inertial"]),
        (["contact.derailment_displacement=0.2"], ParameterError,
         ["contact.derailment_displacement=0.2 m", "[0.03, 0.14] m"]),
        (["contact.derailment_displacement=0.1"], ParameterError,
         ["contact.derailment_displacement=0.1", "table_range=0.095 m"]),
    ],
)
def test_bad_input_one_line(overrides, exc, fragments):
    with pytest.raises(exc) as err:
        compose(overrides)
    msg = str(err.value)
    assert "\n" not in msg
    for frag in fragments:
        assert frag in msg

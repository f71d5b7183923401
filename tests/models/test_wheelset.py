"""The quasi-static flange climb of one wheelset (issue 16 item 2): Nadal's limit, its three
properties under the FASTSIM-based default law, and the SHE law's defect at the flange."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.wheelset import climb_path, climb_ratio, max_contact_angle, nadal_limit

MU = 0.3


@pytest.fixture(scope="module")
def delta() -> float:
    return max_contact_angle()


@pytest.fixture(scope="module")
def nadal(delta) -> float:
    return nadal_limit(delta, MU)


def test_nadal_limit_is_the_friction_up_the_flange_balance():
    # L/V = (N sin d - mu N cos d)/(N cos d + mu N sin d), from the two force components
    d = math.radians(65.0)
    n = 1.0
    lat = n * math.sin(d) - MU * n * math.cos(d)
    vert = n * math.cos(d) + MU * n * math.sin(d)
    assert nadal_limit(d, MU) == pytest.approx(lat / vert, rel=1e-12)
    assert nadal_limit(d, MU) == pytest.approx(1.1224, abs=1e-4)  # the 1.12
    assert nadal_limit(d, 0.0) == pytest.approx(math.tan(d), rel=1e-12)
    assert nadal_limit(d, 0.2) > nadal_limit(d, 0.3) > nadal_limit(d, 0.4)


def test_the_profile_s_largest_flange_angle_is_its_65_degree_face(delta):
    assert math.degrees(delta) == pytest.approx(65.0, abs=0.1)


def test_the_centred_wheelset_without_yaw_needs_no_lateral_force():
    p = climb_path(0.0)
    assert p.u[0] < 2e-4
    assert abs(p.lateral_force[0]) < 50.0  # [N] symmetric contact, both wheels alike


@pytest.mark.parametrize(("aoa", "rel"), [(0.03, 0.15), (0.08, 0.02)])
def test_at_large_angle_of_attack_the_default_law_climbs_near_nadal(aoa, rel, nadal):
    # saturated lateral creep points the friction up the flange: Nadal's worst case. At 10 mrad
    # the ratio is still 26 % above it (spin and longitudinal creep share the friction;
    # docs/vehicle-model.md), within 15 % from about 20 mrad
    lv = climb_ratio(aoa, MU, creep_law="default")
    assert lv == pytest.approx(nadal, rel=rel)
    assert lv >= 0.99 * nadal  # friction cannot do better than full saturation


def test_without_angle_of_attack_the_default_law_climbs_clearly_above_nadal(nadal):
    # only the spin pushes up the flange, and FASTSIM's spin force is far below mu N there
    assert climb_ratio(0.0, MU, creep_law="default") > 1.2 * nadal


def test_the_climb_ratio_falls_with_the_angle_of_attack():
    lv = [climb_ratio(a, MU, creep_law="default") for a in (0.0, 0.005, 0.01, 0.02, 0.04)]
    assert all(b < a for a, b in zip(lv, lv[1:], strict=False))


def test_as_friction_vanishes_the_climb_ratio_tends_to_tan_delta():
    p = climb_path(0.01, mu=0.01, creep_law="default")
    k = p.onset
    # the frictionless wheel in equilibrium: Q/P = tan(contact angle) (mu = 0.01 moves it ~2 %)
    assert p.l_over_v[k] == pytest.approx(math.tan(p.contact_angle[k]), rel=0.03)
    assert p.l_over_v[k] == pytest.approx(math.tan(math.radians(65.0)), rel=0.05)


def test_she_brings_the_flange_near_nadal_s_limit_without_angle_of_attack(nadal):
    # the defect of issue 16: SHE saturates the spin force near mu N up the flange, so even
    # without angle of attack the climb ratio is near Nadal's (the longitudinal creepage of the
    # larger flange radius takes the rest of mu N), far below the FASTSIM-based law's
    she = climb_ratio(0.0, MU, creep_law="she")
    assert she < 1.15 * nadal
    assert she < climb_ratio(0.0, MU, creep_law="default") - 0.2


def test_the_onset_is_where_the_flange_face_first_carries_the_wheel(delta):
    p = climb_path(0.01, creep_law="default")
    k = p.onset
    assert 0 < k < len(p.u) - 1
    assert p.contact_angle[k] >= delta - math.radians(0.25)
    assert np.all(p.contact_angle[:k] < delta - math.radians(0.25))
    # the wheel loads stay near half the axle load (the push at rail level has no roll moment),
    # and the flange carries the push
    assert p.lateral_force[k] > 0.0 > p.lateral_force[0]


@pytest.mark.parametrize(("kwargs", "word"), [({"aoa": 0.2}, "aoa=0.2 rad"),
                                              ({"aoa": 0.01, "mu": 0.0}, "mu=0.0")])
def test_bad_input_is_one_line_naming_the_value_and_range(kwargs, word):
    with pytest.raises(ValueError) as err:
        climb_ratio(**kwargs)
    msg = str(err.value)
    assert word in msg and "valid range" in msg and "\n" not in msg

"""The creep law of the time loop (``WheelRailParams.creep_law``, issue 16 item 1).

``she`` (the default until the attribution of issue 16 moves it) is the law of issue 9, bit for
bit (the locks of test_dampers.py); the other laws of :mod:`models.creep` run in the same kernels
with the contact semi-axes of the 2-D table. Checked here: the static state of each law (a car at
rest does not settle), the rest spin force in the linear range, the flange contact where SHE
puts the spin force at ~mu N up the flange and FASTSIM does not, and bad input.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.contact import (
    C_MU,
    N_WSTATE,
    W_FN,
    W_SG,
    W_TY,
    contact_arrays,
    creep_table,
    rail_solve,
    roll_cell,
    spin_update,
    static_contact,
)
from models.contact_geometry import contact_table_2d
from models.params import ParameterError
from models.simulate import simulate
from models.vehicle import VehicleParams
from models.wheel_rail import T_A1, T_B1, WheelRailParams

LOAD = 56.4e3  # static wheel load of a 46 t car [N]
V = 72.2  # [m/s]
LAWS = ("she", "default", "polach")


def _flange_state(law: str, e_w: float) -> np.ndarray:
    """One left wheel rolling freely (spin 1/r_s, no sliding) at outward offset ``e_w`` [m]."""
    p = WheelRailParams(creep_law=law)
    y0, dz0, zeta0, rs = static_contact(p, LOAD)
    cp = contact_arrays(p, dz0, zeta0, y0, rs)
    tab = contact_table_2d(p)
    ia, ib, fa = roll_cell(tab.a0, 1.0 / tab.da, tab.data.shape[0], 0.0)
    st = np.zeros(N_WSTATE)
    ctab = creep_table(p)
    rail_solve(cp, tab.data, tab.e0, 1.0 / tab.de, ia, ib, fa, 1.0, 0.0, 1.0, e_w, 0.0, 0.0, 0.0,
               0.0, 0.0, 1.0 / rs, y0, y0, 0.0, 1.0 / V, st, ctab)  # inv_dt 0: no rail sliding
    spin_update(st, 1.0 / rs, cp[C_MU], ctab)
    return st


def test_the_table_carries_the_contact_semi_axes():
    p = WheelRailParams()
    d = contact_table_2d(p).data
    a1, b1 = d[..., T_A1], d[..., T_B1]
    assert np.all(a1 > 0.0) and np.all(b1 > 0.0)
    # under 56 kN on the tread the ellipse is about 6 x 5 mm (a ~ N^(1/3))
    i0 = d.shape[0] // 2
    e0 = int(np.argmin(np.abs(np.arange(d.shape[1]) * p.table_step + contact_table_2d(p).e0)))
    a, b = a1[i0, e0] * LOAD ** (1 / 3), b1[i0, e0] * LOAD ** (1 / 3)
    assert 3e-3 < a < 9e-3 and 3e-3 < b < 9e-3
    const = contact_table_2d(WheelRailParams(contact_mechanics="constant", creep_law="she")).data
    assert np.all(const[..., T_A1] == 0.0)


@pytest.mark.parametrize("law", LAWS)
def test_the_rest_spin_force_is_linear_and_the_car_does_not_settle(law):
    # at rest the spin of rolling on the inclined tread is phi ~ 0.1 1/m, phi* = f23 phi/(mu N)
    # ~ 0.15: the laws differ only by where saturation sets in (SHE 1 - phi*/3; FASTSIM's
    # trailing-edge slip a little earlier: measured 7.5 % less force). Rail deflection from the
    # rest spin force within 10 % of SHE's
    y_she = static_contact(WheelRailParams(), LOAD)[0]
    y_law = static_contact(WheelRailParams(creep_law=law), LOAD)[0]
    assert y_law == pytest.approx(y_she, rel=0.10)
    # a car on straight track at rest relative to the rails stays put: the static state is that
    # of the law the time loop uses
    r = simulate(VehicleParams(), WheelRailParams(creep_law=law), None, np.zeros(101), 0.01, V,
                 histories=True)
    assert r.status == "ok" and not r.derailed
    assert np.max(np.abs(r.histories["lateral"])) < 2e-6  # [m]
    assert np.max(np.abs(r.histories["Tx"])) < 5.0  # [N]


def test_at_the_flange_she_pushes_up_far_more_than_fastsim():
    # the wheel on its 65 deg flange face (e_w = 12 mm, the rail deflected 5.4 mm), the axle at
    # the tread's rolling spin 1/r_s: the creepages are the spin phi = -Omega sin(gamma) ~ -2 1/m
    # and the longitudinal 1 - r/r_s of the larger flange radius. SHE scales the linear
    # resultant, spin force included, to mu N, and its lateral share is ~0.46 mu N up the
    # flange; FASTSIM (tabulated) gives 0.13 mu N and Polach 0.29 mu N (measured): the spin
    # traction of a long narrow ellipse mostly cancels (docs/creep.md, pure-spin table)
    she = _flange_state("she", 0.012)
    assert she[W_SG] > np.sin(np.radians(60.0))  # on the flange face
    ratio = {}
    for law in LAWS:
        st = _flange_state(law, 0.012)
        assert st[W_SG] == pytest.approx(she[W_SG], abs=1e-3)  # the same contact point
        ratio[law] = abs(st[W_TY]) / (0.3 * st[W_FN])
    assert ratio["she"] > 0.4
    assert ratio["default"] < 0.5 * ratio["she"]
    assert ratio["polach"] < 0.75 * ratio["she"]


def test_a_law_needs_the_hertz_mechanics_and_a_known_name():
    with pytest.raises(ParameterError, match=r"^contact\.creep_law='nadal': valid laws are "):
        WheelRailParams(creep_law="nadal")
    with pytest.raises(ParameterError, match=r"contact\.creep_law='default': needs "
                                             r"contact_mechanics=hertz"):
        WheelRailParams(creep_law="default", contact_mechanics="constant")

"""Ensemble members (grid key ``members``): the ``member`` dim, its perturbations, its median."""

import math

import numpy as np
import pytest
import xarray as xr

from models.excitation import SineWaveParams, sine_wave
from models.params import ParameterError
from sweep.analysis.limits import differential_limits, member_median
from sweep.engine.run import run
from sweep.engine.store import open_result
from sweep.plan import PlanSettings
from sweep.schema import OK, SKIPPED
from sweep.studies.base import MEMBER_LATERAL_OFFSET, member_perturbation, phased_sine
from sweep.studies.coupled import STUDY as COUPLED
from sweep.studies.coupled import CoupledGrid
from sweep.studies.differential import STUDY as DIFFERENTIAL
from sweep.studies.differential import DifferentialGrid
from sweep.studies.vibration import STUDY as VIBRATION
from sweep.studies.vibration import VibrationGrid

# a tiny differential grid: A at 400 km/h, single kink, 5 angles (10 short cases per member)
GRID = ["preset=smoke", "study=differential", "cluster=sync", "analyze=false",
        "study.differential.speed_kmh=[400]", "study.differential.angle_mrad=[0,8,10,12,40]"]


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    root = tmp_path_factory.mktemp("ensemble")
    out = {}
    for name, extra in {"one": [], "three": ["study.differential.members=3"],
                        "again": ["study.differential.members=3"]}.items():
        assert run([*GRID, *extra, f"out={root / name}"], quiet=True) == 0
        out[name] = open_result(root / name / "differential.zarr").load()
    return out


def test_members_1_is_exactly_todays_cube():
    settings = PlanSettings(known_vehicles=None)
    for study, grid in ((VIBRATION, VibrationGrid(waves=[], sine_frequencies=[1.0])),
                        (DIFFERENTIAL, DifferentialGrid()), (COUPLED, CoupledGrid())):
        plan = study.plan(grid, settings)
        assert "member" not in plan.dims
        p3 = study.plan(type(grid)(**{**grid.__dict__, "members": 3}), settings)
        la = p3.dims.index("member")
        assert p3.dims[la + 1] == p3.line_dim  # just before the line dim
        assert p3.dims[:la] + p3.dims[la + 1:] == plan.dims
        assert p3.chunks[la] == 1 and p3.n_cases == 3 * plan.n_cases
        assert p3.batch_dim == plan.batch_dim


@pytest.mark.parametrize("bad", [0, 1001, -3])
def test_members_out_of_range_is_one_line(bad):
    with pytest.raises(ParameterError, match=r"study\.differential\.members"):
        DifferentialGrid(members=bad)


def test_perturbation_rule():
    assert member_perturbation("differential", 0) == member_perturbation("coupled", 0)
    assert member_perturbation("coupled", 0).lateral_offset == 0.0
    draws = [member_perturbation("coupled", k) for k in range(1, 200)]
    assert draws == [member_perturbation("coupled", k) for k in range(1, 200)]  # seeded
    assert draws[0] != member_perturbation("differential", 1)  # keyed by study
    assert all(0.0 <= d.phase < 2 * math.pi for d in draws)
    assert all(-1.0 <= d.kink_fraction < 1.0 for d in draws)
    assert all(abs(d.lateral_offset) <= MEMBER_LATERAL_OFFSET for d in draws)
    # spread over the whole ranges (not a constant)
    assert np.ptp([d.lateral_offset for d in draws]) > 1.5 * MEMBER_LATERAL_OFFSET
    assert np.ptp([d.phase for d in draws]) > 1.5 * math.pi


def test_phased_sine_keeps_envelope_and_equals_sine_at_phase_zero():
    for taper in ("linear", "cosine"):
        p = SineWaveParams(frequency=1.25, amplitude=2.0, taper=taper, lead=0.3, tail=1.0)
        _, acc = sine_wave(p)
        np.testing.assert_array_equal(phased_sine(p, 0.0), acc)
        shifted = phased_sine(p, 1.1)
        assert shifted.shape == acc.shape and not np.allclose(shifted, acc)
        # same envelope: acc^2 + (quarter-period-shifted carrier)^2 = (A e)^2
        quad = phased_sine(p, 1.1 + math.pi / 2)
        env = np.sqrt(shifted**2 + quad**2)
        ref = np.sqrt(acc**2 + phased_sine(p, math.pi / 2) ** 2)
        np.testing.assert_allclose(env, ref, atol=1e-12)


def test_ensemble_run_member0_median_and_reproducible(stores):
    one, three, again = stores["one"], stores["three"], stores["again"]
    assert "member" not in one.dims and three.sizes["member"] == 3
    m0 = three.isel(member=0)
    for name in one.data_vars:
        if name in ("wall_time", "model_version"):
            continue
        np.testing.assert_array_equal(m0[name].values, one[name].values, err_msg=name)
    for name in three.data_vars:  # a rerun gives the same store
        if name != "wall_time":
            np.testing.assert_array_equal(three[name].values, again[name].values, err_msg=name)
    assert int((three["status"] == OK).sum()) + int((three["status"] == SKIPPED).sum()) == 15
    # the members are different cases (kink shift and offset change the outcome)
    assert not np.array_equal(three["max_lateral"].isel(member=1).values,
                              three["max_lateral"].isel(member=0).values)
    lim = differential_limits(three)
    per = np.array([float(differential_limits(three.isel(member=k))["theta_lim"].item())
                    for k in range(3)])
    key = np.where(np.isfinite(per), per, np.inf)
    med = np.sort(key)[1]
    got = float(lim["theta_lim"].item())
    assert (got == med) if np.isfinite(med) else np.isnan(got)
    assert float(lim["theta_lim_q10"].item()) == np.sort(key)[0]
    assert lim.attrs["members"] == 3 and "member" not in lim.dims
    np.testing.assert_array_equal(differential_limits(again)["theta_lim"].values,
                                  lim["theta_lim"].values)


def _lines(limits_per_member: list[int], n_steps: int = 6) -> xr.Dataset:
    """A differential-like cube of one line per member with the given limit indices."""
    n = len(limits_per_member)
    der = np.zeros((1, 1, 1, n, n_steps), bool)
    for k, li in enumerate(limits_per_member):
        if li >= 0:
            der[0, 0, 0, k, li:] = True
    ds = xr.Dataset({"derailed": (("vehicle", "speed", "shape", "member", "angle"), der),
                     "status": (("vehicle", "speed", "shape", "member", "angle"),
                                np.full(der.shape, OK, np.uint8))},
                    coords={"vehicle": ["A"], "speed": [100.0], "shape": ["single"],
                            "member": np.arange(n), "angle": 0.002 * np.arange(n_steps)})
    ds.attrs["study"] = "differential"
    return ds


def test_median_member_censoring_and_quantiles():
    lim = differential_limits(_lines([3, -1, 1, 2, 4]))  # ranked: 1, 2, 3, 4, censored
    assert float(lim["theta_lim"].item()) == pytest.approx(0.006)  # member 0 (index 3)
    assert int(lim["median_member"].item()) == 0 and int(lim["limit_index"].item()) == 3
    assert float(lim["theta_lim_q10"].item()) == pytest.approx(0.002)  # rank 0
    assert np.isnan(float(lim["theta_lim_q90"].item()))  # rank 4: the censored member
    assert int(lim["censored_members"].item()) == 1 and not bool(lim["censored"].item())
    cen = differential_limits(_lines([-1, 2, -1]))  # the median member is censored
    assert bool(cen["censored"].item()) and np.isnan(float(cen["theta_lim"].item()))
    assert float(cen["theta_lim_q10"].item()) == pytest.approx(0.004)
    even = differential_limits(_lines([5, 1, 2, 4]))
    assert float(even["theta_lim"].item()) == pytest.approx(0.004)  # lower median of 4
    # member_median leaves the values of a member-free dataset's variables alone
    one = member_median(_lines([2, 3]).pipe(differential_limits).expand_dims(member=[0]),
                        "theta_lim")
    assert float(one["theta_lim"].item()) == pytest.approx(0.004)

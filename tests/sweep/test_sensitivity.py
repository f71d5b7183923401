"""The sensitivity study (issue 9 item 6): Morris plan, dispatch through the engine, analysis."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from models.params import ParameterError
from sweep.studies.sensitivity import SensitivityGrid, morris_plan

# a synthetic limit with a known ranking: body_cg_height moves it by up to 50 % (down with a
# higher CG), mu by up to 15 % (up with more friction)
H_RANGE, MU_RANGE = (1.5, 1.8), (0.21, 0.39)
SINE_NOMINAL, KINK_NOMINAL = 4.0, 22.0  # [m/s^2], [mrad]


def _factor(vehicle, wheel_rail) -> float:
    h = (vehicle.body_cg_height - H_RANGE[0]) / (H_RANGE[1] - H_RANGE[0])
    m = (wheel_rail.mu - MU_RANGE[0]) / (MU_RANGE[1] - MU_RANGE[0])
    return (1.5 - 0.5 * h) * (1.0 + 0.15 * m) / 1.3


def synthetic_simulate(vehicle, wheel_rail, structure, ground_acc, dt_input, speed, track=None,
                       *, dt=None, t_end=None, histories=False):
    """Derails when the sine amplitude or the kink angle passes the synthetic limit."""
    f = _factor(vehicle, wheel_rail)
    if track is None:
        derailed = float(np.max(np.abs(ground_acc))) > SINE_NOMINAL * f
    else:
        derailed = float(track.angle_mrad) > KINK_NOMINAL * f
    nan = math.nan
    return SimpleNamespace(derailed=derailed, t_derail=1.0 if derailed else nan, max_lateral=0.0,
                           max_lift=0.0, psa=nan, psa_rel=nan, psv=nan, psd=nan, si=nan, fs=nan,
                           teq_prime=nan, residual=0.0, status="ok", reason="")


def warmup():
    pass


def test_morris_plan_is_salibs_sample_for_the_seed():
    from SALib.sample import morris

    g = SensitivityGrid(num_trajectories=3, seed=5)
    x = morris_plan(g)
    ref = morris.sample(g.problem(), 3, num_levels=4, seed=5)
    assert x.shape == (3 * (len(g.parameters) + 1), len(g.parameters))
    np.testing.assert_array_equal(x, ref)
    # another seed gives another design; every value stays inside its range
    assert not np.array_equal(morris_plan(SensitivityGrid(num_trajectories=3, seed=6)), x)
    assert np.all((x >= np.array(g.lower)) & (x <= np.array(g.upper)))


def test_bad_grid_is_one_line():
    with pytest.raises(ParameterError, match="study.sensitivity.lower"):
        SensitivityGrid(parameters=["vehicle.body_cg_height"], lower=[1.5, 2.0], upper=[1.8])
    with pytest.raises(ParameterError, match="num_levels"):
        SensitivityGrid(num_levels=3)
    from sweep.engine.run import build

    with pytest.raises(ParameterError, match=r"contact\.mu range"):
        build(["study=sensitivity", "study.sensitivity.parameters=[contact.mu]",
               "study.sensitivity.lower=[0.2]", "study.sensitivity.upper=[1.5]"])


def test_tiny_run_through_the_engine_recovers_the_ranking(tmp_path, capsys):
    from sweep.analysis.limits import open_study
    from sweep.analysis.sensitivity import morris_indices
    from sweep.engine.run import run
    from sweep.report.sensitivity import tornado_figure

    args = ["study=sensitivity", "cluster=sync", "search=adaptive", "analyze=false",
            f"out={tmp_path}",
            "study.sensitivity.parameters=[vehicle.body_cg_height,contact.mu]",
            f"study.sensitivity.lower=[{H_RANGE[0]},{MU_RANGE[0]}]",
            f"study.sensitivity.upper=[{H_RANGE[1]},{MU_RANGE[1]}]",
            "study.sensitivity.num_trajectories=2", "study.sensitivity.sine_frequencies=[1.0]",
            f"study.sensitivity.sine_nominal_gal=[{SINE_NOMINAL * 100}]",
            f"study.sensitivity.kink_nominal_mrad={KINK_NOMINAL}", "study.sensitivity.steps=24"]
    assert run(args, quiet=True, model="test_sensitivity:synthetic_simulate") == 0
    ds = open_study(tmp_path / "sensitivity.zarr")
    assert dict(ds.sizes) == {"sample": 6, "target": 2, "step": 24}
    assert list(ds["target"].values) == ["sine-1Hz", "kink-260"]
    ind = morris_indices(ds, num_resamples=50)
    # every line found its limit inside the ladder, within one step of the synthetic one
    assert int(ind["n_censored_above"].sum()) == 0 and int(ind["n_censored_below"].sum()) == 0
    x = np.column_stack([ds["param_vehicle.body_cg_height"].values, ds["param_contact.mu"].values])
    f = np.array([_factor(SimpleNamespace(body_cg_height=h), SimpleNamespace(mu=m)) for h, m in x])
    ratio = float(ds["ladder_factor"][1] / ds["ladder_factor"][0])
    for t, nom in (("sine-1Hz", SINE_NOMINAL), ("kink-260", KINK_NOMINAL)):
        lim = ind["limit"].sel(target=t).values
        assert np.all((lim > nom * f) & (lim <= nom * f * ratio * (1 + 1e-9)))
        r = ind["rank"].sel(target=t)
        assert int(r.sel(parameter="vehicle.body_cg_height")) == 1
        assert int(r.sel(parameter="contact.mu")) == 2
        mu = ind["mu"].sel(target=t)
        assert float(mu.sel(parameter="vehicle.body_cg_height")) < 0 < float(
            mu.sel(parameter="contact.mu"))
        # the CG's elementary effect: 0.5 x nominal / 1.3 per range, x 2/3 (the Morris step)
        ee = nom * 0.5 / 1.3 * (1 + 0.15 * 0.5)
        assert float(ind["mu_star"].sel(target=t, parameter="vehicle.body_cg_height")) == \
            pytest.approx(ee, rel=0.3)
    assert tornado_figure(ind, tmp_path / "tornado.png").stat().st_size > 1000
    # a rerun resumes: nothing left to do
    capsys.readouterr()
    assert run(args, quiet=True, model="test_sensitivity:synthetic_simulate") == 0
    assert "0 cases in 0 batches to run" in capsys.readouterr().err

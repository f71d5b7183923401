"""Line structures (models.line) and the moving track field (models.track_field).

Models-only imports. What is checked:

* a pier is exactly the single-structure SDOF of models.structure (same kernel, same numbers);
* a rigid frame with alike ends translates like the SDOF of its whole mass and never rotates;
  its modes are feq and sqrt(3) feq, each with 5 % damping; a stiffer far end makes it rotate;
* two identical neighbours give theta_r = 0 at every instant;
* one structure displaced statically gives the expected rotations and the buffer shape of
  models.track (paper Fig. 3);
* the field kernel equals the exact NumPy sums and models.track to 1e-11 m;
* the coupled run on a static field equals the run on today's kinks, and a uniform moving field
  equals today's single-structure run;
* the reduced integration step (50 per period) is converged.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from models.excitation import synthetic_wave
from models.line import (
    GROUND_TYPES,
    LineModel,
    LineParams,
    LineStructure,
    frame_matrices,
    respond_line,
)
from models.params import ParameterError
from models.simulate import simulate
from models.structure import StructureParams, respond
from models.track import TrackParams, irregularity, kinks
from models.track_field import TrackField, evaluate, field_from_kinks, field_sample, kink_angles
from models.units import KMH_TO_M_S
from models.vehicle import VehicleParams
from models.wheel_rail import WheelRailParams

DT = 0.01


@pytest.fixture(scope="module")
def wave() -> np.ndarray:
    """A SYNTHETIC L2-type wave (spectrum II, G3), scaled down to a moderate 3 m/s^2 PGA."""
    acc = synthetic_wave("II", "G3", seed=0, dt=DT).acc
    return acc * (3.0 / np.abs(acc).max())


def _ground(wave: np.ndarray, ground: str = "G3") -> np.ndarray:
    ag = np.zeros((len(GROUND_TYPES), wave.size))
    ag[GROUND_TYPES.index(ground)] = wave
    return ag


def _emb(sid, start, length=50.0, joint=6.0):
    return LineStructure(id=sid, type="embankment", start=start, length=length, height=0.0,
                         ground="G3", joint=joint)


def _frame(sid, start, feq=2.0, khy=0.5, joint=6.0, feq_end=None):
    return LineStructure(id=sid, type="rigid_frame", start=start, length=24.0, height=8.0,
                         khy=khy, feq=feq, ground="G3", joint=joint, feq_end=feq_end)


def _chain(*middle, joint=6.0):
    """Embankment + structures (built from (kind, kwargs)) + embankment, joined by joints."""
    out = [_emb("E0", -50.0, joint=joint)]
    x = joint
    for kind, kw in middle:
        if kind == "frame":
            st = _frame(f"S{len(out)}", x, joint=joint, **kw)
        else:
            st = LineStructure(id=f"S{len(out)}", type="girder", start=x, height=10.0,
                               ground="G3", joint=joint, **kw)
        out.append(st)
        x = st.end + joint
    out.append(_emb("E1", x, joint=0.0))
    return out


def test_pier_is_the_single_structure_sdof(wave):
    model = LineModel(_chain(("girder", dict(length=90.0, span=30.0, khy=0.4, feq=1.5))))
    r = respond_line(model, _ground(wave), DT, scale=2.0)
    sp, _ = model.substeps(DT)
    for k, node in enumerate(model.pier_node):
        ref = respond(model.pier_params[k], 2.0 * wave, DT, substeps=int(sp[k]))
        np.testing.assert_array_equal(r.disp[node], ref.disp)
        np.testing.assert_array_equal(r.acc_abs[node], ref.acc_abs)
    # end piers carry half a span, interior piers a whole one: 36 t/m either way
    masses = [p.mass for p in model.pier_params]
    assert masses == pytest.approx([36e3 * 15, 36e3 * 30, 36e3 * 30, 36e3 * 15])
    assert np.abs(r.disp).max() > 0.005  # it did yield-level work (not a trivial zero test)


def test_frame_modes_and_damping():
    mass, k = 36e3 * 24.0, 36e3 * 12.0 * (2 * math.pi * 2.0) ** 2
    m, c, f = frame_matrices(mass, k, k, 0.05)
    assert f == pytest.approx([2.0, 2.0 * math.sqrt(3.0)], rel=1e-12)
    kk = np.diag([k, k])
    w2, phi = np.linalg.eig(np.linalg.solve(m, kk))
    for j in range(2):
        p = phi[:, j]
        zeta = (p @ c @ p) / (2.0 * math.sqrt(w2[j]) * (p @ m @ p))
        assert zeta == pytest.approx(0.05, rel=1e-10)
    assert m.sum() == pytest.approx(mass)


def test_symmetric_frame_translates_like_its_sdof_and_does_not_rotate(wave):
    model = LineModel(_chain(("frame", dict(feq=2.0, khy=0.4))))
    r = respond_line(model, _ground(wave), DT, scale=2.5)
    a, b = model.frame_node[0], model.frame_node[0] + 1
    np.testing.assert_allclose(r.disp[a], r.disp[b], rtol=0, atol=1e-15)
    sdof = StructureParams(feq=2.0, khy=0.4, mass_per_length=36e3, participating_length=24.0)
    _, sf = model.substeps(DT)
    ref = respond(sdof, 2.5 * wave, DT, substeps=int(sf[0]))
    peak = np.abs(ref.disp).max()
    assert peak > sdof.skeleton_points()[0]  # beyond yield: the hysteresis is exercised
    np.testing.assert_allclose(r.disp[a], ref.disp, rtol=0, atol=1e-9 * peak)


def test_stiffer_far_end_rotates_the_frame(wave):
    model = LineModel(_chain(("frame", dict(feq=2.0, feq_end=3.0))))
    r = respond_line(model, _ground(wave), DT)
    a = model.frame_node[0]
    rot = (r.disp[a + 1] - r.disp[a]) / 24.0
    assert np.abs(rot).max() > 1e-4  # [rad]
    assert np.abs(r.disp[a + 1]).max() < np.abs(r.disp[a]).max()


def test_two_identical_neighbours_give_no_rotation(wave):
    model = LineModel(_chain(("frame", {}), ("frame", {}),
                             ("girder", dict(length=60.0, span=30.0, khy=0.5, feq=2.0)),
                             ("girder", dict(length=60.0, span=30.0, khy=0.5, feq=2.0))))
    r = respond_line(model, _ground(wave), DT, scale=3.0)
    th = r.theta(model)
    frame_joint = [model.frame_node[0] + 1, model.frame_node[1]]  # RF1 end, RF2 start
    assert np.all(th[frame_joint] == 0.0)
    chain = np.flatnonzero(np.isin(model.node_owner, [3, 4]))[1:-1]  # inside the girder pair
    assert np.abs(th[chain]).max() < 1e-12  # end and interior piers carry different masses
    assert np.abs(th[chain[[0, -1]] + [-1, 1]]).max() > 1e-3  # their outer ends do rotate
    # against the embankment the rotation is real
    assert np.abs(th[1]).max() > 1e-3


def test_static_displacement_gives_the_expected_rotation_and_buffer():
    model = LineModel(_chain(("frame", {}), ("frame", {}), ("frame", {}), joint=8.0))
    x = model.node_x
    u = np.zeros(model.n_nodes)
    d = 0.02  # [m] the middle frame pushed sideways
    mid = model.frame_node[1]
    u[[mid, mid + 1]] = d
    th = kink_angles(x, u)
    expect = np.zeros_like(u)
    expect[[mid - 1, mid, mid + 1, mid + 2]] = [d / 8.0, -d / 8.0, -d / 8.0, d / 8.0]
    np.testing.assert_allclose(th, expect, rtol=0, atol=1e-16)
    fld = TrackField(x, np.array([u, u]), np.zeros((2, u.size)), dt=1.0,
                     beta=LineParams().beta)
    xs = np.linspace(x[mid - 1] - 5.0, x[mid + 2] + 5.0, 4001)
    y, s, yt = evaluate(fld, xs, 0.5)
    theta_mrad = d / 8.0 * 1e3
    p1 = TrackParams(shape="parallel", angle_mrad=theta_mrad, span=8.0, boundary_position=x[mid - 1])
    p2 = TrackParams(shape="parallel", angle_mrad=theta_mrad, span=8.0, boundary_position=x[mid + 1])
    y1, s1 = irregularity(p1, xs)
    y2, s2 = irregularity(p2, xs)
    np.testing.assert_allclose(y, y1 - y2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s, s1 - s2, rtol=0, atol=1e-15)
    assert np.all(yt == 0.0)
    # buffer: at the kink the offset is theta/(4 beta), on the frame it reaches d
    beta = LineParams().beta
    k = np.argmin(np.abs(xs - x[mid - 1]))
    assert y[k] == pytest.approx(d / 8.0 / (4.0 * beta), rel=1e-3)
    on = (xs > x[mid] + 3.0) & (xs < x[mid + 1] - 3.0)
    np.testing.assert_allclose(y[on], d, rtol=1e-6)


@pytest.mark.parametrize("shape", ["single", "parallel", "folding"])
def test_field_kernel_equals_models_track(shape):
    tp = TrackParams(shape=shape, angle_mrad=12.0, span=10.0, boundary_position=100.0)
    fld = field_from_kinks(kinks(tp), 3000.0, tp.beta)
    xs = np.linspace(80.0, 140.0, 6001)
    y, s = irregularity(tp, xs)
    ye, se, _ = evaluate(fld, xs, 0.0)
    np.testing.assert_allclose(ye, y, rtol=0, atol=1e-15)
    np.testing.assert_allclose(se, s, rtol=0, atol=1e-15)
    got = np.array([field_sample(v, 0.0, fld.x, fld.t0, fld.dt, fld.u, fld.v, fld.beta)
                    for v in xs])
    # the kernel drops kinks beyond 20/beta: |error| < theta e^-20 / (4 beta) = 2e-12 m
    np.testing.assert_allclose(got[:, 0], y, rtol=0, atol=3e-12)
    np.testing.assert_allclose(got[:, 1], s, rtol=0, atol=1e-11)


def test_field_kernel_in_time():
    """Node values interpolate linearly in time; the material velocity comes from v."""
    x = np.array([0.0, 10.0, 40.0])
    t = np.arange(5) * 0.1
    u = np.outer(np.sin(t), [0.0, 1.0, 0.5]) * 0.01
    v = np.outer(np.cos(t), [0.0, 1.0, 0.5]) * 0.01
    fld = TrackField(x, u, v, dt=0.1)
    for xx in (5.0, 10.0, 25.0, 60.0):
        for tt in (0.05, 0.23, 0.4, 0.7):
            ye, se, te = evaluate(fld, np.array([xx]), tt)
            yk, sk, tk = field_sample(xx, tt, fld.x, fld.t0, fld.dt, fld.u, fld.v, fld.beta)
            assert yk == pytest.approx(ye[0], abs=1e-14)
            assert sk == pytest.approx(se[0], abs=1e-14)
            assert tk == pytest.approx(te[0], abs=1e-14)
    # at 25 m, between the nodes and far from the kinks: the linear support
    w = 0.23 / 0.1 - 2
    uu = u[2] + w * (u[3] - u[2])
    yk, _, _ = field_sample(25.0, 0.23, fld.x, fld.t0, fld.dt, fld.u, fld.v, fld.beta)
    assert yk == pytest.approx(uu[1] + (uu[2] - uu[1]) * 15.0 / 30.0, abs=1e-13)


def test_track_field_rejects_bad_input():
    with pytest.raises(ParameterError, match="strictly increasing"):
        TrackField(np.array([0.0, 0.0]), np.zeros((2, 2)), np.zeros((2, 2)), dt=0.01)
    with pytest.raises(ParameterError, match="shapes"):
        TrackField(np.array([0.0, 1.0]), np.zeros((2, 3)), np.zeros((2, 3)), dt=0.01)
    with pytest.raises(ParameterError, match="dt="):
        TrackField(np.array([0.0, 1.0]), np.zeros((2, 2)), np.zeros((2, 2)), dt=0.0)


def test_static_field_run_equals_the_kink_run():
    """simulate on a static field = simulate on models.track's kinks (table error only).

    Kinks small enough that the flanges touch only lightly: with hard flange contact (10 mrad)
    the issue-9 contact (spin creep on the flange) amplifies the 5 um table difference into
    mm-size phase differences mid-run while the peaks still agree to 1e-4."""
    veh, wr = VehicleParams(), WheelRailParams()
    speed = 300.0 * KMH_TO_M_S
    ag = np.zeros(601)
    for shape, angle in (("single", 5.0), ("parallel", 4.0)):
        tp = TrackParams(shape=shape, angle_mrad=angle, span=10.0)
        a = simulate(veh, wr, None, ag, DT, speed, tp, t_end=6.0, histories=True)
        b = simulate(veh, wr, None, ag, DT, speed, field_from_kinks(kinks(tp), 1e4, tp.beta),
                     t_end=6.0, histories=True)
        assert not a.derailed and not b.derailed
        assert a.max_lateral > 2e-3  # the kink moved the car
        # the kink table interpolates with dx = 0.05 m (error ~ theta beta dx^2 / 16 = 5 um),
        # grown by the flange contact to < 40 um
        np.testing.assert_allclose(b.histories["lateral"], a.histories["lateral"], rtol=0,
                                   atol=5e-5)
        assert b.max_lateral == pytest.approx(a.max_lateral, rel=2e-3)


def test_uniform_moving_field_equals_the_single_structure_run():
    """A field that moves every node with one SDOF's top = simulate on that SDOF.

    The structure gets a huge mass so that the car's back-coupling (absent from the field) is
    negligible; the field holds its top displacement and velocity at the input rate. 1.0 m/s^2
    (8 mm sway, light flange contact): at 1.5 m/s^2 the issue-9 flange contact turns the
    field's interpolation error into momentary 4 % deviations at the flange impacts.
    """
    veh, wr = VehicleParams(), WheelRailParams()
    speed = 260.0 * KMH_TO_M_S
    t = np.arange(2001) * DT
    ag = 1.0 * np.sin(2 * np.pi * 1.0 * t) * np.minimum(t / 3.0, 1.0)
    sp = StructureParams(khy=0.3, feq=1.5, mass_per_length=1e9)
    a = simulate(veh, wr, sp, ag, DT, speed, histories=True)
    n_sub = int(round(DT / 5e-4))
    top = respond(sp, ag, DT, substeps=n_sub)
    u = np.stack([top.disp, top.disp], axis=1)
    v = np.stack([top.vel, top.vel], axis=1)
    ref = {"dt": DT, "acc_abs": top.acc_abs, "acc_rel": top.acc_rel, "vel": top.vel,
           "disp": top.disp}
    fld = TrackField(np.array([-100.0, 1e4]), u, v, dt=DT, reference=ref)
    b = simulate(veh, wr, None, ag, DT, speed, fld, histories=True)
    assert not a.derailed and not b.derailed
    assert a.max_lateral > 5e-3
    assert b.max_lateral == pytest.approx(a.max_lateral, rel=0.01)
    np.testing.assert_allclose(b.histories["lateral"], a.histories["lateral"], rtol=0,
                               atol=0.02 * a.max_lateral)
    for k in ("psa", "psd", "teq_prime"):
        assert getattr(b, k) == pytest.approx(getattr(a, k), rel=1e-3)


def test_reduced_step_is_converged(wave):
    sts = _chain(("frame", dict(feq=2.5, khy=0.4, feq_end=3.0)),
                 ("girder", dict(length=60.0, span=30.0, khy=0.35, feq=1.2)))
    coarse = respond_line(LineModel(sts, LineParams(steps_per_period=50)), _ground(wave), DT, 2.5)
    fine = respond_line(LineModel(sts, LineParams(steps_per_period=400)), _ground(wave), DT, 2.5)
    model = LineModel(sts)
    for name in ("disp", "acc_abs"):
        pc = np.abs(getattr(coarse, name)).max(axis=1)
        pf = np.abs(getattr(fine, name)).max(axis=1)
        moving = pf > 0
        np.testing.assert_allclose(pc[moving], pf[moving], rtol=0.005)
    tc = np.abs(coarse.theta(model)).max(axis=1)
    tf = np.abs(fine.theta(model)).max(axis=1)
    np.testing.assert_allclose(tc, tf, rtol=0.01, atol=1e-6)


def test_line_model_refuses_broken_chains():
    good = _chain(("frame", {}))
    with pytest.raises(ParameterError, match="must start and end on an embankment"):
        LineModel(good[1:])
    gap = [good[0], _frame("S1", 10.0), good[2]]
    with pytest.raises(ParameterError, match="gap"):
        LineModel(gap)
    with pytest.raises(ParameterError, match="type='bridge'"):
        LineStructure(id="X", type="bridge", khy=0.5, feq=1.0)
    with pytest.raises(ParameterError, match="whole number of spans"):
        LineStructure(id="X", type="girder", length=70.0, span=30.0, khy=0.5, feq=1.0)
    with pytest.raises(ParameterError, match="khmax=0.3"):
        LineStructure(id="X", khy=0.5, khmax=0.3, feq=1.0)


def test_external_force_deflects_piers_and_frames_statically():
    """A constant lateral force on the node DOFs settles at F/K1 (elastic, 5 % damping)."""
    sts = _chain(("frame", dict(feq=2.0, khy=3.0)),
                 ("girder", dict(length=60.0, span=30.0, khy=3.0, feq=2.0)))
    model = LineModel(sts)
    n_t = 3001
    fe = np.zeros((model.n_nodes, n_t))
    force = 1e5  # [N]
    fe[model.frame_node[0]] = force  # one end of the frame
    fe[model.pier_node[1]] = force  # the middle pier
    r = respond_line(model, np.zeros((len(GROUND_TYPES), n_t)), DT, 1.0, external_force=fe)
    p = model.pier_params[1]
    assert r.disp[model.pier_node[1], -1] == pytest.approx(force / p.k1, rel=1e-3)
    # the frame: K = diag(k, k) on (u_a, u_b), the force on u_a only
    k_end = 36e3 * 12.0 * (2 * math.pi * 2.0) ** 2
    a = model.frame_node[0]
    assert r.disp[a, -1] == pytest.approx(force / k_end, rel=1e-3)
    assert abs(r.disp[a + 1, -1]) < 1e-3 * force / k_end
    with pytest.raises(ParameterError, match="external_force has shape"):
        respond_line(model, np.zeros((len(GROUND_TYPES), n_t)), DT, 1.0,
                     external_force=np.zeros((2, 2)))


def test_the_derailment_position_is_the_derailing_wheelset_on_the_line():
    """x_derail = x_origin + x_wheelset[derail_wheelset] + V t_derail, and the chainage origin
    of a field moves only x_derail (the same run otherwise, bit for bit)."""
    from models.vehicle import vehicle_model

    veh, wr = VehicleParams(), WheelRailParams()
    speed = 300.0 * KMH_TO_M_S
    ag = np.zeros(601)
    tp = TrackParams(shape="single", angle_mrad=40.0, boundary_position=30.0)
    fld = field_from_kinks(kinks(tp), 1e4, tp.beta)
    a = simulate(veh, wr, None, ag, DT, speed, fld, t_end=6.0)
    assert a.derailed and a.derail_wheelset in (0.0, 1.0, 2.0, 3.0)
    xw = vehicle_model(veh, wr).x_wheelset
    assert a.x_derail == pytest.approx(xw[int(a.derail_wheelset)] + speed * a.t_derail, abs=1e-9)
    assert 30.0 - 5.0 < a.x_derail < 30.0 + 40.0  # at (just past) the kink
    shifted = TrackField(fld.x, fld.u, fld.v, dt=fld.dt, beta=fld.beta, x_origin=1234.5)
    b = simulate(veh, wr, None, ag, DT, speed, shifted, t_end=6.0)
    assert (b.t_derail, b.max_lateral, b.derail_wheelset) == (a.t_derail, a.max_lateral,
                                                              a.derail_wheelset)
    assert b.x_derail == pytest.approx(a.x_derail + 1234.5, abs=1e-9)
    # no derailment: both NaN
    c = simulate(veh, wr, None, ag, DT, speed, field_from_kinks(kinks(TrackParams(
        shape="single", angle_mrad=1.0)), 1e4, tp.beta), t_end=2.0)
    assert not c.derailed and math.isnan(c.x_derail) and math.isnan(c.derail_wheelset)
    with pytest.raises(ParameterError, match="x_origin"):
        TrackField(fld.x, fld.u, fld.v, dt=fld.dt, x_origin=math.nan)

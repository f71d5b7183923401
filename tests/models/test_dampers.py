"""Yaw and secondary lateral dampers as nonlinear Maxwell elements (issue 9, finding 3).

The element law (``models.vehicle.maxwell_step``) is checked on its own against closed forms:
the bilinear relief law with a rigid series spring, and the complex stiffness of the linear
Maxwell element ``k_s i w c / (k_s + i w c)`` with its series spring. In the car it must
reproduce the linear dashpots when the relief and the series spring are taken out, and cap the
yaw damper force at a kink. The regression locks of the default physics (Maxwell dampers since
issue 9) live here too; they hold on any CPU (issue 20, see the comment above them).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from models.excitation import SineWaveParams, sine_wave
from models.params import ParameterError
from models.simulate import simulate
from models.structure import StructureParams
from models.track import TrackParams
from models.units import KMH_TO_M_S
from models.vehicle import VehicleParams, maxwell_step, maxwell_table, vehicle_model
from models.wheel_rail import WheelRailParams

DT = 5e-4  # the kernel's default step [s]
C_YAW, C2_YAW, FR_YAW, KS_YAW = 200e3, 20e3, 3e3, 10e6  # A's yaw damper with the maxwell defaults
STIFF = StructureParams(khy="linear", feq=10.0)
V260 = 260.0 * KMH_TO_M_S


def _drive(ks: float, c: float, fr: float, c2: float, stroke: np.ndarray, dt: float = DT) -> np.ndarray:
    """Force history [N] of one element driven by a stroke history [m] sampled at ``dt``."""
    p = maxwell_table(np.array([[ks, c, fr, c2]]), dt)
    st = np.zeros((1, 3))
    out = np.empty(stroke.size)
    for i in range(stroke.size):
        out[i] = maxwell_step(p, st, 0, stroke[i], 1.0 / dt)
    return out


def _relief_law(v, c, fr, c2):
    v_r = fr / c
    return np.where(np.abs(v) <= v_r, c * v, np.sign(v) * (fr + c2 * (np.abs(v) - v_r)))


def _complex_stiffness(freq: float, ks: float, c: float, amp: float = 1e-3) -> complex:
    """Steady-state K* = F/d [N/m] of the element under d = amp sin(w t), fitted on 5 cycles."""
    w = 2.0 * np.pi * freq
    t = np.arange(int(round(20.0 / freq / DT))) * DT
    f = _drive(ks, c, 1e12, c, amp * np.sin(w * t))  # relief far away: the linear element
    m = t > t[-1] - 5.0 / freq
    a, b = np.linalg.lstsq(np.column_stack([np.sin(w * t[m]), np.cos(w * t[m])]), f[m], rcond=None)[0]
    return complex(a, b) / amp


def test_relief_caps_the_force_beyond_the_relief_velocity():
    # rigid series spring: the element is the bare dashpot, F = law(v) at the step's mean rate
    f_hz, v_max = 1.0, 10.0 * FR_YAW / C_YAW  # stroke rate up to 10 x the relief velocity
    w = 2.0 * np.pi * f_hz
    t = np.arange(int(2.0 / f_hz / DT)) * DT
    d = v_max / w * np.sin(w * t)
    f = _drive(1e10, C_YAW, FR_YAW, C2_YAW, d)
    v_mid = v_max * np.cos(w * (t - 0.5 * DT))  # (d_n - d_n-1) / dt is the rate at mid-step
    expect = _relief_law(v_mid, C_YAW, FR_YAW, C2_YAW)
    assert np.max(np.abs(f[1:] - expect[1:])) < 0.01 * FR_YAW
    # beyond the relief the force stays near F_r: at 10 v_r at most F_r + c2 * 9 v_r, not c v_max
    cap = FR_YAW + C2_YAW * (v_max - FR_YAW / C_YAW)
    assert np.max(np.abs(f)) == pytest.approx(cap, rel=1e-3)
    assert cap < 0.2 * C_YAW * v_max
    f, v_mid = f[1:], v_mid[1:]  # the first sample only sets the initial stroke
    fast = np.abs(v_mid) > 2.0 * FR_YAW / C_YAW
    assert np.all(np.abs(f[fast]) >= FR_YAW) and np.all(np.abs(f[fast]) <= cap * 1.001)
    # below the relief it is the linear dashpot
    slow = np.abs(v_mid) < 0.5 * FR_YAW / C_YAW
    assert np.allclose(f[slow], C_YAW * v_mid[slow], rtol=0.0, atol=0.005 * FR_YAW)


def test_relief_with_the_series_spring_and_a_stiff_spring_stays_bounded():
    # the exact exponential update is stable for any k_s and slope: no ringing with k_s = 1e12
    d = 0.02 * np.sin(2.0 * np.pi * 2.0 * np.arange(4000) * DT)
    for ks in (KS_YAW, 1e12):
        f = _drive(ks, C_YAW, FR_YAW, 10.0, d)  # c2 = 10 N s/m: nearly a friction element
        assert np.all(np.isfinite(f))
        assert np.max(np.abs(f)) <= FR_YAW + 10.0 * 0.26 + 1e-6
    # with the series spring the force at reversal lags: the spring unloads first
    f = _drive(KS_YAW, C_YAW, FR_YAW, C2_YAW, d)
    i_rev = 250  # stroke maximum at t = 0.125 s (2 Hz), stroke rate 0
    assert f[i_rev] > 0.5 * FR_YAW  # the spring still holds the dashpot's force
    assert abs(_drive(1e10, C_YAW, FR_YAW, C2_YAW, d)[i_rev]) < 0.1 * FR_YAW  # a bare dashpot does not


@pytest.mark.parametrize("freq", [0.5, 2.0, 8.0, 30.0, 80.0])
def test_linear_maxwell_element_matches_its_complex_stiffness(freq):
    w = 2.0 * np.pi * freq
    analytic = KS_YAW * 1j * w * C_YAW / (KS_YAW + 1j * w * C_YAW)
    assert abs(_complex_stiffness(freq, KS_YAW, C_YAW) / analytic - 1.0) < 1e-3


def test_series_spring_takes_the_stroke_at_high_frequency():
    # corner frequency k_s / (2 pi c) = 8 Hz: a dashpot below, the spring above
    low, high = _complex_stiffness(0.2, KS_YAW, C_YAW), _complex_stiffness(80.0, KS_YAW, C_YAW)
    assert abs(low) == pytest.approx(C_YAW * 2.0 * np.pi * 0.2, rel=0.01)
    assert np.degrees(np.angle(low)) > 88.0  # force in phase with the stroke rate
    assert abs(high) == pytest.approx(KS_YAW, rel=0.01)
    assert np.degrees(np.angle(high)) < 6.0  # force lags the dashpot's by > 84 deg


def test_maxwell_default_removes_the_dashpots_from_c():
    wr = WheelRailParams()
    assert VehicleParams().damper_model == "maxwell"  # the default since issue 9
    a = VehicleParams(damper_model="linear")
    assert vehicle_model(a, wr).dampers is None
    mx = vehicle_model(dataclasses.replace(a, damper_model="maxwell"), wr)
    lin = vehicle_model(a, wr)
    assert mx.dampers.names == ("lateral0", "yaw0L", "yaw0R", "lateral1", "yaw1L", "yaw1R")
    # the Maxwell rows are exactly the dashpot rows that left C
    back = np.zeros_like(lin.C)
    for s in range(len(mx.dampers.names)):
        g = np.zeros(lin.C.shape[0])
        ok = mx.dampers.idx[s] >= 0
        g[mx.dampers.idx[s][ok]] = mx.dampers.coef[s][ok]
        back += mx.dampers.par[s, 1] * np.outer(g, g)
    assert np.allclose(mx.C + back, lin.C, rtol=0.0, atol=1e-9 * np.abs(lin.C).max())
    assert np.array_equal(mx.K, lin.K) and np.array_equal(mx.stop_par, lin.stop_par)
    assert mx.dampers.par[1].tolist() == [KS_YAW, C_YAW, FR_YAW, C2_YAW]


# -- regression locks of the default physics that hold on any CPU (issue 20) ---------------------
# A near-limit derailing run is chaotic: a last-bit difference (another maths-library code path,
# another Numba/LLVM version) moves its derailment by tens of steps, so a bit-for-bit lock of one
# tests the machine, not the model (the lock before issue 20, 8921 steps at 4.5 m/s^2 bit for
# bit, failed on AMD EPYC with 8922; it is in git history). These lock a run far from the limit
# instead, at a tolerance its round-off growth justifies (measured by the next test), and a
# derailment far above the limit by its outcome and time.
#
# Measured on AMD EPYC (znver3), numba 0.68.1, with the `default` creep law (issue 16): glibc's
# non-FMA maths variants (GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-AVX512F) move the
# lock run's histories by 6e-7 of their scale; speed x (1 +- 1e-12) moves them by up to 9e-7
# (5e-6 with the non-FMA maths); the scalars move by < 3e-9. (With the SHE law all of these were
# ~1e-8: the table law's secant rail solve changes its iteration count under round-off.)
# LOCK_RTOL = 1e-4 is 20x the largest of those, and below what a model change moves (>= 1e-3).
# Regenerate: ``python tests/models/test_dampers.py``.
LOCK_RTOL = 1e-4
LOCK_SAMPLES = (100, 200, 300, 400, 500, 600, 700)  # history rows (every 0.01 s)
LOCK = {  # A, 260 km/h, stiff structure, 2 Hz tapered sine at 4.0 m/s^2 (limit 6.375): safe
    "n_steps": 15000,
    "max_lateral": 0.008519627551580627,
    "max_lift": 0.00017652696997560627,
    "psa": 4.201281420878151,
    "body_y": (0.008279610754962106, 0.016446914080875345, 0.010074368098412972, 0.010569338561599499,
              0.0033078849278975492, 0.00031639019233089166, 5.3272350241393126e-05),
    "body_roll": (0.001001164921020589, 0.007575137057070887, 0.003471197728492059, 0.004537174879591321,
                 0.0011807250744597742, 0.000990650266528885, -0.00045498183271355775),
}
DERAIL_LOCK = (8.0, 2.62, 0.05)  # 2 Hz at 8 m/s^2 (1.25 x the limit): derails at 2.62 +- 0.05 s


def _lock_run(amplitude: float = 4.0, speed_factor: float = 1.0, freq: float = 2.0):
    _, ag = sine_wave(SineWaveParams(frequency=freq, amplitude=amplitude, dt=0.01))
    return simulate(VehicleParams(), WheelRailParams(), STIFF, ag, 0.01, V260 * speed_factor,
                    histories=True)


def _fingerprint(r) -> dict:
    h = r.histories
    return {"n_steps": r.n_steps, "max_lateral": r.max_lateral, "max_lift": r.max_lift,
            "psa": float(r.psa),
            **{k: tuple(float(h[k][i]) for i in LOCK_SAMPLES) for k in ("body_y", "body_roll")}}


def _assert_fingerprint(got: dict, want: dict, rtol: float) -> None:
    assert got["n_steps"] == want["n_steps"]
    for k in ("max_lateral", "max_lift", "psa"):
        assert got[k] == pytest.approx(want[k], rel=rtol), k
    for k in ("body_y", "body_roll"):
        scale = max(abs(v) for v in want[k])
        np.testing.assert_allclose(got[k], want[k], rtol=0, atol=rtol * scale, err_msg=k)


def test_regression_default_path_safe_run():
    """Regression lock (not validation) of the default physics since issue 16 (the `default`
    creep law on issue 9's axle spin balance, spin creep, rolled tables, Maxwell dampers,
    sec_lat_k 2 MN/m). If the default physics changes
    on purpose, update it together with the locks of test_regression_vehicle_limits.py."""
    r = _lock_run()
    assert r.status == "ok" and not r.derailed
    _assert_fingerprint(_fingerprint(r), LOCK, LOCK_RTOL)


def test_the_lock_run_is_not_chaotic():
    # what justifies LOCK_RTOL: a 1e-12 change of the speed (a round-off-sized input error) moves
    # the lock run's fingerprint by < 1e-6 (5e-6 with non-FMA maths), so round-off of any CPU
    # stays well inside 1e-4
    base = _fingerprint(_lock_run())
    for f in (1.0 + 1e-12, 1.0 - 1e-12):
        _assert_fingerprint(_fingerprint(_lock_run(speed_factor=f)), base, 2e-5)


def test_regression_default_path_derails_far_above_the_limit():
    amp, t_lock, tol = DERAIL_LOCK
    r = _lock_run(amplitude=amp)
    assert r.status == "ok" and r.derailed
    assert r.max_lateral >= 0.07  # the derailment criterion, |u| >= 70 mm
    assert abs(r.t_derail - t_lock) <= tol  # tol = 1/5 of the 2 Hz half-period


def test_maxwell_without_relief_and_with_a_rigid_spring_is_the_linear_dashpot():
    # relief 1 MN and k_s = 1e10 N/m: the Maxwell path must give the dashpots' response (it uses
    # the step's mean stroke rate instead of the velocity predictor, so not bit for bit). On the
    # non-chaotic lock run (2 Hz, 4 m/s^2) the two differ by 0.18 % (body_y) and 0.29 %
    # (body_roll) of their scale, on the host target and with the generic target and non-FMA
    # maths alike. (Issue 20: the 1 Hz, 3 m/s^2 run used before differs by 0.79-0.87 %, and on
    # one generic-target run by 1.19 %, of the 1 % tolerance: too close to round-off-driven
    # flange events.)
    a = VehicleParams(damper_model="linear")
    rigid = dataclasses.replace(a, damper_model="maxwell", yaw_damper_relief_force=1e6,
                                lateral_damper_relief_force=1e6, yaw_damper_series_k=1e10,
                                lateral_damper_series_k=1e10)
    _, ag = sine_wave(SineWaveParams(frequency=2.0, amplitude=4.0, dt=0.01))
    r_lin = simulate(a, WheelRailParams(), STIFF, ag, 0.01, V260, histories=True)
    r_mx = simulate(rigid, WheelRailParams(), STIFF, ag, 0.01, V260, histories=True)
    assert not r_lin.derailed and not r_mx.derailed
    for key in ("body_y", "body_roll"):
        x, y = r_lin.histories[key], r_mx.histories[key]
        assert np.max(np.abs(x - y)) < 0.01 * np.max(np.abs(x)), key
    assert r_mx.max_lateral == pytest.approx(r_lin.max_lateral, rel=0.01)
    assert "damper_force" not in r_lin.histories
    assert r_mx.histories["damper_force"].shape == (ag.size, 6)


def test_relief_caps_the_yaw_damper_force_at_a_kink():
    # A over a 20 mrad kink at 260 km/h: without relief the yaw dampers push ~90 kN (issue 9
    # physics; 160-320 kN with the pre-issue-9 fixed-spin creep); with the relief law they stay
    # at F_r + c2 (v - v_r), a fraction of that
    a = VehicleParams()
    no_relief = dataclasses.replace(a, damper_model="maxwell", yaw_damper_relief_force=1e6,
                                    lateral_damper_relief_force=1e6)
    relief = dataclasses.replace(a, damper_model="maxwell")
    tp = TrackParams(shape="single", angle_mrad=20.0, boundary_position=15.0)
    n = int(115.0 / V260 / 0.01) + 1
    peaks = []
    for v in (no_relief, relief):
        r = simulate(v, WheelRailParams(), None, np.zeros(n), 0.01, V260, tp, histories=True)
        peaks.append(np.nanmax(np.abs(r.histories["damper_force"][:, [1, 2, 4, 5]])))
    assert peaks[0] > 50e3
    assert peaks[1] < 0.3 * peaks[0]


def test_bad_damper_options_raise_one_line():
    msg = r"^vehicle\.damper_model='viscous': must be one of linear, maxwell$"
    with pytest.raises(ParameterError, match=msg):
        VehicleParams(damper_model="viscous")
    with pytest.raises(ParameterError, match=r"vehicle\.yaw_damper_c2=300000\.0: N\*s/m must not exceed"):
        VehicleParams(damper_model="maxwell", yaw_damper_c2=300e3)
    with pytest.raises(ParameterError, match=r"vehicle\.lateral_damper_relief_force=0\.0 N is out of range"):
        VehicleParams(lateral_damper_relief_force=0.0)


if __name__ == "__main__":  # print the lock values after a deliberate physics change
    fp = _fingerprint(_lock_run())
    print(fp)
    r = _lock_run(amplitude=DERAIL_LOCK[0])
    print("derails", r.derailed, "at", r.t_derail, "s")

"""Generated input motions: tapered sine waves and synthetic design-type waves."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.signal import find_peaks

from models.excitation import (
    GROUNDS,
    L2_ENVELOPES,
    L2_SPECTRA,
    MATCH_BAND,
    MATCH_DAMPING,
    MATCH_TOLERANCE,
    SPECTRA,
    SineWaveParams,
    jennings_envelope,
    main_phase_window,
    sine_record,
    sine_wave,
    synthetic_wave,
    target_spectrum,
)
from models.indices import response_spectrum
from models.params import ParameterError

BUILT_IN = [(sp, g) for sp in ("I", "II") for g in ("G1", "G3", "G5")]


# =============================================================================================
# sine
# =============================================================================================
def test_sine_defaults_documented():
    p = SineWaveParams()
    assert (p.front_cycles, p.main_cycles, p.rear_cycles) == (3, 5, 3)
    assert (p.taper, p.dt, p.lead, p.tail) == ("linear", 0.005, 0.0, 2.0)


def test_sine_duration_sampling_and_quiet_parts():
    p = SineWaveParams(frequency=0.8, amplitude=2.0, lead=1.0, tail=3.0, dt=0.01)
    t, a = sine_wave(p)
    assert t.dtype == np.float64 and a.dtype == np.float64
    assert t[0] == 0.0
    np.testing.assert_allclose(np.diff(t), 0.01)
    assert t[-1] == pytest.approx(1.0 + 11 / 0.8 + 3.0, abs=0.01)
    assert p.duration == pytest.approx(1.0 + 11 / 0.8 + 3.0)
    assert np.all(a[t < 1.0] == 0.0)
    assert np.all(a[t > 1.0 + 11 / 0.8 + 1e-9] == 0.0)


@pytest.mark.parametrize("taper", ["linear", "cosine"])
def test_sine_amplitude_and_buffer_taper(taper):
    f, amp = 1.25, 3.0
    p = SineWaveParams(frequency=f, amplitude=amp, taper=taper, dt=0.002, lead=0.5)
    t, a = sine_wave(p)
    s = t - p.lead
    carrier = np.sin(2 * np.pi * f * s)
    t0, t1 = main_phase_window(p)
    assert (t0, t1) == pytest.approx((0.5 + 3 / f, 0.5 + 8 / f))
    main = (t >= t0) & (t <= t1)
    # full amplitude reached in the main part and never exceeded
    assert np.max(np.abs(a[main])) == pytest.approx(amp, rel=1e-4)
    assert np.max(np.abs(a)) <= amp * (1 + 1e-12)
    assert np.max(np.abs(a[t < t0 - 0.25 / f])) < amp
    # recovered envelope a / (amp·sin) where the carrier is well away from zero
    ok = np.abs(carrier) > 0.3
    env = np.where(ok, a / (amp * np.where(ok, carrier, 1.0)), np.nan)
    x_front = np.clip(s / (3 / f), 0, 1)
    x_rear = np.clip((11 / f - s) / (3 / f), 0, 1)
    ramp = (lambda x: x) if taper == "linear" else (lambda x: 0.5 - 0.5 * np.cos(np.pi * x))
    front = ok & (s >= 0) & (s < 3 / f)
    rear = ok & (s > 8 / f) & (s <= 11 / f)
    np.testing.assert_allclose(env[front], ramp(x_front[front]), atol=1e-9)
    np.testing.assert_allclose(env[rear], ramp(x_rear[rear]), atol=1e-9)
    np.testing.assert_allclose(env[ok & main], 1.0, atol=1e-9)


def test_sine_cycle_count():
    p = SineWaveParams(frequency=2.0, amplitude=1.0, front_cycles=2, main_cycles=7, rear_cycles=4, dt=0.001)
    _, a = sine_wave(p)
    peaks, _ = find_peaks(a, height=1e-6)
    troughs, _ = find_peaks(-a, height=1e-6)
    assert len(peaks) == len(troughs) == 13


@pytest.mark.parametrize("f", [0.5, 1.3, 2.0])
def test_sine_exact_frequency_fft_peak(f):
    p = SineWaveParams(frequency=f, amplitude=1.0, dt=0.005, tail=0.0)
    _, a = sine_wave(p)
    nfft = 1 << 21  # df = 1e-4 Hz
    spec = np.abs(np.fft.rfft(a, nfft))
    freqs = np.fft.rfftfreq(nfft, p.dt)
    assert freqs[np.argmax(spec)] == pytest.approx(f, abs=2e-3)


@pytest.mark.parametrize("taper, d_max", [("linear", 0.01), ("cosine", 2.0)])
def test_sine_buffers_leave_no_ground_drift(taper, d_max):
    # physics: symmetric buffers starting at phase 0 bring the ground velocity back to rest.
    # With the linear taper over whole cycles the residual displacement vanishes too; the
    # cosine taper leaves a residual of order A/ω² (1.44 A/ω² for 3 buffer cycles).
    f, amp = 1.0, 2.0
    w = 2 * np.pi * f
    p = SineWaveParams(frequency=f, amplitude=amp, taper=taper, dt=0.001, tail=1.0)
    _, a = sine_wave(p)
    v = cumulative_trapezoid(a, dx=p.dt, initial=0.0)
    d = cumulative_trapezoid(v, dx=p.dt, initial=0.0)
    assert abs(v[-1]) < 1e-4 * amp / w
    assert abs(d[-1]) < d_max * amp / w**2
    assert np.max(np.abs(d)) < (d_max + 1.1) * amp / w**2
    # without buffers, a sine starting at phase 0 drifts by A/ω per second: the test can fail
    raw = SineWaveParams(
        frequency=f, amplitude=amp, front_cycles=0, rear_cycles=0, main_cycles=11, dt=0.001, tail=1.0
    )
    _, a0 = sine_wave(raw)
    d0 = cumulative_trapezoid(cumulative_trapezoid(a0, dx=0.001, initial=0), dx=0.001)
    assert abs(d0[-1]) > 50 * amp / w**2


def test_sine_record_is_synthetic():
    p = SineWaveParams(frequency=1.5, amplitude=2.5)
    rec = sine_record(p)
    assert rec.synthetic and rec.meta["kind"] == "sine"
    assert rec.pga == pytest.approx(2.5, rel=1e-3)
    assert rec.dt == p.dt


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"frequency": 25.0}, "wave.frequency"),
        ({"amplitude": -1.0}, "wave.amplitude"),
        ({"taper": "hann"}, "wave.taper"),
        ({"frequency": 15.0, "dt": 0.01}, "wave.dt"),
        ({"main_cycles": 0}, "wave.main_cycles"),
        ({"dt": 0.0}, "wave.dt"),
    ],
)
def test_sine_params_errors_are_one_line(kwargs, key):
    with pytest.raises(ParameterError) as err:
        SineWaveParams(**kwargs)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(key)


# =============================================================================================
# target spectra and envelope
# =============================================================================================
def test_target_spectra_shape():
    for (sp, g), shape in L2_SPECTRA.items():
        eps = 1e-9
        for tc in (shape.tb, shape.tc, shape.td):  # continuous at every corner
            lo, hi = target_spectrum(sp, g, np.array([tc - eps, tc + eps]))
            assert lo == pytest.approx(hi, rel=1e-6)
        assert target_spectrum(sp, g, np.array([0.0]))[0] == pytest.approx(shape.pga)
        t = np.array([shape.tc * 1.1, shape.tc * 1.2])  # constant velocity: Sa·T const
        sa = target_spectrum(sp, g, t)
        assert sa[0] * t[0] == pytest.approx(sa[1] * t[1])
        t = np.array([shape.td * 1.5, shape.td * 2.0])  # constant displacement: Sa·T² const
        sa = target_spectrum(sp, g, t)
        assert sa[0] * t[0] ** 2 == pytest.approx(sa[1] * t[1] ** 2)
    # spectrum II (inland near-field) has the higher plateau, spectrum I the longer corners
    for g in GROUNDS:
        assert L2_SPECTRA[("II", g)].sa_plateau > L2_SPECTRA[("I", g)].sa_plateau
        assert L2_SPECTRA[("I", g)].tc > L2_SPECTRA[("II", g)].tc
    with pytest.raises(ParameterError) as err:
        target_spectrum("III", "G1", np.array([1.0]))
    assert "\n" not in str(err.value) and "I, II" in str(err.value)
    with pytest.raises(ParameterError):
        target_spectrum("I", "G9", np.array([1.0]))


def test_jennings_envelope():
    t = np.linspace(0, 30, 3001)
    e = jennings_envelope(t, 2.0, 10.0, 30.0, floor=0.05)
    assert e[0] == 0.0 and e[100] == pytest.approx(0.25)  # (1/2)² at t = 1 s
    assert np.all(e[(t >= 2) & (t <= 10)] == 1.0)
    assert e[-1] == pytest.approx(0.05)
    assert np.all(np.diff(e[t > 10]) < 0)


# =============================================================================================
# synthetic design-type waves
# =============================================================================================
@pytest.fixture(scope="module")
def waves():
    return {key: synthetic_wave(*key, seed=0) for key in BUILT_IN}


def test_synthetic_deterministic_per_seed():
    a = synthetic_wave("II", "G3", seed=7)
    b = synthetic_wave("II", "G3", seed=7)
    c = synthetic_wave("II", "G3", seed=8)
    np.testing.assert_array_equal(a.acc, b.acc)
    assert not np.allclose(a.acc, c.acc)


@pytest.mark.parametrize("key", BUILT_IN)
def test_synthetic_matches_target(waves, key):
    rec = waves[key]
    periods = np.geomspace(MATCH_BAND[0], MATCH_BAND[1], 57)  # not the matching grid
    sa = response_spectrum(rec.acc, rec.dt, periods, MATCH_DAMPING)[2]
    err = np.abs(sa / target_spectrum(*key, periods) - 1.0)
    assert err.max() <= MATCH_TOLERANCE
    assert rec.meta["match_error"] <= MATCH_TOLERANCE
    assert abs(np.mean(sa / target_spectrum(*key, periods) - 1.0)) < 0.03  # no overall bias


def test_synthetic_spectrum_independent_library(waves):
    # pyrotd (frequency-domain, pseudo-acceleration) as an independent check; PSA ≈ Sa at h=5 %
    pyrotd = pytest.importorskip("pyrotd")
    periods = np.geomspace(0.15, 3.0, 15)
    for key, rec in waves.items():
        padded = np.concatenate([rec.acc, np.zeros(int(10 / rec.dt))])
        res = pyrotd.calc_spec_accels(rec.dt, padded / 9.80665, 1 / periods, 0.05, osc_type="psa")
        psa = np.asarray(res.spec_accel) * 9.80665
        assert np.abs(psa / target_spectrum(*key, periods) - 1).max() < MATCH_TOLERANCE + 0.05


@pytest.mark.parametrize("key", BUILT_IN)
def test_synthetic_labels_duration_pga_baseline(waves, key):
    rec = waves[key]
    sp, g = key
    assert rec.synthetic
    assert rec.name == f"synthetic-L2-sp{sp}-{g}"
    assert "SYNTHETIC" in rec.meta["label"] and "not an official" in rec.meta["label"]
    assert rec.meta["seed"] == 0
    assert rec.duration == pytest.approx(L2_ENVELOPES[sp][2], abs=rec.dt)
    shape = L2_SPECTRA[key]
    assert 0.7 * shape.pga < rec.pga < 1.5 * shape.pga
    # baseline: ground back at rest, no displacement drift
    v = cumulative_trapezoid(rec.acc, dx=rec.dt, initial=0.0)
    d = cumulative_trapezoid(v, dx=rec.dt, initial=0.0)
    assert abs(v[-1]) < 0.01 * np.max(np.abs(v))
    assert abs(d[-1]) < 0.02 * np.max(np.abs(d))
    assert np.max(np.abs(d)) < 1.0  # [m]
    assert rec.acc[0] == 0.0 and abs(rec.acc[-1]) < 1e-3 * rec.pga


def test_synthetic_spectrum_types_differ(waves):
    for g in ("G1", "G3", "G5"):
        one, two = waves[("I", g)], waves[("II", g)]
        assert two.pga > one.pga  # inland near-field: higher peak
        assert one.duration > 2 * two.duration  # inter-plate: long duration
        # strong-motion (5–95 % Arias) duration
        for rec, lo, hi in ((one, 25.0, 60.0), (two, 5.0, 20.0)):
            arias = np.cumsum(rec.acc**2)
            arias /= arias[-1]
            d595 = (np.searchsorted(arias, 0.95) - np.searchsorted(arias, 0.05)) * rec.dt
            assert lo < d595 < hi


def test_synthetic_bad_inputs():
    for args, key in ((("III", "G1"), "wave.spectrum"), (("I", "G0"), "wave.ground")):
        with pytest.raises(ParameterError) as err:
            synthetic_wave(*args)
        assert "\n" not in str(err.value) and str(err.value).startswith(key)
    with pytest.raises(ParameterError) as err:
        synthetic_wave("I", "G1", dt=0.05)
    assert str(err.value).startswith("wave.dt")
    assert set(SPECTRA) == {"I", "II"}

"""Input motions generated in code: tapered sine waves and synthetic design-type waves.

Sine waves (paper [R1] §2, Fig. 4)
    A sine of frequency ``f`` whose amplitude ramps up over ``front_cycles`` buffer cycles, stays
    at full amplitude for ``main_cycles`` and ramps down over ``rear_cycles``, with quiet time
    before (``lead``) and after (``tail``). The paper shows sine inputs "with front and rear
    buffer waves" (0.5–2.0 Hz, 0–2000 gal) but does not publish the cycle counts; the defaults
    (3 + 5 + 3 cycles, linear taper) are our choice and are stated in :class:`SineWaveParams`.
    Starting at phase 0 with symmetric buffers makes the ground velocity return to zero at the end
    of the wave; with the default linear taper over whole cycles the final ground displacement is
    zero as well (the cosine taper leaves a residual of order A/ω², about 1.4 A/ω² for 3 buffer
    cycles), whereas an untapered sine starting at phase 0 drifts by A/ω per second.

Synthetic design-type waves — APPROXIMATE and SYNTHETIC, never official design waves
    The paper uses the 6 L2 design waves of the Japanese railway seismic design standard
    (RTRI, Design Standards for Railway Structures and Commentary (Seismic Design), 2012 [R26]:
    spectrum I = inter-plate/subduction type, spectrum II = inland near-field type, for several
    ground classes). Those waves and their spectra are not public in numeric form, so
    :data:`L2_SPECTRA` defines *approximate* target spectra with the general shape shown in the
    standard's figures — an acceleration plateau at short period, a constant-velocity (1/T) and a
    constant-displacement (1/T²) branch, corner periods lengthening and the plateau lowering on
    softer ground — with numbers chosen by us. :func:`synthetic_wave` generates a seeded wave
    matched to one of them: random phases, a Jennings-type envelope (Jennings, Housner & Tsai
    1968 [R22]: quadratic build-up, plateau, exponential decay), iterative frequency-domain spectral
    matching (SIMQKE-style on the stationary amplitudes, then on the enveloped wave itself), and
    a baseline correction (end tapers, a 0.05–0.1 Hz cosine high-pass and two envelope-shaped
    correction terms that make the final ground velocity and displacement zero).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.indices import response_spectrum
from models.params import ParameterError, Validated, quantity
from models.records import Record

__all__ = [
    "SineWaveParams",
    "sine_wave",
    "sine_record",
    "main_phase_window",
    "SpectrumShape",
    "L2_SPECTRA",
    "L2_ENVELOPES",
    "SPECTRA",
    "GROUNDS",
    "MATCH_BAND",
    "MATCH_TOLERANCE",
    "MATCH_DAMPING",
    "target_spectrum",
    "jennings_envelope",
    "synthetic_wave",
]

TAPERS: tuple[str, ...] = ("linear", "cosine")


# =============================================================================================
# sine waves with buffer cycles
# =============================================================================================
@dataclass(frozen=True)
class SineWaveParams(Validated):
    """A sine wave with tapered front and rear buffer cycles (paper Fig. 4).

    The buffer counts are not published; 3 + 5 + 3 cycles with a linear taper give a smooth
    onset (no velocity step; zero final ground velocity and displacement) and a steady-state part long
    enough for a lightly damped structure to build up its response. ``tail`` leaves the
    structure and vehicle time to ring out after the input stops.

    Parameters
    ----------
    frequency : float
        Excitation frequency [Hz], in [0.05, 20].
    amplitude : float
        Full (main-part) acceleration amplitude [m/s²], >= 0.
    front_cycles : int
        Buffer cycles ramping the amplitude up from 0 [1].
    main_cycles : int
        Cycles at full amplitude [1], >= 1.
    rear_cycles : int
        Buffer cycles ramping the amplitude down to 0 [1].
    taper : str
        Buffer shape: ``'linear'`` or ``'cosine'`` (half-cosine, smooth at both ends).
    dt : float
        Sampling interval [s]; at least 10 samples per cycle are required.
    lead : float
        Quiet time before the wave [s].
    tail : float
        Quiet time after the wave [s].

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §3.1 and Fig. 4 (sine inputs with buffer waves).

    Examples
    --------
    >>> p = SineWaveParams(frequency=1.0, amplitude=3.0)
    >>> p.period, p.wave_duration, p.duration  # 3 + 5 + 3 cycles, 2 s tail
    (1.0, 11.0, 13.0)
    >>> try:
    ...     SineWaveParams(frequency=20.0, dt=0.01)
    ... except ParameterError as exc:
    ...     print(exc)
    wave.dt=0.01: gives 5 samples per cycle at 20 Hz; need >= 10 (dt <= 0.005 s)
    """

    _prefix = "wave."

    frequency: float = quantity(
        1.0, "Hz", 0.05, 20.0, doc="excitation frequency", source="paper §3.1: 0.5–2.0 Hz studied"
    )
    amplitude: float = quantity(
        1.0, "m/s2", 0.0, 100.0, doc="full acceleration amplitude", source="paper §3.1: 0–2000 gal studied"
    )
    front_cycles: int = quantity(
        3, "1", 0, 100, doc="taper-up buffer cycles", source="assumed (counts not published)"
    )
    main_cycles: int = quantity(
        5, "1", 1, 1000, doc="cycles at full amplitude", source="assumed (counts not published)"
    )
    rear_cycles: int = quantity(
        3, "1", 0, 100, doc="taper-down buffer cycles", source="assumed (counts not published)"
    )
    taper: str = "linear"
    dt: float = quantity(0.005, "s", 0.0, 0.1, lo_open=True, doc="sampling interval", source="assumed")
    lead: float = quantity(0.0, "s", 0.0, 600.0, doc="quiet time before the wave", source="assumed")
    tail: float = quantity(2.0, "s", 0.0, 600.0, doc="quiet time after the wave (ring-out)", source="assumed")

    def _check(self) -> None:
        super()._check()
        if self.taper not in TAPERS:
            self.fail("taper", self.taper, f"unknown taper; valid tapers are {', '.join(TAPERS)}")
        for name in ("front_cycles", "main_cycles", "rear_cycles"):
            v = getattr(self, name)
            if isinstance(v, bool) or float(v) != int(v):
                self.fail(name, v, "must be a whole number of cycles")
        if self.frequency * self.dt > 0.1:
            self.fail(
                "dt",
                self.dt,
                f"gives {1.0 / (self.frequency * self.dt):.3g} samples per cycle at "
                f"{self.frequency:g} Hz; need >= 10 (dt <= {0.1 / self.frequency:.4g} s)",
            )

    @property
    def period(self) -> float:
        """Excitation period [s]."""
        return 1.0 / self.frequency

    @property
    def wave_duration(self) -> float:
        """Duration of the sine itself, buffers included, without lead and tail [s]."""
        return (self.front_cycles + self.main_cycles + self.rear_cycles) / self.frequency

    @property
    def duration(self) -> float:
        """Total duration: lead + wave + tail [s]."""
        return self.lead + self.wave_duration + self.tail


def _taper_ramp(x: np.ndarray, kind: str) -> np.ndarray:
    """Ramp 0 → 1 over x in [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    if kind == "cosine":
        return 0.5 - 0.5 * np.cos(np.pi * x)
    return x


def sine_wave(params: SineWaveParams) -> tuple[np.ndarray, np.ndarray]:
    """Sample a sine wave with buffer cycles.

    ``acc(t) = amplitude · e(s) · sin(2π f s)`` with ``s = t − lead`` over the wave
    (``0 <= s <= wave_duration``) and 0 in the lead and tail; ``e`` ramps 0 → 1 over the front
    buffer, is 1 over the main cycles, and 1 → 0 over the rear buffer.

    Parameters
    ----------
    params : SineWaveParams
        Wave definition.

    Returns
    -------
    t : np.ndarray
        Sample times [s], ``t[0] = 0``, step ``params.dt``.
    acc : np.ndarray
        Ground acceleration [m/s²].

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, Fig. 4 (sine with front and rear buffer waves).

    Examples
    --------
    The wave starts and ends at rest, peaks at the amplitude, and (linear taper over whole
    cycles) leaves no final ground velocity:

    >>> t, acc = sine_wave(SineWaveParams(frequency=1.0, amplitude=3.0))
    >>> t.size, float(t[-1]), round(float(np.abs(acc).max()), 6)
    (2601, 13.0, 3.0)
    >>> float(acc[0]), float(acc[-1]), abs(float(np.trapezoid(acc, t))) < 1e-9
    (0.0, 0.0, True)
    """
    p = params
    n = int(math.floor(p.duration / p.dt + 1e-9)) + 1
    t = np.arange(n, dtype=np.float64) * p.dt
    s = t - p.lead
    per = p.period
    tf, tm, tw = p.front_cycles * per, p.main_cycles * per, p.wave_duration
    env = np.ones(n)
    if p.front_cycles > 0:
        env = np.where(s < tf, _taper_ramp(s / tf, p.taper), env)
    if p.rear_cycles > 0:
        tr = p.rear_cycles * per
        env = np.where(s > tf + tm, _taper_ramp((tw - s) / tr, p.taper), env)
    active = (s >= 0.0) & (s <= tw)
    acc = np.where(active, p.amplitude * env * np.sin(2.0 * np.pi * p.frequency * s), 0.0)
    return t, acc.astype(np.float64)


def main_phase_window(params: SineWaveParams) -> tuple[float, float]:
    """Time window of the full-amplitude cycles.

    Parameters
    ----------
    params : SineWaveParams
        Wave definition.

    Returns
    -------
    t_start, t_end : float
        Start and end of the main (full-amplitude) part [s], on the time axis of
        :func:`sine_wave`.

    Examples
    --------
    >>> main_phase_window(SineWaveParams(frequency=2.0, lead=1.0))  # 3 buffer + 5 main cycles
    (2.5, 5.0)
    """
    t0 = params.lead + params.front_cycles / params.frequency
    return t0, t0 + params.main_cycles / params.frequency


def sine_record(params: SineWaveParams, name: str = "sine") -> Record:
    """The sine wave of ``params`` as a :class:`~models.records.Record` (``synthetic=True``).

    Examples
    --------
    >>> r = sine_record(SineWaveParams(frequency=1.0, amplitude=3.0))
    >>> r.name, r.synthetic, round(r.pga, 6), r.meta["main_window_s"]
    ('sine', True, 3.0, (3.0, 8.0))
    """
    _, acc = sine_wave(params)
    t0, t1 = main_phase_window(params)
    meta = {
        "kind": "sine",
        "frequency_hz": params.frequency,
        "amplitude_m_s2": params.amplitude,
        "front_cycles": params.front_cycles,
        "main_cycles": params.main_cycles,
        "rear_cycles": params.rear_cycles,
        "taper": params.taper,
        "lead_s": params.lead,
        "tail_s": params.tail,
        "main_window_s": (t0, t1),
        "label": "sine (SYNTHETIC)",
    }
    return Record(
        name=name, dt=params.dt, acc=acc, source="models.excitation.sine_wave", synthetic=True, meta=meta
    )


# =============================================================================================
# approximate L2 target spectra (APPROXIMATE, SYNTHETIC — not the standard's numbers)
# =============================================================================================
@dataclass(frozen=True)
class SpectrumShape:
    """Piecewise target acceleration spectrum, damping 5 %.

    ``Sa(T) = pga + (sa_plateau − pga)·T/tb`` for ``T < tb``; ``sa_plateau`` for
    ``tb <= T <= tc``; ``sa_plateau·tc/T`` for ``tc < T <= td``; ``sa_plateau·tc·td/T²`` beyond,
    with ``pga = sa_plateau / plateau_ratio``.

    Parameters
    ----------
    sa_plateau : float
        Plateau absolute spectral acceleration [m/s²].
    tb : float
        End of the short-period ramp [s].
    tc : float
        Start of the constant-velocity (1/T) branch [s].
    td : float
        Start of the constant-displacement (1/T²) branch [s].
    plateau_ratio : float
        Plateau over zero-period acceleration [1].

    References
    ----------
    [R26] RTRI 2012 (the general shape of the L2 spectra; the numbers are ours).

    Examples
    --------
    Ramp from the PGA, plateau, then the 1/T and 1/T^2 branches:

    >>> s = SpectrumShape(sa_plateau=10.0, tb=0.1, tc=0.5, td=2.0)
    >>> s.pga, s.sa(np.array([0.0, 0.3, 1.0, 4.0])).tolist()
    (4.0, [4.0, 10.0, 5.0, 0.625])
    """

    sa_plateau: float
    tb: float
    tc: float
    td: float
    plateau_ratio: float = 2.5

    @property
    def pga(self) -> float:
        """Zero-period spectral acceleration [m/s²]."""
        return self.sa_plateau / self.plateau_ratio

    def sa(self, periods: np.ndarray) -> np.ndarray:
        """Target absolute spectral acceleration [m/s²] at ``periods`` [s]."""
        t = np.asarray(periods, dtype=np.float64)
        out = np.where(t < self.tb, self.pga + (self.sa_plateau - self.pga) * t / self.tb, self.sa_plateau)
        out = np.where(t > self.tc, self.sa_plateau * self.tc / np.maximum(t, 1e-12), out)
        out = np.where(t > self.td, self.sa_plateau * self.tc * self.td / np.maximum(t, 1e-12) ** 2, out)
        return out


SPECTRA: tuple[str, ...] = ("I", "II")
GROUNDS: tuple[str, ...] = ("G1", "G2", "G3", "G4", "G5")

# APPROXIMATE target spectra, h = 0.05, values ours (see module docstring). Spectrum I
# (inter-plate) has a lower plateau and longer corner periods than spectrum II (inland
# near-field); softer ground (G1 rock → G5 soft alluvium) lengthens the corners and, for the
# strongest motions, lowers the plateau (soil nonlinearity).
L2_SPECTRA: dict[tuple[str, str], SpectrumShape] = {
    ("I", "G1"): SpectrumShape(11.0, 0.10, 0.45, 2.0),
    ("I", "G2"): SpectrumShape(13.0, 0.10, 0.55, 2.2),
    ("I", "G3"): SpectrumShape(14.0, 0.12, 0.70, 2.5),
    ("I", "G4"): SpectrumShape(13.0, 0.13, 0.90, 2.8),
    ("I", "G5"): SpectrumShape(12.0, 0.15, 1.10, 3.0),
    ("II", "G1"): SpectrumShape(18.0, 0.08, 0.35, 1.5),
    ("II", "G2"): SpectrumShape(20.0, 0.09, 0.45, 1.8),
    ("II", "G3"): SpectrumShape(21.0, 0.10, 0.60, 2.0),
    ("II", "G4"): SpectrumShape(19.0, 0.11, 0.80, 2.2),
    ("II", "G5"): SpectrumShape(17.0, 0.12, 1.00, 2.5),
}

# Jennings-type envelopes (t_rise, t_strong_end, t_end) [s]: spectrum I long (80 s, 30 s of
# strong shaking), spectrum II short (30 s, 8 s of strong shaking). Assumed, typical of M8
# subduction and M7 crustal events.
L2_ENVELOPES: dict[str, tuple[float, float, float]] = {
    "I": (5.0, 35.0, 80.0),
    "II": (2.0, 10.0, 30.0),
}

MATCH_BAND: tuple[float, float] = (0.1, 3.0)
"""Period band [s] over which the synthetic waves are matched and checked."""
MATCH_TOLERANCE: float = 0.15
"""Largest relative deviation |Sa/Sa_target − 1| accepted over :data:`MATCH_BAND` [1]."""
MATCH_DAMPING: float = 0.05
"""Damping ratio of the target spectra [1]."""

_MATCH_PERIODS = np.geomspace(0.04, 5.0, 100)  # matching grid [s], dense enough for narrow peaks
_HP_F0, _HP_F1 = 0.05, 0.1  # cosine high-pass: zero below f0, pass above f1 [Hz]
_END_TAPER = 0.5  # half-cosine taper at each end [s]
_STATIONARY_ITERS = 20
_DIRECT_ITERS = 25


def target_spectrum(spectrum: str, ground: str, periods: np.ndarray) -> np.ndarray:
    """Approximate L2 target spectral acceleration (h = 0.05; APPROXIMATE, see module docs).

    Parameters
    ----------
    spectrum : str
        ``'I'`` (inter-plate) or ``'II'`` (inland near-field).
    ground : str
        Ground class ``'G1'`` … ``'G5'``.
    periods : np.ndarray
        Periods [s].

    Returns
    -------
    np.ndarray
        Target absolute spectral acceleration [m/s²].

    References
    ----------
    [R26] RTRI 2012, Design Standards for Railway Structures (Seismic Design): the shapes only;
    the numbers of :data:`L2_SPECTRA` are ours.

    Examples
    --------
    Spectrum II (inland near-field) has the higher plateau, spectrum I the longer corners:

    >>> target_spectrum("II", "G1", np.array([0.2, 0.7])).tolist()
    [18.0, 9.0]
    >>> float(target_spectrum("I", "G1", np.array([0.2]))[0])
    11.0
    """
    return _shape(spectrum, ground).sa(periods)


def _shape(spectrum: str, ground: str) -> SpectrumShape:
    if spectrum not in SPECTRA:
        raise ParameterError(f"wave.spectrum={spectrum!r} is unknown; valid spectra are {', '.join(SPECTRA)}")
    if ground not in GROUNDS:
        raise ParameterError(
            f"wave.ground={ground!r} is unknown; valid ground classes are {', '.join(GROUNDS)}"
        )
    return L2_SPECTRA[(spectrum, ground)]


def jennings_envelope(
    t: np.ndarray, t_rise: float, t_strong_end: float, t_end: float, floor: float = 0.05
) -> np.ndarray:
    """Jennings-type amplitude envelope (Jennings, Housner & Tsai 1968).

    ``(t/t_rise)²`` up to ``t_rise``, 1 up to ``t_strong_end``, then ``exp(−c(t − t_strong_end))``
    with ``c`` such that the envelope equals ``floor`` at ``t_end``.

    Parameters
    ----------
    t : np.ndarray
        Times [s].
    t_rise, t_strong_end, t_end : float
        End of build-up, end of the strong part, end of the record [s].
    floor : float
        Envelope value at ``t_end`` [1].

    Returns
    -------
    np.ndarray
        Envelope [1].

    References
    ----------
    [R22] Jennings, Housner & Tsai 1968.

    Examples
    --------
    >>> env = jennings_envelope(np.array([0.0, 1.0, 2.0, 10.0, 30.0]), 2.0, 10.0, 30.0)
    >>> [round(float(e), 6) for e in env]
    [0.0, 0.25, 1.0, 1.0, 0.05]
    """
    t = np.asarray(t, dtype=np.float64)
    c = -math.log(floor) / (t_end - t_strong_end)
    env = np.where(t < t_rise, (t / t_rise) ** 2, 1.0)
    return np.where(t > t_strong_end, np.exp(-c * (t - t_strong_end)), env)


def _end_taper(n: int, dt: float) -> np.ndarray:
    w = np.ones(n)
    m = min(int(round(_END_TAPER / dt)), n // 4)
    if m > 0:
        ramp = 0.5 - 0.5 * np.cos(np.pi * np.arange(m) / m)
        w[:m] = ramp
        w[n - m :] = ramp[::-1]
    return w


def _zero_final_motion(a: np.ndarray, dt: float, env: np.ndarray) -> np.ndarray:
    """Subtract ``c0·env + c1·env·t/T`` so that the final velocity and displacement are 0.

    Integrated from rest, ``v(T) = Σ a·dt`` and ``d(T) = Σ (T − t)·a·dt`` (rectangle rule); both
    are linear in (c0, c1), a 2×2 solve. Envelope-shaped terms hide the correction in the strong
    part instead of adding a visible pulse at the ends.
    """
    n = a.size
    t = np.arange(n) * dt
    big_t = t[-1]
    basis = np.stack([env, env * t / big_t])
    w = np.stack([np.ones(n), big_t - t]) * dt
    m = w @ basis.T  # m[i, j] = functional i of basis j
    rhs = w @ a
    c = np.linalg.solve(m, rhs)
    return a - c @ basis


def _band_error(sa: np.ndarray, tgt: np.ndarray, periods: np.ndarray) -> float:
    band = (periods >= MATCH_BAND[0]) & (periods <= MATCH_BAND[1])
    return float(np.max(np.abs(sa[band] / tgt[band] - 1.0)))


def synthetic_wave(spectrum: str, ground: str, seed: int = 0, dt: float = 0.01) -> Record:
    """Generate a SYNTHETIC design-type wave matched to an APPROXIMATE L2 target spectrum.

    Steps: (1) random phases from ``numpy.random.default_rng(seed)``; Fourier amplitudes of a
    stationary signal shaped like the target; the signal times a Jennings envelope
    (:data:`L2_ENVELOPES`); (2) 20 iterations scaling the stationary amplitudes by
    Sa_target/Sa (interpolated in log-frequency); (3) up to 25 iterations applying the same
    correction to the Fourier transform of the enveloped wave, each followed by the baseline
    correction (0.05–0.1 Hz cosine high-pass, 0.5 s end tapers, zero final velocity and
    displacement); the iterate with the smallest worst-case error over :data:`MATCH_BAND` is kept.
    Response spectra come from :func:`models.indices.response_spectrum` (h = 0.05).

    Parameters
    ----------
    spectrum : str
        ``'I'`` (inter-plate, long) or ``'II'`` (inland near-field, short).
    ground : str
        Ground class ``'G1'`` … ``'G5'``.
    seed : int
        Random seed [1]; the same seed gives identical arrays.
    dt : float
        Sampling interval [s], in (0, 0.02].

    Returns
    -------
    Record
        ``name='synthetic-L2-sp<spectrum>-<ground>'``, ``synthetic=True``; ``meta`` holds the
        seed, the target shape, the envelope, ``match_error`` (worst |Sa/Sa_target − 1| over
        :data:`MATCH_BAND`) and a label stating that the wave is approximate and synthetic.

    Raises
    ------
    ParameterError
        Unknown spectrum or ground class, or ``dt`` out of range.

    References
    ----------
    [R26] RTRI 2012 (the L2 design waves this approximates, SYNTHETIC).
    [R22] Jennings, Housner & Tsai 1968 (envelope).
    [R21] Nigam & Jennings 1969 (response spectra of the matching).

    Examples
    --------
    A 30 s spectrum-II wave: matched within the tolerance over :data:`MATCH_BAND`, ending at
    rest, and the same seed gives the same wave:

    >>> w = synthetic_wave("II", "G1", seed=0, dt=0.02)
    >>> w.name, w.synthetic, w.duration, w.meta["match_error"] <= MATCH_TOLERANCE
    ('synthetic-L2-spII-G1', True, 30.0, True)
    >>> abs(float(np.sum(w.acc)) * w.dt) < 1e-9  # final ground velocity
    True
    >>> bool(np.array_equal(synthetic_wave("II", "G1", seed=0, dt=0.02).acc, w.acc))
    True
    """
    shape = _shape(spectrum, ground)
    if not (0.0 < dt <= 0.02):
        raise ParameterError(f"wave.dt={dt!r} s is out of range; valid range is (0, 0.02] s")
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ParameterError(f"wave.seed={seed!r} is not a non-negative integer")
    t_rise, t_strong, t_end = L2_ENVELOPES[spectrum]
    n = int(round(t_end / dt)) + 1
    nfft = 2 << int(math.ceil(math.log2(n)))  # >= 2n: little wrap-around of the corrections
    t = np.arange(n) * dt
    f = np.fft.rfftfreq(nfft, dt)
    env = jennings_envelope(t, t_rise, t_strong, t_end)
    periods = _MATCH_PERIODS
    tgt = shape.sa(periods)
    log_fm = np.log(1.0 / periods[::-1])  # increasing
    log_f = np.log(f[1:])
    hp = 0.5 - 0.5 * np.cos(np.pi * np.clip((f - _HP_F0) / (_HP_F1 - _HP_F0), 0.0, 1.0))

    def ratio_on_fft(sa: np.ndarray) -> np.ndarray:
        # clamped beyond the grid: flat extrapolation of the correction
        return np.interp(log_f, log_fm, (tgt / sa)[::-1])

    rng = np.random.default_rng(int(seed))
    phase = np.exp(1j * rng.uniform(0.0, 2.0 * np.pi, f.size))
    amp = np.interp(f, 1.0 / periods[::-1], np.sqrt(tgt[::-1]), left=0.0, right=0.0) * hp

    def enveloped(amp_: np.ndarray) -> np.ndarray:
        return np.fft.irfft(amp_ * phase, nfft)[:n] * env

    for _ in range(_STATIONARY_ITERS):
        sa = response_spectrum(enveloped(amp), dt, periods, MATCH_DAMPING)[2]
        amp[1:] *= ratio_on_fft(sa)
    a = enveloped(amp)

    taper = _end_taper(n, dt)
    best_err, best = math.inf, a
    for _ in range(_DIRECT_ITERS + 1):
        a = _zero_final_motion(a * taper, dt, env)
        sa = response_spectrum(a, dt, periods, MATCH_DAMPING)[2]
        err = _band_error(sa, tgt, periods)
        if err < best_err:
            best_err, best = err, a
        spec = np.fft.rfft(a, nfft)
        spec[1:] *= ratio_on_fft(sa)
        spec *= hp
        a = np.fft.irfft(spec, nfft)[:n]

    name = f"synthetic-L2-sp{spectrum}-{ground}"
    meta = {
        "kind": "synthetic",
        "label": "APPROXIMATE SYNTHETIC design-type wave (not an official RTRI design wave)",
        "spectrum": spectrum,
        "ground": ground,
        "seed": int(seed),
        "target": {
            "sa_plateau_m_s2": shape.sa_plateau,
            "tb_s": shape.tb,
            "tc_s": shape.tc,
            "td_s": shape.td,
            "pga_m_s2": shape.pga,
            "damping": MATCH_DAMPING,
        },
        "envelope_s": {"rise": t_rise, "strong_end": t_strong, "end": t_end},
        "match_band_s": MATCH_BAND,
        "match_error": best_err,
    }
    return Record(
        name=name,
        dt=float(dt),
        acc=best,
        source=f"models.excitation.synthetic_wave"
        f"(spectrum={spectrum!r}, ground={ground!r}, seed={int(seed)}, dt={dt!r})",
        synthetic=True,
        meta=meta,
    )

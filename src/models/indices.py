"""Structure-top response indices: response spectra, SI value, fs, T'eq (paper [R1] §3).

The elastic response spectra come from one Numba kernel that integrates a damped SDOF oscillator
``u'' + 2 h w u' + w^2 u = -a_g(t)`` with the exact recurrence for a base acceleration that is
linear between samples (Nigam & Jennings 1969 [R21], "Calculation of response spectra from
strong-motion earthquake records", BSSA 59(2), 909-922). The recurrence is exact for
piecewise-linear input at any ``w dt``, so it is unconditionally stable and needs no sub-stepping
for very short periods; its coefficients are evaluated with a Taylor series when ``w dt`` is
small, where the closed-form expressions lose digits to cancellation.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from models._jit import inline_kernel, kernel
from models.params import quantity

__all__ = [
    "Indices",
    "dominant_frequency",
    "pseudo_spectra",
    "response_spectrum",
    "sdof_response",
    "si_value",
    "structure_indices",
]

# Below this w*dt the recurrence coefficients come from a Taylor series (cancellation-free);
# at 0.2 the closed form still keeps ~13 significant digits and the series converges in < 20 terms.
_SERIES_LIMIT = 0.2


@inline_kernel
def _sdof_coefficients(w, h, dt):
    """Exact one-step coefficients of the SDOF recurrence for piecewise-linear base input.

    Paper/literature symbols: ``w`` = natural circular frequency omega [rad/s], ``h`` = damping
    ratio [1], ``dt`` = time step [s]. The state x = (u, v) (relative displacement [m] and
    velocity [m/s]) obeys x' = F x + g a(t) with F = [[0, 1], [-w^2, -2 h w]], g = (0, -1).
    For a(t) linear from a0 to a1 over the step,

        x1 = A x0 + (P - Q) a0 + Q a1,
        A = exp(F dt),  P = Phi1 g,  Q = (dt Phi1 - Phi2) g / dt,
        Phi1 = int_0^dt exp(F s) ds,  Phi2 = int_0^dt s exp(F s) ds.

    Returns a11, a12, a21, a22, p1-q1, q1, p2-q2, q2 (displacement row first).
    """
    wd_ratio = math.sqrt(1.0 - h * h)
    wd = w * wd_ratio
    e = math.exp(-h * w * dt)
    s = math.sin(wd * dt)
    c = math.cos(wd * dt)
    a11 = e * (c + h / wd_ratio * s)
    a12 = e * s / wd
    a21 = -e * w * s / wd_ratio
    a22 = e * (c - h / wd_ratio * s)
    z = w * dt
    if z > _SERIES_LIMIT:
        # F^-1 = [[-2h/w, -1/w^2], [1, 0]]; only the second columns are needed (g = -e2).
        # Phi1 = F^-1 (A - I): column 2 is (phi12, phi22) and P = Phi1 g = -(phi12, phi22).
        b12 = -2.0 * h / w * a12 - (a22 - 1.0) / (w * w)
        b22 = a12
        p1 = -b12
        p2 = -b22
        # Phi2 = F^-1 (dt A - Phi1); R = Phi2 g = -(column 2 of Phi2)
        m12 = dt * a12 - b12
        m22 = dt * a22 - b22
        r1 = -(-2.0 * h / w * m12 - m22 / (w * w))
        r2 = -m12
        q1 = (dt * p1 - r1) / dt
        q2 = (dt * p2 - r2) / dt
    else:
        # Phi1 g = dt sum_k (F dt)^k g / (k+1)!,  Phi2 g = dt^2 sum_k (F dt)^k g / (k! (k+2))
        f21 = -w * w * dt
        f22 = -2.0 * h * w * dt
        x1 = 0.0
        x2 = -1.0  # (F dt)^k g, starting at k = 0
        fact = 1.0  # k!
        p1 = 0.0
        p2 = 0.0
        r1 = 0.0
        r2 = 0.0
        for k in range(40):
            c1 = 1.0 / (fact * (k + 1.0))
            c2 = 1.0 / (fact * (k + 2.0))
            p1 += c1 * x1
            p2 += c1 * x2
            r1 += c2 * x1
            r2 += c2 * x2
            if abs(x1) / dt + abs(x2) < 1e-17 * fact:
                break
            y1 = dt * x2
            y2 = f21 * x1 + f22 * x2
            x1 = y1
            x2 = y2
            fact *= k + 1.0
        p1 *= dt
        p2 *= dt
        r1 *= dt * dt
        r2 *= dt * dt
        q1 = (dt * p1 - r1) / dt
        q2 = (dt * p2 - r2) / dt
    return a11, a12, a21, a22, p1 - q1, q1, p2 - q2, q2


@kernel
def _spectrum_kernel(acc, dt, periods, h, sd, sv, sa):
    """Peak SDOF responses for every period (Nigam-Jennings recurrence).

    Symbols: ``acc`` = base acceleration a_g [m/s^2] at samples i*dt; ``periods`` = T [s];
    ``h`` = damping ratio [1]; outputs (preallocated, len(periods)): ``sd`` = max|u| [m],
    ``sv`` = max|u'| [m/s], ``sa`` = max|u'' + a_g| = max|2 h w u' + w^2 u| [m/s^2].
    A period T <= 0 is a rigid oscillator: sd = sv = 0, sa = max|a_g|.
    """
    n = acc.shape[0]
    pga = 0.0
    for i in range(n):
        if abs(acc[i]) > pga:
            pga = abs(acc[i])
    for j in range(periods.shape[0]):
        t = periods[j]
        if t <= 0.0:
            sd[j] = 0.0
            sv[j] = 0.0
            sa[j] = pga
            continue
        w = 2.0 * math.pi / t
        a11, a12, a21, a22, b11, b12, b21, b22 = _sdof_coefficients(w, h, dt)
        w2 = w * w
        c2 = 2.0 * h * w
        u = 0.0
        v = 0.0
        umax = 0.0
        vmax = 0.0
        amax = 0.0
        for i in range(n - 1):
            a0 = acc[i]
            a1 = acc[i + 1]
            un = a11 * u + a12 * v + b11 * a0 + b12 * a1
            v = a21 * u + a22 * v + b21 * a0 + b22 * a1
            u = un
            au = abs(u)
            if au > umax:
                umax = au
            av = abs(v)
            if av > vmax:
                vmax = av
            aa = abs(c2 * v + w2 * u)
            if aa > amax:
                amax = aa
        sd[j] = umax
        sv[j] = vmax
        sa[j] = amax


@kernel
def _history_kernel(acc, dt, w, h, u, v, a_abs):
    """Time history of one SDOF oscillator (same recurrence as :func:`_spectrum_kernel`).

    Symbols: ``acc`` = a_g [m/s^2]; ``w`` = omega [rad/s]; ``h`` = damping ratio [1]; outputs
    (preallocated, len(acc)): ``u`` relative displacement [m], ``v`` relative velocity [m/s],
    ``a_abs`` absolute acceleration u'' + a_g [m/s^2]; the oscillator starts at rest.
    """
    a11, a12, a21, a22, b11, b12, b21, b22 = _sdof_coefficients(w, h, dt)
    u[0] = 0.0
    v[0] = 0.0
    a_abs[0] = 0.0
    for i in range(acc.shape[0] - 1):
        u[i + 1] = a11 * u[i] + a12 * v[i] + b11 * acc[i] + b12 * acc[i + 1]
        v[i + 1] = a21 * u[i] + a22 * v[i] + b21 * acc[i] + b22 * acc[i + 1]
        a_abs[i + 1] = -2.0 * h * w * v[i + 1] - w * w * u[i + 1]


def _as_record(acc: np.ndarray, dt: float, name: str = "acc") -> np.ndarray:
    a = np.ascontiguousarray(acc, dtype=np.float64)
    if a.ndim != 1 or a.size < 2:
        raise ValueError(f"{name} must be a 1-D array with at least 2 samples; got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt={dt!r} s is out of range; valid range is (0, inf) s")
    return a


def response_spectrum(
    acc: np.ndarray, dt: float, periods: np.ndarray, damping: float = 0.05
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Elastic response spectra of a base acceleration record.

    Exact piecewise-linear-excitation recurrence (Nigam & Jennings 1969): the input is taken as
    linear between samples, the oscillator starts at rest, and the peaks are taken over the
    record duration only (no free-vibration tail is appended; pad ``acc`` with zeros to include
    one).

    Parameters
    ----------
    acc : np.ndarray
        Base (ground) acceleration [m/s^2], 1-D, sampled at ``dt``.
    dt : float
        Sampling interval [s].
    periods : np.ndarray
        Oscillator natural periods [s]; a period <= 0 gives the rigid limit (sd = sv = 0,
        sa = PGA).
    damping : float
        Damping ratio [1], in [0, 1).

    Returns
    -------
    sd : np.ndarray
        Peak relative displacement [m].
    sv : np.ndarray
        Peak relative velocity [m/s].
    sa : np.ndarray
        Peak absolute acceleration [m/s^2].

    References
    ----------
    [R21] Nigam & Jennings 1969, BSSA 59(2), 909-922.

    Examples
    --------
    Thirty cycles of a 1.5 Hz sine of 1 m/s^2: the rigid oscillator (T = 0) gives the PGA, the
    resonant one (5 % damping) nearly its steady amplification ``1/(2 h) = 10``:

    >>> dt = 0.01
    >>> acc = np.sin(2.0 * np.pi * 1.5 * np.arange(0.0, 20.0, dt))
    >>> sd, sv, sa = response_spectrum(acc, dt, np.array([0.0, 1.0 / 1.5]), damping=0.05)
    >>> round(float(sa[0]), 6), round(float(sa[1]), 1)
    (1.0, 10.0)
    >>> float(sd[0]), float(sv[0])
    (0.0, 0.0)
    """
    a = _as_record(acc, dt)
    t = np.ascontiguousarray(np.atleast_1d(periods), dtype=np.float64)
    if not np.all(np.isfinite(t)):
        raise ValueError("periods contains non-finite values")
    if not (0.0 <= damping < 1.0):
        raise ValueError(f"damping={damping!r} is out of range; valid range is [0, 1)")
    sd = np.empty(t.shape[0])
    sv = np.empty(t.shape[0])
    sa = np.empty(t.shape[0])
    _spectrum_kernel(a, float(dt), t, float(damping), sd, sv, sa)
    return sd, sv, sa


def sdof_response(
    acc: np.ndarray, dt: float, period: float, damping: float = 0.05
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time history of a linear SDOF oscillator under base acceleration (starts at rest).

    Same exact recurrence as :func:`response_spectrum`; useful for checks and plots.

    Parameters
    ----------
    acc : np.ndarray
        Base acceleration [m/s^2].
    dt : float
        Sampling interval [s].
    period : float
        Natural period [s] (> 0).
    damping : float
        Damping ratio [1], in [0, 1).

    Returns
    -------
    u : np.ndarray
        Relative displacement [m].
    v : np.ndarray
        Relative velocity [m/s].
    a_abs : np.ndarray
        Absolute acceleration [m/s^2].

    References
    ----------
    [R21] Nigam & Jennings 1969.

    Examples
    --------
    The peak of the history is the spectral displacement at that period:

    >>> dt = 0.01
    >>> acc = np.sin(2.0 * np.pi * 1.5 * np.arange(0.0, 20.0, dt))
    >>> u, v, a_abs = sdof_response(acc, dt, 1.0 / 1.5)
    >>> sd = response_spectrum(acc, dt, np.array([1.0 / 1.5]))[0]
    >>> u.shape, bool(np.isclose(np.max(np.abs(u)), sd[0], rtol=1e-12))
    ((2000,), True)
    """
    a = _as_record(acc, dt)
    if not (math.isfinite(period) and period > 0.0):
        raise ValueError(f"period={period!r} s is out of range; valid range is (0, inf) s")
    if not (0.0 <= damping < 1.0):
        raise ValueError(f"damping={damping!r} is out of range; valid range is [0, 1)")
    u = np.empty_like(a)
    v = np.empty_like(a)
    a_abs = np.empty_like(a)
    _history_kernel(a, float(dt), 2.0 * math.pi / period, float(damping), u, v, a_abs)
    return u, v, a_abs


def pseudo_spectra(sd: np.ndarray, periods: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pseudo-velocity and pseudo-acceleration from the displacement spectrum.

    Parameters
    ----------
    sd : np.ndarray
        Peak relative displacement [m].
    periods : np.ndarray
        Natural periods [s] (> 0).

    Returns
    -------
    psv : np.ndarray
        Pseudo-velocity ``w * sd`` [m/s].
    psa : np.ndarray
        Pseudo-acceleration ``w^2 * sd`` [m/s^2].

    Examples
    --------
    >>> psv, psa = pseudo_spectra(np.array([0.01]), np.array([2.0 * np.pi]))  # w = 1 rad/s
    >>> float(psv[0]), float(psa[0])
    (0.01, 0.01)
    """
    w = 2.0 * np.pi / np.asarray(periods, dtype=np.float64)
    sd = np.asarray(sd, dtype=np.float64)
    return w * sd, w * w * sd


def si_value(
    acc: np.ndarray,
    dt: float,
    damping: float = 0.20,
    t_min: float = 0.1,
    t_max: float = 2.5,
    n_periods: int = 121,
    velocity: str = "relative",
) -> float:
    """Spectrum intensity SI = 1/(t_max - t_min) * int_{t_min}^{t_max} Sv(T, h) dT [m/s].

    With the defaults this is the Japanese SI value (Katayama et al. 1988, as used by RTRI and
    the paper), SI = (1/2.4) int_{0.1}^{2.5} Sv(T, h = 0.20) dT, where Sv is the peak *relative*
    velocity response (``velocity='relative'``, the default, matching the paper's "velocity
    response spectrum"). Housner's (1952) spectrum intensity integrates the pseudo-velocity
    ``w * Sd`` instead (``velocity='pseudo'``; Housner also omits the 1/2.4 factor, which we
    keep for both so the two differ only by the spectrum used).

    The integral is the trapezoidal rule on a uniform period grid of ``n_periods`` points
    including both ends (default 121 points, dT = 0.02 s); Sv at h = 0.20 is smooth in T, so
    this is converged to well under 0.1%.

    Parameters
    ----------
    acc : np.ndarray
        Acceleration record [m/s^2] (for the paper: the structure-top absolute acceleration).
    dt : float
        Sampling interval [s].
    damping : float
        Damping ratio [1].
    t_min, t_max : float
        Period range [s].
    n_periods : int
        Number of periods in the uniform grid (>= 2).
    velocity : str
        ``'relative'`` (peak relative velocity) or ``'pseudo'`` (``2 pi / T * Sd``).

    Returns
    -------
    float
        SI value [m/s].

    References
    ----------
    [R23] Katayama et al. 1988 (the Japanese SI value).
    [R24] Housner 1952 (spectrum intensity, ``velocity='pseudo'``).
    [R1] Tokunaga, Narita & Goto 2021, §3 (SI of the structure-top acceleration).

    Examples
    --------
    SI is linear in the record: twice the acceleration, twice the SI.

    >>> dt = 0.01
    >>> acc = np.sin(2.0 * np.pi * 1.5 * np.arange(0.0, 20.0, dt))
    >>> si = si_value(acc, dt)
    >>> round(si, 3), round(si_value(2.0 * acc, dt) / si, 9)
    (0.173, 2.0)
    """
    if velocity not in ("relative", "pseudo"):
        raise ValueError(f"velocity={velocity!r}; valid values are 'relative' and 'pseudo'")
    if not (0.0 < t_min < t_max):
        raise ValueError(f"t_min={t_min!r} s, t_max={t_max!r} s: need 0 < t_min < t_max")
    if n_periods < 2:
        raise ValueError(f"n_periods={n_periods!r} is out of range; valid range is [2, inf)")
    periods = np.linspace(t_min, t_max, int(n_periods))
    sd, sv, _ = response_spectrum(acc, dt, periods, damping)
    spec = sv if velocity == "relative" else pseudo_spectra(sd, periods)[0]
    return float(np.trapezoid(spec, periods) / (t_max - t_min))


def _parzen_smooth(amp: np.ndarray, df: float, bandwidth: float) -> np.ndarray:
    """Smooth an amplitude spectrum with a Parzen spectral window.

    W(f) = (3/4) u (sin(pi u f / 2) / (pi u f / 2))^4, with lag-window length u [s] chosen so
    that the equivalent bandwidth 280 / (151 u) equals ``bandwidth`` [Hz] (Ohsaki's convention
    in Japanese strong-motion practice); ``df`` is the bin width [Hz].
    """
    u = 280.0 / (151.0 * bandwidth)
    half = int(math.ceil(2.0 / (u * df)))  # W has its first zero at f = 2/u
    f = np.arange(-half, half + 1) * df
    x = np.pi * u * f / 2.0
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(x == 0.0, 1.0, (np.sin(x) / x) ** 4)
    w /= w.sum()
    padded = np.pad(amp, half, mode="reflect")
    return np.convolve(padded, w, mode="valid")


def dominant_frequency(
    acc: np.ndarray,
    dt: float,
    f_min: float = 0.05,
    f_max: float = 20.0,
    smoothing: float = 0.1,
    df_max: float = 0.005,
) -> float:
    """Predominant frequency fs [Hz]: where the Fourier amplitude of ``acc`` is largest.

    The record's mean is removed, it is zero-padded so that the FFT bin width is at most
    ``df_max`` (default 5 mHz; padding interpolates the spectrum of the finite record, it adds
    no information but stops the peak from snapping to the coarse 1/duration grid), and the
    amplitude spectrum is smoothed with a Parzen window of bandwidth ``smoothing`` [Hz]
    (default 0.1 Hz; 0 switches smoothing off). The smoothing makes fs a property of the band
    that carries the energy rather than of one spike of a noisy spectrum; for a single tone it
    does not move the peak (the window is symmetric). The peak is searched in
    [f_min, f_max] and refined by a parabola through the top bin and its neighbours.

    Parameters
    ----------
    acc : np.ndarray
        Acceleration [m/s^2] (for the paper: the structure-top absolute acceleration).
    dt : float
        Sampling interval [s].
    f_min, f_max : float
        Search band [Hz]; ``f_max`` is clipped to the Nyquist frequency.
    smoothing : float
        Parzen bandwidth [Hz]; 0 for the raw amplitude spectrum.
    df_max : float
        Largest FFT bin width after zero padding [Hz].

    Returns
    -------
    float
        Dominant frequency [Hz]; NaN for an all-zero record.

    References
    ----------
    [R25] Ohsaki (Parzen-window convention of Japanese strong-motion practice).

    Examples
    --------
    >>> dt = 0.01
    >>> acc = np.sin(2.0 * np.pi * 1.5 * np.arange(0.0, 20.0, dt))
    >>> round(dominant_frequency(acc, dt), 2)
    1.5
    >>> dominant_frequency(np.zeros(100), dt)
    nan
    """
    a = _as_record(acc, dt)
    a = a - a.mean()
    if not np.any(a):
        return float("nan")
    n = max(a.size, int(math.ceil(1.0 / (df_max * dt))))
    nfft = 1 << (n - 1).bit_length()
    amp = np.abs(np.fft.rfft(a, nfft))
    df = 1.0 / (nfft * dt)
    if smoothing > 0.0:
        amp = _parzen_smooth(amp, df, smoothing)
    freqs = np.arange(amp.size) * df
    f_hi = min(f_max, 0.5 / dt)
    band = np.nonzero((freqs >= f_min) & (freqs <= f_hi))[0]
    if band.size == 0:
        raise ValueError(f"no FFT bin in [{f_min}, {f_hi}] Hz")
    k = int(band[np.argmax(amp[band])])
    if 0 < k < amp.size - 1:
        y0, y1, y2 = amp[k - 1], amp[k], amp[k + 1]
        den = y0 - 2.0 * y1 + y2
        shift = 0.5 * (y0 - y2) / den if den != 0.0 else 0.0
        return float((k + shift) * df)
    return float(k * df)


@dataclass(frozen=True)
class Indices:
    """Structure-top response indices of one run (paper [R1] §3, Fig. 6).

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §3, Fig. 6 (PSA, PSV, PSD, SI, fs, T'eq).

    Examples
    --------
    >>> list(Indices().as_dict())
    ['psa', 'psa_rel', 'psv', 'psd', 'si', 'fs', 'teq_prime', 'residual']
    >>> Indices.units()["psa"], Indices.units()["teq_prime"]
    ('m/s^2', 's')
    """

    psa: float = quantity(float("nan"), "m/s^2", doc="peak absolute top acceleration")
    psa_rel: float = quantity(float("nan"), "m/s^2", doc="peak top acceleration relative to base")
    psv: float = quantity(float("nan"), "m/s", doc="peak top velocity relative to base")
    psd: float = quantity(float("nan"), "m", doc="peak top displacement relative to base")
    si: float = quantity(float("nan"), "m/s", doc="SI value of the top absolute acceleration")
    fs: float = quantity(float("nan"), "Hz", doc="dominant frequency of the top acceleration")
    teq_prime: float = quantity(float("nan"), "s", doc="T'eq = 2 pi sqrt(PSD / PSA)")
    residual: float = quantity(float("nan"), "m", doc="residual relative displacement at the end")

    def as_dict(self) -> dict[str, float]:
        """Field name -> value [SI units]."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def units(cls) -> dict[str, str]:
        """Field name -> SI unit string."""
        return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls)}


def structure_indices(
    dt: float,
    acc_abs: np.ndarray,
    acc_rel: np.ndarray,
    vel_rel: np.ndarray,
    disp_rel: np.ndarray,
    si_from: str = "abs",
    residual_window: float = 1.0,
) -> Indices:
    """Response indices of the structure top over the whole record.

    ``psa = max|acc_abs|`` (absolute top acceleration), ``psa_rel = max|acc_rel|``,
    ``psv = max|vel_rel|``, ``psd = max|disp_rel|`` (relative to the base), ``si`` and ``fs``
    from the top acceleration chosen by ``si_from``, ``teq_prime = 2 pi sqrt(psd / psa)``
    (the paper's equivalent period from the peaks, text after Eq. (2); NaN when psa = 0), and
    ``residual`` = mean relative displacement over the last ``residual_window`` seconds of the
    record (default 1 s, at least one sample; averaging removes the small free vibration left
    around the permanent offset of a yielded structure).

    The paper's Fig. 6 evaluates "PSA and PSD relative to the input acceleration point"; we keep
    both the absolute (``psa``, used for T'eq and Eq. (2)) and the relative (``psa_rel``) peak.

    Parameters
    ----------
    dt : float
        Sampling interval [s].
    acc_abs : np.ndarray
        Absolute top acceleration [m/s^2].
    acc_rel : np.ndarray
        Top acceleration relative to the base [m/s^2].
    vel_rel : np.ndarray
        Top velocity relative to the base [m/s].
    disp_rel : np.ndarray
        Top displacement relative to the base [m].
    si_from : str
        ``'abs'`` (default) or ``'rel'``: which acceleration feeds SI and fs.
    residual_window : float
        Averaging window at the end of the record for ``residual`` [s].

    Returns
    -------
    Indices

    References
    ----------
    [R1] Tokunaga, Narita & Goto 2021, §3 and the text after Eq. (2) (T'eq from the peaks).

    Examples
    --------
    A 1.5 Hz top motion with PSA 1 m/s^2 and PSD 0.1 m: ``T'eq = 2 pi sqrt(0.1 / 1)``:

    >>> dt = 0.01
    >>> t = np.arange(0.0, 20.0, dt)
    >>> acc = np.sin(2.0 * np.pi * 1.5 * t)
    >>> ind = structure_indices(dt, acc, acc, np.zeros_like(t), 0.1 * acc)
    >>> round(ind.psa, 6), round(ind.psd, 6), round(ind.teq_prime, 4), round(ind.fs, 2)
    (1.0, 0.1, 1.9869, 1.5)
    """
    if si_from not in ("abs", "rel"):
        raise ValueError(f"si_from={si_from!r}; valid values are 'abs' and 'rel'")
    a_abs = _as_record(acc_abs, dt, "acc_abs")
    a_rel = _as_record(acc_rel, dt, "acc_rel")
    v_rel = _as_record(vel_rel, dt, "vel_rel")
    d_rel = _as_record(disp_rel, dt, "disp_rel")
    psa = float(np.max(np.abs(a_abs)))
    psd = float(np.max(np.abs(d_rel)))
    top = a_abs if si_from == "abs" else a_rel
    n_tail = max(1, min(d_rel.size, int(round(residual_window / dt))))
    teq = 2.0 * math.pi * math.sqrt(psd / psa) if psa > 0.0 else float("nan")
    return Indices(
        psa=psa,
        psa_rel=float(np.max(np.abs(a_rel))),
        psv=float(np.max(np.abs(v_rel))),
        psd=psd,
        si=si_value(top, dt),
        fs=dominant_frequency(top, dt),
        teq_prime=teq,
        residual=float(np.mean(d_rel[-n_tail:])),
    )

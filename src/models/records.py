"""Accelerogram records and readers for K-NET/KiK-net ASCII, PEER AT2 and two-column text.

Every reader returns a :class:`Record`: a uniformly sampled acceleration history in SI units
(m/s², float64, read-only) with its sampling interval, provenance and header metadata. Malformed
input raises :class:`RecordError` with a one-line message naming the file, the line number where
relevant, what was expected and what was found.

Unit conversion uses :data:`UNITS_TO_SI` (1 gal = 0.01 m/s², 1 g = 9.80665 m/s², the standard
gravity of the CGPM 1901 definition used by PEER and NIED; [R28]).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from models.units import STANDARD_GRAVITY

__all__ = [
    "UNITS_TO_SI",
    "G",
    "FORMATS",
    "Record",
    "RecordError",
    "read_knet",
    "read_at2",
    "read_text",
    "read_record",
    "scale_to_pga",
]

G = STANDARD_GRAVITY  # [m/s^2], models.units
"""Standard gravity [m/s²]."""

UNITS_TO_SI: dict[str, float] = {"m/s2": 1.0, "gal": 0.01, "g": G}
"""Factor from each supported acceleration unit to m/s²."""

FORMATS: tuple[str, ...] = ("knet", "at2", "text")
"""File formats understood by :func:`read_record`."""

# Relative tolerance on the sampling interval of two-column text files (printing round-off).
_DT_RTOL = 1e-3
# Header PGA of a K-NET file vs. the data after offset removal: the header is printed with three
# decimals and its offset estimate may differ slightly from our whole-record mean: 1 % + 0.01 gal.
_KNET_PGA_RTOL = 0.01
_KNET_PGA_ATOL_GAL = 0.01


class RecordError(ValueError):
    """A record file is missing or malformed; the message is a single line naming the file.

    Examples
    --------
    >>> try:
    ...     read_text("no-such-file.txt")
    ... except RecordError as exc:
    ...     print(exc)
    no-such-file.txt: file not found
    """


@dataclass(frozen=True, eq=False)
class Record:
    """A uniformly sampled ground-acceleration history.

    Parameters
    ----------
    name : str
        Short identifier (e.g. ``"p695-kobe-nishiakashi-000"`` or the file stem).
    dt : float
        Sampling interval [s].
    acc : np.ndarray
        Acceleration [m/s²], 1-D float64. Stored as a read-only copy, so records that are
        cached and shared between cases cannot be modified in place.
    source : str
        File path, or package and record id, the data came from.
    synthetic : bool
        True for generated waves (sine, synthetic design-type waves); never an observed record.
    meta : dict
        Free-form metadata: station, component, original units, header PGA, seed, ...

    Examples
    --------
    >>> r = Record(name="pulse", dt=0.01, acc=[0.0, 1.0, -2.0, 0.0])
    >>> r.npts, r.duration, r.pga, r.acc.flags.writeable
    (4, 0.03, 2.0, False)
    >>> r.scaled(1.0).acc.tolist(), r.scaled(1.0).meta["scale_factor"]
    ([0.0, 0.5, -1.0, 0.0], 0.5)
    """

    name: str
    dt: float
    acc: np.ndarray
    source: str = ""
    synthetic: bool = False
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        acc = np.array(self.acc, dtype=np.float64, copy=True).reshape(-1)
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise RecordError(f"{self.name}: dt={self.dt!r} s must be a finite positive number")
        if acc.size == 0:
            raise RecordError(f"{self.name}: acceleration array is empty")
        if not np.all(np.isfinite(acc)):
            raise RecordError(f"{self.name}: acceleration contains non-finite values")
        acc.flags.writeable = False
        object.__setattr__(self, "acc", acc)
        object.__setattr__(self, "dt", float(self.dt))
        object.__setattr__(self, "meta", dict(self.meta))

    @property
    def npts(self) -> int:
        """Number of samples."""
        return int(self.acc.size)

    @property
    def time(self) -> np.ndarray:
        """Sample times [s], starting at 0."""
        return np.arange(self.acc.size, dtype=np.float64) * self.dt

    @property
    def duration(self) -> float:
        """Time from the first to the last sample [s]."""
        return (self.acc.size - 1) * self.dt

    @property
    def pga(self) -> float:
        """Peak absolute acceleration [m/s²]."""
        return float(np.max(np.abs(self.acc)))

    def scaled(self, target_pga: float) -> Record:
        """A copy of this record scaled so that its PGA equals ``target_pga`` [m/s²]."""
        meta = dict(self.meta)
        meta["scale_factor"] = target_pga / self.pga if self.pga > 0 else float("nan")
        meta["scaled_to_pga"] = float(target_pga)
        return dataclasses.replace(self, acc=scale_to_pga(self.acc, target_pga), meta=meta)


def scale_to_pga(acc: np.ndarray, target_pga: float) -> np.ndarray:
    """Scale an acceleration history to a target peak.

    Parameters
    ----------
    acc : np.ndarray
        Acceleration [m/s²].
    target_pga : float
        Wanted peak absolute acceleration [m/s²], >= 0.

    Returns
    -------
    np.ndarray
        ``acc * target_pga / max|acc|`` as a new float64 array [m/s²].

    Examples
    --------
    >>> scale_to_pga(np.array([0.0, 2.0, -4.0]), 1.0).tolist()
    [0.0, 0.5, -1.0]
    """
    a = np.asarray(acc, dtype=np.float64)
    if not (math.isfinite(target_pga) and target_pga >= 0.0):
        raise ValueError(f"target_pga={target_pga!r} m/s2 is out of range; valid range is [0, inf)")
    peak = float(np.max(np.abs(a))) if a.size else 0.0
    if peak == 0.0:
        raise ValueError("cannot scale an all-zero acceleration history to a target PGA")
    return a * (target_pga / peak)


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------
def _read_lines(path: str | os.PathLike) -> tuple[str, list[str]]:
    p = os.fspath(path)
    if not os.path.isfile(p):
        raise RecordError(f"{p}: file not found")
    try:
        with open(p, encoding="utf-8", errors="replace") as fh:
            return p, fh.read().splitlines()
    except OSError as exc:
        raise RecordError(f"{p}: cannot read file ({exc.strerror})") from None


def _stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def _parse_numbers(p: str, lines: list[str], start: int, kind: str) -> list[str]:
    """Split lines[start:] into tokens, checking each is a number; blank lines are skipped."""
    tokens: list[str] = []
    for i in range(start, len(lines)):
        parts = lines[i].replace(",", " ").split()
        for tok in parts:
            try:
                float(tok)
            except ValueError:
                raise RecordError(f"{p}: line {i + 1}: expected {kind}, found {tok!r}") from None
        tokens.extend(parts)
    return tokens


# ---------------------------------------------------------------------------------------------
# K-NET / KiK-net ASCII
# ---------------------------------------------------------------------------------------------
_KNET_KEYS = {
    "origin time": "origin_time",
    "lat.": "lat",
    "long.": "long",
    "depth. (km)": "depth_km",
    "mag.": "magnitude",
    "station code": "station",
    "station lat.": "station_lat",
    "station long.": "station_long",
    "station height(m)": "station_height_m",
    "record time": "record_time",
    "sampling freq(hz)": "sampling_freq",
    "duration time(s)": "duration_s",
    "dir.": "component",
    "scale factor": "scale_factor",
    "max. acc. (gal)": "max_acc_gal",
    "last correction": "last_correction",
    "memo.": "memo",
}


def read_knet(path: str | os.PathLike) -> Record:
    """Read a K-NET / KiK-net ASCII file (one component).

    The header is a block of ``Key  value`` lines (``Origin Time``, ``Station Code``,
    ``Sampling Freq(Hz) 100Hz``, ``Scale Factor 7845(gal)/8223790``, ``Max. Acc. (gal)``,
    ``Last Correction``, ``Memo.``), followed by integer counts, normally 8 per line.

    Processing: counts × scale factor gives gal; gal is converted to m/s²; the offset is removed
    by subtracting the mean of the whole record (the files carry the digitiser's offset; the mean
    of the whole record is the simplest, reproducible estimate of it). The header
    ``Max. Acc. (gal)`` is then checked against the peak of the offset-removed data
    (1 % + 0.01 gal).

    Parameters
    ----------
    path : str or os.PathLike
        File path.

    Returns
    -------
    Record
        Acceleration [m/s²]; ``meta`` holds the header fields, ``original_units='gal'`` and
        ``offset_gal`` (the mean that was removed).

    Raises
    ------
    RecordError
        Missing file, missing scale factor or sampling rate, non-numeric or empty data, or a
        header peak that disagrees with the data.

    Examples
    --------
    A tiny K-NET file at 100 Hz, 1 gal per count (offset 0):

    >>> import tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> path = os.path.join(d.name, "st01.txt")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("\\n".join(["Station Code      ST01", "Sampling Freq(Hz) 100Hz",
    ...                              "Dir.              N-S", "Scale Factor      1(gal)/1",
    ...                              "Max. Acc. (gal)   3", "Memo.", "1 -1 3 -3 1 -1 0 0"]))
    >>> r = read_knet(path)
    >>> r.name, r.dt, round(r.pga, 9), r.meta["original_units"]
    ('ST01-N-S', 0.01, 0.03, 'gal')
    >>> d.cleanup()
    """
    p, lines = _read_lines(path)
    meta: dict[str, Any] = {"format": "knet", "original_units": "gal"}
    data_start = None
    for i, line in enumerate(lines):
        low = line.strip().lower()
        matched = False
        # longest key first so "station lat." wins over "lat."
        for key in sorted(_KNET_KEYS, key=len, reverse=True):
            if low.startswith(key):
                meta[_KNET_KEYS[key]] = line.strip()[len(key) :].strip()
                matched = True
                if key == "memo.":
                    data_start = i + 1
                break
        if data_start is not None:
            break
        if not matched:
            # First non-header line: the data begin here (a file without a Memo. line).
            if low and re.match(r"^[+-]?\d", low):
                data_start = i
                break
            if low:
                raise RecordError(
                    f"{p}: line {i + 1}: expected a K-NET header line or integer data, "
                    f"found {line.strip()[:40]!r}"
                )
    if data_start is None:
        data_start = len(lines)

    freq_text = meta.get("sampling_freq")
    if not freq_text:
        raise RecordError(f"{p}: expected a 'Sampling Freq(Hz)' header line, found none")
    m = re.match(r"^\s*([0-9.]+)\s*(hz)?\s*$", freq_text, re.IGNORECASE)
    if not m or float(m.group(1)) <= 0:
        raise RecordError(
            f"{p}: 'Sampling Freq(Hz)': expected a positive rate like '100Hz', found {freq_text!r}"
        )
    fs = float(m.group(1))

    sf_text = meta.get("scale_factor")
    if not sf_text:
        raise RecordError(f"{p}: expected a 'Scale Factor' header line like '7845(gal)/8223790', found none")
    m = re.match(r"^\s*([0-9.eE+-]+)\s*\(gal\)\s*/\s*([0-9.eE+-]+)\s*$", sf_text, re.IGNORECASE)
    if not m or float(m.group(2)) == 0:
        raise RecordError(f"{p}: 'Scale Factor': expected '<num>(gal)/<den>', found {sf_text!r}")
    scale = float(m.group(1)) / float(m.group(2))  # gal per count

    tokens = _parse_numbers(p, lines, data_start, "integer counts")
    if not tokens:
        raise RecordError(f"{p}: expected acceleration counts after the header, found no data")
    counts = np.array(tokens, dtype=np.float64)
    gal = counts * scale
    offset = float(gal.mean())
    gal = gal - offset

    peak_header = meta.get("max_acc_gal")
    if peak_header:
        try:
            peak_h = float(peak_header)
        except ValueError:
            raise RecordError(f"{p}: 'Max. Acc. (gal)': expected a number, found {peak_header!r}") from None
        peak_d = float(np.max(np.abs(gal)))
        if abs(peak_d - peak_h) > _KNET_PGA_RTOL * peak_h + _KNET_PGA_ATOL_GAL:
            raise RecordError(
                f"{p}: header Max. Acc. {peak_h:g} gal disagrees with the data peak "
                f"{peak_d:.3f} gal (after offset removal; tolerance 1 %)"
            )
        meta["max_acc_gal"] = peak_h
    meta["sampling_freq_hz"] = fs
    meta["scale_factor_gal_per_count"] = scale
    meta["offset_gal"] = offset
    name = meta.get("station") or _stem(p)
    comp = meta.get("component")
    if comp:
        name = f"{name}-{comp}"
    return Record(
        name=name,
        dt=1.0 / fs,
        acc=gal * UNITS_TO_SI["gal"],
        source=p,
        synthetic=False,
        meta=meta,
    )


# ---------------------------------------------------------------------------------------------
# PEER AT2
# ---------------------------------------------------------------------------------------------
_NEW_AT2 = re.compile(r"NPTS\s*=\s*(?P<n>\d+)\s*,?\s*DT\s*=\s*(?P<dt>[0-9.eE+-]+)", re.IGNORECASE)
_OLD_AT2 = re.compile(r"^\s*(?P<n>\d+)\s+(?P<dt>[0-9.eE+-]+)\s+NPTS\s*,?\s*DT", re.IGNORECASE)


def read_at2(path: str | os.PathLike) -> Record:
    """Read a PEER NGA ``.AT2`` file (values in g, 4 header lines).

    Both header styles are accepted on line 4:

    * NGA-West2: ``NPTS=   5000, DT=   .0050 SEC``
    * old NGA:   ``5000    0.00500    NPTS, DT``

    The number of values must equal NPTS (a truncated file raises). Values are converted from g
    to m/s² with g = 9.80665 m/s²; no baseline correction is applied (PEER data are processed).

    Parameters
    ----------
    path : str or os.PathLike
        File path.

    Returns
    -------
    Record
        Acceleration [m/s²]; ``meta`` holds the title lines, ``npts`` and
        ``original_units='g'``.

    Raises
    ------
    RecordError
        Missing file, missing/garbled NPTS-DT line, unit other than g, non-numeric values, or a
        value count different from NPTS.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> path = os.path.join(d.name, "rec.at2")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("\\n".join(["PEER NGA STRONG MOTION DATABASE RECORD",
    ...                              "TEST 1999, STATION, 000",
    ...                              "ACCELERATION TIME SERIES IN UNITS OF G",
    ...                              "NPTS=    4, DT=   .0100 SEC", " 0.0 0.1 -0.2 0.0"]))
    >>> r = read_at2(path)
    >>> r.name, r.dt, r.acc.tolist()  # g -> m/s^2
    ('rec', 0.01, [0.0, 0.980665, -1.96133, 0.0])
    >>> d.cleanup()
    """
    p, lines = _read_lines(path)
    if len(lines) < 4:
        raise RecordError(f"{p}: expected 4 header lines then data, found {len(lines)} line(s)")
    units_line = lines[2]
    m_units = re.search(r"UNITS\s+OF\s+(\S+)", units_line, re.IGNORECASE)
    if m_units and m_units.group(1).upper().rstrip(".") != "G":
        raise RecordError(f"{p}: line 3: expected acceleration in units of G, found {m_units.group(1)!r}")
    hdr = lines[3]
    m = _NEW_AT2.search(hdr) or _OLD_AT2.search(hdr)
    if not m:
        raise RecordError(
            f"{p}: line 4: expected 'NPTS=<n>, DT=<dt> SEC' or '<n> <dt> NPTS, DT', "
            f"found {hdr.strip()[:60]!r}"
        )
    npts = int(m.group("n"))
    try:
        dt = float(m.group("dt"))
    except ValueError:
        raise RecordError(f"{p}: line 4: expected a number for DT, found {m.group('dt')!r}") from None
    if not dt > 0:
        raise RecordError(f"{p}: line 4: expected DT > 0 s, found {dt!r}")
    tokens = _parse_numbers(p, lines, 4, "acceleration values in g")
    if len(tokens) != npts:
        raise RecordError(
            f"{p}: expected NPTS={npts} values, found {len(tokens)}"
            + (" (file truncated?)" if len(tokens) < npts else "")
        )
    if npts == 0:
        raise RecordError(f"{p}: expected acceleration values, found NPTS=0")
    acc_g = np.array(tokens, dtype=np.float64)
    meta = {
        "format": "at2",
        "original_units": "g",
        "title": lines[1].strip(),
        "database": lines[0].strip(),
        "npts": npts,
        "header_style": "new" if _NEW_AT2.search(hdr) else "old",
    }
    return Record(name=_stem(p), dt=dt, acc=acc_g * UNITS_TO_SI["g"], source=p, synthetic=False, meta=meta)


# ---------------------------------------------------------------------------------------------
# two-column text
# ---------------------------------------------------------------------------------------------
def read_text(path: str | os.PathLike, units: str = "m/s2") -> Record:
    """Read a two-column text file: time [s] and acceleration in ``units``.

    Columns are separated by whitespace or commas; ``#`` starts a comment (whole line or
    trailing). Time must increase strictly with a uniform step (relative tolerance 1e-3, for
    printing round-off); the record keeps that step and starts at t = 0 (the first time is
    kept in ``meta['t0']``).

    Parameters
    ----------
    path : str or os.PathLike
        File path.
    units : str
        Acceleration unit of column 2: ``'m/s2'``, ``'gal'`` or ``'g'``.

    Returns
    -------
    Record
        Acceleration [m/s²].

    Raises
    ------
    RecordError
        Missing file, unknown units, a line without exactly two numbers, fewer than two
        samples, non-monotonic or non-uniform time.

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> path = os.path.join(d.name, "wave.txt")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("# t [s], a [gal]\\n0.00 0\\n0.01 50\\n0.02 -100\\n0.03 0\\n")
    >>> r = read_text(path, units="gal")
    >>> r.dt, r.acc.tolist()
    (0.01, [0.0, 0.5, -1.0, 0.0])
    >>> d.cleanup()
    """
    p = os.fspath(path)
    if units not in UNITS_TO_SI:
        raise RecordError(f"{p}: units={units!r} is not supported; valid units are {', '.join(UNITS_TO_SI)}")
    p, lines = _read_lines(p)
    t: list[float] = []
    a: list[float] = []
    line_no: list[int] = []
    for i, raw in enumerate(lines):
        line = raw.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) != 2:
            raise RecordError(
                f"{p}: line {i + 1}: expected 2 columns (time, acceleration), found {len(parts)}"
            )
        try:
            t.append(float(parts[0]))
            a.append(float(parts[1]))
        except ValueError:
            raise RecordError(f"{p}: line {i + 1}: expected two numbers, found {line[:40]!r}") from None
        line_no.append(i + 1)
    if len(t) < 2:
        raise RecordError(f"{p}: expected at least 2 samples, found {len(t)}")
    tt = np.array(t)
    steps = np.diff(tt)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        k = int(bad[0])
        raise RecordError(
            f"{p}: line {line_no[k + 1]}: expected increasing time, found t={tt[k + 1]:g} s "
            f"after t={tt[k]:g} s"
        )
    dt = float((tt[-1] - tt[0]) / (tt.size - 1))
    dev = np.abs(steps - dt)
    k = int(np.argmax(dev))
    if dev[k] > _DT_RTOL * dt:
        raise RecordError(
            f"{p}: line {line_no[k + 1]}: expected a uniform time step of {dt:.6g} s, found {steps[k]:.6g} s"
        )
    meta = {"format": "text", "original_units": units, "t0": float(tt[0])}
    return Record(
        name=_stem(p),
        dt=dt,
        acc=np.array(a) * UNITS_TO_SI[units],
        source=p,
        synthetic=False,
        meta=meta,
    )


def read_record(path: str | os.PathLike, format: str, units: str | None = None) -> Record:
    """Read an accelerogram file in one of :data:`FORMATS`.

    Parameters
    ----------
    path : str or os.PathLike
        File path.
    format : str
        ``'knet'`` (K-NET/KiK-net ASCII), ``'at2'`` (PEER NGA) or ``'text'`` (two columns).
    units : str, optional
        Acceleration unit for ``'text'`` (default ``'m/s2'``); ignored by ``'knet'`` (gal)
        and ``'at2'`` (g), whose units are fixed by the format.

    Returns
    -------
    Record
        Acceleration [m/s²].

    Examples
    --------
    >>> import tempfile
    >>> d = tempfile.TemporaryDirectory()
    >>> path = os.path.join(d.name, "wave.txt")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("0.0 0.0\\n0.5 0.2\\n1.0 -0.1\\n")
    >>> read_record(path, "text").acc.tolist()
    [0.0, 0.2, -0.1]
    >>> try:
    ...     read_record(path, "sac")
    ... except RecordError as exc:
    ...     print(str(exc).split(": ", 1)[1])
    format='sac' is not supported; valid formats are knet, at2, text
    >>> d.cleanup()
    """
    p = os.fspath(path)
    if format not in FORMATS:
        raise RecordError(f"{p}: format={format!r} is not supported; valid formats are {', '.join(FORMATS)}")
    if not os.path.isfile(p):
        raise RecordError(f"{p}: file not found")
    if format == "knet":
        return read_knet(p)
    if format == "at2":
        return read_at2(p)
    return read_text(p, units or "m/s2")

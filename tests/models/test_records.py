"""Accelerogram readers: K-NET/KiK-net ASCII, PEER AT2 (both header styles), two-column text.

Every sample file is written by the tests into ``tmp_path``; the expected values follow from
the numbers written, so each check can fail.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from models.records import (
    UNITS_TO_SI,
    G,
    Record,
    RecordError,
    read_at2,
    read_knet,
    read_record,
    read_text,
    scale_to_pga,
)

# ---------------------------------------------------------------------------------------------
# sample writers
# ---------------------------------------------------------------------------------------------
KNET_NUM, KNET_DEN = 7845.0, 8223790.0  # a typical K-NET scale factor [gal per count]


def _knet_counts(n: int = 203) -> np.ndarray:
    t = np.arange(n) * 0.01
    return np.round(50000 * np.sin(2 * np.pi * 1.3 * t) * np.exp(-t) + 1234).astype(int)


def write_knet(
    path: Path,
    counts: np.ndarray,
    *,
    scale: str | None = None,
    freq: str | None = "100Hz",
    max_acc: float | None = None,
    bad_token: str | None = None,
) -> Path:
    if max_acc is None:
        gal = counts * (KNET_NUM / KNET_DEN)
        max_acc = float(np.max(np.abs(gal - gal.mean())))
    lines = [
        "Origin Time       1995/01/17 05:46:00",
        "Lat.              34.595",
        "Long.             135.035",
        "Depth. (km)       16",
        "Mag.              7.3",
        "Station Code      HYG999",
        "Station Lat.      34.6900",
        "Station Long.     135.1900",
        "Station Height(m) 10",
        "Record Time       1995/01/17 05:46:10",
    ]
    if freq is not None:
        lines.append(f"Sampling Freq(Hz) {freq}")
    lines += ["Duration Time(s)  3", "Dir.              N-S"]
    if scale is None:
        lines.append(f"Scale Factor      {KNET_NUM:.0f}(gal)/{KNET_DEN:.0f}")
    elif scale != "missing":
        lines.append(f"Scale Factor      {scale}")
    lines += [f"Max. Acc. (gal)   {max_acc:.3f}", "Last Correction   1995/01/17 05:46:00", "Memo."]
    for i in range(0, counts.size, 8):
        chunk = [f"{c:7d}" for c in counts[i : i + 8]]
        if bad_token is not None and i == 16:
            chunk[3] = bad_token
        lines.append(" ".join(chunk))
    path.write_text("\n".join(lines) + "\n")
    return path


def write_at2(
    path: Path, acc_g: np.ndarray, dt: float, *, style: str = "new", npts: int | None = None
) -> Path:
    n = acc_g.size if npts is None else npts
    if style == "new":
        head = [
            "PEER NGA STRONG MOTION DATABASE RECORD",
            "Kobe Japan, 1/16/1995, Test Station, 000",
            "ACCELERATION TIME SERIES IN UNITS OF G",
            f"NPTS=  {n:5d}, DT=   {dt:.4f} SEC".replace("0.", " .", 1),
        ]
    else:
        head = [
            "PEER STRONG MOTION DATABASE RECORD. PROCESSING BY PACIFIC ENGINEERING.",
            "KOBE 01/16/95 2046, TEST STATION, 000 (CUE)",
            "ACCELERATION TIME HISTORY IN UNITS OF G",
            f" {n:5d}    {dt:.5f}    NPTS, DT",
        ]
    body = []
    for i in range(0, acc_g.size, 5):
        body.append("".join(f"{v:15.7E}" for v in acc_g[i : i + 5]))
    path.write_text("\n".join(head + body) + "\n")
    return path


def _one_line_naming(err: pytest.ExceptionInfo, path: Path) -> str:
    msg = str(err.value)
    assert "\n" not in msg
    assert str(path) in msg
    return msg


# ---------------------------------------------------------------------------------------------
# K-NET
# ---------------------------------------------------------------------------------------------
def test_knet_scale_units_offset_and_header(tmp_path):
    counts = _knet_counts()
    p = write_knet(tmp_path / "HYG9999501170546.NS", counts)
    rec = read_knet(p)
    gal = counts * KNET_NUM / KNET_DEN
    expected = (gal - gal.mean()) * 0.01
    assert rec.dt == pytest.approx(0.01)
    assert rec.acc.dtype == np.float64
    np.testing.assert_allclose(rec.acc, expected, rtol=0, atol=1e-12)
    assert abs(rec.acc.mean()) < 1e-12  # offset removed
    assert rec.meta["offset_gal"] == pytest.approx(gal.mean())
    assert rec.meta["station"] == "HYG999"
    assert rec.meta["component"] == "N-S"
    assert rec.meta["max_acc_gal"] == pytest.approx(rec.pga * 100, abs=1e-3)
    assert rec.name == "HYG999-N-S"
    assert not rec.synthetic
    assert rec.duration == pytest.approx((counts.size - 1) * 0.01)
    # read_record dispatches to the same reader
    np.testing.assert_array_equal(read_record(p, "knet").acc, rec.acc)


def test_knet_header_peak_mismatch_raises(tmp_path):
    p = write_knet(tmp_path / "peak.NS", _knet_counts(), max_acc=999.0)
    with pytest.raises(RecordError) as err:
        read_knet(p)
    assert "Max. Acc." in _one_line_naming(err, p)


def test_knet_missing_scale_factor(tmp_path):
    p = write_knet(tmp_path / "noscale.EW", _knet_counts(), scale="missing")
    with pytest.raises(RecordError) as err:
        read_knet(p)
    assert "Scale Factor" in _one_line_naming(err, p)


def test_knet_garbled_scale_factor(tmp_path):
    p = write_knet(tmp_path / "badscale.EW", _knet_counts(), scale="7845/8223790 counts")
    with pytest.raises(RecordError) as err:
        read_knet(p)
    assert "Scale Factor" in _one_line_naming(err, p)


def test_knet_missing_sampling_rate(tmp_path):
    p = write_knet(tmp_path / "nofreq.UD", _knet_counts(), freq=None)
    with pytest.raises(RecordError) as err:
        read_knet(p)
    assert "Sampling Freq" in _one_line_naming(err, p)


def test_knet_non_numeric_data_line(tmp_path):
    p = write_knet(tmp_path / "bad.NS", _knet_counts(), bad_token="12a4")
    with pytest.raises(RecordError) as err:
        read_knet(p)
    msg = _one_line_naming(err, p)
    # header is 17 lines; data line 3 (counts 16..23) is file line 20
    assert "line 20" in msg and "'12a4'" in msg


def test_knet_empty_data(tmp_path):
    p = write_knet(tmp_path / "empty.NS", np.array([], dtype=int), max_acc=0.0)
    with pytest.raises(RecordError) as err:
        read_knet(p)
    assert "no data" in _one_line_naming(err, p)


# ---------------------------------------------------------------------------------------------
# AT2
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("style", ["new", "old"])
def test_at2_both_header_styles(tmp_path, style):
    dt = 0.005
    acc_g = 0.3 * np.sin(2 * np.pi * 2.0 * np.arange(23) * dt)
    p = write_at2(tmp_path / f"{style}.AT2", acc_g, dt, style=style)
    rec = read_at2(p)
    assert rec.dt == pytest.approx(dt)
    assert rec.npts == 23
    assert rec.meta["header_style"] == style
    assert rec.meta["original_units"] == "g"
    np.testing.assert_allclose(rec.acc, acc_g * 9.80665, rtol=1e-6, atol=1e-12)
    assert rec.name == style
    np.testing.assert_array_equal(read_record(p, "at2").acc, rec.acc)


def test_at2_truncated_names_expected_and_found(tmp_path):
    acc_g = np.linspace(-0.1, 0.1, 17)
    p = write_at2(tmp_path / "trunc.AT2", acc_g, 0.01, npts=20)
    with pytest.raises(RecordError) as err:
        read_at2(p)
    msg = _one_line_naming(err, p)
    assert "NPTS=20" in msg and "found 17" in msg


def test_at2_garbled_npts_line(tmp_path):
    p = tmp_path / "garbled.AT2"
    p.write_text(
        "PEER\ntitle\nACCELERATION TIME SERIES IN UNITS OF G\nNUMBER OF POINTS 5\n0.1 0.2 0.3 0.4 0.5\n"
    )
    with pytest.raises(RecordError) as err:
        read_at2(p)
    assert "line 4" in _one_line_naming(err, p)


def test_at2_wrong_units(tmp_path):
    p = tmp_path / "cms.AT2"
    p.write_text(
        "PEER\ntitle\nACCELERATION TIME SERIES IN UNITS OF CM/S/S\n"
        "NPTS=  5, DT=   .0100 SEC\n0.1 0.2 0.3 0.4 0.5\n"
    )
    with pytest.raises(RecordError) as err:
        read_at2(p)
    assert "units of G" in _one_line_naming(err, p)


# ---------------------------------------------------------------------------------------------
# text
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("units", ["m/s2", "gal", "g"])
def test_text_units_and_comments(tmp_path, units):
    t = np.arange(11) * 0.02
    a = np.cos(t)
    lines = ["# time [s]  acc", ""] + [f"{ti:.2f}, {ai:.9f}  # c" for ti, ai in zip(t, a, strict=True)]
    p = tmp_path / "rec.txt"
    p.write_text("\n".join(lines) + "\n")
    rec = read_text(p, units)
    assert rec.dt == pytest.approx(0.02)
    np.testing.assert_allclose(rec.acc, a * UNITS_TO_SI[units], rtol=1e-8)
    assert rec.meta["original_units"] == units
    np.testing.assert_array_equal(read_record(p, "text", units).acc, rec.acc)


def test_text_non_uniform_dt(tmp_path):
    t = [0.0, 0.01, 0.02, 0.035, 0.045, 0.055]
    p = tmp_path / "nonuni.txt"
    p.write_text("".join(f"{ti} 0.0\n" for ti in t))
    with pytest.raises(RecordError) as err:
        read_text(p, "m/s2")
    assert "uniform time step" in _one_line_naming(err, p)


def test_text_non_monotonic(tmp_path):
    p = tmp_path / "back.txt"
    p.write_text("0.0 0\n0.01 0\n0.005 0\n0.03 0\n")
    with pytest.raises(RecordError) as err:
        read_text(p)
    msg = _one_line_naming(err, p)
    assert "line 3" in msg and "increasing" in msg


def test_text_wrong_column_count(tmp_path):
    p = tmp_path / "three.txt"
    p.write_text("0.0 0 1\n")
    with pytest.raises(RecordError) as err:
        read_text(p)
    assert "2 columns" in _one_line_naming(err, p)


def test_text_unknown_units(tmp_path):
    p = tmp_path / "ok.txt"
    p.write_text("0 0\n0.01 1\n")
    with pytest.raises(RecordError) as err:
        read_text(p, "cm/s2")
    assert "m/s2, gal, g" in _one_line_naming(err, p)


# ---------------------------------------------------------------------------------------------
# dispatch, Record, scaling
# ---------------------------------------------------------------------------------------------
def test_unknown_format_and_missing_file(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("0 0\n0.01 1\n")
    with pytest.raises(RecordError) as err:
        read_record(p, "sac")
    assert "knet, at2, text" in _one_line_naming(err, p)
    missing = tmp_path / "nope.AT2"
    for fmt in ("at2", "knet", "text"):
        with pytest.raises(RecordError) as err:
            read_record(missing, fmt)
        assert "file not found" in _one_line_naming(err, missing)


def test_record_properties_and_scaling():
    acc = np.array([0.0, 1.0, -3.0, 2.0])
    rec = Record(name="r", dt=0.5, acc=acc, source="test")
    np.testing.assert_array_equal(rec.time, [0.0, 0.5, 1.0, 1.5])
    assert rec.duration == 1.5
    assert rec.pga == 3.0
    with pytest.raises(ValueError):
        rec.acc[0] = 1.0  # read-only, safe to cache
    acc[1] = 99.0  # the record holds its own copy
    assert rec.acc[1] == 1.0
    s = rec.scaled(6.0)
    assert s.pga == pytest.approx(6.0)
    np.testing.assert_allclose(s.acc, 2.0 * rec.acc)
    assert s.meta["scale_factor"] == pytest.approx(2.0)
    np.testing.assert_allclose(scale_to_pga(acc, 1.0), acc / 99.0)
    with pytest.raises(ValueError):
        scale_to_pga(np.zeros(3), 1.0)
    with pytest.raises(ValueError):
        scale_to_pga(acc, -1.0)
    assert G == UNITS_TO_SI["g"] == 9.80665

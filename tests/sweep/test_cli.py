"""The real command line: respond / config / waves, and its bad-input contract."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sweep.cli import main

KEYS = ["psa", "psa_rel", "psv", "psd", "si", "fs", "teq_prime", "residual"]


@pytest.fixture
def text_record(tmp_path):
    dt = 0.01
    t = np.arange(0, 20, dt)
    a = np.sin(2 * math.pi * 1.2 * t) * np.minimum(1, t / 2) * np.exp(-np.maximum(0, t - 10) / 3)
    path = tmp_path / "rec.txt"
    np.savetxt(path, np.c_[t, a], header="time [s]  acc [m/s2]")
    return path


def test_respond_cli_subprocess_json(text_record, tmp_path):
    """The documented example, through the installed console entry point."""
    png = tmp_path / "loop.png"
    cmd = [sys.executable, "-m", "sweep.cli", "respond", f"wave.path={text_record}", "wave.format=text",
           "wave.units=m/s2", "wave.scale_to_pga=4.0", "structure.feq=1.0", "structure.khy=0.3",
           "structure.khmax=0.45", "--plot", str(png)]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert list(data) == KEYS
    assert data["psa"] > 0 and data["psd"] > 0
    assert png.stat().st_size > 10_000


def test_respond_linear_matches_structure_model(text_record, capsys):
    assert main(["respond", f"wave.path={text_record}", "structure.khy=linear", "structure.feq=1.2"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["fs"] == pytest.approx(1.2, abs=0.1)
    assert data["teq_prime"] == pytest.approx(2 * math.pi * math.sqrt(data["psd"] / data["psa"]))


def test_respond_builtin_sine(capsys):
    assert main(["respond", "wave=sine", "wave.frequency=1.0", "wave.amplitude_gal=200",
                 "structure.khy=linear", "structure.feq=3.0"]) == 0
    data = json.loads(capsys.readouterr().out)
    # a stiff structure (3 Hz) under a 1 Hz sine: the top follows the ground, PSA ≈ 2 m/s^2 * DAF
    daf = 1 / abs(1 - (1 / 3) ** 2)
    assert data["psa"] == pytest.approx(2.0 * daf, rel=0.05)


def _truncated_at2(tmp_path):
    p = tmp_path / "short.at2"
    p.write_text("PEER NGA STRONG MOTION DATABASE RECORD\nTEST 1995, STATION, 000\n"
                 "ACCELERATION TIME SERIES IN UNITS OF G\nNPTS=   100, DT=   .0100 SEC\n"
                 + "  .1000000E-02  .2000000E-02  .3000000E-02  .4000000E-02  .5000000E-02\n" * 3)
    return p


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["wave.path=/nonexistent/rec.txt"], ["wave.path", "/nonexistent/rec.txt"]),
        (["wave.path=REC", "wave.format=xyz"], ["wave.format", "xyz"]),
        (["wave.path=AT2", "wave.format=at2"], ["100", "15"]),
        (["structure.feq=0"], ["structure.feq=0", "Hz", "(0, 20]"]),
        (["structure.khy=0.5", "structure.khmax=0.3"], ["structure.khmax=0.3"]),
        (["structure.bogus=1"], ["structure.bogus", "unknown key"]),
        (["wave.units=furlong"], ["wave.units", "furlong"]),
    ],
)
def test_bad_input_exit_2_one_line(args, fragments, text_record, tmp_path, capsys):
    at2 = _truncated_at2(tmp_path)
    args = [a.replace("=REC", f"={text_record}").replace("=AT2", f"={at2}") for a in args]
    code = main(["respond", *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    for frag in fragments:
        assert frag in err


def test_unknown_command_and_config(capsys):
    assert main(["config", "structure=linear"]) == 0
    out = capsys.readouterr().out
    assert "khy: linear" in out and "# hash:" in out
    assert main(["waves"]) == 0
    assert "sine" in capsys.readouterr().out.split()


SIM_KEYS = ["derailed", "t_derail", "x_derail", "derail_wheelset", "max_lateral", "max_lift", "psa",
            "psa_rel", "psv", "psd", "si", "fs", "teq_prime", "duration", "n_steps", "wall_time"]


def test_simulate_cli_derailing_case_json_plot_netcdf(tmp_path, capsys):
    png, nc = tmp_path / "run.png", tmp_path / "run.nc"
    code = main(["simulate", "vehicle=A", "speed_kmh=260", "wave=sine", "wave.frequency=1.0",
                 "wave.amplitude_gal=900", "structure.feq=1.0", "structure.khy=0.3",
                 "--plot", str(png), "--netcdf", str(nc)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert list(data) == SIM_KEYS
    assert data["derailed"] is True and 0 < data["t_derail"] < data["duration"]
    assert data["max_lateral"] >= 0.07
    assert data["derail_wheelset"] in (0, 1, 2, 3) and data["x_derail"] > 0.0
    assert png.stat().st_size > 10_000
    import xarray as xr

    ds = xr.open_dataset(nc)
    assert ds.lateral.attrs["units"] == "m"
    assert "config_hash" in ds.attrs
    assert ds.sizes["wheelset"] == 4 and ds.sizes["wheel"] == 8


def test_simulate_cli_bad_vehicle_exit_2(capsys):
    assert main(["simulate", "vehicle=Z"]) == 2
    err = capsys.readouterr().err.strip()
    assert "vehicle=Z" in err and len(err.splitlines()) == 1


def test_modes_command_prints_json_with_the_modes_and_the_critical_speed(capsys):
    import json

    from sweep.cli import main

    assert main(["modes", "vehicle=A", "speed_kmh=260", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    names = [m["name"] for m in data["modes"]]
    assert names[0] == "body lower sway" and "body bounce" in names
    assert all(set(m) == {"name", "frequency_hz", "damping_ratio"} for m in data["modes"])
    freqs = [m["frequency_hz"] for m in data["modes"]]
    assert freqs == sorted(freqs) and 0.3 < freqs[0] < 1.0
    assert data["critical_speed_kmh"] is None  # A: stable up to 540 km/h
    assert main(["modes", "vehicle=A", "speed_kmh=-5"]) == 2  # bad input: one line, exit 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "speed_kmh" in err[0]

"""Study grids -> Plan: the paper counts, blocks tile the cube, bad grids fail in one line."""

import numpy as np
import pytest

from models.params import ParameterError
from sweep.cli import main
from sweep.config import ConfigError, compose
from sweep.engine.run import build
from sweep.studies.grid import plan


def _plan(overrides):
    return build(overrides)[1]


def test_paper_counts_match_table1():
    p = _plan(["preset=paper"])
    counts = {k: s.n_cases for k, s in p.studies.items()}
    assert counts == {"vibration": 75_600, "differential": 15_120, "coupled": 119_070}
    assert p.n_cases == 209_790
    assert p.studies["vibration"].shape == (1, 3, 30, 14, 60)
    assert p.studies["differential"].shape == (3, 14, 20, 18)
    assert p.studies["coupled"].shape == (3, 3, 18, 5, 7, 21)


def test_plan_cli_prints_counts_dims_and_core_hours(capsys):
    assert main(["plan", "preset=paper"]) == 0
    out = capsys.readouterr().out
    for text in ["75,600", "15,120", "119,070", "209,790", "core-h", "feq(30)", "angle(18)",
                 "phase(7)"]:
        assert text in out


@pytest.mark.parametrize("preset", ["smoke", "quick", "paper"])
def test_blocks_tile_the_cube_in_whole_lines(preset):
    for sp in _plan([f"preset={preset}"]).studies.values():
        seen = np.zeros(sp.shape, int)
        for b in sp.blocks():
            sl = sp.block_slices(b)
            seen[sl] += 1
            assert sl[sp.line_axis] == slice(0, sp.shape[sp.line_axis])  # whole lines
            for s, c in zip(sl, sp.chunks, strict=True):
                assert s.start % c == 0
        assert (seen == 1).all()


def test_vibration_amplitude_is_2d_with_sine_ladder_and_padding():
    p = _plan(["preset=smoke", "study=vibration", "study.vibration.sine_frequencies=[1.0]",
               "study.vibration.steps=8", "study.vibration.sine_steps=5"])
    v = p.studies["vibration"]
    dims, amp, attrs = v.aux_coords["amplitude"]
    assert dims == ("wave", "step") and attrs["units"] == "m/s^2"
    assert amp.shape == (2, 8)
    np.testing.assert_allclose(amp[0, [0, -1]], [1.0, 16.0])  # 100 .. 1600 gal, geometric
    np.testing.assert_allclose(amp[1, :5], np.linspace(0, 20.0, 5))  # sine: 0..2000 gal
    assert np.isnan(amp[1, 5:]).all() and not v.valid[..., 1, 5:].any()
    assert v.n_cases == 2 * 2 * (8 + 5)


def test_study_all_and_single_share_the_grid():
    a = _plan(["preset=quick"]).studies["vibration"]
    b = _plan(["preset=quick", "study=vibration"]).studies["vibration"]
    assert a.shape == b.shape and (a.coords["feq"] == b.coords["feq"]).all()


@pytest.mark.parametrize("overrides, fragments", [
    (["study.vibration.vehicles=[Z]"], ["study.vibration.vehicles", "'Z'", "A, B, C"]),
    (["study.vibration.feq=[0.0,1.0]"], ["study.vibration.feq=0.0", "Hz", "(0, 20]"]),
    (["structure.khmax=0.5"], ["structure.khmax=0.5", "khy=0.7"]),
    (["study.differential.angle_mrad=[]"], ["study.differential.angle_mrad=[]", "empty"]),
    (["cluster=nowhere"], ["cluster=nowhere", "unknown option"]),
    (["search=greedy"], ["search='greedy'", "grid, adaptive"]),
    (["study.coupled.shapes=[zigzag]"], ["zigzag"]),
])
def test_bad_config_one_line_exit_2_before_any_case(overrides, fragments, tmp_path, capsys):
    for cmd in ("plan", "run"):
        code = main([cmd, "preset=quick", "cluster=sync", f"out={tmp_path}", *overrides])
        err = capsys.readouterr().err.strip()
        assert code == 2
        assert len(err.splitlines()) == 1, err
        for f in fragments:
            assert f in err
    assert not list(tmp_path.iterdir())  # nothing was written: no case ran


def test_unknown_search_in_plan_is_parameter_error():
    with pytest.raises(ParameterError):
        plan(compose(["preset=smoke"]).study, search="random")
    with pytest.raises(ConfigError):
        compose(["study=everything"])

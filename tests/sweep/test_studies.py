"""The study registry, the compose-time checks of top-level keys and grids, parameter sets."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from models.parameter_sets import CONTACTS, VEHICLES
from models.simulate import SPEED_MAX
from sweep import studies
from sweep.cli import main
from sweep.config import compose, conf_dir
from sweep.engine.run import build
from sweep.studies.base import Study
from sweep.studies.grid import StudySpec


def test_registry_finds_every_study_module_in_the_papers_order():
    assert studies.names()[:3] == ("vibration", "differential", "coupled")
    for name, st in studies.registry().items():
        assert isinstance(st, Study) and st.name == name
        # the study's grid is a field of the `study` schema and has a Table 1 config file
        spec = {f.name: f.type for f in dataclasses.fields(StudySpec)}
        assert spec[name] is st.grid_schema
        assert (conf_dir() / "study" / f"{name}.yaml").is_file()


def test_unknown_study_is_one_line():
    with pytest.raises(KeyError, match="valid studies are vibration, differential, coupled"):
        studies.get("nope")


def test_every_study_builds_the_inputs_of_its_first_case():
    from sweep.engine.worker import case_inputs, make_payloads

    _, p, ctx = build(["preset=smoke"])
    for name, sp in p.studies.items():
        payload = make_payloads(sp, ctx[name])[0]
        idx = next(iter(np.argwhere(payload.valid)))
        args = case_inputs(payload, tuple(int(i) for i in idx))
        assert args["speed_m_s"] > 0 and args["ground_acc"].ndim == 1
        assert (args["track"] is None) == (name == "vibration")


@pytest.mark.parametrize(
    "command, fragments",
    [
        (["simulate", "speed_kmh=-10"], ["speed_kmh=-10", "km/h", "(0, 720]"]),
        (["simulate", "speed_kmh=1000"], ["speed_kmh=1000", "(0, 720]"]),
        (["simulate", "solver.dt=0.01"], ["solver.dt=0.01", "s", "(0, 0.002]"]),
        (["simulate", "solver.t_end=-1"], ["solver.t_end=-1", "s"]),
        (["plan", "search=foo"], ["search='foo'", "grid, adaptive"]),
        (["run", "study.differential.speed_kmh=[1000]"], ["study.differential.speed_kmh=1000",
                                                          "km/h", "(0, 720]"]),
        (["run", "study.coupled.speed_kmh=[0]"], ["study.coupled.speed_kmh=0", "(0, 720]"]),
        (["plan", "study.vibration.waves=[sine]"], ["study.vibration.waves", "'sine'",
                                                    "sine_frequencies"]),
        (["plan", "study.vibration.waves=[nope]"], ["'nope'", "synthetic-L2-spI-G1"]),
    ],
)
def test_top_level_solver_and_grid_values_fail_before_any_work(command, fragments, capsys,
                                                               tmp_path):
    """One line, exit 2, nothing written (issue 7: no traceback, no failed cases in a store)."""
    code = main([*command, f"out={tmp_path / 'o'}"] if command[0] == "run" else command)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for frag in fragments:
        assert frag in err, err
    assert not (tmp_path / "o").exists()


def test_grid_speed_limit_is_the_models_own():
    assert math.isclose(SPEED_MAX * 3.6, 720.0)
    cfg = compose(["study.differential.speed_kmh=[720]"])
    assert cfg.study.differential.speed_kmh == [720.0]


def test_parameter_sets_are_the_hydra_options_with_every_value_resolved():
    for name, pset in VEHICLES.items():
        cfg = compose([f"vehicle={name}"])
        assert cfg.vehicle == pset.params()
        # provenance: the resolved YAML lists every field of the set
        for field in dataclasses.fields(pset.schema):
            assert f"  {field.name}:" in cfg.yaml
    assert compose([]).contact == CONTACTS["default"].params()
    # B and C differ from A only where they say, and say why
    for name in "BC":
        a, x = dataclasses.asdict(VEHICLES["A"].params()), dataclasses.asdict(VEHICLES[name].params())
        changed = {k for k in a if a[k] != x[k]}
        assert changed == set(VEHICLES[name].changes)
        assert all(src for _, src in VEHICLES[name].changes.values())


def test_a_user_vehicle_yaml_overlays_vehicle_a(tmp_path, monkeypatch):
    import shutil

    import sweep.config as config

    conf = tmp_path / "conf"
    shutil.copytree(conf_dir(), conf)
    (conf / "vehicle" / "mycar.yaml").write_text("name: mycar\nbody_cg_height: 1.55\n")
    monkeypatch.setattr(config, "conf_dir", lambda: conf)
    cfg = compose(["vehicle=mycar"])
    assert cfg.vehicle.body_cg_height == 1.55
    assert dataclasses.replace(cfg.vehicle, name="A", body_cg_height=1.7) == VEHICLES["A"].params()
    assert "mycar" in config.group_options("vehicle")


def test_flange_angle_is_read_in_degrees_and_used_in_radians():
    cfg = compose(["contact.flange_angle_deg=70"])
    assert cfg.contact.flange_angle == pytest.approx(math.radians(70.0), rel=1e-15)
    assert "flange_angle_deg: 70.0" in cfg.yaml

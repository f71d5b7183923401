"""The measured cost model of ``railsweep plan`` (sweep.cost): record, read, predict."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from sweep import cost
from sweep.engine.run import build


@pytest.fixture
def record(tmp_path, monkeypatch):
    path = tmp_path / "cost.json"
    monkeypatch.setenv("RAILSWEEP_COST_FILE", str(path))
    return path


def _quick_plan():
    return build(["preset=quick"])[1]


def test_without_a_record_the_plan_uses_the_reference_machine(record):
    p = _quick_plan()
    est = cost.estimate(p, workers=2)
    assert est.source == cost.REFERENCE_LABEL
    for name, sp in p.studies.items():
        fig = cost.REFERENCE[(name, "grid")]
        assert est.studies[name]["core_s"] == pytest.approx(
            sp.n_cases * fig.time_factor * sp.case_seconds)
        assert "reference machine" in est.studies[name]["source"]
    ref = cost.REFERENCE_RUN
    start = ref["startup_s"]["warm" if cost.kernels_cached() else "cold"]
    assert est.wall_seconds == pytest.approx(
        start + est.core_seconds / (2 * ref["parallel_efficiency"]) + ref["analysis_s"]["quick"])


def test_a_run_record_drives_the_next_estimate(record):
    p = _quick_plan()
    studies = {name: {"cases": sp.n_cases, "case_time": 3.0 * sp.n_cases * sp.case_seconds,
                      "nominal": sp.n_cases * sp.case_seconds, "lines": sp.n_lines}
               for name, sp in p.studies.items()}
    total = sum(s["case_time"] for s in studies.values())
    path = cost.record_run(studies, "grid", "quick", workers=2, sweep_wall_s=total / 1.6,
                           startup_s=12.0, analysis_s=30.0, models="abc",
                           warm=cost.kernels_cached())
    assert path == record and record.is_file()
    est = cost.estimate(p, workers=2)
    assert est.source.startswith("measured on this machine")
    assert est.parallel_efficiency == pytest.approx(0.8)
    assert est.core_seconds == pytest.approx(total)
    assert est.wall_seconds == pytest.approx(12.0 + total / 1.6 + 30.0)
    # an adaptive plan on the same machine: not measured here, so the reference figures
    ad = build(["preset=quick", "search=adaptive"])[1]
    est_a = cost.estimate(ad, workers=2)
    assert "reference machine" in est_a.source
    assert all("reference machine" in s["source"] for s in est_a.studies.values())


def test_adaptive_cases_per_line_carry_to_longer_ladders(record):
    studies = {"vibration": {"cases": 60, "case_time": 30.0, "nominal": 3.0, "lines": 10},
               "coupled": {"cases": 60, "case_time": 12.0, "nominal": 2.0, "lines": 12}}
    cost.record_run(studies, "adaptive", "quick", 2, 25.0, 5.0, None, "abc")
    data = json.loads(record.read_text())
    (entry,) = data["machines"].values()
    assert entry["vibration/adaptive"]["cases_per_line"] == pytest.approx(6.0)
    assert entry["vibration/adaptive"]["time_factor"] == pytest.approx(10.0)
    assert entry["coupled/adaptive"]["cases_per_line"] == pytest.approx(5.0)
    assert entry["_run"]["analysis_s"] == {}
    paper = build(["preset=paper", "search=adaptive"])[1]
    est = cost.estimate(paper, workers=2)
    vib = paper.studies["vibration"]
    assert est.studies["vibration"]["cases"] == pytest.approx(6.0 * vib.n_lines)
    assert est.studies["vibration"]["core_s"] == pytest.approx(
        6.0 * vib.n_lines * 10.0 * vib.case_seconds)
    assert "reference machine" in est.studies["differential"]["source"]  # not measured here


def test_the_start_up_is_kept_apart_for_a_cold_and_a_warm_cache(record, monkeypatch):
    studies = {"vibration": {"cases": 100, "case_time": 20.0, "nominal": 4.0, "lines": 0}}
    cost.record_run(studies, "grid", "quick", 2, 12.0, 50.0, None, "abc", warm=False)
    cost.record_run(studies, "grid", "quick", 2, 12.0, 9.0, None, "abc", warm=True)
    p = _quick_plan()
    for warm, start in ((False, 50.0), (True, 9.0)):
        monkeypatch.setattr(cost, "kernels_cached", lambda warm=warm: warm)
        assert cost.estimate(p, workers=2).startup_s == start


def test_small_runs_and_broken_records_change_nothing(record):
    tiny = {"vibration": {"cases": cost.MIN_CASES - 1, "case_time": 1.0, "nominal": 0.1,
                          "todo": 10}}
    assert cost.record_run(tiny, "grid", "smoke", 1, 1.0, 1.0, None, "abc") is None
    assert not record.exists()
    record.write_text("{not json")
    est = cost.estimate(_quick_plan(), workers=2)  # a broken record is no reason to fail a plan
    assert est.source == cost.REFERENCE_LABEL


def test_plan_cli_prints_the_time_and_its_source(record):
    out = subprocess.run([sys.executable, "-m", "sweep.cli", "plan", "preset=paper",
                          "search=adaptive"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "min wall on" in out.stdout and "cost model" in out.stdout
    assert cost.REFERENCE_LABEL in out.stdout


@pytest.mark.slow
def test_a_real_run_writes_the_record_that_the_plan_reads(record, tmp_path, monkeypatch):
    from sweep.engine.run import run

    monkeypatch.setattr(cost, "MIN_CASES", 1)  # the smoke preset's 40 cases measure enough here
    grid = ["preset=smoke", "cluster=sync", f"out={tmp_path / 'out'}", "analyze=false"]
    assert run(grid, quiet=True) == 0
    (entry,) = json.loads(record.read_text())["machines"].values()
    assert set(entry) == {"vibration/grid", "differential/grid", "coupled/grid", "_run"}
    assert all(entry[k]["time_factor"] > 0 and entry[k]["cases"] > 0
               for k in entry if k != "_run")
    assert 0 < entry["_run"]["parallel_efficiency"] <= 1
    assert set(entry["_run"]["startup_s"]) <= {"warm", "cold"}
    est = cost.estimate(build(grid)[1], workers=1)
    assert est.source.startswith("measured on this machine")
    # the prediction for the same grid is the measured case time
    measured = sum(entry[f"{n}/grid"]["time_factor"] * sp.n_cases * sp.case_seconds
                   for n, sp in build(grid)[1].studies.items())
    assert est.core_seconds == pytest.approx(measured)


def test_physics_choices_that_change_the_cost_keep_their_own_figures(record):
    """A run with vehicle.axle_spin=inertial (1.4-1.7x faster kernel) records apart from the
    default physics; a plan with it uses its figures, else the defaults' and says so."""
    from sweep.config import compose

    assert cost.cost_class(compose([])) == ""
    phys = cost.cost_class(compose(["vehicle.axle_spin=inertial", "contact.creep_law=she"]))
    assert phys == "vehicle.axle_spin=inertial,contact.creep_law=she"
    assert (cost.cost_class(compose(["contact.creep_table=linear"]))
            == "contact.creep_table=linear")  # 1.3-1.5x cheaper law calls
    p = _quick_plan()

    def studies(factor):
        return {name: {"cases": sp.n_cases, "case_time": factor * sp.n_cases * sp.case_seconds,
                       "nominal": sp.n_cases * sp.case_seconds, "lines": sp.n_lines}
                for name, sp in p.studies.items()}

    cost.record_run(studies(4.0), "grid", "quick", 2, 100.0, 5.0, None, "abc")
    before = cost.estimate(p, workers=2, physics=phys)
    assert all(f"not measured with {phys}" in s["source"] for s in before.studies.values())
    cost.record_run(studies(2.0), "grid", "quick", 2, 100.0, 5.0, None, "abc", physics=phys)
    fast = cost.estimate(p, workers=2, physics=phys)
    default = cost.estimate(p, workers=2)
    assert fast.core_seconds == pytest.approx(0.5 * default.core_seconds)
    assert default.core_seconds == pytest.approx(before.core_seconds)
    keys = json.loads(record.read_text())["machines"][cost.machine_label()]
    assert f"vibration/grid/{phys}" in keys and "vibration/grid" in keys

"""``workflows/measure_performance.py``: the page the README's timings come from."""

from __future__ import annotations


def test_render_names_the_machine_and_every_part(workflow):
    wf = workflow("measure_performance")
    m = wf.machine()
    assert m["cores"] >= 1 and m["numba_target"] and m["date"]
    data = {
        "tests": {"tests": 10, "passed": 8, "skipped": 1, "failures": 1, "errors": 0,
                  "wall_s": 90.0, "exit_code": 1, "machine": m},
        "quick": {"wall_s": 150.0, "cases": 5238, "machine": m, "studies": {
            "vibration": {"cases_run": 3000, "case_s_mean": 0.09, "plan_case_s": 0.04,
                          "cost_per_sim_second": 0.0043, "cost_per_sim_second_before": 0.0019}}},
        "benchmarks": {"wall_s": 30.0, "machine": m, "rows": [
            {"name": "test_bench_simulate_30s[linear]", "min_s": 0.25, "median_s": 0.26,
             "rounds": 9, "extra": {}}]},
    }
    text = wf.render(data)
    assert m["cpu"] in text and "| 10 | 8 | 1 | 1 | 0 | 1.5 min |" in text
    assert "5,238 cases in 150 s" in text and "| vibration | 3,000 | 0.090 | 0.040 | 0.0043 |" in text
    assert "`test_bench_simulate_30s[linear]` | 0.25 |" in text


def test_an_unknown_part_is_one_line_exit_2(capsys, workflow):
    assert workflow("measure_performance").main(["--skip", "speed"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "valid parts are benchmarks, quick, tests" in err[0]

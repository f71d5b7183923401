"""Throughput of the real vehicle-structure cases per study, and the projected paper wall time.

Run with ``pytest benchmarks/test_bench_sweep.py --benchmark-enable -s``. For each study it runs
a few whole batches of the quick preset serially in this process (after the Numba warm-up),
measures cases per core-second (CPU time), and projects ``preset=paper`` (full-length waves) by
scaling the plan's per-case estimate with the measured/estimated ratio of the quick batches.
The wall-time projection assumes the measured LocalCluster parallel efficiency (see
benchmarks/test_bench_dispatch.py; 95% on a quiet 2-core machine).
"""

import time

import pytest

from sweep.case import make_payloads, run_batch, warmup
from sweep.runner import build

EFFICIENCY = 0.95
N_BLOCKS = 4
RESULTS: dict[str, dict] = {}


@pytest.mark.parametrize("study", ["vibration", "differential", "coupled"])
def test_cases_per_core_second(benchmark, study):
    cfg, p, ctx = build([f"study={study}", "preset=quick"])
    sp = p.studies[study]
    payloads = make_payloads(sp, ctx[study], sp.blocks()[:N_BLOCKS])
    warmup()
    cpu = {}

    def go():
        t0 = time.process_time()
        res = [run_batch(pl) for pl in payloads]
        cpu["s"] = time.process_time() - t0
        return res

    res = benchmark.pedantic(go, rounds=1, iterations=1)
    n = sum(r.n_run for r in res)
    rate = n / cpu["s"]
    est_quick = sp.case_seconds
    _, paper, _ = build([f"study={study}", "preset=paper"])
    ps = paper.studies[study]
    paper_core_s = ps.core_seconds * (1.0 / rate) / est_quick
    RESULTS[study] = {"cases": n, "cases_per_core_s": rate, "paper_cases": ps.n_cases,
                      "paper_core_h": paper_core_s / 3600}
    benchmark.extra_info.update(RESULTS[study])
    print(f"\n{study}: {n} cases, {rate:.1f} cases/core-s; paper {ps.n_cases:,} cases "
          f"~{paper_core_s / 3600:.2f} core-h")
    assert n > 0


def test_projected_paper_wall_time(benchmark):
    if len(RESULTS) < 3:
        pytest.skip("run together with test_cases_per_core_second")
    core_h = sum(r["paper_core_h"] for r in RESULTS.values())
    proj = {f"wall_h_{c}_cores": core_h / (c * EFFICIENCY) for c in (2, 64)}
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    benchmark.extra_info.update({"paper_core_h": core_h, **proj})
    print(f"\npaper: ~{core_h:.2f} core-h; wall ~{proj['wall_h_2_cores']:.2f} h on 2 cores, "
          f"~{proj['wall_h_64_cores'] * 60:.1f} min on a 64-core node (efficiency {EFFICIENCY:.0%})")
    assert core_h > 0

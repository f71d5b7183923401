"""Throughput of the real vehicle-structure cases per study, and the projected paper wall time.

Run with ``pytest benchmarks/test_bench_sweep.py --benchmark-enable -s`` (the tests depend on
each other: run the file whole). For each study it runs the first few batches of the quick
preset serially in this process (after the Numba warm-up) and measures cases per core-second
(CPU time); then the same batches go through a LocalCluster of 2 workers twice (the first pass
warms the workers' wave caches), giving the *measured* steady-state parallel efficiency
``T_serial / (2 x T_parallel)`` on these real batches. ``preset=paper``
(full-length waves) is projected by scaling the plan's per-case estimate with the measured /
estimated ratio of the quick batches, and its wall time divides the core-hours by cores x that
measured efficiency.

Targets: <= 0.1 s per case (the single-run target of benchmarks/test_bench_simulate.py, for a
30 s run; quick cases are 20 s or shorter), parallel efficiency >= 90 % (issue 3), and the paper
grids in hours on a cluster (DESIGN §1).
"""

import os
import time

import pytest
from _figures import report, timed

from sweep.backends import ClusterSpec, open_backend
from sweep.engine.run import build
from sweep.engine.worker import make_payloads, run_batch, warmup

N_BLOCKS = 4
N_WORKERS = 2
TARGET_CASE_S = 0.1
TARGET_EFFICIENCY = 0.90
STUDIES = ("vibration", "differential", "coupled")
RESULTS: dict[str, dict] = {}
PAYLOADS: dict[str, list] = {}


@pytest.mark.parametrize("study", STUDIES)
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

    res, wall = timed(benchmark, go, rounds=1)
    n = sum(r.n_run for r in res)
    rate = n / cpu["s"]
    est_quick = sp.case_seconds
    _, paper, _ = build([f"study={study}", "preset=paper"])
    ps = paper.studies[study]
    paper_core_s = ps.core_seconds * (1.0 / rate) / est_quick
    PAYLOADS[study] = payloads
    RESULTS[study] = {"cases": n, "cases_per_core_s": rate, "serial_wall_s": wall,
                      "paper_cases": ps.n_cases, "paper_core_h": paper_core_s / 3600}
    report(benchmark, f"{study}: {1.0 / rate:.4f} s/case = {rate:.1f} cases/core-s over {n} quick "
           f"cases (target <= {TARGET_CASE_S} s/case; plan estimate {est_quick:.3g} s/case); paper "
           f"{ps.n_cases:,} cases ~{paper_core_s / 3600:.2f} core-h", **RESULTS[study])
    assert n > 0


def test_parallel_efficiency_on_the_quick_batches(benchmark):
    """The same batches through a LocalCluster of 2 workers: the measured efficiency."""
    if set(PAYLOADS) != set(STUDIES):
        pytest.skip("run together with test_cases_per_core_second (the whole file)")
    payloads = [pl for s in STUDIES for pl in PAYLOADS[s]]
    t_serial = sum(RESULTS[s]["serial_wall_s"] for s in STUDIES)
    load = os.getloadavg()[0]
    with open_backend(ClusterSpec(kind="local", n_workers=N_WORKERS, dashboard=False)) as be:
        be.warmup(warmup)
        done: dict[int, object] = {}
        # first pass: the workers also load / synthesise each wave once (a one-off per worker
        # that a paper sweep of ~800 batches amortises); the second pass is the steady state
        t0 = time.perf_counter()
        be.map_batches(run_batch, payloads, done.__setitem__)
        t_cold = time.perf_counter() - t0
        done.clear()
        _, t_parallel = timed(benchmark, be.map_batches, run_batch, payloads, done.__setitem__,
                              rounds=1)
    assert sorted(done) == list(range(len(payloads)))
    efficiency = t_serial / (N_WORKERS * t_parallel)
    RESULTS["efficiency"] = efficiency
    report(benchmark, f"LocalCluster x{N_WORKERS} on {len(payloads)} quick batches: parallel "
           f"efficiency {100 * efficiency:.1f} % (target >= {100 * TARGET_EFFICIENCY:.0f} %); "
           f"serial {t_serial:.1f} s, parallel {t_parallel:.1f} s (first pass, workers cold: "
           f"{t_cold:.1f} s, {100 * t_serial / (N_WORKERS * t_cold):.1f} %); load average at "
           f"start {load:.2f}", efficiency=efficiency, t_serial_s=t_serial,
           t_parallel_s=t_parallel, t_parallel_cold_s=t_cold, loadavg_1min_at_start=load)
    assert 0.0 < efficiency


def test_projected_paper_wall_time(benchmark):
    if "efficiency" not in RESULTS:
        pytest.skip("run together with the tests above (the whole file)")
    eff = RESULTS["efficiency"]
    core_h = sum(RESULTS[s]["paper_core_h"] for s in STUDIES)
    proj = {f"wall_h_{c}_cores": core_h / (c * eff) for c in (2, 64)}
    timed(benchmark, lambda: None, rounds=1)
    report(benchmark, f"paper: ~{core_h:.2f} core-h; wall ~{proj['wall_h_2_cores']:.2f} h on 2 "
           f"cores, ~{proj['wall_h_64_cores'] * 60:.1f} min on a 64-core node at the measured "
           f"efficiency {eff:.1%} (target: hours on a cluster, DESIGN §1)",
           paper_core_h=core_h, efficiency=eff, **proj)
    assert core_h > 0

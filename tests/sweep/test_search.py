"""Limit-line search: adaptive finds exactly the grid limits with far fewer cases.

On random lines and a surrogate model first, then on the real model over a slice of the quick
preset, where the assumption behind the adaptive walk (rule A(m)) is checked line by line.
"""

import numpy as np
import pytest
import xarray as xr

from sweep.analysis import limit_index
from sweep.engine.run import run
from sweep.engine.search import ADAPTIVE_MARGIN, walk_line
from sweep.engine.store import open_result
from sweep.schema import ABSENT, FAILED, OK, UNSTABLE

MODEL = "surrogate_model:simulate"


def _lines(rng, count):
    """Random lines obeying rule A(m): after the first derailment, safe gaps < m steps."""
    for _ in range(count):
        n = int(rng.integers(1, 40))
        flags = np.zeros(n, bool)
        first = int(rng.integers(-1, n))
        if first >= 0:
            flags[first:] = True
            for _ in range(int(rng.integers(0, 4))):
                if first + 1 < n:
                    j = int(rng.integers(first + 1, n))
                    flags[j:j + int(rng.integers(1, ADAPTIVE_MARGIN))] = False
        s = "".join("X" if f else "." for f in flags)
        if first >= 0 and "." * ADAPTIVE_MARGIN in s[first:]:
            continue
        yield flags


def test_adaptive_equals_grid_on_random_lines():
    rng = np.random.default_rng(1)
    total_grid = total_adaptive = 0
    for flags in _lines(rng, 5000):
        truth = int(np.argmax(flags)) if flags.any() else -1
        calls = []

        def ev(k, flags=flags, calls=calls):
            assert k not in calls, "a step was evaluated twice"
            calls.append(k)
            return bool(flags[k])

        guess = int(rng.integers(0, len(flags))) if rng.random() < 0.7 else None
        lim, mono = walk_line(len(flags), ev, "adaptive", guess=guess)
        assert lim == truth, (flags, guess, calls)
        g_lim, g_mono = walk_line(len(flags), lambda k, f=flags: bool(f[k]), "grid")
        assert g_lim == truth
        if mono:
            assert g_mono or any(not flags[k] for k in range(truth, len(flags)))
        total_grid += len(flags)
        total_adaptive += len(calls)
    assert total_adaptive * 2 < total_grid


def test_grid_evaluates_every_step_once():
    calls = []
    lim, mono = walk_line(7, lambda k: calls.append(k) or k >= 4, "grid")
    assert (lim, mono) == (4, True) and calls == list(range(7))
    assert walk_line(5, lambda k: k in (1, 3, 4), "grid") == (1, False)
    assert walk_line(4, lambda k: False, "adaptive") == (-1, True)


def test_adaptive_good_guess_costs_margin_plus_one():
    calls = []
    lim, _ = walk_line(60, lambda k: calls.append(k) or k >= 30, "adaptive", guess=30)
    assert lim == 30 and len(calls) == ADAPTIVE_MARGIN + 1


def test_limit_index_smallest_ok_derailing_step():
    derailed = np.array([[0, 0, 1, 1], [0, 0, 0, 0], [1, 0, 1, 1]], bool)
    status = np.array([[1, 1, 1, 1], [1, 1, 1, 1], [2, 1, 1, 1]], np.uint8)  # unstable ignored
    ds = xr.Dataset({"derailed": (("line", "step"), derailed), "status": (("line", "step"), status)})
    assert limit_index(ds, "step").values.tolist() == [2, -1, 2]


@pytest.mark.parametrize("study, axes", [
    pytest.param("vibration", ["study.vibration.khy=[linear,0.3]",
                               "study.vibration.feq=[0.5,1.0,1.5,2.0]",
                               "study.vibration.waves=[synthetic-L2-spII-G1]",
                               "study.vibration.sine_frequencies=[1.0]", "study.vibration.steps=40",
                               "study.vibration.amplitude_min_gal=20",
                               "study.vibration.amplitude_max_gal=2000",
                               "study.vibration.max_duration=5"],
                 marks=pytest.mark.slow),  # ~12 s
    ("coupled", ["study.coupled.angle_mrad=[0,5,10,20]", "study.coupled.frequency=[1.0,2.0]",
                 "study.coupled.phase_deg=[0]", "study.coupled.speed_kmh=[300]",
                 "study.coupled.shapes=[single]", "study.coupled.steps=21"]),
])
def test_adaptive_store_gives_grid_limits(tmp_path, study, axes):
    """A small sweep through the real runner and stores (surrogate model, cluster=sync)."""
    base = ["preset=smoke", f"study={study}", "cluster=sync", *axes]
    assert run([*base, f"out={tmp_path / 'g'}"], quiet=True, model=MODEL) == 0
    assert run([*base, f"out={tmp_path / 'a'}", "search=adaptive"], quiet=True, model=MODEL) == 0
    g = open_result(tmp_path / "g" / f"{study}.zarr")
    a = open_result(tmp_path / "a" / f"{study}.zarr")
    dim = g.attrs["line_dim"]
    assert (limit_index(g, dim) == limit_index(a, dim)).all()
    assert (a["limit_index"] == limit_index(a, dim)).all()
    run_g = int(np.isin(g.status, [1, 2, 3]).sum())
    run_a = int(np.isin(a.status, [1, 2, 3]).sum())
    assert run_a * 3 <= run_g, (run_a, run_g)
    assert int((a.status == 4).sum()) == run_g - run_a  # unrun cases are marked skipped
    # the pocket below the limit (non-monotone lines) is found, not skipped over
    assert bool((~g["monotone"]).any())


# ------------------------------------------------------------------------------------------
# the real model on a real grid: a slice of preset=quick holding non-monotone lines
# ------------------------------------------------------------------------------------------
# Vibration: both yield levels of the stiffest quick structure (feq 3 Hz) under two synthetic
# waves (30-step ladder 50..6400 gal, first 20 s): two of its four lines derail, go safe for one
# or two steps, then derail for good. Differential: vehicles B and C at 180 and 420 km/h (the
# quick cells where non-monotone angle ladders were seen). Coupled: one speed, two angles.
REAL_SLICE = ["preset=quick", "study=all", "cluster=sync",
              "study.vibration.khy=[0.3,0.7]", "study.vibration.feq=[3.0]",
              "study.vibration.waves=[synthetic-L2-spII-G1,synthetic-L2-spI-G3]",
              "study.vibration.sine_frequencies=[]",
              "study.differential.vehicles=[B,C]", "study.differential.speed_kmh=[180,420]",
              "study.differential.shapes=[single,folding-10m]",
              "study.coupled.speed_kmh=[260]", "study.coupled.shapes=[single]",
              "study.coupled.angle_mrad=[0,10]", "study.coupled.frequency=[1.25]",
              "study.coupled.phase_deg=[0]"]
STUDIES = ("vibration", "differential", "coupled")


@pytest.fixture(scope="module")
def real_runs(tmp_path_factory):
    """The slice run with search=grid and search=adaptive (real model, in-process)."""
    out = tmp_path_factory.mktemp("real-slice")
    for search in ("grid", "adaptive"):
        assert run([*REAL_SLICE, f"out={out / search}", f"search={search}"], quiet=True) == 0
    return {s: {search: open_result(out / search / f"{s}.zarr").load() for search in ("grid", "adaptive")}
            for s in STUDIES}


def _store_lines(ds):
    """(coords, derailing flags over the line's real steps) for every line of a grid store."""
    dim = ds.attrs["line_dim"]
    hit = (ds["derailed"] & (ds["status"] == OK)).transpose(..., dim)
    real = (ds["status"] != ABSENT).transpose(..., dim).values
    for idx in np.ndindex(*hit.shape[:-1]):
        coords = {d: ds[d].values[i].item() for d, i in zip(hit.dims[:-1], idx, strict=True)}
        yield coords, hit.values[idx][real[idx]]


def _flags(flags) -> str:
    return "".join("X" if f else "." for f in flags)


@pytest.mark.slow
def test_adaptive_equals_grid_on_the_real_model(real_runs):
    ran = {"grid": 0, "adaptive": 0}
    non_monotone = 0
    for study in STUDIES:
        g, a = real_runs[study]["grid"], real_runs[study]["adaptive"]
        dim = g.attrs["line_dim"]
        assert int((g.status == 0).sum()) == 0 and int((a.status == 0).sum()) == 0
        lg, la = limit_index(g, dim), limit_index(a, dim)
        diff = [f"{c}: grid {_flags(f)} -> {int(lg.values[i])}, adaptive {int(la.values[i])}"
                for i, (c, f) in zip(np.ndindex(*lg.shape), _store_lines(g), strict=True)
                if lg.values[i] != la.values[i]]
        assert not diff, f"{study}: adaptive limit differs from the grid's on " + "; ".join(diff)
        assert (a["limit_index"] == la).all() and (g["limit_index"] == lg).all()
        assert (lg >= 0).any(), f"{study}: no line derails, the comparison would be empty"
        non_monotone += int((~g["monotone"]).sum())
        for search, ds in (("grid", g), ("adaptive", a)):
            ran[search] += int(np.isin(ds.status, [OK, UNSTABLE, FAILED]).sum())
    # the slice must hold a non-monotone line for the check to bite (2 before issue 9, 1 with the
    # issue-9 contact, whose lines are more often monotone)
    assert non_monotone >= 1, "the slice must hold non-monotone lines for the check to bite"
    assert ran["adaptive"] * 2 < ran["grid"], ran


@pytest.mark.slow
def test_adaptive_margin_rule_holds_on_the_real_grid(real_runs):
    """Rule A(m), m = ADAPTIVE_MARGIN, on every line of the grid runs: below the top of the
    ladder no derailing step is followed by m consecutive safe steps. Any line where it fails is
    named in the message (with its flags, X = derails): there the adaptive limit may be wrong."""
    m = ADAPTIVE_MARGIN
    broken, gaps = [], []
    for study in STUDIES:
        for coords, flags in _store_lines(real_runs[study]["grid"]):
            hits = np.flatnonzero(flags)
            for i in hits:
                if i + m < flags.size and not flags[i + 1:i + 1 + m].any():
                    broken.append(f"{study} {coords}: {_flags(flags)} (step {i} then {m} safe)")
                    break
            gaps += [int(j - i - 1) for i, j in zip(hits[:-1], hits[1:], strict=True)]
    assert not broken, f"A({m}) fails on: " + "; ".join(broken)
    assert max(gaps) >= 1  # the slice does have safe pockets above a derailing step
    assert max(gaps) < m

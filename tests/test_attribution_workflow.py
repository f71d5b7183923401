"""workflows/attribution.py: every variant composes on its preset and switches what it says.

The runs themselves are a workflow (docs/fidelity.md), not a test; this checks the part that
fails silently: a variant whose override misses its key would rerun the baseline under another
name.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from sweep.config import compose

ROOT = Path(__file__).resolve().parents[1]


def _workflow():
    spec = importlib.util.spec_from_file_location("attribution", ROOT / "workflows" /
                                                  "attribution.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


WF = _workflow()


def _leaf(cfg, dotted: str):
    obj = cfg
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


@pytest.mark.parametrize("name", list(WF.VARIANTS))
def test_every_variant_composes_and_changes_its_keys(name):
    base = compose(["preset=attribution", "search=adaptive", *WF.BASE])
    cfg = compose(["preset=attribution", "search=adaptive", *WF.BASE, *WF.VARIANTS[name][0]])
    for ov in WF.VARIANTS[name][0]:
        key, value = ov.split("=", 1)
        got = _leaf(cfg, key)
        assert str(got) == value or float(got) == pytest.approx(float(value)), (key, got)
        assert _leaf(base, key) != got, f"{name}: {key} is already {got} in the baseline"
    if name != "baseline":
        assert cfg.hash != base.hash


def test_bad_variant_name_is_one_line_and_runs_nothing(capsys):
    assert WF.main(["--variants", "nonsense", "--analyze-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown variant 'nonsense'" in err and "baseline" in err and "\n" not in err

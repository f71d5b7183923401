"""The layer contract: models imports nothing from sweep, hydra, dask, xarray or zarr.

The same rule holds for the models tests: tests/models import only models, numpy, scipy, pytest,
the standard library, the optional reference libraries and their own helper modules.
"""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_linter_contract_holds():
    """import-linter is a test dependency (the ``test`` extra): missing, this test fails."""
    exe = str(Path(sys.executable).with_name("lint-imports"))
    if not Path(exe).exists():
        exe = shutil.which("lint-imports") or exe
    assert Path(exe).exists(), "import-linter is not installed: pip install -e .[test]"
    out = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml")], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "KEPT" in out.stdout


def test_models_import_without_orchestration_packages():
    """Importing every models module pulls in none of the orchestration packages."""
    code = (
        "import sys, pkgutil, importlib, models\n"
        "for m in pkgutil.iter_modules(models.__path__):\n"
        "    importlib.import_module('models.' + m.name)\n"
        "bad = [k for k in ('sweep', 'hydra', 'dask', 'xarray', 'zarr', 'ray') if k in sys.modules]\n"
        "print(bad); sys.exit(1 if bad else 0)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


# what a tests/models file may import (top-level package names)
MODELS_TESTS_ALLOWED = {"models", "numpy", "scipy", "pytest", "numba"}
REFERENCE_LIBRARIES = {"eqsig", "pyrotd"}  # independent references, in the test extra


def _imported_roots(path: Path) -> set[str]:
    """Top-level names imported by ``path``: import statements anywhere in the file (also inside
    functions) and ``pytest.importorskip("...")`` calls."""
    roots = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
              and node.func.attr in ("importorskip", "import_module") and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)):
            roots.add(node.args[0].value.split(".")[0])
    return roots


def test_models_tests_import_only_the_models_layer():
    folder = ROOT / "tests" / "models"
    files = sorted(folder.glob("*.py"))
    assert len(files) >= 9, files
    helpers = {p.stem for p in files}  # tests/models' own helper modules (e.g. conftest)
    allowed = MODELS_TESTS_ALLOWED | REFERENCE_LIBRARIES | helpers | set(sys.stdlib_module_names)
    bad = {p.name: sorted(_imported_roots(p) - allowed) for p in files}
    bad = {k: v for k, v in bad.items() if v}
    assert not bad, f"tests/models import outside the models layer (move the test to tests/sweep): {bad}"


def test_the_import_scan_sees_every_form(tmp_path):
    """The scan above finds plain, from-, function-level and importorskip imports."""
    src = tmp_path / "t.py"
    src.write_text("import os.path\nfrom sweep.config import compose\n"
                   "def f():\n    import hydra\n    yaml = pytest.importorskip('yaml')\n"
                   "from . import sibling\n")
    assert _imported_roots(src) == {"os", "sweep", "hydra", "yaml"}


def import_cycles(package: str, path: Path | None = None) -> list[list[str]]:
    """The import cycles among the modules of ``package`` (grimp, the graph of import-linter).

    Every import counts: module level, inside functions and under ``TYPE_CHECKING``. A cycle is
    reported once, as the shortest chain from one module back to itself, starting at its
    alphabetically first module.
    """
    import grimp

    if path is not None:
        sys.path.insert(0, str(path))
    try:
        graph = grimp.build_graph(package, cache_dir=None)
    finally:
        if path is not None:
            sys.path.remove(str(path))
    cycles, seen = [], set()
    for mod in sorted(graph.modules):
        for dep in sorted(graph.find_modules_directly_imported_by(mod)):
            chain = graph.find_shortest_chain(importer=dep, imported=mod)
            if chain is None:
                continue
            cyc = [mod, *chain]  # mod -> dep -> ... -> mod
            key = frozenset(cyc)
            if key not in seen:
                seen.add(key)
                cycles.append(cyc)
    return cycles


@pytest.mark.parametrize("package", ["models", "sweep"])
def test_src_has_no_import_cycles(package):
    cycles = import_cycles(package)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_cycle_check_finds_a_deliberate_cycle(tmp_path):
    pkg = tmp_path / "cyclepkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from cyclepkg import b\n")
    (pkg / "b.py").write_text("def f():\n    from cyclepkg.c import g\n")  # a lazy import
    (pkg / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                              "    from cyclepkg.a import x\n")  # a type-only import
    (pkg / "d.py").write_text("import cyclepkg.a\n")  # imports into the cycle, not part of it
    cycles = import_cycles("cyclepkg", tmp_path)
    assert [sorted(c[:-1]) for c in cycles] == [["cyclepkg.a", "cyclepkg.b", "cyclepkg.c"]]
    (pkg / "c.py").write_text("")  # broken: no cycle left
    assert import_cycles("cyclepkg", tmp_path) == []

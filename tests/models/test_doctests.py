"""The docstring examples of the physics layer run, and the public API has them.

* **doctests** — every module of ``src/models`` (``pkgutil.iter_modules(models.__path__)``) runs
  its ``>>>`` examples with ``ELLIPSIS | NORMALIZE_WHITESPACE``; one test per module, so a
  failure names it. Examples print rounded numbers or booleans only (outputs hold on any CPU
  and Numba target); the one example that would compile the whole time loop
  (:func:`models.simulate.simulate`, tens of seconds on a cold Numba cache) is ``+SKIP``.
* **Examples sections** — every public function and class (no leading underscore, defined in
  the module itself) of :data:`DOCUMENTED` that has a docstring has a numpydoc ``Examples``
  section, except the entries of :data:`NO_EXAMPLES`, each with its reason.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil
import re

import pytest

import models

MODULES = sorted(m.name for m in pkgutil.iter_modules(models.__path__))
# modules whose public API must carry Examples (models._jit documents itself)
DOCUMENTED = ("contact", "contact_geometry", "creep", "excitation", "modes", "indices", "line",
              "wheelset",
              "parameter_sets",
              "params", "records", "simulate", "structure", "track", "track_field", "units",
              "vehicle")
# "module.name" -> why it has no Examples section
NO_EXAMPLES: dict[str, str] = {}

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
_EXAMPLES = re.compile(r"^Examples\n-{8,}$", re.MULTILINE)


@pytest.mark.parametrize("name", MODULES)
def test_doctests_pass(name):
    mod = importlib.import_module(f"models.{name}")
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    report: list[str] = []
    for test in finder.find(mod, mod.__name__):
        runner.run(test, out=report.append)
    res = runner.summarize(verbose=False)
    assert res.failed == 0, f"{res.failed} of {res.attempted} examples of models.{name} failed:\n" + \
        "".join(report)


def _public(mod) -> list[tuple[str, object]]:
    out = []
    for n, obj in vars(mod).items():
        if n.startswith("_") or not (inspect.isroutine(obj) or inspect.isclass(obj)):
            continue
        if inspect.getmodule(obj) is not mod:
            continue
        out.append((n, obj))
    return out


def test_documented_modules_exist():
    assert set(DOCUMENTED) <= set(MODULES), set(DOCUMENTED) - set(MODULES)


@pytest.mark.parametrize("name", DOCUMENTED)
def test_public_api_has_examples(name):
    mod = importlib.import_module(f"models.{name}")
    missing = []
    for n, obj in _public(mod):
        doc = obj.__doc__ if inspect.isclass(obj) else inspect.getdoc(obj)
        if not doc:
            continue
        if not _EXAMPLES.search(inspect.cleandoc(doc)) and f"{name}.{n}" not in NO_EXAMPLES:
            missing.append(n)
    if not _public(mod):  # constants only (units): the module docstring carries the examples
        assert _EXAMPLES.search(inspect.cleandoc(mod.__doc__ or "")), f"models.{name}: no Examples"
    assert not missing, f"models.{name}: public names without an Examples section: {missing}"


def test_no_examples_entries_name_real_objects():
    for key, why in NO_EXAMPLES.items():
        mod, _, n = key.partition(".")
        assert hasattr(importlib.import_module(f"models.{mod}"), n), key
        assert why.strip(), key

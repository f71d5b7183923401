"""Every import path the README and docs teach works (issue 15).

Scans README.md and docs/*.md for dotted names of the two packages (``sweep.analysis.limit_index``,
``models.track.kinks``: in prose, in backticks or in code) and for ``from X import a, b`` lines,
and resolves each one: the longest importable module prefix, then attributes.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
DOTTED = re.compile(r"(?<![\w./-])((?:sweep|models)(?:\.[A-Za-z_]\w*)+)")
FROM = re.compile(r"^[ \t]*from[ \t]+((?:sweep|models)[\w.]*)[ \t]+import[ \t]+"
                  r"(\([^)]*\)|[\w \t,]+)", re.M)
NOT_PATHS = (".md", ".py", ".yaml", ".zarr", ".json", ".txt", ".png")


def resolve(dotted: str) -> object:
    """The object a dotted path names (ImportError / AttributeError if it names nothing)."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


def documented() -> list[tuple[str, str]]:
    out = set()
    for page in PAGES:
        text = page.read_text()
        for m in DOTTED.finditer(text):
            name = m.group(1).rstrip(".")
            if not name.endswith(NOT_PATHS) and not any(f"{name}{s}" in text[m.start():m.end()
                                                                            + 6] for s in NOT_PATHS):
                out.add((page.name, name))
        for m in FROM.finditer(text):
            names = re.sub(r"\bas\s+\w+", "", m.group(2).strip("() \t\n"))
            for name in re.split(r"[\s,]+", names):
                if name:
                    out.add((page.name, f"{m.group(1)}.{name}"))
    return sorted(out)


def test_the_scan_finds_the_readme_exploring_example():
    assert ("README.md", "sweep.analysis.limit_index") in documented()


@pytest.mark.parametrize(("page", "path"), documented())
def test_documented_path_resolves(page, path):
    try:
        resolve(path)
    except (ImportError, AttributeError) as exc:
        pytest.fail(f"{page} names {path}, which does not resolve ({type(exc).__name__}: {exc})")

"""Citations are data: every reference id the project cites is in ``docs/references.bib``.

Rules (one test each):

* **bib** — ``docs/references.bib`` parses (a small brace-counting parser below, no BibTeX
  dependency); its keys are ``R1``, ``R2``, ... without gaps or repeats, and every entry carries a
  ``title`` or a ``note`` (the caveats "as recalled", "not re-read" live in ``note``).
* **cited ids exist** — every id ``Rn`` inside square brackets (``[R4]``, ``[R8, R7]``,
  ``[R3 ch. 3]``) in ``src/**/*.py`` (docstrings, comments, ``source=`` metadata strings),
  ``workflows/*.py`` and ``conf/**/*.yaml`` is a key of the bib.
* **parameter sources** — for every field declared with :func:`models.params.quantity` of every
  frozen dataclass in ``src/models`` that subclasses :class:`models.params.Validated` (the
  parameter classes; result records such as ``models.indices.Indices`` are not parameters), and
  for every source string of the sets in :mod:`models.parameter_sets`, the source is not empty
  and either *cites* a reference or *labels* the value. The convention of the code:

  - a citation is an id ``[Rn]`` of the bib, or one of the names in :data:`CITED_BY_NAME` by
    which the code cites a bib entry without its id (``Tokunaga et al. 2021`` and ``paper``:
    [R1]; ``Takeda et al. 1970``: [R20]);
  - a label starts the string: ``assumed`` (no public source; the published range may follow),
    ``derived`` (arithmetic from stated values), ``numerical choice`` (grid or solver setting),
    ``calibrated``, ``none:`` (the element is absent) or ``sweep`` (a grid variable that the
    sweep sets per case; the default is a placeholder).

  :data:`SOURCE_EXCEPTIONS` lists the few fields and classes that do not follow it, each with a
  one-line reason.
* **table = bib** — the ids of the table in ``docs/references.md`` §1 and the keys of the bib are
  the same set.
* **README** — the documentation table of ``README.md`` lists every page ``docs/*.md``
  (:func:`test_readme_lists_every_doc_page`).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import models
from models.params import Validated

ROOT = Path(__file__).resolve().parents[1]
BIB = ROOT / "docs" / "references.bib"
REFERENCES_MD = ROOT / "docs" / "references.md"
README = ROOT / "README.md"

# Names by which source strings cite a bib entry without its id.
CITED_BY_NAME = {
    r"Tokunaga et al\.? 2021": "R1",
    r"\bpaper\b": "R1",
    r"Takeda et al\.? 1970": "R20",
}
# Labels a source string may start with instead of a citation.
LABELS = ("assumed", "derived", "numerical choice", "calibrated", "none:", "sweep")
# (class, field) -> reason; field None: the whole class.
SOURCE_EXCEPTIONS = {
    ("LineStructure", None): "a row of a line file: every value comes from that file, the "
                             "defaults are placeholders",
}

_ID_GROUP = re.compile(r"\[(R\d+[^\]\n]*)\]")
_ID = re.compile(r"\bR(\d+)\b")


# ---------------------------------------------------------------------------------------------
# a small BibTeX reader: @type{key, field = {...} | "..." | bare, ...}
# ---------------------------------------------------------------------------------------------
def _braced(text: str, i: int) -> tuple[str, int]:
    """The text inside the balanced braces opening at ``text[i]``, and the index after them."""
    assert text[i] == "{"
    depth, j = 0, i
    while True:
        c = text[j]
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                return text[i + 1 : j], j + 1
        j += 1
        if j >= len(text):
            raise ValueError(f"unbalanced braces from offset {i}")


def parse_bib(text: str) -> dict[str, dict]:
    """Entries by key: ``{"type": ..., "fields": {name: value}}``; ``%`` lines are comments."""
    text = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("%"))
    entries: dict[str, dict] = {}
    for m in re.finditer(r"@(\w+)\s*\{", text):
        body, _ = _braced(text, m.end() - 1)
        key, _, rest = body.partition(",")
        key = key.strip()
        if key in entries:
            raise ValueError(f"duplicate bib key {key!r}")
        fields: dict[str, str] = {}
        i = 0
        while True:
            fm = re.compile(r"\s*(\w+)\s*=\s*").match(rest, i)
            if not fm:
                break
            name, i = fm.group(1).lower(), fm.end()
            if rest[i] == "{":
                value, i = _braced(rest, i)
            elif rest[i] == '"':
                j = rest.index('"', i + 1)
                value, i = rest[i + 1 : j], j + 1
            else:
                vm = re.compile(r"[^,}\s]+").match(rest, i)
                value, i = vm.group(0), vm.end()
            fields[name] = " ".join(value.split())
            cm = re.compile(r"\s*,?").match(rest, i)
            i = cm.end()
        if rest[i:].strip():
            raise ValueError(f"bib entry {key}: cannot parse {rest[i:].strip()[:40]!r}")
        entries[key] = {"type": m.group(1).lower(), "fields": fields}
    return entries


def bib_keys() -> set[str]:
    return set(parse_bib(BIB.read_text(encoding="utf-8")))


def cited_ids(text: str) -> set[str]:
    """Reference ids ``Rn`` inside square brackets."""
    return {f"R{n}" for g in _ID_GROUP.findall(text) for n in _ID.findall(g)}


def _cites(source: str, keys: set[str]) -> bool:
    if cited_ids(source):
        return True
    return any(re.search(pat, source) and key in keys for pat, key in CITED_BY_NAME.items())


def _parameter_classes() -> list[type]:
    out = []
    for info in pkgutil.iter_modules(models.__path__):
        mod = importlib.import_module(f"models.{info.name}")
        for obj in vars(mod).values():
            if (inspect.isclass(obj) and obj.__module__ == mod.__name__ and obj is not Validated
                    and issubclass(obj, Validated) and dataclasses.is_dataclass(obj)):
                out.append(obj)
    return sorted(out, key=lambda c: (c.__module__, c.__name__))


# ---------------------------------------------------------------------------------------------
def test_bib_parses_with_consecutive_keys_and_a_title_or_note():
    entries = parse_bib(BIB.read_text(encoding="utf-8"))
    keys = list(entries)
    assert keys == [f"R{i}" for i in range(1, len(keys) + 1)], keys
    assert len(keys) >= 19
    bad = [k for k, e in entries.items() if not (e["fields"].get("title") or e["fields"].get("note"))]
    assert not bad, f"bib entries without title or note: {bad}"


def test_the_bib_parser_reads_every_field_form():
    e = parse_bib('% comment @misc{X,}\n@book{R9, title = {A {B} c}, year = 1999, note = "n, m"}')
    assert e == {"R9": {"type": "book", "fields": {"title": "A {B} c", "year": "1999",
                                                   "note": "n, m"}}}
    assert cited_ids("see [R8, R7] and [R3 ch. 3], [R1]...[R19]; not R5 or [x R2]") == {
        "R1", "R3", "R7", "R8", "R19"}


def _citing_files() -> list[Path]:
    files = sorted((ROOT / "src").rglob("*.py")) + sorted((ROOT / "workflows").glob("*.py"))
    files += sorted((ROOT / "conf").rglob("*.yaml"))
    assert len(files) > 20, files
    return files


def test_every_cited_id_is_in_the_bib():
    keys = bib_keys()
    missing = {}
    n_cited = 0
    for path in _citing_files():
        ids = cited_ids(path.read_text(encoding="utf-8"))
        n_cited += len(ids)
        if ids - keys:
            missing[str(path.relative_to(ROOT))] = sorted(ids - keys)
    assert n_cited > 0
    assert not missing, f"ids cited but not in docs/references.bib: {missing}"


def _source_rows() -> list[tuple[str, str, str]]:
    """(class or set, field, source) of every parameter field and parameter-set change."""
    rows = []
    for cls in _parameter_classes():
        for f in dataclasses.fields(cls):
            if "unit" in f.metadata:  # declared with quantity()
                rows.append((cls.__name__, f.name, f.metadata.get("source", "")))
    from models.parameter_sets import SETS

    for group, sets in SETS.items():
        for name, ps in sets.items():
            for fname, (_, src) in ps.changes.items():
                rows.append((f"{group}={name}", fname, src))
    return rows


def test_parameter_classes_are_found():
    names = {c.__name__ for c in _parameter_classes()}
    assert {"VehicleParams", "WheelRailParams", "StructureParams", "TrackParams",
            "SineWaveParams", "LineParams"} <= names, names
    assert "Indices" not in names  # results, not parameters


def test_every_parameter_source_cites_an_id_or_carries_a_label():
    keys = bib_keys()
    bad = []
    used_exceptions = set()
    for owner, fname, src in _source_rows():
        for exc in ((owner, None), (owner, fname)):
            if exc in SOURCE_EXCEPTIONS:
                used_exceptions.add(exc)
                break
        else:
            text = src.strip()
            unknown = cited_ids(text) - keys
            if unknown:
                bad.append(f"{owner}.{fname}: cites {sorted(unknown)} not in the bib: {text!r}")
            elif not (_cites(text, keys) or text.lower().startswith(LABELS)):
                bad.append(f"{owner}.{fname}: neither a citation nor a label: {text!r}")
    assert not bad, "\n".join(bad)
    stale = set(SOURCE_EXCEPTIONS) - used_exceptions
    assert not stale, f"SOURCE_EXCEPTIONS entries that match no field any more: {stale}"


@pytest.mark.parametrize("source, ok", [
    ("[R8] (1.0 m)", True), ("assumed (no public value found)", True),
    ("Tokunaga et al. 2021 §2.2", True), ("paper Fig. 3", True), ("numerical choice", True),
    ("steel handbook value", False), ("DESIGN §5", False), ("", False),
])
def test_the_source_rule_itself(source, ok):
    keys = bib_keys()
    assert (_cites(source, keys) or source.lower().startswith(LABELS)) is ok


def _table_ids() -> list[str]:
    text = REFERENCES_MD.read_text(encoding="utf-8")
    section = text.split("## 1. References", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\|\s*(R\d+)\s*\|", section, flags=re.MULTILINE)


def test_references_table_and_bib_hold_the_same_ids():
    ids = _table_ids()
    assert len(ids) == len(set(ids)), f"repeated rows in docs/references.md §1: {ids}"
    keys = bib_keys()
    assert set(ids) == keys, (f"only in docs/references.md: {sorted(set(ids) - keys)}; "
                              f"only in docs/references.bib: {sorted(keys - set(ids))}")


def test_readme_lists_every_doc_page():
    text = README.read_text(encoding="utf-8")
    section = text.split("## Documentation", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"^\|\s*`(docs/[^`]+\.md)`\s*\|", section, flags=re.MULTILINE))
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")}
    assert pages - listed == set(), f"docs pages missing from README's documentation table: " \
                                    f"{sorted(pages - listed)}"

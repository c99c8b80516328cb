"""The part cache is keyed by the part-building code: editing a part builder invalidates the
cached parts (a copy of the package with one harmless line appended to the pin builder, run in
subprocesses with that copy first on PYTHONPATH), and PART_CODE covers every cadgen module the
builders import (found here by reading their import statements, not by importing them)."""
import ast
import json
import os
import shutil
import subprocess
import sys
from importlib.util import resolve_name
from pathlib import Path

import pytest

from conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"

PROBE = r"""
import json, sys
import cadgen
from cadgen.design.schema import load_design
from cadgen.export.cache import code_hash, spec_hash
from cadgen.hardware.layout import layout
from cadgen.hardware.specs import PinSpec
d = load_design(sys.argv[1])
lay = layout(d)
res = {"file": cadgen.__file__, "code": code_hash(),
       "pins": {n: spec_hash(p.spec) for n, p in lay.parts.items() if isinstance(p.spec, PinSpec)}}
if len(sys.argv) > 2:
    from cadgen.export.pipeline import build
    r = build(d, sys.argv[2], formats=("stl",))
    res["cached"] = r.cached
    res["items"] = {it.name: [it.hash, type(it.spec).__name__] for it in r.items}
print(json.dumps(res))
"""


def _probe(pythonpath: Path, *args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(pythonpath), PYTHONDONTWRITEBYTECODE="1")
    r = subprocess.run([sys.executable, "-c", PROBE, str(HOEKEN), *map(str, args)], env=env,
                       capture_output=True, text=True, timeout=600, cwd=pythonpath)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def edited(tmp_path_factory) -> Path:
    """A copy of the cadgen package whose pin builder has one harmless line appended."""
    root = tmp_path_factory.mktemp("edited")
    shutil.copytree(ROOT / "cadgen", root / "cadgen",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    pins = root / "cadgen" / "hardware" / "parts" / "pins.py"
    pins.write_text(pins.read_text() + "\n# a harmless edit: the part cache must not trust old pins\n")
    return root


def test_editing_a_builder_changes_code_and_spec_hashes(edited):
    before, after = _probe(ROOT), _probe(edited)
    assert Path(before["file"]).is_relative_to(ROOT / "cadgen")
    assert Path(after["file"]).is_relative_to(edited / "cadgen")   # the copy was imported
    assert before["code"] != after["code"]
    assert before["pins"] and set(before["pins"]) == set(after["pins"])
    for name, h in before["pins"].items():
        assert after["pins"][name] != h, name


def test_editing_a_builder_rebuilds_its_part(edited, tmp_path):
    out = tmp_path / "out"
    first = _probe(ROOT, out)                     # the unedited code fills out/.cache
    assert not first["cached"]
    parts = out / ".cache" / "parts"
    stale = {p.name for p in parts.iterdir()}
    assert {h for h, _ in first["items"].values()} <= stale
    second = _probe(edited, out)                  # same design, same cache, edited pin builder
    assert not second["cached"]
    pins = [n for n, (_, kind) in second["items"].items() if kind == "PinSpec"]
    assert pins
    for name in pins:
        h = second["items"][name][0]
        assert h not in stale, name               # a fresh entry, not the stale one
        assert (parts / h / "part.brep").is_file(), name
        assert ((out / "hoeken" / "stl" / f"{name}.stl").read_bytes()
                == next((parts / h).glob("part-*.stl")).read_bytes()), name
    # and the stale entries are still what the unedited code reads: it rebuilds nothing
    assert _probe(ROOT, out)["cached"]


def _imports_of(path: Path, module: str) -> set[str]:
    """The cadgen modules that a module's import statements name (a ``from pkg import name``
    counts ``pkg.name`` when that is a module)."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = ("." * node.level + (node.module or "")) if node.level else node.module
            base = resolve_name(base, package) if node.level else base
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if _module_path(sub) is not None else base)
    return {m for m in found if m == "cadgen" or m.startswith("cadgen.")}


def _module_path(module: str) -> Path | None:
    p = ROOT.joinpath(*module.split("."))
    for cand in (p.with_suffix(".py"), p / "__init__.py"):
        if cand.is_file():
            return cand
    return None


def test_part_code_covers_what_the_builders_import():
    from cadgen.export.cache import PART_CODE, module_sources
    covered = {name for name, _ in module_sources(PART_CODE)}
    assert {"cadgen.hardware.parts.pins", "cadgen.hardware.parts.gears", "cadgen.hardware.specs",
            "cadgen.standards.involute", "cadgen.export.meshes", "cadgen.export.formats",
            "cadgen.export.outlines", "cadgen.export.cache"} <= covered
    todo = [f"cadgen.hardware.parts.{p.stem}" for p in (ROOT / "cadgen/hardware/parts").glob("*.py")]
    todo = [m.removesuffix(".__init__") for m in todo]
    seen: set[str] = set()
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo += _imports_of(_module_path(m), m)
    assert "cadgen.standards.involute" in seen and "cadgen.hardware.specs" in seen
    assert seen <= covered, sorted(seen - covered)

"""The part cache ``out/.cache/parts/<spec hash>/`` and the hashes that key it.

Knows: which code makes a cached part's files (:data:`PART_CODE`, found by import), the code
hash over that code's source, a spec's hash, a file's SHA-256, and :class:`PartCache` (a part's
BREP, its measured properties and every exported file). May import the ground floor and, lazily
(only when a part must really be built), :mod:`cadgen.hardware.parts` and build123d.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.util
import json
import os
import pkgutil
import uuid
from pathlib import Path

from ..fileio import atomic_write

__all__ = ["CACHE_VERSION", "PART_CODE", "PartCache", "code_hash", "file_sha256", "module_sources",
           "spec_hash", "tmp_name"]

CACHE_VERSION = "1"
#: the code that makes a cached part's files: the part builders, their specs and the gear
#: calculator they call, and the export stage (meshing, STEP/STL writers). Found by import, so a
#: moved or renamed module is still hashed (or fails loudly), never silently skipped.
PART_CODE = ("cadgen.hardware.parts", "cadgen.hardware.specs", "cadgen.standards", "cadgen.errors",
             "cadgen.export")


#: the distributions whose code builds parts (their versions enter the code hash)
PART_LIBRARIES = ("bd_warehouse", "build123d", "cadquery-ocp")


def module_sources(names) -> list[tuple[str, bytes]]:
    """(module name, source bytes) of the named modules and of every module below a named
    package, in name order.

    Found by the import system (``importlib.util.find_spec``) but not executed: a moved or
    renamed module fails loudly, and keying the cache imports no CAD library."""
    found: dict[str, bytes] = {}
    todo = list(names)
    while todo:
        name = todo.pop()
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None:
            raise ModuleNotFoundError(f"{name}: not found, the part cache cannot be keyed")
        src = spec.loader.get_source(name)
        if src is None:
            raise RuntimeError(f"no source for {name}: the part cache cannot be keyed")
        found[name] = src.encode()
        if spec.submodule_search_locations is not None:
            todo += [f"{name}.{m.name}" for m in pkgutil.iter_modules(spec.submodule_search_locations)]
    return sorted(found.items())


_CODE_HASH: str | None = None


def code_hash() -> str:
    """16 hex digits over CACHE_VERSION and the source of :data:`PART_CODE` (memoised)."""
    global _CODE_HASH
    if _CODE_HASH is None:
        h = hashlib.sha256(CACHE_VERSION.encode())
        for name, src in module_sources(PART_CODE):
            h.update(name.encode() + b"\0")
            h.update(src)
        # the libraries whose code builds the parts: a new version may build other solids
        for dist in PART_LIBRARIES:
            h.update(f"{dist}=={importlib.metadata.version(dist)}\0".encode())
        _CODE_HASH = h.hexdigest()[:16]
    return _CODE_HASH


def spec_hash(spec, code: str | None = None) -> str:
    blob = json.dumps(spec.to_dict(), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(((code or code_hash()) + blob).encode()).hexdigest()[:24]


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def tmp_name(path: Path) -> Path:
    """A unique temporary sibling of ``path`` (several processes may build the same cached part
    at once; each writes its own file and the last os.replace wins with a complete file)."""
    return path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")


class PartCache:
    """``out/.cache/parts/<spec hash>/``: part.brep, props.json and exported files.

    Items are anything with ``name``, ``spec`` and ``hash`` (see :class:`cadgen.export.pipeline.Item`).
    """

    def __init__(self, root: Path, enabled: bool = True):
        self.root = Path(root)
        self.enabled = enabled
        self._shapes: dict[str, object] = {}
        self._checked: set[str] = set()     # built here: make_part ran BRepCheck already

    def dir(self, h: str) -> Path:
        return self.root / "parts" / h

    def file(self, h: str, name: str) -> Path:
        return self.dir(h) / name

    def has(self, h: str, name: str) -> bool:
        return self.enabled and self.file(h, name).is_file()

    def shape(self, item):
        """The build123d Part of an item: memory, then BREP, then built (and stored)."""
        if item.hash in self._shapes:
            return self._shapes[item.hash]
        brep = self.file(item.hash, "part.brep")
        if self.enabled and brep.is_file():
            from build123d import Part, import_brep
            shp = import_brep(str(brep))
            part = Part(shp.wrapped) if not isinstance(shp, Part) else shp
        else:
            from ..hardware.parts.factory import make_part
            part = make_part(item.spec)
            self._checked.add(item.hash)
            if self.enabled:
                from build123d import export_brep
                brep.parent.mkdir(parents=True, exist_ok=True)
                tmp = tmp_name(brep)
                export_brep(part, str(tmp))
                os.replace(tmp, brep)
        self._shapes[item.hash] = part
        return part

    def props(self, item) -> dict:
        pf = self.file(item.hash, "props.json")
        if self.enabled and pf.is_file():
            return json.loads(pf.read_text())
        part = self.shape(item)
        bb = part.bounding_box()
        valid = item.hash in self._checked or bool(part.is_valid)
        props = {"volume": part.volume, "area": part.area, "valid": valid,
                 "solids": len(part.solids()),
                 "bbox": [bb.min.X, bb.min.Y, bb.min.Z, bb.max.X, bb.max.Y, bb.max.Z]}
        if not props["valid"] or props["solids"] != 1 or props["volume"] <= 0:
            raise RuntimeError(f"part {item.name}: invalid solid")
        if self.enabled:
            atomic_write(pf, json.dumps(props))
        return props

"""The part cache ``out/.cache/parts/<spec hash>/`` and the hashes that key it.

Knows: which code makes a cached part's files (:data:`PART_CODE`, found by import), the code
hash over that code's source, a spec's hash, a file's SHA-256, and :class:`PartCache` (a part's
BREP, its measured properties (volume, area, bounding box, centre of mass and matrix of
inertia) and every exported file). May import the ground floor and, lazily
(only when a part must really be built), :mod:`cadgen.hardware.parts` and build123d.

A cache that cannot lie: every file is *sealed* when it is written (:func:`seal`: its SHA-256
and size in ``<file>.sha256`` beside it) and verified when it is read (:func:`verify`). A file
without its seal (a run killed between the two writes) counts as missing; a file whose bytes
differ from its seal, or that does not parse (a BREP that does not load, a ``props.json``
without a positive volume), is unsealed and rebuilt with a warning, never shipped. (The README's
CI example restores this folder from a CI cache, where a truncated file is a real event.)
"""
from __future__ import annotations

import errno
import hashlib
import importlib.util
import json
import math
import os
import pkgutil
import time
from pathlib import Path

from ..fileio import atomic_write, remove_stale, temp_sibling

__all__ = ["CACHE_VERSION", "PART_CODE", "PartCache", "code_hash", "file_sha256", "module_sources",
           "spec_hash", "tmp_name", "seal", "verify", "SEAL_SUFFIX"]

#: the seal of a cache file ``f`` is ``f`` + SEAL_SUFFIX: "<sha256 hex> <size>\n"
SEAL_SUFFIX = ".sha256"

CACHE_VERSION = "1"
#: the code that makes a cached part's files: the part builders, their specs and the gear
#: calculator they call, and the export stage (meshing, STEP/STL writers). Found by import, so a
#: moved or renamed module is still hashed (or fails loudly), never silently skipped.
PART_CODE = ("cadgen.hardware.parts", "cadgen.hardware.specs", "cadgen.standards", "cadgen.errors",
             "cadgen.export")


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
    """A unique temporary sibling of ``path`` naming its owner (several processes may build the
    same cached part at once; each writes its own file and the last os.replace wins with a
    complete file; a killed owner's temporary is removed by a later run)."""
    return temp_sibling(path)


def seal(path: Path) -> str:
    """Record the SHA-256 and size of the cache file ``path`` in ``path.sha256`` (written
    atomically, after the file itself is in place); returns the hash."""
    path = Path(path)
    h = file_sha256(path)
    atomic_write(path.with_name(path.name + SEAL_SUFFIX), f"{h} {path.stat().st_size}\n")
    return h


def verify(path: Path) -> str | None:
    """Why the cache file ``path`` cannot be used, or None when it matches its seal: "missing"
    (no file), "unsealed" (no seal: its writer did not finish), "corrupt" (size or SHA-256
    differ from the seal, or the seal is unreadable)."""
    path = Path(path)
    if not path.is_file():
        return "missing"
    sp = path.with_name(path.name + SEAL_SUFFIX)
    try:
        text = sp.read_text()
    except FileNotFoundError:
        return "unsealed"
    except (OSError, UnicodeDecodeError):
        return "corrupt"
    parts = text.split()
    if len(parts) != 2 or not parts[1].isdigit():
        return "corrupt"
    try:
        if path.stat().st_size != int(parts[1]) or file_sha256(path) != parts[0]:
            return "corrupt"
    except OSError:
        return "corrupt"
    return None


def _unlink(*paths: Path) -> None:
    for p in paths:
        try:
            os.unlink(p)
        except OSError:
            pass


def _props_ok(props) -> bool:
    """Whether ``props`` is what :meth:`PartCache.props` writes: a sound single solid."""
    try:
        nums = [props["volume"], props["area"], *props["bbox"]]
        return (isinstance(props, dict) and props["valid"] is True and props["solids"] == 1
                and len(props["bbox"]) == 6
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                        for x in nums)
                and props["volume"] > 0 and props["area"] > 0)
    except (KeyError, TypeError, IndexError):
        return False


def mass_props(part) -> dict:
    """The solid's centre of mass (mm, part frame) and its matrix of inertia about it per unit
    density (mm^5, OCCT GProp), for the loads stage's masses."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps
    gp = GProp_GProps()
    BRepGProp.VolumeProperties_s(part.wrapped, gp)
    c = gp.CentreOfMass()
    m = gp.MatrixOfInertia()
    return {"centroid": [c.X(), c.Y(), c.Z()],
            "inertia": [[m.Value(i, j) for j in (1, 2, 3)] for i in (1, 2, 3)]}


class PartCache:
    """``out/.cache/parts/<spec hash>/``: part.brep, props.json and exported files.

    Items are anything with ``name``, ``spec`` and ``hash`` (see :class:`cadgen.export.pipeline.Item`).
    """

    def __init__(self, root: Path, enabled: bool = True):
        self.root = Path(root)
        self.enabled = enabled
        self._shapes: dict[str, object] = {}
        self._checked: set[str] = set()     # built here: make_part ran BRepCheck already
        self._good: set[Path] = set()       # verified (or written) in this process
        self._swept: set[Path] = set()      # folders whose dead owners' temporaries are gone
        #: what was found wrong and rebuilt (one line each, naming the file)
        self.warnings: list[str] = []

    def dir(self, h: str) -> Path:
        return self.root / "parts" / h

    def file(self, h: str, name: str) -> Path:
        return self.dir(h) / name

    def usable(self, path: Path) -> bool:
        """Whether the cache file ``path`` matches its seal (verified once per process). A
        corrupt file is removed with a warning (so that it is rebuilt); an unsealed one is
        rebuilt silently; dead owners' temporaries beside it are removed."""
        path = Path(path)
        if not self.enabled:
            return False
        if path in self._good:
            return True
        if path.parent not in self._swept:
            self._swept.add(path.parent)
            remove_stale(path.parent, prefixes=())
        why = verify(path)
        for _ in range(3):
            if why != "corrupt":
                break
            # a concurrent writer may be between renaming its file into place and sealing it:
            # look again before calling the entry corrupt
            time.sleep(0.1)
            why = verify(path)
        if why is None:
            self._good.add(path)
            return True
        if why == "corrupt":
            self.bad(path, "its bytes differ from the SHA-256 recorded when it was written")
        return False

    def bad(self, path: Path, why: str) -> None:
        """Unseal the cache file ``path`` with a warning: no reader uses it again, and its
        rebuild replaces it (atomically: a concurrent build that is copying the file meanwhile
        still finds one)."""
        self.warnings.append(f"{path}: corrupt cache entry ({why}); rebuilt")
        self._good.discard(Path(path))
        _unlink(path.with_name(path.name + SEAL_SUFFIX))

    def sealed(self, path: Path) -> None:
        """Seal a cache file this process has just written."""
        if self.enabled:
            seal(path)
            self._good.add(Path(path))

    def has(self, h: str, name: str) -> bool:
        return self.usable(self.file(h, name))

    def shape(self, item):
        """The build123d Part of an item: memory, then BREP, then built (and stored)."""
        if item.hash in self._shapes:
            return self._shapes[item.hash]
        brep = self.file(item.hash, "part.brep")
        part = None
        if self.usable(brep):
            from build123d import Part, import_brep
            try:
                shp = import_brep(str(brep))
                part = Part(shp.wrapped) if not isinstance(shp, Part) else shp
                if part.wrapped is None or part.wrapped.IsNull() or not part.solids():
                    part = None
            except Exception:   # noqa: BLE001 - OCCT's reader raises various types
                part = None
            if part is None:
                self.bad(brep, "the BREP does not load as a solid")
        if part is None:
            from ..hardware.parts.factory import make_part
            part = make_part(item.spec)
            self._checked.add(item.hash)
            if self.enabled:
                from build123d import export_brep
                brep.parent.mkdir(parents=True, exist_ok=True)
                tmp = tmp_name(brep)
                try:
                    if export_brep(part, str(tmp)) is False:
                        raise OSError(errno.EIO, "OpenCascade could not write the BREP file", str(tmp))
                    os.replace(tmp, brep)
                except BaseException:
                    _unlink(tmp)
                    raise
                self.sealed(brep)
        self._shapes[item.hash] = part
        return part

    def props(self, item) -> dict:
        pf = self.file(item.hash, "props.json")
        if self.usable(pf):
            try:
                props = json.loads(pf.read_text())
            except (OSError, ValueError):
                props = None
            if _props_ok(props):
                return props
            self.bad(pf, "not the properties of a sound solid")
        part = self.shape(item)
        bb = part.bounding_box()
        valid = item.hash in self._checked or bool(part.is_valid)
        props = {"volume": part.volume, "area": part.area, "valid": valid,
                 "solids": len(part.solids()),
                 "bbox": [bb.min.X, bb.min.Y, bb.min.Z, bb.max.X, bb.max.Y, bb.max.Z],
                 **mass_props(part)}
        if not props["valid"] or props["solids"] != 1 or props["volume"] <= 0:
            raise RuntimeError(f"part {item.name}: invalid solid")
        if self.enabled:
            atomic_write(pf, json.dumps(props))
            self.sealed(pf)
        return props

"""Write a design's parts into ``out/<name>/``: STEP, STL, 3MF, DXF, SVG, BOM and manifest.

The build is atomic: everything is written into a temporary folder under ``out/`` and swapped
into ``out/<name>/`` at the end (:mod:`cadgen.export.folder`: what it keeps, the two renames,
leftovers of killed runs); a failed build leaves a previous ``out/<name>/`` untouched.

Parts are cached by the hash of their spec (and of the part-building code) under
``out/.cache/`` (see :mod:`cadgen.export.cache`): a BREP of the solid, its measured properties
and every exported file, so a rebuild of an unchanged design only copies files and never
imports the CAD stack.

Layout of ``out/<name>/``::

    assembly.step   assembly.3mf   bom.csv   bom.json   layout.json   manifest.json
    step/<item>.step   stl/<item>.stl   dxf/<item>.dxf   svg/<item>.svg   (dxf/svg: flat parts)

Knows: the BOM items of a layout and the orchestration of a build. May import the other export
modules, :mod:`cadgen.hardware` and the ground floor.
"""
from __future__ import annotations

import hashlib
import json
import logging
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fileio import design_folder, make_temp_dir, named
from ..hardware.layout import layout, start_transforms
from ..hardware.specs import GearSpec
from .bom import bom_rows, write_bom
from .cache import PartCache, code_hash, spec_hash
from .folder import KEEP_ON_REBUILD, clean_leftovers, hook as _hook, swap_in as _swap_in
from .formats import FORMATS, write_3mf, write_assembly_step, write_step
from .manifest import build_manifest, write_manifest
from .meshes import cached_mesh, mesh_key, mesh_tolerance, part_mesh, store_mesh, to_trimesh
from .outlines import drawing_of, write_dxf, write_gear_drawing, write_svg

__all__ = ["KEEP_ON_REBUILD", "clean_leftovers", "BuildResult", "Item", "build", "items", "items_of",
           "part_meshes"]


# ----------------------------------------------------------------------------- items (BOM lines)
@dataclass
class Item:
    """A distinct part (one spec) and the instances that use it."""

    name: str
    spec: object
    hash: str
    instances: list
    role: str
    flat: bool
    colour: tuple
    description: str
    props: dict = field(default_factory=dict)

    @property
    def quantity(self) -> int:
        return len(self.instances)


def items_of(lay, code: str) -> list[Item]:
    """The distinct parts of a layout keyed under the code hash ``code``."""
    by_hash: dict[str, Item] = {}
    for name, p in lay.parts.items():
        h = spec_hash(p.spec, code)
        if h in by_hash:
            by_hash[h].instances.append(name)
        else:
            by_hash[h] = Item(name=name, spec=p.spec, hash=h, instances=[name], role=p.role,
                              flat=p.flat, colour=p.colour, description=p.description)
    its = list(by_hash.values())
    taken = {i.name for i in its if i.quantity == 1}
    for it in its:
        if it.quantity > 1:
            stripped = {n.rstrip("0123456789").rstrip("_") for n in it.instances}
            if len(stripped) == 1:
                name = stripped.pop()
            else:
                pre = it.role + "_"
                name = pre + "_".join(n[len(pre):] if n.startswith(pre) else n for n in it.instances)
            if name and name not in taken:
                it.name = name
                taken.add(name)
    return its


def items(lay) -> list[Item]:
    """The distinct parts (BOM items) of a layout, each with its spec hash and instances."""
    return items_of(lay, code_hash())


# ----------------------------------------------------------------------------- meshes in memory
def part_meshes(design, lay=None, out: str | Path = "out", *, cache: bool = True,
                by: str = "item") -> dict:
    """Meshes of a design's parts in memory, at the design's ``checks.mesh_linear`` /
    ``checks.mesh_angular_deg``: ``{item name: (vertices (n, 3) float, faces (m, 3) int)}``
    in each part's own frame (``by="part"``: keyed by part instance, the instances of one item
    sharing the very same arrays).

    Read from the part cache ``out/.cache/parts/<spec hash>/part-<mesh key>.npz`` (what
    ``cadgen build`` writes); a missing part is built (its BREP stored), meshed and stored there
    (npz and STL), so a later ``cadgen build`` reuses it. ``lay`` defaults to ``layout(design)``.
    A corrupt cache entry is rebuilt, with a warning on the ``cadgen.cache`` logger.
    """
    if by not in ("item", "part"):
        raise ValueError(f"by must be 'item' or 'part', got {by!r}")
    lay = layout(design) if lay is None else lay
    pc = PartCache(Path(out) / ".cache", enabled=cache)
    mk, tol = mesh_key(design), mesh_tolerance(design)
    res = {}
    for it in items(lay):
        v, f = cached_mesh(pc, it, mk, tol, store=True)
        for w in pc.warnings:
            logging.getLogger("cadgen.cache").warning("warning: %s", w)
        pc.warnings.clear()
        mesh = (np.asarray(v, float), np.asarray(f, np.int64))
        if by == "item":
            res[it.name] = mesh
        else:
            for n in it.instances:
                res[n] = mesh
    return res


# ----------------------------------------------------------------------------- the build
@dataclass
class BuildResult:
    name: str
    out_dir: Path
    files: dict
    items: list
    timings: dict
    cached: bool
    warnings: tuple = ()

    def to_dict(self) -> dict:
        return {"name": self.name, "out_dir": str(self.out_dir), "files": self.files,
                "timings": self.timings, "cached": self.cached, "warnings": list(self.warnings)}


def _wanted_files(its, formats, mk: str) -> dict:
    """{item hash: {cache file name: output path relative to out/<name>/ (None: cache only)}}."""
    want = {}
    for it in its:
        w = {"props.json": None}
        if "step" in formats:
            w["part.step"] = f"step/{it.name}.step"
        if "stl" in formats:
            w[f"part-{mk}.stl"] = f"stl/{it.name}.stl"
        drawable = it.flat and (drawing_of(it.spec) is not None or isinstance(it.spec, GearSpec))
        if drawable and "dxf" in formats:
            w["part.dxf"] = f"dxf/{it.name}.dxf"
        if drawable and "svg" in formats:
            w["part.svg"] = f"svg/{it.name}.svg"
        want[it.hash] = w
    return want


def _make_part_file(pc: PartCache, it: Item, fname: str, path: Path, mk: str, tol) -> None:
    """Write one missing cache file of an item (``fname`` as in :func:`_wanted_files`; ``mk``,
    ``tol``: the mesh key and tolerance)."""
    if fname == "props.json":
        pc.props(it)
    elif fname == "part.step":
        write_step(path, pc.shape(it), it.name)
    elif fname.endswith(".stl"):
        m = to_trimesh(*part_mesh(pc.shape(it), it.spec, *tol))
        if not m.is_volume:
            raise RuntimeError(f"part {it.name}: STL is not a closed volume")
        store_mesh(pc, it, mk, m)
    elif fname in ("part.dxf", "part.svg"):
        loops = drawing_of(it.spec)
        if loops is None:
            write_gear_drawing(pc.shape(it), path if fname == "part.dxf" else None,
                               path if fname == "part.svg" else None)
        elif fname == "part.dxf":
            write_dxf(path, loops)
        else:
            write_svg(path, loops)


def _assembly_hash(lay, its, T0, mk: str) -> str:
    """Hash of what the assembly files show: items, names, poses, colours, mesh tolerance."""
    asm = hashlib.sha256()
    for name, p in lay.parts.items():
        h = next(i.hash for i in its if name in i.instances)
        asm.update(f"{name}|{h}|{p.colour}|{np.round(T0[name], 9).tolist()}|".encode())
    asm.update(mk.encode())
    return asm.hexdigest()[:24]


def build(design, out: str | Path = "out", formats=FORMATS, *, cache: bool = True,
          fail_after: str | None = None, progress=None) -> BuildResult:
    """Build every part of ``design`` and write the requested formats into ``out/<name>/``.

    ``fail_after`` (tests only): raise after writing that many files into the temp folder.
    ``progress(stage, done, total)``: told of the stages ("parts": part files made of the
    total, "assembly", "files").
    """
    try:
        return _build(design, out, formats, cache=cache, fail_after=fail_after, progress=progress)
    except OSError as exc:       # a write that names no path (a full disk): name the folder
        raise named(exc, Path(out) / design.name)


def _build(design, out, formats, *, cache: bool, fail_after, progress=None) -> BuildResult:
    report = progress or (lambda *a: None)
    t_start = time.perf_counter()
    formats = tuple(dict.fromkeys(f.lower() for f in formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        from ..errors import DesignError
        raise DesignError("--format", f"unknown format {bad[0]!r} (use {', '.join(FORMATS)})")
    final = design_folder(out, design.name)
    out = final.parent
    lay = layout(design)
    code = code_hash()
    its = items_of(lay, code)
    pc = PartCache(out / ".cache", enabled=cache)
    mk, tol = mesh_key(design), mesh_tolerance(design)
    T0 = start_transforms(design)
    timings: dict[str, float] = {}
    built_any = False

    # ---- per-part files into the cache
    want = _wanted_files(its, formats, mk)
    t = time.perf_counter()
    todo = sum(1 for it in its for f in want[it.hash] if not pc.has(it.hash, f))
    report("parts", 0, todo)
    done = 0
    for it in its:
        for fname in want[it.hash]:
            if pc.has(it.hash, fname):
                continue
            report("parts", done, todo)
            done += 1
            built_any = True
            path = pc.file(it.hash, fname)
            path.parent.mkdir(parents=True, exist_ok=True)
            _make_part_file(pc, it, fname, path, mk, tol)
            pc.sealed(path)
        it.props = pc.props(it)
    timings["parts"] = time.perf_counter() - t

    # ---- assembly files (cached by the hash of items, names, poses, colours, mesh tolerance)
    report("parts", done, todo)
    adir = out / ".cache" / "assembly" / _assembly_hash(lay, its, T0, mk)
    report("assembly", 0, 0)
    t = time.perf_counter()
    item_of = {n: it for it in its for n in it.instances}
    if "step" in formats and not pc.usable(adir / "assembly.step"):
        built_any = True
        write_assembly_step(adir / "assembly.step", design.name,
                            [(name, pc.shape(item_of[name]), T0[name], p.colour)
                             for name, p in lay.parts.items()])
        pc.sealed(adir / "assembly.step")
    if "3mf" in formats and not pc.usable(adir / "assembly.3mf"):
        built_any = True
        objs = []
        for name, p in lay.parts.items():
            v, f = cached_mesh(pc, item_of[name], mk, tol, store=False)
            objs.append({"name": name, "colour": p.colour, "vertices": v, "faces": f,
                         "matrix": T0[name]})
        adir.mkdir(parents=True, exist_ok=True)
        write_3mf(adir / "assembly.3mf", objs)
        pc.sealed(adir / "assembly.3mf")
    timings["assembly"] = time.perf_counter() - t

    # ---- assemble the output folder
    report("files", 0, 0)
    clean_leftovers(out)
    tmpdir = make_temp_dir(out, f".build-{design.name}")
    n_written = 0
    try:
        files = {}

        def put(src: Path, rel: str):
            nonlocal n_written
            dst = tmpdir / rel
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
            files[rel] = None
            n_written += 1
            if fail_after is not None and n_written >= int(fail_after):
                raise RuntimeError("build aborted (fail_after)")

        for it in its:
            for fname, rel in want[it.hash].items():
                if rel is not None:
                    put(pc.file(it.hash, fname), rel)
        for f in ("step", "3mf"):
            if f in formats:
                put(adir / f"assembly.{f}", f"assembly.{f}")
        files.update(dict.fromkeys(write_bom(tmpdir, bom_rows(design, its))))
        with open(tmpdir / "layout.json", "w") as fh:
            json.dump(lay.to_dict(), fh, indent=1, default=float)
        files["layout.json"] = None
        manifest = build_manifest(design, lay, tmpdir, files, formats, its, code)
        write_manifest(tmpdir, manifest)
        _hook("written")
        _swap_in(tmpdir, final, out, design.name)
    except BaseException:
        shutil.rmtree(tmpdir, ignore_errors=True)
        raise
    timings["total"] = time.perf_counter() - t_start
    return BuildResult(name=design.name, out_dir=final, files=manifest["files"], items=its,
                       timings=timings, cached=not built_any,
                       warnings=tuple(lay.warnings) + tuple(pc.warnings))

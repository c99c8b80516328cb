"""Write a design's parts into ``out/<name>/``: STEP, STL, 3MF, DXF, SVG, BOM and manifest.

The build is atomic: everything is written into a temporary folder under ``out/`` and swapped
into ``out/<name>/`` at the end (:mod:`cadgen.export.folder`: what it keeps, the two renames,
leftovers of killed runs); a failed build leaves a previous ``out/<name>/`` untouched.

Once the solids exist, the drawings and the exploded view are made in forked children beside
the meshes, STEP, cutting and nest files (:mod:`cadgen.export.forked`: when and why not; the
files are the same bytes either way).

Parts are cached by the hash of their spec (and of the part-building code) under
``out/.cache/`` (see :mod:`cadgen.export.cache`): a BREP of the solid, its measured properties
and every exported file, so a rebuild of an unchanged design only copies files and never
imports the CAD stack.

Layout of ``out/<name>/``::

    assembly.step   assembly.3mf   bom.csv   bom.json   layout.json   manifest.json
    gear_data.json (gears)   exploded.svg   exploded.png
    step/<item>.step   stl/<item>.stl   svg/<item>.svg (flat parts)
    dxf/<item>.dxf (cutting files: plates, spacers, gears)   nest/<material>-<t>mm.dxf
    drawings/<item>.svg   drawings/<item>.pdf   drawings/drawings.pdf

Knows: the BOM items of a layout and the orchestration of a build. May import the other export
modules, :mod:`cadgen.hardware` and the ground floor.
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..fileio import atomic_write, design_folder, make_temp_dir, named
from ..hardware.layout import layout, start_transforms
from ..hardware.specs import GearSpec, KeySpec, PlateSpec, SpacerSpec, StandardSpec
from .bom import bom_rows, item_numbers, write_bom
from .cache import PartCache, code_hash, spec_hash
from .folder import KEEP_ON_REBUILD, clean_leftovers, hook as _hook, swap_in as _swap_in
from .formats import FORMATS, write_3mf, write_assembly_step, write_step
from .manifest import build_manifest, write_manifest
from .meshes import cached_mesh, mesh_key, mesh_tolerance, part_mesh, store_mesh, to_trimesh
from .reproducible import date_tag
from .nesting import is_plate_stock, nest, nest_file_name, nest_groups, write_nest_dxf
from .cutting import cut_profile, offset_profile, write_cut_dxf
from . import forked
from .outlines import drawing_of, write_gear_drawing, write_svg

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


def _cut_key(design, kerf: float) -> str:
    """What a cutting file depends on beyond its spec: the design keys it reads and the kerf."""
    hw, chk = design.hardware, design.checks
    # the gears' files carry their data table, whose limits come from the backlash checks
    blob = (f"{hw.ream_allowance!r}|{hw.fit!r}|{chk.mesh_linear!r}|{kerf!r}|{date_tag()}|"
            f"{chk.min_backlash!r}|{chk.max_backlash!r}|{design.gears.to_dict()!r}")
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def _wanted_files(its, formats, mk: str, ck: str = "") -> dict:
    """{item hash: {cache file name: output path relative to out/<name>/ (None: cache only)}}.

    Dated files (STEP) carry :func:`~cadgen.export.reproducible.date_tag` in their cache name."""
    want = {}
    dt = date_tag()
    for it in its:
        w = {"props.json": None}
        if "step" in formats:
            w[f"part{dt}.step"] = f"step/{it.name}.step"
        if "stl" in formats:
            w[f"part-{mk}.stl"] = f"stl/{it.name}.stl"
        drawable = it.flat and (drawing_of(it.spec) is not None or isinstance(it.spec, GearSpec))
        cuttable = isinstance(it.spec, (PlateSpec, SpacerSpec, GearSpec))
        if cuttable and "dxf" in formats:
            w[f"cut-{ck}.dxf"] = f"dxf/{it.name}.dxf"
        if drawable and "svg" in formats:
            w["part.svg"] = f"svg/{it.name}.svg"
        want[it.hash] = w
    return want


#: cutting profiles made during this build, {(item hash, cut key): profile}: the part's DXF and
#: the nested sheet share one (a gear's profile samples its flanks)
_PROFILES: dict = {}
#: meshes made during this build, {item hash: (vertices, faces)}: the STL's mesh is the 3MF's
#: (without a cache, ``--no-cache``, the 3MF meshed every instance again)
_MESHES: dict = {}


def _profile(pc: PartCache, it: Item, design, kerf: float):
    key = (it.hash, _cut_key(design, kerf))
    if key not in _PROFILES:
        shape = pc.shape(it) if isinstance(it.spec, GearSpec) else None
        _PROFILES[key] = offset_profile(cut_profile(it.spec, it.name, design, shape), kerf)
    return _PROFILES[key]


def _make_part_file(pc: PartCache, it: Item, fname: str, path: Path, mk: str, tol,
                    design=None, kerf: float = 0.0) -> None:
    """Write one missing cache file of an item (``fname`` as in :func:`_wanted_files`; ``mk``,
    ``tol``: the mesh key and tolerance)."""
    if fname.startswith("cut-"):
        write_cut_dxf(path, _profile(pc, it, design, kerf))
    elif fname == "props.json":
        pc.props(it)
    elif fname.startswith("part") and fname.endswith(".step"):
        write_step(path, pc.shape(it), it.name)
    elif fname.endswith(".stl"):
        m = to_trimesh(*part_mesh(pc.shape(it), it.spec, *tol))
        if not m.is_volume:
            raise RuntimeError(f"part {it.name}: STL is not a closed volume")
        store_mesh(pc, it, mk, m)
        _MESHES[it.hash] = (np.asarray(m.vertices, float), np.asarray(m.faces, np.int64))
    elif fname == "part.svg":
        loops = drawing_of(it.spec)
        if loops is None:
            write_gear_drawing(pc.shape(it), None, path)
        else:
            write_svg(path, loops)


#: part specs that are bought by designation, not made (no drawing, no cutting file)
BOUGHT = (StandardSpec, KeySpec)


@dataclass
class _DrawingPlan:
    """What the drawings stage writes: ``files`` {output path: cached file}; ``todo`` the
    (item, svg, pdf) sheets to make; ``sheets`` every sheet's SVG in order; the combined PDF
    ``both`` and whether it must be made."""

    files: dict
    todo: list
    sheets: list
    both: Path
    both_todo: bool


def _drawing_plan(design, its, pc: PartCache, cache: bool) -> _DrawingPlan:
    """The drawings of every made item (SVG, PDF; cached under the item's hash) and the
    combined PDF (cached by them all); bought parts, ordered by their standard designation,
    get none."""
    from ..version import __version__
    files: dict = {}
    todo, keys, svgs = [], [], []
    for it in its:
        if isinstance(it.spec, BOUGHT):
            continue
        blob = f"{design.digest}|{it.name}|{it.quantity}|{__version__}|{date_tag()}"
        key = hashlib.sha256(blob.encode()).hexdigest()[:12]
        keys.append(key)
        svg, pdf = pc.file(it.hash, f"drawing-{key}.svg"), pc.file(it.hash, f"drawing-{key}.pdf")
        if not (cache and svg.is_file() and pdf.is_file()):
            todo.append((it, svg, pdf))
        files[f"drawings/{it.name}.svg"] = svg
        files[f"drawings/{it.name}.pdf"] = pdf
        svgs.append(svg)
    both = pc.root / "drawings" / hashlib.sha256("|".join(keys).encode()).hexdigest()[:24] / "drawings.pdf"
    files["drawings/drawings.pdf"] = both
    return _DrawingPlan(files, todo, svgs, both, bool(todo) or not (cache and both.is_file()))


def _make_drawings(plan: _DrawingPlan, design, pc: PartCache, bom: dict) -> None:
    """Write the sheets and the combined PDF that ``plan`` lacks (each SVG parsed once, for its
    own PDF and the combined one). ``bom``: the build's :func:`bom_rows`."""
    from ..version import __version__
    from .drawings import part_sheet, sheet_svg, svg_drawing, write_pdf
    rows = {r["item"]: r for r in bom["items"]}
    parsed: dict = {}       # svg path -> its ReportLab drawing, for sheets made now
    for it, svg, pdf in plan.todo:
        text = sheet_svg(part_sheet(it, pc.shape(it), design, rows[it.name], __version__))
        atomic_write(svg, text)
        parsed[svg] = svg_drawing(text)
        write_pdf(pdf, [parsed[svg]], f"{design.name}: {it.name}")
    if plan.both_todo:
        write_pdf(plan.both, [parsed.get(p) or p.read_text(encoding="utf-8") for p in plan.sheets],
                  f"{design.name}: drawings")


def _make_exploded(adir: Path, lay, shapes: dict, T0: dict, numbers: dict, pc: PartCache) -> None:
    from .exploded import exploded_view
    adir.mkdir(parents=True, exist_ok=True)
    exploded_view(adir, lay, shapes, T0, numbers)
    pc.sealed(adir / "exploded.png")
    pc.sealed(adir / "exploded.svg")


def _assembly_hash(lay, its, T0, mk: str) -> str:
    """Hash of what the assembly files show: items, names, poses, colours, mesh tolerance."""
    asm = hashlib.sha256()
    for name, p in lay.parts.items():
        h = next(i.hash for i in its if name in i.instances)
        asm.update(f"{name}|{h}|{p.colour}|{np.round(T0[name], 9).tolist()}|".encode())
    asm.update(mk.encode())
    asm.update(date_tag().encode())
    return asm.hexdigest()[:24]


def _assembly_files(design, lay, its, pc: PartCache, formats, adir: Path, T0, mk: str, tol,
                    timings: dict) -> bool:
    """assembly.step and assembly.3mf into ``adir`` (cached by :func:`_assembly_hash`); True
    when either was made now."""
    made = False
    t = time.perf_counter()
    item_of = {n: it for it in its for n in it.instances}
    if "step" in formats and not pc.usable(adir / "assembly.step"):
        made = True
        write_assembly_step(adir / "assembly.step", design.name,
                            [(name, pc.shape(item_of[name]), T0[name], p.colour)
                             for name, p in lay.parts.items()],
                            {name: it.name for name, it in item_of.items()})
        pc.sealed(adir / "assembly.step")
    if "3mf" in formats and not pc.usable(adir / "assembly.3mf"):
        made = True
        objs = []
        for name, p in lay.parts.items():
            it = item_of[name]
            v, f = _MESHES.get(it.hash) or cached_mesh(pc, it, mk, tol, store=False)
            objs.append({"name": name, "colour": p.colour, "vertices": v, "faces": f,
                         "matrix": T0[name]})
        adir.mkdir(parents=True, exist_ok=True)
        write_3mf(adir / "assembly.3mf", objs)
        pc.sealed(adir / "assembly.3mf")
    timings["assembly"] = time.perf_counter() - t
    return made


def _nest_files(design, lay, its, pc: PartCache, cache: bool, out: Path, T0, mk: str,
                kerf: float, timings: dict) -> tuple[dict, bool]:
    """({output path: cached file} of the nested sheets per material and thickness, cached
    like the assembly; whether any was made now)."""
    t = time.perf_counter()
    nest_files: dict[str, Path] = {}
    made = False
    hw = design.hardware
    blob = (f"{_assembly_hash(lay, its, T0, mk)}|{_cut_key(design, kerf)}|{hw.sheet_size!r}|"
            f"{hw.nest_spacing!r}|{hw.material!r}")
    ndir = out / ".cache" / "nest" / hashlib.sha256(blob.encode()).hexdigest()[:24]
    index = ndir / "index.json"
    if cache and index.is_file():
        names = json.loads(index.read_text())
    else:
        made = True
        profiles = {it.name: _profile(pc, it, design, kerf) for it in its
                    if is_plate_stock(it.spec)}
        names = []
        for (mat, thick), parts in nest_groups(design, its, profiles).items():
            rel = nest_file_name(mat, thick)
            placed = nest(parts, hw.sheet_size, hw.nest_spacing)
            write_nest_dxf(ndir / rel, parts, placed, hw.sheet_size)
            names.append(rel)
        atomic_write(index, json.dumps(names))
    nest_files = {rel: ndir / rel for rel in names}
    timings["nest"] = time.perf_counter() - t
    return nest_files, made


def build(design, out: str | Path = "out", formats=FORMATS, *, cache: bool = True,
          fail_after: str | None = None, progress=None, kerf: float = 0.0) -> BuildResult:
    """Build every part of ``design`` and write the requested formats into ``out/<name>/``.

    ``kerf`` (mm, the width of the cut): the cutting files' contours are compensated by half
    of it (outlines outward, holes inward); 0 draws the parts at size.

    ``fail_after`` (tests only): raise after writing that many files into the temp folder.
    ``progress(stage, done, total)``: told of the stages ("parts": part files made of the
    total, "assembly", "files").
    """
    try:
        return _build(design, out, formats, cache=cache, fail_after=fail_after, progress=progress,
                      kerf=kerf)
    except OSError as exc:       # a write that names no path (a full disk): name the folder
        raise named(exc, Path(out) / design.name)


def _build(design, out, formats, *, cache: bool, fail_after, progress=None,
           kerf: float = 0.0) -> BuildResult:
    report = progress or (lambda *a: None)
    t_start = time.perf_counter()
    _PROFILES.clear()
    _MESHES.clear()
    formats = tuple(dict.fromkeys(f.lower() for f in formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        from ..errors import DesignError
        raise DesignError("--format", f"unknown format {bad[0]!r} (use {', '.join(FORMATS)})")
    if not (isinstance(kerf, (int, float)) and math.isfinite(kerf) and 0 <= kerf < 5):
        from ..errors import DesignError
        raise DesignError("--kerf", f"must be a width in mm, 0 <= kerf < 5, got {kerf!r}")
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

    # ---- per-part files into the cache: the solids' properties first (they build the solids,
    # which the drawings and the exploded view need), the other files beside those two stages
    want = _wanted_files(its, formats, mk, _cut_key(design, kerf))
    adir = out / ".cache" / "assembly" / _assembly_hash(lay, its, T0, mk)
    t = time.perf_counter()
    missing = {it.hash: [f for f in want[it.hash] if not pc.has(it.hash, f)] for it in its}
    todo = sum(len(m) for m in missing.values())
    report("parts", 0, todo)
    done = 0
    # forking is decided before the first OCCT operation of the build (forked.prepare), and
    # only when something is to be made (a cached rebuild imports no CAD library)
    may_fork = False
    if any(missing.values()) or ("pdf" in formats and not all(
            pc.usable(_p) for _p in (adir / "exploded.png", adir / "exploded.svg"))):
        may_fork = forked.prepare()
    for it in its:
        if "props.json" in missing[it.hash]:
            report("parts", done, todo)
            done += 1
            built_any = True
        it.props = pc.props(it)
    timings["parts"] = time.perf_counter() - t
    bom = bom_rows(design, its)     # once per build: drawings, exploded balloons, bom files

    # ---- drawings and the exploded view, in forked children where they may (forked.py); the
    # timings "drawings" and "exploded" are what this process spent on them (0 when forked)

    def timed(key: str, fn):
        def run():
            t0 = time.perf_counter()
            fn()
            timings[key] = timings.get(key, 0.0) + time.perf_counter() - t0
        return run

    timings["drawings"] = timings["exploded"] = 0.0
    jobs = []
    drawing_files: dict[str, Path] = {}
    item_of = {n: it for it in its for n in it.instances}
    if "pdf" in formats:
        plan = _drawing_plan(design, its, pc, cache)
        drawing_files = plan.files
        if plan.todo or plan.both_todo:
            built_any = True
            for it, _, _ in plan.todo:
                pc.shape(it)           # in memory before a fork: the child builds nothing
            jobs.append(forked.start(timed("drawings", lambda: _make_drawings(plan, design, pc, bom)),
                                    may_fork))
        if not (pc.usable(adir / "exploded.png") and pc.usable(adir / "exploded.svg")):
            built_any = True
            shapes = {name: pc.shape(item_of[name]) for name in lay.parts}
            numbers = item_numbers(bom)
            jobs.append(forked.start(timed("exploded", lambda: _make_exploded(adir, lay, shapes, T0,
                                                                       numbers, pc)), may_fork))
    try:
        t = time.perf_counter()
        for it in its:
            for fname in missing[it.hash]:
                if fname == "props.json":
                    continue
                report("parts", done, todo)
                done += 1
                built_any = True
                path = pc.file(it.hash, fname)
                path.parent.mkdir(parents=True, exist_ok=True)
                _make_part_file(pc, it, fname, path, mk, tol, design, kerf)
                pc.sealed(path)
        timings["parts"] += time.perf_counter() - t
        report("parts", done, todo)
        report("assembly", 0, 0)
        built_any = _assembly_files(design, lay, its, pc, formats, adir, T0, mk, tol, timings) or built_any
        nest_files, made = ({}, False) if "dxf" not in formats else \
            _nest_files(design, lay, its, pc, cache, out, T0, mk, kerf, timings)
        built_any = built_any or made
        t = time.perf_counter()
        for job in jobs:
            forked.finish(job)
        timings["wait"] = time.perf_counter() - t - timings["drawings"] - timings["exploded"]
    finally:
        for job in jobs:
            forked.cancel(job)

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
        for rel, src in list(nest_files.items()) + list(drawing_files.items()):
            put(src, rel)
        for f in ("step", "3mf"):
            if f in formats:
                put(adir / f"assembly.{f}", f"assembly.{f}")
        if "pdf" in formats:
            for f in ("exploded.svg", "exploded.png"):
                put(adir / f, f)
        files.update(dict.fromkeys(write_bom(tmpdir, bom)))
        if any(isinstance(it.spec, GearSpec) for it in its):
            from ..design.tables import gear_pair
            from ..standards.gear_inspection import gear_data
            chk = design.checks
            with open(tmpdir / "gear_data.json", "w") as fh:
                json.dump(gear_data(gear_pair(design.linkage, design.gears), chk.min_backlash,
                                    chk.max_backlash), fh, indent=1)
            files["gear_data.json"] = None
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
    _PROFILES.clear()
    _MESHES.clear()
    timings["total"] = time.perf_counter() - t_start
    return BuildResult(name=design.name, out_dir=final, files=manifest["files"], items=its,
                       timings=timings, cached=not built_any,
                       warnings=tuple(lay.warnings) + tuple(pc.warnings))

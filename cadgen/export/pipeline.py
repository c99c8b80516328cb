"""Write a design's parts into ``out/<name>/``: STEP, STL, 3MF, DXF, SVG, BOM and manifest.

The build is atomic: everything is written into a temporary folder under ``out/`` and renamed
into ``out/<name>/`` at the end; a failed build leaves a previous ``out/<name>/`` untouched.

Parts are cached by the hash of their spec (and of the part-building code) under
``out/.cache/``: a BREP of the solid, its measured properties and every exported file, so a
rebuild of an unchanged design only copies files and never imports the CAD stack.

OCCT keeps the finest triangulation stored on a shape and silently reuses it for a coarser
export; every mesh here is made after ``BRepTools.Clean_s`` removed any stored triangulation,
at exactly the design's ``checks.mesh_linear`` / ``checks.mesh_angular_deg``.

Layout of ``out/<name>/``::

    assembly.step   assembly.3mf   bom.csv   bom.json   layout.json   manifest.json
    step/<item>.step   stl/<item>.stl   dxf/<item>.dxf   svg/<item>.svg   (dxf/svg: flat parts)
"""
from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import shutil
import tempfile
import uuid
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from ..version import __version__
from ..fileio import atomic_write
from ..hardware.layout import Arc, GearSpec, Line, PinSpec, PlateSpec, SpacerSpec, layout, start_transforms

FORMATS = ("step", "stl", "3mf", "dxf", "svg")
CACHE_VERSION = "1"
STEP_TIMESTAMP = "2000-01-01T00:00:00"
#: the code that makes a cached part's files: the part builders, their specs and the gear
#: calculator they call, and the export stage (meshing, STEP/STL writers). Found by import, so a
#: moved or renamed module is still hashed (or fails loudly), never silently skipped.
PART_CODE = ("cadgen.hardware.parts", "cadgen.hardware.specs", "cadgen.standards",
             "cadgen.export")


def _module_sources(names) -> list[tuple[str, bytes]]:
    """(module name, source bytes) of the named modules and of every module below a named
    package, in name order."""
    import importlib
    import pkgutil
    found: dict[str, bytes] = {}
    for name in names:
        mod = importlib.import_module(name)
        mods = [mod]
        if hasattr(mod, "__path__"):
            mods += [importlib.import_module(m.name)
                     for m in pkgutil.walk_packages(mod.__path__, name + ".")]
        for m in mods:
            src = m.__spec__.loader.get_source(m.__name__)
            if src is None:
                raise RuntimeError(f"no source for {m.__name__}: the part cache cannot be keyed")
            found[m.__name__] = src.encode()
    return sorted(found.items())


_CODE_HASH: str | None = None


def _code_hash() -> str:
    """16 hex digits over CACHE_VERSION and the source of :data:`PART_CODE` (memoised)."""
    global _CODE_HASH
    if _CODE_HASH is None:
        h = hashlib.sha256(CACHE_VERSION.encode())
        for name, src in _module_sources(PART_CODE):
            h.update(name.encode() + b"\0")
            h.update(src)
        _CODE_HASH = h.hexdigest()[:16]
    return _CODE_HASH


def spec_hash(spec, code: str | None = None) -> str:
    blob = json.dumps(spec.to_dict(), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(((code or _code_hash()) + blob).encode()).hexdigest()[:24]


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()



#: entries of out/<name>/ that a rebuild keeps (a sweep's variants live in their own folders);
#: check and report outputs describe the previous parts and are replaced by the rebuild
KEEP_ON_REBUILD = ("sweep",)


def _tmp_name(path: Path) -> Path:
    """A unique temporary sibling of ``path`` (several processes may build the same cached part
    at once; each writes its own file and the last os.replace wins with a complete file)."""
    return path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")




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


def _items(lay, code: str) -> list[Item]:
    by_hash: dict[str, Item] = {}
    for name, p in lay.parts.items():
        h = spec_hash(p.spec, code)
        if h in by_hash:
            by_hash[h].instances.append(name)
        else:
            by_hash[h] = Item(name=name, spec=p.spec, hash=h, instances=[name], role=p.role,
                              flat=p.flat, colour=p.colour, description=p.description)
    items = list(by_hash.values())
    taken = {i.name for i in items if i.quantity == 1}
    for it in items:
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
    return items


def stock_of(spec) -> tuple[str, float | None]:
    if isinstance(spec, PlateSpec):
        return f"plate {spec.thickness:g} mm", spec.thickness
    if isinstance(spec, PinSpec):
        return f"round bar D{spec.diameter:g} x {spec.length:g} mm", spec.diameter
    if isinstance(spec, SpacerSpec):
        return f"tube D{spec.outer_diameter:g}/{spec.inner_diameter:g} x {spec.length:g} mm", spec.length
    if isinstance(spec, GearSpec):
        k = spec.kwargs()
        what = "internal spur gear" if spec.kind == "ring" else "spur gear"
        return f"{what} m{k['module']:g} z{k['teeth']} b{k['face_width']:g} mm", k["face_width"]
    return "", None


def _material(design, spec) -> tuple[str, float]:
    hw = design.hardware
    if isinstance(spec, PinSpec):
        return hw.pin_material, hw.pin_density
    return hw.material, hw.density


# ----------------------------------------------------------------------------- meshes
def mesh_shape(shape, linear: float, angular_rad: float):
    """(vertices (n, 3), faces (m, 3)) of an OCCT shape at exactly this tolerance.

    Clears any triangulation stored on the shape first (OCCT would reuse a finer one).
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    w = shape.wrapped if hasattr(shape, "wrapped") else shape
    BRepTools.Clean_s(w)
    BRepMesh_IncrementalMesh(w, linear, False, angular_rad, True)
    verts, faces, off = [], [], 0
    exp = TopExp_Explorer(w, TopAbs_FACE)
    while exp.More():
        f = TopoDS.Face_s(exp.Current())
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(f, loc)
        if tri is not None:
            tr = loc.Transformation()
            nn = tri.NbNodes()
            v = np.empty((nn, 3))
            for i in range(1, nn + 1):
                p = tri.Node(i).Transformed(tr)
                v[i - 1] = (p.X(), p.Y(), p.Z())
            nt = tri.NbTriangles()
            t = np.empty((nt, 3), dtype=np.int64)
            for i in range(1, nt + 1):
                t[i - 1] = tri.Triangle(i).Get()
            t -= 1
            if f.Orientation() == TopAbs_REVERSED:
                t = t[:, ::-1]
            verts.append(v)
            faces.append(t + off)
            off += nn
        exp.Next()
    return np.vstack(verts), np.vstack(faces)


def _face_triangles(face_w):
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_REVERSED
    from OCP.TopLoc import TopLoc_Location
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face_w, loc)
    tr = loc.Transformation()
    nn = tri.NbNodes()
    v = np.empty((nn, 3))
    for i in range(1, nn + 1):
        p = tri.Node(i).Transformed(tr)
        v[i - 1] = (p.X(), p.Y(), p.Z())
    t = np.array([tri.Triangle(i).Get() for i in range(1, tri.NbTriangles() + 1)], dtype=np.int64) - 1
    if face_w.Orientation() == TopAbs_REVERSED:
        t = t[:, ::-1]
    return v, t


def mesh_prism(part, linear: float, angular_rad: float):
    """Mesh of a straight prism (a flat part on 0 <= z <= h) from its meshed bottom face.

    The bottom face is meshed by OCCT at this tolerance (after clearing stored triangulations);
    top cap and side walls follow exactly, so the mesh is closed by construction. Used for flat
    parts, whose involute flanks (cusp at the base circle) make BRepMesh fold side triangles.
    """
    from build123d import Axis
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools
    bb = part.bounding_box()
    h = bb.max.Z - bb.min.Z
    face = part.faces().sort_by(Axis.Z)[0]
    w = face.wrapped
    BRepTools.Clean_s(w)
    BRepMesh_IncrementalMesh(w, linear, False, angular_rad, True)
    v, t = _face_triangles(w)
    # orient the cap CCW seen from +z
    n = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])[:, 2]
    t = np.where((n < 0)[:, None], t[:, ::-1], t)
    z0 = float(v[:, 2].mean())
    nv = len(v)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = np.sort(e, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    bnd = e[cnt[inv] == 1]           # boundary edges, interior on their left
    top = v.copy()
    top[:, 2] = z0 + h
    verts = np.vstack([v, top])
    a, b = bnd[:, 0], bnd[:, 1]
    sides = np.concatenate([np.stack([a, b, b + nv], 1), np.stack([a, b + nv, a + nv], 1)])
    faces = np.vstack([t[:, ::-1], t + nv, sides])
    return verts, faces


def part_mesh(part, spec, linear: float, angular_rad: float):
    """(vertices, faces) of a part at this tolerance: prisms from their section, else BRepMesh."""
    if isinstance(spec, (PlateSpec, SpacerSpec)) or (isinstance(spec, GearSpec) and spec.kind == "planet"):
        return mesh_prism(part, linear, angular_rad)
    return mesh_shape(part, linear, angular_rad)


def to_trimesh(vertices, faces):
    import trimesh
    m = trimesh.Trimesh(vertices=vertices, faces=faces, process=True)
    m.merge_vertices(digits_vertex=7)
    return m


def write_3mf(path: Path, objects: list[dict]) -> None:
    """A minimal 3MF (core spec, millimetres): objects with a name, a colour, a mesh and a
    transform. objects: [{"name", "colour" (rgba 0..1), "vertices", "faces", "matrix" (4x4)}]."""
    cols = []
    for o in objects:
        r, g, b, a = (int(round(255 * c)) for c in o["colour"])
        cols.append(f'#{r:02X}{g:02X}{b:02X}{a:02X}')
    out = io.StringIO()
    out.write('<?xml version="1.0" encoding="UTF-8"?>\n'
              '<model unit="millimeter" xml:lang="en-US" '
              'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">\n'
              '<metadata name="Application">cadgen</metadata>\n<resources>\n'
              '<basematerials id="1">\n')
    for o, c in zip(objects, cols):
        out.write(f'<base name="{escape(o["name"])}" displaycolor="{c}"/>\n')
    out.write('</basematerials>\n')
    for k, o in enumerate(objects):
        oid = k + 2
        out.write(f'<object id="{oid}" name="{escape(o["name"])}" type="model" pid="1" pindex="{k}">'
                  '<mesh><vertices>\n')
        out.write("".join(f'<vertex x="{x:.6f}" y="{y:.6f}" z="{z:.6f}"/>\n' for x, y, z in o["vertices"]))
        out.write('</vertices><triangles>\n')
        out.write("".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>\n' for a, b, c in o["faces"]))
        out.write('</triangles></mesh></object>\n')
    out.write('</resources>\n<build>\n')
    for k, o in enumerate(objects):
        M = o["matrix"]
        vals = [M[0, 0], M[1, 0], M[2, 0], M[0, 1], M[1, 1], M[2, 1], M[0, 2], M[1, 2], M[2, 2],
                M[0, 3], M[1, 3], M[2, 3]]
        out.write(f'<item objectid="{k + 2}" transform="{" ".join(f"{v:.9g}" for v in vals)}"/>\n')
    out.write('</build>\n</model>\n')
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml",
                   '<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/'
                   'package/2006/content-types"><Default Extension="rels" ContentType="application/'
                   'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" '
                   'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
        z.writestr("_rels/.rels",
                   '<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.'
                   'openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/'
                   '3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/'
                   '2013/01/3dmodel"/></Relationships>')
        z.writestr("3D/3dmodel.model", out.getvalue())
    atomic_write(path, buf.getvalue())


# ----------------------------------------------------------------------------- 2-D drawings
def drawing_of(spec):
    """Loops of Line/Arc segments for a flat part, or None (not flat / not drawable here)."""
    if isinstance(spec, PlateSpec):
        loops = [spec.outline()]
        loops += [[Arc(h.x, h.y, h.d / 2, 0.0, 2 * math.pi)] for h in spec.holes]
        return loops
    if isinstance(spec, SpacerSpec):
        return [[Arc(0, 0, spec.outer_diameter / 2, 0.0, 2 * math.pi)],
                [Arc(0, 0, spec.inner_diameter / 2, 0.0, 2 * math.pi)]]
    return None


def write_dxf(path: Path, loops) -> None:
    import ezdxf
    doc = ezdxf.new("R2010", units=4)  # 4 = millimetres
    msp = doc.modelspace()
    for loop in loops:
        for s in loop:
            if isinstance(s, Line):
                msp.add_line(s.start, s.end, dxfattribs={"layer": "CUT"})
            elif abs(abs(s.sweep) - 2 * math.pi) < 1e-12:
                msp.add_circle((s.cx, s.cy), s.r, dxfattribs={"layer": "CUT"})
            else:
                a0, a1 = s.a0, s.a0 + s.sweep
                if s.sweep < 0:
                    a0, a1 = a1, a0
                msp.add_arc((s.cx, s.cy), s.r, math.degrees(a0), math.degrees(a1),
                            dxfattribs={"layer": "CUT"})
    buf = io.StringIO()
    doc.write(buf)
    atomic_write(path, buf.getvalue())


def write_svg(path: Path, loops) -> None:
    """SVG in millimetres with true arcs (y up: the group flips the SVG y axis)."""
    xs, ys = [], []
    for loop in loops:
        for s in loop:
            if isinstance(s, Line):
                xs += [s.x0, s.x1]
                ys += [s.y0, s.y1]
            else:
                xs += [s.cx - s.r, s.cx + s.r]
                ys += [s.cy - s.r, s.cy + s.r]
    pad = 1.0
    x0, x1, y0, y1 = min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad
    paths = []
    for loop in loops:
        d = []
        for k, s in enumerate(loop):
            if k == 0:
                d.append(f"M {s.start[0]:.6f} {s.start[1]:.6f}")
            if isinstance(s, Line):
                d.append(f"L {s.x1:.6f} {s.y1:.6f}")
            elif abs(abs(s.sweep) - 2 * math.pi) < 1e-12:
                m = s.at(s.a0 + math.pi)
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 0 1 {m[0]:.6f} {m[1]:.6f}")
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 0 1 {s.start[0]:.6f} {s.start[1]:.6f}")
            else:
                large = 1 if abs(s.sweep) > math.pi else 0
                sweep = 1 if s.sweep > 0 else 0
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 {large} {sweep} {s.end[0]:.6f} {s.end[1]:.6f}")
        d.append("Z")
        paths.append(f'<path d="{" ".join(d)}"/>')
    w, h = x1 - x0, y1 - y0
    svg = (f'<?xml version="1.0" encoding="UTF-8"?>\n<svg xmlns="http://www.w3.org/2000/svg" '
           f'width="{w:.3f}mm" height="{h:.3f}mm" viewBox="{x0:.6f} {-y1:.6f} {w:.6f} {h:.6f}">\n'
           f'<g transform="scale(1,-1)" fill="none" stroke="black" stroke-width="0.1">\n'
           + "\n".join(paths) + "\n</g>\n</svg>\n")
    atomic_write(path, svg)


def _write_gear_drawing(part, path_dxf: Path | None, path_svg: Path | None) -> None:
    """DXF/SVG of a flat gear (the planet) from its bottom face: involute splines, true arcs."""
    from build123d import Axis, ExportDXF, ExportSVG
    face = part.faces().sort_by(Axis.Z)[0]
    for exporter, path in ((ExportDXF, path_dxf), (ExportSVG, path_svg)):
        if path is None:
            continue
        exp = exporter()
        exp.add_shape(face)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _tmp_name(path)
        exp.write(str(tmp))
        os.replace(tmp, path)


# ----------------------------------------------------------------------------- the part cache
class PartCache:
    """``out/.cache/parts/<spec hash>/``: part.brep, props.json and exported files."""

    def __init__(self, root: Path, enabled: bool = True):
        self.root = Path(root)
        self.enabled = enabled
        self._shapes: dict[str, object] = {}

    def dir(self, h: str) -> Path:
        return self.root / "parts" / h

    def file(self, h: str, name: str) -> Path:
        return self.dir(h) / name

    def has(self, h: str, name: str) -> bool:
        return self.enabled and self.file(h, name).is_file()

    def shape(self, item: Item):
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
            if self.enabled:
                from build123d import export_brep
                brep.parent.mkdir(parents=True, exist_ok=True)
                tmp = _tmp_name(brep)
                export_brep(part, str(tmp))
                os.replace(tmp, brep)
        self._shapes[item.hash] = part
        return part

    def props(self, item: Item) -> dict:
        pf = self.file(item.hash, "props.json")
        if self.enabled and pf.is_file():
            return json.loads(pf.read_text())
        part = self.shape(item)
        bb = part.bounding_box()
        props = {"volume": part.volume, "area": part.area, "valid": bool(part.is_valid),
                 "solids": len(part.solids()),
                 "bbox": [bb.min.X, bb.min.Y, bb.min.Z, bb.max.X, bb.max.Y, bb.max.Z]}
        if not props["valid"] or props["solids"] != 1 or props["volume"] <= 0:
            raise RuntimeError(f"part {item.name}: invalid solid")
        if self.enabled:
            atomic_write(pf, json.dumps(props))
        return props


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


def _mesh_key(design) -> str:
    c = design.checks
    return f"{c.mesh_linear:g}-{c.mesh_angular_deg:g}"


def items(lay) -> list[Item]:
    """The distinct parts (BOM items) of a layout, each with its spec hash and instances."""
    return _items(lay, _code_hash())


def part_meshes(design, lay=None, out: str | Path = "out", *, cache: bool = True,
                by: str = "item") -> dict:
    """Meshes of a design's parts in memory, at the design's ``checks.mesh_linear`` /
    ``checks.mesh_angular_deg``: ``{item name: (vertices (n, 3) float, faces (m, 3) int)}``
    in each part's own frame (``by="part"``: keyed by part instance, the instances of one item
    sharing the very same arrays).

    Read from the part cache ``out/.cache/parts/<spec hash>/part-<mesh key>.npz`` (what
    ``cadgen build`` writes); a missing part is built (its BREP stored), meshed and stored there
    (npz and STL), so a later ``cadgen build`` reuses it. ``lay`` defaults to ``layout(design)``.
    """
    if by not in ("item", "part"):
        raise ValueError(f"by must be 'item' or 'part', got {by!r}")
    lay = layout(design) if lay is None else lay
    out = Path(out)
    its = items(lay)
    pc = PartCache(out / ".cache", enabled=cache)
    mk = _mesh_key(design)
    chk = design.checks
    lin, ang = chk.mesh_linear, math.radians(chk.mesh_angular_deg)
    res = {}
    for it in its:
        npz = pc.file(it.hash, f"part-{mk}.npz")
        if cache and npz.is_file():
            dat = np.load(npz)
            v, f = dat["v"], dat["f"]
        else:
            m = to_trimesh(*part_mesh(pc.shape(it), it.spec, lin, ang))
            v, f = m.vertices, m.faces       # watertightness is the caller's check
            if cache:
                buf = io.BytesIO()
                np.savez(buf, v=v, f=f)
                atomic_write(npz, buf.getvalue())
                atomic_write(npz.with_suffix(".stl"), m.export(file_type="stl"))
        mesh = (np.asarray(v, float), np.asarray(f, np.int64))
        if by == "item":
            res[it.name] = mesh
        else:
            for n in it.instances:
                res[n] = mesh
    return res


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version
    out = {"cadgen": __version__}
    for pkg in ("build123d", "cadquery", "cadquery-ocp", "numpy", "trimesh", "ezdxf"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def _matrix_to_location(M):
    from build123d import Location
    from OCP.gp import gp_Trsf
    t = gp_Trsf()
    t.SetValues(*(float(M[i, j]) for i in range(3) for j in range(4)))
    return Location(t)


def build(design, out: str | Path = "out", formats=FORMATS, *, cache: bool = True,
          fail_after: str | None = None) -> BuildResult:
    """Build every part of ``design`` and write the requested formats into ``out/<name>/``.

    ``fail_after`` (tests only): raise after writing that many files into the temp folder.
    """
    t_start = time.perf_counter()
    formats = tuple(dict.fromkeys(f.lower() for f in formats))
    bad = [f for f in formats if f not in FORMATS]
    if bad:
        from ..errors import DesignError
        raise DesignError("--format", f"unknown format {bad[0]!r} (use {', '.join(FORMATS)})")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lay = layout(design)
    code = _code_hash()
    items = _items(lay, code)
    pc = PartCache(out / ".cache", enabled=cache)
    mk = _mesh_key(design)
    chk = design.checks
    lin, ang = chk.mesh_linear, math.radians(chk.mesh_angular_deg)
    T0 = start_transforms(design)
    timings: dict[str, float] = {}
    built_any = False

    # ---- per-part files into the cache
    want = {}
    for it in items:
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
    t = time.perf_counter()
    for it in items:
        for fname in want[it.hash]:
            if pc.has(it.hash, fname):
                continue
            built_any = True
            path = pc.file(it.hash, fname)
            path.parent.mkdir(parents=True, exist_ok=True)
            if fname == "props.json":
                pc.props(it)
            elif fname == "part.step":
                from build123d import export_step
                part = pc.shape(it)
                part.label = it.name
                tmp = _tmp_name(path)
                export_step(part, str(tmp), timestamp=STEP_TIMESTAMP)
                os.replace(tmp, path)
            elif fname.endswith(".stl"):
                v, f = part_mesh(pc.shape(it), it.spec, lin, ang)
                m = to_trimesh(v, f)
                if not m.is_volume:
                    raise RuntimeError(f"part {it.name}: STL is not a closed volume")
                atomic_write(path, m.export(file_type="stl"))
                buf = io.BytesIO()
                np.savez(buf, v=m.vertices, f=m.faces)
                atomic_write(path.with_suffix(".npz"), buf.getvalue())
            elif fname in ("part.dxf", "part.svg"):
                loops = drawing_of(it.spec)
                if loops is None:
                    _write_gear_drawing(pc.shape(it), path if fname == "part.dxf" else None,
                                        path if fname == "part.svg" else None)
                elif fname == "part.dxf":
                    write_dxf(path, loops)
                else:
                    write_svg(path, loops)
        it.props = pc.props(it)
    timings["parts"] = time.perf_counter() - t

    # ---- assembly files (cached by the hash of items, names, poses, colours, mesh tolerance)
    asm = hashlib.sha256()
    for name, p in lay.parts.items():
        h = next(i.hash for i in items if name in i.instances)
        asm.update(f"{name}|{h}|{p.colour}|{np.round(T0[name], 9).tolist()}|".encode())
    asm.update(mk.encode())
    ah = asm.hexdigest()[:24]
    adir = out / ".cache" / "assembly" / ah
    t = time.perf_counter()
    item_of = {n: it for it in items for n in it.instances}
    if "step" in formats and not (cache and (adir / "assembly.step").is_file()):
        built_any = True
        from build123d import Color, Compound, export_step
        children = []
        for name, p in lay.parts.items():
            part = pc.shape(item_of[name])
            c = part.moved(_matrix_to_location(T0[name]))
            c.label = name
            c.color = Color(*p.colour)
            children.append(c)
        comp = Compound(children=children)
        comp.label = design.name
        adir.mkdir(parents=True, exist_ok=True)
        tmp = _tmp_name(adir / "assembly.step")
        export_step(comp, str(tmp), timestamp=STEP_TIMESTAMP)
        os.replace(tmp, adir / "assembly.step")
    if "3mf" in formats and not (cache and (adir / "assembly.3mf").is_file()):
        built_any = True
        objs = []
        for name, p in lay.parts.items():
            it = item_of[name]
            npz = pc.file(it.hash, f"part-{mk}.npz")
            if cache and npz.is_file():
                dat = np.load(npz)
                v, f = dat["v"], dat["f"]
            else:
                m = to_trimesh(*part_mesh(pc.shape(it), it.spec, lin, ang))
                v, f = m.vertices, m.faces
            objs.append({"name": name, "colour": p.colour, "vertices": v, "faces": f,
                         "matrix": T0[name]})
        adir.mkdir(parents=True, exist_ok=True)
        write_3mf(adir / "assembly.3mf", objs)
    timings["assembly"] = time.perf_counter() - t

    # ---- assemble the output folder
    tmpdir = Path(tempfile.mkdtemp(dir=out, prefix=f".build-{design.name}-"))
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

        for it in items:
            for fname, rel in want[it.hash].items():
                if rel is not None:
                    put(pc.file(it.hash, fname), rel)
        for f in ("step", "3mf"):
            if f in formats:
                put(adir / f"assembly.{f}", f"assembly.{f}")
        bom = bom_rows(design, items)
        with open(tmpdir / "bom.json", "w") as fh:
            json.dump(bom, fh, indent=1)
        with open(tmpdir / "bom.csv", "w", newline="") as fh:
            cols = ["item", "quantity", "material", "stock", "stock_thickness_mm", "volume_mm3",
                    "mass_g", "total_mass_g", "parts", "description"]
            wr = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
            wr.writeheader()
            for row in bom["items"]:
                wr.writerow({**row, "parts": " ".join(row["parts"])})
        with open(tmpdir / "layout.json", "w") as fh:
            json.dump(lay.to_dict(), fh, indent=1, default=float)
        files.update({"bom.json": None, "bom.csv": None, "layout.json": None})
        timings["total"] = time.perf_counter() - t_start
        manifest = {
            "name": design.name, "design_digest": design.digest, "source": design.source,
            "versions": _versions(), "formats": list(formats),
            "tolerances": {"mesh_linear_mm": lin, "mesh_angular_deg": chk.mesh_angular_deg,
                           "fits": lay.extra.get("fits")},
            "start_deg": math.degrees(lay.start), "code_hash": code,
            "parts": {it.name: {"hash": it.hash, "quantity": it.quantity} for it in items},
            "warnings": list(lay.warnings),
            "files": {rel: {"sha256": file_sha256(tmpdir / rel), "bytes": (tmpdir / rel).stat().st_size}
                      for rel in sorted(files)},
        }
        with open(tmpdir / "manifest.json", "w") as fh:
            json.dump(manifest, fh, indent=1)
        final = out / design.name
        old = None
        if final.exists():
            # results of other commands that do not describe these parts survive a rebuild
            for keep in KEEP_ON_REBUILD:
                if (final / keep).exists() and not (tmpdir / keep).exists():
                    os.replace(final / keep, tmpdir / keep)
            old = out / f".old-{design.name}-{os.getpid()}"
            if old.exists():
                shutil.rmtree(old)
            os.replace(final, old)
        os.replace(tmpdir, final)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmpdir, ignore_errors=True)
        raise
    timings["total"] = time.perf_counter() - t_start
    return BuildResult(name=design.name, out_dir=final, files=manifest["files"], items=items,
                       timings=timings, cached=not built_any, warnings=lay.warnings)


def bom_rows(design, items) -> dict:
    rows = []
    total = 0.0
    for it in items:
        mat, rho = _material(design, it.spec)
        stock, thick = stock_of(it.spec)
        vol = it.props["volume"]
        mass = vol * rho / 1000.0   # mm^3 * g/cm^3 / 1000 = g
        total += mass * it.quantity
        rows.append({"item": it.name, "quantity": it.quantity, "material": mat, "density_g_cm3": rho,
                     "stock": stock, "stock_thickness_mm": thick, "volume_mm3": round(vol, 6),
                     "mass_g": round(mass, 6), "total_mass_g": round(mass * it.quantity, 6),
                     "parts": list(it.instances), "description": it.description,
                     "family": it.spec.family, "spec_hash": it.hash})
    return {"design": design.name, "items": rows, "total_mass_g": round(total, 6)}

"""Triangle meshes of part solids at exactly a design's mesh tolerance, and their cache entries.

OCCT keeps the finest triangulation stored on a shape and silently reuses it for a coarser
export; every mesh here is made after ``BRepTools.Clean_s`` removed any stored triangulation,
at exactly the design's ``checks.mesh_linear`` / ``checks.mesh_angular_deg``.

Knows: OCCT tessellation (BRepMesh), prisms closed by construction from a meshed section,
trimesh clean-up, and the ``part-<mesh key>.npz`` / ``.stl`` files of the part cache. May import
:mod:`cadgen.hardware.specs`, :mod:`cadgen.export.cache`, the ground floor, and lazily OCP,
build123d and trimesh.
"""
from __future__ import annotations

import io
import math

import numpy as np

from ..fileio import atomic_write
from ..hardware.specs import GearSpec, PlateSpec, SpacerSpec, StandardSpec

__all__ = ["cached_mesh", "face_triangles", "mesh_key", "mesh_prism", "mesh_revolved", "mesh_shape",
           "mesh_tolerance", "part_mesh", "store_mesh", "to_trimesh"]


def mesh_key(design) -> str:
    """The mesh tolerance as a file-name key: ``<linear>-<angular deg>``."""
    c = design.checks
    return f"{c.mesh_linear:g}-{c.mesh_angular_deg:g}"


def mesh_tolerance(design) -> tuple[float, float]:
    """(linear mm, angular rad) of the design's ``checks.mesh_linear`` / ``mesh_angular_deg``."""
    c = design.checks
    return c.mesh_linear, math.radians(c.mesh_angular_deg)


def face_triangles(face_w):
    """(vertices (n, 3), triangles (m, 3) 0-based, outward) of a meshed OCCT face, or None
    when the face carries no triangulation."""
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_REVERSED
    from OCP.TopLoc import TopLoc_Location
    loc = TopLoc_Location()
    tri = BRep_Tool.Triangulation_s(face_w, loc)
    if tri is None:
        return None
    from OCP.gp import gp_TrsfForm
    tr = loc.Transformation()
    nn = tri.NbNodes()
    node = tri.Node
    if tr.Form() == gp_TrsfForm.gp_Identity:     # (most faces) the nodes as they are, exactly
        v = np.array([node(i).Coord() for i in range(1, nn + 1)], dtype=float).reshape(nn, 3)
    else:
        v = np.array([node(i).Transformed(tr).Coord() for i in range(1, nn + 1)],
                     dtype=float).reshape(nn, 3)
    nt = tri.NbTriangles()
    triangle = tri.Triangle
    t = np.array([triangle(i).Get() for i in range(1, nt + 1)], dtype=np.int64).reshape(nt, 3)
    t -= 1
    if face_w.Orientation() == TopAbs_REVERSED:
        t = t[:, ::-1]
    return v, t


def _mesh_clean(w, linear: float, angular_rad: float) -> None:
    """Mesh ``w`` afresh (stored triangulations cleared) in parallel at this absolute tolerance."""
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.BRepTools import BRepTools
    BRepTools.Clean_s(w)
    BRepMesh_IncrementalMesh(w, linear, False, angular_rad, True)


def mesh_shape(shape, linear: float, angular_rad: float):
    """(vertices (n, 3), faces (m, 3)) of an OCCT shape at exactly this tolerance.

    Clears any triangulation stored on the shape first (OCCT would reuse a finer one).
    """
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    w = shape.wrapped if hasattr(shape, "wrapped") else shape
    _mesh_clean(w, linear, angular_rad)
    verts, faces, off = [], [], 0
    exp = TopExp_Explorer(w, TopAbs_FACE)
    while exp.More():
        vt = face_triangles(TopoDS.Face_s(exp.Current()))
        if vt is not None:
            v, t = vt
            verts.append(v)
            faces.append(t + off)
            off += len(v)
        exp.Next()
    return np.vstack(verts), np.vstack(faces)


def mesh_prism(part, linear: float, angular_rad: float):
    """Mesh of a straight prism (a flat part on 0 <= z <= h) from its meshed bottom face.

    The bottom face is meshed by OCCT at this tolerance (after clearing stored triangulations);
    top cap and side walls follow exactly, so the mesh is closed by construction. Used for flat
    parts, whose involute flanks (cusp at the base circle) make BRepMesh fold side triangles.
    """
    from build123d import Axis
    bb = part.bounding_box()
    h = bb.max.Z - bb.min.Z
    face = part.faces().sort_by(Axis.Z)[0]
    w = face.wrapped
    _mesh_clean(w, linear, angular_rad)
    v, t = face_triangles(w)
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


def mesh_revolved(part, linear: float, angular_rad: float):
    """Mesh of a solid of revolution about its z axis (a bearing ring) from its meridian section.

    The section by the half-plane y = 0, x > 0 is cut into chords within ``linear / 2`` of each
    edge and turning by at most ``angular_rad`` (``GCPnts_TangentialDeflection``), chained into
    one closed profile and turned about z in N steps, N the least with
    ``r_max (1 - cos(pi / N)) <= linear / 2`` and ``2 pi / N <= angular_rad``. Every vertex lies
    on the surface and every point of the mesh within ``linear`` of it; the mesh is closed by
    construction. Used because OCCT's mesher cuts a torus (a ring's 0.3 mm edge fillet) into
    10368 triangles at 5 degrees, and at coarser angles leaves it farther from the surface than
    the linear deflection asked for (measured: 0.015-0.03 mm at 0.01 mm asked, 10-30 deg).
    Returns None when the section is not one closed profile clear of the axis."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Section
    from OCP.GCPnts import GCPnts_TangentialDeflection
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    w = part.wrapped if hasattr(part, "wrapped") else part
    sec = BRepAlgoAPI_Section(w, gp_Pln(gp_Pnt(0.0, 0.0, 0.0), gp_Dir(0.0, 1.0, 0.0)))
    sec.Build()
    if not sec.IsDone():
        return None
    runs = []
    exp = TopExp_Explorer(sec.Shape(), TopAbs_EDGE)
    while exp.More():
        d = GCPnts_TangentialDeflection(BRepAdaptor_Curve(TopoDS.Edge_s(exp.Current())), angular_rad,
                                        linear / 2)
        pts = np.array([d.Value(i).Coord() for i in range(1, d.NbPoints() + 1)])[:, [0, 2]]
        if len(pts) >= 2 and pts[:, 0].mean() > 0:
            runs.append(pts)
        exp.Next()
    if not runs:
        return None
    loop = list(runs.pop(0))
    while runs:                                      # chain the edges end to end
        end = loop[-1]
        for j, r in enumerate(runs):
            if np.abs(r[0] - end).max() < 1e-6:
                loop.extend(r[1:])
                break
            if np.abs(r[-1] - end).max() < 1e-6:
                loop.extend(r[::-1][1:])
                break
        else:
            return None
        runs.pop(j)
    prof = np.array(loop)
    if np.abs(prof[0] - prof[-1]).max() >= 1e-6 or len(prof) < 4:
        return None
    prof = prof[:-1]
    r, z = prof[:, 0], prof[:, 1]
    if r.min() <= linear:
        return None
    n = max(3, math.ceil(2 * math.pi / angular_rad - 1e-9),
            math.ceil(math.pi / math.acos(1.0 - linear / 2 / r.max()) - 1e-9))
    th = 2 * math.pi * np.arange(n) / n
    verts = np.stack([np.outer(r, np.cos(th)), np.outer(r, np.sin(th)),
                      np.repeat(z[:, None], n, axis=1)], axis=-1).reshape(-1, 3)
    p, k = np.meshgrid(np.arange(len(prof)), np.arange(n), indexing="ij")
    a, b = p * n + k, ((p + 1) % len(prof)) * n + k
    c, d = ((p + 1) % len(prof)) * n + (k + 1) % n, p * n + (k + 1) % n
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    tri = verts[faces]
    if np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() < 0:
        faces = faces[:, ::-1]                       # outward
    return verts, faces


def part_mesh(part, spec, linear: float, angular_rad: float):
    """(vertices, faces) of a part at this tolerance: prisms from their section, bearing rings
    by revolution of theirs, else BRepMesh."""
    if isinstance(spec, (PlateSpec, SpacerSpec)) or (isinstance(spec, GearSpec) and spec.kind == "planet"):
        return mesh_prism(part, linear, angular_rad)
    if isinstance(spec, StandardSpec) and spec.kind in ("bearing_inner", "bearing_outer"):
        m = mesh_revolved(part, linear, angular_rad)
        if m is not None:
            return m
    return mesh_shape(part, linear, angular_rad)


def to_trimesh(vertices, faces):
    import trimesh
    m = trimesh.Trimesh(vertices=vertices, faces=faces, process=True)
    m.merge_vertices(digits_vertex=7)
    return m


def store_mesh(pc, item, key: str, m) -> None:
    """Write a trimesh into the part cache: ``part-<key>.stl`` and ``part-<key>.npz``."""
    npz = pc.file(item.hash, f"part-{key}.npz")
    atomic_write(npz.with_suffix(".stl"), m.export(file_type="stl"))
    pc.sealed(npz.with_suffix(".stl"))
    buf = io.BytesIO()
    np.savez(buf, v=m.vertices, f=m.faces)
    atomic_write(npz, buf.getvalue())
    pc.sealed(npz)


def cached_mesh(pc, item, key: str, tol: tuple[float, float], *, store: bool):
    """(vertices, faces) of an item: from the cache's npz, else meshed (and, with ``store``,
    written to the cache as npz and STL). Watertightness is the caller's check."""
    npz = pc.file(item.hash, f"part-{key}.npz")
    if pc.usable(npz):
        try:
            with np.load(npz) as dat:
                v, f = np.asarray(dat["v"], float), np.asarray(dat["f"], np.int64)
            if v.ndim == 2 and v.shape[1] == 3 and f.ndim == 2 and f.shape[1] == 3 and len(f) \
                    and f.min() >= 0 and f.max() < len(v) and np.isfinite(v).all():
                return v, f
        except (OSError, ValueError, KeyError, EOFError):
            pass
        pc.bad(npz, "not a triangle mesh")
    m = to_trimesh(*part_mesh(pc.shape(item), item.spec, *tol))
    if store and pc.enabled:
        store_mesh(pc, item, key, m)
    return m.vertices, m.faces

"""Triangle meshes of part solids at exactly a design's mesh tolerance, and their cache entries.

OCCT keeps the finest triangulation stored on a shape and silently reuses it for a coarser
export; every mesh here is made after ``BRepTools.Clean_s`` removed any stored triangulation,
at exactly the design's ``checks.mesh_linear`` / ``checks.mesh_angular_deg``.

Knows: OCCT tessellation (BRepMesh, its torus bands re-meshed by :mod:`cadgen.export.torus`),
prisms closed by construction from a meshed section, trimesh clean-up, and the
``part-<mesh key>.npz`` / ``.stl`` files of the part cache. May import
:mod:`cadgen.hardware.specs`, :mod:`cadgen.export.cache`, :mod:`cadgen.export.torus`, the
ground floor, and lazily OCP, build123d and trimesh.
"""
from __future__ import annotations

import io
import math

import numpy as np

from ..fileio import atomic_write
from ..hardware.specs import GearSpec, PlateSpec, SpacerSpec
from .torus import remesh_band

__all__ = ["cached_mesh", "face_triangles", "mesh_key", "mesh_prism", "mesh_shape",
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

    Clears any triangulation stored on the shape first (OCCT would reuse a finer one). A torus
    band (an edge fillet turned all round) is meshed afresh between OCCT's boundary vertices
    (:func:`~cadgen.export.torus.remesh_band`: OCCT cuts one into four times the triangles its
    tolerances need).
    """
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    w = shape.wrapped if hasattr(shape, "wrapped") else shape
    _mesh_clean(w, linear, angular_rad)
    verts, faces, off = [], [], 0
    exp = TopExp_Explorer(w, TopAbs_FACE)
    while exp.More():
        fw = TopoDS.Face_s(exp.Current())
        vt = face_triangles(fw)
        if vt is not None:
            v, t = vt
            band = remesh_band(fw, v, t, linear, angular_rad)    # a torus band: fewer triangles
            if band is not None:
                v, t = band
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


def part_mesh(part, spec, linear: float, angular_rad: float):
    """(vertices, faces) of a part at this tolerance: prisms from their section, else BRepMesh
    (its torus bands meshed afresh, :func:`~cadgen.export.torus.remesh_band`)."""
    if isinstance(spec, (PlateSpec, SpacerSpec)) or (isinstance(spec, GearSpec) and spec.kind == "planet"):
        return mesh_prism(part, linear, angular_rad)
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

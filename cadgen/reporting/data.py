"""The report's page data, computed in Python so the page only draws.

Knows the design, its kinematics and analysis, the hardware layout (part shapes and transforms)
and the built STL files: slider poses, the instantaneous geometry at every pose, one planar
motion series per moving body, the parts' 2-D outlines, the meshes (read, simplified within a
stated surface tolerance, encoded as base64 typed arrays), the gears' tooth outlines (through
:mod:`.gears2d`). May import analysis, hardware, kinematics, standards, the ground floor and
manifold3d (mesh simplification); no HTML, no CAD kernel.
"""
from __future__ import annotations

import base64
import math
import re
import struct
from pathlib import Path

import numpy as np

from ..limits import MAX_REPORT_POSES

#: a mesh above this many triangles after simplification is decimated by vertex clustering
MAX_TRIANGLES_PER_PART = 60_000
#: the 3D view's meshes: every surface within this distance of the built STL (mm); a tenth of a
#: pixel or less when a shipped assembly fills the view
MESH_TOLERANCE_MM = 0.02


# ----------------------------------------------------------------------------- encoding
def jnum(x, nd: int = 6):
    """A float for JSON (None for nan/inf)."""
    if x is None:
        return None
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def points(z, nd: int = 6) -> list:
    """Complex array -> [[x, y] | None]."""
    z = np.asarray(z, dtype=complex)
    out = []
    for v in z:
        out.append([round(float(v.real), nd), round(float(v.imag), nd)] if np.isfinite(v) else None)
    return out


def b64(a: np.ndarray) -> str:
    """The bytes of an array (little-endian dtype given by the caller) as base64 text."""
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")



# ----------------------------------------------------------------------------- poses
def slider_poses(design) -> np.ndarray:
    """Crank angles (rad) of the slider: the interval the layout (and the check) sweep: a full
    turn in 1 degree steps when the crank turns fully, else the design interval (ends included)."""
    from ..hardware.layout import layout
    lo, hi = layout(design).sweep
    if abs((hi - lo) - 2 * math.pi) < 1e-12:
        return lo + np.arange(360) * (2 * math.pi / 360)
    n = int(min(MAX_REPORT_POSES, max(61, round(math.degrees(hi - lo) / 0.25) + 1)))
    return np.linspace(lo, hi, n)


def nearest_pose(poses_deg: np.ndarray, at_deg: float) -> int:
    d = (np.asarray(poses_deg) - at_deg + 180.0) % 360.0 - 180.0
    return int(np.argmin(np.abs(d)))



# ----------------------------------------------------------------------------- geometry data
def geometry_data(design, theta: np.ndarray) -> dict:
    """Everything the mechanism drawing needs at every pose (JSON-ready lists, one per pose)."""
    from ..kinematics.invariants import fourbar_poles, instant_geometry
    mech = design.mechanism()
    m = mech.motion(theta)
    fourbar = design.kind == "fourbar"
    body = m.coupler if fourbar else m.planet
    g = instant_geometry(body)
    tr = m.tracer
    n = len(theta)
    state = [str(s) for s in g.state]
    d: dict = {"state": state}
    if fourbar:
        d["joints"] = {"A0": points(np.zeros(n)), "A": points(m.A), "B": points(m.B),
                       "B0": points(np.full(n, complex(mech.ground, 0))), "T": points(tr.position)}
        P4, Q = fourbar_poles(m.A, m.B, mech.ground)
        Q = np.where(np.isfinite(g.P), Q, np.nan)
        d["Q"] = points(Q)
        d["mu_deg"] = [jnum(v, 4) for v in np.degrees(m.transmission_angle)]
    else:
        d["joints"] = {"O": points(np.zeros(n)), "A": points(m.A), "T": points(tr.position)}
        d["mu_deg"] = None
    d["P"] = points(g.P)
    d["t"] = points(g.t, 9)
    d["n"] = points(g.n, 9)
    d["W"] = points(g.W)
    d["ic"] = points(g.inflection_center)
    d["d_w"] = [jnum(v) for v in g.d_w]
    tc = np.where(np.isfinite(g.d_t), g.tangential_center, np.nan)
    d["tc"] = points(tc)
    d["d_t"] = [jnum(v) for v in g.d_t]
    d["J"] = points(g.J)
    d["U"] = points(g.U)
    d["C"] = points(tr.curvature_center)
    kappa = tr.curvature
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(np.isfinite(kappa) & (kappa != 0), 1.0 / np.abs(kappa), np.nan)
    d["rho"] = [jnum(v) for v in rho]
    d["speed"] = [jnum(v) for v in np.abs(tr.velocity)]
    d["omega"] = [jnum(v) for v in body.omega]
    return d


def planar_rigid(M: np.ndarray) -> tuple:
    """(x, y, angle_rad) of (n, 4, 4) planar transforms."""
    return M[:, 0, 3], M[:, 1, 3], np.arctan2(M[:, 1, 0], M[:, 0, 0])


def outlines_2d(design, lay) -> list:
    """Top-view shapes of the parts in their own frames (mm): outline polygon, holes, circles."""
    from ..hardware.specs import GearSpec, PinSpec, PlateSpec, SpacerSpec, outline_polygon
    out = []
    for name, p in lay.parts.items():
        s = p.spec
        item = {"name": name, "role": p.role, "z": p.z, "colour": list(p.colour[:3])}
        if isinstance(s, PlateSpec):
            poly = outline_polygon(s.outline(), step=max(0.5, 0.02 * max(b[2] for b in s.bosses)))
            item["outline"] = [[round(float(x), 4), round(float(y), 4)] for x, y in poly]
            item["holes"] = [[h.x, h.y, h.d / 2] for h in s.holes]
        elif isinstance(s, GearSpec):
            item.update(gear_shape(design, s))
        elif isinstance(s, (PinSpec, SpacerSpec)):
            dia = s.diameter if isinstance(s, PinSpec) else s.outer_diameter
            item["circles"] = [[0.0, 0.0, dia / 2]]
        else:
            continue
        out.append(item)
    return out

def _round_pts(a) -> list:
    return [[round(float(x), 4), round(float(y), 4)] for x, y in a]


def gear_shape(design, s) -> dict:
    """A gear's top view in its own frame: the tooth outline (involute flanks, from
    :mod:`.gears2d`), its pitch circle (drawn dashed), the bore, bolt and screw holes. The
    planet's ``outline`` is its toothed rim; the ring's is its flange circle with the toothed
    hole as ``inner``."""
    from .gears2d import planet_outline, ring_outline, tooth_geometry
    kw = s.kwargs()
    g = tooth_geometry(s.kind, kw)
    r = (design.linkage.ring_radius if s.kind == "ring" else design.linkage.planet_radius)
    item = {"circles": [[0.0, 0.0, r]], "gear": s.kind, "module": kw.get("module", design.linkage.module),
            "teeth": int(kw["teeth"]), "holes": [[h.x, h.y, h.d / 2] for h in s.holes]}
    if s.kind == "ring":
        ro = kw["flange_outer_diameter"] / 2
        a = np.linspace(0.0, 2 * math.pi, 181)[:-1]
        item["outline"] = _round_pts(np.stack([ro * np.cos(a), ro * np.sin(a)], axis=1))
        item["inner"] = _round_pts(ring_outline(g))
        n = int(kw.get("bolt_count", 0))
        rb, ph = kw.get("bolt_circle_diameter", 0.0) / 2, math.radians(kw.get("bolt_phase_deg", 0.0))
        item["holes"] += [[round(rb * math.cos(ph + 2 * math.pi * k / n), 6),
                           round(rb * math.sin(ph + 2 * math.pi * k / n), 6),
                           kw["bolt_hole_diameter"] / 2] for k in range(n)]
    else:
        item["outline"] = _round_pts(planet_outline(g))
        item["holes"].insert(0, [0.0, 0.0, kw["bore_diameter"] / 2])
    return item


def shape_points(p: dict) -> np.ndarray:
    """(k, 2) points of one :func:`outlines_2d` shape in its own frame (outline, else circles)."""
    if p.get("outline"):
        return np.asarray(p["outline"], float)
    a = np.linspace(0, 2 * math.pi, 16)
    return np.array([[c[0] + c[2] * math.cos(t), c[1] + c[2] * math.sin(t)]
                     for c in p.get("circles", []) for t in a]).reshape(-1, 2)


def shapes_extent(shapes: list, T: dict, samples: int) -> np.ndarray:
    """World points of every shape at about ``samples`` of its assembled poses (for view boxes)."""
    pts = [np.zeros((0, 2))]
    for p in shapes:
        M, loc = T[p["name"]], shape_points(p)
        ok = np.flatnonzero(np.isfinite(M[:, 0, 3]))
        for k in ok[:: max(1, len(M) // samples)]:
            pts.append(loc @ M[k, :2, :2].T + M[k, :2, 3])
    return np.vstack(pts)


def body_motions(T: dict, names) -> tuple[list, dict]:
    """One planar motion per distinct motion of the named parts.

    Parts whose (x, y, angle) series are equal at every pose (a plate and the pins riding on
    it, a part and its copies) share one body; a body that does not move is stored as one pose.
    Returns (bodies: float32 (n or 1, 3) arrays, {part: (body index, z)}).
    """
    bodies: list = []
    seen: dict = {}
    where = {}
    for name in names:
        M = T[name]
        fin = np.isfinite(M[:, 0, 3])
        planar = np.allclose(M[fin][:, 2, :3], [0.0, 0.0, 1.0]) and np.allclose(M[fin][:, :2, 2], 0.0)
        if not planar:
            raise ValueError(f"part {name!r} does not move in the plane; the report cannot draw it")
        xya = np.stack(planar_rigid(M), axis=1).astype("<f4")
        if fin.all() and (xya == xya[0]).all():
            xya = xya[:1]
        k = seen.setdefault(xya.tobytes(), len(bodies))
        if k == len(bodies):
            bodies.append(xya)
        where[name] = (k, float(M[fin][0, 2, 3]) if fin.any() else 0.0)
    return bodies, where


# ----------------------------------------------------------------------------- meshes
def read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Binary or ASCII STL -> (vertices (v, 3) float64, faces (f, 3) int64), vertices merged."""
    data = Path(path).read_bytes()
    tri = None
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                      ("a", "<u2")]), count=count, offset=84)
            tri = rec["v"].astype(np.float64)
    if tri is None:
        nums = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        tri = np.array(nums, dtype=np.float64).reshape(-1, 3, 3)
    flat = tri.reshape(-1, 3)
    v, inv = np.unique(np.round(flat, 6), axis=0, return_inverse=True)
    return v, inv.reshape(-1, 3).astype(np.int64)


def decimate(v: np.ndarray, f: np.ndarray, max_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering on a grid coarse enough to bring the face count near ``max_faces``."""
    if len(f) <= max_faces:
        return v, f
    ext = np.ptp(v, axis=0).max()
    cell = ext / 400.0
    for _ in range(12):
        key = np.floor(v / cell).astype(np.int64)
        uk, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.ravel()
        cnt = np.bincount(inv)
        nv = np.zeros((len(uk), 3))
        for k in range(3):
            nv[:, k] = np.bincount(inv, weights=v[:, k]) / cnt
        nf = inv[f]
        keep = (nf[:, 0] != nf[:, 1]) & (nf[:, 1] != nf[:, 2]) & (nf[:, 0] != nf[:, 2])
        nf = np.unique(np.sort(nf[keep], axis=1), axis=0, return_index=True)[1]
        nf = inv[f][keep][np.sort(nf)]
        if len(nf) <= max_faces:
            return nv, nf
        cell *= 1.4
    return nv, nf



def simplify(v: np.ndarray, f: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray] | None:
    """Edges collapsed where the surface moves by less than ``tol`` (mm): manifold3d's
    ``simplify``, which keeps a subset of the vertices. None when the mesh is not a closed
    manifold (then the caller keeps it as it is)."""
    import manifold3d
    man = manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(v, np.float32),
                                              tri_verts=np.asarray(f, np.uint32)))
    if man.status() != manifold3d.Error.NoError or man.is_empty():
        return None
    m = man.simplify(tol).to_mesh()
    return np.asarray(m.vert_properties, np.float64)[:, :3], np.asarray(m.tri_verts, np.int64)


def mesh_item(path: Path, tol: float = MESH_TOLERANCE_MM) -> tuple[dict, int, str]:
    """One STL as the page's mesh: simplified within ``tol``, float32 positions, uint16 indices
    when they fit (else uint32). Returns (item, triangles in the STL, note or "")."""
    v, f = read_stl(path)
    n0 = len(f)
    note = ""
    s = simplify(v, f, tol)
    if s is None:
        note = f"{path.stem}: not a closed mesh, shown as built"
    else:
        v, f = s
    if len(f) > MAX_TRIANGLES_PER_PART:
        v, f = decimate(v, f, MAX_TRIANGLES_PER_PART)
        note = f"{path.stem}: decimated to {len(f)} triangles by vertex clustering"
    wide = len(v) > 0xFFFF
    return ({"pos": b64(v.astype("<f4")), "idx": b64(f.astype("<u4" if wide else "<u2")),
             "index": "u32" if wide else "u16", "triangles": int(len(f))}, n0, note)


def mesh_data(lay, out_dir: Path, bom: dict | None, where: dict) -> dict | None:
    """Meshes of the built parts (from ``out_dir/stl/<item>.stl``), one per BOM item, and the
    parts that show them: item, colour and the body (from :func:`body_motions`) they ride on."""
    stl = out_dir / "stl"
    if bom is None or not stl.is_dir():
        return None
    items, parts, notes = {}, [], []
    n_stl = 0
    for row in bom.get("items", []):
        path = stl / f"{row['item']}.stl"
        if not path.is_file():
            notes.append(f"{row['item']}: no STL")
            continue
        items[row["item"]], n0, note = mesh_item(path)
        n_stl += n0
        if note:
            notes.append(note)
        for name in row.get("parts", []):
            if name in lay.parts and name in where:
                k, z = where[name]
                parts.append({"name": name, "item": row["item"], "body": k, "z": z,
                              "colour": list(lay.parts[name].colour[:3])})
    if not parts:
        return None
    shown = sum(it["triangles"] for it in items.values())
    notes.insert(0, f"{n_stl} -> {shown} triangles, surfaces within {MESH_TOLERANCE_MM:g} mm of the STL")
    return {"items": items, "parts": parts, "notes": notes}


# ----------------------------------------------------------------------------- collecting
def straightness(design):
    """(crank angles, tracer points (k, 2), minimum zone) over the design's motion samples."""
    from ..kinematics.straightness import minimum_zone
    from ..planar import to_xy
    mo = design.motion
    th = np.linspace(mo.start, mo.end, mo.samples)
    xy = to_xy(design.mechanism().tracer_path(th))
    ok = np.isfinite(xy).all(axis=1)
    zone = minimum_zone(xy[ok])
    return th[ok], xy[ok], zone


def requirement_status(design) -> dict | None:
    """The design's stated tracer requirement (``checks.tracer_tolerance``, at
    ``checks.tolerance_basis``) against the error budget (:func:`cadgen.analysis.budget.tracer_budget`,
    the model ``cadgen check`` uses; no meshes needed), or None when it states none."""
    chk = design.checks
    if not chk.tracer_tolerance > 0:
        return None
    from ..analysis.budget import budget_value, tracer_budget
    tb = tracer_budget(design, samples=200, mc_samples=300)
    val = budget_value(tb, chk.tolerance_basis)
    return {"tolerance_mm": chk.tracer_tolerance, "basis": chk.tolerance_basis, "value_mm": val,
            "passed": bool(val <= chk.tracer_tolerance)}


def collect(design, *, at_deg: float | None = None, check: dict | None = None,
            check_status: str = "not run", build: dict | None = None) -> dict:
    """All page data. ``check``: {"report": check.json dict, "series": {...}, "poses_deg": [...]}
    or None; ``build``: {"manifest": ..., "bom": ..., "status": ...} or None."""
    from ..analysis.design_analysis import analyze
    from ..hardware.layout import layout, part_transforms
    lay = layout(design)
    theta = slider_poses(design)
    deg = np.degrees(theta)
    full = abs((theta[-1] - theta[0]) + (theta[1] - theta[0]) - 2 * math.pi) < 1e-9
    mo = design.motion
    if at_deg is None:
        at_deg = 0.5 * (mo.start_deg + mo.end_deg)
    i0 = nearest_pose(deg, at_deg)
    geo = geometry_data(design, theta)
    T = part_transforms(design, theta)
    bodies, where = body_motions(T, [n for n in lay.parts if n in T])
    parts2d = outlines_2d(design, lay)
    for p in parts2d:
        p["body"] = where[p["name"]][0]
    # view box: every part outline (and the tracer path) over all poses
    th_w, xy_w, zone = straightness(design)
    allp = np.vstack([shapes_extent(parts2d, T, 90), xy_w])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    span = hi - lo
    padv = 0.12 * span.max()
    view = [float(lo[0] - padv), float(lo[1] - padv), float(span[0] + 2 * padv), float(span[1] + 2 * padv)]

    an = analyze(design, samples=mo.samples).to_dict()
    dev = zone.deviation(xy_w)
    along = (xy_w - np.asarray(zone.start)) @ np.asarray(zone.direction)
    path_all = points(design.mechanism().tracer_path(np.linspace(theta[0], theta[-1] if not full else
                                                                 theta[0] + 2 * math.pi, 721)), 4)
    data = {
        "name": design.name, "kind": design.kind,
        "frames": int(len(theta)), "crank_deg": [round(float(v), 6) for v in deg],
        "full_turn": bool(full), "start_index": i0,
        "interval_deg": [mo.start_deg, mo.end_deg],
        "view": view, "geo": geo, "parts2d": parts2d,
        "bodies": [{"n": int(len(b)), "xya": b64(b)} for b in bodies],
        "path_all": path_all, "path_work": points(xy_w[:, 0] + 1j * xy_w[:, 1], 4),
        "zone": {"width": zone.width, "stroke": zone.stroke, "direction": list(zone.direction),
                 "normal": list(zone.normal), "start": list(zone.start), "end": list(zone.end),
                 "offset_low": zone.offset_low, "offset_high": zone.offset_high,
                 "offset_mid": zone.offset_mid},
        "pivots": ({"A0": [0.0, 0.0], "B0": [design.linkage.ground, 0.0]} if design.kind == "fourbar"
                   else {"O": [0.0, 0.0]}),
        # the largest boss radius of the moving plates: labels keep off the bosses at the joints
        "boss_radius": max([b[2] for n, p in lay.parts.items() if p.role != "base"
                            for b in getattr(p.spec, "bosses", ())] or [0.0]),
        "ring_radius": design.linkage.ring_radius if design.kind == "cardan" else None,
        "planet_radius": design.linkage.planet_radius if design.kind == "cardan" else None,
    }
    return {"data": data, "analysis": an, "lay": lay, "where": where, "zone": zone,
            "straight": {"th": th_w, "along": along, "dev": dev}, "check": check,
            "check_status": check_status, "build": build,
            "requirement": requirement_status(design)}

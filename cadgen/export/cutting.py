"""Cutting files a laser, waterjet or wire-EDM shop accepts: one DXF convention for every flat
part, the planet and the ring.

Every contour is one closed entity: a full circle is a CIRCLE, anything else one closed
LWPOLYLINE whose arcs are true arcs (bulges). The involute flanks (B-splines in the solid) are
written as polyline vertices whose chords stay within ``checks.mesh_linear`` of the flank
(measured at the chord midpoints while sampling, see :func:`_edge_points`); tip, root and
fillet arcs stay true arcs. DXF R2010, units mm, one layer set:

=========  ==================================================================================
OUTLINE    the part's contours (outer, and the ring's toothed inner profile)
THROUGH    plain through holes, cut at their diameter
REAM       fitted bores, drawn at the pilot diameter (finished nominal - ``ream_allowance``);
           the finished size and its ISO 286 zone as text ("Ø4 H7 ream")
TAP        tapped holes, drawn at the tap drill; the thread as text ("M2.5-6H")
MARK       part marking (item name) placed in the part, away from its holes; the callouts
=========  ==================================================================================

Kerf compensation (``kerf`` = the width of the cut, mm): contours are offset by half the kerf,
outlines outward and holes inward, so that the finished part has the drawn size. Line/arc
outlines are offset exactly (lines shifted, arcs' radii changed: they are tangent-continuous);
outlines that contain polylines (gears) are offset with shapely (round joins).

Knows: a part's cutting profile (:class:`CutProfile`) from its spec (plates, spacers) or from
the bottom face of its built solid (gears), kerf offsets, and the DXF writer. May import
:mod:`cadgen.hardware.specs`, :mod:`cadgen.standards.fits`, the other export modules and the
ground floor; ezdxf, shapely, build123d and OCP lazily.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import DesignError
from ..fileio import atomic_write
from ..hardware.specs import Arc, GearSpec, Hole, Line, PlateSpec, SpacerSpec
from ..standards import fits
from .reproducible import dxf_text, new_dxf

__all__ = ["LAYERS", "CutHole", "CutProfile", "Contour", "cut_profile", "hole_callout",
           "nominal_of", "offset_profile", "profile_polygon", "write_cut_dxf"]

LAYERS = {"OUTLINE": 7, "THROUGH": 4, "REAM": 1, "TAP": 3, "MARK": 6}


@dataclass(frozen=True)
class Contour:
    """A closed contour: vertices (x, y, bulge) in order (bulge: tan(sweep/4) of the arc from
    this vertex to the next, > 0 counter-clockwise, 0 for a line), or a full circle
    (``circle`` = (cx, cy, r), no vertices)."""

    vertices: tuple[tuple[float, float, float], ...] = ()
    circle: tuple[float, float, float] | None = None

    def points(self, step: float = 0.05) -> list[tuple[float, float]]:
        """The contour sampled into points (arcs every ``step`` mm at most), for measuring."""
        if self.circle is not None:
            cx, cy, r = self.circle
            n = max(64, int(2 * math.pi * r / step))
            return [(cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n))
                    for k in range(n)]
        out = []
        vs = self.vertices
        for k, (x, y, b) in enumerate(vs):
            out.append((x, y))
            if b:
                x1, y1 = vs[(k + 1) % len(vs)][:2]
                out += _bulge_points(x, y, x1, y1, b, step)
        return out


@dataclass(frozen=True)
class CutHole:
    """A hole to cut: centre, the diameter drawn (pilot / tap drill / through), what it is."""

    x: float
    y: float
    cut_d: float
    kind: str           # through | ream | tap
    callout: str        # text for the shop ("Ø4 H7 ream", "M2.5-6H", "")
    finished_d: float


@dataclass(frozen=True)
class CutProfile:
    outlines: tuple[Contour, ...]
    holes: tuple[CutHole, ...]
    thickness: float
    mark: str = ""
    notes: tuple[str, ...] = field(default=())


# ----------------------------------------------------------------------------- holes
def nominal_of(fit: str, d: float) -> float:
    """The nominal size whose ISO 286 hole zone ``fit`` has its middle at ``d`` (the layouts
    model a fitted bore at its zone's middle)."""
    n = d
    for _ in range(8):
        z = fits.hole_zone(fit, n)
        n_new = d - (z.mean - n)
        if abs(n_new - n) < 1e-12:
            break
        n = n_new
    return round(n, 6)


def hole_callout(h: Hole) -> str:
    """The shop's text for a hole: "Ø4 H7" (fitted), "M2.5-6H" (tapped), "Ø5.5" (through)."""
    if h.kind == "ream" and h.fit:
        return f"Ø{nominal_of(h.fit, h.d):g} {h.fit}"
    if h.kind == "tap" and h.thread:
        return f"{h.thread}-6H" if "-" not in h.thread else h.thread
    return f"Ø{h.d:g}"


def _cut_hole(h: Hole, ream_allowance: float, where: str) -> CutHole:
    if h.kind == "ream" and h.fit:
        nom = nominal_of(h.fit, h.d)
        pilot = round(nom - ream_allowance, 6)
        if pilot <= 0:
            raise DesignError("hardware.ream_allowance",
                              f"{ream_allowance:g} mm leaves no pilot hole for the Ø{nom:g} "
                              f"{h.fit} bore of {where}")
        return CutHole(h.x, h.y, pilot, "ream", f"{hole_callout(h)} ream", h.d)
    if h.kind == "tap":
        return CutHole(h.x, h.y, h.d, "tap", hole_callout(h), h.d)
    return CutHole(h.x, h.y, h.d, "through", "", h.d)


# ----------------------------------------------------------------------------- profiles
def _loop_contour(loop) -> Contour:
    """A Line/Arc loop (specs' outline data) as a contour."""
    if len(loop) == 1 and isinstance(loop[0], Arc) and abs(abs(loop[0].sweep) - 2 * math.pi) < 1e-12:
        a = loop[0]
        return Contour(circle=(a.cx, a.cy, a.r))
    vs = []
    for s in loop:
        x, y = s.start
        vs.append((x, y, 0.0 if isinstance(s, Line) else math.tan(s.sweep / 4)))
    return Contour(vertices=tuple(vs))


def cut_profile(spec, name: str, design, shape=None) -> CutProfile | None:
    """The cutting profile of a part, or None if it is not cut from flat stock.

    Plates and spacers from their specs; gears (planet and ring) from the bottom face of
    ``shape`` (the built solid, needed for gears), polylines within ``checks.mesh_linear``."""
    hw = design.hardware
    ra = hw.ream_allowance
    if isinstance(spec, PlateSpec):
        return CutProfile((_loop_contour(spec.outline()),),
                          tuple(_cut_hole(h, ra, name) for h in spec.holes), spec.thickness, name)
    if isinstance(spec, SpacerSpec):
        return CutProfile((Contour(circle=(0.0, 0.0, spec.outer_diameter / 2)),),
                          (CutHole(0.0, 0.0, spec.inner_diameter, "through", "",
                                   spec.inner_diameter),), spec.length, name)
    if isinstance(spec, GearSpec):
        if shape is None:
            raise ValueError("a gear's cutting profile needs its built solid")
        return _gear_profile(spec, name, design, shape)
    return None


def _gear_profile(spec: GearSpec, name: str, design, shape) -> CutProfile:
    from build123d import Axis
    hw = design.hardware
    tol = design.checks.mesh_linear
    k = spec.kwargs()
    face = shape.faces().sort_by(Axis.Z)[0]
    outer = _wire_contour(face.outer_wire(), tol)
    inner = [(_wire_contour(w, tol)) for w in face.inner_wires()]
    outlines = [outer]
    holes = []
    known = {(round(h.x, 3), round(h.y, 3)): h for h in spec.holes}
    for c in inner:
        if c.circle is None:           # the ring's toothed profile: an inner cut contour
            outlines.append(c)
            continue
        cx, cy, r = c.circle
        h = known.get((round(cx, 3), round(cy, 3)))
        if h is None:
            if spec.kind == "planet" and abs(cx) < 1e-6 and abs(cy) < 1e-6:
                fit = "" if hw.fit == "clearance" else fits.parse_fit(hw.fit)[0]
                h = Hole(0.0, 0.0, k["bore_diameter"], "bore", kind="ream" if fit else "through",
                         fit=fit)
            else:
                h = Hole(cx, cy, round(2 * r, 6), "bolt" if spec.kind == "ring" else "")
        holes.append(_cut_hole(h, hw.ream_allowance, name))
    thick = k["flange_thickness"] if spec.kind == "ring" else k["face_width"]
    notes = gear_notes(design, spec.kind)
    if spec.kind == "ring":
        notes += (f"teeth through {k['face_width']:g} mm; flange {k['flange_thickness']:g} mm; "
                  f"rim turned to Ø{2 * (_ring_rim_radius(k)):.3f} above the flange",)
    return CutProfile(tuple(outlines), tuple(holes), thick, name, notes)


def gear_notes(design, kind: str) -> tuple[str, ...]:
    """The gear data table of the planet or ring as text lines (see
    :mod:`cadgen.standards.gear_inspection`)."""
    from ..design.tables import gear_pair
    from ..standards.gear_inspection import gear_data
    chk = design.checks
    g = gear_data(gear_pair(design.linkage, design.gears), chk.min_backlash, chk.max_backlash)[kind]
    lines = [f"{g['gear']}: m {g['module_mm']:g}, z {g['teeth']}, alpha {g['pressure_angle_deg']:g} deg, "
             f"x {g['profile_shift']:g}",
             f"d {g['reference_diameter_mm']:.3f}  da {g['tip_diameter_mm']:.3f}  "
             f"df {g['root_diameter_mm']:.3f}"]
    if kind == "planet":
        s = g["span"]
        lines.append(f"span W{s['k']} = {s['W_k_mm']:.3f} (+{s['upper_mm'] - s['W_k_mm']:.3f} / "
                     f"{s['lower_mm'] - s['W_k_mm']:.3f}) over {s['k']} teeth")
    else:
        s = g["pins"]
        lines.append(f"between pins Ø{s['pin_diameter_mm']:g}: M = {s['M_mm']:.3f} "
                     f"(+{s['upper_mm'] - s['M_mm']:.3f} / {s['lower_mm'] - s['M_mm']:.3f})")
    return tuple(lines)


def _ring_rim_radius(k: dict) -> float:
    from ..standards.involute import ToothGeometry
    g = ToothGeometry(module=k["module"], teeth=k["teeth"],
                      pressure_angle=math.radians(k["pressure_angle_deg"]),
                      profile_shift=k["profile_shift"], addendum_coef=k["addendum_coef"],
                      dedendum_coef=k["dedendum_coef"], thinning=k["backlash"], internal=True)
    return g.root_radius + k["rim_thickness"]


def _wire_contour(wire, tol: float) -> Contour:
    """A closed wire as a contour: circles stay circles, arcs become bulges, other curves
    polylines within ``tol``."""
    from build123d import Edge, GeomType
    from OCP.BRepTools import BRepTools_WireExplorer
    # OCCT's wire explorer walks the edges in order (build123d's order_edges is slower)
    edges = []
    walker = BRepTools_WireExplorer(wire.wrapped)
    while walker.More():
        edges.append(Edge(walker.Current()))
        walker.Next()
    if len(edges) == 1 and edges[0].geom_type == GeomType.CIRCLE and edges[0].is_closed:
        e = edges[0]
        c = e.arc_center
        return Contour(circle=(round(c.X, 9), round(c.Y, 9), round(e.radius, 9)))
    pieces = []
    for e in edges:
        if e.geom_type == GeomType.CIRCLE:
            p0, pm, p1 = (e.position_at(t) for t in (0.0, 0.5, 1.0))
            pieces.append([(p0.X, p0.Y), (pm.X, pm.Y), (p1.X, p1.Y), "arc"])
        else:
            pieces.append(_edge_points(e, tol))
    # orient the pieces into one chain
    chain: list = []
    for k, pc in enumerate(pieces):
        pts = pc[:-1] if pc[-1] == "arc" else pc
        if k == 0:
            nxt = pieces[1][:-1] if pieces[1][-1] == "arc" else pieces[1]
            end = pts[-1]
            if min(_d(end, nxt[0]), _d(end, nxt[-1])) > min(_d(pts[0], nxt[0]), _d(pts[0], nxt[-1])):
                pts = pts[::-1]
        elif _d(chain[-1][1][-1], pts[0]) > _d(chain[-1][1][-1], pts[-1]):
            pts = pts[::-1]
        chain.append((pc[-1] == "arc", pts))
    vs = []
    for is_arc, pts in chain:
        if is_arc:
            (x0, y0), (xm, ym), (x1, y1) = pts
            vs.append((x0, y0, _bulge3(x0, y0, xm, ym, x1, y1)))
        else:
            vs += [(x, y, 0.0) for x, y in pts[:-1]]
    # make the outer orientation CCW (positive area): reverse if needed
    c = Contour(vertices=tuple((round(x, 9), round(y, 9), round(b, 12)) for x, y, b in vs))
    return c if _area(c) > 0 else _reverse(c)


def _edge_points(e, tol: float) -> list[tuple[float, float]]:
    """Points along an edge (curve parameter order) whose chords stay within ``tol`` / 2 of it:
    the number of points doubles until every chord's midpoint deviation is below that (points
    at equal fractions of the length, by :class:`~cadgen.export.edge_points.EdgePoints`: each
    computed once, as build123d's ``Edge.positions`` would)."""
    from .edge_points import EdgePoints
    ep = EdgePoints(e)
    n = 8
    while True:
        ps = ep.xy([k / (2 * n) for k in range(2 * n + 1)])
        pts, mids = ps[::2], ps[1::2]
        dev = max(_seg_dist(m, pts[k], pts[k + 1]) for k, m in enumerate(mids))
        if dev <= tol / 2 or n >= 4096:
            return pts
        n *= 2


def _d(p, q) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])


def _seg_dist(p, a, b) -> float:
    ax, ay = b[0] - a[0], b[1] - a[1]
    L2 = ax * ax + ay * ay
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / L2))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def _bulge3(x0, y0, xm, ym, x1, y1) -> float:
    """Bulge of the arc from (x0, y0) through (xm, ym) to (x1, y1)."""
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    chord = math.hypot(x1 - x0, y1 - y0)
    sag = math.hypot(xm - cx, ym - cy)
    cross = (x1 - x0) * (ym - y0) - (y1 - y0) * (xm - x0)
    b = 2 * sag / chord
    return b if cross < 0 else -b


def _bulge_points(x0, y0, x1, y1, b, step):
    theta = 4 * math.atan(b)
    chord = math.hypot(x1 - x0, y1 - y0)
    r = chord / (2 * abs(math.sin(theta / 2)))
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    ux, uy = (x1 - x0) / chord, (y1 - y0) / chord
    h = r * math.cos(theta / 2)        # centre distance from the chord (signed by the sweep)
    s = 1 if b > 0 else -1
    cx, cy = mx - s * uy * h, my + s * ux * h
    a0 = math.atan2(y0 - cy, x0 - cx)
    n = max(2, int(abs(theta) * r / step))
    return [(cx + r * math.cos(a0 + theta * k / n), cy + r * math.sin(a0 + theta * k / n))
            for k in range(1, n)]


def _area(c: Contour) -> float:
    pts = c.points(0.5)
    return 0.5 * sum(pts[k - 1][0] * p[1] - p[0] * pts[k - 1][1] for k, p in enumerate(pts))


def _reverse(c: Contour) -> Contour:
    vs = c.vertices
    n = len(vs)
    return Contour(vertices=tuple((vs[k][0], vs[k][1], -vs[k - 1][2]) for k in range(n - 1, -1, -1)))


# ----------------------------------------------------------------------------- kerf
def offset_profile(p: CutProfile, kerf: float) -> CutProfile:
    """The profile with its tool path compensated for a cut of width ``kerf``: the outer
    outline offset outward and every hole and inner contour inward by ``kerf / 2``."""
    if kerf == 0:
        return p
    k = kerf / 2
    outl = [_offset(p.outlines[0], k)] + [_offset(c, -k) for c in p.outlines[1:]]
    holes = []
    for h in p.holes:
        if h.cut_d - kerf <= 0:
            raise DesignError("--kerf", f"{kerf:g} mm is wider than the Ø{h.cut_d:g} hole")
        holes.append(replace(h, cut_d=round(h.cut_d - kerf, 9)))
    return replace(p, outlines=tuple(outl), holes=tuple(holes))


def _offset(c: Contour, k: float) -> Contour:
    """A CCW contour's region grown by ``k`` mm (< 0: shrunk)."""
    if c.circle is not None:
        cx, cy, r = c.circle
        if r + k <= 0:
            raise DesignError("--kerf", f"{2 * abs(k):g} mm is wider than a Ø{2 * r:g} contour")
        return Contour(circle=(cx, cy, round(r + k, 9)))
    exact = _offset_line_arc(c, k)
    if exact is not None:
        return exact
    from shapely.geometry import Polygon
    poly = Polygon(c.points(0.02))
    grown = poly.buffer(k, quad_segs=16, join_style="round")
    if grown.geom_type != "Polygon" or grown.is_empty:
        raise DesignError("--kerf", f"{2 * abs(k):g} mm splits a contour")
    pts = list(grown.exterior.coords)[:-1]
    out = Contour(vertices=tuple((round(x, 9), round(y, 9), 0.0) for x, y in pts))
    return out if _area(out) > 0 else _reverse(out)


def _offset_line_arc(c: Contour, k: float) -> Contour | None:
    """Exact offset of a tangent-continuous CCW line/arc contour (None if it has a corner or
    a polyline run). Lines move along their outward normal, arcs change radius by +-k."""
    vs = c.vertices
    n = len(vs)
    segs = []
    for i, (x0, y0, b) in enumerate(vs):
        x1, y1 = vs[(i + 1) % n][:2]
        segs.append((x0, y0, x1, y1, b))
    # tangent directions at both ends
    def tangents(s):
        x0, y0, x1, y1, b = s
        th = 4 * math.atan(b)
        a = math.atan2(y1 - y0, x1 - x0)
        return a - th / 2, a + th / 2
    for i in range(n):
        t_out = tangents(segs[i])[1]
        t_in = tangents(segs[(i + 1) % n])[0]
        if abs(math.remainder(t_out - t_in, 2 * math.pi)) > 1e-6:
            return None
    new = []
    for x0, y0, x1, y1, b in segs:
        if b < 0:    # a concave arc: its radius shrinks by k and must stay > 0
            th = 4 * math.atan(b)
            r = math.hypot(x1 - x0, y1 - y0) / (2 * abs(math.sin(th / 2)))
            if r <= k:
                raise DesignError("--kerf", f"{2 * k:g} mm is wider than a R{r:g} inner corner")
        t0, _ = tangents((x0, y0, x1, y1, b))
        nx, ny = math.sin(t0), -math.cos(t0)      # right-hand normal: outward for CCW
        new.append((x0 + k * nx, y0 + k * ny, b))
    return Contour(vertices=tuple((round(x, 9), round(y, 9), b) for x, y, b in new))


# ----------------------------------------------------------------------------- polygons
def profile_polygon(p: CutProfile, step: float = 0.05):
    """The part as a shapely polygon (outer outline minus holes and inner contours)."""
    from shapely.geometry import Polygon
    inner = [c.points(step) for c in p.outlines[1:]]
    inner += [Contour(circle=(h.x, h.y, h.cut_d / 2)).points(step) for h in p.holes]
    return Polygon(p.outlines[0].points(step), inner)


# ----------------------------------------------------------------------------- DXF
def new_cut_doc():
    doc = new_dxf(dxfversion="R2010", units=4)   # 4 = millimetres
    for name, colour in LAYERS.items():
        doc.layers.add(name, color=colour)
    return doc


def add_profile(msp, p: CutProfile, dx: float = 0.0, dy: float = 0.0, rot: float = 0.0,
                text_height: float = 2.0) -> None:
    """Draw a profile into a modelspace, rotated by ``rot`` (rad) about the origin, then moved."""
    cr, sr = math.cos(rot), math.sin(rot)

    def T(x, y):
        return (x * cr - y * sr + dx, x * sr + y * cr + dy)

    for c in p.outlines:
        if c.circle is not None:
            cx, cy, r = c.circle
            msp.add_circle(T(cx, cy), r, dxfattribs={"layer": "OUTLINE"})
        else:
            msp.add_lwpolyline([(*T(x, y), 0, 0, b) for x, y, b in c.vertices], format="xyseb",
                               close=True, dxfattribs={"layer": "OUTLINE"})
    layer = {"through": "THROUGH", "ream": "REAM", "tap": "TAP"}
    for h in p.holes:
        ly = layer.get(h.kind, "THROUGH")
        msp.add_circle(T(h.x, h.y), h.cut_d / 2, dxfattribs={"layer": ly})
        if h.callout:
            x, y = T(h.x, h.y)
            msp.add_text(h.callout, height=text_height * 0.6,
                         dxfattribs={"layer": ly, "insert": (x + h.finished_d / 2 + 0.5,
                                                             y + h.finished_d / 2 + 0.2)})
    if p.mark:
        mx, my = _mark_point(p)
        x, y = T(mx, my)
        msp.add_text(p.mark, height=text_height, dxfattribs={"layer": "MARK", "insert": (x, y)})


def _mark_point(p: CutProfile) -> tuple[float, float]:
    """Where the marking goes: the pole of inaccessibility of the part (shapely's polylabel),
    the point of the part farthest from its edges and holes."""
    from shapely.ops import polylabel
    poly = profile_polygon(p, 0.5)
    if not poly.is_valid or poly.area <= 0:
        c = poly.exterior.centroid
        return (round(c.x, 6), round(c.y, 6))
    pt = polylabel(poly, tolerance=0.1)
    return (round(pt.x, 6), round(pt.y, 6))


def write_cut_dxf(path: Path, p: CutProfile) -> None:
    """One part's cutting file (the layer set above; notes, e.g. a gear's data, as MARK text
    below the part), byte-reproducible."""
    doc = new_cut_doc()
    msp = doc.modelspace()
    add_profile(msp, p)
    if p.notes:
        from shapely.geometry import Polygon
        x0, y0, _, _ = Polygon(p.outlines[0].points(0.5)).bounds
        for i, line in enumerate(p.notes):
            msp.add_text(line, height=2.0, dxfattribs={"layer": "MARK",
                                                        "insert": (x0, y0 - 6.0 - 3.5 * i)})
    atomic_write(path, dxf_text(doc))

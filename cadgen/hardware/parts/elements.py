"""Machine elements: the input hub collar, the DIN 6885 key, and the bought standard parts
(screws, nuts, washers, set screws, retaining rings, ISO 7379 shoulder screws) built by
bd_warehouse, and what it lacks, from the hand-written tables in :mod:`cadgen.standards`: the
ISO 10511 locknut (:func:`make_locknut`), the DIN 6799 retaining washer (:func:`make_e_clip`) and
the ISO 2338 parallel pin (:func:`make_parallel_pin`).

bd_warehouse 0.4 builds the standard parts from the standards' tables it ships; its
``simple=True`` forms (no helical thread: the threaded length is a cylinder at the thread's
minor diameter) keep the assembly and the motion check fast, and put a screw's thread inside
a tapped hole modelled at its tap drill. A DIN 471 ring is built fitted: its bore opened to the
groove diameter (bd_warehouse models the free ring, whose bore is smaller than the groove).
Every part is moved so its material lies on 0 <= z <= height in its own frame (see
:mod:`cadgen.hardware.layout`). Sees plain specs only.
"""
from __future__ import annotations

import functools

from build123d import Box, Compound, Cylinder, Part, Pos, Rot

from ..specs import HubSpec, KeySpec, StandardSpec

__all__ = ["make_hub", "make_key", "make_standard", "standard_height"]


def _valid(part, what: str) -> Part:
    part = part if isinstance(part, Part) else Part(part.wrapped)
    if not part.is_valid or part.volume <= 0 or len(part.solids()) != 1:
        raise RuntimeError(f"{what}: OCCT produced an invalid solid")
    return part


def key_plan_solid(length: float, b: float, h: float, x0: float) -> Part:
    """Form A key (rounded ends) with its length on z (0..length), width b on y, height h on
    +x from x0."""
    r = b / 2
    core = Pos(x0 + h / 2, 0, length / 2) * Box(h, b, max(length - b, 1e-6))
    ends = [Pos(x0 + h / 2, 0, z) * Rot(0, 90, 0) * Cylinder(r, h) for z in (r, length - r)]
    return core + ends[0] + ends[1]


def make_key(spec: KeySpec) -> Part:
    return _valid(key_plan_solid(spec.length, spec.b, spec.h, spec.x0), "key")


def make_hub(spec: HubSpec) -> Part:
    """The hub collar: a tube with the hub keyway (+x) and the radial tapped hole (+x)."""
    L = spec.length
    part = Pos(0, 0, L / 2) * Cylinder(spec.outer_diameter / 2, L)
    part = part - Pos(0, 0, L / 2) * Cylinder(spec.bore / 2, L * 1.5)
    if spec.keyway:
        w, depth = spec.keyway
        r = spec.bore / 2
        x_out = r + depth
        part = part - Pos(x_out / 2, 0, L / 2) * Box(x_out, w, L * 1.5)
    if spec.cross_hole:
        zc, dh = spec.cross_hole
        part = part - Pos(0, 0, zc) * Rot(0, 90, 0) * Cylinder(dh / 2, spec.outer_diameter * 1.5)
    if spec.thread:
        R = spec.outer_diameter / 2
        part = part - Pos(R / 2, 0, spec.screw_z) * Rot(0, 90, 0) * Cylinder(spec.tap_d / 2, R * 1.2)
    return _valid(part, "hub")


@functools.lru_cache(maxsize=8)
def _bearing_rings(size):
    """(inner ring, outer ring) of bd_warehouse's bearing ``size``: the two full-width solids,
    by their outer x. The bearing (balls, cage) is built once for both rings."""
    from bd_warehouse.bearing import SingleRowDeepGrooveBallBearing
    b = SingleRowDeepGrooveBallBearing(size)
    bb0 = b.bounding_box()
    rings = [s for s in b.solids()
             if abs(s.bounding_box().size.Z - bb0.size.Z) < 1e-6]    # the full-width rings
    rings.sort(key=lambda s: s.bounding_box().max.X)
    return rings[0], rings[-1]


def _bd(spec: StandardSpec):
    from bd_warehouse.fastener import HexNut, PlainWasher, SetScrew, SocketHeadCapScrew

    from ...standards.elements import thread_of
    if spec.kind == "iso4762":
        return SocketHeadCapScrew(thread_of(spec.size), spec.length, "iso4762", simple=True)
    if spec.kind == "iso4032":
        return HexNut(thread_of(spec.size), "iso4032", simple=True)
    if spec.kind == "iso7089":
        return PlainWasher(spec.size, "iso7089")
    if spec.kind == "iso4026":
        return SetScrew(thread_of(spec.size), spec.length, "iso4026", simple=True)
    if spec.kind == "iso7379":
        from bd_warehouse.fastener import ShoulderScrew
        return ShoulderScrew(spec.size, spec.length, "iso7379", simple=True)
    if spec.kind == "iso10511":
        return make_locknut(spec.size)
    if spec.kind in ("bearing_outer", "bearing_inner"):
        inner, outer = _bearing_rings(spec.size)
        return Compound([outer if spec.kind == "bearing_outer" else inner])
    if spec.kind == "din471":
        from bd_warehouse.retaining_ring import ExternalSnapRing

        class FittedRing(ExternalSnapRing):
            """The ring opened onto its groove: bore d3 = the groove diameter."""

            @classmethod
            def parameters(cls, size):
                p = dict(super().parameters(size))
                p["d3"] = spec.groove_d
                return p
        return FittedRing(spec.size)
    raise TypeError(f"no standard part {spec.kind!r}")


def make_e_clip(size: float) -> Part:
    """A DIN 6799 retaining washer (E-clip) fitted in its groove, 0 <= z <= s, mouth on +x:
    its outline from the standard's table (:data:`cadgen.standards.clips_pins.DIN6799`): the
    outside circle d3, the mouth of width a between the two arm tips, and three lugs bearing on
    the groove's bottom d2 (at the back, -x, and at the two tips); between the lugs the inner
    edge is relieved (a recess to 35 % of the washer's radial width, over the arcs DIN 6799
    draws free of the groove). The lugs' arcs: the back lug +-15 deg, each tip 20 deg beyond
    the mouth's edge (read from the standard's figure: the lugs are drawn, not dimensioned)."""
    import math

    from build123d import Circle, Polygon, Rectangle, extrude

    from ...standards.clips_pins import CLIP_BACK_LUG, CLIP_RELIEF, CLIP_TIP_LUG, DIN6799
    d3, s, a, *_ = DIN6799[size]
    R, r = d3 / 2, size / 2
    r_rel = r + CLIP_RELIEF * (R - r)
    plan = Circle(R) - Circle(r)
    tip = math.atan2(a / 2, math.sqrt(r * r - a * a / 4))       # the arm tip's angle
    far = 2 * R

    def wedge(a0, a1):
        n = 8
        pts = [(0.0, 0.0)] + [(far * math.cos(a0 + (a1 - a0) * k / n), far * math.sin(a0 + (a1 - a0) * k / n))
                              for k in range(n + 1)]
        return Polygon(*pts, align=None)
    for sgn in (1, -1):
        a0, a1 = tip + CLIP_TIP_LUG, math.pi - CLIP_BACK_LUG
        lo, hi = (a0, a1) if sgn > 0 else (-a1, -a0)
        plan = plan - (Circle(r_rel) & wedge(lo, hi))
    plan = plan - Pos(far / 2, 0) * Rectangle(far, a)
    return extrude(plan, s)


def make_parallel_pin(d: float, length: float, x0: float) -> Part:
    """An ISO 2338 type A parallel pin of diameter ``d`` (modelled at its nominal d, the reamed
    hole at the middle of H7 above it), along +x from ``x0``, its axis at z = d / 2; both ends
    chamfered at the table's c (ISO 2338: c approximately)."""
    from build123d import Axis, chamfer

    from ...standards.clips_pins import parallel_pin
    c = parallel_pin(d).c
    p = Pos(0, 0, length / 2) * Cylinder(d / 2, length)
    p = chamfer(p.edges().filter_by(Axis.Z, reverse=True), min(c, 0.45 * d))
    return Pos(x0, 0, d / 2) * Rot(0, 90, 0) * p


def make_locknut(size: str) -> Part:
    """An ISO 10511 nylon-insert thin nut as its envelope (bd_warehouse has no ISO 10511): a
    hexagon prism s across flats, the whole height h (metal part and insert in one solid),
    bored at the thread's major diameter (the screw's simple thread is modelled at its minor
    diameter, so the two never overlap)."""
    from build123d import RegularPolygon, extrude

    from ...standards.elements import locknut, thread_major
    n = locknut(size)
    hexa = extrude(RegularPolygon(n.s / 2, 6, major_radius=False), n.h)
    return hexa - Pos(0, 0, n.h / 2) * Cylinder(thread_major(size) / 2, n.h * 1.5)


def make_standard(spec: StandardSpec) -> Part:
    """A bd_warehouse standard part, moved to 0 <= z <= height (or laid radially on +x)."""
    if spec.kind == "din6799":
        return _valid(make_e_clip(float(spec.size)), spec.kind)
    if spec.kind == "iso2338":
        return _valid(make_parallel_pin(float(spec.size), spec.length, spec.x0), spec.kind)
    p = Part(_bd(spec).wrapped)
    bb = p.bounding_box()
    if spec.orient == "radial":
        # axis z -> +x: bd_warehouse builds a screw with its head (a set screw: its socket
        # end) at the top, z = 0, the shank down to -length; Rot(0, 90, 0) takes +z to +x, so
        # the shank's tip (the set screw's point) lands at x0 and the socket faces outward,
        # where the key wrench enters the tapped hole
        p = Rot(0, 90, 0) * p
        bb = p.bounding_box()
        p = Pos(spec.x0 - bb.min.X, 0, -bb.min.Z) * p
    elif spec.orient == "down":
        p = Rot(180, 0, 0) * p
        bb = p.bounding_box()
        p = Pos(0, 0, -bb.min.Z) * p
    else:
        p = Pos(0, 0, -bb.min.Z) * p
    if tuple(spec.at) != (0.0, 0.0):
        p = Pos(spec.at[0], spec.at[1], 0) * p
    return _valid(p, spec.kind)


def standard_height(spec: StandardSpec) -> float:
    """The part's z extent (mm) as built, without building it: from the standard's table."""
    from ...standards import elements as el
    if spec.kind == "iso4762":
        return spec.length + el.screw_head(spec.size).k
    if spec.kind == "iso4032":
        return el.nut(spec.size)[0]
    if spec.kind == "iso7089":
        return el.washer(spec.size)[2]
    if spec.kind == "iso4026":
        return el.thread_minor(spec.size) if spec.orient == "radial" else spec.length
    if spec.kind == "iso7379":
        r = el.table("shoulder_screw.csv")[spec.size]
        return float(r["iso7379:k"]) + spec.length + float(r["iso7379:b"])
    if spec.kind == "iso10511":
        return el.locknut(spec.size).h
    if spec.kind in ("bearing_outer", "bearing_inner"):
        inner, outer = _bearing_rings(spec.size)
        return Compound([outer if spec.kind == "bearing_outer" else inner])
    if spec.kind == "din471":
        return el.ring_groove(float(spec.size)).s
    if spec.kind == "din6799":
        from ...standards.clips_pins import DIN6799
        return DIN6799[float(spec.size)][1]
    if spec.kind == "iso2338":
        return float(spec.size)
    if spec.kind in ("bearing_outer", "bearing_inner"):
        return float(spec.size.split("-")[2])
    raise TypeError(spec.kind)


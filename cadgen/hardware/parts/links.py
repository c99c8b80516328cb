"""Flat parts cut from plate stock: crank, coupler, walker, carrier, tracer plate (and the base).

Each is an outline of tangent lines and true arcs (from :mod:`cadgen.hardware.layout`) minus round
through holes, extruded to the stock thickness on ``0 <= z <= thickness`` in the part frame.
"""
from __future__ import annotations

import math

from build123d import Box, Edge, Face, Part, Pos, Vector, Wire, extrude

from ..specs import Arc, Line, PlateSpec

__all__ = ["make_plate", "make_link", "plate_face", "outline_wire"]


def _v(p) -> Vector:
    return Vector(float(p[0]), float(p[1]), 0.0)


def outline_wire(segs) -> Wire:
    """A closed build123d wire of Line/Arc segments (full circles become one circle edge)."""
    edges = []
    for s in segs:
        if isinstance(s, Line):
            edges.append(Edge.make_line(_v(s.start), _v(s.end)))
        elif isinstance(s, Arc):
            if abs(abs(s.sweep) - 2 * math.pi) < 1e-12:
                edges.append(Edge.make_circle(s.r).moved(Pos(s.cx, s.cy, 0)))
            else:
                edges.append(Edge.make_three_point_arc(_v(s.start), _v(s.mid), _v(s.end)))
        else:  # pragma: no cover
            raise TypeError(f"unknown outline segment {s!r}")
    return Wire(edges)


def plate_face(spec: PlateSpec) -> Face:
    holes = [Wire.make_circle(h.d / 2).moved(Pos(h.x, h.y, 0)) for h in spec.holes]
    return Face(outline_wire(spec.outline()), holes)


def make_plate(spec: PlateSpec) -> Part:
    """A flat plate part: outline minus holes, ``0 <= z <= spec.thickness``."""
    part = extrude(plate_face(spec), amount=spec.thickness)
    for x, y, d, w, depth in spec.keyways:
        xo = d / 2 + depth
        part = part - Pos(x + xo / 2, y, spec.thickness / 2) * Box(xo, w, spec.thickness * 1.5)
    if not part.is_valid or part.volume <= 0:
        raise RuntimeError("plate: OCCT produced an invalid solid")
    return part


make_link = make_plate

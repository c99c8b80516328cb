"""EdgePoints gives the very points build123d's Edge.positions (PARAMETER mode) gives, on lines,
arcs, splines and reversed edges; and those points lie on the curve at equal arc lengths."""
import math

import pytest

pytest.importorskip("build123d")


def _edges():
    from build123d import Axis, Edge, Spline
    spline = Spline((0, 0), (10, 4), (20, -3), (30, 8))
    arc = Edge.make_circle(7.5, start_angle=20, end_angle=250)
    line = Edge.make_line((1, 2, 3), (4, -5, 6))
    from build123d import Box, Cylinder
    solid = Box(20, 20, 5) - Cylinder(4, 10)
    face_edges = list(solid.faces().sort_by(Axis.Z)[0].edges())      # some are reversed
    return [spline, arc, line, spline.reversed(), arc.reversed()] + face_edges


def test_same_points_as_build123d_positions():
    from build123d import PositionMode
    from cadgen.export.edge_points import EdgePoints
    ts = [k / 15 for k in range(16)] + [0.3, 1 / 3]
    edges = _edges()
    assert any(not e.is_forward for e in edges)
    for e in edges:
        want = [(p.X, p.Y, p.Z) for p in e.positions(ts, position_mode=PositionMode.PARAMETER)]
        ep = EdgePoints(e)
        assert [ep.at(t) for t in ts] == want
        assert ep.xy(ts) == [w[:2] for w in want]
        assert ep.is_line == (e.geom_type.name == "LINE")


def test_points_at_equal_arc_length_on_a_circle():
    """On an arc of radius r from a0 to a1, the point at fraction t is at angle a0 + t (a1 - a0)
    (computed here from the circle, not from OCCT)."""
    from build123d import Edge
    from cadgen.export.edge_points import EdgePoints
    r, a0, a1 = 7.5, 20.0, 250.0
    ep = EdgePoints(Edge.make_circle(r, start_angle=a0, end_angle=a1))
    for k in range(11):
        t = k / 10
        a = math.radians(a0 + t * (a1 - a0))
        x, y, z = ep.at(t)
        assert math.hypot(x - r * math.cos(a), y - r * math.sin(a)) < 1e-7 and z == 0

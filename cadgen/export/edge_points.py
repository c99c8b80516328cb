"""Points along an OCCT edge at fractions of its arc length, straight from OCP.

build123d's ``Edge.positions(ts, PositionMode.PARAMETER)`` maps each fraction ``t`` to the
curve parameter a length ``t * L`` along the edge (``GCPnts_AbscissaPoint``; a reversed edge
walked from its end), but builds a new adaptor and measures the whole length again for every
point, and wraps every result in a ``Vector``: most of the time of the exploded view's PNG and
of the gears' cutting polylines went there. :class:`EdgePoints` makes the same OCCT calls with
one adaptor and one length per edge, so its points are the very numbers ``positions`` gives
(tests/export/test_edge_points.py compares them), and remembers the points it has computed
(the cutting polylines double their sample count and ask for every earlier point again).

Knows: one edge's curve. May import OCP (lazily, in the constructor) and nothing of cadgen.
"""
from __future__ import annotations

__all__ = ["EdgePoints"]


class EdgePoints:
    """An edge (a build123d ``Edge`` or a ``TopoDS_Edge``) sampled by arc-length fraction."""

    def __init__(self, edge):
        from OCP.BRepAdaptor import BRepAdaptor_Curve
        from OCP.GCPnts import GCPnts_AbscissaPoint
        from OCP.GeomAbs import GeomAbs_Line
        from OCP.TopAbs import TopAbs_FORWARD
        w = getattr(edge, "wrapped", edge)
        self._abscissa = GCPnts_AbscissaPoint
        self._curve = BRepAdaptor_Curve(w)
        self._length = GCPnts_AbscissaPoint.Length_s(self._curve)
        self._u0 = self._curve.FirstParameter()
        self._forward = w.Orientation() == TopAbs_FORWARD
        self.is_line = self._curve.GetType() == GeomAbs_Line
        self._memo: dict[float, tuple[float, float, float]] = {}

    def at(self, t: float) -> tuple[float, float, float]:
        """The point a fraction ``t`` (0..1) of the length along the edge, in its orientation."""
        p = self._memo.get(t)
        if p is None:
            v = t if self._forward else 1 - t
            u = self._abscissa(self._curve, self._length * v, self._u0).Parameter()
            q = self._curve.Value(u)
            p = self._memo[t] = (q.X(), q.Y(), q.Z())
        return p

    def xy(self, ts) -> list[tuple[float, float]]:
        """(x, y) of the points at the fractions ``ts``."""
        return [self.at(t)[:2] for t in ts]


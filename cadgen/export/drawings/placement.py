"""Where the texts and the views go on a drawing sheet.

Knows: how much paper a text takes (Helvetica advance widths, the font the PDF draws it in, read
through ReportLab's standard-font metrics, padded), how a label whose place is free to choose
(a hole callout on its leader, a dimension's value along its line, a hole's letter) is put at
the first of its candidate places that lies clear of the view's lines and of the texts placed
before it, and how the views (plan, side, sections) and a hole table are laid out in the free
area of an ISO 216 sheet (the sheet inside its frame less the title block and its notes), with
the sheet and ISO 5455 scale chosen: the largest preferred scale (5:1, 2:1, 1:1, 1:2 ...) on
A4 or A3, then A2 to A0 at the largest scale that fits.

Pure geometry in paper millimetres (y up). Imports the sheet module; shapely (a runtime
dependency: the nesting uses it), ReportLab's font metrics and OpenCascade's curve sampling (of
build123d edges, through ``.wrapped``) lazily.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .sheet import SCALES, SHEETS

__all__ = ["TEXT", "SMALL", "ROW", "TITLE_W", "GAP", "text_width", "text_box", "Resolver",
           "Box", "layout", "scale_order"]

TEXT = 3.0          # paper mm: dimension values, view titles, hole letters
SMALL = 2.5         # callouts, notes, the title block, the hole table
ROW = 5.0           # title block row height
TITLE_W = (38.0, 92.0)
GAP = 12.0          # paper mm between views (and between a view and the hole table)
FRAME = (20.0, 10.0, 10.0, 10.0)   # left (filing margin), bottom, right, top (ISO 5457)
INSET = 4.0         # views and tables keep this far inside the frame


def text_width(t: str, size: float) -> float:
    """The advance width (paper mm) of ``t`` in Helvetica at ``size``: the PDF's font (ReportLab
    standard Type 1 metrics)."""
    from reportlab.pdfbase.pdfmetrics import stringWidth
    return stringWidth(t, "Helvetica", size)


def text_box(x: float, y: float, t: str, size: float, angle: float = 0.0,
             anchor: str = "start") -> list[tuple[float, float]]:
    """The four corners (paper mm) of the room a text takes: its advance width with 0.2 em at
    each end, from 0.3 em below the baseline to 0.85 em above it (a little more than the
    legibility test counts, so a placed text passes it)."""
    w = text_width(t, size)
    x0 = {"start": 0.0, "middle": -w / 2, "end": -w}[anchor] - 0.2 * size
    x1 = x0 + w + 0.4 * size
    y0, y1 = -0.3 * size, 0.85 * size
    a = math.radians(angle)
    ca, sa = math.cos(a), math.sin(a)
    return [(x + ca * u - sa * v, y + sa * u + ca * v) for u, v in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]


def edge_points(e, s: float, step: float = 0.5) -> list[tuple[float, float]]:
    """A build123d edge (model mm) as a polyline on paper (scale ``s``): its ends for a straight
    edge, else OpenCascade's tangential-deflection points (``GCPnts_TangentialDeflection``:
    within ``step`` / 10 mm of the curve on paper and 0.2 rad of its tangent; a point per call
    of build123d's ``position_at`` costs 100 times more)."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.GCPnts import GCPnts_TangentialDeflection
    from OCP.GeomAbs import GeomAbs_Line
    c = BRepAdaptor_Curve(e.wrapped)
    if c.GetType() == GeomAbs_Line:
        ps = [c.Value(c.FirstParameter()), c.Value(c.LastParameter())]
    else:
        d = GCPnts_TangentialDeflection(c, 0.2, step / 10.0 / s)
        ps = [d.Value(i) for i in range(1, d.NbPoints() + 1)]
    return [(p.X() * s, p.Y() * s) for p in ps]


class Resolver:
    """Free places for texts in one view (paper mm, the view's own frame): the view's lines are
    obstacles, the thin lines (dimension, extension and leader lines) are obstacles while there
    is a choice, and every text placed becomes one."""

    def __init__(self, polylines, thin=()):
        from shapely import STRtree
        from shapely.geometry import LineString
        self.lines = [LineString(p) for p in polylines if len(p) >= 2]
        self.tree = STRtree(self.lines)
        self.thin = [LineString(p) for p in thin]
        self.legs: list = []        # the leaders placed: a leader crosses no other
        self.boxes: list = []

    def free(self, corners_list, legs=(), strict: bool = True) -> bool:
        """Whether the texts' boxes are clear of the lines (and of the thin lines when
        ``strict``) and of the texts placed, and the ``legs`` (leader lines) clear of those
        texts."""
        from shapely.geometry import LineString, Polygon
        for corners in corners_list:
            b = Polygon(corners)
            if any(self.lines[j].intersects(b) for j in self.tree.query(b)):
                return False
            if strict and any(t.intersects(b) for t in self.thin):
                return False
            if any(b.intersects(o) for o in self.boxes):
                return False
        legs = [LineString(g) for g in legs]
        if strict and any(g.intersects(o) for g in legs for o in self.legs):
            return False
        return not any(g.intersects(o) for g in legs for o in self.boxes)

    def choose(self, candidates: list, boxes_of, legs_of=lambda c: ()) -> int:
        """The index of the first candidate whose texts are clear of everything, else the first
        clear of all but the thin lines, else the first (the legibility test then names it);
        its texts and legs become obstacles."""
        from shapely.geometry import LineString, Polygon
        pick = next((i for strict in (True, False) for i, c in enumerate(candidates)
                     if self.free(boxes_of(c), legs_of(c), strict)), 0)
        self.boxes += [Polygon(c) for c in boxes_of(candidates[pick])]
        self.thin += [LineString(g) for g in legs_of(candidates[pick])]
        self.legs += [LineString(g) for g in legs_of(candidates[pick])]
        return pick


# ----------------------------------------------------------------------------- sheet layout
@dataclass
class Box:
    """A thing to lay out: ``w`` x ``h`` paper mm; ``where`` "column" (stacked downwards at the
    left: plan above side), "beside" (right of the previous box, tops aligned) or "table"
    (right of everything, else below it); ``x``, ``y`` its lower left corner once placed."""

    w: float
    h: float
    where: str
    x: float = 0.0
    y: float = 0.0
    key: object = field(default=None, compare=False)
    drop: float = 0.0       # from the box's top down to where a box beside it aligns its top


def scale_order() -> list[tuple[float, tuple]]:
    """(scale, sheet) in the order they are tried: 5:1 down to 1:20 on A4 then A3, then A2 to A0
    each from 5:1 down."""
    scales = [s for s in SCALES if s <= 5.0]
    return [(s, sh) for s in scales for sh in SHEETS[:2]] + \
        [(s, sh) for sh in SHEETS[2:] for s in scales]


def reserved(W: float, reserve: tuple[float, float]) -> tuple[float, float, float, float]:
    """The title block and its notes: (x0, y0, x1, y1) paper mm at the frame's lower right."""
    return (W - FRAME[2] - reserve[0], FRAME[1], W - FRAME[2], FRAME[1] + reserve[1])


def layout(boxes: list[Box], W: float, H: float, reserve: tuple[float, float]) -> bool:
    """Place ``boxes`` on a W x H sheet (set their x, y), top left first; True when all lie
    inside the frame (inset by INSET) and clear of the title block and notes."""
    xl, yb = FRAME[0] + INSET, FRAME[1] + INSET
    xr, yt = W - FRAME[2] - INSET, H - FRAME[3] - INSET
    y = yt
    right = xl
    prev = None
    for b in boxes:
        if b.where == "column":
            b.x, b.y = xl, y - b.h
            y = b.y - GAP
        elif b.where == "beside":
            b.x = (prev.x + prev.w if prev is not None else xl) + GAP
            b.y = (prev.y + prev.h - prev.drop if prev is not None else yt) - b.h
        right = max(right, b.x + b.w)
        prev = b
    placed = [b for b in boxes if b.where != "table"]
    bottom = min((b.y for b in placed), default=yt)
    rx0, ry0, rx1, ry1 = reserved(W, reserve)
    for b in boxes:
        if b.where != "table":
            continue
        # right of the views, top aligned; else below them at the left
        b.x, b.y = right + GAP, yt - b.h
        if not _fits(b, xl, yb, xr, yt, (rx0, ry0, rx1, ry1)):
            b.x, b.y = xl, bottom - GAP - b.h
        right = max(right, b.x + b.w)
    return all(_fits(b, xl, yb, xr, yt, (rx0, ry0, rx1, ry1)) for b in boxes)


def _fits(b: Box, xl, yb, xr, yt, res) -> bool:
    if b.x < xl - 1e-9 or b.y < yb - 1e-9 or b.x + b.w > xr + 1e-9 or b.y + b.h > yt + 1e-9:
        return False
    rx0, ry0, rx1, ry1 = res
    return b.x + b.w <= rx0 or b.y >= ry1 or b.x >= rx1 or b.y + b.h <= ry0

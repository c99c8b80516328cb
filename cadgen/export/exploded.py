"""The exploded assembly view (``exploded.svg``, ``exploded.png``) with item balloons whose
numbers are the BOM's item numbers (``no`` in ``bom.json``: the rows in order, from 1).

The parts stand at the design's start pose, each lifted by ``EXPLODE_GAP`` mm per stack level
below it (levels: the distinct z of the parts' frames, bottom up), and the whole is projected
isometrically by build123d's ``project_to_viewport`` (hidden lines removed) and written by its
``ExportSVG``, one compound per layer (given a list, ExportSVG measures an optimal bounding box
per edge; for a compound, one). The PNG is the same edges drawn by matplotlib (Agg), sampled
by :class:`~cadgen.export.edge_points.EdgePoints` (the points build123d's ``Edge.positions``
gives, without its per-point overhead). One balloon per BOM item, on a leader from the first
instance's centre (the centre of its bounding box, measured once per part and united for the
whole view), pushed outward from the view's middle; the centre is projected by the view's own
``HLRAlgo_Projector``.

Knows: the explosion and balloon placement. May import the export stage's helpers
(:func:`cadgen.export.formats.matrix_to_location`, :mod:`cadgen.export.edge_points`) and the
ground floor; build123d, OCP and matplotlib lazily.
"""
from __future__ import annotations

import io
import math
from pathlib import Path

from ..fileio import atomic_write

__all__ = ["EXPLODE_GAP", "exploded_view"]

EXPLODE_GAP = 12.0      # mm per stack level
VIEW_DIR = (1.0, -1.0, 0.8)


def _projector(origin, look):
    """The ``HLRAlgo_Projector`` of ``project_to_viewport(origin, (0, 0, 1), look)``: the same
    camera frame, so its full transformation maps a model point to the view's 2-D frame (the
    very numbers the hidden-line projection of a point gives)."""
    from build123d import Vector
    from OCP.gp import gp_Ax1, gp_Ax2
    from OCP.HLRAlgo import HLRAlgo_Projector
    o = Vector(origin)
    ax = gp_Ax2()
    ax.SetAxis(gp_Ax1(o.to_pnt(), (o - Vector(look)).normalized().to_dir()))
    ax.SetYDirection(Vector(0, 0, 1).normalized().to_dir())
    return HLRAlgo_Projector(ax)


def _project_point(p, projector) -> tuple[float, float]:
    """A model point in the viewport's 2-D frame."""
    from OCP.gp import gp_Pnt
    q = gp_Pnt(*p)
    q.Transform(projector.FullTransformation())
    return q.X(), q.Y()


def _bounds(boxes):
    """(min, max) corners of the union of build123d bounding boxes (exact: a compound's
    optimal box is the union of its members' boxes)."""
    lo = tuple(min(getattr(b.min, a) for b in boxes) for a in "XYZ")
    hi = tuple(max(getattr(b.max, a) for b in boxes) for a in "XYZ")
    return lo, hi


def _polylines(edges) -> list[list[tuple[float, float]]]:
    """The edges for the PNG: lines by their two ends, other curves by 16 points at equal
    fractions of their length."""
    from .edge_points import EdgePoints
    lines = []
    for e in edges:
        ep = EdgePoints(e)
        n_pts = 2 if ep.is_line else 16
        lines.append(ep.xy([t / (n_pts - 1) for t in range(n_pts)]))
    return lines


def exploded_view(folder: Path, lay, shapes: dict, T0: dict, numbers: dict) -> list[str]:
    """Write ``exploded.svg`` and ``exploded.png`` into ``folder``.

    ``shapes`` {instance: Part in its own frame}; ``T0`` {instance: 4x4 pose};
    ``numbers`` {instance: BOM item number} (one balloon per number). Returns the file names."""
    from build123d import Circle, Compound, Edge, ExportSVG, LineType, Location, Unit
    from .formats import matrix_to_location
    levels = sorted({round(p.z, 6) for p in lay.parts.values()})
    moved, centres, boxes = [], {}, []
    for name, p in lay.parts.items():
        lift = levels.index(round(p.z, 6)) * EXPLODE_GAP
        part = shapes[name].moved(matrix_to_location(T0[name])).moved(Location((0, 0, lift)))
        moved.append(part)
        bb = part.bounding_box()
        boxes.append(bb)
        c = bb.center()
        centres[name] = (c.X, c.Y, c.Z)
    asm = Compound(moved)
    lo, hi = _bounds(boxes)
    mid = tuple((a + b) / 2 for a, b in zip(lo, hi))
    far = 10 * sum((b - a) * (b - a) for a, b in zip(lo, hi)) ** 0.5   # as Bnd_Box's diagonal
    origin = tuple(m + v * far for m, v in zip(mid, VIEW_DIR))
    look = mid
    vis, hid = asm.project_to_viewport(origin, (0, 0, 1), look)
    projector = _projector(origin, look)
    vis_c = Compound(list(vis))
    vb = vis_c.bounding_box()
    cx, cy = (vb.min.X + vb.max.X) / 2, (vb.min.Y + vb.max.Y) / 2
    size = max(vb.size.X, vb.size.Y)
    r_b = max(2.5, size / 60)
    balloons, leaders, labels = [], [], []
    seen = set()
    for name in lay.parts:
        n = numbers.get(name)
        if n is None or n in seen:
            continue
        seen.add(n)
        ax, ay = _project_point(centres[name], projector)
        dx, dy = ax - cx, ay - cy
        dl = math.hypot(dx, dy) or 1.0
        bx, by = ax + dx / dl * (0.18 * size + 4 * r_b), ay + dy / dl * (0.18 * size + 4 * r_b)
        leaders.append(Edge.make_line((ax, ay), (bx - dx / dl * r_b, by - dy / dl * r_b)))
        balloons.append(Circle(r_b).moved(Location((bx, by))).edges()[0])
        labels.append((bx, by, str(n)))
    exp = ExportSVG(unit=Unit.MM, margin=5)
    exp.add_layer("visible", line_weight=0.3)
    exp.add_layer("hidden", line_weight=0.1, line_type=LineType.ISO_DASH,
                  line_color=(0.6, 0.6, 0.6))
    exp.add_layer("balloons", line_weight=0.25)
    exp.add_shape(vis_c, layer="visible")
    if hid:
        exp.add_shape(Compound(list(hid)), layer="hidden")
    exp.add_shape(Compound(leaders + balloons), layer="balloons")
    sbuf = io.BytesIO()         # in memory: nothing is written outside the output folder
    exp.write(sbuf)
    svg = sbuf.getvalue().decode("utf-8")
    j = svg.rindex("</svg>")
    txt = "".join(f'  <text x="{x:.3f}" y="{-y + r_b * 0.35:.3f}" text-anchor="middle" '
                  f'font-family="Helvetica" font-size="{r_b:.3f}">{t}</text>\n' for x, y, t in labels)
    svg = svg[:j] + '  <g id="balloon-numbers">\n' + txt + "  </g>\n" + svg[j:]
    atomic_write(folder / "exploded.svg", svg)
    # ---- PNG: the same edges, drawn by matplotlib
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 10 * (vb.size.Y + 0.5 * size) / (vb.size.X + 0.5 * size)), dpi=100)
    ax_ = fig.add_axes([0, 0, 1, 1])
    ax_.set_aspect("equal")
    ax_.axis("off")
    from matplotlib.collections import LineCollection
    for edges, kw in ((hid, {"colors": "0.7", "linewidths": 0.4, "linestyles": (0, (4, 2))}),
                      (vis, {"colors": "black", "linewidths": 0.6}),
                      (leaders + balloons, {"colors": "black", "linewidths": 0.7})):
        lines = _polylines(edges)
        ax_.add_collection(LineCollection(lines, **kw))
    ax_.set_xlim(vb.min.X - 2 * r_b - 0.25 * size, vb.max.X + 2 * r_b + 0.25 * size)
    ax_.set_ylim(vb.min.Y - 2 * r_b - 0.25 * size, vb.max.Y + 2 * r_b + 0.25 * size)
    for x, y, t in labels:
        ax_.text(x, y, t, ha="center", va="center", fontsize=9)
    out = io.BytesIO()
    fig.savefig(out, format="png", metadata={"Software": None})
    atomic_write(folder / "exploded.png", out.getvalue())
    return ["exploded.svg", "exploded.png"]

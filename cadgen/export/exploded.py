"""The exploded assembly view (``exploded.svg``, ``exploded.png``) with item balloons whose
numbers are the BOM's item numbers (``no`` in ``bom.json``: the rows in order, from 1).

The parts stand at the design's start pose, each lifted by ``EXPLODE_GAP`` mm per stack level
below it (levels: the distinct z of the parts' frames, bottom up), and the whole is projected
isometrically by build123d's ``project_to_viewport`` (hidden lines removed) and written by its
``ExportSVG``; the PNG is the same edges drawn by matplotlib (Agg). One balloon per BOM item, on
a leader from the first instance's centre, pushed outward from the view's middle.

Knows: the explosion and balloon placement. May import the export stage's helpers
(:func:`cadgen.export.formats.matrix_to_location`) and the ground floor; build123d and
matplotlib lazily.
"""
from __future__ import annotations

import io
import math
from pathlib import Path

from ..fileio import atomic_write

__all__ = ["EXPLODE_GAP", "exploded_view"]

EXPLODE_GAP = 12.0      # mm per stack level
VIEW_DIR = (1.0, -1.0, 0.8)


def _project_point(p, origin, look):
    """A model point in the viewport's 2-D frame (the same projection as the view)."""
    from build123d import Edge
    e = Edge.make_line(p, (p[0] + 1e-3, p[1], p[2]))
    vis, hid = e.project_to_viewport(origin, (0, 0, 1), look)
    es = list(vis) + list(hid)
    v = es[0].position_at(0)
    return v.X, v.Y


def exploded_view(folder: Path, lay, shapes: dict, T0: dict, numbers: dict) -> list[str]:
    """Write ``exploded.svg`` and ``exploded.png`` into ``folder``.

    ``shapes`` {instance: Part in its own frame}; ``T0`` {instance: 4x4 pose};
    ``numbers`` {instance: BOM item number} (one balloon per number). Returns the file names."""
    from build123d import (Circle, Compound, Edge, ExportSVG, LineType, Location, PositionMode,
                           Unit)
    from .formats import matrix_to_location
    levels = sorted({round(p.z, 6) for p in lay.parts.values()})
    moved, centres = [], {}
    for name, p in lay.parts.items():
        lift = levels.index(round(p.z, 6)) * EXPLODE_GAP
        part = shapes[name].moved(matrix_to_location(T0[name])).moved(Location((0, 0, lift)))
        moved.append(part)
        c = part.bounding_box().center()
        centres[name] = (c.X, c.Y, c.Z)
    asm = Compound(moved)
    bb = asm.bounding_box()
    mid = bb.center()
    far = 10 * bb.diagonal
    origin = (mid.X + VIEW_DIR[0] * far, mid.Y + VIEW_DIR[1] * far, mid.Z + VIEW_DIR[2] * far)
    look = (mid.X, mid.Y, mid.Z)
    vis, hid = asm.project_to_viewport(origin, (0, 0, 1), look)
    vb = Compound(list(vis)).bounding_box()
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
        c = centres[name]
        ax, ay = _project_point(c, origin, look)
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
    exp.add_shape(list(vis), layer="visible")
    if hid:
        exp.add_shape(list(hid), layer="hidden")
    exp.add_shape(leaders + balloons, layer="balloons")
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
        lines = []
        for e in edges:
            n_pts = 2 if e.geom_type.name == "LINE" else 16
            lines.append([(p.X, p.Y) for p in e.positions([t / (n_pts - 1) for t in range(n_pts)],
                                                           position_mode=PositionMode.PARAMETER)])
        ax_.add_collection(LineCollection(lines, **kw))
    ax_.set_xlim(vb.min.X - 2 * r_b - 0.25 * size, vb.max.X + 2 * r_b + 0.25 * size)
    ax_.set_ylim(vb.min.Y - 2 * r_b - 0.25 * size, vb.max.Y + 2 * r_b + 0.25 * size)
    for x, y, t in labels:
        ax_.text(x, y, t, ha="center", va="center", fontsize=9)
    out = io.BytesIO()
    fig.savefig(out, format="png", metadata={"Software": None})
    atomic_write(folder / "exploded.png", out.getvalue())
    return ["exploded.svg", "exploded.png"]

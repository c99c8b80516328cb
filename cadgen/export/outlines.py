"""2-D cutting outlines of flat parts: DXF (layer CUT) and SVG, in millimetres, true arcs.

Knows: the Line/Arc loops of plates and spacers (from :mod:`cadgen.hardware.specs`) and the
bottom face of a flat gear. May import :mod:`cadgen.hardware.specs`, :mod:`cadgen.export.cache`,
the ground floor, and lazily ezdxf and build123d.
"""
from __future__ import annotations

import io
import math
import os
from pathlib import Path

from ..fileio import atomic_write
from ..hardware.specs import Arc, Line, PlateSpec, SpacerSpec
from .cache import tmp_name

__all__ = ["drawing_of", "write_dxf", "write_gear_drawing", "write_svg"]


def drawing_of(spec):
    """Loops of Line/Arc segments for a flat part, or None (not flat / not drawable here)."""
    if isinstance(spec, PlateSpec):
        loops = [spec.outline()]
        loops += [[Arc(h.x, h.y, h.d / 2, 0.0, 2 * math.pi)] for h in spec.holes]
        return loops
    if isinstance(spec, SpacerSpec):
        return [[Arc(0, 0, spec.outer_diameter / 2, 0.0, 2 * math.pi)],
                [Arc(0, 0, spec.inner_diameter / 2, 0.0, 2 * math.pi)]]
    return None


def write_dxf(path: Path, loops) -> None:
    import ezdxf
    doc = ezdxf.new("R2010", units=4)  # 4 = millimetres
    msp = doc.modelspace()
    for loop in loops:
        for s in loop:
            if isinstance(s, Line):
                msp.add_line(s.start, s.end, dxfattribs={"layer": "CUT"})
            elif abs(abs(s.sweep) - 2 * math.pi) < 1e-12:
                msp.add_circle((s.cx, s.cy), s.r, dxfattribs={"layer": "CUT"})
            else:
                a0, a1 = s.a0, s.a0 + s.sweep
                if s.sweep < 0:
                    a0, a1 = a1, a0
                msp.add_arc((s.cx, s.cy), s.r, math.degrees(a0), math.degrees(a1),
                            dxfattribs={"layer": "CUT"})
    buf = io.StringIO()
    doc.write(buf)
    atomic_write(path, buf.getvalue())


def write_svg(path: Path, loops) -> None:
    """SVG in millimetres with true arcs (y up: the group flips the SVG y axis)."""
    xs, ys = [], []
    for loop in loops:
        for s in loop:
            if isinstance(s, Line):
                xs += [s.x0, s.x1]
                ys += [s.y0, s.y1]
            else:
                xs += [s.cx - s.r, s.cx + s.r]
                ys += [s.cy - s.r, s.cy + s.r]
    pad = 1.0
    x0, x1, y0, y1 = min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad
    paths = []
    for loop in loops:
        d = []
        for k, s in enumerate(loop):
            if k == 0:
                d.append(f"M {s.start[0]:.6f} {s.start[1]:.6f}")
            if isinstance(s, Line):
                d.append(f"L {s.x1:.6f} {s.y1:.6f}")
            elif abs(abs(s.sweep) - 2 * math.pi) < 1e-12:
                m = s.at(s.a0 + math.pi)
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 0 1 {m[0]:.6f} {m[1]:.6f}")
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 0 1 {s.start[0]:.6f} {s.start[1]:.6f}")
            else:
                large = 1 if abs(s.sweep) > math.pi else 0
                sweep = 1 if s.sweep > 0 else 0
                d.append(f"A {s.r:.6f} {s.r:.6f} 0 {large} {sweep} {s.end[0]:.6f} {s.end[1]:.6f}")
        d.append("Z")
        paths.append(f'<path d="{" ".join(d)}"/>')
    w, h = x1 - x0, y1 - y0
    svg = (f'<?xml version="1.0" encoding="UTF-8"?>\n<svg xmlns="http://www.w3.org/2000/svg" '
           f'width="{w:.3f}mm" height="{h:.3f}mm" viewBox="{x0:.6f} {-y1:.6f} {w:.6f} {h:.6f}">\n'
           f'<g transform="scale(1,-1)" fill="none" stroke="black" stroke-width="0.1">\n'
           + "\n".join(paths) + "\n</g>\n</svg>\n")
    atomic_write(path, svg)


def write_gear_drawing(part, path_dxf: Path | None, path_svg: Path | None) -> None:
    """DXF/SVG of a flat gear (the planet) from its bottom face: involute splines, true arcs."""
    from build123d import Axis, ExportDXF, ExportSVG
    face = part.faces().sort_by(Axis.Z)[0]
    for exporter, path in ((ExportDXF, path_dxf), (ExportSVG, path_svg)):
        if path is None:
            continue
        exp = exporter()
        exp.add_shape(face)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = tmp_name(path)
        try:
            exp.write(str(tmp))
            os.replace(tmp, path)
        except BaseException:   # a full disk leaves no temporary behind
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise

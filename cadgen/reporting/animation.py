"""The mechanism's top view as a self-contained SVG animated with SMIL (``animation.svg``).

Knows the parts' 2-D outlines and their transforms over one motion cycle; imports numpy, the
hardware layout, :mod:`.data` (outlines, extents) and :mod:`.escape`.
"""
from __future__ import annotations

import math

import numpy as np

from .data import outlines_2d, planar_rigid, shapes_extent
from .escape import esc


def animation_svg(design, *, frames: int = 120, duration: float = 6.0) -> str:
    """The mechanism's top view as an SVG animated with SMIL: each part's outline moved by
    nested translate / rotate ``animateTransform`` taken from :func:`part_transforms` (a full
    turn when the crank turns fully, else forth and back over the interval)."""
    from ..hardware.layout import layout, part_transforms
    lay = layout(design)
    lo, hi = lay.sweep
    full = abs((hi - lo) - 2 * math.pi) < 1e-12
    if full:
        th = np.linspace(lo, lo + 2 * math.pi, frames + 1)
    else:
        f = np.linspace(lo, hi, frames // 2 + 1)
        th = np.concatenate([f, f[-2::-1]])
    T = part_transforms(design, th)
    shapes = outlines_2d(design, lay)
    path = design.mechanism().tracer_path(np.linspace(lo, hi, 721))
    allp = shapes_extent(shapes, T, 40)
    lo_, hi_ = allp.min(axis=0), allp.max(axis=0)
    pad = 0.06 * (hi_ - lo_).max()
    x0, y0 = lo_ - pad
    w, h = (hi_ - lo_) + 2 * pad
    dur = f"{duration:g}s"
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0:.3f} {-(y0 + h):.3f} {w:.3f} {h:.3f}" '
         f'width="{800}" height="{800 * h / w:.0f}">',
         f"<title>{esc(design.name)}: {esc(design.description)}</title>",
         f'<rect x="{x0:.3f}" y="{-(y0 + h):.3f}" width="{w:.3f}" height="{h:.3f}" fill="#ffffff"/>',
         '<g transform="scale(1,-1)" stroke="#39414b" stroke-width="0.4" stroke-linejoin="round">']
    ok = np.isfinite(path)
    o.append('<polyline fill="none" stroke="#d9480f" stroke-width="0.8" points="'
             + " ".join(f"{z.real:.3f},{z.imag:.3f}" for z in path[ok]) + '"/>')
    for p in sorted(shapes, key=lambda s: s["z"]):
        col = "#%02x%02x%02x" % tuple(int(round(c * 255)) for c in p["colour"])
        body = []
        if p.get("outline"):
            body.append(f'<polygon fill="{col}" fill-opacity="{0.25 if p["role"] == "base" else 0.75}" points="'
                        + " ".join(f"{x:.3f},{y:.3f}" for x, y in p["outline"]) + '"/>')
        for c in p.get("circles", []):
            if p.get("gear"):
                body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="{col}" '
                            f'fill-opacity="{0.2 if p["gear"] == "ring" else 0.6}"/>')
                if p["gear"] == "planet":
                    body.append(f'<line x1="0" y1="0" x2="{c[2]:.3f}" y2="0"/>')
            else:
                body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="{col}"/>')
        for hx, hy, hr in p.get("holes", []):
            body.append(f'<circle cx="{hx:g}" cy="{hy:g}" r="{hr:.3f}" fill="#ffffff"/>')
        M = T[p["name"]]
        x, y, a = planar_rigid(M)
        name = esc(p["name"])
        if not np.isfinite(x).all():
            x, y, a = (np.where(np.isfinite(v), v, np.nan) for v in (x, y, a))
            good = np.isfinite(x)
            if not good.any():
                continue
            idx = np.arange(len(x))
            x, y, a = (np.interp(idx, idx[good], v[good]) for v in (x, y, a))
        ad = np.degrees(np.unwrap(a))
        moving = np.ptp(x) > 1e-9 or np.ptp(y) > 1e-9 or np.ptp(ad) > 1e-9
        if not moving:
            o.append(f'<g id="{name}" transform="translate({x[0]:.4f} {y[0]:.4f}) rotate({ad[0]:.4f})">'
                     + "".join(body) + "</g>")
            continue
        tv = ";".join(f"{u:.4f} {v:.4f}" for u, v in zip(x, y))
        rv = ";".join(f"{v:.3f}" for v in ad)
        o.append(f'<g id="{name}"><animateTransform attributeName="transform" type="translate" '
                 f'values="{tv}" dur="{dur}" repeatCount="indefinite"/><g>'
                 f'<animateTransform attributeName="transform" type="rotate" values="{rv}" dur="{dur}" '
                 f'repeatCount="indefinite"/>' + "".join(body) + "</g></g>")
    o.append("</g></svg>\n")
    return "".join(o)


"""The mechanism's top view as a self-contained SVG animated with SMIL (``animation.svg``).

Knows the parts' 2-D outlines (gears with their involute teeth) and their transforms over one
motion cycle, the picture's title band, the crank angle shown frame by frame and the scale
bar; imports numpy, the hardware layout, :mod:`.data` (outlines, extents) and :mod:`.escape`.
"""
from __future__ import annotations

import math

import numpy as np

from .data import outlines_2d, planar_rigid, shapes_extent
from .escape import esc


#: the picture's width (px) and the height of its title band and of its foot (scale bar)
WIDTH_PX = 800
HEAD_PX = 58
FOOT_PX = 40


def nice_length(target: float) -> float:
    """The largest 1, 2 or 5 times a power of ten not above ``target`` (> 0)."""
    e = 10 ** math.floor(math.log10(target))
    return max(m * e for m in (1, 2, 5) if m * e <= target * (1 + 1e-12))


def _shape_body(p: dict, col: str) -> list:
    body = []
    op = 0.25 if p["role"] == "base" else 0.75
    if p.get("gear"):
        op = 0.3 if p["gear"] == "ring" else 0.6
    if p.get("outline"):
        d = "M" + " L".join(f"{x:.3f},{y:.3f}" for x, y in p["outline"]) + " Z"
        if p.get("inner"):
            d += " M" + " L".join(f"{x:.3f},{y:.3f}" for x, y in p["inner"]) + " Z"
        body.append(f'<path fill="{col}" fill-opacity="{op}" fill-rule="evenodd" d="{d}"/>')
    for c in p.get("circles", []):
        if p.get("gear"):     # the pitch circle, dashed, and on the planet a radius to see it turn
            body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="none" '
                        f'stroke-dasharray="2 1.5" stroke-width="0.3"/>')
            if p["gear"] == "planet":
                body.append(f'<line x1="0" y1="0" x2="{c[2]:.3f}" y2="0"/>')
        else:
            body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="{col}"/>')
    for hx, hy, hr in p.get("holes", []):
        body.append(f'<circle cx="{hx:g}" cy="{hy:g}" r="{hr:.3f}" fill="#ffffff"/>')
    return body


def _discrete_text(texts: list, dur: str, x: float, y: float, cls: str) -> list:
    """One text per animation frame, each visible only during its frame (SMIL ``set`` of
    visibility by a discrete ``animate``): frame k of M shows over [k - 1/2, k + 1/2] / (M - 1)
    of the cycle, when the parts' linear interpolation is nearest that frame's pose."""
    M = len(texts)
    o = []
    for k, t in enumerate(texts):
        a = max(0.0, (k - 0.5) / (M - 1))
        b = min(1.0, (k + 0.5) / (M - 1))
        if k == 0:
            vals, times = "visible;hidden", f"0;{b:.6f}"
        elif k == M - 1:
            vals, times = "hidden;visible", f"0;{a:.6f}"
        else:
            vals, times = "hidden;visible;hidden", f"0;{a:.6f};{b:.6f}"
        o.append(f'<text class="{cls}" x="{x:.1f}" y="{y:.1f}" text-anchor="end" visibility="hidden" '
                 f'data-frame="{k}">'
                 f'{esc(t)}<animate attributeName="visibility" values="{vals}" keyTimes="{times}" '
                 f'calcMode="discrete" dur="{dur}" repeatCount="indefinite"/></text>')
    return o


def animation_svg(design, *, frames: int = 120, duration: float = 6.0) -> str:
    """The mechanism's top view as an SVG animated with SMIL: each part's outline (gears with
    their involute teeth) moved by nested translate / rotate ``animateTransform`` taken from
    :func:`part_transforms` (a full turn when the crank turns fully, else forth and back over
    the interval); a title band (name, description, kind), the crank angle of the shown pose
    and a scale bar in millimetres."""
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
    W = WIDTH_PX
    Hm = W * h / w                       # the mechanism's height in px
    H = HEAD_PX + Hm + FOOT_PX
    mm = W / w                           # px per mm
    dur = f"{duration:g}s"
    deg = np.degrees(th)
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H:.1f}" width="{W}" height="{H:.0f}" '
         f'font-family="system-ui, sans-serif">',
         f"<title>{esc(design.name)}: {esc(design.description)}</title>",
         '<style>.t{font-size:20px;font-weight:600;fill:#1d232b}.s{font-size:13px;fill:#66707c}'
         '.a{font-size:16px;font-weight:600;fill:#1d232b;font-variant-numeric:tabular-nums}'
         '.b{font-size:12px;fill:#39414b}</style>',
         f'<rect x="0" y="0" width="{W}" height="{H:.1f}" fill="#ffffff"/>',
         f'<text class="t" id="title" x="12" y="26">{esc(design.name)}</text>',
         f'<text class="s" id="subtitle" x="12" y="46">{esc(_subtitle(design, lo, hi, full))}</text>',
         f'<svg x="0" y="{HEAD_PX}" width="{W}" height="{Hm:.1f}" viewBox="{x0:.3f} {-(y0 + h):.3f} '
         f'{w:.3f} {h:.3f}">',
         '<g transform="scale(1,-1)" stroke="#39414b" stroke-width="0.4" stroke-linejoin="round">']
    ok = np.isfinite(path)
    o.append('<polyline fill="none" stroke="#d9480f" stroke-width="0.8" points="'
             + " ".join(f"{z.real:.3f},{z.imag:.3f}" for z in path[ok]) + '"/>')
    for p in sorted(shapes, key=lambda s: s["z"]):
        col = "#%02x%02x%02x" % tuple(int(round(c * 255)) for c in p["colour"])
        body = _shape_body(p, col)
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
    o.append("</g></svg>")
    # the crank angle of the pose shown, one text per frame
    o.append('<g id="crank-angle">')
    o += _discrete_text([f"crank {v % 360.0:.1f}\u00b0" for v in deg], dur, W - 12, 26, "a")
    o.append("</g>")
    # scale bar: a round length near a fifth of the picture's width
    L = nice_length(0.2 * w)
    yb = HEAD_PX + Hm + 18
    xb, Lp = 16.0, L * mm
    o.append(f'<g id="scale-bar" data-mm="{L:g}" data-px="{Lp:.3f}" stroke="#39414b" stroke-width="1.5">'
             f'<line x1="{xb:.1f}" y1="{yb:.1f}" x2="{xb + Lp:.3f}" y2="{yb:.1f}"/>'
             f'<line x1="{xb:.1f}" y1="{yb - 5:.1f}" x2="{xb:.1f}" y2="{yb + 5:.1f}"/>'
             f'<line x1="{xb + Lp / 2:.3f}" y1="{yb - 3:.1f}" x2="{xb + Lp / 2:.3f}" y2="{yb + 3:.1f}"/>'
             f'<line x1="{xb + Lp:.3f}" y1="{yb - 5:.1f}" x2="{xb + Lp:.3f}" y2="{yb + 5:.1f}"/>'
             f'<text class="b" stroke="none" x="{xb + Lp + 8:.3f}" y="{yb + 4:.1f}">{L:g} mm</text></g>')
    o.append("</svg>\n")
    return "".join(o)


def _subtitle(design, lo: float, hi: float, full: bool) -> str:
    kind = "Cardan gear pair" if design.kind == "cardan" else "four-bar"
    turn = "full crank turn" if full else f"crank {math.degrees(lo):g}..{math.degrees(hi):g}\u00b0 and back"
    desc = design.description.strip().splitlines()[0] if design.description.strip() else ""
    if len(desc) > 40:
        desc = desc[:39] + "\u2026"
    return " \u00b7 ".join(x for x in (kind, turn, f"working interval {design.motion.start_deg:g}.."
                                     f"{design.motion.end_deg:g}\u00b0", desc) if x)

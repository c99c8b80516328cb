"""Line charts as plain SVG text (no plotting library): :func:`chart_svg` draws stacked panels,
each with curves, dashed horizontal limit lines, a legend, axes with round ticks and a title.

``check.svg`` is drawn with it (:func:`cadgen.validation.outputs.write_svg`): importing and running
matplotlib cost more than the rest of a check's outputs together. Knows numbers and SVG only; may
import numpy. Sizes in px; the data in whatever unit the caller labels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from xml.sax.saxutils import escape

import numpy as np

__all__ = ["Panel", "chart_svg", "nice_ticks"]

WIDTH = 800          # px
PANEL_HEIGHT = 300   # px per panel
MARGIN = {"left": 70, "right": 20, "top": 34, "bottom": 46}
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c")
LIMIT_COLOUR = "#d62728"


@dataclass
class Panel:
    """One panel: ``curves`` as (label, y values) over the chart's shared x values, ``limits`` as
    (label or "", y) dashed horizontal lines, axis labels and an optional title."""

    curves: list
    limits: list = field(default_factory=list)
    xlabel: str = ""
    ylabel: str = ""
    title: str = ""


def nice_ticks(lo: float, hi: float, n: int = 6) -> list[float]:
    """About ``n`` round tick values (1, 2 or 5 times a power of ten apart) within [lo, hi]."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return []
    if hi <= lo:
        lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    raw = (hi - lo) / max(n - 1, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    ticks = []
    k = 0
    while first + k * step <= hi + 1e-9 * step:
        ticks.append(round(first + k * step, 12))
        k += 1
    return ticks


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def _range(values: list[np.ndarray], extra: list[float]) -> tuple[float, float]:
    finite = [np.asarray(v, float)[np.isfinite(v)] for v in values]
    pts = np.concatenate(finite + [np.asarray([x for x in extra if math.isfinite(x)], float)])
    if pts.size == 0:
        return 0.0, 1.0
    lo, hi = float(pts.min()), float(pts.max())
    pad = 0.05 * (hi - lo) if hi > lo else 0.5 * max(abs(lo), 1.0)
    return lo - pad, hi + pad


def _polylines(xs: np.ndarray, ys: np.ndarray) -> list[str]:
    """``points`` attributes of the runs of finite values (a gap where a value is not finite)."""
    runs, cur = [], []
    for x, y in zip(xs, ys):
        if math.isfinite(x) and math.isfinite(y):
            cur.append(f"{x:.2f},{y:.2f}")
        elif cur:
            runs.append(" ".join(cur))
            cur = []
    if cur:
        runs.append(" ".join(cur))
    return runs


def _panel(out: list[str], p: Panel, x: np.ndarray, top: float) -> None:
    left, right = MARGIN["left"], WIDTH - MARGIN["right"]
    y0, y1 = top + MARGIN["top"], top + PANEL_HEIGHT - MARGIN["bottom"]
    xlo, xhi = (float(x.min()), float(x.max())) if len(x) else (0.0, 1.0)
    if xhi <= xlo:
        xlo, xhi = xlo - 0.5, xhi + 0.5
    ylo, yhi = _range([c[1] for c in p.curves], [v for _, v in p.limits])

    def sx(v):
        return left + (np.asarray(v, float) - xlo) / (xhi - xlo) * (right - left)

    def sy(v):
        return y1 - (np.asarray(v, float) - ylo) / (yhi - ylo) * (y1 - y0)

    if p.title:
        out.append(f'<text x="{(left + right) / 2:.1f}" y="{top + 20:.1f}" text-anchor="middle" '
                   f'font-size="14">{escape(p.title)}</text>')
    out.append(f'<rect x="{left}" y="{y0:.1f}" width="{right - left}" height="{y1 - y0:.1f}" '
               'fill="none" stroke="#000" stroke-width="0.8"/>')
    for t in nice_ticks(xlo, xhi, 9):
        if xlo <= t <= xhi:
            X = float(sx(t))
            out.append(f'<line x1="{X:.2f}" y1="{y1:.1f}" x2="{X:.2f}" y2="{y1 + 4:.1f}" stroke="#000"/>'
                       f'<text x="{X:.2f}" y="{y1 + 17:.1f}" text-anchor="middle">{_fmt(t)}</text>')
    for t in nice_ticks(ylo, yhi, 6):
        if ylo <= t <= yhi:
            Y = float(sy(t))
            out.append(f'<line x1="{left - 4}" y1="{Y:.2f}" x2="{left}" y2="{Y:.2f}" stroke="#000"/>'
                       f'<text x="{left - 7}" y="{Y + 4:.2f}" text-anchor="end">{_fmt(t)}</text>')
    if p.xlabel:
        out.append(f'<text x="{(left + right) / 2:.1f}" y="{y1 + 36:.1f}" text-anchor="middle">'
                   f'{escape(p.xlabel)}</text>')
    if p.ylabel:
        out.append(f'<text x="16" y="{(y0 + y1) / 2:.1f}" text-anchor="middle" '
                   f'transform="rotate(-90 16 {(y0 + y1) / 2:.1f})">{escape(p.ylabel)}</text>')
    legend = []
    for k, (label, ys) in enumerate(p.curves):
        colour = COLOURS[k % len(COLOURS)]
        for pts in _polylines(sx(x), sy(ys)):
            out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1"/>')
        legend.append((label, colour, ""))
    for label, v in p.limits:
        if math.isfinite(v):
            Y = float(sy(v))
            out.append(f'<line x1="{left}" y1="{Y:.2f}" x2="{right}" y2="{Y:.2f}" '
                       f'stroke="{LIMIT_COLOUR}" stroke-width="0.8" stroke-dasharray="5,3"/>')
        if label:
            legend.append((label, LIMIT_COLOUR, "5,3"))
    if legend:
        out.append(f'<rect x="{right - 236}" y="{y0 + 3:.1f}" width="232" height="{15 * len(legend) + 4}" '
                   'fill="#fff" fill-opacity="0.8" stroke="#ccc" stroke-width="0.5"/>')
    for k, (label, colour, dash) in enumerate(legend):
        Y = y0 + 14 + 15 * k
        style = f' stroke-dasharray="{dash}"' if dash else ""
        out.append(f'<line x1="{right - 230}" y1="{Y - 4:.1f}" x2="{right - 205}" y2="{Y - 4:.1f}" '
                   f'stroke="{colour}"{style}/>'
                   f'<text x="{right - 198}" y="{Y:.1f}" font-size="11">{escape(label)}</text>')


def chart_svg(x, panels: list[Panel]) -> str:
    """An SVG document of ``panels`` stacked top to bottom, all over the x values ``x``."""
    xs = np.asarray(x, float)
    height = PANEL_HEIGHT * len(panels)
    out = ['<?xml version="1.0" encoding="utf-8" standalone="no"?>',
           f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}px" height="{height}px" '
           f'viewBox="0 0 {WIDTH} {height}" font-family="DejaVu Sans, sans-serif" font-size="12">',
           f'<rect width="{WIDTH}" height="{height}" fill="#fff"/>']
    for k, p in enumerate(panels):
        _panel(out, p, xs, k * PANEL_HEIGHT)
    out.append("</svg>")
    return "\n".join(out) + "\n"

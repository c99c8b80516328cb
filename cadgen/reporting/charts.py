"""Static SVG line charts with a cursor the page's slider moves (:class:`Chart`, its ticks).

Knows plot geometry only (no design, no linkage); imports numpy and :mod:`.escape`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .escape import esc


def nice_ticks(lo: float, hi: float, n: int = 5) -> list:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    t0 = math.ceil(lo / step - 1e-9) * step
    out = []
    x = t0
    while x <= hi + 1e-9 * step:
        out.append(round(x, 10))
        x += step
    return out


def fmt_tick(v: float) -> str:
    return f"{v:.6g}"


def fmt_log_tick(e: float) -> str:
    """The label of a log-axis tick at exponent ``e``: plain up to 10 000, else ``2e5`` style."""
    v = 10 ** e
    if 1e-3 <= v <= 1e4:
        return f"{v:.6g}"
    k = math.floor(e + 1e-9)
    m = round(10 ** (e - k))
    return f"{m}e{k}" if m != 1 else f"1e{k}"


def log_ticks(lo: float, hi: float) -> list:
    """Ticks of a log10 axis spanning 10**lo .. 10**hi: the decades (with 2 and 5 when the
    axis spans fewer than three decades), as exponents."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    mult = (1, 2, 5) if hi - lo < 3 else (1,)
    out = []
    for e in range(math.floor(lo), math.ceil(hi) + 1):
        for m in mult:
            t = e + math.log10(m)
            if lo - 1e-9 <= t <= hi + 1e-9:
                out.append(t)
    return out


@dataclass
class Chart:
    """A line chart as SVG with a slider cursor (the page's script moves ``.cursor``)."""

    cid: str
    title: str
    xlabel: str
    ylabel: str
    xrange: tuple
    series: list = field(default_factory=list)      # (x, y, css class, label)
    hlines: list = field(default_factory=list)      # (y, css class, label)
    xbands: list = field(default_factory=list)      # (x0, x1, css class)
    ybands: list = field(default_factory=list)      # (y0, y1, css class)
    cursor: str = "angle"                           # angle | zone | none
    ylim: tuple | None = None                       # fixed y range (curves clipped)
    ylog: bool = False                              # log10 y axis (values <= 0 not drawn)
    xmarks: list = field(default_factory=list)      # (x, text, css class): a note at the top edge
    caption: str = ""
    W: int = 460
    H: int = 215

    def _tf(self, y):
        """Data value(s) -> plotted value(s): log10 on a log axis (nan where y <= 0)."""
        a = np.asarray(y, float)
        if self.ylog:
            with np.errstate(divide="ignore", invalid="ignore"):
                a = np.where(a > 0, np.log10(np.where(a > 0, a, 1.0)), np.nan)
        return a

    def svg(self) -> str:
        ml, mr, mt, mb = 62, 14, 26, 40
        W, H = self.W, self.H
        x0, x1 = self.xrange
        tf = self._tf
        ys = [y for _, yy, _, _ in self.series for y in tf(yy) if np.isfinite(y)]
        ys += [float(tf(y)) for y, _, _ in self.hlines if y is not None and math.isfinite(tf(y))]
        ys += [float(tf(v)) for a, b, _ in self.ybands for v in (a, b)]
        if not ys:
            ys = [0.0, 1.0]
        y0, y1 = min(ys), max(ys)
        if self.ylim is not None:
            y0, y1 = (float(tf(v)) for v in self.ylim)
        if y1 - y0 < 1e-12 * max(1.0, abs(y0)):
            y0, y1 = y0 - 1.0, y1 + 1.0
        pad = 0.06 * (y1 - y0)
        y0, y1 = y0 - pad, y1 + pad
        px0, px1, py0, py1 = ml, W - mr, H - mb, mt

        def X(x):
            return px0 + (x - x0) / (x1 - x0) * (px1 - px0)

        def Y(y):
            return py0 + (y - y0) / (y1 - y0) * (py1 - py0)

        o = [f'<svg class="chart" id="{esc(self.cid)}" viewBox="0 0 {W} {H}" role="img" '
             f'data-cursor="{self.cursor}" data-x0="{float(x0)!r}" data-x1="{float(x1)!r}" data-px0="{px0}" '
             f'data-px1="{px1}" data-y0="{float(y0)!r}" data-y1="{float(y1)!r}" data-py0="{py0}" '
             f'data-py1="{py1}" data-ylog="{int(self.ylog)}">',
             f'<text class="ct" x="{ml}" y="16">{esc(self.title)}</text>',
             f'<clipPath id="{esc(self.cid)}-clip"><rect x="{px0}" y="{py1}" width="{px1 - px0}" '
             f'height="{py0 - py1}"/></clipPath>']
        for a, b, cls in self.xbands:
            a, b = max(a, x0), min(b, x1)
            if b > a:
                o.append(f'<rect class="{cls}" x="{X(a):.2f}" y="{py1}" width="{X(b) - X(a):.2f}" '
                         f'height="{py0 - py1}"/>')
        for a, b, cls in self.ybands:
            a, b = float(tf(a)), float(tf(b))
            o.append(f'<rect class="{cls}" x="{px0}" y="{Y(max(a, b)):.2f}" width="{px1 - px0}" '
                     f'height="{abs(Y(a) - Y(b)):.2f}"/>')
        for t in nice_ticks(x0, x1, 6):
            o.append(f'<line class="grid" x1="{X(t):.2f}" x2="{X(t):.2f}" y1="{py0}" y2="{py1}"/>'
                     f'<text class="tick" x="{X(t):.2f}" y="{py0 + 14}" text-anchor="middle">'
                     f'{fmt_tick(t)}</text>')
        for t in (log_ticks(y0, y1) if self.ylog else nice_ticks(y0, y1, 5)):
            lab = fmt_log_tick(t) if self.ylog else fmt_tick(t)
            o.append(f'<line class="grid" x1="{px0}" x2="{px1}" y1="{Y(t):.2f}" y2="{Y(t):.2f}"/>'
                     f'<text class="tick" x="{px0 - 5}" y="{Y(t) + 4:.2f}" text-anchor="end">'
                     f'{lab}</text>')
        o.append(f'<rect class="frame" x="{px0}" y="{py1}" width="{px1 - px0}" height="{py0 - py1}"/>')
        o.append(f'<g clip-path="url(#{esc(self.cid)}-clip)">')
        for y, cls, label in self.hlines:
            if y is None or not math.isfinite(tf(y)):
                continue
            y = float(tf(y))
            o.append(f'<line class="{cls}" x1="{px0}" x2="{px1}" y1="{Y(y):.2f}" y2="{Y(y):.2f}">'
                     f'<title>{esc(label)}</title></line>')
        for xx, yy, cls, label in self.series:
            xx, yy = np.asarray(xx, float), tf(yy)
            ok = np.isfinite(xx) & np.isfinite(yy)
            segs, cur = [], []
            for a, b, k in zip(xx, yy, ok):
                if k:
                    cur.append(f"{X(a):.2f},{Y(b):.2f}")
                elif cur:
                    segs.append(cur)
                    cur = []
            if cur:
                segs.append(cur)
            for s in segs:
                o.append(f'<polyline class="{cls}" points="{" ".join(s)}"><title>{esc(label)}</title>'
                         f'</polyline>')
        o.append('</g>')
        for xm, text, cls in self.xmarks:
            if x0 <= xm <= x1:
                o.append(f'<text class="xm {cls}" x="{X(xm):.2f}" y="{py1 + 11}" text-anchor="middle">'
                         f'{esc(text)}</text><line class="xm {cls}" x1="{X(xm):.2f}" x2="{X(xm):.2f}" '
                         f'y1="{py1 + 13}" y2="{py1 + 19}"/>')
        if self.cursor == "angle":
            o.append(f'<line class="cursor" x1="{px0}" x2="{px0}" y1="{py0}" y2="{py1}"/>')
        elif self.cursor == "zone":
            o.append('<circle class="cursor-pt" r="4" cx="-10" cy="-10"/>')
        o.append(f'<text class="axl" x="{(px0 + px1) / 2}" y="{H - 6}" text-anchor="middle">'
                 f'{esc(self.xlabel)}</text>')
        o.append(f'<text class="axl" transform="translate(14 {(py0 + py1) / 2}) rotate(-90)" '
                 f'text-anchor="middle">{esc(self.ylabel)}</text>')
        labels = [(cls, lab) for _, _, cls, lab in self.series if lab] + \
                 [(cls, lab) for _, cls, lab in self.hlines if lab]
        o.append('</svg>')
        leg = "".join(f'<span class="lg"><i class="sw {cls}"></i>{esc(lab)}</span>' for cls, lab in labels)
        if self.caption:
            leg += f'<span class="cap">{esc(self.caption)}</span>'
        return f'<figure class="chartbox">{"".join(o)}<figcaption>{leg}</figcaption></figure>'

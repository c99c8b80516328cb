"""Drawings a shop can read: on every sheet of every shipped design no two texts overlap, no
text lies over the part's visible lines, and every text and visible line stays inside the frame.

Everything is read back from the written SVG, not from the placement code:

* a text's box: the SVG ``<text>`` element's position, anchor, rotation and font size; its width
  is the advance width of the string in Helvetica, the font the PDF draws it in (the standard
  Type 1 metrics, read through ReportLab's ``stringWidth``; an SVG viewer that substitutes Arial
  or Liberation Sans uses the same widths), plus 0.15 em at each end; its height runs from
  0.25 em below the baseline (Helvetica's descender is 0.207 em) to 0.8 em above it (cap and
  ascender height 0.718 em, accents on capitals such as Ø reach 0.77 em);
* the visible lines: every ``line``, ``circle`` and ``path`` of the sheet's ``visible`` group,
  paths sampled every 0.2 mm (svgpathtools), as shapely line strings;
* a text "lies over" a line when its box and the line intersect (shapely), so a text sitting
  inside a plate's outline but clear of its edges and holes is allowed.
"""
import math
import re
from pathlib import Path

import pytest

pytest.importorskip("build123d")

from _builds import BY_NAME, built

TEXT_RE = re.compile(r'<text transform="translate\(([-\d.]+),([-\d.]+)\) rotate\(([-\d.]+)\)" '
                     r'text-anchor="(\w+)" font-family="Helvetica" font-size="([\d.]+)"[^>]*>'
                     r'([^<]*)</text>')


def _unesc(t: str) -> str:
    return t.replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")


def text_boxes(svg: str) -> list:
    """[(text, shapely polygon in paper mm, y up)] of every text element of the sheet."""
    from reportlab.pdfbase.pdfmetrics import stringWidth
    from shapely.geometry import Polygon
    out = []
    for tx, ty, rot, anchor, size, raw in TEXT_RE.findall(svg):
        t = _unesc(raw)
        z = float(size)
        w = stringWidth(t, "Helvetica", z)
        x0 = {"start": 0.0, "middle": -w / 2, "end": -w}[anchor] - 0.15 * z
        x1 = x0 + w + 0.3 * z
        y0, y1 = -0.25 * z, 0.8 * z
        a = math.radians(-float(rot))          # SVG rotates clockwise in its y-down frame
        ca, sa = math.cos(a), math.sin(a)
        px, py = float(tx), -float(ty)
        corners = [(px + ca * u - sa * v, py + sa * u + ca * v)
                   for u, v in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
        out.append((t, Polygon(corners)))
    return out


def visible_lines(svg: str) -> list:
    """shapely line strings (paper mm, y up) of the sheet's visible lines."""
    from shapely.geometry import LineString
    from svgpathtools import parse_path
    i = svg.index('id="visible"')
    group = svg[i:svg.index("</g>", i)]
    out = []
    for x1, y1, x2, y2 in re.findall(r'<line x1="([-\d.e]+)" y1="([-\d.e]+)" '
                                     r'x2="([-\d.e]+)" y2="([-\d.e]+)"', group):
        out.append(LineString([(float(x1), float(y1)), (float(x2), float(y2))]))
    for cx, cy, r in re.findall(r'<circle cx="([-\d.e]+)" cy="([-\d.e]+)" r="([-\d.e]+)"', group):
        cx, cy, r = float(cx), float(cy), float(r)
        n = max(24, int(2 * math.pi * r / 0.2))
        out.append(LineString([(cx + r * math.cos(2 * math.pi * k / n),
                                cy + r * math.sin(2 * math.pi * k / n)) for k in range(n + 1)]))
    for d in re.findall(r'<path d="([^"]+)"', group):
        p = parse_path(d)
        n = max(8, int(p.length() / 0.2))
        pts = [p.point(k / n) for k in range(n + 1)]
        out.append(LineString([(z.real, z.imag) for z in pts]))
    return out


def frame_box(svg: str):
    """The drawing frame (the inner border, paper mm) from the sheet's size: 20 mm at the
    left (filing margin), 10 mm elsewhere (ISO 5457)."""
    from shapely.geometry import box
    m = re.search(r'<svg width="([\d.]+)mm" height="([\d.]+)mm"', svg)
    W, H = round(float(m.group(1))), round(float(m.group(2)))
    return box(20.0, 10.0, W - 10.0, H - 10.0)


def problems(svg: str) -> list[str]:
    """What makes the sheet hard to read: texts over texts, texts over visible lines, texts or
    visible lines outside the frame."""
    from shapely.strtree import STRtree
    texts = text_boxes(svg)
    lines = visible_lines(svg)
    frame = frame_box(svg)
    out = []
    for i, (t, b) in enumerate(texts):
        if not frame.contains(b):
            out.append(f"outside the frame: {t!r}")
        for u, c in texts[i + 1:]:
            if b.intersects(c):
                out.append(f"text over text: {t!r} / {u!r}")
    if not all(frame.contains(ln) for ln in lines):
        out.append("a visible line outside the frame")
    tree = STRtree(lines)
    for t, b in texts:
        hits = [j for j in tree.query(b) if lines[j].intersects(b)]
        if hits:
            out.append(f"text over the part's lines: {t!r}")
    return out


def test_the_checker_sees_an_overlap():
    """The checker itself: two texts drawn over each other and a text across a line are found,
    a text beside the line is not."""
    head = ('<svg width="297mm" height="210mm"><g id="visible"><line x1="50" y1="50" x2="150" '
            'y2="50" /></g><g id="texts">')
    t = ('<text transform="translate({x},{y}) rotate(0.0000)" text-anchor="start" '
         'font-family="Helvetica" font-size="3" fill="black">{s}</text>')
    over = head + t.format(x=60, y=-49, s="Ø4 H7") + t.format(x=62, y=-49.5, s="40.00") + "</g></svg>"
    got = problems(over)
    assert any("text over text" in p for p in got)
    assert any("lines" in p for p in got)
    clear = head + t.format(x=60, y=-52, s="Ø4 H7") + t.format(x=90, y=-52, s="40.00") + "</g></svg>"
    assert problems(clear) == []


@pytest.mark.parametrize("stem", sorted(BY_NAME))
def test_no_text_overlaps_on_any_drawing(stem):
    d, res, out = built(stem)
    folder = Path(out) / d.name / "drawings"
    bad = {}
    for svg in sorted(folder.glob("*.svg")):
        got = problems(svg.read_text(encoding="utf-8"))
        if got:
            bad[svg.stem] = got
    assert not bad, bad

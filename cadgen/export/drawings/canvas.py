"""One view of a drawing while it is composed: its lines in model millimetres, its dimensions
(build123d's ``ExtensionLine``), its texts and the labels whose place is still to be chosen;
then scaled and moved onto the :class:`Sheet`.

Dimension lines are build123d's ``ExtensionLine`` (one ``Draft`` per scale) with a blank
build123d label and the label as an SVG text: build123d's glyph labels cost 0.4-0.7 s per
dimension (label search by booleans on glyph faces), the blank one about 40 ms (measured in
docs/shop-outputs.md). They are made when the view is placed, so a view composed at a scale the
sheet then does not take costs no dimension objects.

Labels (a dimension's value, a hole's callout on its leader, a hole's letter) get candidate
places in order of preference; :meth:`View.resolve` takes for each the first that lies clear of
the view's visible and hidden lines and of the texts placed before it
(:class:`cadgen.export.drawings.placement.Resolver`).

Knows: how a view is drawn and labelled. May import the placement module; build123d lazily.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .placement import SMALL, TEXT, Resolver, edge_points, text_box, text_width

__all__ = ["ARROW", "Sheet", "View"]

ARROW = 2.5         # paper mm: arrowhead length
_DRAFTS: dict = {}


def _draft(s: float):
    """build123d's ``Draft`` for dimensions at scale ``s`` (model mm; one per scale, reused):
    arrows 2.5 mm, lines 0.18 mm, extension gap 1.5 mm on paper, straight arrowheads, and a
    blank label (font and padding unused)."""
    if s not in _DRAFTS:
        from build123d import Draft, HeadType
        _DRAFTS[s] = Draft(font_size=TEXT / s, arrow_length=ARROW / s, line_width=0.18 / s,
                           extension_gap=1.5 / s, pad_around_text=0.0, display_units=False,
                           head_type=HeadType.STRAIGHT)
    return _DRAFTS[s]


@dataclass
class Sheet:
    """One drawing sheet: shapes per layer in paper mm, and what it states (for the tests)."""

    name: str
    width: float
    height: float
    scale: float
    layers: dict = field(default_factory=lambda: {"visible": [], "hidden": [], "dims": [],
                                                  "thin": [], "centre": [], "frame": [],
                                                  "page": []})
    texts: list = field(default_factory=list)     # (x, y, text, size, angle, anchor) paper mm
    meta: dict = field(default_factory=dict)


class View:
    """Shapes of one view in model mm (viewport frame), moved and scaled onto the sheet later.
    ``memo``: projections and sections of the part already computed (shared by the views of
    one part composed at several scales)."""

    def __init__(self, s: float, memo: dict | None = None):
        self.s = s
        self.memo = {} if memo is None else memo
        self.vis, self.hid, self.dims, self.thin, self.texts = [], [], [], [], []
        self.centre = []
        self.lines = []        # (p0, p1, offset vector) of the ExtensionLines, made by place()
        self.extent = []       # points the dimensions reach (model mm), for bounds()
        self.requests = []     # (kind, candidates): labels to place, see resolve()

    # ------------------------------------------------------------------------- lines
    def top_faces(self, shape):
        """Plan view of a prismatic part: the edges of its faces that look up (+z), which is
        what a view down the axis shows of a prism whose holes go through (no hidden lines)."""
        for f in shape.faces():
            try:
                n = f.normal_at()
            except Exception:     # pragma: no cover - a non-planar face
                continue
            if f.geom_type.name == "PLANE" and n.Z > 0.999:
                from build123d import Location
                dz = -f.center().Z      # onto the drawing plane z = 0
                self.vis += [e.moved(Location((0, 0, dz))) for e in f.edges()]

    def gear_side(self, d_tip: float, d_ref: float, z0: float, z1: float, step=None):
        """Side view of a spur gear as ISO 2203 draws it: the tip lines and the ends, and the
        reference (pitch) line as a chain line; ``step`` (r, z): a flange to radius r up to z."""
        from build123d import Edge
        rt, rr = d_tip / 2, d_ref / 2
        self.vis += [Edge.make_line((-rt, z0), (rt, z0)), Edge.make_line((-rt, z1), (rt, z1)),
                     Edge.make_line((-rt, z0), (-rt, z1)), Edge.make_line((rt, z0), (rt, z1))]
        if step is not None:
            r, zs = step
            self.vis += [Edge.make_line((-r, z0), (-r, zs)), Edge.make_line((r, z0), (r, zs)),
                         Edge.make_line((-r, zs), (-rt, zs)), Edge.make_line((rt, zs), (r, zs)),
                         Edge.make_line((-r, z0), (-rt, z0)), Edge.make_line((rt, z0), (r, z0))]
        self.centre += [Edge.make_line((-rr, z0 - 2 / self.s), (-rr, z1 + 2 / self.s)),
                        Edge.make_line((rr, z0 - 2 / self.s), (rr, z1 + 2 / self.s))]

    def centre_mark(self, x: float, y: float, r: float):
        """A hole's centre lines (ISO 128 long dash dot), 2 mm beyond its edge."""
        from build123d import Edge
        e = r + 2 / self.s
        self.centre += [Edge.make_line((x - e, y), (x + e, y)), Edge.make_line((x, y - e), (x, y + e))]

    def project(self, shape, origin, up):
        key = ("project", origin, up)
        if key not in self.memo:
            vis, hid = shape.project_to_viewport(origin, up, (0, 0, 0))
            self.memo[key] = (list(vis), list(hid))
        vis, hid = self.memo[key]
        self.vis += vis
        self.hid += hid

    def clear_offset(self, p0, p1, side: float, want: float) -> float:
        """A paper offset (> 0) on ``side`` (+1: left of p0 -> p1, -1: right) for a dimension
        line of p0-p1 (model) whose value lies clear of the part: ``want`` when the band from
        1 mm inside it to 5 mm outside it holds none of the view's lines over the line's length,
        else 6 mm beyond the farthest of them."""
        (x0, y0), (x1, y1) = p0, p1
        L = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / L, (y1 - y0) / L
        if getattr(self, "_pts", (None, -1))[1] != len(self.vis):     # the view's lines, sampled
            self._pts = ([p for e in self.vis for p in edge_points(e, 1.0, 0.5 / self.s)], len(self.vis))
        far, hit = 0.0, False
        for px, py in self._pts[0]:
            u = (px - x0) * ux + (py - y0) * uy
            if -1e-9 <= u <= L + 1e-9:
                d = side * ((px - x0) * -uy + (py - y0) * ux) * self.s
                far = max(far, d)
                hit = hit or want - 1.0 <= d <= want + 5.0
        return far + 6.0 if hit else want

    def leader(self, x0, y0, x1, y1):
        from build123d import Edge
        self.thin.append(Edge.make_line((x0, y0), (x1, y1)))

    def text(self, x, y, txt, size=SMALL):
        """A text at model (x, y), ``size`` paper mm (an SVG text: searchable in the PDF)."""
        self.texts.append((x, y, txt, size, 0.0, "start"))

    # ------------------------------------------------------------------------- labels
    def dim(self, p0, p1, offset_paper: float, label: str, at: float = 0.5):
        """An aligned dimension of p0-p1 (model), its line ``offset_paper`` mm to the left of
        p0 -> p1: build123d's ``ExtensionLine`` (extension lines 1.5 mm off the part and 1.5 mm
        beyond the dimension line, the dimension line with straight filled arrowheads, all as
        thin faces; arrows outside when the dimension is shorter than two arrows) and the label
        as an SVG text 1 mm above the line: at ``at`` along it (0..1), else elsewhere between
        the arrows, else (a steep line) horizontal beside its middle, else beyond an arrow on
        the line's extension, wherever it is first clear (:meth:`resolve`)."""
        s = self.s
        (x0, y0), (x1, y1) = p0, p1
        L = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / L, (y1 - y0) / L
        nx, ny = -uy, ux
        off = offset_paper / s
        self.lines.append((p0, p1, (nx * off, ny * off)))
        a0 = (x0 + nx * off, y0 + ny * off)
        a1 = (x1 + nx * off, y1 + ny * off)
        al = ARROW / s
        # the dimension's extent, from its construction (exact and repeatable: the bounding box
        # of build123d's fused faces wobbles in the 7th digit between processes)
        sg, over = (1.0 if off >= 0 else -1.0), 1.5 / s
        self.extent += [(a0[0] + nx * over * sg, a0[1] + ny * over * sg),
                        (a1[0] + nx * over * sg, a1[1] + ny * over * sg),
                        (a0[0] - ux * 2 * al, a0[1] - uy * 2 * al),
                        (a1[0] + ux * 2 * al, a1[1] + uy * 2 * al)]
        ang = math.degrees(math.atan2(uy, ux))
        if ang > 90.0 + 1e-9 or ang <= -90.0 + 1e-9:
            ang = ang - 180.0 if ang > 0 else ang + 180.0
        ca, sa = math.cos(math.radians(ang)), math.sin(math.radians(ang))
        w_label = text_width(label, TEXT) / s
        between = []
        for t in (at, 0.5, 0.3, 0.7, 0.2, 0.8, 0.1, 0.9):
            if w_label / 2 + 0.5 / s <= min(t, 1 - t) * L - al:
                between.append((a0[0] + (a1[0] - a0[0]) * t, a0[1] + (a1[1] - a0[1]) * t))
        beyond = []
        for k in (3, 6, 10, 16, 24):     # beyond the second arrow, then the first, further out
            far = k * al + w_label / 2
            beyond += [(a1[0] + ux * far, a1[1] + uy * far), (a0[0] - ux * far, a0[1] - uy * far)]

        def above(pts):
            return [[(mx - sa * 1.0 / s, my + ca * 1.0 / s, label, TEXT, ang, "middle")]
                    for mx, my in dict.fromkeys(pts)]
        flat = []
        if abs(ang) > 45.0:         # a steep line: the value horizontal beside its middle
            side = 1.0 if off >= 0 else -1.0
            mx = (a0[0] + a1[0]) / 2 + nx * side * 1.5 / s
            my = (a0[1] + a1[1]) / 2 + ny * side * 1.5 / s
            flat = [[(mx, my - 0.35 * TEXT / s, label, TEXT, 0.0, "start" if nx * side > 0 else "end")]]
        self.requests.append(("dim", above(between) + flat + above(beyond)))

    def callout(self, x: float, y: float, r: float, lines: list[str], a_pref: float):
        """A hole's callout: a leader from the hole's edge at an angle (``a_pref`` radians, or
        turned from it in 20 degree steps), 7 to 35 mm long, a 3 mm shoulder, and the text
        beside it (more ``lines`` under the first); tried in the order of a cost that counts a
        20 degree turn like an 8 mm longer leader (so a callout reaches past a boss before it
        turns round)."""
        s = self.s
        cands = []
        tries = sorted(((k, lead) for k in range(19) for lead in (7.0, 12.0, 18.0, 25.0, 35.0)),
                       key=lambda kl: ((kl[0] + 1) // 2 + (kl[1] - 7.0) / 8.0, kl[0], kl[1]))
        for k, lead in tries:
            da = math.radians(20.0 * ((k + 1) // 2) * (1 if k % 2 else -1))
            a = a_pref + da
            ex, ey = x + r * math.cos(a), y + r * math.sin(a)
            px, py = ex + lead / s * math.cos(a), ey + lead / s * math.sin(a)
            right = math.cos(a) >= 0
            qx = px + (3.0 if right else -3.0) / s
            tx = qx + (0.8 if right else -0.8) / s
            texts = [(tx, py - (0.9 + 3.2 * i) / s, t, SMALL, 0.0, "start" if right else "end")
                     for i, t in enumerate(lines)]
            cands.append((texts, [((ex, ey), (px, py)), ((px, py), (qx, py))]))
        self.requests.append(("callout", cands))

    def hole_letter(self, x: float, y: float, r: float, letter: str):
        """A hole's letter (hole table) beside its edge, diagonally first (clear of the centre
        lines), closest first."""
        s = self.s
        cands = []
        for gap in (1.0, 2.5, 4.5):
            for deg in (45, 135, -45, -135, 90, -90, 0, 180):
                a = math.radians(deg)
                d = r + (gap + TEXT * 0.6) / s
                cx, cy = x + d * math.cos(a), y + d * math.sin(a)
                cands.append([(cx, cy - 0.35 * TEXT / s, letter, TEXT, 0.0, "middle")])
        self.requests.append(("letter", cands))

    def resolve(self):
        """Give every label its place: the first candidate clear of the view's lines, of the
        dimension, extension and leader lines, and of the texts already placed (fixed texts
        first, then dimension values, callouts, letters in the order they were asked for)."""
        s = self.s
        if not self.requests:
            return
        polys = [edge_points(e, s) for e in self.vis + self.hid]
        thin = []
        for (x0, y0), (x1, y1), (vx, vy) in self.lines:
            thin += [[(x0 * s, y0 * s), ((x0 + vx) * s, (y0 + vy) * s)],
                     [(x1 * s, y1 * s), ((x1 + vx) * s, (y1 + vy) * s)],
                     [((x0 + vx) * s, (y0 + vy) * s), ((x1 + vx) * s, (y1 + vy) * s)]]
        res = Resolver(polys, thin)
        res.choose([self.texts], lambda c: [text_box(x * s, y * s, t, z, a, an)
                                            for x, y, t, z, a, an in c])

        def boxes(texts):
            return [text_box(x * s, y * s, t, z, a, an) for x, y, t, z, a, an in texts]
        order = {"dim": 0, "callout": 1, "letter": 2}
        for kind, cands in sorted(self.requests, key=lambda kc: order[kc[0]]):
            if kind == "callout":
                i = res.choose(cands, lambda c: boxes(c[0]),
                               lambda c: [[(p[0] * s, p[1] * s), (q[0] * s, q[1] * s)] for p, q in c[1]])
                texts, legs = cands[i]
                for p, q in legs:
                    self.leader(*p, *q)
                self.texts += texts
            else:
                i = res.choose(cands, boxes)
                self.texts += cands[i]
        self.requests = []

    # ------------------------------------------------------------------------- onto the sheet
    def bounds(self):
        """(x0, y0, x1, y1) model mm of the view's lines and its dimensions' reach."""
        from build123d import Compound
        drawn = self.vis + self.hid + self.dims
        bb = Compound(drawn).bounding_box()
        xs = [bb.min.X, bb.max.X] + [p[0] for p in self.extent]
        ys = [bb.min.Y, bb.max.Y] + [p[1] for p in self.extent]
        return min(xs), min(ys), max(xs), max(ys)

    def paper_box(self):
        """(x0, y0, x1, y1) paper mm (the view's model origin at 0, 0): its lines, dimensions
        and texts."""
        s = self.s
        x0, y0, x1, y1 = (c * s for c in self.bounds())
        for x, y, t, z, a, an in self.texts:
            for px, py in text_box(x * s, y * s, t, z, a, an):
                x0, y0, x1, y1 = min(x0, px), min(y0, py), max(x1, px), max(y1, py)
        return x0, y0, x1, y1

    def place(self, sheet: Sheet, ox: float, oy: float):
        """Scale by the sheet's scale and move so the view's model origin lands at (ox, oy)."""
        from build123d import Compound, ExtensionLine, Location
        dims = self.dims + [ExtensionLine([p0, p1], vec, _draft(self.s), label=" ")
                            for p0, p1, vec in self.lines]
        for src, layer in ((self.vis, "visible"), (self.hid, "hidden"), (dims, "dims"),
                           (self.thin, "thin"), (self.centre, "centre")):
            if src:
                c = Compound(src).scale(self.s).moved(Location((ox, oy, 0)))
                sheet.layers[layer].append(c)
        sheet.texts += [(ox + x * self.s, oy + y * self.s, *rest) for x, y, *rest in self.texts]

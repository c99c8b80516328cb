"""The holes of a plan view: callouts, centre distances from the datum, and the hole table.

A part with few holes (links, gears, spacers) gets a callout per hole on a leader and the
centre distance of each from the datum as an aligned dimension. A part with many holes (the
bases, the ring's flange: :data:`TABLE_MIN_HOLES` or more) gets coordinate dimensioning by a
hole table (ISO 129-1 allows tabulated coordinates): every hole carries a letter on the view,
and the table gives per letter its X and Y from the datum (the plate's main bore, or the gear's
axis), its size with the ISO 286 callout or thread, and its distance from the datum with that
distance's tolerance. Centre distances between fitted bores, which carry the design tolerance
``hardware.center_distance_tol``, are dimensioned on the view as well.

Tolerances: ``hardware.center_distance_tol`` when both ends are fitted bores, the ISO 2768-1
class ``hardware.general_tolerance`` otherwise; holes equally spaced on a circle about the datum
(3 or more of one size) are a bolt circle: one radius ``R61.50 ±0.3`` and ``6x`` in the callout.

Knows: the hole callouts and their tolerances. May import the specs, the fit tables, the cutting
module's nominal sizes, the sheet and placement modules. Views are duck-typed
(:class:`cadgen.export.drawings.views._View`).
"""
from __future__ import annotations

import math

from ...standards import fits
from ..cutting import nominal_of
from .placement import SMALL, text_width
from .sheet import general_tolerance

__all__ = ["TABLE_MIN_HOLES", "hole_text", "patterns", "annotate", "letter_of", "Table"]

#: a part with this many holes or more gets a hole table
TABLE_MIN_HOLES = 4
ROW_H = 5.0           # paper mm, hole table row height
PAD = 1.5             # paper mm, text inset in a table cell


def hole_text(h, general: str) -> str:
    if h.kind == "ream" and h.fit:
        nom = nominal_of(h.fit, h.d)
        z = fits.hole_zone(h.fit, nom)
        return f"Ø{nom:g} {h.fit} ({z.min:.3f}/{z.max:.3f})"
    if h.kind == "tap" and h.thread:
        th = h.thread if "-" in h.thread else f"{h.thread}-6H"
        return f"{th}, tap drill Ø{h.d:g}"
    return f"Ø{h.d:g} thru ±{general_tolerance(general, h.d):g}"


def letter_of(k: int) -> str:
    """A, B, ..., Z, AA, AB, ...: the hole letters of a table."""
    s = ""
    k += 1
    while k:
        k, r = divmod(k - 1, 26)
        s = chr(65 + r) + s
    return s


def patterns(holes, datum) -> dict:
    """{hole index: (pattern id, count)} of holes that stand equally spaced on one circle about
    the datum (3 or more of one size and kind): a bolt circle, dimensioned once."""
    groups: dict = {}
    for i, h in enumerate(holes):
        dist = math.hypot(h.x - datum[0], h.y - datum[1])
        if dist > 1e-6:
            groups.setdefault((round(dist, 6), round(h.d, 6), h.kind, h.fit, h.thread), []).append(i)
    out = {}
    for key, idx in groups.items():
        if len(idx) < 3:
            continue
        angs = sorted(math.atan2(holes[i].y - datum[1], holes[i].x - datum[0]) for i in idx)
        step = 2 * math.pi / len(idx)
        gaps = [(angs[(k + 1) % len(angs)] - angs[k]) % (2 * math.pi) for k in range(len(angs))]
        if all(abs(g - step) < 1e-6 for g in gaps):
            for i in idx:
                out[i] = (key, len(idx))
    return out


def _coord(v: float) -> str:
    """A table coordinate to 0.01 mm (no "-0.00")."""
    return f"{round(v, 2) + 0.0:.2f}"


class Table:
    """A hole table (paper mm): rows of cells, the column widths from the widest text."""

    HEAD = ("HOLE", "X", "Y", "SIZE")

    def __init__(self, datum_name: str, rows: list, notes: list[str]):
        self.head = self.HEAD + (f"FROM {datum_name}",)
        self.rows = rows
        self.notes = notes
        self.widths = [max(text_width(str(r[c]), SMALL) for r in [self.head] + rows) + 2 * PAD
                       for c in range(len(self.head))]
        self.w = max(sum(self.widths), max((text_width(n, SMALL) for n in notes), default=0.0))
        self.h = ROW_H * (len(rows) + 1) + 4.5 * len(notes)

    def draw(self, sheet, x: float, y: float) -> None:
        """Onto ``sheet`` with its lower left corner at (x, y): the grid as thin lines, the
        cells' texts (numbers right-aligned), the notes under the grid."""
        from build123d import Edge
        top = y + self.h
        n = len(self.rows) + 1
        gw = sum(self.widths)
        y_grid = top - ROW_H * n
        lines = [Edge.make_line((x, top - ROW_H * i), (x + gw, top - ROW_H * i)) for i in range(n + 1)]
        cx = x
        for w in [0.0] + self.widths:
            cx += w
            lines.append(Edge.make_line((cx, y_grid), (cx, top)))
        sheet.layers["frame"] += lines
        for i, row in enumerate([self.head] + self.rows):
            base = top - ROW_H * (i + 1) + 1.5
            cx = x
            for c, (w, cell) in enumerate(zip(self.widths, row)):
                right = c in (1, 2) and i > 0
                sheet.texts.append((cx + w - PAD if right else cx + PAD, base, str(cell), SMALL, 0.0,
                                    "end" if right else "start"))
                cx += w
        for k, note in enumerate(self.notes):
            sheet.texts.append((x, y_grid - 4.0 - 4.5 * k, note, SMALL, 0.0, "start"))


def _datum_dim(v, datum, h, label: str, tiers: dict) -> None:
    """The centre distance datum -> hole as an aligned dimension, on alternating sides: 10 mm
    off the centres where its value lies clear of the part there, else beyond the part's
    outline; each further one on a side 7 mm beyond the last."""
    side = 1.0 if len(tiers.get("all", ())) % 2 == 0 else -1.0
    tiers.setdefault("all", []).append(side)
    last = tiers.get(side)
    want = 10.0 if last is None else last + 7.0
    off = v.clear_offset(datum, (h.x, h.y), side, want)
    if last is not None:
        off = max(off, last + 7.0)
    tiers[side] = off
    v.dim(datum, (h.x, h.y), side * off, label)


def annotate(v, holes, datum, hw, meta_holes: list, fitted_datum: bool, *, datum_name: str = ""):
    """Callouts and centre distances of ``holes`` from ``datum`` (x, y) on the plan view ``v``;
    returns the hole :class:`Table` when the part gets one (``datum_name``: the datum's name in
    the table when it is not a hole, e.g. "axis"), else None."""
    general = hw.general_tolerance
    pats = patterns(holes, datum)
    tabled = len(holes) >= TABLE_MIN_HOLES
    cx = sum(h.x for h in holes) / max(len(holes), 1)
    cy = sum(h.y for h in holes) / max(len(holes), 1)
    done: dict = {}
    rows: list = []
    tiers: dict = {}
    for k, h in enumerate(holes):
        r = h.d / 2
        v.centre_mark(h.x, h.y, r)
        txt = hole_text(h, general)
        dist = math.hypot(h.x - datum[0], h.y - datum[1])
        entry = {"x": h.x, "y": h.y, "callout": txt, "kind": h.kind, "fit": h.fit,
                 "thread": h.thread, "datum_distance": None, "tolerance": None}
        pat = pats.get(k)
        both = fitted_datum and h.kind == "ream"
        tol = (hw.center_distance_tol if both else general_tolerance(general, dist)) if dist > 1e-6 else None
        label = None
        if dist > 1e-6:
            label = (f"{dist:.2f} ±{tol:g}" if pat is None else
                     done.get(pat[0], f"R{dist:.2f} ±{tol:g}"))
            entry.update(datum_distance=round(dist, 6), tolerance=tol, label=label)
            if pat is not None:
                entry["pattern"] = pat[1]
        if tabled:
            letter = letter_of(k)
            entry["letter"] = letter
            v.hole_letter(h.x, h.y, r, letter)
            rows.append((letter, _coord(h.x - datum[0]), _coord(h.y - datum[1]), txt,
                         label if label is not None else "datum"))
            if label is not None and pat is not None:
                done[pat[0]] = label
            if both and dist > 1e-6:        # a design tolerance: on the view as well
                _datum_dim(v, datum, h, label, tiers)
            meta_holes.append(entry)
            continue
        if pat is not None and pat[0] in done:
            meta_holes.append(entry)
            continue
        shown = [txt if pat is None else f"{pat[1]}x {txt}"]
        if pat is not None:
            deg = math.degrees(math.atan2(h.y - datum[1], h.x - datum[0]))
            shown.append(f"on PCD {2 * dist:.2f}, equally spaced, this one at {deg:.1f}°")
            done[pat[0]] = label
        # the leader points away from the middle of the holes, tilted off the dimension lines
        if math.hypot(h.x - cx, h.y - cy) > 1e-6:
            a = math.atan2(h.y - cy, h.x - cx) + math.radians(25)
        else:
            a = math.radians(115)
        v.callout(h.x, h.y, r, shown, a)
        if label is not None:
            _datum_dim(v, datum, h, label, tiers)
        meta_holes.append(entry)
    if not tabled:
        return None
    origin = f"the centre of hole {letter_of(0)}" if not datum_name else f"the {datum_name}"
    name = datum_name or letter_of(0)
    notes = [f"X, Y from {origin} (X right, Y up as drawn), ISO 2768-{general};",
             f"FROM {name}: centre distance with its tolerance"]
    for key in sorted({p[0] for p in pats.values()}, key=str):
        idx = [i for i, p in pats.items() if p[0] == key]
        notes.append(f"{', '.join(letter_of(i) for i in sorted(idx))}: {len(idx)}x equally spaced "
                     f"on PCD {2 * key[0]:.2f}")
    return Table(name, rows, notes)

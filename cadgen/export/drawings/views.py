"""A made part's drawing: its views, dimensions from a datum, hole callouts or hole table, notes
and title block, composed with build123d's drawing support and written as SVG by build123d's
ExportSVG; texts (callouts, notes, title block) are SVG text elements in Helvetica, so the PDF
carries them as text (searchable, and fast: build123d's outlined glyphs cost seconds per sheet
to export).

Views (third-angle projection, ISO 5456-2: the plan above the side view; hidden lines dashed):
plates, gears and spacers get a plan view (looking down the part's z axis: the edges of the
solid's upward faces, exact for these prismatic parts whose holes go through) and a side view
(looking along +y: a ``project_to_viewport`` projection of the solid, hidden-line removal by
OpenCascade; for gears the ISO 2203 conventional view, tip lines and the reference line, with
the ring's flange step); turned parts (pins, shafts) a projected side view of their axis;
sections where a feature is hidden (the hub collar's A-A, removed sections across keyseats and
flats: :mod:`.features`). How a view is drawn and labelled: :mod:`.canvas`.

Sheet and scale: the views are composed at a candidate ISO 5455 scale, their labels placed
clear of their lines (:mod:`.canvas`), and the views (plan over side, sections beside) and the
hole table laid out in the sheet's free area (:func:`cadgen.export.drawings.placement.layout`):
the first (scale, sheet) of :func:`~cadgen.export.drawings.placement.scale_order` where all
fit is the sheet's.

Dimensions: every hole is located from the datum (a plate's first bore, a gear's axis), by its
centre distance or, on a part with many holes, in the hole table (:mod:`.holes`), toleranced
with ``hardware.center_distance_tol`` when both holes are fitted bores and with the ISO 2768-1
class ``hardware.general_tolerance`` otherwise; every hole carries its callout
(``Ø4 H7 (4.000/4.012)`` with its ISO 286 limits, ``M2.5-6H``, ``Ø5.5 thru``); thicknesses and
lengths carry their general tolerance; a pin's diameter its shaft zone.

Knows: which views and dimensions each part family needs. May import the specs, the fit tables,
:mod:`cadgen.export.cutting` (gear notes), the sheet, placement, canvas, holes and features
modules; build123d lazily. The drawing's dimensions and callouts are also written, as JSON,
into the SVG's ``<desc>`` (what the tests read back).
"""
from __future__ import annotations

import json
import math

from ...hardware.specs import GearSpec, Hole, HubSpec, PinSpec, PlateSpec, SpacerSpec
from ...standards import fits
from ..cutting import gear_notes
from . import features as ft
from .canvas import Sheet, View
from .holes import annotate, hole_text
from .placement import (FRAME, GAP, INSET, ROW, SMALL, TEXT, TITLE_W, Box, layout,
                        scale_order, text_width)
from .sheet import SHEETS, general_tolerance, scale_text, title_rows

__all__ = ["Sheet", "hole_text", "part_sheet", "shaft_nominal"]

_View = View            # the name the benchmarks use
TITLE_H = 7.0           # paper mm above a view for its title


def shaft_nominal(fit: str, d: float) -> float:
    """The nominal size whose ISO 286 shaft zone ``fit`` has its middle at ``d``."""
    n = d
    for _ in range(8):
        n_new = d - (fits.shaft_zone(fit, n).mean - n)
        if abs(n_new - n) < 1e-12:
            break
        n = n_new
    return round(n, 6)


def _side_thickness(v: View, x: float, z0: float, z1: float, hw, what: str, meta: list):
    t = z1 - z0
    tol = general_tolerance(hw.general_tolerance, t)
    label = f"{t:g} ±{tol:g}"
    v.dim((x, z0), (x, z1), -8, label)
    meta.append({"what": what, "value": t, "tolerance": tol, "label": label})


def _compose(it, shape, design, s: float, memo: dict) -> dict:
    """The part's views at scale ``s``, their labels placed: {"views": [(label, view, where)],
    "meta", "notes", "table"}."""
    hw = design.hardware
    spec = it.spec
    bb = shape.bounding_box()
    notes: list[str] = []
    if isinstance(spec, GearSpec):
        notes += list(gear_notes(design, spec.kind))
    turned = isinstance(spec, PinSpec)
    hub = isinstance(spec, HubSpec)
    meta = {"part": it.name, "holes": [], "dimensions": [], "views": [], "features": []}
    table = None
    letters = list("ABCDEF")
    # ---- views
    views = []
    if not turned:
        plan = View(s, memo)
        plan.top_faces(shape)
        holes = list(getattr(spec, "holes", ()))
        datum, fitted_datum = (0.0, 0.0), True
        if isinstance(spec, PlateSpec) and holes:
            datum, fitted_datum = (holes[0].x, holes[0].y), holes[0].kind == "ream"
        if isinstance(spec, GearSpec) and spec.kind == "planet":
            k = spec.kwargs()
            fit = "" if hw.fit == "clearance" else fits.parse_fit(hw.fit)[0]
            holes = [Hole(0.0, 0.0, k["bore_diameter"], "bore", kind="ream" if fit else "through",
                          fit=fit)] + holes
        if isinstance(spec, GearSpec) and spec.kind == "ring":
            k = spec.kwargs()
            holes = [Hole(round(k["bolt_circle_diameter"] / 2 * math.cos(math.radians(
                k["bolt_phase_deg"]) + 2 * math.pi * i / k["bolt_count"]), 9),
                round(k["bolt_circle_diameter"] / 2 * math.sin(math.radians(
                    k["bolt_phase_deg"]) + 2 * math.pi * i / k["bolt_count"]), 9),
                k["bolt_hole_diameter"], "ring bolt") for i in range(k["bolt_count"])]
            fitted_datum = False
        if isinstance(spec, (SpacerSpec, HubSpec)):
            if hub:
                hf = fits.parse_fit(hw.hub_fit)[0]
                holes = [Hole(0.0, 0.0, spec.bore, "bore", kind="ream", fit=hf)]
            else:
                holes = [Hole(0.0, 0.0, spec.inner_diameter, "bore")]
            od = spec.outer_diameter
            tol = general_tolerance(hw.general_tolerance, od)
            plan.dim((-od / 2, 0), (od / 2, 0), od / 2 * s + 8, f"Ø{od:g} ±{tol:g}")
            meta["dimensions"].append({"what": "outer diameter", "value": od, "tolerance": tol,
                                       "label": f"Ø{od:g} ±{tol:g}"})
        table = annotate(plan, holes, datum, hw, meta["holes"], fitted_datum,
                         datum_name="" if isinstance(spec, PlateSpec) and spec.holes else "axis")
        if hub and spec.keyway:
            ft.keyway_dims(plan, 0.0, 0.0, spec.bore, spec.keyway[0], spec.keyway[1],
                           spec.outer_diameter / 2, fits.parse_fit(hw.hub_fit)[0],
                           meta["features"], it.name)
        if isinstance(spec, PlateSpec):
            for kx, ky, kd, kw, kdepth in spec.keyways:
                bore = next((hh for hh in spec.holes if math.hypot(hh.x - kx, hh.y - ky) < 1e-6), None)
                r_out = max((b[2] for b in spec.bosses if math.hypot(b[0] - kx, b[1] - ky) < 1e-6),
                            default=kd / 2 + kdepth + 2)
                ft.keyway_dims(plan, kx, ky, kd, kw, kdepth, r_out,
                               bore.fit if bore is not None and bore.kind == "ream" else "",
                               meta["features"], it.name)
        if hub:
            R = spec.outer_diameter / 2
            ft.cutting_plane(plan, (-R - 5 / s, 0.0), (R + 5 / s, 0.0), (0.0, 1.0), "A")
            letters.pop(0)
        views.append(("plan", plan, "column"))
        side = View(s, memo)
        if isinstance(spec, GearSpec):
            k = spec.kwargs()
            from ...standards.involute import pitch_radius
            if spec.kind == "ring":
                side.gear_side(2 * _ring_outer(k), 2 * pitch_radius(k["module"], k["teeth"]),
                               0.0, k["face_width"], (k["flange_outer_diameter"] / 2, k["flange_thickness"]))
            else:
                side.gear_side(bb.size.X, 2 * pitch_radius(k["module"], k["teeth"]), 0.0, k["face_width"])
        else:
            side.project(shape, (0, -1000, 0), (0, 0, 1))
        _side_thickness(side, bb.max.X, bb.min.Z, bb.max.Z, hw, "thickness", meta["dimensions"])
        if isinstance(spec, GearSpec) and spec.kind == "ring":
            k = spec.kwargs()
            _side_thickness(side, bb.min.X, bb.min.Z, bb.min.Z + k["flange_thickness"], hw,
                            "flange thickness", meta["dimensions"])
        views.append(("side", side, "column"))
        if hub:
            cut = View(s, memo)
            ft.hub_section(cut, shape, spec, hw, meta["holes"], meta["features"])
            views.append(("section A-A", cut, "beside"))
    else:
        side = View(s, memo)
        side.project(shape, (0, -1000, 0), (0, 0, 1))
        r = spec.diameter / 2
        _side_thickness(side, r, 0.0, spec.length, hw, "length", meta["dimensions"])
        if hw.fit == "clearance":
            dl, zone = f"Ø{spec.diameter:g} ±{general_tolerance(hw.general_tolerance, spec.diameter):g}", ""
        else:
            zone = fits.parse_fit(hw.fit)[1]
            nom = shaft_nominal(zone, spec.diameter)
            z = fits.shaft_zone(zone, nom)
            dl = f"Ø{nom:g} {zone} ({z.min:.3f}/{z.max:.3f})"
        side.dim((-r, spec.length), (r, spec.length), 8, dl)
        meta["dimensions"].append({"what": "diameter", "value": spec.diameter, "label": dl})
        cuts: list = []
        ft.pin_features(side, spec, hw, meta["features"], notes, cuts, letters)
        views.append(("side", side, "column"))
        for letter, _axis, at, what in cuts:
            ft.cutting_plane(side, (-r - 5 / s, at), (r + 5 / s, at), (0.0, -1.0), letter)
            cut = View(s, memo)
            ft.removed_section(cut, shape, spec, hw, at, what, meta["features"])
            views.append((f"section {letter}-{letter}", cut, "beside"))
    if isinstance(spec, PlateSpec):
        notes.append(_outline_note(spec))
    for _label, v, _where in views:
        v.resolve()
    return {"views": views, "meta": meta, "notes": notes, "table": table}


def _reserve(notes: list[str]) -> tuple[float, float]:
    """(w, h) paper mm of the title block (12 rows) and the notes above it."""
    w = max([sum(TITLE_W)] + [text_width(n, SMALL) + 1.0 for n in notes])
    return w, ROW * 12 + (4.0 + 4.5 * len(notes) if notes else 0.0) + 2.0


def _boxes(c: dict) -> tuple[list[Box], list]:
    """The boxes to lay out (the column of plan and side views as one, the sections beside it,
    the hole table) and per view (label, view, where, paper box)."""
    placed = []
    for label, v, where in c["views"]:
        title = f"{label} view" if where == "column" else label
        x0, y0, x1, y1 = v.paper_box()
        x1 = max(x1, x0 + text_width(title, TEXT))
        placed.append((label, v, where, (x0, y0, x1, y1 + TITLE_H), title))
    col = [p for p in placed if p[2] == "column"]
    left = min(p[3][0] for p in col)
    heights = [p[3][3] - p[3][1] for p in col]
    column = Box(max(p[3][2] for p in col) - left, sum(heights) + GAP * (len(col) - 1), "column",
                 drop=sum(heights[:-1]) + GAP * (len(col) - 1), key="column")
    boxes = [column] + [Box(p[3][2] - p[3][0], p[3][3] - p[3][1], "beside", key=p)
                        for p in placed if p[2] == "beside"]
    if c["table"] is not None:
        boxes.append(Box(c["table"].w, c["table"].h, "table", key="table"))
    return boxes, placed


def _fits_roughly(spec, bb, s: float, W: float, H: float) -> bool:
    """Whether the part's geometry alone (no dimensions) fits the sheet at scale ``s``: a cheap
    test before the views are composed at that scale."""
    n_cuts = ((bool(spec.keyseat) + bool(spec.flat)) if isinstance(spec, PinSpec)
              else int(isinstance(spec, HubSpec)))
    span_h = bb.size.Z if isinstance(spec, PinSpec) else bb.size.Y + bb.size.Z
    room_w = W - FRAME[0] - FRAME[2] - 2 * INSET
    room_h = H - FRAME[1] - FRAME[3] - 2 * INSET
    return (bb.size.X * s * (1 + n_cuts) + GAP * n_cuts <= room_w and span_h * s + GAP <= room_h)


def part_sheet(it, shape, design, row: dict, version: str) -> Sheet:
    """The drawing sheet of one BOM item (its built ``shape``, its BOM ``row``): the first
    (scale, sheet) of :func:`scale_order` on which the views composed at that scale, their
    dimensions, the hole table and the title block fit."""
    bb = shape.bounding_box()
    memo: dict = {}
    composed: dict = {}
    chosen = None
    order = scale_order()
    for s, (name, W, H) in order:
        if not _fits_roughly(it.spec, bb, s, W, H):
            continue
        if s not in composed:
            composed[s] = _compose(it, shape, design, s, memo)
        boxes, placed = _boxes(composed[s])
        if layout(boxes, W, H, _reserve(composed[s]["notes"])):
            chosen = (s, name, W, H, boxes, placed)
            break
    if chosen is None:      # nothing fits: the largest sheet at the smallest scale, as it comes
        s, (name, W, H) = order[-1][0], SHEETS[-1]
        composed[s] = composed.get(s) or _compose(it, shape, design, s, memo)
        boxes, placed = _boxes(composed[s])
        layout(boxes, W, H, _reserve(composed[s]["notes"]))
        chosen = (s, name, W, H, boxes, placed)
    s, name, W, H, boxes, placed = chosen
    c = composed[s]
    sheet = Sheet(name, W, H, s)
    meta = dict(c["meta"], sheet=name, scale=scale_text(s))
    _place(sheet, boxes, placed, c["table"])
    meta["views"] = [p[0] for p in placed]
    _frame_and_title(sheet, it, design, row, version, c["notes"])
    meta["notes"] = c["notes"]
    sheet.meta = meta
    return sheet


def _place(sheet: Sheet, boxes: list[Box], placed: list, table) -> None:
    """The views and the table onto the sheet where :func:`layout` put their boxes; the views
    of the column share their model x (plan over side, projected)."""
    col = next(b for b in boxes if b.key == "column")
    column = [p for p in placed if p[2] == "column"]
    ox = col.x - min(p[3][0] for p in column)
    top = col.y + col.h
    for label, v, where, (x0, y0, x1, y1), title in placed:
        if where == "column":
            oy = top - y1
            top = oy + y0 - GAP
            vx = ox
        else:
            b = next(b for b in boxes if isinstance(b.key, tuple) and b.key[0] == label)
            vx, oy = b.x - x0, b.y - y0
        # to 0.01 mm: the bounding box's 1e-7 gap would otherwise put points a hair off round
        # numbers, where the SVG's sixth decimal flips with OpenCascade's last-bit noise
        vx, oy = round(vx, 2), round(oy, 2)
        v.place(sheet, vx, oy)
        sheet.texts.append((vx + x0, oy + y1 - TITLE_H + 3.0, title, TEXT, 0.0, "start"))
    tb = next((b for b in boxes if b.key == "table"), None)
    if tb is not None:
        table.draw(sheet, round(tb.x, 2), round(tb.y, 2))


def _ring_outer(k: dict) -> float:
    """The ring's rim radius (root radius + rim thickness): its outline above the flange."""
    from ..cutting import _ring_rim_radius
    return _ring_rim_radius(k)


def _outline_note(spec: PlateSpec) -> str:
    radii = sorted({round(b[2], 6) for b in spec.bosses})
    rs = ", ".join(f"R{r:g}" for r in radii)
    if spec.shape == "link" and len(spec.bosses) == 2:
        return (f"outline: bosses {rs} about the bores, web {spec.web_width:g} wide, "
                f"fillets R{spec.fillet:g}")
    return f"outline: bosses {rs} about the hole centres, joined by tangent lines"


def _frame_and_title(sheet: Sheet, it, design, row, version, notes):
    from build123d import Edge, Wire
    W, H = sheet.width, sheet.height
    sheet.layers["page"].append(Wire.make_polygon([(0, 0), (W, 0), (W, H), (0, H)], close=True))
    sheet.layers["frame"].append(Wire.make_polygon([(20, 10), (W - 10, 10), (W - 10, H - 10),
                                                    (20, H - 10)], close=True))
    rows = title_rows(part=it.name, design=design.name, material=row["material"],
                      stock=row["stock"], quantity=row["quantity"], mass_g=row["mass_g"],
                      scale=sheet.scale, general=design.hardware.general_tolerance,
                      digest=design.digest, sheet=sheet.name, version=version)
    x1 = W - 10
    x0 = x1 - sum(TITLE_W)
    y0 = 10.0
    top = y0 + ROW * len(rows)
    sheet.layers["frame"].append(Wire.make_polygon([(x0, y0), (x1, y0), (x1, top), (x0, top)],
                                                   close=True))
    sheet.layers["frame"].append(Edge.make_line((x0 + TITLE_W[0], y0), (x0 + TITLE_W[0], top)))
    for i, (label, value) in enumerate(reversed(rows)):
        yy = y0 + ROW * i
        if i:
            sheet.layers["frame"].append(Edge.make_line((x0, yy), (x1, yy)))
        sheet.texts.append((x0 + 1.5, yy + 1.4, label, SMALL, 0.0, "start"))
        sheet.texts.append((x0 + TITLE_W[0] + 1.5, yy + 1.4, value, SMALL, 0.0, "start"))
    xn = x1 - _reserve(notes)[0]        # notes wider than the title block start further left
    for i, line in enumerate(reversed(notes)):
        sheet.texts.append((xn, top + 4 + 4.5 * i, line, SMALL, 0.0, "start"))
    sheet.meta_title = dict(rows)


def sheet_svg(sheet: Sheet) -> str:
    """The sheet as SVG text (build123d ExportSVG, millimetres), with the sheet's statements as
    JSON in ``<desc>``."""
    import io

    from build123d import Compound, ExportSVG, LineType, Unit
    exp = ExportSVG(unit=Unit.MM, margin=0)
    exp.add_layer("page", line_color=(1.0, 1.0, 1.0), line_weight=0.01)
    exp.add_layer("frame", line_weight=0.5)
    exp.add_layer("visible", line_weight=0.5)
    exp.add_layer("hidden", line_weight=0.25, line_type=LineType.ISO_DASH)
    exp.add_layer("thin", line_weight=0.18)
    exp.add_layer("centre", line_weight=0.13, line_type=LineType.ISO_LONG_DASH_DOT)
    exp.add_layer("dims", fill_color=(0.0, 0.0, 0.0), line_weight=0.0)
    for layer, shapes in sheet.layers.items():
        # one compound per layer: given a list, ExportSVG measures an optimal bounding box
        # per shape (1.4 s of the Cardan's sheets); the paths are the same
        if shapes:
            exp.add_shape(Compound(list(shapes)) if len(shapes) > 1 else shapes[0], layer=layer)
    buf = io.BytesIO()          # in memory: nothing is written outside the output folder
    exp.write(buf)
    text = buf.getvalue().decode("utf-8")
    meta = dict(sheet.meta, title=getattr(sheet, "meta_title", {}))
    desc = json.dumps(meta, sort_keys=True, ensure_ascii=False).replace("&", "&amp;") \
        .replace("<", "&lt;").replace(">", "&gt;")
    i = text.index(">", text.index("<svg")) + 1
    text = text[:i] + f'\n  <desc id="cadgen-drawing">{desc}</desc>' + text[i:]
    # texts at the root (y down: the root's y is minus the paper's y), Helvetica: in the PDF
    # they are text, not outlines
    j = text.rindex("</svg>")
    tx = "".join(f'  <text transform="translate({x:.3f},{-y:.3f}) rotate({-a:.4f})" '
                 f'text-anchor="{anchor}" font-family="Helvetica" font-size="{z:g}" '
                 f'fill="black">{_esc(t)}</text>\n' for x, y, t, z, a, anchor in sheet.texts)
    return text[:j] + '  <g id="texts">\n' + tx + "  </g>\n" + text[j:]


def _esc(t: str) -> str:
    return t.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")

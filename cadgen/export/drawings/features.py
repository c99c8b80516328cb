"""Machine-element features on the drawings, and the section views that show the hidden ones.

Features (each dimensioned with its standard's tolerance and recorded in the sheet's
``meta["features"]``, which the tests read back):

- DIN 471 ring grooves on pins and shafts: groove diameter d2 with the table's deviation
  (bd_warehouse's din471 data, :func:`cadgen.standards.elements.ring_groove`), width m H13
  (DIN 471 groove width zone), position from the pin's bottom end;
- DIN 6885-1 keyseats on shafts: width b N9 (normal fit), length H14, position, and in a
  section across it the depth as ``d - t1`` (t1 +0.1 for shafts up to 22 mm, so d - t1 0/-0.1);
- hub keyways (hub collars and keyed links): width b JS9 (normal fit) and the depth ``d + t2``
  (t2 +0.1) across the bore;
- D-flats: position, length, and in a section the across-flat size ``d - f``;
- a cross pin's hole (``hardware.drive = "cross_pin"``): its H7 callout, reamed through hub
  and shaft together, and its height from the part's bottom end, on the shaft's side view and
  in the hub's section A-A (the hole lies along x, in the section plane);
- the hub collar's radial tapped hole: thread (ISO 965 6H), tap drill, position from the
  collar's bottom face, in a section through the axis (ISO 6410 convention: the thread's
  major diameter as thin lines, the tap drill as the cut);
- end chamfers of turned parts.

Section views: build123d cuts the solid by a plane (``Shape.intersect(Plane)`` for the cut
face, ``split`` for the half behind it, whose visible edges ``project_to_viewport`` gives);
the cut face is hatched in the ISO 128-50 style (thin lines at 45 deg, one spacing per part,
phase-aligned so every region of one part hatches alike), each line clipped to the face by an
OpenCascade edge-face common (``Edge.intersect(Face)``), and the parent view gets the
cutting-plane line (ISO 128-40: chain line, thick at its ends, arrows for the direction of
view, the section's letter).

Knows: the features of :class:`PinSpec` and :class:`HubSpec` and a plate's keyways, and how
a section is drawn. May import the specs, the fit and element tables, the sheet module;
build123d lazily. Views are duck-typed (:class:`cadgen.export.drawings.canvas.View`; its
``memo`` keeps the cuts of a part composed at several scales).
"""
from __future__ import annotations

import math

from ...standards import elements as el
from ...standards import fits
from .sheet import general_tolerance

__all__ = ["lim", "key_depth_tol", "hatch", "cut_faces", "section_view", "cutting_plane",
           "keyway_dims", "pin_features", "hub_section"]

#: ISO 128-50 hatch spacing (paper mm) and angle
HATCH_SPACING = 1.2
HATCH_ANGLE = 45.0


def lim(x: float) -> str:
    """A limit of size with three decimals, four where the fourth is not zero (JS9 on 2 mm is
    1.9875/2.0125: rounding to three would move a limit)."""
    t = f"{x:.4f}"
    return t[:-1] if t.endswith("0") else t


def zone_label(nominal: float, zone) -> str:
    return f"{nominal:g} {zone.symbol} ({lim(zone.min)}/{lim(zone.max)})"


def key_depth_tol(key) -> float:
    """DIN 6885-1 tolerance (+ mm) of the keyseat depth t1 and keyway depth t2: +0.1 for
    shafts up to 22 mm, +0.2 above (keys up to 6 mm high / from 7 mm)."""
    return 0.1 if key.d <= 22 else 0.2


# ----------------------------------------------------------------------------- sections
def cut_faces(shape, axis: str, at: float) -> list:
    """The faces where the plane ``axis`` = ``at`` cuts ``shape``, in view coordinates:
    ``"y"``: seen from -y (view x = model x, view y = model z); ``"z"``: seen from +z (view
    x, y = model x, y)."""
    from build123d import Axis, Location, Plane
    if axis == "y":
        got = shape.intersect(Plane.XZ.offset(-at))     # Plane.XZ's normal is -y
        move = lambda f: f.moved(Location((0, -at, 0))).rotate(Axis.X, -90)  # noqa: E731
    else:
        got = shape.intersect(Plane.XY.offset(at))
        move = lambda f: f.moved(Location((0, 0, -at)))  # noqa: E731
    faces = [] if got is None else list(got.faces() if hasattr(got, "faces") else got)
    # in a repeatable order (OpenCascade's boolean returns them in an order that varies
    # between processes): by centre, then area
    return sorted((move(f) for f in faces), key=_face_key)


def _face_key(f):
    c = f.center()
    return (round(c.X, 6), round(c.Y, 6), round(f.area, 6))


def _edge_key(e):
    a, b = e.start_point(), e.end_point()
    return (round(a.X, 6), round(a.Y, 6), round(b.X, 6), round(b.Y, 6), round(e.length, 6))


def hatch(faces, spacing: float) -> list:
    """ISO 128-50 hatching of ``faces`` (view plane): lines y = x + c at 45 deg, ``spacing``
    apart (model mm), c on one grid for all faces, each line clipped to each face."""
    from build123d import Edge
    step = spacing * math.sqrt(2.0)
    out = []
    for f in faces:
        bb = f.bounding_box()
        lo = math.floor((bb.min.Y - bb.max.X) / step)
        hi = math.ceil((bb.max.Y - bb.min.X) / step)
        x0, x1 = bb.min.X - 1.0, bb.max.X + 1.0
        for k in range(lo, hi + 1):
            c = k * step
            e = Edge.make_line((x0, x0 + c), (x1, x1 + c))
            got = e.intersect(f)
            if got is None:
                continue
            out += sorted((g for g in (got.edges() if hasattr(got, "edges") else [])
                           if g.length > 1e-6), key=_edge_key)
    return out


def section_view(v, shape, axis: str, at: float, *, behind: bool) -> list:
    """Draw the section of ``shape`` by the plane ``axis`` = ``at`` into view ``v``: the cut
    faces' edges (visible), their hatching (thin), and with ``behind`` the visible edges of
    the part beyond the plane (a full section; without it a removed section, the cut face
    alone). Returns the cut faces (view coordinates)."""
    key = ("section", axis, at, behind)          # the same cut at another scale: reused
    if key not in v.memo:
        faces = cut_faces(shape, axis, at)
        beyond = []
        if behind and axis == "y":
            from build123d import Keep, Plane
            half = shape.split(Plane.XZ.offset(-at), keep=Keep.BOTTOM)    # y >= at
            beyond = list(half.project_to_viewport((0, -1000, 0), (0, 0, 1), (0, 0, 0))[0])
        v.memo[key] = (faces, beyond)
    faces, beyond = v.memo[key]
    for f in faces:
        v.vis += sorted(f.edges(), key=_edge_key)
    v.thin += hatch(faces, HATCH_SPACING / v.s)
    v.vis += beyond
    return faces


def cutting_plane(v, p0, p1, toward, letter: str):
    """ISO 128-40 cutting-plane line p0-p1 (view model mm) on the parent view ``v``: a chain
    line, thick strokes at its ends, arrows pointing ``toward`` (unit vector, the direction
    of view) and the letter at each arrow."""
    from build123d import Edge, Polygon
    s = v.s
    (x0, y0), (x1, y1) = p0, p1
    L = math.hypot(x1 - x0, y1 - y0)
    ux, uy = (x1 - x0) / L, (y1 - y0) / L
    v.centre.append(Edge.make_line(p0, p1))
    tx, ty = toward
    nx, ny = -ty, tx
    for (px, py), d in ((p0, -1.0), (p1, 1.0)):     # d: outward along the line
        v.vis.append(Edge.make_line((px, py), (px - ux * d * 4 / s, py - uy * d * 4 / s)))
        # the arrow: a stem off the end, its head pointing the direction of view
        hx, hy = px + tx * 6.0 / s, py + ty * 6.0 / s
        bx, by = hx - tx * 2.5 / s, hy - ty * 2.5 / s
        v.thin.append(Edge.make_line((px, py), (bx, by)))
        v.dims.append(Polygon((hx, hy), (bx + nx * 0.7 / s, by + ny * 0.7 / s),
                              (bx - nx * 0.7 / s, by - ny * 0.7 / s), align=None))
        # the letter beyond the arrowhead, centred on the stem
        lx = hx - 1.2 / s
        ly = hy + ty * 1.0 / s - (3.5 / s if ty < 0 else 0.0)
        v.text(lx, ly, letter, 3.5)


# ----------------------------------------------------------------------------- keyways
def keyway_dims(v, cx: float, cy: float, bore: float, width: float, beyond: float, r_out: float,
                bore_fit: str, meta: list, who: str):
    """A hub keyway on +x of the bore at (cx, cy) (plan view): width b JS9 and depth d + t2
    (DIN 6885-1), with ``r_out`` the radius it must clear (the boss or collar)."""
    from ..cutting import nominal_of
    d = nominal_of(bore_fit, bore) if bore_fit else round(bore)
    key = el.parallel_key(d, "hardware.shaft_diameter")
    zb = fits.hole_zone("JS9", key.b)
    x_roof = cx + bore / 2 + beyond
    wl = zone_label(key.b, zb)
    v.dim((x_roof, cy + width / 2), (x_roof, cy - width / 2), (r_out - bore / 2 - beyond) * v.s + 14, wl)
    tol = key_depth_tol(key)
    dl = f"{d + key.t2:g} +{tol:g}/0 (d + t2)"
    v.dim((cx - bore / 2, cy), (x_roof, cy), -(r_out * v.s + 14), dl)
    meta += [{"kind": "keyway", "of": who, "what": "width", "nominal": key.b, "zone": "JS9",
              "min": zb.min, "max": zb.max, "modelled": width, "label": wl},
             {"kind": "keyway", "of": who, "what": "depth d + t2", "nominal": d + key.t2,
              "upper": tol, "lower": 0.0, "modelled": bore + beyond, "label": dl}]


# ----------------------------------------------------------------------------- pins, shafts
def cross_hole_callout(dh: float) -> tuple[str, str]:
    """(callout, ISO 286 hole zone) of a cross-pin hole of modelled diameter ``dh`` (mm): the
    H7 hole of the drive's cross pin, reamed through hub and shaft together."""
    from ...hardware.drive import CROSS_PIN_FIT
    zone = CROSS_PIN_FIT.split("/")[0]
    nominal = round(dh * 10) / 10          # ISO 2338 diameters are whole tenths of a mm
    z = fits.hole_zone(zone, nominal)
    return (f"Ø{nominal:g} {zone} ({lim(z.min)}/{lim(z.max)}) cross hole, "
            f"reamed with the hub", zone)


def _pin_nominal(d: float) -> float:
    """The whole or half millimetre a turned pin of modelled diameter ``d`` is made to."""
    return round(d * 2) / 2


def pin_features(side, spec, hw, meta: list, notes: list, sections: list, letters: list):
    """Grooves, keyseat, D-flat and chamfers of a pin or shaft on its side view (x across,
    z up, the bottom end the datum); ``sections`` gets (letter, axis, at, what) for a removed
    section across the keyseat or the flat, drawn by the caller."""
    gen = hw.general_tolerance
    r = spec.diameter / 2
    d = _pin_nominal(spec.diameter)
    tier = [0]

    def left(z0: float, z1: float, label: str):       # a dimension left of the pin, tiered
        tier[0] += 1
        side.dim((-r, z1), (-r, z0), -(6 + 8 * (tier[0] - 1)), label)

    for z0, m, dg in spec.grooves:
        g = el.ring_groove(d, "hardware.pin_diameter")
        zm = fits.hole_zone("H13", g.m)
        callout = (f"DIN 471 groove Ø{g.d2:g} {g.d2_lo:+g}/0 ({lim(g.d2 + g.d2_lo)}/{lim(g.d2)}) "
                   f"x {zone_label(g.m, zm)}")
        a = math.radians(200)
        x0, y0 = -dg / 2, z0 + m / 2
        x1, y1 = x0 - 8 / side.s, y0 + 3 / side.s
        side.leader(x0, y0, x1, y1)
        side.text(x1 - 0.5 * 2.5 * len(callout) / side.s, y1 + 0.3 / side.s, callout)
        del a
        tol = general_tolerance(gen, z0)
        pl = f"{z0:g} ±{tol:g}"
        left(0.0, z0, pl)
        meta.append({"kind": "groove", "z0": z0, "width": m, "diameter": dg, "d2": g.d2,
                     "d2_lower": g.d2_lo, "width_zone": "H13", "width_min": zm.min,
                     "width_max": zm.max, "callout": callout, "position": z0,
                     "position_tol": tol, "label": pl})
    if spec.keyseat:
        z0, z1, b, t1 = spec.keyseat
        key = el.parallel_key(d, "hardware.shaft_diameter")
        L = z1 - z0
        zl = fits.hole_zone("H14", L)
        ll = f"{L:g} H14 ({lim(zl.min)}/{lim(zl.max)})"
        side.dim((r, z0), (r, z1), -16, ll)
        tol = general_tolerance(gen, z0)
        pl = f"{z0:g} ±{tol:g}"
        side.dim((r, 0.0), (r, z0), -16, pl)
        letter = letters.pop(0)
        zb = fits.hole_zone("N9", key.b)
        sections.append((letter, "z", (z0 + z1) / 2, "keyseat"))
        meta.append({"kind": "keyseat", "z0": z0, "z1": z1, "length": L, "length_zone": "H14",
                     "position": z0, "position_tol": tol, "width": b, "width_nominal": key.b,
                     "width_zone": "N9", "width_min": zb.min, "width_max": zb.max,
                     "t1": key.t1, "depth_modelled": t1, "section": letter,
                     "labels": [ll, pl]})
    if spec.flat:
        z0, z1, depth = spec.flat
        L = z1 - z0
        tl, tp = general_tolerance(gen, L), general_tolerance(gen, z0)
        ll, pl = f"{L:g} ±{tl:g}", f"{z0:g} ±{tp:g}"
        side.dim((r, z0), (r, z1), -16, ll)
        if z0 > 1e-6:
            side.dim((r, 0.0), (r, z0), -16, pl)
        letter = letters.pop(0)
        sections.append((letter, "z", (z0 + z1) / 2, "flat"))
        meta.append({"kind": "flat", "z0": z0, "z1": z1, "depth": depth, "length": L,
                     "position": z0, "section": letter, "labels": [ll, pl] if z0 > 1e-6 else [ll]})
    for zc, dh in spec.cross_holes:
        callout, zone = cross_hole_callout(dh)
        side.leader(r, zc, r + 6 / side.s, zc + 4 / side.s)
        side.text(r + 6.5 / side.s, zc + 4 / side.s, callout)
        tol = general_tolerance(gen, zc)
        pl = f"{zc:g} ±{tol:g}"
        left(0.0, zc, pl)
        meta.append({"kind": "cross hole", "z": zc, "diameter": dh, "zone": zone,
                     "position": zc, "position_tol": tol, "label": pl, "callout": callout})
    c = min(spec.chamfer, 0.25 * r, 0.25 * spec.length)
    if c > 0:
        cl = f"{c:g} x 45° both ends"
        side.leader(r - c / 2, spec.length - c / 2, r + 4 / side.s, spec.length + 4 / side.s)
        side.text(r + 4.5 / side.s, spec.length + 4 / side.s, cl)
        meta.append({"kind": "chamfer", "size": c, "label": cl})
    for z0, z1, zone in spec.zones:
        zz = fits.shaft_zone(zone, d)
        notes.append(f"Ø{d:g} {zone} ({lim(zz.min)}/{lim(zz.max)}) from {z0:g} to {z1:g} "
                     f"(from the bottom end)")


def removed_section(v, shape, spec, hw, at: float, what: str, meta: list):
    """The removed section across a shaft's keyseat or flat at height ``at`` (seen from +z,
    keyseat or flat on +x): the cut face hatched, its depth and width dimensioned."""
    section_view(v, shape, "z", at, behind=False)
    gen = hw.general_tolerance
    r = spec.diameter / 2
    d = _pin_nominal(spec.diameter)
    v.centre_mark(0.0, 0.0, r)
    if what == "keyseat":
        _, _, b, t1 = spec.keyseat
        key = el.parallel_key(d, "hardware.shaft_diameter")
        tol = key_depth_tol(key)
        dl = f"{d - key.t1:g} 0/-{tol:g} (d - t1)"
        v.dim((r - t1, 0.0), (-r, 0.0), r * v.s + 8, dl)
        zb = fits.hole_zone("N9", key.b)
        wl = zone_label(key.b, zb)
        v.dim((r - t1, b / 2), (r - t1, -b / 2), t1 * v.s + 8, wl)
        meta.append({"kind": "keyseat section", "what": "d - t1", "nominal": d - key.t1,
                     "upper": 0.0, "lower": -tol, "modelled": 2 * r - t1, "label": dl,
                     "width_label": wl})
    else:
        _, _, depth = spec.flat
        tol = general_tolerance(gen, 2 * r - depth)
        dl = f"{d - depth:g} ±{tol:g} (d - f)"
        v.dim((r - depth, 0.0), (-r, 0.0), r * v.s + 8, dl)
        meta.append({"kind": "flat section", "what": "d - f", "nominal": d - depth,
                     "tolerance": tol, "modelled": 2 * r - depth, "label": dl})


# ----------------------------------------------------------------------------- hub collar
def hub_section(v, shape, spec, hw, meta_holes: list, meta: list):
    """Section A-A of a hub collar through its axis and the radial tapped hole (plane y = 0,
    seen from -y): the cut hatched, the thread's major diameter as thin lines (ISO 6410), the
    hole's callout and its position from the bottom face."""
    from build123d import Edge
    section_view(v, shape, "y", 0.0, behind=True)
    R = spec.outer_diameter / 2
    gen = hw.general_tolerance
    v.centre.append(Edge.make_line((0.0, -2 / v.s), (0.0, spec.length + 2 / v.s)))
    if spec.thread:
        D = el.thread_major(spec.thread)
        x_in = spec.bore / 2 + (spec.keyway[1] if spec.keyway else 0.0)
        for dz in (-D / 2, D / 2):
            v.thin.append(Edge.make_line((x_in, spec.screw_z + dz), (R, spec.screw_z + dz)))
        v.centre.append(Edge.make_line((x_in - 1 / v.s, spec.screw_z), (R + 2 / v.s, spec.screw_z)))
        th = spec.thread if "-" in spec.thread else f"{spec.thread}-6H"
        callout = f"{th}, tap drill Ø{spec.tap_d:g} to the bore"
        x1, y1 = R + 7 / v.s, spec.length + 6 / v.s
        v.leader(R - 0.3 * (R - x_in), spec.screw_z + D / 2, x1, y1)
        v.text(x1, y1 + 0.3 / v.s, callout)
        tol = general_tolerance(gen, spec.screw_z)
        pl = f"{spec.screw_z:g} ±{tol:g}"
        v.dim((R, spec.screw_z), (R, 0.0), 8 + 0.0, pl)
        meta_holes.append({"x": R, "y": 0.0, "z": spec.screw_z, "callout": callout, "kind": "tap",
                           "fit": "", "thread": spec.thread, "datum_distance": spec.screw_z,
                           "tolerance": tol, "label": pl, "radial": True})
        meta.append({"kind": "tapped hole", "thread": th, "tap_drill": spec.tap_d,
                     "position": spec.screw_z, "position_tol": tol, "label": pl,
                     "callout": callout})
    if spec.cross_hole:
        zc, dh = spec.cross_hole
        callout, zone = cross_hole_callout(dh)
        v.centre.append(Edge.make_line((-R - 2 / v.s, zc), (R + 2 / v.s, zc)))
        x1, y1 = R + 7 / v.s, spec.length + 6 / v.s
        v.leader(R - 0.3 * (R - spec.bore / 2), zc + dh / 2, x1, y1)
        v.text(x1, y1 + 0.3 / v.s, callout)
        tol = general_tolerance(gen, zc)
        pl = f"{zc:g} ±{tol:g}"
        v.dim((R, zc), (R, 0.0), 8 + 0.0, pl)
        meta.append({"kind": "cross hole", "z": zc, "diameter": dh, "zone": zone,
                     "position": zc, "position_tol": tol, "label": pl, "callout": callout})

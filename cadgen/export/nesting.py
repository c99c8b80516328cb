"""Nested sheets: every part cut from plate stock, at its quantity, on sheets of
``hardware.sheet_size``, one DXF per material and thickness (``nest/<material>-<t>mm.dxf``).

The nesting is a shelf packing of the parts' bounding boxes (each part turned by 0 or 90
degrees, whichever is lower; tallest first, left to right on shelves, bottom up), with
``hardware.nest_spacing`` between parts and from the sheet's edge. It is simple and correct:
every part lies inside its sheet and no two come closer than the spacing (tested with
shapely); it does not interlock shapes, so it uses more sheet than a true-shape nester.
When a sheet is full the next is placed to its right in the same file (each sheet's border on
layer SHEET, not to be cut). A part larger than the sheet is a DesignError naming
``hardware.sheet_size``.

Knows: which parts are plate stock (plates and the planet gear), the packing and the sheet
DXF. May import :mod:`cadgen.export.cutting`, :mod:`cadgen.hardware.specs` and the ground
floor; shapely lazily.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import DesignError
from ..fileio import atomic_write
from ..hardware.specs import GearSpec, PlateSpec
from .cutting import CutProfile, new_cut_doc, add_profile, profile_polygon
from .reproducible import dxf_text

__all__ = ["Placed", "nest", "nest_groups", "placed_polygon", "write_nest_dxf"]

SHEET_GAP = 50.0   # mm between sheets drawn side by side in one file


@dataclass(frozen=True)
class Placed:
    """One part instance on a sheet: rotated by ``rot`` (rad) about its origin, then moved by
    (dx, dy) in the sheet's frame (sheet ``sheet``, lower-left corner at the origin)."""

    name: str
    sheet: int
    dx: float
    dy: float
    rot: float


def is_plate_stock(spec) -> bool:
    return isinstance(spec, PlateSpec) or (isinstance(spec, GearSpec) and spec.kind == "planet")


def nest_groups(design, items, profiles: dict) -> dict:
    """{(material, thickness): [(item name, profile, quantity)]} of the plate-stock parts."""
    from .bom import material_of
    groups: dict = {}
    for it in items:
        if not is_plate_stock(it.spec) or it.name not in profiles:
            continue
        mat, _ = material_of(design, it.spec)
        p = profiles[it.name]
        groups.setdefault((mat, round(p.thickness, 6)), []).append((it.name, p, it.quantity))
    return dict(sorted(groups.items()))


def _rotated_bounds(poly, rot):
    from shapely import affinity
    r = affinity.rotate(poly, rot, origin=(0, 0), use_radians=True)
    return r.bounds


def nest(parts, sheet: tuple[float, float], spacing: float) -> list[Placed]:
    """Shelf-pack ``parts`` [(name, profile, quantity)] on sheets of ``sheet`` (w, h) mm."""
    W, H = sheet
    boxes = []
    for name, p, q in parts:
        poly = profile_polygon(p, 0.2)
        best = None
        for rot in (0.0, math.pi / 2):
            x0, y0, x1, y1 = _rotated_bounds(poly, rot)
            w, h = x1 - x0, y1 - y0
            fits_ = w + 2 * spacing <= W + 1e-9 and h + 2 * spacing <= H + 1e-9
            if fits_ and (best is None or h < best[3] - 1e-9):
                best = (rot, x0, y0, h, w)
        if best is None:
            raise DesignError("hardware.sheet_size",
                              f"{name} ({p.thickness:g} mm) does not fit on a {W:g} x {H:g} mm "
                              f"sheet with hardware.nest_spacing {spacing:g} mm")
        for k in range(q):
            boxes.append((name, k, *best))
    boxes.sort(key=lambda b: (-b[5], -b[6], b[0], b[1]))
    out = []
    sheet_i, x, y, shelf_h = 0, spacing, spacing, 0.0
    for name, k, rot, bx0, by0, h, w in boxes:
        if x + w + spacing > W + 1e-9:          # next shelf
            x, y, shelf_h = spacing, y + shelf_h + spacing, 0.0
        if y + h + spacing > H + 1e-9:          # next sheet
            sheet_i, x, y, shelf_h = sheet_i + 1, spacing, spacing, 0.0
        out.append(Placed(name, sheet_i, round(x - bx0, 6), round(y - by0, 6), rot))
        x += w + spacing
        shelf_h = max(shelf_h, h)
    return out


def placed_polygon(p: CutProfile, pl: Placed, step: float = 0.2):
    """The part's polygon where it lies on its sheet (sheet frame)."""
    from shapely import affinity
    poly = affinity.rotate(profile_polygon(p, step), pl.rot, origin=(0, 0), use_radians=True)
    return affinity.translate(poly, pl.dx, pl.dy)


def nest_file_name(material: str, thickness: float) -> str:
    slug = re.sub(r"[^A-Za-z0-9]+", "-", material).strip("-").lower() or "material"
    return f"nest/{slug}-{thickness:g}mm.dxf"


def write_nest_dxf(path: Path, parts, placed: list[Placed], sheet: tuple[float, float]) -> None:
    """The nested sheets of one material and thickness in one DXF (the cutting layer set, plus
    each sheet's border on layer SHEET)."""
    W, H = sheet
    doc = new_cut_doc()
    doc.layers.add("SHEET", color=8)
    msp = doc.modelspace()
    prof = {name: p for name, p, _ in parts}
    n_sheets = 1 + max((pl.sheet for pl in placed), default=0)
    for s in range(n_sheets):
        ox = s * (W + SHEET_GAP)
        msp.add_lwpolyline([(ox, 0), (ox + W, 0), (ox + W, H), (ox, H)], close=True,
                           dxfattribs={"layer": "SHEET"})
    for pl in placed:
        add_profile(msp, prof[pl.name], pl.dx + pl.sheet * (W + SHEET_GAP), pl.dy, pl.rot)
    atomic_write(path, dxf_text(doc))

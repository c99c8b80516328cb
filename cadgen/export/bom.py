"""The bill of materials: each item's stock, material, volume and mass (``bom.json``, ``bom.csv``).

Knows: the stock a part is cut or turned from, the hardware table's materials and densities,
and the BOM rows. May import :mod:`cadgen.hardware.specs` and the ground floor.
"""
from __future__ import annotations

import csv
import json
from pathlib import Path

from ..hardware.specs import GearSpec, PinSpec, PlateSpec, SpacerSpec

__all__ = ["BOM_CSV_COLUMNS", "bom_rows", "material_of", "stock_of", "write_bom"]

BOM_CSV_COLUMNS = ["no", "item", "quantity", "material", "stock", "stock_thickness_mm", "volume_mm3",
                   "mass_g", "total_mass_g", "parts", "description"]


def stock_of(spec) -> tuple[str, float | None]:
    if isinstance(spec, PlateSpec):
        return f"plate {spec.thickness:g} mm", spec.thickness
    if isinstance(spec, PinSpec):
        return f"round bar D{spec.diameter:g} x {spec.length:g} mm", spec.diameter
    if isinstance(spec, SpacerSpec):
        return f"tube D{spec.outer_diameter:g}/{spec.inner_diameter:g} x {spec.length:g} mm", spec.length
    if isinstance(spec, GearSpec):
        k = spec.kwargs()
        what = "internal spur gear" if spec.kind == "ring" else "spur gear"
        return f"{what} m{k['module']:g} z{k['teeth']} b{k['face_width']:g} mm", k["face_width"]
    return "", None


def material_of(design, spec) -> tuple[str, float]:
    """(material name, density g/cm^3) of a part: pins from ``pin_material``, the rest ``material``."""
    hw = design.hardware
    if isinstance(spec, PinSpec):
        return hw.pin_material, hw.pin_density
    return hw.material, hw.density


def bom_rows(design, items) -> dict:
    rows = []
    total = 0.0
    for it in items:
        mat, rho = material_of(design, it.spec)
        stock, thick = stock_of(it.spec)
        vol = it.props["volume"]
        mass = vol * rho / 1000.0   # mm^3 * g/cm^3 / 1000 = g
        total += mass * it.quantity
        rows.append({"no": len(rows) + 1, "item": it.name, "quantity": it.quantity, "material": mat, "density_g_cm3": rho,
                     "stock": stock, "stock_thickness_mm": thick, "volume_mm3": round(vol, 6),
                     "mass_g": round(mass, 6), "total_mass_g": round(mass * it.quantity, 6),
                     "parts": list(it.instances), "description": it.description,
                     "family": it.spec.family, "spec_hash": it.hash})
    return {"design": design.name, "items": rows, "total_mass_g": round(total, 6)}


def write_bom(folder: Path, bom: dict) -> list[str]:
    """Write ``bom.json`` and ``bom.csv`` into ``folder``; returns their relative names."""
    with open(folder / "bom.json", "w") as fh:
        json.dump(bom, fh, indent=1)
    with open(folder / "bom.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=BOM_CSV_COLUMNS, extrasaction="ignore")
        wr.writeheader()
        for row in bom["items"]:
            wr.writerow({**row, "parts": " ".join(row["parts"])})
    return ["bom.json", "bom.csv"]

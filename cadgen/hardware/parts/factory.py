"""Dispatch a plain part spec from :mod:`cadgen.hardware.layout` to its builder: ``make_part(spec)``."""
from __future__ import annotations

from build123d import Part

from ..specs import GearSpec, HubSpec, KeySpec, PinSpec, PlateSpec, SpacerSpec, StandardSpec

__all__ = ["make_part", "make_planet", "make_ring"]


def make_ring(spec: GearSpec) -> Part:
    from .gears import RingGearSpec, make_ring_gear
    return make_ring_gear(RingGearSpec(**spec.kwargs()))


def make_planet(spec: GearSpec) -> Part:
    """The planet gear with the extra through holes (plate screws) of the layout, cut in its
    section before the one extrusion."""
    from .gears import PlanetGearSpec, make_planet_gear
    part = make_planet_gear(PlanetGearSpec(**spec.kwargs()), holes=[(h.x, h.y, h.d) for h in spec.holes])
    if len(part.solids()) != 1:
        raise RuntimeError("planet gear: screw holes broke the solid")
    return part


def make_part(spec) -> Part:
    """The solid of a plain spec; every builder checks it (BRepCheck) and raises when invalid."""
    if isinstance(spec, PlateSpec):
        from .links import make_plate
        return make_plate(spec)
    if isinstance(spec, PinSpec):
        from .pins import make_pin
        return make_pin(spec)
    if isinstance(spec, SpacerSpec):
        from .pins import make_spacer
        return make_spacer(spec)
    if isinstance(spec, GearSpec):
        return make_ring(spec) if spec.kind == "ring" else make_planet(spec)
    if isinstance(spec, HubSpec):
        from .elements import make_hub
        return make_hub(spec)
    if isinstance(spec, KeySpec):
        from .elements import make_key
        return make_key(spec)
    if isinstance(spec, StandardSpec):
        from .elements import make_standard
        return make_standard(spec)
    raise TypeError(f"no builder for {type(spec).__name__}")

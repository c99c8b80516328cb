"""Turned parts: joint pins, the input shaft, the tracer pin (stylus), spacers and washers."""
from __future__ import annotations

from build123d import Axis, Cylinder, Part, Pos, chamfer

from ..specs import PinSpec, SpacerSpec

__all__ = ["make_pin", "make_spacer"]


def make_pin(spec: PinSpec) -> Part:
    """A cylindrical pin on the z axis, ``0 <= z <= length``, both end edges chamfered."""
    r = spec.diameter / 2
    part = Pos(0, 0, spec.length / 2) * Cylinder(r, spec.length)
    c = min(spec.chamfer, 0.25 * r, 0.25 * spec.length)
    if c > 0:
        part = chamfer(part.edges().filter_by(Axis.Z, reverse=True), c)
    part = Part(part.wrapped) if not isinstance(part, Part) else part
    if not part.is_valid:
        raise RuntimeError("pin: OCCT produced an invalid solid")
    return part


def make_spacer(spec: SpacerSpec) -> Part:
    """A tube on the z axis, ``0 <= z <= length``."""
    outer = Pos(0, 0, spec.length / 2) * Cylinder(spec.outer_diameter / 2, spec.length)
    inner = Pos(0, 0, spec.length / 2) * Cylinder(spec.inner_diameter / 2, spec.length * 1.5)
    part = outer - inner
    if not part.is_valid or part.volume <= 0:
        raise RuntimeError("spacer: OCCT produced an invalid solid")
    return part

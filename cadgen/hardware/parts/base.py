"""The base plate: both fixed pivots (or the shaft bearing and the ring mount) and mounting holes.

A flat plate like the links (see :mod:`cadgen.hardware.parts.links`); its own frame has the base's
bottom face at z = 0 (the layout places its top face at world z = 0).
"""
from __future__ import annotations

from ..specs import PlateSpec

from .links import make_plate

__all__ = ["make_base"]


def make_base(spec: PlateSpec):
    return make_plate(spec)

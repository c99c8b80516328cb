"""The same parts as a CadQuery assembly on the same OCP: ``to_cadquery(design)``.

Each part is built by cadgen's builders (or read from a build cache), wrapped as a
``cq.Shape`` without copying, and placed at the design's start pose with its name and colour.
Knows: CadQuery's assembly API. May import the export stage's cache and items,
:mod:`cadgen.hardware.layout`, and lazily cadquery and OCP.
"""
from __future__ import annotations

from pathlib import Path

from ..hardware.layout import layout, start_transforms
from .cache import PartCache
from .formats import matrix_to_location
from .pipeline import items

__all__ = ["to_cadquery"]


def _location(M):
    import cadquery as cq
    return cq.Location(matrix_to_location(M).wrapped)


def to_cadquery(design, *, cache_dir: str | Path | None = None, theta: float | None = None):
    """A ``cq.Assembly`` named after the design with one child per part instance.

    ``cache_dir``: an ``out/.cache`` folder to reuse built parts from; ``theta``: crank angle
    (rad) of the pose, default the design's start.
    """
    import cadquery as cq
    lay = layout(design)
    if theta is None:
        T = start_transforms(design)
    else:
        from ..hardware.layout import part_transforms
        T = {k: v[0] for k, v in part_transforms(design, [theta]).items()}
    pc = PartCache(Path(cache_dir) if cache_dir else Path("."), enabled=cache_dir is not None)
    item_of = {n: it for it in items(lay) for n in it.instances}
    asm = cq.Assembly(name=design.name)
    for name, p in lay.parts.items():
        part = pc.shape(item_of[name])
        shape = cq.Shape.cast(part.wrapped)
        asm.add(shape, name=name, loc=_location(T[name]), color=cq.Color(*p.colour))
    return asm

"""A design's parts as collision bodies, ready to move: the design level's view of the engine.

design -> :func:`cadgen.hardware.layout.layout` (part specs, z layers, pairs) -> meshes of the
built parts (the part cache of :mod:`cadgen.export.pipeline`: a part already built by ``cadgen
build`` is loaded from ``out/.cache/parts/<spec hash>/part-<mesh key>.npz``; a missing one is
built and stored there in the same files, so ``cadgen build`` reuses it) ->
:class:`~cadgen.validation.bodies.Body` -> transforms from
:func:`cadgen.hardware.layout.part_transforms` over the poses -> engine pairs with the
thresholds of ``[checks]``; and the pins in their bores (the fits of the layout).

Knows designs, layouts and part specs. May import export, hardware, the ground floor and the
engine modules of :mod:`cadgen.validation`. Units: mm; crank angles in rad.
"""
from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from ..errors import DesignError
from ..export.pipeline import part_meshes as cached_meshes
from ..hardware.layout import GearSpec, Hole, PinSpec, PlateSpec, SpacerSpec, layout, part_transforms
from ..hardware.specs import StandardSpec
from ..limits import MAX_POSES
from .bodies import Body, Pair

__all__ = ["Assembly", "assemble", "assembly_transforms", "part_meshes", "mesh_tolerance", "alias_body",
           "poses_of", "motion_pairs", "pin_bores", "coaxial_hole", "REVOLVED", "is_revolved",
           "unrevolved_slabs"]

#: part specs that are surfaces of revolution about their own z axis (pins, shafts, spacers),
#: unless a machined feature breaks the symmetry (:func:`is_revolved`)
REVOLVED = (PinSpec, SpacerSpec)
#: bought parts that are solids of revolution about their own z axis where anything can touch
#: them (an ISO 7379 shoulder screw: head, shoulder, thread; its socket is entered by nothing;
#: the rings of a deep groove ball bearing: bd_warehouse revolves each ring's profile, groove
#: included, and the rolling elements are not modelled)
REVOLVED_STANDARD = ("iso7379", "bearing_outer", "bearing_inner")


def is_revolved(spec) -> bool:
    """True for a surface of revolution about its own z axis: spacers, pins without a keyseat
    or a flat (ring grooves are turned, so they keep the symmetry), shoulder screws."""
    if isinstance(spec, PinSpec):
        return not (spec.keyseat or spec.flat)
    if isinstance(spec, StandardSpec):
        return spec.kind in REVOLVED_STANDARD
    return isinstance(spec, REVOLVED)


def unrevolved_slabs(spec) -> tuple[tuple[float, float], ...]:
    """The z slabs (own frame, mm) outside which a pin or shaft with a keyseat or a flat is still
    a surface of revolution about its own z axis (the keyseat and the flat are cut only within
    their z0..z1; grooves and chamfers are turned); () for every other part."""
    if not isinstance(spec, PinSpec) or is_revolved(spec):
        return ()
    return tuple((float(f[0]), float(f[1])) for f in (spec.keyseat, spec.flat) if f)


@dataclass
class Assembly:
    """A design's parts as meshes, ready to move.

    ``lay`` is ``layout(design)``, the layout the meshes were built from (defects such as a
    part out of phase or on the wrong layer are design keys, so they are in the layout).
    Transforms: :func:`assembly_transforms`.
    """

    design: object
    lay: object
    meshes: dict
    bodies: dict
    mesh_tolerance: float
    timings: dict = field(default_factory=dict)

    @property
    def revolved(self) -> set[str]:
        return {n for n, p in self.lay.parts.items() if is_revolved(p.spec)}

    @property
    def partly_revolved(self) -> dict[str, tuple[tuple[float, float], ...]]:
        """name -> the z slabs (own frame) of its keyseat / flat, for pins and shafts that are
        surfaces of revolution outside them (:func:`unrevolved_slabs`)."""
        out = {}
        for n, p in self.lay.parts.items():
            slabs = unrevolved_slabs(p.spec)
            if slabs:
                out[n] = slabs
        return out


def mesh_tolerance(design) -> float:
    """Largest distance (mm) of a mesh from its true surface: the chordal tolerance
    ``checks.mesh_linear``: by construction for prisms and re-meshed torus bands, by OCCT's
    deflection for the other faces (measured at the default angular tolerance; at coarse ones
    OCCT was found to leave tori farther out, see docs/check.md)."""
    return float(design.checks.mesh_linear)


def part_meshes(design, lay, out: str | Path = "out", *, cache: bool = True) -> dict:
    """name -> trimesh of every part of ``lay`` at the design's mesh tolerance (the part cache
    of :func:`cadgen.export.pipeline.part_meshes`); instances of one spec share one mesh."""
    meshes, by_arrays = {}, {}
    for name, (v, f) in cached_meshes(design, lay, out, cache=cache, by="part").items():
        key = (id(v), id(f))
        if key not in by_arrays:
            by_arrays[key] = trimesh.Trimesh(vertices=v, faces=f, process=False)
        meshes[name] = by_arrays[key]
    return meshes


def assemble(design, out: str | Path = "out", *, cache: bool = True) -> Assembly:
    """Meshes and collision bodies of every part (built parts come from the cache)."""
    t0 = time.perf_counter()
    lay = layout(design)
    meshes = part_meshes(design, lay, out, cache=cache)
    t1 = time.perf_counter()
    by_mesh: dict[int, object] = {}
    bodies = {}
    for name, m in meshes.items():
        proto = by_mesh.get(id(m))
        if proto is None:
            bodies[name] = by_mesh[id(m)] = Body(name=name, mesh=m)
        else:  # same mesh (one spec, several instances): share the collision structures
            bodies[name] = alias_body(proto, name)
    t2 = time.perf_counter()
    return Assembly(design=design, lay=lay, meshes=meshes, bodies=bodies,
                    mesh_tolerance=mesh_tolerance(design),
                    timings={"meshes_s": t1 - t0, "bodies_s": t2 - t1})


def alias_body(body: Body, name: str) -> Body:
    """A Body sharing another's mesh and collision structures under another name."""
    b = copy.copy(body)
    object.__setattr__(b, "name", name)
    return b


def assembly_transforms(asm: Assembly, theta) -> dict[str, np.ndarray]:
    """World transform (n, 4, 4) of every part at crank angles ``theta`` (rad), from the layout."""
    return part_transforms(asm.design, theta)


def poses_of(design, n: int | None = None) -> np.ndarray:
    """Crank angles (rad): ``n`` (default ``checks.samples``) over a full turn when the crank
    turns fully (the Cardan carrier always), else over the design interval (ends included)."""
    lay = layout(design)
    key = "checks.samples" if n is None else "--poses"
    n = int(design.checks.samples if n is None else n)
    if not 1 <= n <= MAX_POSES:
        raise DesignError(key, f"must be in 1..{MAX_POSES}, got {n}")
    lo, hi = lay.sweep
    if abs((hi - lo) - 2 * math.pi) < 1e-12:
        return lo + np.arange(n) * (2 * math.pi / n)
    return np.linspace(lo, hi, n) if n > 1 else np.array([lo])


def motion_pairs(asm: Assembly) -> list[Pair]:
    """The engine's pairs of the layout, with the thresholds of ``[checks]``."""
    chk = asm.design.checks
    out = []
    for p in asm.lay.pairs:
        out.append(Pair(a=p.a, b=p.b, kind=p.relation,
                        min_clearance=chk.min_clearance if p.relation == "free" else None,
                        max_interference_volume=chk.max_interference_volume))
    return out


def pin_bores(asm: Assembly) -> dict:
    """(pin part, bored part) -> (pin diameter, bore diameter) for every pin/shaft in a hole."""
    lay = asm.lay
    out = {}
    for p in lay.pairs:
        if p.relation != "joint":
            continue
        for pin, other in ((p.a, p.b), (p.b, p.a)):
            ps, os_ = lay.parts[pin].spec, lay.parts[other].spec
            if not isinstance(ps, PinSpec) or isinstance(os_, PinSpec):
                continue
            if isinstance(os_, SpacerSpec):
                out[(pin, other)] = (ps.diameter, os_.inner_diameter)
            elif isinstance(os_, (PlateSpec, GearSpec)):
                holes = list(os_.holes)
                if isinstance(os_, GearSpec) and "bore_diameter" in os_.kwargs():
                    holes.append(Hole(0.0, 0.0, os_.kwargs()["bore_diameter"], "bore"))
                tag = p.via.split()[-1] if p.via else ""
                cand = [h for h in holes if tag and tag in h.role] or holes
                # the hole whose centre is on the pin axis at the start pose
                out[(pin, other)] = (ps.diameter, coaxial_hole(asm, pin, other, cand))
    return out


def coaxial_hole(asm: Assembly, pin: str, other: str, holes) -> float:
    """Diameter (mm) of the hole of ``holes`` (in ``other``'s frame) nearest the pin's axis at the
    start pose; nan when there is none."""
    T = assembly_transforms(asm, np.array([asm.lay.start]))
    M = np.linalg.inv(T[other][0]) @ T[pin][0]
    x, y = M[0, 3], M[1, 3]
    best = min(holes, key=lambda h: math.hypot(h.x - x, h.y - y)) if holes else None
    return best.d if best is not None else math.nan

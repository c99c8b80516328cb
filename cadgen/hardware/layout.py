"""The one bridge from a design + its kinematics to plain part specs (no CAD imports).

``layout(design)`` (cached), the part transforms over crank angles, and the layout's vocabulary
(the specs of :mod:`cadgen.hardware.specs`, the data of :mod:`cadgen.hardware.model`), re-exported.
The layouts themselves: :mod:`cadgen.hardware.fourbar_layout`, :mod:`cadgen.hardware.cardan_layout`
(on :mod:`cadgen.hardware.builder`). Imports the design, the kinematics (through the design's
mechanism) and those modules; no CAD or mesh library.

Everything a part builder, an exporter or the motion checker needs is here as plain frozen
data: part specs (sizes in mm), z layers, pin lengths, the transform of each part's own frame
at any crank angle, and the list of part pairs with their relation.

Frames: every part is built in its own frame with its material on ``0 <= z <= height``;
``part_transforms`` gives the 4x4 matrix taking that frame to the world at each crank angle.
World: the base plate's top face is z = 0; four-bar pivots A0 = (0, 0), B0 = (ground, 0);
the Cardan ring centre O = (0, 0).

Link frames: crank origin A0, +x towards A; coupler origin A, +x towards B (so the tracer is at
its design (u, v)); walker origin B0, +x towards B; carrier origin O, +x towards the planet
centre; planet and tracer plate: the planet's own frame (a tooth on +x, see
:mod:`cadgen.standards.involute`); pins, spacers: origin on the pin axis.

Stacking (z layers, bottom up; gap ``hardware.layer_gap`` between all stacked parts; every
link above the input hub's collar, ``hardware.hub_length`` - ``link_thickness``, see
:mod:`cadgen.hardware.drive`; a pin end held by a DIN 471 ring is its groove width + land):
four-bar: base, then crank / walker / coupler in the first order (of all six) in which every
link stays clear of each pin stack that passes through its layer over the whole motion (the
full turn if the crank turns fully, else the design interval); the coupler on top is tried
first so the tracer pin points up into free space. ``hardware.layer_order`` replaces the search
by the designer's order, honoured as given (links may share a layer; what does not clear is a
warning, never a silent fix). Pin stacks of different joints are then kept apart
(:func:`~cadgen.hardware.builder.revolved_clearance`: spacers reduced, facing pin ends refused naming
``hardware.pin_protrusion``). Cardan: base, carrier, gears (the ring
raised on spacers), tracer plate: the tracer pin is on the top layer, pointing up, so it never
passes through the carrier's layer, and the carrier runs below the ring's teeth.
"""
from __future__ import annotations

import numpy as np

from .cardan_layout import cardan_layout, planet_phase
from .fourbar_layout import fourbar_layout
from .model import COLOURS, Body, Layout, PartLayout, PartPair, Placement
from .specs import (Arc, GearSpec, Hole, Line, PinSpec, PlateSpec, SpacerSpec, hull_outline,
                    link_outline, outline_polygon, plate_outline)

__all__ = ["layout", "part_transforms", "start_transforms", "part_pairs", "spec_of", "planet_phase",
           "Layout", "PartLayout", "PartPair", "Placement", "Body", "COLOURS", "Arc", "GearSpec",
           "Hole", "Line", "PinSpec", "PlateSpec", "SpacerSpec", "hull_outline", "link_outline",
           "outline_polygon", "plate_outline"]

_CACHE: dict[str, Layout] = {}


def layout(design) -> Layout:
    """The layout of a design (cached by the design's digest)."""
    key = design.digest
    if key not in _CACHE:
        _CACHE[key] = fourbar_layout(design) if design.kind == "fourbar" else cardan_layout(design)
    return _CACHE[key]


def _mat(x, y, z, ang) -> np.ndarray:
    """(n, 4, 4) matrices: rotation ang (rad) about z, then translation (x, y, z)."""
    x, y, ang = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(ang, float))
    n = x.shape[0]
    m = np.zeros((n, 4, 4))
    c, s = np.cos(ang), np.sin(ang)
    m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1] = c, -s, s, c
    m[:, 2, 2] = m[:, 3, 3] = 1.0
    m[:, 0, 3], m[:, 1, 3], m[:, 2, 3] = x, y, z
    return m


# ----------------------------------------------------------------------------- transforms
def part_transforms(design, theta) -> dict[str, np.ndarray]:
    """World transform (n, 4, 4) of every part's own frame at crank angles ``theta`` (rad, (n,)).

    nan where the linkage does not assemble at that angle.
    """
    lay = layout(design)
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    n = th.shape[0]
    zero = np.zeros(n)
    out = {}
    if lay.kind == "fourbar":
        m = design.mechanism().motion(th)
        d = design.linkage.ground
        pts = {"A0": zero + 0j, "B0": zero + complex(d, 0), "A": m.A, "B": m.B,
               "T": m.tracer.position}
        ang = {"crank": th, "coupler": m.theta3, "walker": m.theta4}
        ref = {"crank": pts["A0"], "coupler": m.A, "walker": pts["B0"]}
        bad = ~m.ok
    else:
        mo = design.mechanism().motion(th)
        ph = planet_phase(design)
        pts = {"O": zero + 0j, "A": mo.A, "T": mo.tracer.position}
        ang = {"carrier": th, "planet": mo.planet_angle + ph}
        ref = {"carrier": pts["O"], "planet": mo.A}
        bad = np.zeros(n, bool)
    for name, p in lay.parts.items():
        mot = p.motion
        if mot.body is Body.POINT:
            q = pts[mot.joint]
            M = _mat(q.real, q.imag, p.z, zero)
        elif mot.body is Body.FIXED:
            x, y = mot.at or (0.0, 0.0)
            M = _mat(zero + x, zero + y, p.z, zero)
        else:
            q = ref[mot.body.value]
            M = _mat(q.real, q.imag, p.z, ang[mot.body.value])
        if bad.any():
            M[bad] = np.nan
        out[name] = M
    return out


def start_transforms(design) -> dict[str, np.ndarray]:
    """(4, 4) transforms at the design's start pose."""
    return {k: v[0] for k, v in part_transforms(design, [design.motion.start]).items()}


def part_pairs(design) -> tuple[PartPair, ...]:
    return layout(design).pairs


def spec_of(design, name: str):
    return layout(design).parts[name].spec

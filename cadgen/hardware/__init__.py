"""cadgen.hardware: a design -> its parts as plain specs, laid out in z, with their transforms.

Knows the part specs and outlines (:mod:`.specs`), the layout data and typed placements
(:mod:`.model`), the stacking of four-bars and Cardan pairs (:mod:`.builder`,
:mod:`.fourbar_layout`, :mod:`.cardan_layout`), the machine elements (the drive and the shaft's
bearing and ring :mod:`.drive`, the fasteners and fitted holes :mod:`.fasteners`), ``layout()`` and the part transforms
(:mod:`.layout`), and the CAD part builders (:mod:`.parts`). May import the design, analysis,
kinematics, standards and the ground floor; the layout and the specs import no CAD library, and
the part builders see only the specs. Importing this package loads no CAD library (the builders
are :mod:`cadgen.hardware.parts`, imported by whoever builds).
"""
from .layout import (COLOURS, Arc, Body, GearSpec, Hole, Layout, Line, PartLayout, PartPair, PinSpec,
                     Placement, PlateSpec, SpacerSpec, hull_outline, layout, link_outline,
                     outline_polygon, part_pairs, part_transforms, planet_phase, plate_outline,
                     spec_of, start_transforms)

__all__ = ["COLOURS", "Arc", "Body", "GearSpec", "Hole", "Layout", "Line", "PartLayout", "PartPair",
           "PinSpec", "Placement", "PlateSpec", "SpacerSpec", "hull_outline", "layout",
           "link_outline", "outline_polygon", "part_pairs", "part_transforms", "planet_phase",
           "plate_outline", "spec_of", "start_transforms"]

"""Loads and strength at speed: masses, kinetostatics over the cycle, strength, sizing.

Knows: the materials table (:mod:`.materials`, each value with its source), the mass
properties of every moving part (:mod:`.inertia`: from the built solids' recorded properties
when the caller passes them, else a CAD-free estimate from the layout's plain part specs), the
Newton-Euler kinetostatics of the four-bar and the Cardan pair vectorised over poses
(:mod:`.kinetostatics`: joint reactions, input torque and power, shaking force and moment,
speed fluctuation and flywheel), the strength checks of pins, links, gear teeth, the input
shaft and the drive connection (:mod:`.strength`), the standard-size search of
``cadgen size`` (:mod:`.sizing`) and the result with its verdicts (:mod:`.result`).

May import the design, the kinematics, the standards and the hardware layout (plain specs);
pure numpy: never a CAD or mesh library, never export, validation or anything above it.
"""
from __future__ import annotations

from .inertia import BodyMass, PartMass, body_masses, part_masses
from .kinetostatics import Kinetostatics, kinetostatics
from .materials import Material, material, materials
from .result import LoadsResult, analyze_loads

__all__ = ["BodyMass", "PartMass", "body_masses", "part_masses", "Kinetostatics", "kinetostatics",
           "Material", "material", "materials", "LoadsResult", "analyze_loads"]

"""One frozen set of numerical tolerances used across cadgen.

Lengths in mm, angles in rad. Kinematic code compares against these, never against ad-hoc
literals, so a change of policy happens in one place.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class Tolerances:
    #: geometric zero for lengths (mm): closer than this counts as coincident / collinear
    length: float = 1e-9
    #: relative zero for dimensionless ratios (e.g. a Barker T_i divided by the longest link)
    relative: float = 1e-9
    #: |sin(transmission angle)| below this is a toggle: velocities are not defined there
    toggle: float = 1e-9
    #: |omega| below this (rad/s at 1 rad/s input) is a translation: the pole is at infinity
    omega: float = 1e-12
    #: crank-angle margin (rad) by which an event must lie inside an interval to count as inside
    angle: float = 1e-9
    #: default tessellation tolerances for exported meshes (mm, rad)
    mesh_linear: float = 0.01
    mesh_angular: float = 0.1


TOL = Tolerances()

"""The kinematics stage: exact, vectorised planar kinematics of the four-bar and the Cardan gear
pair (the one loop solution :func:`.loop.solve_loop`, rigid-body motion, instantaneous
invariants, straightness, joint play, a numba bulk kernel in :mod:`.fast`). Pure numpy / numba:
it knows no designs, TOML, CAD or meshes and imports only :mod:`cadgen.standards` and the ground
floor (planar, tolerances, errors, limits). :mod:`.fast` is not imported here, so importing the
package never loads numba.
"""
from .body import BodyMotion, PointMotion
from .cardan import CardanMotion, CardanPair
from .extrema import Extremum, extrema
from .fourbar import Classification, Event, FourBar, FourBarMotion, branch_sign
from .invariants import InstantGeometry, fourbar_poles, inflection_diameter, instant_geometry
from .loop import LoopSolution, cos_transmission, solve_loop
from .states import Branch, PoseState
from .straightness import (Interval, StraightnessResult, Zone, longest_interval_within,
                           minimum_zone, straightness, velocity_variation)

__all__ = ["BodyMotion", "PointMotion", "CardanPair", "CardanMotion", "FourBar", "FourBarMotion",
           "Classification", "Event", "branch_sign", "Branch", "PoseState", "LoopSolution",
           "solve_loop", "cos_transmission", "InstantGeometry", "instant_geometry",
           "inflection_diameter", "fourbar_poles", "Extremum", "extrema", "Zone", "StraightnessResult",
           "Interval", "minimum_zone", "straightness", "velocity_variation",
           "longest_interval_within"]

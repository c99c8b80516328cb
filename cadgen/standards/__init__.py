"""cadgen.standards: the engineering standards the stages size parts by, as pure calculators.

Knows ISO 286 fits (:mod:`.fits`), involute spur-gear formulas and one gear's tooth geometry
(:mod:`.involute`), the Cardan internal gear pair (:mod:`.gear_pair`) and the machine-element
tables (:mod:`.elements`: screws, nuts, washers, set screws, DIN 471 rings, DIN 6885 keys, from
bd_warehouse's data files, read without importing it). Knows no linkage, no
design file and no CAD; imports only numpy, the standard library and the ground floor (:mod:`cadgen.errors`). A
parameter out of its domain raises :class:`cadgen.errors.ParameterError` naming the parameter.
"""
from .fits import Fit, fit, parse_fit
from .gear_pair import (GearPairResult, GearPairSpec, InterferenceReport, internal_interference,
                        planet_phase_for_mesh, planet_pose)
from .involute import (ToothGeometry, involute_flank_points, is_undercut,
                       min_profile_shift_no_undercut, roll_angle_at, split_backlash)

__all__ = ["Fit", "fit", "parse_fit", "GearPairResult", "GearPairSpec", "InterferenceReport",
           "internal_interference", "planet_phase_for_mesh", "planet_pose", "ToothGeometry",
           "involute_flank_points", "is_undercut", "min_profile_shift_no_undercut", "roll_angle_at",
           "split_backlash"]

"""The validation stage: built parts moved by the kinematics, checked at every sampled pose
(``cadgen check``). Two levels. The generic engine (:mod:`~cadgen.validation.engine` with
:mod:`~.meshes`, :mod:`~.bodies`, :mod:`~.queries`, :mod:`~.reports`, :mod:`~.backlash`,
:mod:`~.continuity`) sees only meshes, per-pose rigid transforms (and a callable giving them
between poses) and pair lists, and returns interference volumes, measured least distances,
between-poses certificates, verdicts and backlash; it may import numpy, trimesh, manifold3d and python-fcl, never
kinematics, design, hardware, export or a CAD kernel (an import-linter contract). The design
level (:mod:`~.assembly`, :mod:`~.motion`, :mod:`~.verdicts`, :mod:`~.outputs`,
:mod:`~.design_check`) wires a design to it: part meshes from the export stage's cache,
transforms from the hardware layout, thresholds from ``[checks]``, the fits at both extremes, the
tracer's error budget and the involute backlash (:mod:`cadgen.analysis.budget`,
:mod:`cadgen.analysis.gearing`), the plate (:mod:`~.plate`); it
may import export, hardware, analysis, design, kinematics, standards and the ground floor.
Nothing below the commands, report and sweep stages imports validation.
"""
from ..analysis.budget import tracer_budget
from .assembly import Assembly, assemble, assembly_transforms, poses_of
from .backlash import Backlash, Reach, circumferential_backlash, rotational_backlash
from .bodies import Body, Pair
from .continuity import Certificate, Motion, certify_pair, rate_bounds
from .design_check import check_design
from .engine import check_motion, check_motion_plain
from .meshes import manifold_to_trimesh, trimesh_to_manifold, watertight
from .motion import backlash_sweep, run_motion
from .outputs import write_json, write_junit, write_svg
from .reports import Check, MotionReport, PairReport
from .verdicts import CheckReport, Verdict

__all__ = [
    "check_design", "CheckReport", "Verdict", "write_json", "write_svg", "write_junit",
    "Assembly", "assemble", "assembly_transforms", "poses_of", "run_motion", "backlash_sweep",
    "tracer_budget",
    "Body", "Pair", "Motion", "Certificate", "certify_pair", "rate_bounds", "check_motion", "check_motion_plain", "Check", "PairReport", "MotionReport",
    "Backlash", "Reach", "rotational_backlash", "circumferential_backlash",
    "watertight", "trimesh_to_manifold", "manifold_to_trimesh",
]

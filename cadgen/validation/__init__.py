"""cadgen.validation: the generic motion engine (meshes, transforms and pair lists only) and the
design-level check (design_check)."""
from .backlash import Backlash, circumferential_backlash, rotational_backlash
from .bodies import Body, Pair
from .engine import check_motion, check_motion_plain
from .meshes import manifold_to_trimesh, trimesh_to_manifold, watertight
from .reports import Check, MotionReport, PairReport

__all__ = ["Body", "Pair", "check_motion", "check_motion_plain", "Check", "PairReport", "MotionReport",
           "Backlash", "rotational_backlash", "circumferential_backlash",
           "watertight", "trimesh_to_manifold", "manifold_to_trimesh"]

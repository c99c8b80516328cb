"""The export stage: a design's parts as files. It knows the part cache (keyed by the spec and
by the source of the part-building code, every file sealed with its SHA-256 and verified when
read), meshing at the design's tolerance, the STEP, STL, 3MF,
DXF and SVG writers, the bill of materials, the manifest and the atomic build of ``out/<name>/`` (:mod:`.folder`: the swap that keeps
``sweep/``, leftovers of killed builds);
plus the same parts as a CadQuery assembly. It may import :mod:`cadgen.hardware`,
:mod:`cadgen.analysis`, :mod:`cadgen.design`, :mod:`cadgen.kinematics`, :mod:`cadgen.standards`
and the ground floor (errors, fileio, planar, tolerances, limits, version); only
:mod:`cadgen.validation` and the stages above it import export. CAD and mesh libraries are
imported lazily, when a part must really be built, meshed or written.
"""
from .bom import bom_rows, material_of, stock_of
from .cache import PART_CODE, PartCache, code_hash, file_sha256, spec_hash
from .cq_bridge import to_cadquery
from .formats import FORMATS, STEP_TIMESTAMP, matrix_to_location, write_3mf
from .manifest import versions
from .meshes import mesh_key, mesh_prism, mesh_shape, mesh_tolerance, part_mesh, to_trimesh
from .outlines import drawing_of, write_dxf, write_svg
from .pipeline import KEEP_ON_REBUILD, BuildResult, Item, build, items, part_meshes

__all__ = ["FORMATS", "KEEP_ON_REBUILD", "PART_CODE", "STEP_TIMESTAMP", "BuildResult", "Item",
           "PartCache", "bom_rows", "build", "code_hash", "drawing_of", "file_sha256", "items",
           "material_of", "matrix_to_location", "mesh_key", "mesh_prism", "mesh_shape",
           "mesh_tolerance", "part_mesh", "part_meshes", "spec_hash", "stock_of", "to_cadquery",
           "to_trimesh", "versions", "write_3mf", "write_dxf", "write_svg"]

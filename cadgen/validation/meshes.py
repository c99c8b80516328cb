"""Mesh conversions of the validation engine: trimesh <-> manifold3d, trimesh -> fcl BVH, rigid
transforms for fcl, and watertightness.

Part of the generic engine: it knows triangle meshes and 4x4 homogeneous transforms only (mm),
never a linkage. It may import numpy, trimesh, manifold3d and python-fcl, nothing of cadgen.
"""
from __future__ import annotations

from typing import Iterable

import numpy as np

try:  # soft optional dependencies: fail with a message saying what to install
    import fcl
    import manifold3d
    import trimesh
except ImportError as exc:  # pragma: no cover - exercised only in a broken environment
    raise ImportError(
        "cadgen.validation.engine needs trimesh, manifold3d and python-fcl: "
        "pip install trimesh manifold3d python-fcl (they are in cadgen's pyproject.toml)"
    ) from exc

__all__ = [
    "trimesh_to_manifold",
    "manifold_to_trimesh",
    "measurable_manifold",
    "bvh_model",
    "bvh_of",
    "fcl_transform",
    "rigid_inverse",
    "watertight",
]


def trimesh_to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    """A manifold3d ``Manifold`` of a trimesh (vertices as float32, faces as uint32).

    The result's ``status()`` is not ``NoError`` when the mesh is not a closed 2-manifold.
    """
    return manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float32),
            tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint32),
        )
    )


def manifold_to_trimesh(m: manifold3d.Manifold) -> trimesh.Trimesh:
    """A trimesh of a manifold3d ``Manifold``; ``process=False`` keeps it watertight."""
    mm = m.to_mesh()
    return trimesh.Trimesh(
        vertices=np.asarray(mm.vert_properties, dtype=np.float64)[:, :3],
        faces=np.asarray(mm.tri_verts, dtype=np.int64),
        process=False,
    )


def measurable_manifold(mesh: trimesh.Trimesh) -> tuple[manifold3d.Manifold | None, bool]:
    """(the mesh's ``Manifold``, or None when manifold3d rejects it or it is empty;
    watertight: a closed, consistently oriented 2-manifold (trimesh) that manifold3d accepts)."""
    man = trimesh_to_manifold(mesh)
    ok = man.status() == manifold3d.Error.NoError and not man.is_empty()
    return (man if ok else None), bool(ok and mesh.is_watertight)


def bvh_model(mesh: trimesh.Trimesh) -> fcl.BVHModel:
    """An fcl bounding-volume hierarchy of the mesh (its own frame)."""
    return bvh_of(mesh.vertices, mesh.faces)


def bvh_of(vertices: np.ndarray, faces: np.ndarray) -> fcl.BVHModel:
    """An fcl bounding-volume hierarchy of triangles ``faces`` (m, 3) over ``vertices`` (n, 3)."""
    model = fcl.BVHModel()
    verts = np.ascontiguousarray(vertices, dtype=np.float64)
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    model.beginModel(len(verts), len(faces))
    model.addSubModel(verts, faces)
    model.endModel()
    return model


def fcl_transform(T: np.ndarray) -> fcl.Transform:
    """The fcl transform of a 4x4 rigid transform."""
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def rigid_inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms, shape (..., 4, 4)."""
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    out = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ t[..., None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def watertight(bodies: Iterable) -> dict[str, bool]:
    """name -> True when the mesh of the :class:`~cadgen.validation.bodies.Body` is a closed,
    consistently oriented 2-manifold (trimesh) that manifold3d accepts (so its volumes can be
    measured)."""
    return {b.name: b.watertight for b in bodies}

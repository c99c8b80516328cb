"""The engine's inputs: :class:`Body` (a rigid part: a triangle mesh and the collision
structures built once from it) and :class:`Pair` (two bodies to check, with thresholds).

Part of the generic engine: it knows meshes (mm, the body's own frame), never a linkage. It may
import numpy, trimesh, manifold3d, python-fcl, :mod:`cadgen.validation.meshes` and
:mod:`cadgen.validation.nearest`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import fcl
import manifold3d
import numpy as np
import trimesh

from .meshes import bvh_model, measurable_manifold
from .nearest import triangle_spheres

__all__ = ["Body", "Pair", "PairKind", "PAIR_KINDS"]

PairKind = Literal["free", "joint", "gear"]
PAIR_KINDS = ("free", "joint", "gear")


@dataclass(frozen=True, kw_only=True)
class Body:
    """A rigid part: a triangle mesh in the body's own frame (mm).

    ``layer_z`` is the z band (mm, body frame) the layout gives the part; when given it must
    contain the mesh (a part sticking out of its layer is a layout error, raised here). The
    pruning itself always uses the mesh's own extent, so a loose band costs nothing.

    The collision structures are built once and shared by every check: the bounding sphere
    and the xy hull here; the fcl BVH, the manifold3d Manifold (and ``watertight``), the 3-D
    convex hull, the triangle corners and the triangles' spheres on first use (aliases share
    them).
    """

    name: str
    mesh: trimesh.Trimesh
    layer_z: tuple[float, float] | None = None

    bvh: fcl.BVHModel = field(init=False, repr=False, compare=False)
    manifold: manifold3d.Manifold | None = field(init=False, repr=False, compare=False)
    #: the mesh's vertices (k, 3), body frame (mm)
    vertices: np.ndarray = field(init=False, repr=False, compare=False)
    #: bounding-sphere centre (3,) and radius, body frame (mm)
    sphere_centre: np.ndarray = field(init=False, repr=False, compare=False)
    sphere_radius: float = field(init=False, repr=False, compare=False)
    #: convex-hull vertices (k, 3), body frame: exact world AABBs under any rigid transform
    hull: np.ndarray = field(init=False, repr=False, compare=False)
    #: the xy projection's convex-hull vertices (k, 2) and the z extent of the mesh, body
    #: frame: the exact world AABB under a rotation about z (planar motion), with far fewer
    #: vertices than the 3-D hull
    hull_xy: np.ndarray = field(init=False, repr=False, compare=False)
    z_range: tuple[float, float] = field(init=False, repr=False, compare=False)
    #: the xy hull as 3-D points at the bottom of the z extent (k, 3), for the compiled
    #: box loop of parts turning about z (:func:`~cadgen.validation.queries.place`)
    base_hull: np.ndarray = field(init=False, repr=False, compare=False)
    radius_xy: float = field(init=False, repr=False, compare=False)
    #: triangle corners (F, 3, 3), body frame, for winding-number containment tests
    triangles: np.ndarray = field(init=False, repr=False, compare=False)
    #: the triangles' corners, centroids and bounding radii, body frame, for the bracket's point
    #: queries (:func:`cadgen.validation.nearest.nearest_point`: no BVH needed)
    tri_near: tuple = field(init=False, repr=False, compare=False)
    watertight: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("Body.name must be a non-empty string")
        mesh = self.mesh
        if not isinstance(mesh, trimesh.Trimesh):
            raise ValueError(f"body {self.name!r}: mesh must be a trimesh.Trimesh")
        if len(mesh.faces) == 0 or len(mesh.vertices) < 4:
            raise ValueError(f"body {self.name!r}: mesh is empty")
        verts = np.asarray(mesh.vertices, dtype=np.float64)
        if not np.all(np.isfinite(verts)):
            raise ValueError(f"body {self.name!r}: mesh has non-finite vertices")
        zlo, zhi = float(verts[:, 2].min()), float(verts[:, 2].max())
        if self.layer_z is not None:
            lo, hi = (float(v) for v in self.layer_z)
            if not lo <= hi:
                raise ValueError(f"body {self.name!r}: layer_z {self.layer_z} is not (low, high)")
            slack = 1e-6 * max(1.0, float(np.ptp(verts)))
            if zlo < lo - slack or zhi > hi + slack:
                raise ValueError(
                    f"body {self.name!r}: mesh spans z [{zlo:g}, {zhi:g}] mm, outside its "
                    f"layer_z [{lo:g}, {hi:g}] mm"
                )
            object.__setattr__(self, "layer_z", (lo, hi))
        lo3, hi3 = verts.min(axis=0), verts.max(axis=0)
        centre = 0.5 * (lo3 + hi3)
        radius = float(np.sqrt(((verts - centre) ** 2).sum(axis=1).max()))
        try:
            from scipy.spatial import ConvexHull
            hull_xy = verts[ConvexHull(verts[:, :2]).vertices, :2]
        except Exception:  # a degenerate projection (a part seen edge-on): every vertex
            hull_xy = verts[:, :2]
        object.__setattr__(self, "hull_xy", np.ascontiguousarray(hull_xy, dtype=np.float64))
        object.__setattr__(self, "z_range", (zlo, zhi))
        object.__setattr__(self, "base_hull", np.ascontiguousarray(
            np.c_[hull_xy, np.full(len(hull_xy), zlo)], dtype=np.float64))
        # radius about the vertical axis through the sphere (box) centre holding the mesh
        object.__setattr__(self, "radius_xy",
                           float(np.sqrt(((hull_xy - centre[:2]) ** 2).sum(axis=1).max()) * (1 + 1e-12)))
        object.__setattr__(self, "sphere_centre", centre)
        object.__setattr__(self, "vertices", np.ascontiguousarray(verts))
        object.__setattr__(self, "sphere_radius", radius)
        # built on first use and shared with aliases (copies under another name): the BVH, the
        # 3-D hull, the manifold and the triangle corners; a check forked into workers builds
        # in each worker only what that worker's pairs query
        object.__setattr__(self, "_lazy", {})

    def __getattr__(self, name: str):
        build = _LAZY.get(name)
        lazy = self.__dict__.get("_lazy")
        if build is None or lazy is None:
            raise AttributeError(name)
        if name not in lazy:
            lazy.update(build(self))
        return lazy[name]

    @property
    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """(centre (3,), radius) of a sphere containing the mesh, body frame, mm."""
        return self.sphere_centre.copy(), self.sphere_radius

    def winding_number(self, points: np.ndarray) -> np.ndarray:
        """Generalised winding number of the mesh at ``points`` (m, 3) in the body frame.

        About 1 inside a closed outward-oriented mesh and 0 outside. Shape (m,).
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        out = np.empty(len(p))
        for i, q in enumerate(p):
            d = self.triangles - q  # (F, 3, 3)
            a, b, c = d[:, 0], d[:, 1], d[:, 2]
            la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
            num = np.einsum("ij,ij->i", a, np.cross(b, c))
            den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc
                   + np.einsum("ij,ij->i", a, c) * lb + np.einsum("ij,ij->i", b, c) * la)
            out[i] = np.arctan2(num, den).sum() / (2.0 * math.pi)
        return out

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "triangles": int(len(self.mesh.faces)),
            "layer_z": None if self.layer_z is None else list(self.layer_z),
            "watertight": self.watertight,
            "bounding_radius": self.sphere_radius,
        }


def _hull(body: Body) -> dict:
    verts = body.vertices
    try:
        from scipy.spatial import ConvexHull
        return {"hull": np.ascontiguousarray(verts[ConvexHull(verts).vertices])}
    except Exception:  # flat or degenerate point set: all vertices still bound it
        return {"hull": verts}


def _manifold(body: Body) -> dict:
    man, tight = measurable_manifold(body.mesh)
    return {"manifold": man, "watertight": tight}


_LAZY = {
    "bvh": lambda b: {"bvh": bvh_model(b.mesh)},
    "hull": _hull,
    "manifold": _manifold,
    "watertight": _manifold,
    "triangles": lambda b: {"triangles": np.asarray(b.mesh.vertices, dtype=np.float64)[np.asarray(b.mesh.faces)]},
    "tri_near": lambda b: {"tri_near": triangle_spheres(b.mesh.vertices, b.mesh.faces)},
}


@dataclass(frozen=True, kw_only=True)
class Pair:
    """Two bodies to check against each other.

    * ``"free"``: not joined by design; must keep ``min_clearance`` (mm, required) at every pose;
    * ``"joint"``: a pin in its bore, modelled with its real clearance in the meshes; checked for
      interference like any pair, its least distance is reported as the radial clearance and
      checked against ``min_clearance`` when given;
    * ``"gear"``: a gear mesh; interference and least distance are reported, the distance is
      checked only when ``min_clearance`` is given (backlash: :func:`rotational_backlash`).

    Every pair is checked for interference: intersection volume <= ``max_interference_volume``
    (mm^3).
    """

    a: str
    b: str
    kind: PairKind
    min_clearance: float | None = None
    max_interference_volume: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in PAIR_KINDS:
            raise ValueError(f"pair ({self.a}, {self.b}): kind {self.kind!r} not one of {PAIR_KINDS}")
        if self.a == self.b:
            raise ValueError(f"pair ({self.a}, {self.b}): a body cannot be paired with itself")
        if self.kind == "free" and self.min_clearance is None:
            raise ValueError(f"pair ({self.a}, {self.b}): a 'free' pair needs min_clearance (mm)")
        if self.min_clearance is not None and not (
            math.isfinite(self.min_clearance) and self.min_clearance >= 0
        ):
            raise ValueError(f"pair ({self.a}, {self.b}): min_clearance must be >= 0 mm")
        if not (math.isfinite(self.max_interference_volume) and self.max_interference_volume >= 0):
            raise ValueError(f"pair ({self.a}, {self.b}): max_interference_volume must be >= 0")

    @property
    def label(self) -> str:
        return f"{self.a}|{self.b}"

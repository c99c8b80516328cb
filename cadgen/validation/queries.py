"""Query internals of the validation engine: the cheap lower bounds that prune pair-poses
(world bounding spheres and boxes of every body at every pose: numpy, and a small numba loop
for the boxes) and the
exact queries with their counters (fcl collide and distance, manifold3d intersection volume,
winding-number containment).

Part of the generic engine: it knows bodies (:class:`~cadgen.validation.bodies.Body`) and
transforms, never a linkage. It may import numpy, numba, python-fcl and
:mod:`cadgen.validation.bodies`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import fcl
import numpy as np
from numba import njit

from .bodies import Body

__all__ = ["Placed", "place", "lower_bounds", "Queries"]


@dataclass(frozen=True)
class Placed:
    """A body's world bounding spheres and boxes at every pose (:func:`place`)."""

    centre: np.ndarray  # (n, 3) world bounding-sphere centres
    lo: np.ndarray  # (n, 3) world AABB of the mesh
    hi: np.ndarray  # (n, 3)


def place(body: Body, T: np.ndarray) -> Placed:
    """World bounding sphere and exact world AABB of the mesh at every pose (the AABB of the
    convex-hull vertices under each transform: a compiled loop, no (n, k) temporaries)."""
    R, t = T[:, :3, :3], T[:, :3, 3]
    centre = np.einsum("nij,j->ni", R, body.sphere_centre) + t
    lo, hi = _world_aabb(np.ascontiguousarray(R), np.ascontiguousarray(t),
                         np.ascontiguousarray(body.hull))
    return Placed(centre, lo, hi)


@njit(cache=True)
def _world_aabb(R, t, hull):
    n, k = R.shape[0], hull.shape[0]
    lo = np.empty((n, 3))
    hi = np.empty((n, 3))
    for i in range(n):
        for ax in range(3):
            r0, r1, r2 = R[i, ax, 0], R[i, ax, 1], R[i, ax, 2]
            mn = np.inf
            mx = -np.inf
            for j in range(k):
                v = r0 * hull[j, 0] + r1 * hull[j, 1] + r2 * hull[j, 2]
                if v < mn:
                    mn = v
                if v > mx:
                    mx = v
            lo[i, ax] = mn + t[i, ax]
            hi[i, ax] = mx + t[i, ax]
    return lo, hi


def lower_bounds(pa: Placed, ra: float, pb: Placed, rb: float) -> dict[str, np.ndarray]:
    """Distance lower bounds over all poses, each (n,): sphere gap, box gap, z (layer) gap."""
    sphere = np.linalg.norm(pa.centre - pb.centre, axis=1) - ra - rb
    sep = np.maximum(pb.lo - pa.hi, pa.lo - pb.hi)  # (n, 3) per-axis box separation
    box = np.linalg.norm(np.maximum(sep, 0.0), axis=1)
    a_in_b = np.all((pa.lo >= pb.lo) & (pa.hi <= pb.hi), axis=1)
    b_in_a = np.all((pb.lo >= pa.lo) & (pb.hi <= pa.hi), axis=1)
    return {"sphere": sphere, "box": box, "z": sep[:, 2], "lb": np.maximum(sphere, box),
            "a_in_b": a_in_b, "b_in_a": b_in_a}


class Queries:
    """Per-call fcl objects (the BVHs are shared) and query counters."""

    def __init__(self) -> None:
        self.objs: dict[tuple[str, int], fcl.CollisionObject] = {}
        self.n = {"collide": 0, "distance": 0, "intersection": 0, "winding": 0}
        self.t = {"collide": 0.0, "distance": 0.0, "intersection": 0.0, "winding": 0.0}

    def obj(self, body: Body, slot: int) -> fcl.CollisionObject:
        key = (body.name, slot)
        o = self.objs.get(key)
        if o is None:
            o = self.objs[key] = fcl.CollisionObject(body.bvh, fcl.Transform())
        return o

    def collide(self, oa, ob) -> bool:
        t0 = time.perf_counter()
        hit = fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        self.t["collide"] += time.perf_counter() - t0
        self.n["collide"] += 1
        return hit

    def distance(self, oa, ob) -> float:
        t0 = time.perf_counter()
        d = fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())
        self.t["distance"] += time.perf_counter() - t0
        self.n["distance"] += 1
        return max(float(d), 0.0)

    def volume(self, a: Body, b: Body, M: np.ndarray) -> float:
        if a.manifold is None or b.manifold is None:
            return math.nan
        t0 = time.perf_counter()
        v = (a.manifold ^ b.manifold.transform(M[:3, :4])).volume()
        self.t["intersection"] += time.perf_counter() - t0
        self.n["intersection"] += 1
        return float(v)

    def inside(self, outer: Body, inner: Body, M_inner_in_outer: np.ndarray) -> bool:
        t0 = time.perf_counter()
        p = M_inner_in_outer[:3, :3] @ inner.mesh.vertices[0] + M_inner_in_outer[:3, 3]
        w = float(outer.winding_number(p[None])[0])
        self.t["winding"] += time.perf_counter() - t0
        self.n["winding"] += 1
        return abs(w) > 0.5

    def stats(self, wall: float) -> dict[str, float]:
        out = {f"n_{k}": float(v) for k, v in self.n.items()}
        out.update({f"t_{k}_s": v for k, v in self.t.items()})
        out["wall_s"] = wall
        return out

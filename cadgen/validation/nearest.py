"""The point of a triangle mesh nearest to a point, compiled: the bracket's point queries
(:meth:`cadgen.validation.queries.Queries._bracket_distance`) without an fcl BVH.

A query visits every triangle twice in one compiled loop each: first for the triangle whose
centroid is nearest (its nearest point gives a distance d), then, for every triangle whose
bounding sphere (centroid, farthest corner) comes within d, its nearest point (Ericson's
region test, *Real-Time Collision Detection* 5.1.5). No triangle is skipped that could hold a
nearer point, so the answer is the mesh's nearest point, as fcl's point-to-mesh distance gives
it (equal to 1e-12 mm on the shipped designs' meshes, tests/validation/test_nearest.py), at
about 20 us a query for a few thousand triangles against fcl's 60 us, and with nothing to build
but the triangles' spheres (fcl's BVH costs about 3 us a triangle, and a share of the check
that measures a mesh only by brackets never builds it).

Why not a library: trimesh's ``closest_point`` goes through an rtree of the triangles' boxes
(milliseconds a query), and fcl needs its BVH. Part of the generic engine: triangles and points
(mm, one frame), never a linkage. May import numpy and numba.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["TriangleSpheres", "triangle_spheres", "nearest_point"]

#: (corners (F, 3, 3), centroids (F, 3), sphere radii (F,)), all float64 and C-contiguous
TriangleSpheres = tuple


def triangle_spheres(vertices: np.ndarray, faces: np.ndarray) -> TriangleSpheres:
    """The triangles' corners, centroids and bounding radii (about the centroid, to the farthest
    corner, rounded up) for :func:`nearest_point`."""
    T = np.ascontiguousarray(np.asarray(vertices, dtype=np.float64)[np.asarray(faces)])
    C, R = _spheres(T)
    return T, C, R


@njit(cache=True)
def _spheres(T):
    n = T.shape[0]
    C = np.empty((n, 3))
    R = np.empty(n)
    for i in range(n):
        for a in range(3):
            C[i, a] = (T[i, 0, a] + T[i, 1, a] + T[i, 2, a]) / 3.0
        r2 = 0.0
        for k in range(3):
            e = (T[i, k, 0] - C[i, 0]) ** 2 + (T[i, k, 1] - C[i, 1]) ** 2 + (T[i, k, 2] - C[i, 2]) ** 2
            r2 = max(r2, e)
        R[i] = math.sqrt(r2) * (1 + 1e-12) + 1e-12
    return C, R


def nearest_point(tri: TriangleSpheres, p: np.ndarray) -> tuple[np.ndarray, float]:
    """(the mesh's point nearest to ``p`` (3,), its distance), both in the triangles' frame."""
    T, C, R = tri
    return _nearest(T, C, R, np.ascontiguousarray(p, dtype=np.float64))


@njit(cache=True)
def _on_triangle(px, py, pz, T, i):
    """The point of triangle i nearest to p (Ericson 5.1.5: the Voronoi regions in turn)."""
    ax, ay, az = T[i, 0, 0], T[i, 0, 1], T[i, 0, 2]
    bx, by, bz = T[i, 1, 0], T[i, 1, 1], T[i, 1, 2]
    cx, cy, cz = T[i, 2, 0], T[i, 2, 1], T[i, 2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az                                   # corner a
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz                                   # corner b
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz     # edge ab
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz                                   # corner c
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz     # edge ac
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz)   # edge bc
    den = 1.0 / (va + vb + vc)
    v, w = vb * den, vc * den
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w   # the face


@njit(cache=True)
def _nearest(T, C, R, p):
    px, py, pz = p[0], p[1], p[2]
    n = T.shape[0]
    seed, q = 0, np.inf
    for i in range(n):                       # the triangle with the nearest centroid
        dx, dy, dz = C[i, 0] - px, C[i, 1] - py, C[i, 2] - pz
        e = dx * dx + dy * dy + dz * dz
        if e < q:
            q, seed = e, i
    x, y, z = _on_triangle(px, py, pz, T, seed)
    d2 = (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2
    d = math.sqrt(d2)
    out = np.empty(3)
    out[0], out[1], out[2] = x, y, z
    for i in range(n):                       # every triangle whose sphere comes within d
        dx, dy, dz = C[i, 0] - px, C[i, 1] - py, C[i, 2] - pz
        lim = d + R[i]
        if dx * dx + dy * dy + dz * dz < lim * lim:
            x, y, z = _on_triangle(px, py, pz, T, i)
            e2 = (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2
            if e2 < d2:
                d2, d = e2, math.sqrt(e2)
                out[0], out[1], out[2] = x, y, z
    return out, d

"""Query internals of the validation engine: the cheap lower bounds that prune pair-poses
(world bounding spheres and boxes of every body at every pose, compiled loops; the per-pose
layer and ring bounds of :func:`refiner`) and the exact queries with their counters (fcl
collide and distance, the bracket, manifold3d intersection volume or the separating plane that
makes it 0, winding-number containment).

Part of the generic engine: it knows bodies (:class:`~cadgen.validation.bodies.Body`) and
transforms, never a linkage. It may import numpy, numba, python-fcl and
:mod:`cadgen.validation.bodies`, :mod:`cadgen.validation.meshes`,
:mod:`cadgen.validation.nearest` and :mod:`cadgen.validation.axial`.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import fcl
import numpy as np
from numba import njit

from .axial import inner_radius
from .bodies import Body
from .meshes import rigid_inverse
from .nearest import nearest_point

__all__ = ["Placed", "place", "lower_bounds", "Queries", "Slot", "plane_apart", "refiner"]


@dataclass(frozen=True)
class Placed:
    """A body's world bounding spheres and boxes at every pose (:func:`place`)."""

    centre: np.ndarray  # (n, 3) world bounding-sphere centres
    lo: np.ndarray  # (n, 3) world AABB of the mesh
    hi: np.ndarray  # (n, 3)
    #: for motions that only turn about z: the world xy of the body's vertical axis through its
    #: box centre (n, 2) and the radius about it that holds the mesh (a vertical cylinder)
    axis_xy: np.ndarray | None = None
    rxy: float = math.inf


def place(body: Body, T: np.ndarray) -> Placed:
    """World bounding sphere and exact world AABB of the mesh at every pose (the AABB of the
    convex-hull vertices under each transform: a compiled loop, no (n, k) temporaries)."""
    R, t = T[:, :3, :3], T[:, :3, 3]
    centre = R @ body.sphere_centre + t
    if np.abs(R[:, 2, 2] - 1.0).max() == 0.0 and not np.any(R[:, 2, :2]) and not np.any(R[:, :2, 2]):
        # rotations about z: x and y from the xy hull (far fewer points than the 3-D hull;
        # every pose directly), z the z extent shifted
        tc = np.ascontiguousarray(t)
        lo, hi = _world_aabb(np.ascontiguousarray(R), tc, body.base_hull)
        lo[:, 2] = body.z_range[0] + tc[:, 2]
        hi[:, 2] = body.z_range[1] + tc[:, 2]
        return Placed(centre, lo, hi, axis_xy=centre[:, :2], rxy=body.radius_xy)
    # poses with the same transform (a part at rest, a co-rotated pin) share one box
    uniq, inv = np.unique(T[:, :3, :].reshape(len(T), 12), axis=0, return_inverse=True)
    Ru = np.ascontiguousarray(uniq.reshape(-1, 3, 4)[:, :, :3])
    tu = np.ascontiguousarray(uniq.reshape(-1, 3, 4)[:, :, 3])
    lo, hi = _world_aabb(Ru, tu, np.ascontiguousarray(body.hull))
    inv = inv.ravel()
    return Placed(centre, lo[inv], hi[inv])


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
    """Distance lower bounds over all poses, each (n,): sphere gap, box gap (or, for motions
    turning about z only, the gap of the vertical cylinders holding the meshes where it is
    larger), z (layer) gap; and whether a's box lies in b's (``a_in_b``) and b's in a's. One
    compiled loop over the poses (numpy took about 0.4 ms a pair at 360 poses in 15 calls)."""
    cyl = pa.axis_xy is not None and pb.axis_xy is not None
    n = len(pa.centre)
    # C-contiguous float arrays throughout: one compiled specialization, one compile on a
    # fresh numba cache
    c = np.ascontiguousarray
    axa = c(pa.axis_xy) if cyl else np.zeros((n, 2))
    axb = c(pb.axis_xy) if cyl else np.zeros((n, 2))
    sphere, box, z, lb, a_in_b, b_in_a = _bounds(c(pa.centre), c(pb.centre), float(ra), float(rb), c(pa.lo),
                                                 c(pa.hi), c(pb.lo), c(pb.hi), axa, axb, float(pa.rxy),
                                                 float(pb.rxy), bool(cyl))
    return {"sphere": sphere, "box": box, "z": z, "lb": lb, "a_in_b": a_in_b, "b_in_a": b_in_a}


@njit(cache=True)
def _bounds(ca, cb, ra, rb, alo, ahi, blo, bhi, axa, axb, rxa, rxb, cyl):
    n = ca.shape[0]
    sphere, box, zgap, lb = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    a_in_b, b_in_a = np.empty(n, np.bool_), np.empty(n, np.bool_)
    for i in range(n):
        dx, dy, dz = ca[i, 0] - cb[i, 0], ca[i, 1] - cb[i, 1], ca[i, 2] - cb[i, 2]
        sphere[i] = np.sqrt(dx * dx + dy * dy + dz * dz) - ra - rb
        s2 = 0.0
        sz = 0.0
        ab, ba = True, True
        for k in range(3):
            sep = max(blo[i, k] - ahi[i, k], alo[i, k] - bhi[i, k])   # per-axis box separation
            if k == 2:
                sz = sep
            if sep > 0.0:
                s2 += sep * sep
            ab = ab and alo[i, k] >= blo[i, k] and ahi[i, k] <= bhi[i, k]
            ba = ba and blo[i, k] >= alo[i, k] and bhi[i, k] <= ahi[i, k]
        bx = np.sqrt(s2)
        if cyl:
            # two vertical cylinders holding the meshes: radial gap and z gap
            ex, ey = axa[i, 0] - axb[i, 0], axa[i, 1] - axb[i, 1]
            radial = max(np.sqrt(ex * ex + ey * ey) - rxa - rxb, 0.0)
            zz = max(sz, 0.0)
            bx = max(bx, np.sqrt(radial * radial + zz * zz))
        box[i], zgap[i] = bx, sz
        lb[i] = max(sphere[i], bx)
        a_in_b[i], b_in_a[i] = ab, ba
    return sphere, box, zgap, lb, a_in_b, b_in_a


class Slot:
    """A body placed for queries (:meth:`Queries.obj`): its rotation ``R`` (3, 3) and
    translation ``t`` (3,), and the fcl object, made (with the body's BVH) on the first fcl
    query and placed only when fcl is asked: the bracket reads the placement alone, so a body
    that only brackets measure builds no BVH."""

    __slots__ = ("body", "R", "t", "_obj", "_stale")

    def __init__(self, body: Body) -> None:
        self.body = body
        self.R, self.t = np.eye(3), np.zeros(3)
        self._obj = None
        self._stale = True

    def place(self, M: np.ndarray) -> None:
        """Place the body by the 4x4 rigid transform ``M`` (body frame -> the query's frame)."""
        M = np.asarray(M, dtype=np.float64)
        self.R, self.t = np.ascontiguousarray(M[:3, :3]), np.ascontiguousarray(M[:3, 3])
        self._stale = True

    @property
    def collision_object(self) -> fcl.CollisionObject:
        """The fcl object of the body's BVH at the current placement."""
        if self._obj is None:
            self._obj = fcl.CollisionObject(self.body.bvh, fcl.Transform())
        if self._stale:
            self._obj.setTransform(fcl.Transform(self.R, self.t))
            self._stale = False
        return self._obj


def _nearest_on(o: Slot, p: np.ndarray) -> np.ndarray | None:
    """The point of ``o``'s mesh, as placed, nearest to the point ``p`` (both in the query's
    frame; :func:`~cadgen.validation.nearest.nearest_point` in the body's frame), or None."""
    q, d = nearest_point(o.body.tri_near, o.R.T @ (p - o.t))
    if not (d >= 0 and math.isfinite(d)):
        return None
    if d <= 0.0:
        return np.asarray(p, dtype=np.float64)
    return o.R @ q + o.t


def _pose_key(o: Slot) -> bytes:
    """A placement, rotation and translation, to 1e-7 (the engine's quantum)."""
    x = np.concatenate([o.R.ravel(), o.t])
    return np.round(x / 1e-7).astype(np.int64).tobytes()


def _geom_key(body: Body) -> int:
    """Bodies whose meshes answer every query alike share a key: aliases of one part share
    their collision structures (the ``_lazy`` store); a body given a BVH and triangles of its
    own (a cropped gear) is keyed by that BVH."""
    own = body.__dict__.get("bvh")
    return id(own) if own is not None else id(body.__dict__.get("_lazy", body))


#: relative width under which the bracket's two bounds are one value, the meshes' distance to
#: rounding (coordinates in mm near 1e2, doubles good to about 1e-14 of them)
EXACT_REL = 1e-9


class Queries:
    """Per-call placements of the bodies (:class:`Slot`; the BVHs are shared) and query
    counters."""

    def __init__(self, bracket_tol: float | None = None) -> None:
        self.objs: dict[tuple[str, int], Slot] = {}
        #: with ``bracket_tol`` (mm), :meth:`distance` first tries the bracket of an upper and
        #: a lower bound (:meth:`_bracket_distance`) and keeps it when it is that tight
        self.bracket_tol = bracket_tol
        self.n_bracket = 0
        #: (geometry a, geometry b, both placements to 1e-7) -> distance (:func:`_geom_key`):
        #: two pairs of the same meshes in the same relative placement (instances of one part,
        #: a pose measured twice) are measured once
        self.memo: dict[tuple, tuple[float, bool]] = {}  # -> (distance, to rounding)
        self.n_memo = 0
        self.inner_radii: dict = {}   # (mesh, z window) -> inner radius (refiner)
        self.n = {"collide": 0, "distance": 0, "intersection": 0, "winding": 0, "plane_apart": 0}
        self.t = {"collide": 0.0, "distance": 0.0, "intersection": 0.0, "winding": 0.0, "bracket": 0.0}

    def obj(self, body: Body, slot: int) -> Slot:
        """The body's placement handle for ``slot`` (0 or 1: the two sides of a pair)."""
        key = (body.name, slot)
        o = self.objs.get(key)
        if o is None or o.body is not body:
            o = self.objs[key] = Slot(body)
        return o

    def collide(self, oa: Slot, ob: Slot) -> bool:
        t0 = time.perf_counter()
        hit = fcl.collide(oa.collision_object, ob.collision_object, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        self.t["collide"] += time.perf_counter() - t0
        self.n["collide"] += 1
        return hit

    def distance(self, oa: Slot, ob: Slot, far: bool = False, lower: float = 0.0, more=None,
                 exact: bool = False) -> float:
        """fcl's distance of the two objects' meshes (0 when they touch or overlap), memoised
        per pair of meshes and placements. ``far``: the caller's bounds put the pair apart by
        more than any threshold; the bracket (:meth:`_bracket_distance`) is tried first.
        ``lower``: the caller's lower bound of this distance; the answer is never below it (the
        bracket's low end can be, by up to its width t: the answer then stays within t of the
        distance, and never under a bound the caller already has). ``more``: a callable giving
        a dearer lower bound, asked only where the bracket fails with ``lower`` (it is then
        tried once more with the larger of the two). ``exact``: the answer must be the meshes'
        distance itself, as fcl's (a joint's radial clearance): the bracket is tried, far or
        near, and kept only when its two bounds agree to rounding (:data:`EXACT_REL`: faces
        that face each other, as two links' parallel faces across a joint, or a retaining ring
        0.05 mm below its link), and a memoised bracket is not reused."""
        key = (_geom_key(oa.body), _geom_key(ob.body), _pose_key(oa), _pose_key(ob))
        got = self.memo.get(key)
        if got is not None and (got[1] or not exact):
            self.n_memo += 1
            return max(got[0], lower)
        t0 = time.perf_counter()
        tol = None
        if (far or exact) and self.bracket_tol is not None:
            tol = 0.0 if exact else self.bracket_tol
        d = self._bracket_distance(oa, ob, lower, tol) if tol is not None else None
        if d is None and tol is not None and more is not None:
            extra = float(more())
            if extra > lower:
                lower = extra
                d = self._bracket_distance(oa, ob, lower, tol)
        if d is not None:
            self.t["bracket"] += time.perf_counter() - t0
            self.n_bracket += 1
            tight = tol == 0.0
        else:
            d = fcl.distance(oa.collision_object, ob.collision_object, fcl.DistanceRequest(), fcl.DistanceResult())
            self.t["distance"] += time.perf_counter() - t0
            self.n["distance"] += 1
            tight = True
        d = max(float(d), 0.0)
        self.memo[key] = (d, tight)
        return max(d, lower)

    def _bracket_distance(self, oa: Slot, ob: Slot, lower: float = 0.0,
                          tol: float | None = None) -> float | None:
        """The meshes' distance from two cheap bounds, when they agree to ``tol`` (default
        ``bracket_tol``; 0: to rounding, :data:`EXACT_REL` of the distance); else None (fcl's
        mesh distance then). ``lower``: a lower bound the caller has (an axial
        bound: a part inside a ring, which no projection on one line separates).

        U: the distance of two points ON the meshes, found by alternating nearest-point queries
        (the point of a's mesh nearest to b's centre, the point of b's mesh nearest to it, and
        so on, twice, or until a point repeats: compiled point-to-mesh queries,
        :mod:`cadgen.validation.nearest`, which need no BVH), an upper bound.
        L: the gap of the two meshes' projections on the line through those points,
        ``min_b n.b - max_a n.a`` over the
        vertices (a linear function over triangles is extreme at a vertex), a lower bound,
        since no distance is shorter than its projection. The meshes' distance lies in [L, U];
        when U - L <= ``tol`` (the engine's bracket_tol is the mesh tolerance t) L is returned: a
        measurement good to t, inside the 2t uncertainty every mesh distance carries. This
        settles far pairs whose nearest features face each other (parallel end faces: the
        costly case of fcl's BVH distance) at a fraction of the cost (about 0.5 ms against
        2-6 ms); where the alternation finds a local, not the global, nearest pair the bounds
        disagree and fcl decides. L is the larger of that gap and the caller's ``lower``."""
        A, B = oa.body, ob.body
        Ra, ta, Rb, tb = oa.R, oa.t, ob.R, ob.t
        a = _nearest_on(oa, Rb @ B.sphere_centre + tb)
        b = _nearest_on(ob, a) if a is not None else None
        for _ in range(2):
            if b is None:
                return None
            a1 = _nearest_on(oa, b)
            if a1 is None:
                return None
            if np.array_equal(a1, a):
                break          # a fixed point: the next query would return b again
            a = a1
            b = _nearest_on(ob, a)
        if b is None:
            return None
        upper = math.dist(a, b)
        if tol is None:
            tol = self.bracket_tol
        if not upper > tol:
            return None
        n = (b - a) / upper
        hi_a = float((A.vertices @ (Ra.T @ n)).max() + n @ ta)
        lo_b = float((B.vertices @ (Rb.T @ n)).min() + n @ tb)
        lower = max(lo_b - hi_a, lower)
        if upper - lower > max(tol, EXACT_REL * upper) or lower <= 0.0:
            return None
        return lower

    def volume(self, a: Body, b: Body, M: np.ndarray) -> float:
        """The volume (mm^3) of the intersection of a and b (b placed in a's frame by ``M``):
        exactly 0 where a plane normal to one of a's or b's frame axes separates their convex
        hulls (bodies stacked face to face: a spacer on a plate; tested on the vertices, whose
        extents are the hulls', without building a hull), else manifold3d's boolean; nan when
        either mesh is not watertight."""
        if a.manifold is None or b.manifold is None:
            return math.nan
        if plane_apart(a.vertices, b.vertices, M):
            self.n["plane_apart"] += 1
            return 0.0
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
        out["n_distance_repeated"] = float(self.n_memo)
        out["n_distance_bracketed"] = float(self.n_bracket)
        out.update({f"t_{k}_s": v for k, v in self.t.items()})
        out["wall_s"] = wall
        return out


def plane_apart(hull_a: np.ndarray, hull_b: np.ndarray, M: np.ndarray) -> bool:
    """Whether a plane normal to one of a's or b's frame axes separates the two convex hulls
    (their vertices, or any points whose hull they are, (k, 3) in each body's frame; ``M``
    places b in a's frame), touching allowed: the
    extents along that axis overlap by nothing (a computed gap of 0 or more). Each mesh lies in
    its hull, so their solids then share no volume: an intersection volume of exactly 0."""
    R, t = M[:3, :3], M[:3, 3]
    wb = hull_b @ R.T + t
    if ((wb.min(axis=0) >= hull_a.max(axis=0)) | (wb.max(axis=0) <= hull_a.min(axis=0))).any():
        return True
    wa = (hull_a - t) @ R                      # a in b's frame
    return bool(((wa.min(axis=0) >= hull_b.max(axis=0)) | (wa.max(axis=0) <= hull_b.min(axis=0))).any())


@njit(cache=True)
def _xy_gaps(pa, pb, Ra, ta, Rb, tb):
    """Per pose k: the separation of the convex polygons ``pa``, ``pb`` (m, 2) placed by the 2x2
    rotations ``R*[k]`` and translations ``t*[k]``, along the normals of all their edges, both
    ways: a lower bound of their distance (no distance is shorter than its projection on a
    line), exact when the nearest features include an edge; <= 0 when they may overlap."""
    n = Ra.shape[0]
    out = np.empty(n)
    ma, mb = pa.shape[0], pb.shape[0]
    wa = np.empty((ma, 2))
    wb = np.empty((mb, 2))
    for k in range(n):
        for j in range(ma):
            wa[j, 0] = Ra[k, 0, 0] * pa[j, 0] + Ra[k, 0, 1] * pa[j, 1] + ta[k, 0]
            wa[j, 1] = Ra[k, 1, 0] * pa[j, 0] + Ra[k, 1, 1] * pa[j, 1] + ta[k, 1]
        for j in range(mb):
            wb[j, 0] = Rb[k, 0, 0] * pb[j, 0] + Rb[k, 0, 1] * pb[j, 1] + tb[k, 0]
            wb[j, 1] = Rb[k, 1, 0] * pb[j, 0] + Rb[k, 1, 1] * pb[j, 1] + tb[k, 1]
        best = -np.inf
        for which in range(2):
            P = wa if which == 0 else wb
            m = P.shape[0]
            for e in range(m):
                dx = P[(e + 1) % m, 0] - P[e, 0]
                dy = P[(e + 1) % m, 1] - P[e, 1]
                L = np.sqrt(dx * dx + dy * dy)
                if L == 0.0:
                    continue
                nx, ny = dy / L, -dx / L
                amin, amax, bmin, bmax = np.inf, -np.inf, np.inf, -np.inf
                for j in range(ma):
                    v = nx * wa[j, 0] + ny * wa[j, 1]
                    amin, amax = min(amin, v), max(amax, v)
                for j in range(mb):
                    v = nx * wb[j, 0] + ny * wb[j, 1]
                    bmin, bmax = min(bmin, v), max(bmax, v)
                best = max(best, bmin - amax, amin - bmax)
        out[k] = best
    return out


#: directions of the outer polygons of the layer bound (:func:`outer_polygon`)
OUTER_SIDES = 32


def outer_polygon(hull_xy: np.ndarray, m: int = OUTER_SIDES) -> np.ndarray:
    """The m-gon (m, 2) of the supporting lines of a convex polygon in m evenly spread
    directions: it holds the polygon (an intersection of half-planes that hold it), within
    r (1 / cos(pi / m) - 1) of a circle of radius r."""
    th = 2 * math.pi * np.arange(m) / m
    u = np.stack([np.cos(th), np.sin(th)], -1)
    h = (hull_xy @ u.T).max(axis=0)
    u1, h1 = np.roll(u, -1, axis=0), np.roll(h, -1)
    det = u[:, 0] * u1[:, 1] - u[:, 1] * u1[:, 0]
    return np.stack([(h * u1[:, 1] - h1 * u[:, 1]) / det, (u[:, 0] * h1 - u1[:, 0] * h) / det], -1)


def _z_up_or_down(T: np.ndarray) -> bool:
    """Whether every rotation of ``T`` (n, 4, 4) keeps the z axis on +-z."""
    return bool(np.abs(np.abs(T[:, 2, 2]) - 1.0).max() <= 1e-12 and not np.any(T[:, 2, :2])
                and not np.any(T[:, :2, 2]))


def refiner(A: Body, B: Body, TA: np.ndarray, TB: np.ndarray, M_all: np.ndarray, zsep: np.ndarray,
            cache: dict):
    """A tighter lower bound of the pair's distance at given poses, ``f(idx) -> (k,)`` (mm; 0
    where neither applies); cheap, for the poses whose bound is about to be measured.

    * Layers: where the world boxes are apart in z by ``zsep[i] > 0`` and both bodies keep their
      z axis on +-z, their xy projections lie in the placed outer polygons of their xy hulls
      (:func:`outer_polygon`); the two sets are at least ``hypot(xy gap, zsep)`` apart, the xy
      gap from :func:`_xy_gaps` (a plate over a bolt head).
    * Rings: b's points lie within ``rho_max = |c - p| + r`` of a's z axis through a's
      bounding-sphere centre p (c b's sphere centre in a's frame, r its xy radius, or its 3-D
      one when b's z axis is not a's), and every triangle of a is at least ``R`` from that axis
      over b's height (:func:`~cadgen.validation.axial.inner_radius`, per triangle), so the
      distance is at least ``R - rho_max`` (a spacer orbiting inside a ring gear); and the same
      the other way round.
      ``R`` is kept in ``cache`` per mesh and height window.

    Only a distance bound: it says nothing of one body inside the other, so the engine uses it
    only where the pose is already known to be apart."""
    layer = bool((zsep > 0).any()) and _z_up_or_down(TA) and _z_up_or_down(TB)
    state: dict = {}

    def outer(body: Body) -> np.ndarray:
        key = ("outer", id(body.hull_xy))
        P = cache.get(key)
        if P is None:
            P = cache[key] = outer_polygon(body.hull_xy)
        return P

    def rings() -> np.ndarray:
        out = np.full(len(M_all), -np.inf)
        for outer_b, inner, M in ((A, B, M_all), (B, A, None)):
            M = rigid_inverse(M_all) if M is None else M
            planar = bool(np.abs(np.abs(M[:, 2, 2]) - 1.0).max() <= 1e-12)
            c = M[:, :3, :3] @ inner.sphere_centre + M[:, :3, 3]
            if planar:
                za, zb = inner.z_range[0] * M[:, 2, 2] + M[:, 2, 3], inner.z_range[1] * M[:, 2, 2] + M[:, 2, 3]
                z0, z1, r = float(np.minimum(za, zb).min()), float(np.maximum(za, zb).max()), inner.radius_xy
            else:
                z0, z1 = float((c[:, 2] - inner.sphere_radius).min()), float((c[:, 2] + inner.sphere_radius).max())
                r = inner.sphere_radius
            p = outer_b.sphere_centre[:2]
            key = (id(outer_b.mesh), round(z0, 6), round(z1, 6))
            R = cache.get(key)
            if R is None:
                R = cache[key] = inner_radius(outer_b, z0, z1)
            out = np.maximum(out, R - r - np.hypot(c[:, 0] - p[0], c[:, 1] - p[1]))
        return out

    def f(idx: np.ndarray) -> np.ndarray:
        idx = np.asarray(idx, dtype=np.int64)
        if "ring" not in state:
            state["ring"] = rings()
        best = np.maximum(state["ring"][idx], 0.0)
        if layer:
            sel = idx[zsep[idx] > 0]
            if len(sel):
                g = _xy_gaps(outer(A), outer(B), np.ascontiguousarray(TA[sel, :2, :2]),
                             np.ascontiguousarray(TA[sel, :2, 3]), np.ascontiguousarray(TB[sel, :2, :2]),
                             np.ascontiguousarray(TB[sel, :2, 3]))
                lay = np.zeros(len(idx))
                lay[zsep[idx] > 0] = np.hypot(np.maximum(g, 0.0), zsep[sel])
                best = np.maximum(best, lay)
        return best
    return f

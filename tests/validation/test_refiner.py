"""The per-pose bounds that spare the least-distance search its measurements
(cadgen.validation.queries.refiner): never above the fcl distance of the meshes (random poses of
a bar over a bolt head in another layer, of a pin orbiting inside a ring), close to it where the
nearest features are an edge and a face, and the outer polygon holds its hull."""
from __future__ import annotations

import math

import fcl
import numpy as np
import trimesh

from cadgen.validation import Body
from cadgen.validation.meshes import fcl_transform
from cadgen.validation.queries import outer_polygon, refiner


def _T(ang, x, y, z=0.0, flip=False):
    T = np.eye(4)
    c, s = math.cos(ang), math.sin(ang)
    T[:2, :2] = [[c, -s], [s, c]]
    if flip:
        T[:3, :3] = T[:3, :3] @ np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (x, y, z)
    return T


def _fcl(A, B, TA, TB):
    oa, ob = fcl.CollisionObject(A.bvh, fcl_transform(TA)), fcl.CollisionObject(B.bvh, fcl_transform(TB))
    return max(float(fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)


def _zsep(A, B, TA, TB):
    out = []
    for a, b in zip(TA, TB):
        za = (a[:3, :3] @ A.mesh.vertices.T)[2] + a[2, 3]
        zb = (b[:3, :3] @ B.mesh.vertices.T)[2] + b[2, 3]
        out.append(max(zb.min() - za.max(), za.min() - zb.max()))
    return np.array(out)


def test_layer_bound_is_below_the_distance_and_tight_for_a_bar_over_a_head():
    bar = Body(name="bar", mesh=trimesh.creation.box(extents=(60.0, 8.0, 4.0)))
    head = Body(name="head", mesh=trimesh.creation.cylinder(radius=4.0, height=3.0, sections=96))
    rng = np.random.default_rng(11)
    n = 200
    TA = np.stack([_T(rng.uniform(0, 2 * math.pi), 0.0, 0.0, 0.0) for _ in range(n)])
    TB = np.stack([_T(rng.uniform(0, 2 * math.pi), *rng.uniform(-40, 40, 2), rng.choice([-6.0, 7.0]),
                      flip=bool(rng.integers(2))) for _ in range(n)])
    M = np.linalg.inv(TA) @ TB
    f = refiner(bar, head, TA, TB, M, _zsep(bar, head, TA, TB), {})
    bound = f(np.arange(n))
    true = np.array([_fcl(bar, head, a, b) for a, b in zip(TA, TB)])
    assert np.all(bound <= true + 1e-9)
    # with the head alongside the bar's long side (its centre within 26 mm of the middle, in
    # the bar's frame) the nearest features are that face and the head's rim: the bound is
    # within the outer 32-gon's excess over the head's 96-gon: its support reaches
    # 4 / cos(pi / 32) mm between two of its directions, the 96-gon's at least 4 cos(pi / 96)
    side = (np.abs(M[:, 0, 3]) < 26.0) & (np.abs(M[:, 1, 3]) > 4.5)
    assert side.sum() > 20
    assert np.all(true[side] - bound[side] <= 4 / math.cos(math.pi / 32) - 4 * math.cos(math.pi / 96) + 1e-6)


def test_ring_bound_is_below_the_distance_of_a_pin_inside_a_ring():
    ring = Body(name="ring", mesh=trimesh.creation.annulus(20.0, 26.0, height=8.0, sections=256))
    pin = Body(name="pin", mesh=trimesh.creation.cylinder(radius=2.0, height=20.0, sections=64))
    rng = np.random.default_rng(5)
    n = 100
    TA = np.repeat(np.eye(4)[None], n, axis=0)
    rho, th = rng.uniform(0, 16, n), rng.uniform(0, 2 * math.pi, n)
    TB = np.stack([_T(0.0, r * math.cos(t), r * math.sin(t), 0.0) for r, t in zip(rho, th)])
    f = refiner(ring, pin, TA, TB, TB.copy(), np.full(n, -1.0), {})
    bound = f(np.arange(n))
    true = np.array([_fcl(ring, pin, a, b) for a, b in zip(TA, TB)])
    assert np.all(bound <= true + 1e-9)
    # the ring's inner wall is a 256-gon of radius 20: 20 cos(pi / 256) - 2 - rho at the least
    assert np.allclose(bound, 20 * math.cos(math.pi / 256) - 2 - rho, atol=1e-6)
    # and below the distance by no more than the two meshes' facets: the ring's wall between
    # 20 cos(pi / 256) and 20, the pin's rim between 2 cos(pi / 64) and 2
    assert np.all(true - bound <= 20 * (1 - math.cos(math.pi / 256)) + 2 * (1 - math.cos(math.pi / 64)) + 1e-6)


def test_outer_polygon_holds_the_hull():
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(200, 2)) * (5.0, 1.0)
    from scipy.spatial import ConvexHull
    hull = pts[ConvexHull(pts).vertices]
    P = outer_polygon(hull)
    # every hull vertex is on the inner side of every edge of the (counter-clockwise) polygon
    e = np.roll(P, -1, axis=0) - P
    for j in range(len(P)):
        cross = e[j, 0] * (hull[:, 1] - P[j, 1]) - e[j, 1] * (hull[:, 0] - P[j, 0])
        assert np.all(cross >= -1e-9)

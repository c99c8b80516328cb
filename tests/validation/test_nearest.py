"""The compiled point-to-mesh query (cadgen.validation.nearest) against two other ways: trimesh's
per-triangle closest points over every triangle (numpy), and fcl's distance from a point (a
sphere of radius 0) to the mesh's BVH; and the bracket's queries build no BVH."""
from __future__ import annotations

import fcl
import numpy as np
import pytest
import trimesh

from cadgen.validation import Body, manifold_to_trimesh, trimesh_to_manifold
from cadgen.validation.nearest import nearest_point, triangle_spheres
from cadgen.validation.queries import Queries


def _meshes():
    outer = trimesh_to_manifold(trimesh.creation.cylinder(radius=14.0, height=6.0, sections=64))
    inner = trimesh_to_manifold(trimesh.creation.cylinder(radius=8.0, height=12.0, sections=64))
    return {
        "box": trimesh.creation.box(extents=(20.0, 10.0, 3.0)),
        "cylinder": trimesh.creation.cylinder(radius=3.0, height=12.0, sections=48),
        "ring": manifold_to_trimesh(outer - inner),
        "sphere": trimesh.creation.icosphere(subdivisions=3, radius=4.0),
        "capsule": trimesh.creation.capsule(height=10.0, radius=2.0),
    }


@pytest.mark.parametrize("name", ["box", "cylinder", "ring", "sphere", "capsule"])
def test_the_nearest_point_is_the_least_over_every_triangle_and_fcls(name):
    """Points inside, on and around the mesh (its box grown by half on each side): the distance
    equals the least of trimesh's closest points over all triangles and fcl's point distance to
    1e-12 mm, and the point returned lies at that distance on a triangle of the mesh."""
    mesh = _meshes()[name]
    tri = triangle_spheres(mesh.vertices, mesh.faces)
    corners = np.asarray(mesh.vertices)[np.asarray(mesh.faces)]
    lo, hi = mesh.bounds
    rng = np.random.default_rng(5)
    pts = lo + (hi - lo) * rng.uniform(-0.5, 1.5, (150, 3))
    pts = np.vstack([pts, mesh.vertices[:10], mesh.triangles_center[:10]])
    bvh = fcl.BVHModel()
    bvh.beginModel(len(mesh.vertices), len(mesh.faces))
    bvh.addSubModel(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64))
    bvh.endModel()
    om = fcl.CollisionObject(bvh, fcl.Transform())
    op = fcl.CollisionObject(fcl.Sphere(0.0), fcl.Transform())
    for p in pts:
        q, d = nearest_point(tri, p)
        cp = trimesh.triangles.closest_point(corners, np.repeat(p[None], len(corners), axis=0))
        brute = float(np.linalg.norm(cp - p, axis=1).min())
        assert d == pytest.approx(brute, abs=1e-12)
        assert float(np.linalg.norm(q - p)) == pytest.approx(d, abs=1e-12)
        on = np.linalg.norm(cp - q, axis=1).min()          # q is a point of some triangle
        assert on <= 1e-9
        op.setTransform(fcl.Transform(np.eye(3), p))
        f = float(fcl.distance(op, om, fcl.DistanceRequest(), fcl.DistanceResult()))
        assert max(f, 0.0) == pytest.approx(d, abs=1e-9)


def test_a_bracket_settled_query_builds_no_bvh():
    """Two plates face to face, far apart: the bracket settles the distance from point queries
    and the vertices alone, so no fcl BVH is built; a query the bracket cannot settle (a
    cylinder standing in a ring's hole) builds both."""
    A = Body(name="p1", mesh=trimesh.creation.box(extents=(10.0, 10.0, 2.0)))
    B = Body(name="p2", mesh=trimesh.creation.box(extents=(6.0, 6.0, 2.0)))
    q = Queries(bracket_tol=0.01)
    oa, ob = q.obj(A, 0), q.obj(B, 1)
    T = np.eye(4)
    T[:3, 3] = (1.0, -0.5, 7.5)
    ob.place(T)
    assert q.distance(oa, ob, far=True) == pytest.approx(5.5, abs=1e-9)
    assert q.n["distance"] == 0
    assert "bvh" not in A.__dict__["_lazy"] and "bvh" not in B.__dict__["_lazy"]
    ring, cyl = (Body(name=n, mesh=_meshes()[n]) for n in ("ring", "cylinder"))
    oa, ob = q.obj(ring, 0), q.obj(cyl, 1)
    T = np.eye(4)
    T[0, 3] = 2.0
    ob.place(T)
    d = q.distance(oa, ob, far=True)
    assert q.n["distance"] == 1 and d > 0
    assert "bvh" in ring.__dict__["_lazy"] and "bvh" in cyl.__dict__["_lazy"]

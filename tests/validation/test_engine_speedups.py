"""The engine's speed devices give the answers of the plain ways: the bracket of an upper and a
lower bound against fcl's mesh distance (with the axial bound for a part fixed inside a ring),
and the pairs checked in forked shares against one process."""
from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
import trimesh

from cadgen.errors import DesignError
from cadgen.validation import Body, Motion, Pair, check_motion, manifold_to_trimesh, trimesh_to_manifold
from cadgen.validation.parallel import run_shares, split
from cadgen.validation.queries import Queries

T_MESH = 0.01


def _ring(r_in, r_out, h, sections=64) -> trimesh.Trimesh:
    outer = trimesh_to_manifold(trimesh.creation.cylinder(radius=r_out, height=h, sections=sections))
    inner = trimesh_to_manifold(trimesh.creation.cylinder(radius=r_in, height=2 * h, sections=sections))
    return manifold_to_trimesh(outer - inner)


def _bodies():
    return [
        Body(name="box", mesh=trimesh.creation.box(extents=(20.0, 10.0, 3.0))),
        Body(name="cyl", mesh=trimesh.creation.cylinder(radius=3.0, height=12.0, sections=48)),
        Body(name="ring", mesh=_ring(8.0, 14.0, 6.0)),
        Body(name="ico", mesh=trimesh.creation.icosphere(subdivisions=3, radius=4.0)),
        Body(name="capsule", mesh=trimesh.creation.capsule(height=10.0, radius=2.0)),
    ]


def _random_rigid(rng, spread):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = rng.uniform(-spread, spread, 3)
    return T


def _bracket_trials(seed: int, **kw):
    """(A, B, the bracket's distance or None, fcl's) over 400 random placements of two of the
    test bodies; ``kw`` goes to the bracket."""
    rng = np.random.default_rng(seed)
    bodies = _bodies()
    q = Queries(bracket_tol=T_MESH)
    for _ in range(400):
        i, j = rng.choice(len(bodies), 2, replace=False)
        A, B = bodies[i], bodies[j]
        oa, ob = q.obj(A, 0), q.obj(B, 1)
        oa.place(_random_rigid(rng, 30.0))
        ob.place(_random_rigid(rng, 30.0))
        ref = max(float(fcl.distance(oa.collision_object, ob.collision_object, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)
        yield A, B, q._bracket_distance(oa, ob, **kw), ref


def test_bracket_never_exceeds_the_mesh_distance_and_is_within_t_of_it():
    """Every distance the bracket settles lies in [d - t, d] of fcl's mesh distance d, over
    random placements of boxes, cylinders, a ring, a sphere and a capsule; and it settles a fair
    share (the device is not idle) while it declines where a body sits inside the ring's hole."""
    settled = tried = 0
    for A, B, got, ref in _bracket_trials(7):
        tried += 1
        if got is None:
            continue
        settled += 1
        assert got <= ref + 1e-9, (A.name, B.name, got, ref)
        assert got >= ref - T_MESH - 1e-9, (A.name, B.name, got, ref)
    assert settled >= tried // 4
    # a cylinder standing in the ring's hole, clear of it: the nearest features are concave
    # (the bore), where the bracket's two bounds cannot meet; fcl decides
    bodies = _bodies()
    q = Queries(bracket_tol=T_MESH)
    ring, cyl = bodies[2], bodies[1]
    oa, ob = q.obj(ring, 0), q.obj(cyl, 1)
    oa.place(np.eye(4))
    T = np.eye(4)
    T[0, 3] = 2.0
    ob.place(T)
    assert q._bracket_distance(oa, ob) is None
    # two plates facing each other: settled, and exactly the gap
    A = Body(name="p1", mesh=trimesh.creation.box(extents=(10.0, 10.0, 2.0)))
    B = Body(name="p2", mesh=trimesh.creation.box(extents=(6.0, 6.0, 2.0)))
    oa, ob = q.obj(A, 0), q.obj(B, 1)
    oa.place(np.eye(4))
    T = np.eye(4)
    T[:3, 3] = (1.0, -0.5, 7.5)
    ob.place(T)
    assert q._bracket_distance(oa, ob) == pytest.approx(5.5, abs=1e-9)


def test_a_far_distance_is_never_below_the_callers_bound():
    """The bracket's low end can fall below a bound the engine already has (two faceted
    cylinders side by side: the gap of their circumscribed circles): a far distance is then
    raised to that bound, so it stays in [d - t, d] of fcl's mesh distance d and a verdict does
    not depend on whether fcl or the bracket measured it. Without the raise some of these 1500
    placements come out below the bound."""
    from cadgen.validation.queries import lower_bounds, place
    rng = np.random.default_rng(0)
    A = Body(name="a", mesh=trimesh.creation.cylinder(radius=5.0, height=4.0, sections=64))
    B = Body(name="b", mesh=trimesh.creation.cylinder(radius=3.0, height=4.0, sections=48))
    q = Queries(bracket_tol=T_MESH)
    oa, ob = q.obj(A, 0), q.obj(B, 1)
    below = 0
    for _ in range(1500):
        Ta, Tb = np.eye(4), np.eye(4)
        for T in (Ta, Tb):
            c, s_ = math.cos(rng.uniform(0, 2 * math.pi)), math.sin(rng.uniform(0, 2 * math.pi))
            T[:2, :2] = [[c, -s_], [s_, c]] / np.hypot(c, s_)
        r, th = rng.uniform(8.5, 20.0), rng.uniform(0, 2 * math.pi)
        Tb[:2, 3] = (r * math.cos(th), r * math.sin(th))
        lb = float(lower_bounds(place(A, Ta[None]), A.sphere_radius, place(B, Tb[None]),
                                B.sphere_radius)["lb"][0])
        oa.place(Ta)
        ob.place(Tb)
        q.memo.clear()
        low = q._bracket_distance(oa, ob)
        below += low is not None and low < lb
        got = q.distance(oa, ob, far=True, lower=lb)
        ref = max(float(fcl.distance(oa.collision_object, ob.collision_object, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)
        assert lb <= got <= ref + 1e-9
        assert got >= ref - T_MESH - 1e-9
    assert below > 0                  # the case arises: the raise is what holds the first assert


def test_an_exact_bracket_is_the_mesh_distance_to_rounding():
    """A joint's distance must be the meshes' own: the bracket serves it only where its bounds
    agree to rounding. Over random placements of the test bodies every distance that bracket
    settles equals fcl's to 1e-9 mm, and it settles a fair share (convex features facing each
    other: the alternation ends on the nearest pair); a t-wide bracket, memoised for a far free
    pair, is not reused for a joint's query of the same placement (fcl's value instead, kept)."""
    settled = tried = 0
    for A, B, got, ref in _bracket_trials(11, tol=0.0):
        tried += 1
        if got is None:
            continue
        settled += 1
        assert got == pytest.approx(ref, rel=1e-9, abs=1e-9), (A.name, B.name, got, ref)
    assert settled >= tried // 4
    rng = np.random.default_rng(11)
    q = Queries(bracket_tol=T_MESH)
    # two faceted cylinders side by side: the t-wide bracket comes out below fcl's distance
    # (vertices against facets); the exact query of the same placement gets fcl's own
    A = Body(name="a", mesh=trimesh.creation.cylinder(radius=5.0, height=4.0, sections=64))
    B = Body(name="b", mesh=trimesh.creation.cylinder(radius=3.0, height=4.0, sections=48))
    oa, ob = q.obj(A, 0), q.obj(B, 1)
    shown = 0
    for _ in range(200):
        Tb = np.eye(4)
        r, th = rng.uniform(8.5, 20.0), rng.uniform(0, 2 * math.pi)
        Tb[:2, 3] = (r * math.cos(th), r * math.sin(th))
        oa.place(np.eye(4))
        ob.place(Tb)
        q.memo.clear()
        far = q.distance(oa, ob, far=True)
        ref = max(float(fcl.distance(oa.collision_object, ob.collision_object, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)
        if far < ref - 1e-6:
            shown += 1
            assert q.distance(oa, ob, far=True, exact=True) == pytest.approx(ref, abs=1e-9)
            # the memo keeps the exact value, which serves a far query too
            assert q.distance(oa, ob, far=True) == pytest.approx(ref, abs=1e-9)
    assert shown > 0


def test_a_joint_across_parallel_faces_is_measured_exactly_without_fcl():
    """Two links across a joint, face to face 8 mm apart (the case fcl's BVH distance finds
    dear), and a washer 0.015 mm under a link: the joint's reported distance is the meshes'
    distance to rounding, settled by the exact bracket (no fcl distance), at every pose."""
    from _meshdist import mesh_distance
    n = 5
    A = Body(name="crank", mesh=trimesh.creation.box(extents=(60.0, 12.0, 6.0)))
    B = Body(name="coupler", mesh=trimesh.creation.box(extents=(80.0, 12.0, 6.0)))
    Ta = np.tile(np.eye(4), (n, 1, 1))
    off = np.eye(4)
    off[:3, 3] = (10.0, 3.0, 14.0)
    a = np.linspace(0.0, 0.4, n)
    Tb = np.tile(off, (n, 1, 1))
    Tb[:, 0, 0], Tb[:, 0, 1], Tb[:, 1, 0], Tb[:, 1, 1] = np.cos(a), -np.sin(a), np.sin(a), np.cos(a)
    def joint(other: Body, T: np.ndarray, gap: float) -> None:
        rep = check_motion([A, other], {"crank": Ta, other.name: T}, [Pair(a="crank", b=other.name, kind="joint")],
                           poses_deg=np.arange(n, dtype=float), mesh_tolerance=T_MESH)
        r = rep.pairs[0]
        assert rep.stats["n_distance"] == 0 and rep.stats["n_distance_bracketed"] >= 1
        assert r.distance_exact.any()
        for i in np.flatnonzero(r.distance_exact):
            ref = mesh_distance(A.mesh, other.mesh, T[i])
            assert r.distance[i] == pytest.approx(ref, rel=1e-9) and ref == pytest.approx(gap, abs=1e-9)
    joint(B, Tb, 8.0)
    # near, too: a washer 0.015 mm under its link, within the joint's query horizon (2t), which
    # no far test lets through: the same exact answer, still without fcl
    W = Body(name="washer", mesh=trimesh.creation.annulus(r_min=2.0, r_max=5.0, height=0.5, sections=64))
    Tw = Tb.copy()
    Tw[:, :3, 3] = (20.0, 0.0, -3.0 - 0.25 - 0.015)
    joint(W, Tw, 0.015)


@pytest.mark.parametrize("turn_about_z_only", [False, True])
def test_lower_bounds_are_the_boxes_of_the_placed_vertices_and_below_fcl(turn_about_z_only):
    """The compiled bounds over many poses against the placed meshes themselves: the box gap
    and nesting equal those of the world AABBs of the transformed vertices, the z gap their
    z separation, the sphere gap the centres' distance less the radii; every bound at most
    fcl's mesh distance (at most 0 where the meshes touch)."""
    from _meshdist import mesh_distance   # (this module also runs alone in a subprocess)
    from cadgen.validation.queries import lower_bounds, place
    rng = np.random.default_rng(11)
    bodies = _bodies()
    n = 60
    for ia, ib in ((0, 1), (2, 1), (2, 3), (4, 0), (3, 4)):
        A, B = bodies[ia], bodies[ib]
        Ts = []
        for _ in range(2):
            T = np.stack([_random_rigid(rng, 14.0) for _ in range(n)])
            if turn_about_z_only:
                a = rng.uniform(0, 2 * math.pi, n)
                T[:, :3, :3] = 0.0
                T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1], T[:, 2, 2] = np.cos(a), -np.sin(a), np.sin(a), np.cos(a), 1.0
            Ts.append(T)
        Ta, Tb = Ts
        pa, pb = place(A, Ta), place(B, Tb)
        assert (pa.axis_xy is not None) == turn_about_z_only
        lb = lower_bounds(pa, A.sphere_radius, pb, B.sphere_radius)
        for i in range(n):
            wa = A.vertices @ Ta[i, :3, :3].T + Ta[i, :3, 3]
            wb = B.vertices @ Tb[i, :3, :3].T + Tb[i, :3, 3]
            sep = np.maximum(wb.min(0) - wa.max(0), wa.min(0) - wb.max(0))
            box = float(np.linalg.norm(np.maximum(sep, 0.0)))
            assert lb["z"][i] == pytest.approx(sep[2], abs=1e-9)
            if turn_about_z_only:
                assert lb["box"][i] >= box - 1e-9
            else:
                assert lb["box"][i] == pytest.approx(box, abs=1e-9)
            ca = Ta[i, :3, :3] @ A.sphere_centre + Ta[i, :3, 3]
            cb = Tb[i, :3, :3] @ B.sphere_centre + Tb[i, :3, 3]
            assert lb["sphere"][i] == pytest.approx(np.linalg.norm(ca - cb) - A.sphere_radius - B.sphere_radius, abs=1e-9)
            assert lb["a_in_b"][i] == bool(np.all((wa.min(0) >= wb.min(0) - 1e-9) & (wa.max(0) <= wb.max(0) + 1e-9)))
            assert lb["b_in_a"][i] == bool(np.all((wb.min(0) >= wa.min(0) - 1e-9) & (wb.max(0) <= wa.max(0) + 1e-9)))
            d = mesh_distance(A.mesh, B.mesh, np.linalg.inv(Ta[i]) @ Tb[i])
            assert lb["lb"][i] <= d + 1e-9
            assert lb["lb"][i] == pytest.approx(max(lb["sphere"][i], lb["box"][i]), abs=0)


def _toothed_ring(r_root=20.0, r_tip=21.5, r_out=30.0, teeth=24, h=6.0) -> trimesh.Trimesh:
    """An internal-gear-like ring: a star-shaped bore (tips at r_root, roots at r_tip), so that
    many triangles are about equally near a shaft inside it."""
    from shapely.geometry import Polygon
    k = np.arange(2 * teeth)
    r = np.where(k % 2 == 0, r_root, r_tip)
    a = math.pi * k / teeth
    inner = np.c_[r * np.cos(a), r * np.sin(a)]
    c = np.linspace(0.0, 2 * math.pi, 96, endpoint=False)
    outer = np.c_[r_out * np.cos(c), r_out * np.sin(c)]
    ring = trimesh.creation.extrude_polygon(Polygon(outer, [inner]), height=h)
    ring.apply_translation((0.0, 0.0, -h / 2))
    return ring


def test_a_fixed_pair_inside_a_ring_is_bracketed_by_the_axial_bound_within_t_of_fcl():
    """A shaft inside a toothed ring, fixed to it (one relative pose over the motion): no box
    or projection separates them, the axial bound does; the reported distance then lies in
    [d - t, d] of fcl's mesh distance d when far (the bracket), equals d when near (fcl); below
    the ring, apart by more than the boxes' z gap, the same without fcl; and a block buried in
    the ring's material is still found inside it (contact)."""
    from _meshdist import mesh_distance   # (this module also runs alone in a subprocess)
    rng = np.random.default_rng(3)
    ring = Body(name="ring", mesh=_toothed_ring())
    shaft = Body(name="shaft", mesh=trimesh.creation.cylinder(radius=5.0, height=10.0, sections=40))
    block = Body(name="block", mesh=trimesh.creation.box(extents=(1.0, 1.0, 1.0)))
    n = 6
    common = np.stack([_random_rigid(rng, 30.0) for _ in range(n)])   # both move together
    bracketed = near = 0
    for k in range(40):
        off = np.eye(4)
        # the last one 0.2 mm from a tooth tip: near, measured by fcl
        r, th = (rng.uniform(0.0, 14.5), rng.uniform(0.0, 2 * math.pi)) if k < 39 else (14.8, 0.0)
        off[:3, 3] = (r * math.cos(th), r * math.sin(th), rng.uniform(-1.0, 1.0))
        c, s_ = math.cos(th), math.sin(th)
        off[:2, :2] = [[c, -s_], [s_, c]]
        T = {"ring": common, "shaft": common @ off}
        rep = check_motion([ring, shaft], T, [Pair(a="ring", b="shaft", kind="free", min_clearance=0.3)],
                           poses_deg=np.arange(n, dtype=float), mesh_tolerance=T_MESH)
        got = rep.pairs[0].distance
        assert np.ptp(got) == 0.0
        ref = mesh_distance(ring.mesh, shaft.mesh, off)
        assert ref - T_MESH - 1e-9 <= got[0] <= ref + 1e-9, (k, got[0], ref)
        if ref > 0.3 + 3 * T_MESH:
            bracketed += rep.stats["pruned_by_axial_bound"] > 0
        else:
            near += 1
            assert got[0] == pytest.approx(ref, abs=1e-9)          # measured by fcl
    assert bracketed >= 30 and near >= 1
    # below the ring: the boxes are apart by the z gap only, far less than the distance, which
    # the axial bound (asked for once the bracket fails with the box gap) settles without fcl,
    # for a shaft meshed to the tolerance (the bound takes it as the cylinder through its
    # vertices: within its facets' sagitta, here 0.0015 mm)
    shaft = Body(name="shaft", mesh=trimesh.creation.cylinder(radius=5.0, height=10.0, sections=128))
    turn = np.tile(np.eye(4), (n, 1, 1))                  # both turning about z: boxes apart in z
    a = rng.uniform(0.0, 2 * math.pi, n)
    turn[:, 0, 0], turn[:, 0, 1], turn[:, 1, 0], turn[:, 1, 1] = np.cos(a), -np.sin(a), np.sin(a), np.cos(a)
    turn[:, :3, 3] = rng.uniform(-30.0, 30.0, (n, 3))
    for k in range(12):
        off = np.eye(4)
        r, th = rng.uniform(0.0, 12.0), rng.uniform(0.0, 2 * math.pi)
        off[:3, 3] = (r * math.cos(th), r * math.sin(th), -(3.0 + 5.0 + rng.uniform(0.5, 4.0)))
        rep = check_motion([ring, shaft], {"ring": turn, "shaft": turn @ off},
                           [Pair(a="ring", b="shaft", kind="free", min_clearance=0.3)],
                           poses_deg=np.arange(n, dtype=float), mesh_tolerance=T_MESH)
        got, ref = rep.pairs[0].distance[0], mesh_distance(ring.mesh, shaft.mesh, off)
        assert rep.stats["pruned_by_axial_bound"] == 0            # the boxes alone made it far
        assert ref - T_MESH - 1e-9 <= got <= ref + 1e-9, (k, got, ref)
        assert rep.stats["n_distance"] == 0 and rep.stats["n_distance_bracketed"] == 1, (k, r, off[2, 3], got, ref)
    off = np.eye(4)
    off[:3, 3] = (25.0, 0.0, 0.0)                                   # inside the ring's solid
    rep = check_motion([ring, block], {"ring": common, "block": common @ off},
                       [Pair(a="ring", b="block", kind="free", min_clearance=0.3)],
                       poses_deg=np.arange(n, dtype=float), mesh_tolerance=T_MESH)
    assert rep.pairs[0].contact.all() and rep.stats["pruned_by_axial_bound"] == 0
    assert not rep.pairs[0].passed


def _turning_assembly(n=120):
    """A crank turning over a base with a pin riding in the crank's bore and a post on the base:
    free pairs far apart, a joint pair, a pair that comes near."""
    th = np.linspace(0.0, 2 * math.pi, n, endpoint=False)

    def rz(a, x=0.0, y=0.0, z=0.0):
        T = np.tile(np.eye(4), (len(a), 1, 1))
        c, s = np.cos(a), np.sin(a)
        T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
        T[:, :3, 3] = np.c_[np.full(len(a), x), np.full(len(a), y), np.full(len(a), z)]
        return T

    crank_mesh = trimesh.creation.box(extents=(40.0, 8.0, 3.0))
    crank_mesh.apply_translation((15.0, 0.0, 0.0))
    bodies = [Body(name="base", mesh=trimesh.creation.box(extents=(80.0, 80.0, 4.0))),
              Body(name="crank", mesh=crank_mesh),
              Body(name="post", mesh=trimesh.creation.cylinder(radius=2.0, height=20.0, sections=32)),
              Body(name="pin", mesh=trimesh.creation.cylinder(radius=1.5, height=10.0, sections=32))]

    def at(names, s):
        s = np.asarray(s, float)
        T = {"base": rz(0 * s, z=-10.0), "crank": rz(s, z=0.0), "post": rz(0 * s, x=0.0, y=31.0, z=0.0),
             "pin": rz(s, x=30.0 * 1.0, z=0.0) @ np.eye(4)}
        # the pin rides at the crank's end: (30, 0) turned with the crank
        c, sn = np.cos(s), np.sin(s)
        T["pin"][:, :3, 3] = np.c_[30.0 * c, 30.0 * sn, np.full(len(s), 4.0)]
        return {k: T[k] for k in names}

    pairs = [Pair(a="base", b="crank", kind="free", min_clearance=0.5),
             Pair(a="crank", b="post", kind="free", min_clearance=0.5),
             Pair(a="pin", b="post", kind="free", min_clearance=0.5),
             Pair(a="base", b="post", kind="joint"),
             Pair(a="base", b="pin", kind="free", min_clearance=0.5),
             Pair(a="crank", b="pin", kind="joint")]
    T = at([b.name for b in bodies], th)
    return bodies, T, pairs, Motion(params=th, at=at, period=2 * math.pi), np.degrees(th)


def _in_fresh_process(name: str) -> None:
    """Run this module's ``name()`` in a new interpreter: the engine forks only while no thread
    pool has started in the process (parallel._single_threaded), which a test worker that ran
    other checks before cannot promise."""
    import os
    import subprocess
    import sys
    env = {k: v for k, v in os.environ.items() if k != "CADGEN_JOBS"}
    r = subprocess.run([sys.executable, "-c", f"import runpy; runpy.run_path({__file__!r})[{name!r}]()"],
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]


def test_pairs_in_forked_shares_give_the_one_process_report():
    _in_fresh_process("_forked_shares_case")


def test_a_worker_failure_is_raised_in_the_caller():
    _in_fresh_process("_worker_failure_case")


def _forked_shares_case():
    import os
    bodies, T, pairs, mo, poses = _turning_assembly()
    from cadgen.validation.parallel import _can_fork
    # the forked run first: the one-process run starts manifold3d's pool, after which the
    # engine no longer forks
    assert _can_fork()
    os.environ["CADGEN_JOBS"] = "3"
    many = check_motion(bodies, T, pairs, poses_deg=poses, mesh_tolerance=T_MESH, motion=mo, least_free=True)
    os.environ["CADGEN_JOBS"] = "1"
    one = check_motion(bodies, T, pairs, poses_deg=poses, mesh_tolerance=T_MESH, motion=mo, least_free=True)
    assert one.stats["workers"] == 1 and many.stats["workers"] == 3
    u = 2 * T_MESH
    for a, b in zip(one.pairs, many.pairs):
        assert a.pair == b.pair
        np.testing.assert_array_equal(a.volume, b.volume)
        # the least-free pass measures a few more poses per share, so the arrays agree where
        # both measured, and the least distances to the engine's tolerance
        both = a.distance_exact & b.distance_exact
        np.testing.assert_array_equal(a.distance[both], b.distance[both])
        assert abs(a.min_distance - b.min_distance) <= max(u, 0.05 * a.min_distance) + 1e-9
        assert [(c.name, c.passed) for c in a.checks] == [(c.name, c.passed) for c in b.checks]
    assert one.passed == many.passed
    # the least free distance per pose: each share measures its own least, so the two agree to
    # the engine's tolerance max(2t, 5 %), and each is the least of what its run measured there
    lf1, lf3 = np.asarray(one.least_free_distance), np.asarray(many.least_free_distance)
    assert np.all(np.abs(lf1 - lf3) <= np.maximum(u, 0.05 * np.minimum(lf1, lf3)) + 1e-9)
    for rep, lf in ((one, lf1), (many, lf3)):
        free = [p for p in rep.pairs if p.pair.kind == "free"]
        floor = np.min([np.where(p.distance_exact, p.distance, np.inf) for p in free], axis=0)
        np.testing.assert_allclose(lf, floor, atol=1e-12)


def test_a_hung_worker_is_killed_and_its_share_run_here():
    _in_fresh_process("_hung_worker_case")


def _hung_worker_case():
    import contextlib
    import io
    import os
    import time

    from cadgen.validation import parallel
    os.environ["CADGEN_JOBS"] = "3"
    # the answering worker has the caller's 0.5 s share and the 5 s wait to answer: no flake
    parallel.WATCHDOG_MIN_S, parallel.WATCHDOG_FACTOR = 5.0, 1.0
    here = os.getpid()
    seen = []

    def work(k):
        if k == 2 and os.getpid() != here:
            time.sleep(600)               # a worker that never answers
        if k == 0:
            time.sleep(0.5)
        seen.append((k, os.getpid() == here))
        return k * 10

    err = io.StringIO()
    t0 = time.monotonic()
    with contextlib.redirect_stderr(err):
        assert parallel.run_shares(work, [0, 1, 2]) == [0, 10, 20]
    assert time.monotonic() - t0 < 60
    # share 1 came from its worker; share 2's worker was killed and the share ran here
    assert seen == [(0, True), (2, True)]
    assert err.getvalue().count("\n") == 1 and "its share ran here instead" in err.getvalue()


def test_split_balances_and_is_deterministic():
    costs = [5.0, 1.0, 1.0, 1.0, 1.0, 1.0, 4.0]
    shares = split(costs, 2)
    assert shares == split(costs, 2)
    assert sorted(i for s in shares for i in s) == list(range(len(costs)))
    tot = [sum(costs[i] for i in s) for s in shares]
    assert max(tot) - min(tot) <= max(costs)
    assert split([], 3) == [[]]


def test_split_spares_one_share_the_heaviest_setups():
    """Every pair of 12 bodies as tasks, two of them heavy to set up (a bearing's races): the
    split gives one share no task on them, and its busiest share (work + setup, counted here by
    brute force) is below the greedy way's, which sets a heavy one up in both, and every task is in exactly one share."""
    from cadgen.validation.parallel import _greedy
    names = [f"b{k}" for k in range(12)]
    setup = {x: (60.0 if x in ("b3", "b7") else 5.0) for x in names}
    needs = [(a, b) for i, a in enumerate(names) for b in names[i + 1:]]
    costs = [2.0 + (i % 5) for i in range(len(needs))]

    def span(shares):
        return max(sum(costs[i] for i in sh) + sum(setup[x] for x in {y for i in sh for y in needs[i]})
                   for sh in shares)
    shares = split(costs, 2, needs, setup)
    assert shares == split(costs, 2, needs, setup)
    assert sorted(i for sh in shares for i in sh) == list(range(len(needs)))
    assert not any(x in ("b3", "b7") for i in shares[0] for x in needs[i])
    greedy = _greedy(costs, 2, needs, setup)
    # the greedy way sets a heavy body up in both shares
    assert {x for i in greedy[0] for x in needs[i]} & {x for i in greedy[1] for x in needs[i]} & {"b3", "b7"}
    assert span(shares) < span(greedy)
    # the items' names do not matter (the engine's are object ids, new in every run): the
    # same shares under any renaming, with ties in the setups (five equally heavy bodies; the
    # heavy set then takes some of them, chosen by the tasks, not by the names)
    tied = {x: (60.0 if x in ("b1", "b3", "b5", "b7", "b9") else 5.0) for x in names}
    ref = split(costs, 2, needs, tied)
    rng = np.random.default_rng(2)
    for _ in range(10):
        new = dict(zip(names, (f"id{k}" for k in rng.permutation(1000)[:len(names)])))
        assert split(costs, 2, [(new[a], new[b]) for a, b in needs],
                     {new[x]: v for x, v in tied.items()}) == ref
    # with three shares the light one too, and the rest greedy over the heavy tasks
    three = split(costs, 3, needs, setup)
    assert sorted(i for sh in three for i in sh) == list(range(len(needs)))
    assert span(three) <= span(_greedy(costs, 3, needs, setup))


def _worker_failure_case():
    import os
    os.environ["CADGEN_JOBS"] = "2"
    def work(k):
        if k == 1:
            raise ValueError("share one is bad")
        return k * 10

    assert run_shares(lambda k: k * 10, [0, 1, 2]) == [0, 10, 20]
    # with one job everything runs here: the exception itself, no worker behind it
    os.environ["CADGEN_JOBS"] = "1"
    with pytest.raises(ValueError, match="share one is bad") as ei:
        run_shares(work, [0, 1])
    assert ei.value.__cause__ is None
    os.environ["CADGEN_JOBS"] = "2"
    # the worker's own exception, chained to the worker's traceback
    with pytest.raises(ValueError, match="share one is bad") as ei:
        run_shares(work, [0, 1])
    assert isinstance(ei.value.__cause__, RuntimeError) and "in a worker process" in str(ei.value.__cause__)
    # a bad-input error keeps its key and one-line message across the fork
    def bad(k):
        if k:
            raise DesignError("checks.samples", "must be >= 1, got 0")
        return k

    with pytest.raises(DesignError) as ei:
        run_shares(bad, [0, 1])
    assert ei.value.key == "checks.samples" and str(ei.value) == "checks.samples: must be >= 1, got 0"


def test_turned_is_the_product_with_a_rotation_about_z():
    """motion.turned (the fine samples' co-rotation) equals the stacked 4x4 product M @ rz(phi)
    over random rigid transforms and angles."""
    from cadgen.validation.motion import rz, turned
    rng = np.random.default_rng(5)
    M = np.stack([_random_rigid(rng, 50.0) for _ in range(200)])
    phi = rng.uniform(-7.0, 7.0, 200)
    assert np.abs(turned(M, phi) - M @ rz(phi)).max() <= 1e-12
    assert not np.allclose(turned(M, phi), M)

"""The check's exact shortcuts, each against a truth computed another way: the axial bound of a
pair turning about a common axis never exceeds an fcl distance in any rotation; the parts the
check turns about their own axes (pins, spacers, bearing rings, keyed shafts outside their
keyseat) are surfaces of revolution on their meshes; a keyed shaft co-rotated with its
retaining ring gives the distances fcl measures on the parts as they move, and a partner that
reaches the keyseat's slab is checked as it moves; the separating plane that gives stacked bodies an
intersection volume of 0 without a boolean never finds one where manifold3d measures a
volume."""
from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
import trimesh

from cadgen.design.schema import load_design
from cadgen.validation import Body, assemble, assembly_transforms, poses_of, run_motion
from cadgen.validation.assembly import is_revolved, unrevolved_slabs
from cadgen.validation.axial import axial_bound, axis_of_rotation
from cadgen.validation.queries import Queries, plane_apart

from _meshdist import mesh_distance
from conftest import ROOT


def _turn(p, phi):
    """Rotation about the z axis through (p[0], p[1]) by phi (rad), 4x4."""
    c, s = math.cos(phi), math.sin(phi)
    R = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    P, Pi = np.eye(4), np.eye(4)
    P[:2, 3], Pi[:2, 3] = p, -np.asarray(p)
    return P @ R @ Pi


@pytest.mark.parametrize("inner_at, z_shift", [((9.0, 0.0), 0.0), ((5.0, 4.0), 3.5), ((0.0, 0.0), 6.0)])
def test_axial_bound_is_below_the_distance_in_every_rotation(inner_at, z_shift):
    p = np.array([3.0, -2.0])
    ring = trimesh.creation.annulus(r_min=20.0, r_max=30.0, height=4.0, sections=48)
    ring.apply_translation((p[0], p[1], 0.0))
    block = trimesh.creation.box(extents=(4.0, 3.0, 2.0))
    block.apply_translation((p[0] + inner_at[0], p[1] + inner_at[1], z_shift))
    A, B = Body(name="ring", mesh=ring), Body(name="block", mesh=block)
    phis = np.radians(np.arange(0.0, 360.0, 7.5))
    M = np.stack([_turn(p, f) for f in phis])
    assert axis_of_rotation(M) == pytest.approx(p, abs=1e-9)
    bound = axial_bound(A, B, M[0], p)
    truth = [mesh_distance(ring, block, Mi) for Mi in M]
    assert bound <= min(truth) + 1e-9
    # and it is a useful bound: the block's far corner against the ring's inner polygon
    r_out = float(np.hypot(*(block.vertices[:, :2] - p).T).max())
    if z_shift == 0.0:
        assert bound == pytest.approx(20.0 * math.cos(math.pi / 48) - r_out, abs=1e-9)
    assert bound >= 0.9 * min(truth) - 0.2


def test_axis_of_rotation_finds_the_axis_of_any_turn():
    """Random axes, starting poses and partial turns (a rocker's swing): the axis comes back to
    1e-9 mm; nudged 1e-3 mm off it at one pose, the motion is refused."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        p = rng.uniform(-80.0, 80.0, 2)
        M0 = _turn(rng.uniform(-5, 5, 2), rng.uniform(0, 2 * math.pi))
        M0[:3, 3] += rng.uniform(-30.0, 30.0, 3)
        phis = rng.uniform(-0.6, 0.6) + rng.uniform(0.05, 1.2) * np.sin(np.linspace(0, 2 * math.pi, 90))
        M = np.stack([_turn(p, f) @ M0 for f in phis])
        assert axis_of_rotation(M) == pytest.approx(p, abs=1e-9)
        M[int(rng.integers(1, 90)), 1, 3] += 1e-3
        assert axis_of_rotation(M) is None


def test_axis_of_rotation_refuses_other_motions():
    T = np.stack([np.eye(4)] * 5)
    T[:, 0, 3] = np.arange(5.0)                           # a translation
    assert axis_of_rotation(T) is None
    assert axis_of_rotation(np.stack([np.eye(4)] * 5)) is None      # no motion at all
    M = np.stack([_turn((1.0, 2.0), f) for f in np.linspace(0, 1, 5)])
    M[3, 0, 3] += 1e-3                                     # one pose off the axis
    assert axis_of_rotation(M) is None


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_turned_parts_are_surfaces_of_revolution(stem, tmp_path_factory):
    """Every part the check turns about its own axis: its mesh's vertices, turned by an odd
    angle, lie on the mesh to the tessellation (2t); for a keyed shaft, outside its slab."""
    out = tmp_path_factory.getbasetemp() / "check_out_shortcuts"
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    asm = assemble(d, out)
    t = asm.mesh_tolerance
    rng = np.random.default_rng(7)
    seen = set()
    kinds = set()
    for name, part in asm.lay.parts.items():
        slabs = unrevolved_slabs(part.spec)
        if not (is_revolved(part.spec) or slabs):
            continue
        m = asm.meshes[name]
        if id(m) in seen:
            continue
        seen.add(id(m))
        kinds.add(getattr(part.spec, "kind", type(part.spec).__name__))
        v = np.asarray(m.vertices)
        keep = np.ones(len(v), bool)
        for k0, k1 in slabs:
            keep &= (v[:, 2] < k0 - 0.5) | (v[:, 2] > k1 + 0.5)
        pts = v[keep][rng.choice(int(keep.sum()), size=min(300, int(keep.sum())), replace=False)]
        a = math.radians(13.7)
        R = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        dist = _point_distances(m, pts @ R.T)
        assert dist.max() <= 2 * t, (name, float(dist.max()))
    assert {"bearing_outer", "bearing_inner", "PinSpec"} <= kinds


def _point_distances(m, pts):
    """Distance (mm) of each point from the mesh's surface: fcl, a sphere of radius 0 each."""
    bvh = fcl.BVHModel()
    bvh.beginModel(len(m.vertices), len(m.faces))
    bvh.addSubModel(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64))
    bvh.endModel()
    mesh = fcl.CollisionObject(bvh, fcl.Transform())
    out = []
    for x in pts:
        s = fcl.CollisionObject(fcl.Sphere(1e-12), fcl.Transform(np.asarray(x, float)))
        out.append(max(fcl.distance(mesh, s, fcl.DistanceRequest(), fcl.DistanceResult()), 0.0))
    return np.array(out)


def _pair(rep, a, b):
    return next(p for p in rep.pairs if {p.pair.a, p.pair.b} == {a, b})


def test_keyed_shaft_and_its_ring_measured_once_equal_fcl_as_they_move(tmp_path_factory, monkeypatch):
    """Hoeken's input shaft (keyed, so no surface of revolution) turns in the base's bore:
    co-rotated, the pair has one relative pose, measured once, and its distance is the one fcl
    measures on the layout's own placements at every pose; with the slab guard refusing (as for
    a partner that reaches the keyseat), the pair is measured as it moves and gives the same.
    (The DIN 471 ring under the base grips the shaft's groove and turns with it: no relative
    motion, a pair measured once by the engine.)"""
    from cadgen.validation import keyed
    out = tmp_path_factory.getbasetemp() / "check_out_shortcuts"
    d = load_design(ROOT / "designs" / "hoeken.toml")
    asm = assemble(d, out)
    th = poses_of(d, 12)
    T = assembly_transforms(asm, th)
    ring, shaft = "base", "shaft_A0"
    from cadgen.validation import motion
    only = [p for p in motion.motion_pairs(asm) if {p.a, p.b} == {ring, shaft}]
    monkeypatch.setattr(motion, "motion_pairs", lambda asm_: only)     # this pair alone
    rep, _ = run_motion(asm, th)
    pr = _pair(rep, ring, shaft)
    assert pr.certificate.n_queries == 0 and np.ptp(pr.distance) == 0.0
    u = rep.distance_uncertainty
    for i in range(len(th)):
        Mi = np.linalg.inv(T[ring][i]) @ T[shaft][i]
        truth = mesh_distance(asm.meshes[ring], asm.meshes[shaft], Mi)
        assert pr.distance[i] == pytest.approx(truth, abs=u)
    monkeypatch.setattr(keyed.SlabGuard, "gap", lambda *a, **k: -math.inf)
    monkeypatch.setattr("cadgen.validation.motion.slab_gap", lambda *a, **k: -math.inf)
    rep2, _ = run_motion(asm, th)
    pr2 = _pair(rep2, ring, shaft)
    # measured as it moves: no pose repeats the relative pose of another (co-rotated: all do)
    assert np.all(pr2.distance_exact)
    assert rep2.stats["pruned_repeated_relative_pose"] == 0 < rep.stats["pruned_repeated_relative_pose"]
    assert pr2.distance == pytest.approx(pr.distance, abs=u)
    assert [c.passed for c in pr2.checks] == [c.passed for c in pr.checks]


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_slab_gap_on_the_vertices_is_the_one_on_the_hull(stem, tmp_path_factory):
    """The keyseat slab's gap to every partner, from the partner's vertices (as the check
    computes it: no hull to build) and from its convex hull's: equal."""
    from cadgen.validation.keyed import slab_gap
    out = tmp_path_factory.getbasetemp() / "check_out_shortcuts"
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    asm = assemble(d, out)
    T = assembly_transforms(asm, poses_of(d, 24))
    n = 0
    for s_, slabs in asm.partly_revolved.items():
        for p_ in T:
            if p_ != s_:
                b = asm.bodies[p_]
                got = slab_gap(T[s_], T[p_], b.vertices, slabs, asm.mesh_tolerance)
                assert got == slab_gap(T[s_], T[p_], b.hull, slabs, asm.mesh_tolerance)
                n += math.isfinite(got)
    assert n >= 5


def test_a_separating_plane_never_hides_an_intersection_volume():
    """Spacers (tubes) and plates placed at random, many of them face to face (the stacked
    case the shortcut is for), some sunk into each other by 0.05 mm, some tilted: wherever
    plane_apart finds a plane, manifold3d's boolean measures no volume; where they overlap by
    0.05 mm it finds none; on all the vertices it finds what it finds on the hulls' (Queries.volume
    tests the vertices: no hull to build); and Queries.volume gives the boolean's value wherever
    it finds none."""
    rng = np.random.default_rng(7)
    plate = trimesh.creation.box(extents=(40.0, 30.0, 6.0))
    tube = trimesh.creation.annulus(r_min=3.0, r_max=6.0, height=5.0, sections=40)
    A, B = Body(name="plate", mesh=plate), Body(name="tube", mesh=tube)
    q = Queries()
    n_apart = n_overlap = 0
    for k in range(120):
        c, s = math.cos(rng.uniform(0, 2 * math.pi)), math.sin(rng.uniform(0, 2 * math.pi))
        M = np.array([[c, -s, 0, rng.uniform(-25, 25)], [s, c, 0, rng.uniform(-20, 20)],
                      [0, 0, 1, 0], [0, 0, 0, 1.0]])
        case = k % 4
        if case == 0:
            M[2, 3] = 3.0 + 2.5               # on the plate's top face, touching
        elif case == 1:
            M[2, 3] = -3.0 - 2.5              # under it, touching
        elif case == 2:                       # sunk 0.05 mm into it, over the plate
            M[:2, 3] = rng.uniform(-13, 13), rng.uniform(-8, 8)
            M[2, 3] = 3.0 + 2.5 - 0.05
        else:                                 # tilted by up to 3 deg about x, resting near the top
            a = math.radians(rng.uniform(-3, 3))
            M[:3, :3] = M[:3, :3] @ np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)],
                                              [0, math.sin(a), math.cos(a)]])
            M[2, 3] = 3.0 + 2.5 + rng.uniform(-0.2, 0.4)
        boolean = float((A.manifold ^ B.manifold.transform(M[:3, :4])).volume())
        apart = plane_apart(A.hull, B.hull, M)
        assert plane_apart(A.vertices, B.vertices, M) == apart     # the vertices: the same extents
        if apart:
            n_apart += 1
            assert abs(boolean) < 1e-9, (k, boolean)
        if case == 2:
            assert not apart
            if boolean > 1e-3:
                n_overlap += 1
        v = q.volume(A, B, M)
        assert v == (0.0 if apart else pytest.approx(boolean, abs=1e-12))
    assert n_apart >= 60 and n_overlap >= 15      # both ways exercised
    assert q.n["plane_apart"] == n_apart


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_the_slab_guards_axial_bound_is_below_its_fcl_gap(stem, tmp_path_factory):
    """The keyseat slab's guard answers from the axial bound when that is enough for the
    caller (no BVH): over every partner of every keyed shaft at the first pose, that bound less
    t is never above the gap fcl measures from the prism less t, and it is positive for the
    partners around the shaft (the base's bore, the ring gear)."""
    from cadgen.validation.keyed import SlabGuard
    out = tmp_path_factory.getbasetemp() / "check_out_shortcuts"
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    asm = assemble(d, out)
    T = assembly_transforms(asm, poses_of(d, 2))
    t = asm.mesh_tolerance
    n = 0
    for s_, slabs in asm.partly_revolved.items():
        guard = SlabGuard(asm.bodies[s_], slabs)
        for p_ in T:
            if p_ == s_:
                continue
            M = np.linalg.inv(T[s_][0]) @ T[p_][0]
            full = guard.gap(asm.bodies[p_], M, Queries(), t)
            fast = guard.gap(asm.bodies[p_], M, Queries(), t, need=-1.0)
            assert fast <= full + 1e-9, (s_, p_, fast, full)
            n += fast > 0.0
    assert n >= 2

"""Tests of the generic motion checker: every truth is computed another way (analytic
volumes and distances, or the unpruned reference method)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import trimesh

from cadgen.validation import (
    Body,
    Pair,
    Reach,
    check_motion,
    check_motion_plain,
    circumferential_backlash,
    manifold_to_trimesh,
    rotational_backlash,
    trimesh_to_manifold,
    watertight,
)


# ---------------------------------------------------------------------------- helpers
def box(extents, centre=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=extents)
    m.apply_translation(centre)
    return m


def cylinder(r, h, sections, centre=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    m = trimesh.creation.cylinder(radius=r, height=h, sections=sections)
    m.apply_translation(centre)
    return m


def boolean(op, *meshes) -> trimesh.Trimesh:
    ms = [trimesh_to_manifold(m) for m in meshes]
    out = ms[0]
    for m in ms[1:]:
        out = out - m if op == "-" else out + m
    return manifold_to_trimesh(out)


def sagitta(r, sections) -> float:
    """Largest distance between a circle and its inscribed regular polygon (mm)."""
    return r * (1 - math.cos(math.pi / sections))


def translations(xyz) -> np.ndarray:
    xyz = np.atleast_2d(xyz)
    T = np.tile(np.eye(4), (len(xyz), 1, 1))
    T[:, :3, 3] = xyz
    return T


def planar(theta, x=0.0, y=0.0, z=0.0, about=(0.0, 0.0)) -> np.ndarray:
    """Rotations by theta (n,) about the z axis through `about`, then translation (x, y, z)."""
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    n = len(theta)
    c, s = np.cos(theta), np.sin(theta)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    ax, ay = about
    T[:, 0, 3] = ax - (c * ax - s * ay) + np.broadcast_to(x, n)
    T[:, 1, 3] = ay - (s * ax + c * ay) + np.broadcast_to(y, n)
    T[:, 2, 3] = np.broadcast_to(z, n)
    return T


def box_overlap_volume(ca, ea, cb, eb) -> np.ndarray:
    """Analytic overlap volume of axis-aligned boxes: centres (n, 3), extents (3,)."""
    lo = np.maximum(ca - np.asarray(ea) / 2, cb - np.asarray(eb) / 2)
    hi = np.minimum(ca + np.asarray(ea) / 2, cb + np.asarray(eb) / 2)
    return np.prod(np.clip(hi - lo, 0, None), axis=1)


def box_distance(ca, ea, cb, eb) -> np.ndarray:
    gap = np.abs(ca - cb) - (np.asarray(ea) + np.asarray(eb)) / 2
    return np.linalg.norm(np.clip(gap, 0, None), axis=1)


def fixed(n) -> np.ndarray:
    return np.tile(np.eye(4), (n, 1, 1))


# ---------------------------------------------------------------------------- interference
def test_boxes_sliding_through_each_other_volume_and_worst_pose():
    n = 61
    ea, eb = (10.0, 4.0, 3.0), (6.0, 3.0, 2.0)
    xs = np.linspace(-11.0, 9.0, n)
    cb = np.c_[xs, np.full(n, 1.2), np.full(n, 0.9)]  # partial overlap in y and z too
    ca = np.zeros((n, 3))
    truth = box_overlap_volume(ca, ea, cb, eb)
    A, B = Body(name="a", mesh=box(ea)), Body(name="b", mesh=box(eb))
    poses = np.linspace(0.0, 120.0, n)
    rep = check_motion([A, B], {"a": fixed(n), "b": translations(cb)},
                       [Pair(a="a", b="b", kind="free", min_clearance=0.0)],
                       poses_deg=poses, mesh_tolerance=0.0)
    pr = rep.pair("a", "b")
    np.testing.assert_allclose(pr.volume, truth, rtol=1e-6, atol=1e-6)
    chk = pr.interference
    assert not chk.passed and not rep.passed
    assert chk.worst_value == pytest.approx(truth.max(), rel=1e-6)
    assert truth[chk.worst_index] == pytest.approx(truth.max(), rel=1e-9)
    fails = truth > 1e-9
    first, last = np.flatnonzero(fails)[[0, -1]]
    assert chk.fail_bands == ((poses[first], poses[last]),)
    assert chk.n_fail == fails.sum()
    # distance is 0 where they overlap and the analytic box distance elsewhere (exact boxes)
    dist_truth = box_distance(ca, ea, cb, eb)
    np.testing.assert_allclose(pr.distance[pr.distance_exact], dist_truth[pr.distance_exact],
                               atol=1e-6)
    assert np.all(pr.distance <= dist_truth + 1e-9)  # lower bounds never exceed the truth


def test_body_inside_another_is_interference_although_surfaces_never_cross():
    big, small = Body(name="big", mesh=box((10, 10, 10))), Body(name="small", mesh=box((2, 2, 2)))
    n = 5
    cb = np.c_[np.linspace(0, 2, n), np.zeros(n), np.zeros(n)]
    rep = check_motion([big, small], {"big": fixed(n), "small": translations(cb)},
                       [Pair(a="big", b="small", kind="free", min_clearance=0.0)],
                       poses_deg=np.arange(n), mesh_tolerance=0.0)
    np.testing.assert_allclose(rep.pairs[0].volume, 8.0, rtol=1e-6)
    assert rep.pairs[0].contact.all() and not rep.passed
    # the reversed order (the small body as `a`) finds it too
    rep2 = check_motion([big, small], {"big": fixed(n), "small": translations(cb)},
                        [Pair(a="small", b="big", kind="free", min_clearance=0.0)],
                        poses_deg=np.arange(n), mesh_tolerance=0.0)
    np.testing.assert_allclose(rep2.pairs[0].volume, 8.0, rtol=1e-6)


# ---------------------------------------------------------------------------- distances
def icosphere(r, subdiv=3):
    m = trimesh.creation.icosphere(subdivisions=subdiv, radius=r)
    # the mesh tolerance: how far the faces dip inside the true sphere
    plane_dist = np.abs(np.einsum("ij,ij->i", m.face_normals, m.triangles[:, 0]))
    return m, float(r - plane_dist.min())


def test_sphere_distances_equal_analytic_within_twice_mesh_tolerance():
    r1, r2 = 3.0, 2.0
    m1, t1 = icosphere(r1)
    m2, t2 = icosphere(r2)
    t = max(t1, t2)
    n = 40
    D = np.linspace(5.2, 12.0, n)  # centre distances: gaps 0.2 .. 7 mm
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    cb = np.c_[D * np.cos(theta), D * np.sin(theta), np.zeros(n)]
    clearance = 1.0
    rep = check_motion([Body(name="s1", mesh=m1), Body(name="s2", mesh=m2)],
                       {"s1": fixed(n), "s2": translations(cb)},
                       [Pair(a="s1", b="s2", kind="free", min_clearance=clearance)],
                       poses_deg=np.degrees(theta), mesh_tolerance=t, distance_margin=0.5)
    pr = rep.pair("s1", "s2")
    truth = D - r1 - r2
    ex = pr.distance_exact
    assert ex.sum() >= 5  # the near poses were measured...
    assert (~ex).sum() >= 10  # ...and the far ones pruned
    assert np.all(np.abs(pr.distance[ex] - truth[ex]) <= 2 * t)
    assert np.all(pr.distance[~ex] <= truth[~ex] + 2 * t)  # lower bounds
    assert np.all(truth[~ex] > clearance + 2 * t)  # pruned only where it cannot bind
    assert np.all(pr.volume == 0)
    # conservative verdict: fail wherever the reading minus 2t is below the requirement
    c = pr.clearance
    expected_fail = pr.distance - 2 * t < clearance
    assert c.n_fail == expected_fail.sum() > 0 and not c.passed
    assert np.all(truth[expected_fail] < clearance + 4 * t)
    assert rep.distance_uncertainty == pytest.approx(2 * t)


def test_layer_pruning_plates_on_two_layers():
    n = 73
    ea = (20.0, 10.0, 3.0)
    xs = np.linspace(-30, 30, n)
    ca = np.tile([0.0, 0.0, 1.5], (n, 1))
    cb = np.c_[xs, np.full(n, 2.0), np.full(n, 3.5 + 1.5)]  # z layers [0, 3] and [3.5, 6.5]
    A = Body(name="lower", mesh=box(ea), layer_z=(-1.5, 1.5))
    B = Body(name="upper", mesh=box(ea), layer_z=(-1.5, 1.5))
    truth = box_distance(ca, ea, cb, ea)
    args = ([A, B], {"lower": translations(ca), "upper": translations(cb)})
    pair = Pair(a="lower", b="upper", kind="free", min_clearance=0.3)
    rep = check_motion(*args, [pair], poses_deg=np.arange(n), mesh_tolerance=0.01,
                       distance_margin=0.0)
    pr = rep.pairs[0]
    # the layers prune every pose; one distance is measured: the reported least one (the two
    # boxes' faces face each other: the bracket of engine.Queries settles it without fcl's
    # mesh distance, to the same value)
    assert rep.stats["n_collide"] == rep.stats["n_intersection"] == 0
    assert rep.stats["n_distance"] + rep.stats["n_distance_bracketed"] == 1 and pr.distance_exact.sum() == 1
    assert rep.stats["pruned_by_layer"] == n
    assert np.all(pr.volume == 0)
    assert pr.min_distance == pytest.approx(truth.min(), abs=1e-6) and pr.min_distance_exact
    overl = np.abs(xs) <= 20
    np.testing.assert_allclose(pr.distance[overl], 0.5, atol=1e-9)  # the z gap (a bound, or measured)
    assert np.all(pr.distance <= truth + 1e-9)
    assert rep.passed
    # with a margin beyond the threshold the exact distance is read and equals the analytic one
    rep2 = check_motion(*args, [pair], poses_deg=np.arange(n), mesh_tolerance=0.01,
                        distance_margin=0.5)
    pr2 = rep2.pairs[0]
    assert pr2.distance_exact[overl].all()
    np.testing.assert_allclose(pr2.distance[pr2.distance_exact], truth[pr2.distance_exact],
                               atol=1e-6)
    assert rep2.stats["n_collide"] == 0  # the layers are apart: no collision query at all
    # conservative: 0.5 mm read with +/-0.02 passes 0.47, fails 0.49 over the overlap band
    tight = Pair(a="lower", b="upper", kind="free", min_clearance=0.49)
    ok = Pair(a="lower", b="upper", kind="free", min_clearance=0.47)
    assert check_motion(*args, [ok], poses_deg=np.arange(n), mesh_tolerance=0.01).passed
    bad = check_motion(*args, [tight], poses_deg=np.arange(n), mesh_tolerance=0.01).pairs[0]
    assert not bad.passed
    expected = np.flatnonzero(truth - 0.02 < 0.49)  # poses are labelled by their index
    assert bad.clearance.fail_bands == ((expected[0], expected[-1]),)
    assert np.all(np.abs(xs[expected]) <= 20.1)  # only where the plates overlap


def link_with_bore(R, sections, thickness=3.0, length=20.0, width=10.0):
    plate = box((length, width, thickness))
    return boolean("-", plate, cylinder(R, thickness * 3, sections))


def test_pin_in_bore_radial_clearance_and_too_small_hole():
    sec = 64
    r_pin, c = 2.0, 0.1
    t = sagitta(r_pin + c, sec)
    link = Body(name="link", mesh=link_with_bore(r_pin + c, sec))
    pin = Body(name="pin", mesh=cylinder(r_pin, 8.0, sec))
    n = 36
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    # both move in the world; the pin turns in its bore about the common axis
    T_link = planar(theta * 0.3, x=5.0, y=-3.0)
    T_pin = planar(theta * 0.3 + theta, x=5.0, y=-3.0)
    tf = {"link": T_link, "pin": T_pin}
    pair = Pair(a="pin", b="link", kind="joint", min_clearance=0.05)
    rep = check_motion([link, pin], tf, [pair], poses_deg=np.degrees(theta), mesh_tolerance=t)
    pr = rep.pairs[0]
    assert np.all(np.abs(pr.distance - c) <= 2 * t)
    # the pin turns about the bore's axis: the axial bound (c less the polygons' sagitta) holds
    # at every angle, so only the least distance is measured; the plain method measures every
    # pose: equal where measured, never below the bound elsewhere
    assert rep.stats["pruned_by_axial_bound"] > 0 and pr.distance_exact.any()
    plain = check_motion_plain([link, pin], tf, [pair], poses_deg=np.degrees(theta), mesh_tolerance=t)
    ex = pr.distance_exact
    assert np.allclose(pr.distance[ex], plain.pairs[0].distance[ex], atol=1e-9)
    assert np.all(pr.distance[~ex] <= plain.pairs[0].distance[~ex] + 1e-9)
    assert np.all(pr.distance[~ex] >= c - 2 * t)
    assert pr.clearance.name == "radial_clearance" and pr.clearance.passed and rep.passed
    assert rep.to_dict()["pairs"][0]["radial_clearance"] == pytest.approx(c, abs=2 * t)
    # a pin fixed in its link (constant relative pose) is measured once, at any world motion
    tf_fixed = {"link": T_link, "pin": T_link}
    rep_f = check_motion([link, pin], tf_fixed, [pair], poses_deg=np.degrees(theta),
                         mesh_tolerance=t)
    assert rep_f.stats["n_distance"] == 1 and rep_f.stats["pruned_repeated_relative_pose"] == n - 1
    assert np.all(rep_f.pairs[0].distance == rep_f.pairs[0].distance[0])
    assert abs(rep_f.pairs[0].distance[0] - c) <= 2 * t and rep_f.pairs[0].distance_exact.all()
    # a fit asking for more than is there fails
    strict = Pair(a="pin", b="link", kind="joint", min_clearance=0.11)
    assert not check_motion([link, pin], tf, [strict], poses_deg=np.degrees(theta),
                            mesh_tolerance=t).passed
    # a hole smaller than its pin: interference of about pi (r^2 - R^2) * thickness
    small = Body(name="link", mesh=link_with_bore(1.9, sec))
    rep3 = check_motion([small, pin], tf, [pair], poses_deg=np.degrees(theta), mesh_tolerance=t)
    pr3 = rep3.pairs[0]
    expect = math.pi * (2.0 ** 2 - 1.9 ** 2) * 3.0
    assert not pr3.interference.passed and pr3.interference.n_fail == n
    np.testing.assert_allclose(pr3.volume, expect, rtol=0.03)
    assert np.all(pr3.distance == 0)


# ---------------------------------------------------------------------------- backlash
def keyed_shaft_and_hub(key_w, slot_w, key_tip=7.0):
    shaft = boolean("+", cylinder(5.0, 6.0, 128),
                    box((key_tip - 4.0, key_w, 6.0), centre=((key_tip + 4.0) / 2, 0, 0)))
    hub = boolean("-", cylinder(12.0, 4.0, 128), cylinder(5.3, 10.0, 128),
                  box((8.0, slot_w, 10.0), centre=(4.0, 0, 0)))
    return Body(name="shaft", mesh=shaft), Body(name="hub", mesh=hub)


def test_rotational_backlash_key_in_slot_equals_analytic_angle():
    k, w, x0 = 2.0, 2.6, 7.0
    shaft, hub = keyed_shaft_and_hub(k, w, x0)
    # the key's outer corner (x0, k/2) reaches the slot wall y = w/2 after turning by:
    truth = math.asin((w / 2) / math.hypot(x0, k / 2)) - math.atan2(k / 2, x0)
    tol = 1e-4
    # place both somewhere in the world: b's axis moves with it
    T = planar([0.7], x=3.0, y=-2.0, z=1.0)[0]
    axis_point = T[:3, 3]
    res = rotational_backlash(hub, T, shaft, T, axis_point, (0, 0, 1),
                              max_angle_rad=0.5, tol_rad=tol)
    ccw, cw = res
    assert not res.interfering
    for v in (ccw, cw):
        assert truth - tol <= v <= truth + 1e-6
    # the same axis given upside down swaps nothing here (symmetric), but flips the sense
    res2 = rotational_backlash(hub, T, shaft, T, axis_point, (0, 0, -1),
                               max_angle_rad=0.5, tol_rad=tol)
    assert res2.ccw_rad == pytest.approx(cw, abs=tol) and res2.cw_rad == pytest.approx(ccw, abs=tol)
    # an off-centre placement of the shaft in its slot makes the two ways differ
    phase = 0.02
    Tb = T @ planar([phase])[0]
    ccw3, cw3 = rotational_backlash(hub, T, shaft, Tb, axis_point, (0, 0, 1),
                                    max_angle_rad=0.5, tol_rad=tol)
    assert ccw3 == pytest.approx(truth - phase, abs=tol)
    assert cw3 == pytest.approx(truth + phase, abs=tol)
    assert circumferential_backlash(ccw3 + cw3, 6.0) == pytest.approx(2 * truth * 6.0, abs=6 * 2 * tol)


def test_rotational_backlash_flags_interference_and_no_engagement():
    shaft, hub = keyed_shaft_and_hub(2.8, 2.6)  # key wider than its slot
    res = rotational_backlash(hub, np.eye(4), shaft, np.eye(4), (0, 0, 0), (0, 0, 1),
                              max_angle_rad=0.5, tol_rad=1e-4)
    assert res.interfering and res.ccw_rad == -math.inf and res.cw_rad == -math.inf
    assert json.dumps(res.to_dict())
    shaft, hub = keyed_shaft_and_hub(2.0, 2.6)
    res = rotational_backlash(hub, np.eye(4), shaft, np.eye(4), (0, 0, 0), (0, 0, 1),
                              max_angle_rad=0.01, tol_rad=1e-4)  # contact lies at 0.043 rad
    assert not res.interfering and res.ccw_rad == math.inf and res.cw_rad == math.inf


# ---------------------------------------------------------------------------- independent route
@pytest.mark.parametrize("collide_first", [False, True])
def test_pruned_check_agrees_with_plain_check_on_random_poses(collide_first):
    rng = np.random.default_rng(20240607)
    sec = 48
    meshes = {
        "plate": box((30.0, 20.0, 3.0)),
        "bar": box((25.0, 6.0, 3.0)),
        "ball": trimesh.creation.icosphere(subdivisions=2, radius=4.0),
        "link": link_with_bore(2.1, sec),
        "pin": cylinder(2.0, 10.0, sec),
        "cube": box((2.0, 2.0, 2.0)),
    }
    bodies = [Body(name=k, mesh=m) for k, m in meshes.items()]
    n = 30
    tf = {}
    for k in meshes:
        T = planar(rng.uniform(0, 2 * np.pi, n), x=rng.uniform(-15, 15, n),
                   y=rng.uniform(-10, 10, n), z=rng.choice([0.0, 1.0, 3.5, 8.0], n))
        tf[k] = T
    names = list(meshes)
    pairs = [Pair(a=a, b=b, kind="free", min_clearance=0.4)
             for i, a in enumerate(names) for b in names[i + 1:]]
    kw = dict(poses_deg=np.arange(n) * 12.0, mesh_tolerance=0.005)
    fast = check_motion(bodies, tf, pairs, collide_first=collide_first, **kw)
    assert (fast.stats["n_collide"] > 0) == collide_first
    plain = check_motion_plain(bodies, tf, pairs, **kw)
    assert fast.stats["n_intersection"] < plain.stats["n_intersection"]
    some_overlap = some_pruned = 0
    for pf, pp in zip(fast.pairs, plain.pairs):
        np.testing.assert_allclose(pf.volume, pp.volume, rtol=1e-5, atol=1e-6)
        ex = pf.distance_exact
        np.testing.assert_allclose(pf.distance[ex], pp.distance[ex], atol=1e-5)
        assert np.all(pf.distance[~ex] <= pp.distance[~ex] + 1e-9)
        for cf, cp in zip(pf.checks, pp.checks):
            assert (cf.passed, cf.n_fail, cf.fail_bands) == (cp.passed, cp.n_fail, cp.fail_bands)
        assert pf.interference.worst_value == pytest.approx(pp.interference.worst_value, abs=1e-6)
        some_overlap += int((pp.volume > 0).sum())
        some_pruned += int((~ex).sum())
    assert some_overlap > 5 and some_pruned > 50  # the sample exercised both routes


# ---------------------------------------------------------------------------- misc
def test_watertight_and_unmeasurable_volume_fails():
    good = box((4, 4, 4))
    open_mesh = trimesh.Trimesh(good.vertices, good.faces[1:], process=False)
    A, B = Body(name="good", mesh=good), Body(name="open", mesh=open_mesh)
    assert watertight([A, B]) == {"good": True, "open": False}
    n = 3
    cb = np.c_[[1.0, 3.0, 20.0], np.zeros(n), np.zeros(n)]
    rep = check_motion([A, B], {"good": fixed(n), "open": translations(cb)},
                       [Pair(a="good", b="open", kind="gear")], poses_deg=np.arange(n),
                       mesh_tolerance=0.0)
    v = rep.pairs[0].volume
    assert np.isnan(v[0]) and np.isnan(v[1]) and v[2] == 0.0  # far apart: known to be 0
    assert not rep.pairs[0].interference.passed
    json.dumps(rep.to_dict())


def test_report_is_json_and_states_the_mesh_uncertainty():
    A, B = Body(name="a", mesh=box((1, 1, 1))), Body(name="b", mesh=box((1, 1, 1)))
    n = 4
    rep = check_motion([A, B], {"a": fixed(n), "b": translations(np.c_[np.arange(n) + 0.5,
                                                                        np.zeros(n), np.zeros(n)])},
                       [Pair(a="a", b="b", kind="free", min_clearance=0.1)],
                       poses_deg=np.arange(n) * 90.0, mesh_tolerance=0.01)
    d = json.loads(json.dumps(rep.to_dict()))
    assert d["mesh_tolerance"] == 0.01 and d["distance_uncertainty"] == 0.02
    assert "twice the mesh tolerance" in d["note"]
    assert d["pairs"][0]["checks"][0]["name"] == "interference_volume"
    assert d["passed"] is False and len(d["pairs"][0]["distance"]) == n


def test_bad_input_is_named():
    A, B = Body(name="a", mesh=box((1, 1, 1))), Body(name="b", mesh=box((1, 1, 1)))
    pair = Pair(a="a", b="b", kind="free", min_clearance=0.1)
    kw = dict(poses_deg=np.arange(3), mesh_tolerance=0.01)
    with pytest.raises(ValueError, match="'c'.*not among the bodies"):
        check_motion([A, B], {"a": fixed(3), "b": fixed(3)},
                     [Pair(a="a", b="c", kind="free", min_clearance=0.1)], **kw)
    with pytest.raises(ValueError, match=r"transforms\['b'\] must have shape \(3, 4, 4\)"):
        check_motion([A, B], {"a": fixed(3), "b": fixed(2)}, [pair], **kw)
    skew = fixed(3)
    skew[1, 0, 0] = 2.0
    with pytest.raises(ValueError, match=r"not a rigid transform at pose indices \[1\]"):
        check_motion([A, B], {"a": fixed(3), "b": skew}, [pair], **kw)
    mirror = fixed(3)
    mirror[2, 2, 2] = -1.0                       # orthogonal, but a reflection (det -1)
    with pytest.raises(ValueError, match=r"not a rigid transform at pose indices \[2\]"):
        check_motion([A, B], {"a": fixed(3), "b": mirror}, [pair], **kw)
    proj = fixed(3)
    proj[0, 3, 0] = 1e-3                         # a last row that is not (0, 0, 0, 1)
    with pytest.raises(ValueError, match=r"not a rigid transform at pose indices \[0\]"):
        check_motion([A, B], {"a": proj, "b": fixed(3)}, [pair], **kw)
    ok = fixed(3)
    ok[1, :2, :2] = [[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]]
    check_motion([A, B], {"a": fixed(3), "b": ok}, [pair], **kw)     # a rotation is rigid
    with pytest.raises(ValueError, match="duplicate body name 'a'"):
        check_motion([A, A], {"a": fixed(3)}, [], **kw)
    with pytest.raises(ValueError, match="needs min_clearance"):
        Pair(a="a", b="b", kind="free")
    with pytest.raises(ValueError, match="kind 'rigid'"):
        Pair(a="a", b="b", kind="rigid", min_clearance=0.1)
    with pytest.raises(ValueError, match="outside its layer_z"):
        Body(name="z", mesh=box((1, 1, 4)), layer_z=(-1.0, 1.0))


def test_rotational_backlash_on_the_cropped_gear_equals_the_whole_mesh():
    """Reach: the fixed body's triangles out of reach of the turning one are left out of its
    BVH; every answer, and the scan itself (query counts), is the whole mesh's."""
    k, w, x0 = 2.0, 2.6, 7.0
    shaft, _ = keyed_shaft_and_hub(k, w, x0)
    flange = boolean("-", cylinder(40.0, 4.0, 1024), cylinder(5.3, 10.0, 128),
                     box((8.0, w, 10.0), centre=(4.0, 0, 0)),
                     *[cylinder(1.5, 10.0, 64, centre=(30.0 * math.cos(a), 30.0 * math.sin(a), 0))
                       for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)])
    hub = Body(name="hub", mesh=flange)
    T = planar([0.7], x=3.0, y=-2.0, z=1.0)[0]
    p, z = T[:3, 3], np.array([0.0, 0.0, 1.0])
    Tb = T @ planar([0.02])[0]
    cropped = Reach.of(hub, T[None], p[None], z, 8.0)
    assert cropped.bvh is not None                       # most of the flange is out of reach
    whole = Reach.of(hub, T[None], p[None], z, 1e9)
    assert whole.bvh is None and whole.covers(hub, T, p, z, 8.0)
    assert not cropped.covers(hub, T, p + 0.1, z, 8.0) and not cropped.covers(hub, T, p, z, 9.0)
    kw = dict(max_angle_rad=0.5, tol_rad=1e-4)
    res = rotational_backlash(hub, T, shaft, Tb, p, z, **kw)             # crops by itself
    assert res == rotational_backlash(hub, T, shaft, Tb, p, z, reach=whole, **kw)
    assert res == rotational_backlash(hub, T, shaft, Tb, p, z, reach=cropped, **kw)
    truth = math.asin((w / 2) / math.hypot(x0, k / 2)) - math.atan2(k / 2, x0)
    assert res.ccw_rad == pytest.approx(truth - 0.02, abs=1e-4)
    # the kept set against each triangle's distance from the axis (the z axis through p in the
    # hub's frame: the distance of p from the triangle's plan, shapely): every triangle within
    # 8 mm is kept, every one left out is farther
    from shapely.geometry import Point, Polygon
    from cadgen.validation.backlash import within
    pl = np.linalg.inv(T)[:3, :3] @ p + np.linalg.inv(T)[:3, 3]
    tri = hub.triangles
    keep = within(hub, pl[None], z[None], 8.0)
    far = np.array([Polygon(t[:, :2]).buffer(0).distance(Point(pl[:2])) if Polygon(t[:, :2]).area > 0
                    else min(Point(v[:2]).distance(Point(pl[:2])) for v in t) for t in tri])
    assert keep[far <= 8.0].all() and (far[~keep] > 8.0).all()
    assert 0 < keep.sum() < 0.5 * len(tri)

"""The between-poses certificate of the motion engine: a contact strictly between two sampled
poses is found; a pair that never comes near is certified; the motion bound is at least the true
largest displacement between two poses and not far above it."""
from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from cadgen.validation import Body, Pair, check_motion
from cadgen.validation.continuity import Motion, rate_bounds


def _bar():
    m = trimesh.creation.box(extents=(40.0, 1.0, 2.0))
    m.apply_translation((20.0, 0.0, 0.0))            # from the axis to x = 40 mm
    return m


def _post(r, ang_deg):
    m = trimesh.creation.box(extents=(1.0, 1.0, 2.0))
    a = math.radians(ang_deg)
    m.apply_translation((r * math.cos(a), r * math.sin(a), 0.0))
    return m


def _rz(s):
    s = np.asarray(s, float)
    T = np.zeros(s.shape + (4, 4))
    T[..., 0, 0] = T[..., 1, 1] = np.cos(s)
    T[..., 0, 1], T[..., 1, 0] = -np.sin(s), np.sin(s)
    T[..., 2, 2] = T[..., 3, 3] = 1.0
    return T


def _run(post_r, post_deg, n=36):
    s = np.radians(np.arange(n) * 360.0 / n)
    bodies = [Body(name="bar", mesh=_bar()), Body(name="post", mesh=_post(post_r, post_deg))]

    def at(names, x):
        x = np.asarray(x, float)
        return {k: (_rz(x) if k == "bar" else np.broadcast_to(np.eye(4), x.shape + (4, 4)).copy())
                for k in names}
    mo = Motion(params=s, at=at, period=2 * math.pi)
    T = at(["bar", "post"], s)
    rep = check_motion(bodies, T, [Pair(a="post", b="bar", kind="free", min_clearance=0.2)],
                       poses_deg=np.degrees(s), mesh_tolerance=1e-3, motion=mo)
    return rep, mo, bodies


def test_contact_strictly_between_poses_is_found():
    """Poses every 10 deg; a post at 30 mm and 5 deg: at 0 and 10 deg the bar clears it by about
    1.5 mm (sampled: passes), at 5 deg it runs through it."""
    rep, _, _ = _run(30.0, 5.0)
    pr = rep.pairs[0]
    assert pr.interference.passed and pr.clearance.passed       # the samples see nothing
    # nearest sampled approach: a post corner to the bar's long face at 0 or 10 deg
    c = 30 * np.exp(1j * math.radians(5)) + np.array([0.5 + 0.5j, 0.5 - 0.5j, -0.5 + 0.5j, -0.5 - 0.5j])
    near = min(float(np.min(np.abs(np.imag(c * np.exp(-1j * math.radians(p)))))) - 0.5 for p in (0, 10))
    assert pr.clearance.worst_value == pytest.approx(near, abs=2e-3)
    b = pr.between
    assert not b.passed and pr.certificate.found is not None
    found_deg = math.degrees(pr.certificate.found[0])
    # the bar (half width 0.5) meets the post (half width 0.5) where 30 sin(|a - 5|) < ~1.2 mm
    assert abs(found_deg - 5.0) < 2.5 and pr.certificate.found[1] < 0.2 + 2e-3
    assert not rep.passed


def test_far_pair_is_certified_without_subdivision_trouble():
    rep, _, _ = _run(55.0, 5.0)                 # beyond the bar's end (40 mm): never near
    pr = rep.pairs[0]
    assert pr.passed and pr.between.passed and pr.certificate.certified
    assert pr.certificate.least_bound >= 0.2 + 2e-3
    # the reported least distance is measured: 55 - 0.5 - 40 (the bar's tip) at 5 deg +- a bit
    assert pr.min_distance_exact and pr.min_distance == pytest.approx(
        math.hypot(55 * math.cos(math.radians(5)) - 40, 55 * math.sin(math.radians(5))) - 0.5, abs=0.6)


def test_motion_bound_covers_the_true_displacement():
    """The bar's far corner (40, 0.5) moves on an arc of radius 40.003 mm: over 10 deg a chord of
    2 x 40.003 sin 5 deg. The bound is at least that and within 1 % of the arc."""
    _, mo, bodies = _run(55.0, 5.0)
    s0 = np.radians(np.arange(0, 350, 10.0))
    D = rate_bounds(mo, "post", "bar", bodies[0], s0, s0 + math.radians(10))
    r = math.hypot(40.0, 0.5)
    assert np.all(D >= 2 * r * math.sin(math.radians(5)))
    assert np.all(D <= 1.01 * r * math.radians(10) + 1e-9)


def _rigid(R, t):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def _rot(axis, ang):
    return trimesh.transformations.rotation_matrix(ang, axis)[:3, :3]


def test_rigid_groups_share_the_leaders_rates_and_give_the_pairs_own_bound():
    """Fasteners fixed to a moving link (one upright, one flipped and turned about z, one tilted)
    are grouped with it; the bound of each against another moving link from the leaders'
    relative rates equals the one from the pair's own transforms (the same formula on other
    inputs), planar and in 3-D; a tilted one is left to its own; a body that drifts 1e-6 mm off
    the link is not grouped."""
    from cadgen.validation.continuity import RigidGroups, bounds_from, fine_params, group_bounds
    s = np.radians(np.arange(0.0, 360.0, 10.0))
    S, h = fine_params(s, np.r_[s[1:], s[0] + 2 * math.pi])
    x = S.ravel()
    for planar in (True, False):
        link = _rz(x)
        link[:, :3, 3] = np.c_[30 * np.cos(x), 20 * np.sin(2 * x), 0 * x if planar else 3 * np.sin(x)]
        if not planar:
            link[:, :3, :3] = link[:, :3, :3] @ np.stack([_rot([1, 0, 0], 0.2 * math.sin(v)) for v in x])
        other = _rz(-0.5 * x)
        other[:, :3, 3] = np.c_[5 + 0 * x, 2 * np.cos(x), 0 * x]
        att = {"up": _rigid(_rot([0, 0, 1], 0.7), [4.0, -3.0, 2.0]),
               "flipped": _rigid(_rot([0, 0, 1], 1.1) @ _rot([1, 0, 0], math.pi), [-6.0, 1.0, -4.0]),
               "tilted": _rigid(_rot([1, 1, 0], 0.4), [2.0, 2.0, 1.0])}
        T = {"link": link, "other": other, **{k: link @ C for k, C in att.items()}}
        drift = link @ att["up"]
        drift[:, 0, 3] += 1e-6 * np.sin(x)
        T["drift"] = drift
        shape = (len(s), S.shape[1], 4, 4)
        fine = {"h": h, "T": {k: v.reshape(shape) for k, v in T.items()}, "rates": {}}
        fine["groups"] = RigidGroups(fine["T"])
        g = fine["groups"]
        assert g["link"][0] == g["up"][0] == g["flipped"][0] == g["tilted"][0] == "link"
        assert g["drift"][0] == "drift" and g["other"][0] == "other"
        mesh = trimesh.creation.box(extents=(6.0, 2.0, 3.0))
        mesh.apply_translation((3.0, 1.0, 0.5))
        body = Body(name="x", mesh=mesh)
        for name in ("up", "flipped"):
            for a, b in ((name, "other"), ("other", name)):
                own = bounds_from(fine["T"][a], fine["T"][b], body, h)
                shared = group_bounds(fine, a, b, body)
                assert shared == pytest.approx(own, rel=1e-9, abs=1e-12), (planar, a, b)
        assert group_bounds(fine, "tilted", "other", body) is None
        assert len(fine["rates"]) == 2                     # (link, other) and (other, link)


def _rolling(bump_tip: float, step_deg: float = 6.0):
    """A Cardan-like pair: a disc of radius 9.5 whose centre runs on a circle of 10 mm and turns
    back by the same angle (it rolls on a 10 mm pitch circle inside a 20 mm one) inside a ring
    of inner radius 20 with one bump, 0.2 mm wide, whose tip is at ``bump_tip`` mm from the
    ring's axis, half way between two poses (3 deg). The disc's rim reaches 19.5 mm from the
    axis in the direction of its centre, about 19.5 - 10.26 x^2 at x rad beside it. Returns
    the bodies, the motion and the poses."""
    ring = trimesh.creation.annulus(20.0, 24.0, height=4.0, sections=1024)
    bump = trimesh.creation.box(extents=(21.0 - bump_tip, 0.2, 4.0))
    bump.apply_translation(((21.0 + bump_tip) / 2, 0.0, 0.0))
    bump.apply_transform(trimesh.transformations.rotation_matrix(math.radians(step_deg / 2), [0, 0, 1]))
    disc = trimesh.creation.annulus(7.0, 9.5, height=3.0, sections=1024)     # a wheel with a bore
    A = Body(name="ring", mesh=trimesh.util.concatenate([ring, bump]))
    B = Body(name="disc", mesh=disc)

    def at(names, x):
        x = np.asarray(x, float)
        T = _rz(-x)
        T[:, 0, 3], T[:, 1, 3] = 10 * np.cos(x), 10 * np.sin(x)
        return {k: (T if k == "disc" else np.broadcast_to(np.eye(4), x.shape + (4, 4)).copy())
                for k in names}
    s = np.radians(np.arange(0.0, 360.0, step_deg))
    return A, B, Motion(params=s, at=at, period=2 * math.pi), s


def _fcl_distance(A, B):
    import fcl
    from cadgen.validation.meshes import fcl_transform
    oa, ob = fcl.CollisionObject(A.bvh, fcl.Transform()), fcl.CollisionObject(B.bvh, fcl.Transform())

    def measure(Ta, Tb):
        oa.setTransform(fcl_transform(Ta))
        ob.setTransform(fcl_transform(Tb))
        return max(float(fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)
    return measure


def _certify(A, B, mo, s, gap):
    from cadgen.validation.continuity import certify_pair
    measure = _fcl_distance(A, B)
    T = mo.at(["ring", "disc"], s)
    d = np.array([measure(T["ring"][i], T["disc"][i]) for i in range(len(s))])
    return certify_pair(mo, A, B, s, d, np.ones(len(s), bool), 2 * math.pi, 0.0, measure,
                        lambda Ta, Tb: np.zeros(len(Ta)), gap=gap), d


def test_near_triangles_bound_covers_their_true_motion_and_the_others_stay_away():
    """near_bounds over each interval: the triangles it leaves out (far_triangles) stay at
    least the gap from the ring at every one of 61 samples (fcl distance of those triangles
    alone), and its bound is at least the true largest displacement of the other triangles'
    vertices from either end (dense sampling), within 20 % of it; for this rolling wheel it is
    well below the whole wheel's bound (the points near the instantaneous centre move slowly)."""
    import fcl
    from cadgen.validation.continuity import bounds_from, far_triangles, fine_params, near_bounds
    from cadgen.validation.meshes import bvh_of, fcl_transform
    A, B, mo, s = _rolling(19.49)
    gap = 0.5
    s0, s1 = s, np.r_[s[1:], s[0] + 2 * math.pi]
    S, h = fine_params(s0, s1)
    T = mo.at(["ring", "disc"], S.ravel())
    shape = (len(s0), S.shape[1], 4, 4)
    Ta, Tb = T["ring"].reshape(shape), T["disc"].reshape(shape)
    D = bounds_from(Ta, Tb, B, h)
    Dn = near_bounds(A, B, Ta, Tb, h, D, gap)
    far = far_triangles(A, B, Ta, Tb, D, gap)
    # the near triangles span about +-46 deg of the rim beside the pitch point (rim radius
    # sqrt(190.25 + 190 cos phi) >= 19.49 - 0.5 - D / 2): at most 8.6 mm from the
    # instantaneous centre, against 19.5 mm for the whole wheel
    assert np.all(np.isfinite(Dn)) and np.all(Dn < 0.6 * D)
    V, F = B.vertices, np.asarray(B.mesh.faces)
    ring = fcl.CollisionObject(A.bvh, fcl.Transform())
    for k in (0, 1, 7, 30, 59):
        x = np.linspace(s0[k], s1[k], 61)
        Tk = mo.at(["disc"], x)["disc"]
        P = np.einsum("sij,vj->svi", Tk[:, :3, :3], V) + Tk[:, None, :3, 3]    # (samples, v, 3)
        near = np.unique(F[~far[k]])
        moved = max(np.linalg.norm(P[:, near] - P[0, near], axis=2).max(),
                    np.linalg.norm(P[:, near] - P[-1, near], axis=2).max())
        assert moved <= Dn[k] <= 1.2 * moved, k
        used, local = np.unique(F[far[k]], return_inverse=True)
        rest = fcl.CollisionObject(bvh_of(V[used], local.reshape(-1, 3)), fcl.Transform())
        for Tj in Tk:
            rest.setTransform(fcl_transform(Tj))
            d = fcl.distance(ring, rest, fcl.DistanceRequest(), fcl.DistanceResult())
            assert d >= gap, (k, d)


def test_near_triangles_certificate_finds_the_contact_between_poses_and_certifies_a_clear_one():
    """With the near-triangle bound the certificate still finds a contact that lies strictly
    between two poses (the bump reaches 0.01 mm into the disc's path half way between them,
    which the poses clear by about 0.013 mm), and certifies the same pair with a bump that
    clears it by 0.02 mm, with fewer distance queries than the
    whole disc's bound needs and a least bound no larger than the least distance that dense
    sampling measures."""
    A, B, mo, s = _rolling(19.49)
    cert, d = _certify(A, B, mo, s, gap=0.5)
    assert d.min() > 0.005                               # every pose is clear
    assert cert.found is not None and not cert.certified
    assert abs(math.degrees(cert.found[0]) - 3.0) < 2.0
    A, B, mo, s = _rolling(19.52)
    plain, _ = _certify(A, B, mo, s, gap=None)
    near, _ = _certify(A, B, mo, s, gap=0.5)
    assert plain.certified and near.certified
    assert near.n_queries < plain.n_queries
    measure = _fcl_distance(A, B)
    x = np.radians(np.linspace(0.0, 6.0, 601))
    T = mo.at(["ring", "disc"], x)
    true_min = min(measure(T["ring"][i], T["disc"][i]) for i in range(len(x)))
    assert 0.0 < near.least_bound <= true_min

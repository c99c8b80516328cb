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

"""Generic assembled-motion check: meshes + per-pose rigid transforms + pair lists -> report.

The engine is this module and its helpers :mod:`~cadgen.validation.meshes` (conversions,
watertight), :mod:`~cadgen.validation.bodies` (Body, Pair), :mod:`~cadgen.validation.queries`
(lower bounds, exact queries), :mod:`~cadgen.validation.axial` (the axial bound),
:mod:`~cadgen.validation.reports` (Check, PairReport, MotionReport, the verdict rules) and
:mod:`~cadgen.validation.backlash`. They may import
numpy, numba, trimesh, manifold3d, python-fcl and each other, never kinematics, design,
hardware, export or a CAD kernel (an import-linter contract).

This module knows no linkages. It sees rigid bodies (a triangle mesh in the body's own frame),
one 4x4 homogeneous transform per body per sampled pose (body frame -> world), and a list of
body pairs to check. It returns, per pair and pose, the intersection volume (interference)
and the least distance (clearance), with pass/fail verdicts, worst poses and failing bands;
:mod:`~cadgen.validation.backlash` measures the free rotation of one body about an axis until
it touches another (rotational backlash of a gear mesh).

Units: lengths in mm, volumes in mm^3, angles in rad unless a name ends in ``_deg``
(pose labels, usually the crank angle, are only labels: nothing is computed from them).

How it stays fast (docs/check.md says more):

* every collision structure is built ONCE per body (:class:`Body`): an fcl BVH, a manifold3d
  ``Manifold``, a bounding sphere and the convex-hull vertices; later only transforms move;
* before any mesh query, a lower bound of the distance of every pair at ALL poses is computed
  at once with numpy from the bounding spheres and the world axis-aligned boxes of the convex
  hulls (for planar layers, the box gap along z is the layer gap; for motions turning about z,
  also the gap of the vertical cylinders holding the meshes), and for a pair turning about a
  common z axis the axial bound (:func:`~cadgen.validation.axial.axial_bound`, the same at
  every angle). Where it is positive the pair cannot touch: the volume is exactly 0 and no
  mesh query runs;
* where contact cannot be excluded, one exact fcl query settles contact: ``distance`` is 0
  exactly when the surfaces meet (about 0.05 ms then, and the distance is needed anyway when
  they do not), or ``collide`` first with ``collide_first=True``. Only on contact does
  manifold3d compute the intersection volume (5-10 ms). fcl only tests surfaces, so a body
  entirely inside another is caught by a winding-number test of one vertex (run only where
  the world boxes nest);
* fcl ``distance`` runs only where it can bind: where the lower bound is at most
  ``threshold + uncertainty + distance_margin`` (margin 0 by default). Elsewhere the lower
  bound is reported and flagged as such (``distance_exact`` is False);
* a relative pose of a pair that repeats (to 1e-7: a pin fixed in its link, bodies at rest
  relative to each other) is measured once, and so is one pair of meshes in one relative
  placement across pairs (instances of one part).

Tessellation. A clearance read on meshes is good to about twice the mesh tolerance ``t``
(each of the two surfaces may sit up to ``t`` from the true one, inward on convex faces and
outward on concave ones): ``distance_uncertainty = 2 t``. The verdicts are conservative:

* clearance passes at a pose only if ``distance - 2 t >= min_clearance`` (so a design must
  keep its clearance with a margin of ``2 t``; a reading within the uncertainty fails);
* interference passes at a pose only if ``volume <= max_interference_volume + t**3``
  (``t**3`` is the numerical zero of a volume read on a mesh of tolerance ``t``: touching
  faces can leave slivers of that size); an unmeasurable volume (a mesh that is not
  watertight) fails.

Bands of failing poses are runs of consecutive pose *indices*; a run that wraps from the last
pose to the first of a full turn is reported as two bands.
"""
from __future__ import annotations

import math
import time
from typing import Mapping, Sequence

from dataclasses import replace

import numpy as np

from .axial import pair_bound, raise_fixed, raise_turning
from .bodies import Body, Pair
from .continuity import NEAR_GAP, Motion, bounds_from, certify_pair, fine_params, group_bounds, RigidGroups
from .least import LEAST_REL, beside, distinct, measure_least
from .least import least_free as least_free_per_pose
from .meshes import rigid_inverse
from .parallel import jobs, run_shares, split
from .queries import Queries, lower_bounds, place, refiner
from .reports import Check, MotionReport, PairReport, pair_report

__all__ = ["Body", "Pair", "Motion", "check_motion", "check_motion_plain"]

_RIGID_TOL = 1e-6  # |R^T R - I| and |det R - 1| above this: not a rigid transform
#: relative poses of a pair equal to this quantum (rotation entries; translations in mm) are
#: one pose: measured once (a pin fixed in its link, bodies at rest, a repeating motion)
_DEDUP_QUANTUM = 1e-7


# --------------------------------------------------------------------------------------------
# validation of the inputs
# --------------------------------------------------------------------------------------------
def _validate(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    poses_deg: np.ndarray,
    mesh_tolerance: float,
) -> tuple[dict[str, Body], dict[str, np.ndarray], np.ndarray]:
    by_name: dict[str, Body] = {}
    for b in bodies:
        if not isinstance(b, Body):
            raise ValueError(f"bodies must be Body instances, got {type(b).__name__}")
        if b.name in by_name:
            raise ValueError(f"duplicate body name {b.name!r}")
        by_name[b.name] = b
    poses = np.asarray(poses_deg, dtype=np.float64)
    if poses.ndim != 1 or len(poses) == 0:
        raise ValueError(f"poses_deg must have shape (n,), n >= 1; got shape {poses.shape}")
    n = len(poses)
    if not (math.isfinite(mesh_tolerance) and mesh_tolerance >= 0):
        raise ValueError(f"mesh_tolerance must be a finite length >= 0 mm, got {mesh_tolerance}")
    used = sorted({p.a for p in pairs} | {p.b for p in pairs})
    Ts: dict[str, np.ndarray] = {}
    for name in used:
        if name not in by_name:
            raise ValueError(f"pair names body {name!r}, which is not among the bodies")
        if name not in transforms:
            raise ValueError(f"no transforms for body {name!r}")
        T = np.asarray(transforms[name], dtype=np.float64)
        if T.shape != (n, 4, 4):
            raise ValueError(
                f"transforms[{name!r}] must have shape ({n}, 4, 4) (one per pose), got {T.shape}"
            )
        if not np.all(np.isfinite(T)):
            bad = np.flatnonzero(~np.isfinite(T).all(axis=(1, 2)))
            raise ValueError(f"transforms[{name!r}] is not finite at pose indices {bad[:10].tolist()}")
        Ts[name] = T
    if Ts:
        # rigid: R^T R = I and det R = 1 to _RIGID_TOL, last row (0, 0, 0, 1); all bodies at once
        # (one array pass, not a dozen small calls per body)
        names = list(Ts)
        # the 16 entries as contiguous rows over every body and pose (strided views of the
        # stacked (bodies, n, 4, 4) array cost twice as much on cardan's 584 x 360)
        E = np.ascontiguousarray(np.stack([Ts[k] for k in names]).reshape(-1, 16).T)

        def r(i: int, j: int) -> np.ndarray:
            return E[4 * i + j]
        orth = np.zeros(E.shape[1])
        for a in range(3):                          # |R^T R - I| entry by entry (no einsum)
            for b in range(a, 3):
                g = r(0, a) * r(0, b) + r(1, a) * r(1, b) + r(2, a) * r(2, b)
                if a == b:
                    g -= 1.0
                np.maximum(orth, np.abs(g), out=orth)
        det = (r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1))
               - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
               + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0)))
        last = np.maximum(np.maximum(np.abs(E[12]), np.abs(E[13])), np.maximum(np.abs(E[14]), np.abs(E[15] - 1.0)))
        shape = (len(names), n)
        bad = ((orth > _RIGID_TOL) | (np.abs(det - 1) > _RIGID_TOL) | (last > 0)).reshape(shape)
        for j in np.flatnonzero(bad.any(axis=1)):
            raise ValueError(f"transforms[{names[j]!r}] is not a rigid transform at pose indices "
                             f"{np.flatnonzero(bad[j])[:10].tolist()}")
    seen = set()
    for p in pairs:
        key = frozenset((p.a, p.b))
        if key in seen:
            raise ValueError(f"pair ({p.a}, {p.b}) is listed twice")
        seen.add(key)
    return by_name, Ts, poses


# --------------------------------------------------------------------------------------------
# the checks
# --------------------------------------------------------------------------------------------
def check_motion(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    *,
    poses_deg: np.ndarray,
    mesh_tolerance: float,
    distance_margin: float = 0.0,
    collide_first: bool = False,
    motion: Motion | None = None,
    least_free: bool = False,
) -> MotionReport:
    """Interference and clearance of every pair at every pose, with pruning.

    ``transforms[name]`` has shape (n_poses, 4, 4): body frame -> world, rigid, mm.
    ``poses_deg`` (n_poses,) labels the poses (usually the crank angle) in the report.
    ``mesh_tolerance`` (mm) is the largest distance of a mesh from its true surface.
    ``distance_margin`` (mm): exact distances are computed wherever the cheap lower bound is
    at most ``threshold + 2*mesh_tolerance + distance_margin`` (threshold 0 for pairs without
    a clearance requirement); elsewhere the lower bound is used, internally.

    Where contact cannot be excluded, the first exact test is fcl ``distance`` (0 exactly when
    the surfaces meet, about 0.05 ms then); ``collide_first=True`` runs fcl ``collide`` before
    it instead (about 0.3 ms, wasted wherever the bodies turn out apart, e.g. every pin in its
    bore at every pose). Either way manifold3d computes a volume only where fcl found contact
    or a nesting test found one body inside the other.

    Every pair's reported least distance is measured (fcl): the poses whose lower bound is below
    the least distance measured so far are measured too (to 1 % of it, or the mesh uncertainty),
    then the midpoints of the two intervals beside the worst pose, where the motion bound leaves
    room for a point nearer by more than that tolerance.

    ``motion`` (:class:`~cadgen.validation.continuity.Motion`): how the bodies move between the
    poses. With it, the motion bound between consecutive poses also prunes (a pair measured far
    apart cannot close the gap in one step), every pair gets a between-poses certificate
    (:func:`~cadgen.validation.continuity.certify_pair`, a third check ``between_poses``), and
    pose labels of points between poses are degrees of the motion parameter.

    ``least_free``: also measure, at every pose, the least distance over the free pairs
    (``MotionReport.least_free_distance``: the pairs measured in order of their lower bounds
    until none can be nearer), for a chart of measured values.

    Only bodies named in ``pairs`` need transforms. Raises ValueError on bad input.
    """
    t_start = time.perf_counter()
    by_name, Ts, poses = _validate(bodies, transforms, pairs, poses_deg, mesh_tolerance)
    if not (math.isfinite(distance_margin) and distance_margin >= 0):
        raise ValueError("distance_margin must be >= 0 mm")
    u = 2.0 * mesh_tolerance
    vol_zero = mesh_tolerance ** 3
    n = len(poses)
    # each body's world boxes and inverse transforms, computed where first needed (in the
    # worker whose pairs use it)
    placed = _Lazy(lambda name: place(by_name[name], Ts[name]))
    inv = _Lazy(lambda name: rigid_inverse(Ts[name]))
    fine = _fine_transforms(motion, list(Ts), n) if motion is not None else None

    def work(share: list[int]):
        c0 = time.process_time()
        q = Queries(bracket_tol=mesh_tolerance)
        pruned = dict.fromkeys(("pairposes", "by_layer", "by_sphere_or_box", "lower_bound_only",
                                "repeated_relative_pose", "by_motion_bound", "by_axial_bound"), 0)
        exact_at: dict = {}
        reps = [_one_pair(pairs[j], by_name, placed, inv, Ts, poses, u, vol_zero, distance_margin,
                          collide_first, q, pruned, fine, motion, exact_at) for j in share]
        least = least_free_per_pose(reps, exact_at, u) if least_free else None
        st = q.stats(0.0)
        st["cpu_share_s"] = time.process_time() - c0
        return reps, least, st, pruned

    # the pairs are independent: shares of about equal work on every core (parallel.py); the
    # least free distance per pose is the least of the shares' measured ones
    costs, needs, setup = _pair_costs(pairs, Ts, by_name, u, distance_margin)
    shares = split(costs, min(jobs(), len(pairs)) or 1, needs, setup)
    results = run_shares(work, shares)
    reports: list = [None] * len(pairs)
    stats: dict[str, float] = {}
    pruned: dict[str, int] = {}
    least = None
    cpu = [st["cpu_share_s"] for _, _, st, _ in results]
    for share, (reps, lf, st, pr) in zip(shares, results):
        for j, r in zip(share, reps):
            reports[j] = r
        for k, v in st.items():
            stats[k] = stats.get(k, 0.0) + v
        for k, v in pr.items():
            pruned[k] = pruned.get(k, 0) + v
        if lf is not None:
            least = lf if least is None else np.minimum(least, lf)
    if least_free and least is None:
        least = np.full(n, np.inf)
    stats["wall_s"] = time.perf_counter() - t_start
    stats["workers"] = float(len(shares))
    stats["cpu_share_max_s"] = max(cpu)   # the busiest share's CPU time (cpu_share_s: the sum)
    stats.update({f"pruned_{k}" if k != "pairposes" else "pair_poses": float(v)
                  for k, v in pruned.items()})
    return MotionReport(poses_deg=poses, pairs=tuple(reports), mesh_tolerance=float(mesh_tolerance),
                        distance_uncertainty=u, volume_zero=vol_zero,
                        distance_margin=float(distance_margin), method="pruned", stats=stats,
                        least_free_distance=least)


def _one_pair(pair, by_name, placed, inv, Ts, poses, u, vol_zero, distance_margin, collide_first,
              q, pruned, fine, motion, exact_at):
    """Interference and clearance of one pair at every pose (and between them with ``motion``)."""
    n = len(poses)
    A, B = by_name[pair.a], by_name[pair.b]
    oa, ob = q.obj(A, 0), q.obj(B, 1)
    lb = lower_bounds(placed[pair.a], A.sphere_radius, placed[pair.b], B.sphere_radius)
    horizon = (pair.min_clearance or 0.0) + u + distance_margin
    M_all = inv[pair.a] @ Ts[pair.b]  # b in a's frame
    keys = np.round(M_all[:, :3, :4] / _DEDUP_QUANTUM).astype(np.int64)
    # a pair whose relative pose never changes (a fastener and its link, two parts fixed
    # together, a pin co-rotated in its bore) is one geometry: measured once, the same answer
    # at every pose
    static = n > 0 and bool((keys == keys[0]).all())
    # a fixed pair's axial bound: at once where its boxes come within the horizon, else asked
    # for by the bracket only if it fails with the boxes' bound (``more`` below)
    ask_axial = static
    if not static:
        raise_turning(A, B, M_all, lb, q, pruned)
    elif n and float(lb["lb"].min()) <= horizon:
        raise_fixed(A, B, M_all[0], lb, q, pruned)
        ask_axial = False
    volume = np.zeros(n)
    distance = lb["lb"].copy()
    exact = np.zeros(n, dtype=bool)
    contact = np.zeros(n, dtype=bool)
    maybe = lb["lb"] <= 0.0  # contact cannot be excluded
    near = (~maybe) & (lb["lb"] <= horizon)  # disjoint, but the distance can bind
    pruned["pairposes"] += n
    pruned["by_layer"] += int(np.count_nonzero(lb["z"] > 0))
    pruned["by_sphere_or_box"] += int(np.count_nonzero(~maybe))
    D = None
    own = motion is not None and (motion.pair_params or {}).get((pair.a, pair.b)) is not None
    if fine is not None and not own:
        D = _pair_bounds(fine, pair.a, pair.b, B, keys)
    cumD = np.concatenate([[0.0], np.cumsum(D[:n - 1])]) if D is not None else None
    done: dict[bytes, int] = {}  # relative pose -> pose index already measured

    def measure(i: int) -> None:
        k = keys[i].tobytes()
        j = done.get(k)
        if j is not None:  # same relative pose (to 1e-7): same geometry, same answer
            volume[i], distance[i] = volume[j], distance[j]
            exact[i], contact[i] = exact[j], contact[j]
            pruned["repeated_relative_pose"] += 1
            return
        done[k] = i
        M = M_all[i]
        ob.place(M)
        if maybe[i] and collide_first:
            hit = q.collide(oa, ob)
            d = 0.0 if hit else q.distance(oa, ob)
        else:
            # fcl distance is 0 exactly when the surfaces meet: the same exact test as
            # collide, and as cheap when they do (0.05 ms); when they do not, the
            # distance is needed anyway, so a collide first would be wasted
            far = bool(lb["lb"][i] > horizon)
            d = q.distance(oa, ob, far=far, lower=float(lb["lb"][i]) if far else 0.0,
                           more=(lambda: pair_bound(A, B, M)) if ask_axial else None,
                           exact=_exact(pair))
            hit = d <= 0.0
        if maybe[i] and not hit and lb["b_in_a"][i]:
            hit = q.inside(A, B, M)
        if maybe[i] and not hit and lb["a_in_b"][i]:
            hit = q.inside(B, A, rigid_inverse(M))
        exact[i] = True
        if hit:
            volume[i] = q.volume(A, B, M)
            distance[i] = 0.0
            contact[i] = True
        else:
            distance[i] = d

    P = -math.inf  # max over measured poses j of d_j + cumD[j]: the motion bound
    if static:
        # measured where the bounds are least (the branch and bound's first pose): fcl, not
        # the bracket, wherever any pose's bound comes within the horizon
        i0 = int(np.argmin(lb["lb"]))
        measure(i0)
        volume[:], distance[:], exact[:], contact[:] = volume[i0], distance[i0], True, contact[i0]
        pruned["repeated_relative_pose"] += n - 1
    else:
        for i in np.flatnonzero(maybe | near):
            if cumD is not None and P - cumD[i] > horizon:
                distance[i] = max(distance[i], P - cumD[i])
                pruned["by_motion_bound"] += 1
                continue
            measure(int(i))
            if cumD is not None:
                P = max(P, distance[i] + cumD[i])
    pruned["lower_bound_only"] += int(np.count_nonzero(~exact))
    # the reported least distance is measured: branch and bound over the poses, a pose's
    # tighter bound tried before it is measured (every pose not measured is known apart here:
    # its boxes apart, or the motion bound from a measured pose)
    refine = None if static else refiner(A, B, Ts[pair.a], Ts[pair.b], M_all, lb["z"], q.inner_radii)
    measure_least(distance, exact, u, measure, cumD, refine)
    exact_at[(pair.a, pair.b)] = (measure, cumD)
    rep = pair_report(pair, poses, volume, distance, exact, contact, u, vol_zero)
    if motion is not None:
        rep = _between(rep, motion, A, B, pair, poses, u, q, None if own else D,
                       None if own else fine)

    return rep


def _exact(pair: Pair) -> bool:
    """Whether the pair's distances must be the meshes' own, as fcl gives them: a joint's,
    which the report gives as its radial clearance. Its distances, near or far, may still come
    from the bracket where the bracket's bounds agree to rounding (two links' parallel faces
    across the joint, a retaining ring below its link), never from one good only to t (a far
    free pair's)."""
    return pair.kind == "joint"


def _fine_transforms(motion: Motion, names: list, n: int) -> dict:
    """Transforms of every body at the speed bound's fine parameters of every interval between
    consecutive poses of ``motion`` (and the closing one of a period)."""
    s = np.asarray(motion.params, float)
    s0, s1 = s[:-1], s[1:]
    if motion.period is not None and len(s) > 1:
        s0, s1 = s, np.r_[s[1:], s[0] + motion.period]
    S, h = fine_params(s0, s1)
    shape = (len(s0), S.shape[1] if len(s0) else 0, 4, 4)
    flat = S.ravel()
    known = set(names)

    def one(name: str) -> np.ndarray:
        if name not in known:
            raise KeyError(name)
        if not len(s0):
            return np.zeros(shape)
        return motion.at([name], flat)[name].reshape(shape)
    # computed where first looked up (in the share whose pairs need it): a pair whose relative
    # pose never changes needs none, and most co-rotated aliases are in such pairs only
    T = _Lazy(one)
    # bodies fixed to one another (a link and its fasteners) share their relative rates
    return {"h": h, "T": T, "distinct": distinct(np.asarray(motion.params, float)),
            "groups": RigidGroups(T), "rates": {}}


class _Lazy(dict):
    """A dict that computes a missing key's value by ``fn(key)`` and keeps it."""

    def __init__(self, fn):
        super().__init__()
        self.fn = fn

    def __missing__(self, key):
        v = self[key] = self.fn(key)
        return v


def _pair_costs(pairs, Ts, by_name, u: float, margin: float) -> tuple[list[float], list, dict]:
    """Work estimates (ms) for the shares, fitted to the shipped designs' measured times per
    pair (setup excluded): about 1.5 ms a pair (bounds, the measured least distance, the
    certificate); a pair whose centres' distance never changes (at rest relative to itself,
    measured once) 4 (1 + triangles / 10^4) ms more if a joint (fcl on two nested surfaces, a
    pin in its bore: 5-8 ms), 0.5 ms more if another pair whose bounding spheres come near; a
    moving pair 0.2 (1 + triangles / 10^4) ms more per pose where the bounding spheres come
    within its query horizon, up to 20 of them; a gear pair 25 times that (measured densely:
    0.5 s on cardan). With them, the meshes each pair uses, and the cost of a mesh's first use
    in a share (its BVH, about 4 us per triangle: a pair that the brackets settle builds none,
    but which pairs fcl must measure is not known before, so every pair counts it)."""
    out, needs = [], []
    setup = {_mesh_key(b): 0.004 * len(b.mesh.faces) for b in by_name.values()}
    if not pairs:
        return out, needs, setup
    names = list(Ts)
    row = {name: i for i, name in enumerate(names)}
    centre = np.stack([Ts[k][:, :3, :3] @ by_name[k].sphere_centre + Ts[k][:, :3, 3] for k in names])
    # every pair's centre distance at every pose at once (a loop of small calls per pair took
    # 1.6 times as long on cardan)
    ia = np.array([row[p.a] for p in pairs])
    ib = np.array([row[p.b] for p in pairs])
    radii = np.array([by_name[k].sphere_radius for k in names])
    gaps = np.linalg.norm(centre[ia] - centre[ib], axis=2) - radii[ia][:, None] - radii[ib][:, None]
    horizon = np.array([(p.min_clearance or 0.0) + u + margin for p in pairs])
    n_near = np.count_nonzero(gaps <= horizon[:, None], axis=1)
    steady = np.ptp(gaps, axis=1) <= 1e-9 if gaps.shape[1] else np.zeros(len(pairs), bool)
    for j, p in enumerate(pairs):
        near = int(n_near[j])
        tri = (len(by_name[p.a].mesh.faces) + len(by_name[p.b].mesh.faces)) / 1e4
        if p.kind == "gear":
            c = 25.0 * (2.0 + 0.2 * min(near, 20) * (1.0 + tri))
        elif steady[j]:
            c = 1.5 + (4.0 * (1.0 + tri) if p.kind == "joint" else 0.5 if near else 0.0)
        else:
            c = 1.5 + 0.2 * min(near, 20) * (1.0 + tri)
        out.append(c)
        needs.append((_mesh_key(by_name[p.a]), _mesh_key(by_name[p.b])))
    return out, needs, setup


def _mesh_key(body: Body) -> str:
    """Bodies that share collision structures (aliases of one part) share a key."""
    return str(id(body.__dict__.get("_lazy", body)))


def _pair_bounds(fine: dict, a: str, b: str, B: Body, keys: np.ndarray) -> np.ndarray:
    """Motion bound D (mm) of b relative to a between consecutive poses (0 where the relative
    pose does not change over the whole motion)."""
    if len(keys) < 2 or (keys == keys[0]).all():
        return np.zeros(len(fine["h"]))
    D = group_bounds(fine, a, b, B)
    return bounds_from(fine["T"][a], fine["T"][b], B, fine["h"]) if D is None else D


def _between(rep: PairReport, motion: Motion, A: Body, B: Body, pair: Pair, poses: np.ndarray,
             u: float, q: Queries, D: np.ndarray | None, fine: dict | None = None) -> PairReport:
    """The pair's between-poses certificate, and its measured least distance refined there."""
    s_all, period = motion.of_pair(pair.a, pair.b)
    idx = fine["distinct"] if fine is not None else distinct(s_all)
    s = s_all[idx]
    vol_fail = np.isnan(rep.volume) | (rep.volume > pair.max_interference_volume + (u / 2) ** 3)
    thr = (pair.min_clearance + u) if pair.min_clearance is not None else 0.0
    dfail = rep.distance < thr if pair.min_clearance is not None else rep.contact
    fail = vol_fail | dfail
    oa, ob = q.obj(A, 0), q.obj(B, 1)

    def measure_T(Ta: np.ndarray, Tb: np.ndarray, far: bool = False) -> float:
        ob.place(rigid_inverse(Ta[None])[0] @ Tb)
        return q.distance(oa, ob, far=far, exact=_exact(pair))

    def lower_T(Ta: np.ndarray, Tb: np.ndarray) -> np.ndarray:
        return lower_bounds(place(A, Ta), A.sphere_radius, place(B, Tb), B.sphere_radius)["lb"]

    cert = certify_pair(motion, A, B, s, rep.distance[idx], ~fail[idx], period, thr, measure_T, lower_T,
                        D=D if D is not None and len(idx) == len(poses) else None, gap=NEAR_GAP)
    # the least distance, measured: at the worst pose, at the midpoints of the two intervals
    # beside it (where the motion bound leaves room for a nearer point there) and at the
    # certificate's midpoints
    ex = rep.distance_exact
    i = int(np.argmin(np.where(ex, rep.distance, np.inf))) if ex.any() else int(np.argmin(rep.distance))
    best, best_s = float(rep.distance[i]), float(s_all[i])
    for x, Ta, Tb in beside(motion, fine, pair, s_all, i, period, D, max(u, LEAST_REL * best)):
        dx = measure_T(Ta, Tb, far=best > 2 * thr + u + (0.0 if D is None else float(D.max())))
        if dx < best:
            best, best_s = dx, float(x)
    for x, dx in cert.measured.items():
        if dx < best:
            best, best_s = dx, float(x)
    label = float(poses[i] + math.degrees(best_s - s_all[i]))
    found = cert.found
    passed = cert.certified
    between = Check(name="between_poses", threshold=thr, uncertainty=u, passed=passed,
                    worst_index=i, worst_pose_deg=label if found is None else
                    float(poses[i] + math.degrees(found[0] - s_all[i])),
                    worst_value=float(found[1]) if found is not None else float(cert.least_bound),
                    worst_exact=found is not None, n_fail=0 if passed else 1, fail_bands=())
    return replace(rep, checks=rep.checks + (between,), measured_min=best, measured_min_deg=label,
                   certificate=cert)


def check_motion_plain(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    *,
    poses_deg: np.ndarray,
    mesh_tolerance: float,
    distances: bool = True,
) -> MotionReport:
    """Reference method without pruning: manifold3d intersection of every pair at every pose
    and, when ``distances``, fcl distance at every pose (0 where the volume is positive).

    Same inputs, units and verdict rules as :func:`check_motion`; all distances are exact.
    With ``distances=False`` the distance columns are nan-free zeros flagged not exact and the
    clearance verdicts are meaningless: that mode only times the plain interference method.
    """
    t_start = time.perf_counter()
    by_name, Ts, poses = _validate(bodies, transforms, pairs, poses_deg, mesh_tolerance)
    u = 2.0 * mesh_tolerance
    vol_zero = mesh_tolerance ** 3
    n = len(poses)
    q = Queries()
    reports = []
    for pair in pairs:
        A, B = by_name[pair.a], by_name[pair.b]
        volume = np.zeros(n)
        distance = np.zeros(n)
        exact = np.full(n, distances)
        contact = np.zeros(n, dtype=bool)
        ma, mb = A.manifold, B.manifold
        oa, ob = q.obj(A, 0), q.obj(B, 1)
        for i in range(n):
            Ta, Tb = Ts[pair.a][i], Ts[pair.b][i]
            if ma is None or mb is None:
                volume[i] = math.nan
            else:
                t0 = time.perf_counter()
                volume[i] = (ma.transform(Ta[:3, :4]) ^ mb.transform(Tb[:3, :4])).volume()
                q.t["intersection"] += time.perf_counter() - t0
                q.n["intersection"] += 1
            if distances:
                if volume[i] > 0:
                    distance[i] = 0.0
                    contact[i] = True
                else:
                    oa.place(Ta)
                    ob.place(Tb)
                    distance[i] = q.distance(oa, ob)
                    contact[i] = distance[i] == 0.0
        reports.append(pair_report(pair, poses, volume, distance, exact, contact, u, vol_zero))
    return MotionReport(poses_deg=poses, pairs=tuple(reports), mesh_tolerance=float(mesh_tolerance),
                        distance_uncertainty=u, volume_zero=vol_zero, distance_margin=math.inf,
                        method="plain", stats=q.stats(time.perf_counter() - t_start))

"""Between the sampled poses: how far any point of one body can move relative to another between
consecutive poses (:func:`rate_bounds`), and the per-pair certificate that no contact (or no
clearance violation) hides between them (:func:`certify_pair`).

The bound. Body b seen from body a moves rigidly: ``M(s) = T_a(s)^-1 T_b(s)`` over the motion
parameter s (the crank angle, rad). A point p of b, at distance at most ``r`` from b's reference
point c about the relative rotation axis, moves at speed ``|dM/ds p| <= |v_c(s)| + |omega(s)| r``
(v_c: the velocity of c in a's frame, omega: the relative angular velocity). Over an interval
of width ``ds`` between two poses no point moves more than ``D = S ds``, with ``S`` the largest
speed over the interval. ``S`` is taken from the exact transforms at K + 1 points of the interval
(velocities by central differences of the motion at those points) plus the interpolation
remainder ``h^2 / 8 max|S''|`` (h = ds / K; S'' by second differences), doubled. It is a bound
wherever the speed is smooth on the scale of h; the subdivision below makes h smaller where it
matters.

The certificate. With lower bounds ``d_0, d_1`` of the pair's distance at the two ends (exact
fcl distances, or the engine's sphere / box bounds), the distance anywhere inside is at least
``(d_0 + d_1 - D) / 2`` (each end's bound falls by at most the motion since it). Where that is
below the threshold (0 for contact; ``min_clearance + 2t`` for a free pair) the interval is
halved, the distance measured at the midpoint, and each half tried again with its own D, until
every piece is certified, or a measured distance below the threshold is found (a contact or a
clearance violation between the poses, reported with its parameter), or the piece count runs
out (not certified). Pieces whose relative pose does not change (a pin co-rotated in its bore)
need no distance: the geometry is the same.

Part of the generic engine: bodies, transforms and a callable giving transforms at any
parameter; never a linkage. May import numpy, numba and the engine modules.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np
from numba import njit

from .bodies import Body
from .meshes import rigid_inverse

__all__ = ["Motion", "rate_bounds", "bounds_from", "fine_params", "certify_pair", "Certificate",
           "near_bounds", "far_triangles", "NEAR_GAP", "speed_bound", "relative_rates", "speeds", "RigidGroups", "group_bounds"]

K_SUB = 4            # interior samples per interval for the speed bound
MAX_PIECES = 3000    # subdivisions per pair before an interval is left uncertified
STATIC = 1e-12       # mm per rad: below this the relative pose does not change
NEAR_GAP = 0.5       # mm above the threshold: what the near triangles' bound keeps (near_bounds)


@dataclass(frozen=True)
class Motion:
    """How the bodies move between the sampled poses. ``params`` (n,): the motion parameter of
    each pose (rad), increasing; ``period``: the parameter's period (a full turn: the last pose
    is followed by the first) or None; ``at(names, s)``: transforms {name: (m, 4, 4)} at
    parameters s (m,). ``pair_params`` may give one pair (by its body names) its own
    parameter per pose and period (a folded periodic pair: poses with one parameter are one)."""

    params: np.ndarray
    at: Callable[[list, np.ndarray], Mapping[str, np.ndarray]]
    period: float | None = None
    pair_params: Mapping[tuple[str, str], tuple[np.ndarray, float | None]] | None = None

    def of_pair(self, a: str, b: str) -> tuple[np.ndarray, float | None]:
        pp = (self.pair_params or {}).get((a, b))
        return (np.asarray(self.params, float), self.period) if pp is None else (np.asarray(pp[0], float), pp[1])


@dataclass(frozen=True)
class Certificate:
    """The between-poses result of one pair: ``certified`` (every interval between consecutive
    poses whose ends pass is proved free), ``found`` (parameter, distance) of a measured violation
    between poses or None, the least certified lower bound (mm), interval and query counts, and
    the measured distances at the midpoints it took (parameter -> mm)."""

    certified: bool
    found: tuple[float, float] | None
    least_bound: float
    n_intervals: int
    n_subdivided: int
    n_queries: int
    uncertified: list
    measured: dict

    def to_dict(self) -> dict:
        return {"certified": self.certified,
                "found_deg": None if self.found is None else math.degrees(self.found[0]),
                "found_mm": None if self.found is None else self.found[1],
                "least_bound_mm": self.least_bound if math.isfinite(self.least_bound) else None,
                "n_intervals": self.n_intervals, "n_subdivided": self.n_subdivided,
                "n_queries": self.n_queries,
                "uncertified_deg": [[math.degrees(a), math.degrees(b)] for a, b in self.uncertified[:10]]}


def _radius_xy(body: Body) -> tuple[float, float]:
    """(largest distance of the mesh from the z axis through the sphere centre, 3-D radius):
    the largest over the xy hull's vertices is the largest over all vertices."""
    h = body.hull_xy - body.sphere_centre[:2]
    return float(np.sqrt((h ** 2).sum(axis=1)).max()), float(body.sphere_radius)


def relative_rates(Ta: np.ndarray, Tb: np.ndarray, h: np.ndarray):
    """The velocity field of b relative to a, in a's frame, at the inner samples of (m, k)
    transforms spaced ``h`` (m,) apart (central differences): (dR (m, k-2, 3, 3), dt (m, k-2, 3),
    omega (m, k-2, 3), R_zz (m, k-2)): a point p of b (b's frame) moves at ``dR p + dt``."""
    RaT = np.swapaxes(Ta[..., :3, :3], -1, -2)
    M = RaT @ Tb[..., :3, :3]                                                  # R_a^T R_b
    t = (RaT @ (Tb[..., :3, 3] - Ta[..., :3, 3])[..., None])[..., 0]
    hh = (2 * np.where(h > 0, h, 1.0))[:, None, None]
    dR = (M[:, 2:] - M[:, :-2]) / hh[..., None]
    dt = (t[:, 2:] - t[:, :-2]) / hh
    R = M[:, 1:-1]
    W = dR @ np.swapaxes(R, -1, -2)                          # dR R^T = skew(omega)
    om = np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0],
                   W[..., 1, 0] - W[..., 0, 1]], -1) / 2
    return dR, dt, om, R[..., 2, 2]


def speeds(rates, c: np.ndarray, rxy: float, r3: float, Q: np.ndarray | None = None,
           flip: float = 1.0) -> np.ndarray:
    """Speed bound of every point of a body within ``r3`` of its point ``c`` (``rxy`` of c's z
    axis), from :func:`relative_rates` of its frame. ``c`` is in the frame the rates move (the
    body's own, or that of a body it is fixed to); ``Q`` the rotation of the reference body's
    frame in the rates' reference frame and ``flip`` the product of the two z axes' signs, both
    for frames whose z axes are parallel to the rates' (see :class:`RigidGroups`)."""
    dR, dt, om, rzz = rates
    vc = (dR.reshape(-1, 3) @ c).reshape(dt.shape) + dt
    om_a = om if Q is None else om @ Q                        # omega in the reference's frame
    # about z in a's frame (planar) the points' lever is their distance from b's z axis
    planar = (np.abs(flip * rzz - 1.0) < 1e-9) & (np.abs(om_a[..., 0]) + np.abs(om_a[..., 1]) < 1e-9)
    lever = np.where(planar, rxy, r3)
    return np.linalg.norm(vc, axis=-1) + np.linalg.norm(om, axis=-1) * lever


def speed_bound(Ta: np.ndarray, Tb: np.ndarray, body_b: Body, h: np.ndarray) -> np.ndarray:
    """Speed bound (mm per unit parameter) of every point of b relative to a. ``Ta``, ``Tb``:
    (m, k, 4, 4) transforms at k parameters spaced ``h`` (m,) apart; returns (m, k - 2) at the
    inner samples (central differences)."""
    rxy, r3 = _radius_xy(body_b)
    return speeds(relative_rates(Ta, Tb, h), body_b.sphere_centre, rxy, r3)


class RigidGroups(dict):
    """name -> (leader, C) for bodies that move as one: ``T_name = T_leader C`` at every
    parameter of ``T`` ({name: (..., 4, 4)}) to ``tol`` (mm, and in the rotations' entries),
    checked entry by entry; a body that moves alone is its own leader with C = I. Found on
    first look-up (a share looks up only its pairs' bodies), the first of a group looked up
    leading it. A body's speed bound relative to another is then the one of the two leaders'
    relative motion, with its point taken into the leader's frame (:func:`speeds`): a link and
    the fasteners on it share one relative velocity field per other link."""

    def __init__(self, T: Mapping[str, np.ndarray], tol: float = 1e-9) -> None:
        super().__init__()
        self.T, self.tol = T, tol
        self.seen: dict[bytes, list[str]] = {}

    def __missing__(self, name: str) -> tuple[str, np.ndarray]:
        F = self.T[name].reshape(-1, 4, 4)
        v = self[name] = (name, np.eye(4))
        if not len(F):
            return v
        # candidates by the motion since the first sample at a few samples, then checked at all
        G = F[:: max(1, len(F) // 8)] @ rigid_inverse(F[0])
        key = np.round(G[:, :3, :4] / 1e-6).astype(np.int64).tobytes()
        for lead in self.seen.get(key, ()):
            L = self.T[lead].reshape(-1, 4, 4)
            C = rigid_inverse(L[0]) @ F[0]
            LC = (L.reshape(-1, 4) @ C).reshape(F.shape)      # T_leader C at every sample
            if np.abs(LC - F).max() <= self.tol * max(1.0, float(np.abs(F[:, :3, 3]).max())):
                v = self[name] = (lead, C)
                return v
        self.seen.setdefault(key, []).append(name)
        return v


def z_parallel(C: np.ndarray) -> float:
    """+1 or -1 when the rotation of C keeps the z axis (up or flipped), else 0."""
    zz = float(C[2, 2])
    return math.copysign(1.0, zz) if abs(abs(zz) - 1.0) <= 1e-12 else 0.0


def group_bounds(fine: dict, a: str, b: str, body_b: Body) -> np.ndarray | None:
    """:func:`bounds_from` of b relative to a from the relative rates of their rigid groups'
    leaders (``fine["groups"]``, a :class:`RigidGroups`; the rates are kept in
    ``fine["rates"]``), or None when a frame's z axis is not parallel to its leader's."""
    (la, Ca), (lb, Cb) = fine["groups"][a], fine["groups"][b]
    sa, sb = z_parallel(Ca), z_parallel(Cb)
    if not (sa and sb):
        return None
    rates = fine["rates"].get((la, lb))
    if rates is None:
        rates = fine["rates"][(la, lb)] = relative_rates(fine["T"][la], fine["T"][lb], fine["h"])
    rxy, r3 = _radius_xy(body_b)
    p = Cb[:3, :3] @ body_b.sphere_centre + Cb[:3, 3]
    c = np.ascontiguousarray                  # one compiled specialization
    dR, dt, om, rzz = (c(x, dtype=np.float64) for x in rates)
    # speeds() and _displacement() in one compiled pass (about 0.4 ms of numpy calls a pair)
    return _speeds_displacement(dR, dt, om, rzz, np.ascontiguousarray(p, dtype=np.float64), rxy, r3,
                                np.ascontiguousarray(Ca[:3, :3], dtype=np.float64), float(sa * sb),
                                np.asarray(fine["h"], dtype=np.float64), K_SUB)


@njit(cache=True)
def _speeds_displacement(dR, dt, om, rzz, c, rxy, r3, Q, flip, h, ksub):
    """:func:`_displacement` of :func:`speeds` (with ``Q`` and ``flip``), fused."""
    m, k = dt.shape[0], dt.shape[1]
    out = np.empty(m)
    sp = np.empty(k)
    for i in range(m):
        for j in range(k):
            vx = dR[i, j, 0, 0] * c[0] + dR[i, j, 0, 1] * c[1] + dR[i, j, 0, 2] * c[2] + dt[i, j, 0]
            vy = dR[i, j, 1, 0] * c[0] + dR[i, j, 1, 1] * c[1] + dR[i, j, 1, 2] * c[2] + dt[i, j, 1]
            vz = dR[i, j, 2, 0] * c[0] + dR[i, j, 2, 1] * c[1] + dR[i, j, 2, 2] * c[2] + dt[i, j, 2]
            o0, o1, o2 = om[i, j, 0], om[i, j, 1], om[i, j, 2]
            a0 = o0 * Q[0, 0] + o1 * Q[1, 0] + o2 * Q[2, 0]      # omega in the reference's frame
            a1 = o0 * Q[0, 1] + o1 * Q[1, 1] + o2 * Q[2, 1]
            planar = abs(flip * rzz[i, j] - 1.0) < 1e-9 and abs(a0) + abs(a1) < 1e-9
            lever = rxy if planar else r3
            sp[j] = np.sqrt(vx * vx + vy * vy + vz * vz) + np.sqrt(o0 * o0 + o1 * o1 + o2 * o2) * lever
        top = sp[0]
        for j in range(1, k):
            top = max(top, sp[j])
        d2 = 0.0
        for j in range(k - 2):
            d2 = max(d2, abs(sp[j + 2] - 2.0 * sp[j + 1] + sp[j]))
        out[i] = (top + d2 / 4) * (ksub * h[i])
    return out


def fine_params(s0: np.ndarray, s1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The K + 3 parameters per interval the speed bound samples (one beyond each end), (m, K+3),
    and the spacing h (m,)."""
    h = (s1 - s0) / K_SUB
    j = np.arange(-1, K_SUB + 2)
    return s0[:, None] + j[None, :] * h[:, None], h


def bounds_from(Ta: np.ndarray, Tb: np.ndarray, body_b: Body, h: np.ndarray) -> np.ndarray:
    """Displacement bound D (mm) over each interval from transforms at its fine parameters."""
    return _displacement(speed_bound(Ta, Tb, body_b, h), h)


def _displacement(sp: np.ndarray, h: np.ndarray) -> np.ndarray:
    """D over each interval from the speed bounds ``sp`` (m, K + 1) at its inner samples: the
    largest plus the interpolation remainder, times the width."""
    d2 = np.abs(np.diff(sp, 2, axis=1)).max(axis=1) if sp.shape[1] > 2 else 0.0
    return (sp.max(axis=1) + d2 / 4) * (K_SUB * h)


def rate_bounds(motion: Motion, a: str, b: str, body_b: Body, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """Displacement bound D (mm) of b relative to a over each interval [s0_k, s1_k]."""
    s0, s1 = np.asarray(s0, float), np.asarray(s1, float)
    m = len(s0)
    if m == 0:
        return np.zeros(0)
    S, h = fine_params(s0, s1)
    T = motion.at([a, b], S.ravel())
    shape = (m, K_SUB + 3, 4, 4)
    return bounds_from(T[a].reshape(shape), T[b].reshape(shape), body_b, h)


def near_bounds(a: Body, b: Body, Ta: np.ndarray, Tb: np.ndarray, h: np.ndarray, D: np.ndarray,
                gap: float) -> np.ndarray:
    """Motion bounds (mm) of only b's triangles that can come within ``gap`` of a, over each
    interval (transforms ``Ta``, ``Tb`` (m, K + 3, 4, 4) at its :func:`fine_params`, ``D`` the
    bounds of all of b): inf where the argument below does not apply.

    It applies to a planar relative motion (b turns about a's z axis and keeps its height) where
    a's mesh keeps out of a cylinder about its z axis through its bounding-sphere centre over
    b's height (a ring, an internal gear): every triangle of a is at least ``R`` from that
    axis segment (:func:`~cadgen.validation.axial.inner_radius`, a bound per triangle), so a
    point of b at radius rho from the axis is at least ``R - rho`` from a. A point moves at
    most D / 2 from the nearer end of an interval, so a triangle of b whose vertices are, at
    both ends, within ``R - gap - D / 2`` of the axis stays ``gap`` or more from a over the
    interval (the radius is convex: a triangle's largest is at a vertex). The other triangles
    ("near") move, relative to a, about the instantaneous centre c of the interval's middle
    sample at speed ``|v_c| + |omega| max|p - c|`` over their vertices (:func:`speeds`), far
    less than b's fastest point when they lie near c (the teeth in mesh about the pitch
    point). So the distance over the interval is at least min(gap, (d_0 + d_1 - D_near) / 2)."""
    m = len(h)
    out = np.full(m, np.inf)
    far = far_triangles(a, b, Ta, Tb, D, gap)
    if far is None:
        return out
    V, F = b.vertices, np.asarray(b.mesh.faces)
    rates = relative_rates(Ta, Tb, h)
    mid = rates[0].shape[1] // 2
    for k in range(m):
        near = np.unique(F[~far[k]])
        if not len(near):
            out[k] = 0.0
            continue
        P = V[near]
        A2, v2 = rates[0][k, mid, :2, :2], rates[1][k, mid, :2]
        try:
            c2 = np.linalg.solve(A2, -v2)
        except np.linalg.LinAlgError:
            c2 = 0.5 * (P[:, :2].min(axis=0) + P[:, :2].max(axis=0))
        c = np.array([c2[0], c2[1], 0.5 * (P[:, 2].min() + P[:, 2].max())])
        rxy = float(np.hypot(P[:, 0] - c[0], P[:, 1] - c[1]).max())
        r3 = float(np.linalg.norm(P - c, axis=1).max())
        sp = speeds(tuple(x[k:k + 1] for x in rates), c, rxy, r3)
        out[k] = float(_displacement(sp, h[k:k + 1])[0])
    return out


def far_triangles(a: Body, b: Body, Ta: np.ndarray, Tb: np.ndarray, D: np.ndarray,
                  gap: float) -> np.ndarray | None:
    """(m, faces) mask of b's triangles that stay ``gap`` or more from a over each interval
    (:func:`near_bounds`), or None where the argument does not apply."""
    from .axial import inner_radius
    M = rigid_inverse(Ta.reshape(-1, 4, 4)) @ Tb.reshape(-1, 4, 4)
    if not len(M) or np.abs(M[:, 2, 2] - 1.0).max() > 1e-12 or np.ptp(M[:, 2, 3]) > 1e-9:
        return None
    p = a.sphere_centre[:2]
    tz = float(M[0, 2, 3])
    R = inner_radius(a, b.z_range[0] + tz, b.z_range[1] + tz)
    if not R > gap:
        return None
    M = M.reshape(Ta.shape)
    V, F = b.vertices, np.asarray(b.mesh.faces)
    out = np.empty((len(D), len(F)), bool)
    for k in range(len(D)):
        rho = np.zeros(len(V))
        for j in (1, K_SUB + 1):                     # the interval's ends
            w = V[:, :2] @ M[k, j, :2, :2].T + M[k, j, :2, 3] - p
            rho = np.maximum(rho, np.hypot(w[:, 0], w[:, 1]))
        out[k] = (rho < R - gap - D[k] / 2)[F].all(axis=1)
    return out


def certify_pair(motion: Motion, a: Body, b: Body, s: np.ndarray, d: np.ndarray, ok: np.ndarray,
                 period: float | None, thr: float, measure: Callable[[np.ndarray, np.ndarray], float],
                 lower: Callable[[np.ndarray, np.ndarray], np.ndarray],
                 D: np.ndarray | None = None, gap: float | None = None) -> Certificate:
    """Certify the intervals between consecutive distinct parameters ``s`` (sorted; ``d`` lower
    bounds of the distance there, ``ok`` the poses that pass) against ``thr`` (mm; contact when
    0). ``measure(Ta, Tb)`` is the exact distance with a and b placed by (4, 4) transforms,
    ``lower(Ta, Tb)`` cheap lower bounds for (m, 4, 4) stacks. ``D``: the motion bounds of the
    intervals when already known (the closing one last). The pieces are halved level by level,
    every level's midpoints placed by one call of ``motion.at``. ``gap`` (mm, above ``thr``):
    when the bounds are computed here, an interval may use the bound of only b's triangles
    that can come within ``thr + gap`` of a (:func:`near_bounds`); its distance is then at
    least min(thr + gap, that bound)."""
    n = len(s)
    s, d = np.asarray(s, float), np.asarray(d, float)
    k0 = np.arange(n - 1 if period is None or n < 1 else n)
    k1 = (k0 + 1) % max(n, 1)
    s0, s1, d0, d1 = s[k0], s[k1], d[k0], d[k1]
    if period is not None and n >= 1:
        s1[-1] = s[0] + period                      # the closing interval
    ok = np.asarray(ok, bool)
    use = ok[k0] & ok[k1]
    cap = np.full(len(s0), np.inf)      # a bound from the near triangles holds up to this
    if D is not None and len(D) == len(s0):
        D = np.asarray(D, float)
    else:
        D = np.zeros(len(s0))
        if use.any():
            S, h = fine_params(s0[use], s1[use])
            T = motion.at([a.name, b.name], S.ravel())
            shape = (len(h), K_SUB + 3, 4, 4)
            Ta, Tb = T[a.name].reshape(shape), T[b.name].reshape(shape)
            D[use] = Du = bounds_from(Ta, Tb, b, h)
            if gap is not None and gap > 0:
                Dn = near_bounds(a, b, Ta, Tb, h, Du, max(thr, 0.0) + gap)
                better = Dn < Du
                idx = np.flatnonzero(use)[better]
                D[idx] = Dn[better]
                cap[idx] = max(thr, 0.0) + gap
    strict = thr <= 0

    def good(x):
        return x > thr if strict else x >= thr

    least = math.inf
    found = None
    uncert = []
    n_q = 0
    measured: dict[float, float] = {}
    budget = MAX_PIECES
    # the first level at once: intervals that do not move, or whose bound settles them
    width = s1 - s0
    moving = use & ~((D == 0.0) | (D <= STATIC * width))
    still = use & ~moving
    if still.any():
        least = min(least, float(np.minimum(d0[still], d1[still]).min()))
    bound0 = 0.5 * (d0 + d1 - D)
    ok0 = moving & ((bound0 > thr) if strict else (bound0 >= thr))
    if ok0.any():
        least = min(least, float(np.minimum(bound0, cap)[ok0].min()))
    # pieces: (lo, hi, d_lo, d_hi, rate, interval)
    pieces = [(s0[k], s1[k], d0[k], d1[k], D[k] / width[k], int(k)) for k in np.flatnonzero(moving & ~ok0)]
    subdivided = set()
    while pieces and found is None:
        todo = []
        for pc in pieces:
            lo, hi, dl, dh, rate, k = pc
            bound = 0.5 * (dl + dh - rate * (hi - lo))
            if good(bound):
                least = min(least, bound, cap[k])
            elif budget <= 0 or hi - lo < 1e-10:
                uncert.append((lo, hi))
            else:
                budget -= 1
                todo.append(pc)
        if not todo:
            break
        mids = np.array([0.5 * (pc[0] + pc[1]) for pc in todo])
        T = motion.at([a.name, b.name], mids)
        lbs = lower(T[a.name], T[b.name])
        pieces = []
        for j, (lo, hi, dl, dh, rate, k) in enumerate(todo):
            subdivided.add(k)
            dm = float(lbs[j])
            need = 2 * max(thr, 0.0) + 0.5 * rate * (hi - lo) - min(dl, dh)
            if not good(dm) or dm < need:  # the cheap bound cannot settle the halves: measure
                dm = measure(T[a.name][j], T[b.name][j])
                n_q += 1
                measured[float(mids[j])] = dm
                if not good(dm):
                    found = (float(mids[j]), dm) if found is None or dm < found[1] else found
                    continue
            pieces.append((lo, mids[j], dl, dm, rate, k))
            pieces.append((mids[j], hi, dm, dh, rate, k))
    return Certificate(certified=found is None and not uncert, found=found, least_bound=least,
                       n_intervals=int(use.sum()), n_subdivided=len(subdivided), n_queries=n_q,
                       uncertified=uncert, measured=measured)

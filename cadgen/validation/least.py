"""The reported least distance of a pair, measured: the branch and bound over the poses
(:func:`measure_least`, with the motion bound propagated between poses by :func:`propagate`),
the midpoints beside the worst pose (:func:`beside`), and the least distance over the free pairs
at every pose (:func:`least_free`).

Part of the generic engine (:mod:`cadgen.validation.engine` calls it): it sees distances per
pose, measuring callables and transforms, never a linkage. May import numpy and the engine's
:mod:`~cadgen.validation.continuity`.
"""
from __future__ import annotations

import math

import numpy as np

from .bodies import Pair
from .continuity import K_SUB, Motion

__all__ = ["LEAST_MEASURES", "LEAST_REL", "beside", "distinct", "least_free", "measure_least", "propagate"]


def propagate(distance: np.ndarray, exact: np.ndarray, cumD: np.ndarray | None) -> None:
    """Raise the lower bounds of the poses not measured by the motion bound from every measured
    pose j, both ways: ``d_i >= d_j - |cumD_i - cumD_j|``."""
    if cumD is None or not exact.any():
        return
    fwd = np.where(exact, distance + cumD, -np.inf)
    bwd = np.where(exact, distance - cumD, -np.inf)
    lbp = np.maximum(np.maximum.accumulate(fwd) - cumD,
                     np.maximum.accumulate(bwd[::-1])[::-1] + cumD)
    np.copyto(distance, np.maximum(distance, lbp), where=~exact)


def measure_least(distance: np.ndarray, exact: np.ndarray, u: float, measure, cumD=None,
                  refine=None) -> None:
    """Measure poses (``measure(i)`` fills ``distance[i]`` and ``exact[i]``) until no pose whose
    distance is only a lower bound could be below the least measured one by more than
    max(u, LEAST_REL of it). ``refine(idx)``: tighter lower bounds at poses idx, tried once on
    the candidates before any of them is measured (:func:`~cadgen.validation.queries.refiner`)."""
    if not exact.any():
        measure(int(np.argmin(distance)))
    tried = np.zeros(len(distance), bool)
    n_measured = 0
    while n_measured < LEAST_MEASURES:
        propagate(distance, exact, cumD)
        best = float(np.min(distance[exact]))
        eps = max(u, LEAST_REL * best)
        cand = np.flatnonzero(~exact & (distance < best - eps))
        if not len(cand):
            return
        if refine is not None and not tried[cand].all():
            new = cand[~tried[cand]]
            tried[new] = True
            distance[new] = np.maximum(distance[new], refine(new))
            continue
        measure(int(cand[np.argmin(distance[cand])]))
        n_measured += 1
    propagate(distance, exact, cumD)


#: the branch and bound on a pair's least distance measures at most this many more poses, and
#: stops when no unmeasured pose can be nearer than the least measured one by more than
#: max(2t, LEAST_REL x it); what is left is reported as the least lower bound beside it
LEAST_MEASURES = 12
LEAST_REL = 0.05


def least_free(reports, exact_at, u: float) -> np.ndarray:
    """Least measured distance (mm) over the free pairs at every pose (inf without free pairs):
    at each pose the pairs are measured in order of their lower bounds until none can be
    nearer than the least measured one (by more than max(u, LEAST_REL of it)), at most
    LEAST_MEASURES more queries per pose."""
    free = [r for r in reports if r.pair.kind == "free"]
    if not free:
        return np.full(len(reports[0].distance) if reports else 0, np.inf)
    n = len(free[0].distance)
    out = np.empty(n)
    dist = np.stack([r.distance for r in free])          # (pairs, poses): kept in step with
    exm = np.stack([r.distance_exact for r in free])     # the reports as poses are measured
    for i in range(n):
        vals, ex = dist[:, i], exm[:, i]
        for _ in range(LEAST_MEASURES):
            k = int(np.argmin(vals))
            best = vals[ex].min() if ex.any() else math.inf
            eps = max(u, LEAST_REL * best) if math.isfinite(best) else 0.0
            if ex[k] or (math.isfinite(best) and vals[k] >= best - eps):
                out[i] = best if math.isfinite(best) else vals[k]
                break
            r = free[k]
            for arr in (r.volume, r.distance, r.distance_exact, r.contact):
                arr.setflags(write=True)
            fn, cumD = exact_at[(r.pair.a, r.pair.b)]
            fn(i)
            propagate(r.distance, r.distance_exact, cumD)
            for arr in (r.volume, r.distance, r.distance_exact, r.contact):
                arr.setflags(write=False)
            dist[k], exm[k] = r.distance, r.distance_exact
        else:
            out[i] = vals[ex].min() if ex.any() else vals.min()
    return out


def distinct(s_all: np.ndarray) -> np.ndarray:
    """Indices of the distinct parameters (to 1e-12), in increasing order."""
    order = np.argsort(s_all, kind="stable")
    keep = np.r_[True, np.diff(s_all[order]) > 1e-12]
    return order[keep]


def beside(motion: Motion, fine: dict | None, pair: Pair, s_all: np.ndarray, i: int,
            period: float | None, D: np.ndarray | None, eps: float):
    """(parameter, T_a, T_b) at the midpoints of the intervals either side of pose ``i`` where a
    point nearer than the distance at ``i`` by more than ``eps`` is not excluded: the distance at
    an interval's midpoint is at least the one at its end less half the interval's motion bound
    D, so a midpoint with D / 2 <= eps is skipped. With ``fine`` (the engine's transforms at the
    speed bound's samples, whose middle sample is the interval's midpoint) no transform is
    recomputed; otherwise (a pair with its own parameters) ``motion.at`` places them."""
    n = len(s_all)
    if n < 2:
        return []
    if D is not None and not np.any(D > 0):
        return []                                # the relative pose never changes
    ks = [k for k in (i - 1, i) if 0 <= k < n - 1 or (period is not None and k in (-1, n - 1))]
    ks = [k % n for k in ks]
    if D is not None and len(D) == (n if period is not None else n - 1):
        ks = [k for k in ks if D[k] / 2 > eps]
    if fine is not None and len(fine["h"]) == (n if period is not None else n - 1):
        mid = K_SUB // 2 + 1                     # fine samples are s0 + j h, j = -1 .. K + 1
        return [(float(s_all[k] + K_SUB // 2 * fine["h"][k]), fine["T"][pair.a][k, mid],
                 fine["T"][pair.b][k, mid]) for k in ks]
    order = np.argsort(s_all, kind="stable")
    s = s_all[order]
    step = float(np.diff(s).min())
    if step <= 0:
        return []
    xs = [x for x in (s_all[i] - step / 2, s_all[i] + step / 2)
          if period is not None or (s[0] <= x <= s[-1])]
    if not xs:
        return []
    T = motion.at([pair.a, pair.b], np.array(xs))
    return [(x, T[pair.a][j], T[pair.b][j]) for j, x in enumerate(xs)]

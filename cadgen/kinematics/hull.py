"""The exact convex hull of a planar point set, vectorised (the minimum zone's first step).

Chosen for speed on densely sampled paths, in pure numpy (imports nothing else).

scipy's ConvexHull (qhull) took 1.9 s here for 10^6 points on an arc (every point a hull
vertex) and refuses flat (collinear) input; Melkman's and Andrew's algorithms are per-point
Python loops. So cadgen runs Andrew's monotone chain on lexicographically sorted points
(numpy's sort is fast on a path, which is nearly sorted already) with the chain computed in
parallel: every vertex that does not turn strictly convex with respect to its current
neighbours is no hull vertex, and all of them are dropped at once, pass after pass. When
only a few such vertices remain (an S-shaped path keeps one slowly shrinking dent per
inflection, which would cost one pass per point), the chain is cut there into convex
pieces, joined pairwise by their upper common tangent (found by alternating vectorised
tangent searches). Above 4096 points an Akl-Toussaint prefilter first drops the points inside
the quadrilateral of the x / y extremes. Any point set works (it need not be a simple
polyline); the hull is exact up to the sign of rounded 2x2 cross products.
Measured here (2 shared cores) for 10^6 points: 0.15-0.25 s for paths whose points are all
or half hull vertices (arc, circle, S-curve), 0.03 s for a Gaussian cloud.
"""
from __future__ import annotations

import numpy as np

__all__ = ["hull_indices"]

# below this many remaining non-convex vertices the chain is joined by bridges instead of passes
_BRIDGE_SWITCH = 64


def _mono_chain_py(x, y, idx) -> np.ndarray:
    """Plain Andrew upper chain over sorted positions idx (fallback; Python loop)."""
    st: list[int] = []
    for k in idx.tolist():
        while len(st) >= 2:
            o, a = st[-2], st[-1]
            if (x[a] - x[o]) * (y[k] - y[o]) - (y[a] - y[o]) * (x[k] - x[o]) >= 0.0:
                st.pop()
            else:
                break
        st.append(k)
    return np.asarray(st, dtype=np.intp)


def _bridge(x, y, H: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Upper hull of two x-sorted strictly convex upper chains H (left) and C (right)."""
    if H[-1] == C[0]:
        C = C[1:]
    if C.size == 0:
        return H
    hx, hy, cx, cy = x[H], y[H], x[C], y[C]
    i, j = H.size - 1, 0
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(200):
            # highest C point as seen from H[i] (C lies lexicographically after H[i]);
            # on ties the farthest one
            sl = (cy - hy[i]) / (cx - hx[i])
            jn = C.size - 1 - int(np.argmax(sl[::-1]))
            # highest H point as seen from C[jn] looking left: least slope of h -> C[jn]
            inn = int(np.argmin((cy[jn] - hy) / (cx[jn] - hx)))
            if inn == i and jn == j:
                return np.concatenate([H[: i + 1], C[j:]])
            i, j = inn, jn
    return _mono_chain_py(x, y, np.concatenate([H, C]))   # pragma: no cover (safety net)


def _upper_chain(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Positions of the strict upper hull chain of lexicographically sorted distinct points,
    from the first point to the last (clockwise over the top)."""
    idx = None
    xs, ys = x, y
    while xs.size > 2:
        dx = np.diff(xs)
        dy = np.diff(ys)
        # turn at each interior point; a hull vertex of the upper chain turns strictly clockwise
        bad = dx[:-1] * dy[1:] >= dy[:-1] * dx[1:]
        if idx is None:
            idx = np.arange(xs.size)
        nbad = int(np.count_nonzero(bad))
        if nbad == 0:
            return idx
        if nbad <= max(_BRIDGE_SWITCH, xs.size // 1024):
            cuts = np.concatenate([[0], np.flatnonzero(bad) + 1, [idx.size - 1]])
            chains = [idx[cuts[k]: cuts[k + 1] + 1] for k in range(cuts.size - 1)]
            while len(chains) > 1:
                nxt = [_bridge(x, y, chains[k], chains[k + 1])
                       for k in range(0, len(chains) - 1, 2)]
                if len(chains) % 2:
                    nxt.append(chains[-1])
                chains = nxt
            return chains[0]
        keep = np.empty(idx.size, dtype=bool)
        keep[0] = keep[-1] = True
        np.logical_not(bad, out=keep[1:-1])
        idx = idx[keep]
        xs, ys = x[idx], y[idx]
    return np.arange(x.size) if idx is None else idx


def hull_indices(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices into the coordinate arrays x, y (n,) of the strict convex-hull vertices in
    counter-clockwise order, starting at the lexicographically smallest point. Two indices if
    all points are collinear, one if they all coincide."""
    if x.size > 4096:
        # Akl-Toussaint: points strictly inside the quadrilateral of the x / y extremes are not
        # hull vertices (cheap, and removes nearly all of a point cloud; little of a path)
        q = [int(np.argmin(x)), int(np.argmin(y)), int(np.argmax(x)), int(np.argmax(y))]
        inside = np.ones(x.size, dtype=bool)
        for a, b in zip(q, q[1:] + q[:1]):
            ax, ay, bx, by = x[a], y[a], x[b], y[b]
            inside &= (bx - ax) * (y - ay) > (by - ay) * (x - ax)
        if inside.any():
            cand = np.flatnonzero(~inside)
            return cand[_hull_xy_sorted(x[cand], y[cand])]
    return _hull_xy_sorted(x, y)


def _lex_order(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The lexicographic (x, then y) order of the points. A sampled path is often strictly
    monotone in x (a straight-line stroke): then the order is the sample order, or its reverse,
    exactly what the sort gives, found in one comparison pass instead of a sort."""
    if x.size > 1:
        if bool(np.all(x[1:] > x[:-1])):
            return np.arange(x.size)
        if bool(np.all(x[1:] < x[:-1])):
            return np.arange(x.size - 1, -1, -1)
    return np.lexsort((y, x))


def _hull_xy_sorted(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """:func:`hull_indices` without the prefilter."""
    order = _lex_order(x, y)
    xs, ys = x[order], y[order]
    keep = np.empty(xs.size, dtype=bool)
    keep[0] = True
    np.logical_or(xs[1:] != xs[:-1], ys[1:] != ys[:-1], out=keep[1:])
    if not keep.all():
        order, xs, ys = order[keep], xs[keep], ys[keep]
    m = xs.size
    if m <= 2:
        return order
    upper = _upper_chain(xs, ys)
    lower = (m - 1 - _upper_chain(-xs[::-1], -ys[::-1]))[::-1]   # left -> right under the set
    ccw = np.concatenate([lower, upper[::-1][1:-1]])
    # joints of bridged chains may leave collinear vertices: drop them (zero turn)
    while ccw.size > 3:
        vx, vy = xs[ccw], ys[ccw]
        ex, ey = np.roll(vx, -1) - vx, np.roll(vy, -1) - vy
        flat = np.roll(ex, 1) * ey - np.roll(ey, 1) * ex <= 0.0
        if not flat.any():
            break
        ccw = ccw[~flat]
    return order[ccw]

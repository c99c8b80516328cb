"""Minimum-zone straightness (ISO 1101), stroke and the longest crank interval within a tolerance.

Pure numpy (imports only :mod:`.hull`). Lengths in mm, angles in rad inside (degrees only in
fields named ``*_deg``).

Minimum zone
    The straightness of a planar point set is the least distance between two parallel lines
    that enclose every point. That minimum is attained with one zone line through an edge of the
    convex hull (the other through the antipodal vertex), so it is found exactly from the hull by
    rotating calipers.

Convex hull
    Exact and vectorised, in :mod:`.hull` (:func:`~cadgen.kinematics.hull.hull_indices`).

Rotating calipers
    The antipodal vertex of every hull edge is found at once by a sorted search over the
    unwrapped edge angles; the zone is the edge with the least largest vertex distance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .hull import hull_indices

__all__ = ["Zone", "StraightnessResult", "Interval", "minimum_zone", "velocity_variation",
           "straightness", "longest_interval_within"]

TWO_PI = 2.0 * math.pi
_BRUTE_MAX = 8          # point sets this small use the all-pairs minimum width directly


# --------------------------------------------------------------------------------------------
# result objects
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Zone:
    """Minimum-zone straightness of a planar point set.

    Points p in the zone satisfy ``offset_low <= dot(normal, p) <= offset_high``.

    width        distance between the two zone lines (mm)
    direction    unit vector along the zone lines; its sign points from the projection of the
                 first input point toward that of the last (if those coincide: +x half-plane)
    normal       unit normal, ``direction`` turned +90 degrees
    angle        atan2 of ``direction`` (rad)
    offset_low / offset_high   the two lines as ``dot(normal, p) = offset`` (mm)
    line_low / line_high       a point on each line (at the start of the stroke) (mm)
    stroke       extent of the points along ``direction`` (mm)
    start / end  ends of the stroke projected onto the zone mid-line (mm)
    hull_size    number of convex-hull vertices used
    """

    width: float
    direction: tuple[float, float]
    normal: tuple[float, float]
    angle: float
    offset_low: float
    offset_high: float
    line_low: tuple[float, float]
    line_high: tuple[float, float]
    stroke: float
    start: tuple[float, float]
    end: tuple[float, float]
    hull_size: int

    @property
    def offset_mid(self) -> float:
        return 0.5 * (self.offset_low + self.offset_high)

    def deviation(self, xy) -> np.ndarray:
        """Signed distance (mm) of points xy (n, 2) from the zone mid-line, shape (n,)."""
        xy = np.asarray(xy, dtype=float)
        return xy @ np.asarray(self.normal) - self.offset_mid

    def to_dict(self) -> dict:
        return {"width": self.width, "direction": list(self.direction),
                "normal": list(self.normal), "angle": self.angle,
                "angle_deg": math.degrees(self.angle), "offset_low": self.offset_low,
                "offset_high": self.offset_high, "line_low": list(self.line_low),
                "line_high": list(self.line_high), "stroke": self.stroke,
                "start": list(self.start), "end": list(self.end), "hull_size": self.hull_size}


@dataclass(frozen=True, kw_only=True)
class StraightnessResult:
    """Straightness of a path over one crank interval.

    interval_deg        (first, last) crank angle of the samples (deg)
    zone_width          minimum-zone width (mm)
    stroke              extent along the zone (mm)
    velocity_variation  (v_max - v_min) / v_mean, or None without speeds
    zone                the full :class:`Zone`
    """

    interval_deg: tuple[float, float]
    zone_width: float
    stroke: float
    velocity_variation: float | None
    zone: Zone

    def to_dict(self) -> dict:
        return {"interval_deg": list(self.interval_deg), "zone_width": self.zone_width,
                "stroke": self.stroke, "velocity_variation": self.velocity_variation,
                "zone": self.zone.to_dict()}


@dataclass(frozen=True, kw_only=True)
class Interval:
    """Longest crank interval whose path stays within a straightness tolerance.

    start / end            crank angles (rad); with wrap-around ``end`` exceeds the last sample
                           angle by a turn (end = theta[end_index] + 2 pi), so end > start always
    start_deg / end_deg    the same in degrees
    start_index / end_index  sample indices (inclusive; end_index < start_index when wrapped)
    count                  number of samples in the interval
    width                  minimum-zone width achieved (mm), <= tolerance
    stroke                 extent of the path along the zone (mm)
    tolerance              the tolerance asked for (mm)
    periodic, wrapped      whether the samples were a full turn, whether the interval wraps
    zone                   the :class:`Zone` of the interval
    """

    start: float
    end: float
    start_deg: float
    end_deg: float
    start_index: int
    end_index: int
    count: int
    width: float
    stroke: float
    tolerance: float
    periodic: bool
    wrapped: bool
    zone: Zone

    @property
    def span(self) -> float:
        """end - start (rad)."""
        return self.end - self.start

    def to_dict(self) -> dict:
        return {"start": self.start, "end": self.end, "start_deg": self.start_deg,
                "end_deg": self.end_deg, "span_deg": self.end_deg - self.start_deg,
                "start_index": self.start_index, "end_index": self.end_index,
                "count": self.count, "width": self.width, "stroke": self.stroke,
                "tolerance": self.tolerance, "periodic": self.periodic,
                "wrapped": self.wrapped, "zone": self.zone.to_dict()}


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------
def _as_xy(xy, name: str = "xy") -> np.ndarray:
    try:
        a = np.asarray(xy, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a float array of shape (n, 2): {exc}") from None
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2), got {a.shape}")
    if a.shape[0] < 2:
        raise ValueError(f"{name} needs at least 2 points, got {a.shape[0]}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains nan or inf (an unassembled pose?)")
    return a


def _as_1d(v, n: int | None, name: str) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a float array of shape (n,): {exc}") from None
    if a.ndim != 1:
        raise ValueError(f"{name} must have shape (n,), got {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ValueError(f"{name} must have shape ({n},) to match xy, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains nan or inf")
    return a


def _calipers(vx: np.ndarray, vy: np.ndarray) -> int:
    """Index k of the hull edge k -> k+1 (vx, vy: (h,) CCW, h >= 3) that carries the minimum
    zone: the least over edges of the largest distance of a vertex from the edge line."""
    h = vx.size
    ex, ey = np.roll(vx, -1) - vx, np.roll(vy, -1) - vy
    L = np.hypot(ex, ey)
    ux, uy = ex / L, ey / L
    a = np.arctan2(uy, ux)
    turn = np.mod(np.diff(a) + math.pi, TWO_PI) - math.pi
    au = np.empty(h)
    au[0] = a[0]
    np.cumsum(turn, out=au[1:])
    au[1:] += a[0]
    np.maximum.accumulate(au, out=au)
    # antipodal vertex of edge k: where the edge direction passes a_k + pi
    j0 = np.searchsorted(np.concatenate([au, au + TWO_PI]), au + math.pi)
    vx3 = np.concatenate([vx[-1:], vx, vx, vx[:2]])
    vy3 = np.concatenate([vy[-1:], vy, vy, vy[:2]])
    dist = np.full(h, -np.inf)
    for off in (0, 1, 2):          # vertices j0 - 1, j0, j0 + 1 (the distance is flat there)
        jj = j0 + off
        d = ux * (vy3[jj] - vy) - uy * (vx3[jj] - vx)
        np.maximum(dist, d, out=dist)
    return int(np.argmin(dist))


def _brute_width(P: np.ndarray) -> float:
    """Minimum width of a small point set P (k, 2): the least spread over all point-pair
    directions (a hull edge is such a pair, and no direction gives less than the minimum)."""
    k = P.shape[0]
    if k <= 2:
        return 0.0
    iu, ju = _PAIRS.get(k) or _PAIRS.setdefault(k, np.triu_indices(k, 1))
    D = P[ju] - P[iu]
    L = np.hypot(D[:, 0], D[:, 1])
    ok = L > 0
    if not ok.any():
        return 0.0
    D, L, base = D[ok], L[ok], P[iu[ok]]
    # perp[p, q] = cross(D_p, P_q - base_p) / L_p
    perp = (D[:, :1] * (P[:, 1] - base[:, 1:2]) - D[:, 1:] * (P[:, 0] - base[:, :1])) / L[:, None]
    return float(np.min(perp.max(axis=1) - perp.min(axis=1)))


_PAIRS: dict = {}



def _width4(pts) -> float:
    """Minimum width of up to a few points given as a sequence of (x, y) Python floats."""
    best = math.inf
    k = len(pts)
    for i in range(k - 1):
        xi, yi = pts[i]
        for j in range(i + 1, k):
            dx, dy = pts[j][0] - xi, pts[j][1] - yi
            L = math.hypot(dx, dy)
            if L == 0.0:
                continue
            lo = hi = 0.0
            for px, py in pts:
                c = dx * (py - yi) - dy * (px - xi)
                if c < lo:
                    lo = c
                elif c > hi:
                    hi = c
            w = (hi - lo) / L
            if w < best:
                best = w
    return 0.0 if best == math.inf else best


def _zone_core(x: np.ndarray, y: np.ndarray):
    """Hull (vx, vy) (h,) in CCW order and the index k of the minimum-zone edge
    (vx[k], vy[k]) -> next, or k = None when the hull is a segment (h == 2) or a point."""
    hi = hull_indices(x, y)
    vx, vy = x[hi], y[hi]
    return vx, vy, (None if hi.size <= 2 else _calipers(vx, vy))


def _zone_normal(vx, vy, k):
    """Unit direction u and normal n (+90 deg) of hull edge k (or of the segment if k is None)."""
    if k is None:
        ex, ey = vx[-1] - vx[0], vy[-1] - vy[0]
    else:
        k1 = (k + 1) % vx.size
        ex, ey = vx[k1] - vx[k], vy[k1] - vy[k]
    L = math.hypot(ex, ey)
    return (ex / L, ey / L), (-ey / L, ex / L)


def _width_exact(W: np.ndarray):
    """(width, normal) of the minimum zone of points W (m, 2), m >= 1 (normal None if m < 2)."""
    c = 0.5 * (W.min(axis=0) + W.max(axis=0))
    vx, vy, k = _zone_core(W[:, 0] - c[0], W[:, 1] - c[1])
    if k is None:
        return 0.0, None
    _, (nx, ny) = _zone_normal(vx, vy, k)
    perp = nx * vx + ny * vy
    return float(perp.max() - perp.min()), (nx, ny)


# --------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------
def minimum_zone(xy) -> Zone:
    """ISO 1101 minimum-zone straightness of a planar point set (or sampled path).

    xy: (n, 2) points in mm, n >= 2, finite, not all coincident (ValueError otherwise). The order
    of the points only fixes the sign of ``direction`` (first point toward last). Exact up to
    rounding: collinear points give width 0 (exactly when the hull collapses to a segment).
    """
    xy = _as_xy(xy)
    x, y = xy[:, 0], xy[:, 1]
    rx = 0.5 * (float(x.min()) + float(x.max()))
    ry = 0.5 * (float(y.min()) + float(y.max()))
    vx, vy, k = _zone_core(x - rx, y - ry)
    if vx.size < 2:
        raise ValueError("all points of xy coincide: the zone direction is undefined")
    (ux, uy), _ = _zone_normal(vx, vy, k)
    ux, uy = float(ux), float(uy)
    s = ux * (xy[-1, 0] - xy[0, 0]) + uy * (xy[-1, 1] - xy[0, 1])
    if s < 0.0 or (s == 0.0 and (ux < 0.0 or (ux == 0.0 and uy < 0.0))):
        ux, uy = -ux, -uy
    nx, ny = -uy, ux
    along = ux * vx + uy * vy
    perp = nx * vx + ny * vy
    t_lo, t_hi = float(along.min()), float(along.max())
    if k is None:
        c_lo = c_hi = float(np.mean(perp))
    else:
        c_lo, c_hi = float(perp.min()), float(perp.max())
    width = 0.0 if k is None else c_hi - c_lo
    c_mid = 0.5 * (c_lo + c_hi)
    ref_n = rx * nx + ry * ny

    def at(t, c):
        return (float(rx + t * ux + c * nx), float(ry + t * uy + c * ny))

    return Zone(width=float(width), direction=(ux, uy), normal=(nx, ny),
                angle=math.atan2(uy, ux),
                offset_low=float(c_lo + ref_n), offset_high=float(c_hi + ref_n),
                line_low=at(t_lo, c_lo), line_high=at(t_lo, c_hi),
                stroke=float(t_hi - t_lo), start=at(t_lo, c_mid), end=at(t_hi, c_mid),
                hull_size=int(vx.size))


def velocity_variation(speed) -> float:
    """(v_max - v_min) / v_mean of speeds (n,) in mm/s (any consistent unit), n >= 1.

    Speeds are magnitudes: negative values, nan or a zero mean raise ValueError.
    """
    v = _as_1d(speed, None, "speed")
    if v.size == 0:
        raise ValueError("speed is empty")
    if np.any(v < 0):
        raise ValueError("speed must be >= 0 (it is a magnitude |v|)")
    mean = float(np.mean(v))
    if not mean > 0.0:
        raise ValueError("speed has zero mean: the velocity variation is undefined")
    return float((v.max() - v.min()) / mean)


def straightness(theta, xy, speed=None) -> StraightnessResult:
    """Straightness of a path over one crank interval.

    theta: (n,) crank angles (rad) of the samples; xy: (n, 2) path points (mm); speed: (n,)
    path speeds (mm/s at constant crank speed) or None. interval_deg is (theta[0], theta[-1])
    in degrees.
    """
    xy = _as_xy(xy)
    th = _as_1d(theta, xy.shape[0], "theta")
    vv = None if speed is None else velocity_variation(_as_1d(speed, xy.shape[0], "speed"))
    z = minimum_zone(xy)
    return StraightnessResult(interval_deg=(math.degrees(float(th[0])), math.degrees(float(th[-1]))),
                              zone_width=z.width, stroke=z.stroke, velocity_variation=vv, zone=z)


def longest_interval_within(theta, xy, tolerance: float, *, periodic: bool = False) -> Interval:
    """Longest contiguous crank interval whose path has minimum-zone width <= tolerance.

    theta: (n,) strictly increasing crank angles (rad); xy: (n, 2) path points (mm);
    tolerance: zone width (mm), >= 0. With ``periodic`` the samples are one full turn
    (theta[-1] < theta[0] + 2 pi; do not repeat the first sample) and intervals may wrap from
    the last sample to the first. "Longest" is the largest crank-angle span (the most samples
    for uniform sampling); ties go to the earliest start. A single sample always qualifies.

    Two-pointer (caterpillar) sweep: the width of a window only grows when the window grows,
    so the furthest admissible end never moves back as the start advances. A start is only
    tried on the shortest window that would beat the best span so far, and the end advances by
    galloping (doubling steps, then bisection), so there are about n + O(log n) per improvement
    window tests. Each test is first decided by bounds costing one pass over the window: the spread
    across the end-to-end chord (and across the last exact zone) is an upper bound, the exact
    width of the four points {ends, both extremes across the chord} a lower bound; only windows
    that the bounds leave undecided get an exact minimum zone.
    """
    xy = _as_xy(xy)
    n = xy.shape[0]
    th = _as_1d(theta, n, "theta")
    tol = float(tolerance)
    if not (math.isfinite(tol) and tol >= 0.0):
        raise ValueError(f"tolerance must be a finite number >= 0 mm, got {tolerance!r}")
    if np.any(np.diff(th) <= 0):
        raise ValueError("theta must be strictly increasing")
    if periodic:
        if th[-1] - th[0] >= TWO_PI:
            raise ValueError("periodic theta must span less than one turn (2 pi); "
                             "do not repeat the first sample")
        P = np.concatenate([xy, xy])
        T = np.concatenate([th, th + TWO_PI])
    else:
        P, T = xy, th

    prev_n = [None]   # normal of the last exact zone (a good direction for the upper bound)

    def test(i: int, j: int) -> float:
        """0.0 if window [i, j] is within tolerance, else a lower bound (> tol) of its width."""
        W = P[i: j + 1]
        if W.shape[0] <= 2:
            return 0.0
        if W.shape[0] <= _BRUTE_MAX:
            w = _brute_width(W - W[0])
            return 0.0 if w <= tol else w
        p0 = W[0]
        c = W[-1] - p0
        cl = math.hypot(c[0], c[1])
        if cl > 0.0:
            rel = W - p0
            perp = rel[:, 1] * (c[0] / cl) - rel[:, 0] * (c[1] / cl)
            kmax, kmin = int(np.argmax(perp)), int(np.argmin(perp))
            if perp[kmax] - perp[kmin] <= tol:          # spread across the chord: upper bound
                return 0.0
            lb = _width4(rel[[0, -1, kmax, kmin]].tolist())   # four of its points: lower bound
            if lb > tol:
                return lb
        if prev_n[0] is not None:                        # spread across the last exact zone
            d = W @ prev_n[0]
            if d.max() - d.min() <= tol:
                return 0.0
        w, nn = _width_exact(W)
        if nn is not None:
            prev_n[0] = np.array(nn)
        return 0.0 if w <= tol else w

    def feasible(i: int, j: int) -> bool:
        return test(i, j) == 0.0

    # path length along P: dropping the first point of a window lowers its width by at most the
    # length of its first step, which lets a failed start certify the next few starts as failed
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(P, axis=0).T))])
    fail_i, fail_j, fail_margin = -1, -1, -1.0

    # spans equal to within rounding are ties (the earliest start wins)
    eps = 1e-12 * max(1.0, float(np.max(np.abs(T))))
    best_i, best_e, best_span = 0, 0, -1.0
    e = 0          # invariant: window [i, e] is known to be within tolerance (or e < i)
    for i in range(n):
        limit = i + n - 1 if periodic else n - 1
        if T[limit] - T[i] <= best_span + eps:
            if periodic:
                continue
            break                      # no later start can beat the best span
        e = max(e, i)
        # a window from i beats the best only if it reaches jmin: test that one first
        jmin = int(np.searchsorted(T, T[i] + best_span + eps, side="right"))
        if jmin > e:
            if fail_i >= 0 and jmin >= fail_j and arc[i] - arc[fail_i] < fail_margin:
                continue               # contains [i, fail_j], whose width is still > tol
            lb = test(i, jmin)
            if lb > 0.0:
                fail_i, fail_j, fail_margin = i, jmin, lb - tol
                continue               # [i+1, e] stays within tolerance: a subset of [i, e]
            e = jmin
        # gallop: double the step while the window stays within tolerance, then bisect
        step = 1
        while e < limit:
            j = min(e + step, limit)
            if feasible(i, j):
                e, step = j, 2 * step
                continue
            hi = j
            while hi - e > 1:
                mid = (e + hi) // 2
                if feasible(i, mid):
                    e = mid
                else:
                    hi = mid
            break
        span = float(T[e] - T[i])
        if span > best_span + eps:
            best_i, best_e, best_span = i, e, span
        if e - i + 1 == n:
            break                      # the whole sequence (or turn) is within tolerance

    W = P[best_i: best_e + 1]
    if W.shape[0] >= 2 and np.any(W != W[0]):
        z = minimum_zone(W)
    else:   # a single sample or coincident samples: a zone of width 0 along the chord of P
        d = P[min(best_i + 1, P.shape[0] - 1)] - P[best_i]
        if not np.any(d):
            d = np.array([1.0, 0.0])
        z = minimum_zone(np.vstack([W[0], W[0] + d]))
        z = Zone(**{**z.__dict__, "stroke": 0.0, "end": z.start, "hull_size": 1})
    end_index = best_e % n
    return Interval(start=float(T[best_i]), end=float(T[best_e]),
                    start_deg=math.degrees(float(T[best_i])),
                    end_deg=math.degrees(float(T[best_e])),
                    start_index=best_i, end_index=int(end_index), count=best_e - best_i + 1,
                    width=z.width, stroke=z.stroke, tolerance=tol, periodic=bool(periodic),
                    wrapped=bool(best_e >= n), zone=z)

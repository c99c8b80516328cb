"""Minimum-zone straightness, stroke, velocity variation and the longest interval in tolerance.

Truths come from other routes: an all-pairs brute-force width (the zone direction of a point set
is the direction of some point pair, and no direction gives less than the minimum width),
scipy's qhull for hull vertices, closed forms (strip width, arc sagitta, segment stroke, the
Hoeken linkage of docs/kinematics.md) and an O(n^2) scan over all windows.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from cadgen.kinematics.straightness import (Interval, StraightnessResult, Zone,
                                            longest_interval_within, minimum_zone,
                                            straightness, velocity_variation)
from cadgen.kinematics.hull import hull_indices


# ---------------------------------------------------------------------------------------------
# independent truths
# ---------------------------------------------------------------------------------------------
def brute_width(p: np.ndarray) -> float:
    """Least over all point-pair directions of the spread across that direction."""
    p = np.asarray(p, dtype=float)
    i, j = np.triu_indices(len(p), 1)
    d = p[j] - p[i]
    L = np.hypot(d[:, 0], d[:, 1])
    ok = L > 0
    if not ok.any():
        return 0.0
    d, L, b = d[ok], L[ok, None], p[i[ok]]
    # (pairs, points); cross first, divide last: duplicates of a pair's points give exactly 0
    perp = (d[:, :1] * (p[None, :, 1] - b[:, 1:]) - d[:, 1:] * (p[None, :, 0] - b[:, :1])) / L
    return float(np.min(perp.max(axis=1) - perp.min(axis=1)))


def hoeken(theta):
    """Tracer of the classic Hoeken four-bar (crank 1, ground 2, coupler = walker = 2.5, AP = 5),
    B on the branch left of A -> B0; direct circle-circle construction."""
    A = np.exp(1j * np.asarray(theta, dtype=float))
    g = 2.0 - A
    d = np.abs(g)
    B = A + 2.5 * g / d * np.exp(1j * np.arccos(d / 5.0))     # isosceles: cos = d / (2 * 2.5)
    P = A + 2.0 * (B - A)
    return np.stack([P.real, P.imag], axis=-1)


def rot(p, a):
    c, s = math.cos(a), math.sin(a)
    return p @ np.array([[c, s], [-s, c]])


def window_widths(xy):
    """W[i, m] = brute-force width of the m + 1 samples from i on, over the doubled sequence."""
    n = len(xy)
    P = np.concatenate([xy, xy])
    W = np.full((n, n), np.inf)
    for i in range(n):
        for m in range(n):
            W[i, m] = brute_width(P[i:i + m + 1])
    return W


def brute_longest(theta, W, tol, periodic):
    """All windows, starts in order; a strictly longer span (beyond 1e-12) wins."""
    n = len(theta)
    T = np.concatenate([theta, theta + 2 * math.pi]) if periodic else theta
    eps = 1e-12 * max(1.0, float(np.max(np.abs(T))))
    best = (-1.0, None, None)
    for i in range(n):
        last = i + n - 1 if periodic else n - 1
        for j in range(i, last + 1):
            if W[i, j - i] <= tol:
                span = T[j] - T[i]
                if span > best[0] + eps:
                    best = (span, i, j)
    return best


# ---------------------------------------------------------------------------------------------
# minimum zone
# ---------------------------------------------------------------------------------------------
def _random_sets(rng):
    for t in range(120):
        n = int(rng.integers(3, 40))
        kind = t % 6
        if kind == 0:
            p = rng.normal(size=(n, 2)) * rng.uniform(0.1, 100)
        elif kind == 1:                                   # ties, duplicates, collinear triples
            p = rng.integers(0, 4, size=(n, 2)).astype(float)
        elif kind == 2:                                   # thin S-shaped path
            s = np.sort(rng.uniform(-1, 1, n))
            p = np.c_[50 * s, 0.01 * (s**3 - 0.5 * s) + rng.normal(0, 1e-4, n)]
        elif kind == 3:                                   # on a circle
            a = rng.uniform(0, 2 * np.pi, n)
            p = np.c_[np.cos(a), np.sin(a)]
        elif kind == 4:                                   # wiggly polyline
            s = np.linspace(-1, 1, n)
            p = np.c_[s, 0.1 * np.sin(rng.uniform(3, 40) * s)]
        else:                                             # far from the origin
            p = 1e4 + rng.uniform(-1, 1, size=(n, 2))
        yield kind, p


def test_random_sets_match_brute_force():
    rng = np.random.default_rng(20240501)
    for kind, p in _random_sets(rng):
        w = minimum_zone(p).width
        b = brute_width(p)
        assert w == pytest.approx(b, rel=1e-9, abs=1e-12), (kind, p)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=2, max_size=25))
def test_integer_sets_match_brute_force(pts):
    p = np.array(pts, dtype=float)
    if np.all(p == p[0]):
        with pytest.raises(ValueError, match="coincide"):
            minimum_zone(p)
        return
    z = minimum_zone(p)
    assert z.width == pytest.approx(brute_width(p), rel=1e-12, abs=1e-12)
    # the zone encloses every point and its lines touch the set
    d = p @ np.array(z.normal)
    assert d.min() >= z.offset_low - 1e-9 and d.max() <= z.offset_high + 1e-9
    assert d.min() == pytest.approx(z.offset_low, abs=1e-9)
    assert d.max() == pytest.approx(z.offset_high, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=3, max_size=20))
def test_float_sets_match_brute_force(pts):
    p = np.array(pts, dtype=float)
    if np.ptp(p, axis=0).max() < 1e-6:
        return
    assert minimum_zone(p).width == pytest.approx(brute_width(p), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("kind", ["normal", "arc", "arc_reversed", "sine", "scurve", "grid"])
def test_large_sets_hull_matches_qhull(kind):
    """Exercises the quadrilateral prefilter, the parallel passes and the bridging of chains,
    and the sort skipped for paths strictly monotone in x (rising and falling)."""
    rng = np.random.default_rng(7)
    n = 20000
    s = np.linspace(-1, 1, n)
    p = {"normal": lambda: rng.normal(size=(n, 2)),
         "arc": lambda: np.c_[np.sin(s), np.cos(s)],
         "arc_reversed": lambda: np.c_[np.sin(s), np.cos(s)][::-1],
         "sine": lambda: np.c_[100 * s, np.sin(150 * s)],
         "scurve": lambda: np.c_[50 * s, 0.01 * (s**3 - s)],
         "grid": lambda: rng.integers(0, 50, size=(n, 2)).astype(float)}[kind]()
    h = ConvexHull(p)
    ref = p[h.vertices]
    mine = p[hull_indices(p[:, 0].copy(), p[:, 1].copy())]
    assert {tuple(v) for v in mine} == {tuple(v) for v in ref}
    # counter-clockwise: positive area, every turn to the left
    e = np.roll(mine, -1, axis=0) - mine
    assert np.all(np.roll(e[:, 0], 1) * e[:, 1] - np.roll(e[:, 1], 1) * e[:, 0] > 0)
    if len(ref) <= 400:
        assert minimum_zone(p).width == pytest.approx(brute_width(ref), rel=1e-9)


@pytest.mark.parametrize("w, L, angle", [(0.3, 10.0, 0.0), (1e-3, 50.0, 0.7), (2.0, 5.0, -2.1),
                                         (1e-6, 1.0, math.pi / 2)])
def test_points_on_a_strip_give_its_width(w, L, angle):
    rng = np.random.default_rng(3)
    n = 500
    local = np.c_[rng.uniform(0, L, n), rng.uniform(0, w, n)]
    local[:4] = [[0, 0], [L, 0], [L, w], [0, w]]       # corners: touch both sides and both ends
    local[4:10, 1] = 0.0
    local[10:16, 1] = w
    centre = np.array([12.5, -3.0])
    p = rot(local, angle) + centre
    z = minimum_zone(p)
    assert z.width == pytest.approx(w, rel=1e-9, abs=1e-12)
    assert z.stroke == pytest.approx(L, rel=1e-12)
    axis = np.array([math.cos(angle), math.sin(angle)])
    assert abs(axis[0] * z.direction[1] - axis[1] * z.direction[0]) < 1e-9
    assert z.width == pytest.approx(z.offset_high - z.offset_low, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("R, phi", [(1.0, 0.1), (32.0, 0.5), (100.0, 1.2), (5.0, 1e-3)])
def test_arc_gives_its_sagitta(R, phi):
    t = np.linspace(-phi, phi, 4001)
    p = np.c_[R * np.sin(t), R * np.cos(t)] + [3.0, -7.0]
    z = minimum_zone(p)
    assert z.width == pytest.approx(R * (1 - math.cos(phi)), rel=1e-9)
    assert z.stroke == pytest.approx(2 * R * math.sin(phi), rel=1e-12)
    assert z.direction == pytest.approx((1.0, 0.0), abs=1e-12)   # first point left, last right
    # the stroke ends lie on the mid-line, half a sagitta inside the chord
    ym = 3.0 * 0 + R * math.cos(phi) - 7.0 + 0.5 * R * (1 - math.cos(phi))
    assert z.start == pytest.approx((3.0 - R * math.sin(phi), ym), abs=1e-9 * R)
    assert z.end == pytest.approx((3.0 + R * math.sin(phi), ym), abs=1e-9 * R)


def test_rotation_translation_scaling():
    rng = np.random.default_rng(11)
    for _ in range(20):
        p = rng.normal(size=(int(rng.integers(3, 300)), 2)) * [5.0, 0.2]
        z = minimum_zone(p)
        a = rng.uniform(-np.pi, np.pi)
        off = rng.uniform(-1e3, 1e3, 2)
        q = rot(p, a) + off
        zq = minimum_zone(q)
        assert zq.width == pytest.approx(z.width, rel=1e-9)
        assert zq.stroke == pytest.approx(z.stroke, rel=1e-9)
        dz = np.array(z.direction)
        assert np.array(zq.direction) == pytest.approx(rot(dz[None], a)[0], abs=1e-7)
        k = rng.uniform(0.01, 100)
        zs = minimum_zone(k * p)
        assert zs.width == pytest.approx(k * z.width, rel=1e-9)
        assert zs.stroke == pytest.approx(k * z.stroke, rel=1e-9)


def test_segment_stroke_and_collinear_points():
    a, b = np.array([1.0, 2.0]), np.array([7.0, -6.0])           # length 10
    t = np.r_[0.0, np.sort(np.random.default_rng(5).uniform(0, 1, 200)), 1.0]
    p = a + t[:, None] * (b - a)
    z = minimum_zone(p)
    assert z.width <= 1e-12 * 10
    assert z.stroke == pytest.approx(10.0, rel=1e-12)
    assert z.direction == pytest.approx((0.6, -0.8), abs=1e-12)
    assert z.start == pytest.approx(tuple(a), abs=1e-12) and z.end == pytest.approx(tuple(b), abs=1e-12)
    # reversed order: the direction follows the first -> last point
    zr = minimum_zone(p[::-1])
    assert zr.direction == pytest.approx((-0.6, 0.8), abs=1e-12)
    assert zr.start == pytest.approx(tuple(b), abs=1e-12)
    # exactly representable collinear points: exactly zero
    q = np.c_[np.arange(50.0), 3 * np.arange(50.0) + 1][::-1].copy()
    zq = minimum_zone(q)
    assert zq.width == 0.0 and zq.hull_size == 2
    assert zq.stroke == pytest.approx(49 * math.sqrt(10), rel=1e-14)
    # two points
    z2 = minimum_zone([[0, 0], [0, 2]])
    assert z2.width == 0.0 and z2.stroke == 2.0 and z2.direction == (0.0, 1.0)


def test_zone_geometry_and_to_dict():
    p = hoeken(np.radians(np.linspace(90, 270, 721)))
    z = minimum_zone(p)
    n = np.array(z.normal)
    u = np.array(z.direction)
    assert np.dot(n, u) == pytest.approx(0.0, abs=1e-15) and u[0] * n[1] - u[1] * n[0] == pytest.approx(1.0)
    assert z.angle == pytest.approx(math.atan2(u[1], u[0]))
    assert np.dot(n, z.line_low) == pytest.approx(z.offset_low, abs=1e-12)
    assert np.dot(n, z.line_high) == pytest.approx(z.offset_high, abs=1e-12)
    mid = 0.5 * (z.offset_low + z.offset_high)
    for q in (z.start, z.end):
        assert np.dot(n, q) == pytest.approx(mid, abs=1e-12)
    assert np.dot(u, np.subtract(z.end, z.start)) == pytest.approx(z.stroke, rel=1e-12)
    dev = z.deviation(p)
    assert dev.max() == pytest.approx(z.width / 2, abs=1e-12)
    assert dev.min() == pytest.approx(-z.width / 2, abs=1e-12)
    d = z.to_dict()
    assert json.loads(json.dumps(d)) == d
    assert all(type(v) in (float, int, list) for v in d.values())
    assert isinstance(z, Zone)


@pytest.mark.parametrize("bad, match", [
    (np.zeros((1, 2)), "at least 2"),
    (np.zeros((0, 2)), "at least 2"),
    (np.zeros((5, 3)), r"shape \(n, 2\)"),
    (np.zeros(6), r"shape \(n, 2\)"),
    (np.array([[0.0, 0.0], [1.0, np.nan], [2.0, 0.0]]), "nan"),
    (np.array([[0.0, 0.0], [np.inf, 0.0]]), "nan or inf"),
    (np.full((10, 2), 3.5), "coincide"),
    ([["a", "b"], ["c", "d"]], "float array"),
])
def test_bad_input_raises(bad, match):
    with pytest.raises(ValueError, match=match):
        minimum_zone(bad)


# ---------------------------------------------------------------------------------------------
# velocity variation and the combined result
# ---------------------------------------------------------------------------------------------
def test_velocity_variation_known_profiles():
    t = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    assert velocity_variation(2.0 + np.sin(t)) == pytest.approx(1.0, rel=1e-9)  # (3 - 1) / 2
    assert velocity_variation(np.full(7, 4.2)) == 0.0
    assert velocity_variation([1.0, 2.0, 3.0, 6.0]) == pytest.approx(5.0 / 3.0)
    for bad, match in [([1.0, -1.0], ">= 0"), ([0.0, 0.0], "zero mean"), ([], "empty"),
                       ([1.0, np.nan], "nan"), (np.ones((2, 2)), r"shape \(n,\)")]:
        with pytest.raises(ValueError, match=match):
            velocity_variation(bad)


def test_straightness_hoeken_reference():
    """docs/kinematics.md: crank 90..270 degrees, stroke 4.0; tracer (2, 4) at 180 degrees."""
    assert hoeken(np.array([np.pi]))[0] == pytest.approx((2.0, 4.0), abs=1e-12)
    th = np.radians(np.linspace(90, 270, 361))
    xy = hoeken(th)
    speed = np.hypot(*np.gradient(xy, th, axis=0).T)
    r = straightness(th, xy, speed)
    assert isinstance(r, StraightnessResult)
    assert r.interval_deg == pytest.approx((90.0, 270.0))
    assert r.stroke == pytest.approx(4.0, abs=1e-9)
    assert r.zone_width == pytest.approx(brute_width(xy[ConvexHull(xy).vertices]), rel=1e-9)
    assert 0 < r.zone_width < 0.02                       # about 0.25 % of the stroke
    assert r.velocity_variation == pytest.approx(velocity_variation(speed))
    assert straightness(th, xy).velocity_variation is None
    d = r.to_dict()
    assert json.loads(json.dumps(d)) == d
    with pytest.raises(ValueError, match="match xy"):
        straightness(th[:-1], xy)
    with pytest.raises(ValueError, match="match xy"):
        straightness(th, xy, speed[:10])


# ---------------------------------------------------------------------------------------------
# longest interval within a tolerance
# ---------------------------------------------------------------------------------------------
def _paths():
    rng = np.random.default_rng(99)
    n = 30
    th = np.arange(n) * 2 * np.pi / n
    walk = np.cumsum(rng.normal(size=(n, 2)) * [1.0, 0.3], axis=0)
    return [("hoeken", th, hoeken(th)),
            ("hoeken-shifted", th + np.pi, hoeken(th + np.pi)),        # straight part wraps
            ("ellipse", th, np.c_[3 * np.cos(th), np.sin(th)]),
            ("walk", np.sort(rng.uniform(0, 6.0, n)), walk),            # uneven crank steps
            ("repeats", th, np.repeat(rng.normal(size=(n // 3, 2)), 3, axis=0))]


_PATHS = _paths()
_WIDTHS: dict = {}


@pytest.mark.parametrize("periodic", [False, True])
@pytest.mark.parametrize("name", [p[0] for p in _PATHS])
def test_longest_interval_matches_brute_force(name, periodic):
    _, th, xy = next(p for p in _PATHS if p[0] == name)
    W = _WIDTHS.get(name)
    if W is None:
        W = _WIDTHS[name] = window_widths(xy)
    n = len(th)
    # tolerances between distinct window widths (no ties with the tolerance itself)
    widths = np.unique(W[np.isfinite(W)])
    widths = widths[(widths == 0) | (widths > 1e-9)]      # drop rounding-level widths
    for q in (0.05, 0.2, 0.4, 0.8):
        k = int(q * (len(widths) - 1))
        tol = 0.5 * (widths[k] + widths[k + 1])
        span, i, j = brute_longest(th, W, tol, periodic)
        iv = longest_interval_within(th, xy, tol, periodic=periodic)
        assert isinstance(iv, Interval)
        assert (iv.start_index, iv.count) == (i, j - i + 1), (name, q, periodic)
        assert iv.span == pytest.approx(span, abs=1e-12)
        assert iv.width <= tol
        assert iv.width == pytest.approx(W[i, j - i], rel=1e-9, abs=1e-12)
        assert iv.end_index == j % n and iv.wrapped == (j >= n)
        assert json.loads(json.dumps(iv.to_dict())) == iv.to_dict()


def test_longest_interval_hoeken_full_resolution():
    n = 3600
    th = np.arange(n) * 2 * np.pi / n
    xy = hoeken(th)
    iv = longest_interval_within(th, xy, 0.01)
    # the interval is within tolerance, one more sample at either end is not
    assert iv.width == minimum_zone(xy[iv.start_index:iv.end_index + 1]).width <= 0.01
    assert minimum_zone(xy[iv.start_index - 1:iv.end_index + 1]).width > 0.01
    assert minimum_zone(xy[iv.start_index:iv.end_index + 2]).width > 0.01
    assert 150 < iv.end_deg - iv.start_deg < 270 and iv.start_deg < 180 < iv.end_deg
    assert iv.stroke > 4.0
    # the same path sampled from 180 degrees: the interval wraps and is the same one
    th2 = th + np.pi
    iv2 = longest_interval_within(th2, hoeken(th2), 0.01, periodic=True)
    assert iv2.wrapped and iv2.end_index < iv2.start_index
    assert iv2.end - iv2.start == pytest.approx(iv.end - iv.start, abs=1e-9)
    assert iv2.start == pytest.approx(iv.start + 2 * np.pi, abs=1e-9)
    assert iv2.width == pytest.approx(iv.width, rel=1e-9)
    # without wrap-around the shifted samples only see half of the straight part
    iv3 = longest_interval_within(th2, hoeken(th2), 0.01, periodic=False)
    assert iv3.end - iv3.start < iv.end - iv.start


def test_longest_interval_edge_cases():
    th = np.linspace(0, 1, 50)
    line = np.c_[th, 2 * th]
    iv = longest_interval_within(th, line, 0.0)
    assert (iv.start_index, iv.end_index, iv.count) == (0, 49, 50) and iv.width <= 1e-12
    full = longest_interval_within(np.arange(8) * np.pi / 4, np.c_[np.cos(np.arange(8)), np.zeros(8)],
                                   1e-9, periodic=True)
    assert full.count == 8
    # a tolerance smaller than any three-point window: two samples
    t = np.arange(20) * 2 * np.pi / 20
    circ = np.c_[np.cos(t), np.sin(t)]
    iv = longest_interval_within(t, circ, 1e-6, periodic=True)
    assert iv.count == 2 and iv.start_index == 0 and iv.width == 0.0
    for kw, match in [(dict(tolerance=-1.0), "tolerance"), (dict(tolerance=float("nan")), "tolerance")]:
        with pytest.raises(ValueError, match=match):
            longest_interval_within(t, circ, **kw)
    with pytest.raises(ValueError, match="strictly increasing"):
        longest_interval_within(t[::-1], circ, 0.1)
    with pytest.raises(ValueError, match="one turn"):
        longest_interval_within(np.linspace(0, 2 * np.pi, 20), circ, 0.1, periodic=True)
    with pytest.raises(ValueError, match="match xy"):
        longest_interval_within(t[:5], circ, 0.1)

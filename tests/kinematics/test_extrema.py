"""The vectorised extrema against a plain per-sample reference loop (the definition, written
out), on random data and on degenerate data: nan runs, plateaus, the ends of the interval."""
import math

import numpy as np
import pytest

from cadgen.kinematics.extrema import Extremum, extrema


def reference_extrema(theta, v):
    """The definition, one sample at a time."""
    out = []
    for i in range(1, len(v) - 1):
        if not (math.isfinite(v[i - 1]) and math.isfinite(v[i]) and math.isfinite(v[i + 1])):
            continue
        eps = 1e-9 * max(abs(v[i]), 1e-300)
        is_max = v[i] > v[i - 1] + eps and v[i] >= v[i + 1] + eps
        is_min = v[i] < v[i - 1] - eps and v[i] <= v[i + 1] - eps
        if not (is_max or is_min):
            continue
        den = v[i - 1] - 2 * v[i] + v[i + 1]
        off = 0.5 * (v[i - 1] - v[i + 1]) / den if den != 0 else 0.0
        h = theta[i + 1] - theta[i]
        out.append(("max" if is_max else "min", theta[i] + off * h,
                    v[i] - 0.25 * (v[i - 1] - v[i + 1]) * off))
    return out


def same(theta, v):
    got = [(e.kind, e.theta, e.value) for e in extrema(np.array(theta), np.array(v))]
    ref = reference_extrema([float(t) for t in theta], [float(x) for x in v])
    assert got == ref          # bit for bit, in sample order
    return got


RNG = np.random.default_rng(11)


@pytest.mark.parametrize("seed", range(20))
def test_random_data_match_the_reference(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 400))
    th = np.sort(rng.uniform(-3, 3, n))
    v = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
    if seed % 3 == 0:
        v = np.round(v, 1)                       # many ties
    if seed % 4 == 1:
        v[rng.integers(0, n, n // 5)] = np.nan   # scattered nan
    same(th, v)


def test_smooth_signal_refined_by_the_parabola():
    th = np.linspace(0.0, 2 * math.pi, 1001)
    got = same(th, np.cos(3 * th))
    kinds = [k for k, _, _ in got]
    assert kinds == ["min", "max", "min", "max", "min"]
    for (k, t, val), j in zip(got, range(1, 6)):
        assert abs(val - (1.0 if k == "max" else -1.0)) < 1e-8      # O(h^4) refinement
        assert abs(t - j * math.pi / 3) < 1e-6                       # cos 3t peaks at j pi / 3


def test_degenerate_data():
    th = np.linspace(0.0, 1.0, 12)
    # a constant (and its rounding ripples) has no extremum
    assert same(th, np.full(12, 7.0)) == []
    assert same(th, 7.0 + 1e-15 * RNG.normal(size=12)) == []
    # plateaus: a flat top or a flat bottom of equal samples is no extremum
    assert same(th, [0, 1, 2, 3, 3, 3, 2, 1, 1, 1, 2, 3]) == []
    # a one-sided plateau: above the left neighbour, equal to the right one -> not a max
    assert same(th[:5], [0, 2, 2, 1, 0]) == []
    # nan runs hide the neighbours of a peak; inf is not finite either
    got = same(th, [0, 1, 5, 1, np.nan, np.nan, np.nan, 0, 4, 0, np.nan, 3.0])
    assert [(k, t) for k, t, _ in got] == [("max", th[2]), ("max", th[8])]
    assert same(th, np.full(12, np.nan)) == []
    assert same(th[:5], [0, np.inf, 0, -np.inf, 0]) == []
    # the ends of the interval are never extrema, however large or small
    got = same(th[:4], [9, 0, 1, 9])
    assert [k for k, _, _ in got] == ["min"] and th[0] < got[0][1] < th[2]
    assert same(th[:2], [0, 5]) == [] and same(th[:1], [1]) == [] and same([], []) == []
    # a zero-curvature parabola (den == 0) cannot pass the test: only strict peaks are kept
    assert same(th[:3], [0, 5, 0]) == [("max", th[1], 5.0)]


def test_result_type():
    (e,) = extrema(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 0.0]))
    assert e == Extremum(kind="max", theta=1.0, value=1.0)
    assert isinstance(e.theta, float) and isinstance(e.value, float)

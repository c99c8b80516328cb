"""The shared synthesis kernels against truths computed another way."""
from __future__ import annotations

import math

import numpy as np

from cadgen.kinematics import FourBar
from cadgen.synthesis.kernels import compact_angles, grashof_terms, interior_0pi


def test_compact_angles_is_the_complement_of_the_largest_gap():
    rng = np.random.default_rng(3)
    for _ in range(50):
        th = rng.uniform(-10.0, 10.0, rng.integers(2, 8))
        out = compact_angles(th)
        # the same angles, one turn apart at most
        assert np.allclose(np.exp(1j * out), np.exp(1j * th), atol=1e-12)
        # the interval they fill is one turn less the largest gap between neighbours on the circle
        s = np.sort(np.mod(th, 2 * math.pi))
        gaps = np.diff(np.r_[s, s[0] + 2 * math.pi])
        assert math.isclose(np.ptp(out), 2 * math.pi - gaps.max(), abs_tol=1e-12)


def test_interior_multiples_of_pi_lie_in_the_window():
    rng = np.random.default_rng(5)
    t0 = rng.uniform(-7.0, 7.0, 200)
    t1 = t0 + rng.uniform(0.01, 6.0, 200)
    theta = np.stack([t0, 0.5 * (t0 + t1), t1], axis=1)
    out = interior_0pi(theta)
    for k in range(len(t0)):
        # brute force: every multiple of pi inside [t0, t1], split by parity of the multiple
        inside = [n * math.pi for n in range(-5, 6) if t0[k] <= n * math.pi <= t1[k]]
        for col, parity in ((0, 0), (1, 1)):
            want = [x for x in inside if round(x / math.pi) % 2 == parity]
            if want:
                assert math.isclose(out[k, col], want[0], abs_tol=1e-12)
            else:
                assert out[k, col] == t0[k]


def test_grashof_terms_all_positive_means_the_crank_turns():
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(300):
        b, c, d = rng.uniform(0.3, 6.0, 3)
        T = grashof_terms(1.0, b, c, d)
        if min(T) > 1e-6:
            seen += 1
            fb = FourBar(ground=d, crank=1.0, coupler=b, walker=c, branch=1)
            assert fb.crank_ranges() == [(0.0, 2 * math.pi)]
    assert seen > 20

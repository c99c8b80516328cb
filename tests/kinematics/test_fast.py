"""The numba bulk kernel against the one closed form, cadgen.kinematics.loop.solve_loop (which
FourBar.motion, synthesis and sweeps use), on random linkages of both branches."""
import math

import numpy as np
import pytest

from cadgen.kinematics import FourBar
from cadgen.kinematics.fast import COLUMNS, fourbar_arrays
from cadgen.kinematics.loop import solve_loop


def _random_fourbars(rng, n):
    out = []
    while len(out) < n:
        a, b, c, d = rng.uniform(0.3, 6.0, 4)
        for branch in ("open", "crossed"):
            out.append(FourBar(ground=d, crank=a, coupler=b, walker=c, branch=branch,
                               tracer=tuple(rng.uniform(-5, 5, 2))))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_kernel_equals_solve_loop_on_random_linkages(seed):
    rng = np.random.default_rng(100 + seed)
    checked = 0
    for fb in _random_fourbars(rng, 8):
        th = np.concatenate([rng.uniform(-2 * math.pi, 2 * math.pi, 400), [0.0, math.pi]])
        a, b, c, d = fb.lengths
        sol = solve_loop(a, b, c, d, th, fb.sigma, order=2)
        tr = sol.coupler().point(complex(*fb.tracer), order=2)
        f = fourbar_arrays(fb, th)
        # the same assembly set (away from the rounding band at the assembly limits)
        L = np.abs(sol.A - d)
        clear = (L > abs(b - c) + 1e-9) & (L < b + c - 1e-9)
        assert np.array_equal(np.isnan(f["Ax"])[clear], ~sol.ok[clear])
        # regular poses with a transmission angle away from a toggle: everything agrees
        with np.errstate(invalid="ignore"):
            ok = sol.regular & clear & (np.abs(np.sin(np.angle(sol.z4 / sol.z3))) > 1e-3)
        checked += int(ok.sum())
        scale = max(a, b, c, d) + float(np.hypot(*fb.tracer))
        pairs = [("A", sol.A, 1), ("B", sol.B, 1), ("P", tr.position, 1), ("vP", tr.velocity, 2),
                 ("aP", tr.acceleration, 3)]
        for name, ref, k in pairs:
            got = f[name + "x"] + 1j * f[name + "y"]
            err = np.abs(got[ok] - ref[ok]) / (scale * (1 + np.abs(ref[ok])))
            assert err.max(initial=0) < 1e-9, name
        for name, ref in (("omega3", sol.omega3), ("omega4", sol.omega4), ("alpha3", sol.alpha3),
                          ("alpha4", sol.alpha4)):
            err = np.abs(f[name][ok] - ref[ok]) / (1 + np.abs(ref[ok]))
            assert err.max(initial=0) < 1e-9, name
    assert checked > 1000          # the random linkages do assemble on much of their turn


def test_column_subsets_are_the_same_numbers():
    """Each column set is its own compiled specialisation: equal up to rounding (fused
    multiply-adds may differ), the same nan set."""
    fb = FourBar(ground=4.5, crank=2.0, coupler=3.0, walker=2.5, branch="crossed", tracer=(1.5, -0.8))
    th = np.linspace(-math.pi, math.pi, 1001)
    full = fourbar_arrays(fb, th)
    some = fourbar_arrays(fb, th, columns=("vPy", "Px", "alpha4"))
    assert list(some) == ["vPy", "Px", "alpha4"]
    for k, col in some.items():
        assert col.flags.c_contiguous
        np.testing.assert_allclose(col, full[k], rtol=1e-12, atol=1e-12)
    assert set(full) == set(COLUMNS)
    with pytest.raises(ValueError, match="unknown columns"):
        fourbar_arrays(fb, th, columns=("Qx",))
    with pytest.raises(ValueError, match="repeat"):
        fourbar_arrays(fb, th, columns=("Px", "Px"))

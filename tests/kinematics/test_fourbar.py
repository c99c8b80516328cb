"""Four-bar solver against truths computed another way: loop closure, finite differences,
the cosine law, closed-form limit positions, Barker's table."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cadgen.kinematics import FourBar
from cadgen.kinematics.fourbar import branch_sign

lengths = st.floats(min_value=0.3, max_value=10.0, allow_nan=False)


def hoeken(**kw):
    return FourBar(ground=2.0, crank=1.0, coupler=2.5, walker=2.5, branch="open", tracer=(5.0, 0.0), **kw)


@settings(max_examples=200, deadline=None)
@given(a=lengths, b=lengths, c=lengths, d=lengths, branch=st.sampled_from(["open", "crossed"]),
       th=st.floats(0, 2 * math.pi))
def test_loop_closure_and_branch(a, b, c, d, branch, th):
    fb = FourBar(ground=d, crank=a, coupler=b, walker=c, branch=branch)
    A, B, ok = fb.positions(np.array([th]))
    L = abs(A[0] - d)
    assemblable = abs(b - c) + 1e-9 < L < b + c - 1e-9
    if not assemblable:
        if not (abs(b - c) - 1e-6 < L < b + c + 1e-6):
            assert not ok[0]
        return
    assert ok[0]
    assert abs(abs(A[0]) - a) < 1e-9 * max(a, 1)
    assert abs(abs(B[0] - A[0]) - b) < 1e-9 * max(a, b, c, d)
    assert abs(abs(B[0] - d) - c) < 1e-9 * max(a, b, c, d)
    g = d - A[0]
    cr = (np.conj(g) * (B[0] - A[0])).imag
    assert np.sign(cr) == branch_sign(branch)


def _fd(f, t, h):
    return (f(t + h) - f(t - h)) / (2 * h), (f(t + h) - 2 * f(t) + f(t - h)) / h**2


@pytest.mark.parametrize("branch", ["open", "crossed"])
@pytest.mark.parametrize("tracer", [(5.0, 0.0), (1.2, -0.7), (-0.5, 2.0)])
def test_derivatives_against_finite_differences(branch, tracer):
    fb = FourBar(ground=2.0, crank=1.0, coupler=2.5, walker=2.5, branch=branch, tracer=tracer)
    th = np.linspace(0.3, 5.9, 13)
    m = fb.motion(th)
    pos = lambda t: fb.motion(t).tracer.position  # noqa: E731
    h = 1e-4
    v_fd, a_fd = _fd(pos, th, h)
    np.testing.assert_allclose(m.tracer.velocity, v_fd, atol=1e-6)
    np.testing.assert_allclose(m.tracer.acceleration, a_fd, atol=1e-4)
    hj = 2e-3
    j_fd = (pos(th + 2 * hj) - 2 * pos(th + hj) + 2 * pos(th - hj) - pos(th - 2 * hj)) / (2 * hj**3)
    np.testing.assert_allclose(m.tracer.jerk, j_fd, atol=1e-4 * max(1, np.abs(m.tracer.jerk).max()))
    # angular quantities from the angle arrays
    ang3 = lambda t: np.unwrap(fb.motion(t).theta3)  # noqa: E731
    w3_fd = (ang3(th + h) - ang3(th - h)) / (2 * h)
    np.testing.assert_allclose(m.omega3, w3_fd, atol=1e-6)
    w4 = lambda t: fb.motion(t).omega4  # noqa: E731
    np.testing.assert_allclose(m.alpha4, (w4(th + h) - w4(th - h)) / (2 * h), atol=1e-5)


def test_curvature_against_path_fit():
    fb = hoeken()
    th = np.array([math.pi])
    m = fb.motion(th)
    # circle through three close path points
    pts = fb.tracer_path(np.array([math.pi - 1e-3, math.pi, math.pi + 1e-3]))
    z1, z2, z3 = pts
    w = (z3 - z1) / (z2 - z1)
    c = (z2 - z1) * (w - abs(w) ** 2) / (2j * w.imag) + z1
    assert abs(c - m.tracer.curvature_center[0]) < 1e-3 * abs(c)


def test_hoeken_facts():
    fb = FourBar(ground=2.0, crank=1.0, coupler=2.5, walker=2.5, branch="open", tracer=(5.0, 0.0))
    m = fb.motion(np.array([math.pi]))
    assert abs(m.tracer.position[0] - (2 + 4j)) < 1e-12
    th = np.linspace(math.pi / 2, 3 * math.pi / 2, 20001)
    p = fb.tracer_path(th)
    assert p.real.max() - p.real.min() == pytest.approx(4.0, abs=1e-9)
    assert abs(1 / m.tracer.curvature[0]) == pytest.approx(32.0, rel=1e-9)
    assert abs(m.tracer.curvature_center[0] - (2 + 36j)) < 1e-9


def test_transmission_angle_cosine_law_and_extrema():
    fb = FourBar(ground=4.0, crank=1.5, coupler=3.0, walker=3.5, branch="crossed")
    th = np.linspace(0, 2 * math.pi, 3601)
    m = fb.motion(th)
    a, b, c, d = fb.lengths
    cm = (b * b + c * c - a * a - d * d + 2 * a * d * np.cos(th)) / (2 * b * c)
    np.testing.assert_allclose(m.transmission_angle, np.arccos(cm), atol=1e-12)
    # the angle between coupler and walker lines
    ang = np.abs(np.angle((m.B - m.A) / (m.B - 4.0)))
    np.testing.assert_allclose(np.minimum(ang, math.pi - ang),
                               np.minimum(m.transmission_angle, math.pi - m.transmission_angle), atol=1e-9)
    ex = fb.transmission_extrema(0.5, 2.0)
    sub = np.linspace(0.5, 2.0, 20001)
    mu = fb.transmission_angle(sub)
    assert ex["min"] == pytest.approx(mu.min(), abs=1e-9)
    assert ex["max"] == pytest.approx(mu.max(), abs=1e-9)


@pytest.mark.parametrize("abcd,signs,name", [
    ((1, 2.5, 2.5, 2), "+++", "crank-rocker"),
    ((3, 4, 3.5, 1), "--+", "double-crank"),
    ((3, 1, 3.5, 4), "-+-", "double-rocker (Grashof)"),
    ((3, 4, 1, 3.5), "+--", "rocker-crank"),
    ((2, 3, 2.5, 4.5), "++-", "triple-rocker (longest ground)"),
    ((5, 3, 2.5, 3.5), "---", "triple-rocker (longest crank)"),
    ((2.5, 5, 3, 3.5), "+-+", "triple-rocker (longest coupler)"),
    ((2.5, 3, 5, 3.5), "-++", "triple-rocker (longest walker)"),
])
def test_barker_classes(abcd, signs, name):
    a, b, c, d = abcd
    fb = FourBar(ground=d, crank=a, coupler=b, walker=c)
    cl = fb.classification()
    assert (cl.signs, cl.name) == (signs, name)
    s, l = min(abcd), max(abcd)
    assert cl.grashof == (s + l <= sum(abcd) - s - l)
    # Grashof input crank turns fully exactly for the +++ and --+ classes
    assert (fb.crank_ranges() == [(0.0, 2 * math.pi)]) == (signs in ("+++", "--+"))


def test_change_point_detected():
    fb = FourBar(ground=32.0, crank=24.0, coupler=12.0, walker=4.0)
    cl = fb.classification()
    assert cl.change_point and cl.name == "change-point"
    ev = [e for e in fb.events() if e.kind == "change_point"]
    assert ev and ev[0].crank == 0.0
    with pytest.raises(ValueError, match="change point at crank 0.000"):
        fb.check_interval(-0.5, 0.5)
    fb.check_interval(0.0, 0.5)   # the change point at an end of the interval is allowed


def test_crank_range_of_non_grashof_against_sampling():
    fb = FourBar(ground=4.5, crank=2.0, coupler=3.0, walker=2.5)
    ranges = fb.crank_ranges()
    th = np.linspace(-math.pi, math.pi, 200001)
    _, _, ok = fb.positions(th)
    inside = np.zeros_like(ok)
    for lo, hi in ranges:
        w = np.mod(th - lo, 2 * math.pi) <= hi - lo
        inside |= w
    # away from the toggles the analytic range and the assembly mask agree
    edges = np.array([x for r in ranges for x in r])
    far = np.min(np.abs(np.angle(np.exp(1j * (th[:, None] - edges[None, :])))), axis=1) > 1e-4
    assert np.array_equal(ok[far], inside[far])
    # motion across a toggle is refused and names the angle
    lo, hi = ranges[0]
    with pytest.raises(ValueError, match="cannot be assembled"):
        fb.check_interval(lo - 0.1, hi)


def test_limit_positions_closed_form():
    fb = hoeken()
    lp = fb.limit_positions()
    a, b, c, d = fb.lengths
    for key, ell in (("extended_deg", a + b), ("folded_deg", b - a)):
        th = math.radians(lp[key])
        A, B, ok = fb.positions(np.array([th]))
        assert abs(abs(B[0]) - ell) < 1e-9
        # walker at rest there
        assert abs(fb.motion(np.array([th])).omega4[0]) < 1e-9
    assert lp["time_ratio"] == pytest.approx(max(lp["forward_deg"], lp["return_deg"]) /
                                             min(lp["forward_deg"], lp["return_deg"]))
    # walker angle extrema found by sampling coincide with the limit positions
    th = np.linspace(0, 2 * math.pi, 720001)
    t4 = np.unwrap(fb.motion(th).theta4)
    assert math.degrees(th[np.argmax(t4)]) == pytest.approx(lp["extended_deg"], abs=1e-3) or \
        math.degrees(th[np.argmin(t4)]) == pytest.approx(lp["extended_deg"], abs=1e-3)


def test_toggle_is_masked_not_garbage():
    fb = FourBar(ground=4.5, crank=2.0, coupler=3.0, walker=2.5)
    lo, hi = fb.crank_ranges()[0]
    m = fb.motion(np.array([lo, 0.5 * (lo + hi), hi + 0.2]))
    assert list(m.ok) == [True, True, False]
    assert not m.regular[0] and np.isnan(m.omega3[0])
    assert np.isnan(m.B[2])


def test_bad_lengths():
    with pytest.raises(ValueError, match="crank: must be > 0, got -3"):
        FourBar(ground=1, crank=-3, coupler=1, walker=1)
    with pytest.raises(ValueError, match="branch must be"):
        FourBar(ground=1, crank=1, coupler=1, walker=1, branch="sideways")


def test_fused_kernel_matches_reference_route():
    from cadgen.kinematics.fast import fourbar_arrays
    for branch in ("open", "crossed"):
        fb = FourBar(ground=4.5, crank=2.0, coupler=3.0, walker=2.5, branch=branch, tracer=(1.5, -0.8))
        th = np.linspace(-math.pi, math.pi, 2001)
        ref = fb.motion(th)
        f = fourbar_arrays(fb, th)
        ok = ref.regular
        assert np.array_equal(np.isnan(f["Ax"]), ~ref.ok)        # same assembly mask
        np.testing.assert_allclose((f["Px"] + 1j * f["Py"])[ok], ref.tracer.position[ok], atol=1e-12)
        np.testing.assert_allclose((f["vPx"] + 1j * f["vPy"])[ok], ref.tracer.velocity[ok], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose((f["aPx"] + 1j * f["aPy"])[ok], ref.tracer.acceleration[ok], rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(f["alpha4"][ok], ref.alpha4[ok], rtol=1e-8, atol=1e-8)

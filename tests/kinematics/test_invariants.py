"""Instantaneous invariants against independent routes: pole lines, two-pivot Euler-Savary with
Bobillier's pole tangent, path curvature, stationary curvature of the pivot joints, Ball's point
from the jerk, and the Cardan pitch circle."""
import math

import numpy as np
import pytest

from cadgen.kinematics import CardanPair, FourBar
from cadgen.kinematics.invariants import fourbar_poles, instant_geometry
from cadgen.planar import cross

RNG = np.random.default_rng(7)


def random_linkages(n=12):
    out = []
    while len(out) < n:
        a, b, c, d = RNG.uniform(0.5, 5.0, 4)
        fb = FourBar(ground=d, crank=a, coupler=b, walker=c, branch=str(RNG.choice(["open", "crossed"])),
                     tracer=tuple(RNG.uniform(-4, 4, 2)))
        th = RNG.uniform(0, 2 * math.pi, 40)
        m = fb.motion(th)
        keep = m.regular & (np.abs(np.sin(m.transmission_angle)) > 0.2)
        if keep.sum() >= 5:
            out.append((fb, th[keep][:5]))
    return out


@pytest.mark.parametrize("fb,th", random_linkages())
def test_pole_from_lines_and_acceleration_field(fb, th):
    m = fb.motion(th)
    g = instant_geometry(m.coupler)
    P, Q = fourbar_poles(m.A, m.B, fb.ground)
    assert np.all(np.abs(g.P - P) <= 1e-7 * (1 + np.abs(P)))
    # the plane point at P is at rest
    assert np.all(np.abs(m.coupler.point_at(g.P).velocity) < 1e-8 * (1 + np.abs(g.P)))
    # inflection circle = points with cross(v, a) = 0: sample it
    for k in range(len(th)):
        for phi in np.linspace(0.3, 6.0, 7):
            X = g.inflection_center[k] + 0.5 * g.d_w[k] * np.exp(1j * phi)
            pm = m.coupler.point_at(np.array([X]) + 0 * g.P)
            c = cross(pm.velocity[k], pm.acceleration[k])
            assert abs(c) <= 1e-7 * abs(pm.velocity[k]) * abs(pm.acceleration[k]) + 1e-12
    # tangential circle: tangential acceleration 0; acceleration pole: a = 0
    pj = m.coupler.point_at(g.J)
    assert np.all(np.abs(pj.acceleration) < 1e-7 * (1 + np.abs(g.a_P)))
    X = g.tangential_center + 0.5 * g.d_t * np.exp(1j * 1.1)
    pm = m.coupler.point_at(X)
    assert np.all(np.abs((np.conj(pm.velocity) * pm.acceleration).real) < 1e-7 * (np.abs(pm.velocity) * np.abs(pm.acceleration) + 1))
    np.testing.assert_allclose(g.d_t / g.d_w, 1 / np.tan(g.delta), rtol=1e-9)


@pytest.mark.parametrize("fb,th", random_linkages())
def test_bobillier_and_two_pivot_euler_savary(fb, th):
    """Construct t by Bobillier from the relative pole, then d_w by Euler-Savary from the crank
    pair (A about A0) and check against the acceleration-field inflection circle; the walker
    pair (B about B0) then gives the same d_w."""
    m = fb.motion(th)
    g = instant_geometry(m.coupler)
    P, Q = fourbar_poles(m.A, m.B, fb.ground)
    for k in range(len(th)):
        if not np.isfinite(Q[k]):
            continue
        ang_QB = np.angle((m.B[k] - P[k]) / (Q[k] - P[k]))      # angle from PQ to PB
        # Bobillier: the angle from PA to t equals the angle from PQ to PB (same sense)
        t_dir = (m.A[k] - P[k]) / abs(m.A[k] - P[k]) * np.exp(1j * ang_QB)
        # the pole tangent is a line: compare up to sign
        assert abs(cross(t_dir, g.t[k])) < 1e-7
        for X, X0 in ((m.A[k], 0j), (m.B[k], complex(fb.ground, 0))):
            psi = np.angle((X - P[k]) / g.t[k])
            r = abs(X - P[k])
            r0 = np.real((X0 - P[k]) / g.t[k] / np.exp(1j * psi))
            if abs(r0) < 1e-9 or abs(np.sin(psi)) < 1e-3:
                continue
            d_w = 1 / ((1 / r - 1 / r0) * np.sin(psi))
            assert d_w == pytest.approx(g.d_w[k], rel=1e-6)
        # Euler-Savary curvature centre of the tracer = centre from the path's v and a
        np.testing.assert_allclose(g.curvature_center(m.tracer.position)[k], m.tracer.curvature_center[k],
                                   rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("fb,th", random_linkages(6))
def test_inverse_euler_savary_roundtrip(fb, th):
    m = fb.motion(th)
    g = instant_geometry(m.coupler)
    X0 = g.curvature_center(m.tracer.position)
    np.testing.assert_allclose(g.point_for_center(X0), m.tracer.position, rtol=1e-7, atol=1e-7)
    # pivots: A's centre is A0
    np.testing.assert_allclose(g.point_for_center(0 * m.A), m.A, atol=1e-6)


@pytest.mark.parametrize("fb,th", random_linkages(8))
def test_cubic_of_stationary_curvature_and_ball_point(fb, th):
    m = fb.motion(th)
    g = instant_geometry(m.coupler)
    for k in range(len(th)):
        if min(abs(g.P[k]), abs(g.P[k] - fb.ground)) < 1e-6:
            continue
        # A and B (circling points: their paths are circles) lie on the cubic
        for X in (m.A[k], m.B[k]):
            psi = np.angle((X - g.P[k]) / g.t[k])
            r = abs(X - g.P[k])
            gk = g[k]
            assert gk.circling_radius(psi)[0] == pytest.approx(r, rel=1e-6)
        # Ball's point: on the inflection circle, with stationary curvature (cross(v, j) = 0)
        U = g.U[k]
        assert abs(abs(U - g.inflection_center[k]) - g.d_w[k] / 2) < 1e-7 * g.d_w[k]
        pu = m.coupler.point_at(np.full(len(th), U))
        v, a, j = pu.velocity[k], pu.acceleration[k], pu.jerk[k]
        assert abs(cross(v, a)) < 1e-7 * abs(v) * abs(a) + 1e-12
        assert abs(cross(v, j)) < 1e-6 * abs(v) * abs(j) + 1e-12


def test_ball_point_path_is_straight_to_fourth_order():
    fb = FourBar(ground=2.0, crank=1.0, coupler=2.5, walker=2.5, branch="open", tracer=(5.0, 0.0))
    th0 = 2.4
    g = instant_geometry(fb.motion(np.array([th0])).coupler)
    U = g.U[0]
    m0 = fb.motion(np.array([th0]))
    local = (U - m0.A[0]) / np.exp(1j * m0.theta3[0])
    dev = []
    for h in (0.02, 0.01):
        p = fb.tracer_path(np.array([th0 - h, th0, th0 + h]), tracer=(local.real, local.imag))
        t = (p[2] - p[0]) / abs(p[2] - p[0])
        dev.append(abs(cross(t, p[1] - p[0])))
    # a generic point deviates like h^2, a flat point like h^3, Ball's point like h^4 or better
    assert dev[0] / dev[1] > 2**3.8


def test_cardan_inflection_circle_is_the_pitch_circle():
    for R in (48.0, 10.0):
        cp = CardanPair(ring_radius=R, tracer=(R / 2, 0.0))
        th = np.linspace(0, 2 * math.pi, 73)
        m = cp.motion(th)
        g = instant_geometry(m.planet)
        np.testing.assert_allclose(g.d_w, R / 2 * 2, rtol=1e-12)     # diameter 2r = R
        np.testing.assert_allclose(g.inflection_center, m.A, atol=1e-12 * R)
        # the pole is the contact point on the ring
        np.testing.assert_allclose(g.P, R * np.exp(1j * th), atol=1e-12 * R)
        # 1/d_w = 1/r - 1/R with r = R/2 (Euler-Savary for the fixed centrode)
        assert 1 / g.d_w[0] == pytest.approx(1 / (R / 2) - 1 / R)
        # no angular acceleration: the tangential circle is a line, delta = 0
        assert np.all(np.isnan(g.d_t)) and np.allclose(g.delta, 0)


@pytest.mark.parametrize("fb,th", random_linkages(6))
def test_centring_curve_passes_through_the_fixed_pivots(fb, th):
    m = fb.motion(th)
    g = instant_geometry(m.coupler)
    for k in range(len(th)):
        if min(abs(g.P[k]), abs(g.P[k] - fb.ground)) < 1e-6:
            continue
        gk = g[k]
        for X, X0 in ((m.A[k], 0j), (m.B[k], complex(fb.ground, 0.0))):
            # the circling point X and its centre X0 share the pole ray; the conjugate curve
            # maps r(psi) to r0(psi) by Euler-Savary, which must land on the pivot
            psi = np.angle((X - g.P[k]) / g.t[k])
            r = gk.circling_radius(psi)[0]
            r0 = 1 / (1 / r - 1 / (g.d_w[k] * np.sin(psi)))
            assert abs(gk.from_polar(psi, r0)[0] - X0) < 1e-6 * (1 + abs(X0 - g.P[k]))
        pts = gk.centering_points(0, 2001)
        assert np.isfinite(pts).sum() > 100

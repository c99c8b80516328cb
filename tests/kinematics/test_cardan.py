"""Cardan pair: straight diameters for pitch-circle points, ellipses otherwise (checked against
the ellipse equation), derivatives against finite differences."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from cadgen.kinematics import CardanPair
from cadgen.planar import cross


@settings(max_examples=50, deadline=None)
@given(R=st.floats(5, 500), phi=st.floats(0, 2 * math.pi))
def test_pitch_circle_points_move_on_straight_diameters(R, phi):
    r = R / 2
    cp = CardanPair(ring_radius=R, tracer=(r * math.cos(phi), r * math.sin(phi)))
    th = np.append(np.linspace(0, 2 * math.pi, 721), [phi / 2, phi / 2 + math.pi])
    p = cp.motion(th).tracer.position
    d = np.exp(1j * phi / 2)                       # the diameter's direction
    assert np.max(np.abs(cross(d, p))) < 1e-9 * R  # every point on the line through O
    assert np.max(np.abs(p)) == pytest.approx(R, rel=1e-12)   # stroke = the ring's diameter


@pytest.mark.parametrize("xy", [(10.0, 0.0), (30.0, 5.0), (0.0, 3.0), (-40.0, -20.0)])
def test_other_points_trace_the_ellipse(xy):
    R = 48.0
    cp = CardanPair(ring_radius=R, tracer=xy)
    el = cp.ellipse()
    e = math.hypot(*xy)
    assert el["semi_major"] == pytest.approx(R / 2 + e) and el["semi_minor"] == pytest.approx(abs(R / 2 - e))
    p = cp.tracer_path(np.linspace(0, 2 * math.pi, 1001))
    q = p * np.exp(-1j * el["major_angle"])
    val = (q.real / el["semi_major"]) ** 2 + (q.imag / el["semi_minor"]) ** 2
    np.testing.assert_allclose(val, 1.0, atol=1e-12)


def test_derivatives_and_vertex_curvature():
    cp = CardanPair(ring_radius=48.0, tracer=(12.0, 0.0))
    th = np.linspace(0.1, 6.0, 11)
    m = cp.motion(th)
    f = cp.tracer_path
    h = 1e-4
    np.testing.assert_allclose(m.tracer.velocity, (f(th + h) - f(th - h)) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(m.tracer.acceleration, (f(th + h) - 2 * f(th) + f(th - h)) / h**2, atol=1e-4)
    # vertex curvature radii b^2/a (major vertex, theta = 0) and a^2/b (minor vertex, theta = 90)
    a, b = 36.0, 12.0
    mv = cp.motion(np.array([0.0, math.pi / 2]))
    rho = 1 / np.abs(mv.tracer.curvature)
    assert rho[0] == pytest.approx(b * b / a) and rho[1] == pytest.approx(a * a / b)


def test_bad_radius():
    with pytest.raises(ValueError, match="ring_radius: must be > 0"):
        CardanPair(ring_radius=0.0)

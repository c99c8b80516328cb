"""Built gear solids checked against cadgen.standards.involute (ring 48 / planet 24, module 2)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from build123d import Compound, Location, Plane, Vector, section

from cadgen.standards import gear_pair as gp
from cadgen.standards import involute as iv
from cadgen.hardware.parts.gears import (PlanetGearSpec, RingGearSpec, gear_specs_from_pair,
                                make_planet_gear, make_ring_gear)

M, ZR, FW, J = 2.0, 48, 4.0, 0.1
TOL = 0.005  # mm


@pytest.fixture(scope="module")
def pair():
    return gp.GearPairSpec(module=M, z_ring=ZR, backlash=J)


@pytest.fixture(scope="module")
def specs(pair):
    return gear_specs_from_pair(pair, face_width=FW, bore_diameter=10.0)


@pytest.fixture(scope="module")
def planet(specs):
    return make_planet_gear(specs[1])


@pytest.fixture(scope="module")
def ring(specs):
    return make_ring_gear(specs[0])


def _mid_face(part):
    faces = section(part, Plane.XY.offset(FW / 2)).faces()
    assert len(faces) == 1
    return faces[0]


@pytest.fixture(scope="module")
def planet_face(planet):
    return _mid_face(planet)


@pytest.fixture(scope="module")
def ring_face(ring):
    return _mid_face(ring)


def _samples(edges, n=60):
    pts = [np.array([[v.X, v.Y] for v in e.positions(np.linspace(0, 1, n))]) for e in edges]
    return np.concatenate(pts)


def _pitch_crossings(edges, r_p):
    """Polar angles (rad, sorted, in [0, 2pi)) where the section boundary crosses radius r_p."""
    out = []
    for e in edges:
        def f(u):
            p = e.position_at(u)
            return math.hypot(p.X, p.Y) - r_p
        us = np.linspace(0, 1, 9)
        fs = [f(u) for u in us]
        for a, b, fa, fb in zip(us[:-1], us[1:], fs[:-1], fs[1:]):
            if fa == 0:
                fb = fa  # counted by the neighbouring interval's start
            if fa * fb < 0:
                u = brentq(f, a, b, xtol=1e-12)
                p = e.position_at(u)
                out.append(math.atan2(p.Y, p.X) % (2 * math.pi))
    return np.sort(np.array(out))


def _lobe_deviation(pts, g: iv.ToothGeometry):
    """Distance-like flank error (mm): r * (|angle from the nearest lobe centre| - half angle)."""
    r = np.hypot(pts[:, 0], pts[:, 1])
    lo, hi = g.flank_radii
    keep = (r > lo + 1e-3) & (r < hi - 1e-3)
    r, p = r[keep], pts[keep]
    a = np.arctan2(p[:, 1], p[:, 0])
    d = (a + g.angular_pitch / 2) % g.angular_pitch - g.angular_pitch / 2
    return r * (np.abs(d) - g.lobe_half_angle(r)), keep.sum()


# --------------------------------------------------------------------------- basics


def test_solids_valid(planet, ring, specs):
    ring_spec, planet_spec = specs
    for part in (planet, ring):
        assert part.is_valid and part.volume > 0 and len(part.solids()) == 1
    bb = planet.bounding_box()
    assert bb.min.Z == pytest.approx(0, abs=1e-6) and bb.max.Z == pytest.approx(FW, abs=1e-6)
    assert bb.max.X == pytest.approx(planet_spec.tooth.tip_radius, abs=1e-6)  # tooth 0 on +x
    rb = ring.bounding_box()
    assert rb.max.X == pytest.approx(ring_spec.flange_outer_diameter / 2, abs=1e-6)
    assert rb.min.Z == pytest.approx(0, abs=1e-6) and rb.max.Z == pytest.approx(FW, abs=1e-6)


def test_ring_volume_accounts_for_flange_and_holes(ring, ring_face, specs):
    rs = specs[0]
    flange = (math.pi * ((rs.flange_outer_diameter / 2) ** 2 - rs.rim_outer_radius ** 2)
              - rs.bolt_count * math.pi * (rs.bolt_hole_diameter / 2) ** 2) * rs.flange_thickness
    assert ring.volume == pytest.approx(ring_face.area * FW + flange, rel=1e-6)
    assert len(ring_face.inner_wires()) == 1


def test_section_flanks_are_involutes(planet_face, ring_face, specs):
    ring_spec, planet_spec = specs
    dev, n = _lobe_deviation(_samples(planet_face.outer_wire().edges()), planet_spec.tooth)
    assert n > 2000 and np.max(np.abs(dev)) < TOL
    dev, n = _lobe_deviation(_samples(ring_face.inner_wires()[0].edges()), ring_spec.tooth)
    assert n > 4000 and np.max(np.abs(dev)) < TOL


def test_planet_tooth_count_thickness_and_radii(planet_face, specs):
    g = specs[1].tooth
    edges = planet_face.outer_wire().edges()
    ang = _pitch_crossings(edges, g.pitch_radius)
    assert len(ang) == 2 * g.teeth
    # each tooth is centred at 2 pi k / z: pair crossings k-th tooth left/right
    p = g.angular_pitch
    d = (ang + p / 2) % p - p / 2
    arcs = np.array(sorted(d))
    right, left = arcs[: g.teeth], arcs[g.teeth:]
    assert np.all(right < 0) and np.all(left > 0)
    s_expected = math.pi * M / 2 - J / 2  # p/2 - thinning
    # symmetric teeth on their centres 2 pi k / z: the flank offsets are +-s/(2 r_p)
    np.testing.assert_allclose(g.pitch_radius * left, s_expected / 2, atol=TOL / 2)
    np.testing.assert_allclose(g.pitch_radius * right, -s_expected / 2, atol=TOL / 2)
    # per tooth: chordal thickness from the two crossings of each tooth
    for k in range(g.teeth):
        sel = np.abs(((ang - k * p + math.pi) % (2 * math.pi)) - math.pi) < p / 2
        a2 = ang[sel]
        assert len(a2) == 2
        half = abs(((a2[1] - a2[0] + math.pi) % (2 * math.pi)) - math.pi) / 2
        assert 2 * g.pitch_radius * half == pytest.approx(s_expected, abs=TOL)
        assert 2 * g.pitch_radius * math.sin(half) == pytest.approx(
            iv.chordal_tooth_thickness_at(g.pitch_radius, M, g.teeth, g.pressure_angle, 0, J / 2), abs=TOL)
    r = np.hypot(*_samples(edges, 30).T)
    assert 2 * r.max() == pytest.approx(2 * g.tip_radius, abs=TOL)
    assert 2 * r.min() == pytest.approx(2 * g.root_radius, abs=TOL)


def test_ring_tooth_count_space_width_and_radii(ring_face, specs):
    g = specs[0].tooth
    edges = ring_face.inner_wires()[0].edges()
    ang = _pitch_crossings(edges, g.pitch_radius)
    assert len(ang) == 2 * g.teeth
    p = g.angular_pitch
    e_expected = math.pi * M / 2 + J / 2
    for k in range(0, g.teeth, 5):
        sel = np.abs(((ang - k * p + math.pi) % (2 * math.pi)) - math.pi) < p / 2
        a2 = ang[sel]
        assert len(a2) == 2
        half = abs(((a2[1] - a2[0] + math.pi) % (2 * math.pi)) - math.pi) / 2
        assert 2 * g.pitch_radius * half == pytest.approx(e_expected, abs=TOL)
    r = np.hypot(*_samples(edges, 30).T)
    assert 2 * r.min() == pytest.approx(2 * g.tip_radius, abs=TOL)
    assert 2 * r.max() == pytest.approx(2 * g.root_radius, abs=TOL)


# --------------------------------------------------------------------------- mesh


def _place(shape, theta, extra=0.0):
    c, rot = gp.planet_pose(theta, module=M, z_ring=ZR)
    return shape.moved(Location((float(c[0]), float(c[1]), 0), (0, 0, 1), math.degrees(float(rot) + extra)))


def _common_area(a, b) -> float:
    c = a & b
    return 0.0 if c is None else sum(f.area for f in c.faces())


def _near_distance(a, b, theta):
    """Exact OCCT distance between the faces of a and b near the pitch point (fast)."""
    P = Vector(ZR * M / 2 * math.cos(theta), ZR * M / 2 * math.sin(theta), 0)

    def near(s):
        return Compound([f for f in s.faces()
                         if (f.center() - Vector(P.X, P.Y, f.center().Z)).length < 5 * M])
    return near(a).distance_to(near(b))


def test_planet_in_mesh_solids_do_not_intersect(planet, ring):
    q = _place(planet, 0.0)
    assert (ring & q).volume == pytest.approx(0.0, abs=1e-9)
    # the free gap on each flank is half the backlash along the line of action
    assert _near_distance(ring, q, 0.0) == pytest.approx(J / 2 * math.cos(math.radians(20)), abs=1e-4)


@pytest.mark.parametrize("theta", [0.05, 0.4, 1.3, 2.9, -2.0])
def test_mesh_at_other_carrier_angles(planet, ring, planet_face, ring_face, theta):
    assert _common_area(ring_face, _place(planet_face, theta)) == pytest.approx(0.0, abs=1e-9)
    # conjugate involutes keep the same gap at every carrier angle
    d = _near_distance(ring, _place(planet, theta), theta)
    assert d == pytest.approx(J / 2 * math.cos(math.radians(20)), abs=2e-4)


def test_circumferential_backlash_of_built_sections(planet_face, ring_face):
    # turning the planet about its own centre by +-j/(2 r_p) closes the gap on one side
    rp = M * ZR / 4
    half = J / (2 * rp)
    for sgn in (1, -1):
        for f, touching in ((0.9, False), (1.1, True)):
            area = _common_area(ring_face, _place(planet_face, 0.0, sgn * f * half))
            assert (area > 1e-7) == touching, (sgn, f, area)


# --------------------------------------------------------------------------- bad inputs


def test_bad_specs(specs):
    ring_spec, planet_spec = specs
    kw = planet_spec.to_dict()
    with pytest.raises(ValueError, match="face_width"):
        PlanetGearSpec(**{**kw, "face_width": 0.0})
    with pytest.raises(ValueError, match="bore_diameter"):
        PlanetGearSpec(**{**kw, "bore_diameter": 42.0})
    with pytest.raises(ValueError, match="undercut"):
        gp.GearPairSpec(module=M, z_ring=24)
    with pytest.raises(ValueError, match="even"):
        gp.GearPairSpec(module=M, z_ring=49)
    rk = ring_spec.to_dict()
    with pytest.raises(ValueError, match="face_width"):
        RingGearSpec(**{**rk, "face_width": 0.0})
    with pytest.raises(ValueError, match="bolt holes"):
        RingGearSpec(**{**rk, "bolt_hole_diameter": 12.0})
    with pytest.raises(ValueError, match="flange_thickness"):
        RingGearSpec(**{**rk, "flange_thickness": FW + 1})

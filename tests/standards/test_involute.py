"""cadgen.standards.involute against truths computed another way (no CAD)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path

from cadgen.standards import gear_pair as gp
from cadgen.standards import involute as iv

A20 = math.radians(20)


# --------------------------------------------------------------------------- inv


@given(st.floats(0.0, 1.45))
@settings(max_examples=200, deadline=None)
def test_inv_inverse_roundtrip(a):
    assert iv.inv_inverse(iv.inv(a)) == pytest.approx(a, abs=1e-12)


def test_inv_known_value_and_array():
    # inv(20 deg) = 0.014904383867 (standard tables)
    assert iv.inv(A20) == pytest.approx(0.0149043839, abs=1e-10)
    a = np.linspace(0.01, 1.2, 7)
    np.testing.assert_allclose(iv.inv_inverse(iv.inv(a)), a, atol=1e-12)
    with pytest.raises(ValueError, match=">= 0"):
        iv.inv_inverse(-0.1)


# --------------------------------------------------------------------------- involute vs string


@pytest.mark.parametrize("r_b", [5.0, 22.55, 140.0])
def test_polar_angle_matches_unwound_string(r_b):
    t = np.linspace(0.0, 1.2, 101)
    p = iv.involute_string_points(r_b, t, start_angle=0.0, sense=1)
    r = np.hypot(p[:, 0], p[:, 1])
    ang = np.arctan2(p[:, 1], p[:, 0])
    np.testing.assert_allclose(r, r_b * np.sqrt(1 + t * t), rtol=1e-13)
    np.testing.assert_allclose(iv.involute_polar_angle(r, r_b), ang, atol=1e-12)
    # the string stays tangent to the base circle: |P - T| = r_b t with T on the circle
    T = r_b * np.column_stack([np.cos(t), np.sin(t)])
    np.testing.assert_allclose(np.hypot(*(p - T).T), r_b * t, atol=1e-9)


@pytest.mark.parametrize("internal,z,x,thin", [(False, 24, 0.0, 0.05), (False, 13, 0.4, 0.0),
                                               (True, 48, 0.0, 0.05), (True, 60, 0.3, 0.1)])
def test_flank_points_are_string_involutes(internal, z, x, thin):
    g = iv.ToothGeometry(module=2.0, teeth=z, pressure_angle=A20, profile_shift=x,
                         thinning=thin, internal=internal)
    rb = g.base_radius
    # The lobe's two involutes leave the base circle at +-(half width at the base circle);
    # the half width at the base circle, from the textbook formula s_b = r_b (s/r + 2 inv a):
    s = g.lobe_pitch_width
    half_b = (rb * (s / g.pitch_radius + 2 * (math.tan(A20) - A20))) / (2 * rb)
    for side in (1, -1):
        pts = iv.involute_flank_points(g, side, 40)
        r0, r1 = g.flank_radii
        t = np.linspace(math.sqrt((r0 / rb) ** 2 - 1), math.sqrt((r1 / rb) ** 2 - 1), 40)
        # left flank (side +1) unwinds clockwise from +half_b, right flank counter-clockwise
        ref = iv.involute_string_points(rb, t, start_angle=side * half_b, sense=-side)
        np.testing.assert_allclose(pts, ref, atol=1e-9)


def test_flank_points_shape_and_lobe_index():
    g = iv.ToothGeometry(module=1.0, teeth=30, pressure_angle=A20)
    p0 = iv.involute_flank_points(g, 1, 10)
    p3 = iv.involute_flank_points(g, 1, 10, lobe_index=3)
    assert p0.shape == (10, 2)
    c, s = math.cos(3 * g.angular_pitch), math.sin(3 * g.angular_pitch)
    np.testing.assert_allclose(p3, p0 @ np.array([[c, s], [-s, c]]), atol=1e-12)
    with pytest.raises(ValueError, match="side"):
        iv.involute_flank_points(g, 0)


# --------------------------------------------------------------------------- thickness


@pytest.mark.parametrize("m,z,thin", [(2.0, 24, 0.05), (1.0, 17, 0.0), (3.0, 40, 0.12)])
def test_tooth_thickness_at_pitch_is_half_pitch_minus_thinning(m, z, thin):
    r_p = iv.pitch_radius(m, z)
    assert iv.tooth_thickness_at(r_p, m, z, A20, 0.0, thin) == pytest.approx(math.pi * m / 2 - thin, abs=1e-12)
    assert iv.space_width_at(r_p, m, z, A20, 0.0, thin) == pytest.approx(math.pi * m / 2 + thin, abs=1e-12)
    # chord of the same arc
    s = math.pi * m / 2 - thin
    assert iv.chordal_tooth_thickness_at(r_p, m, z, A20, 0.0, thin) == pytest.approx(
        2 * r_p * math.sin(s / (2 * r_p)), abs=1e-12)


def test_profile_shift_thickens_by_rack_geometry():
    # shifting the rack by x m widens the tooth at the pitch line by 2 x m tan(alpha)
    m, x = 2.0, 0.35
    assert iv.tooth_thickness_pitch(m, A20, x) - iv.tooth_thickness_pitch(m, A20, 0.0) == pytest.approx(
        2 * x * m * math.tan(A20))


@given(st.floats(0.0, 0.6), st.integers(18, 120))
@settings(max_examples=50, deadline=None)
def test_lobe_angle_shrinks_outward(x, z):
    # the polar half angle of a tooth (and of a ring space) falls with r above the base circle
    # (the arc thickness 2 r psi does not: it first grows just above the base circle)
    for internal in (False, True):
        g = iv.ToothGeometry(module=1.0, teeth=z + (40 if internal else 0), pressure_angle=A20,
                             profile_shift=min(x, 0.3), internal=internal)
        r = np.linspace(g.base_radius, max(g.flank_radii), 20)
        assert np.all(np.diff(g.lobe_half_angle(r)) < 0)
        if not internal:
            np.testing.assert_allclose(iv.tooth_thickness_at(r, 1.0, g.teeth, A20, g.profile_shift),
                                       2 * r * g.lobe_half_angle(r))


def test_split_backlash():
    assert iv.split_backlash(0.1) == (0.05, 0.05)
    assert iv.split_backlash(0.1, 1.0) == (0.1, 0.0)
    with pytest.raises(ValueError, match="backlash"):
        iv.split_backlash(-0.1)


# --------------------------------------------------------------------------- undercut


def test_undercut_threshold_17_teeth_at_20_degrees():
    assert iv.undercut_limit_teeth(A20) == pytest.approx(17.097, abs=1e-3)
    assert iv.min_teeth_without_undercut(A20) == 17
    assert not iv.is_undercut(17, A20) and iv.is_undercut(16, A20)
    # 14.5 degrees: 2 / sin^2 = 31.9 -> 32
    assert iv.min_teeth_without_undercut(math.radians(14.5)) == 32


@pytest.mark.parametrize("z", [8, 12, 16, 30])
def test_min_shift_matches_rack_interference_point(z):
    # rack tip line (h_a - x) m below the pitch line must not pass the interference point,
    # which lies r_p sin^2(alpha) below the pitch line (tangent point of the line of action)
    m = 1.0
    x = iv.min_profile_shift_no_undercut(z, A20)
    r_p = iv.pitch_radius(m, z)
    assert (1.0 - x) * m == pytest.approx(r_p * math.sin(A20) ** 2)
    assert not iv.is_undercut(z, A20, x)


# --------------------------------------------------------------------------- internal pair


def test_internal_centre_distance_and_backlash():
    m = 2.0
    assert gp.centre_distance_internal(m, 24, 48, A20) == pytest.approx((48 - 24) * m / 2)
    # equal shifts keep the centre distance
    assert gp.centre_distance_internal(m, 24, 48, A20, 0.3, 0.3) == pytest.approx(24.0)
    # unequal shifts: at the computed a_w the (unthinned) gears must have zero backlash,
    # found independently from tooth widths on the operating pitch circles
    for x1, x2 in [(0.0, 0.5), (0.2, -0.1), (0.4, 0.6)]:
        aw = gp.centre_distance_internal(m, 24, 48, A20, x1, x2)
        p = iv.ToothGeometry(module=m, teeth=24, pressure_angle=A20, profile_shift=x1)
        r = iv.ToothGeometry(module=m, teeth=48, pressure_angle=A20, profile_shift=x2, internal=True)
        assert gp.internal_pair_backlash(p, r, aw) == pytest.approx(0.0, abs=1e-9)
        # a larger centre distance pushes an internal planet deeper into the ring's spaces:
        # backlash falls by about 2 da tan(alpha_w) (rack approximation); a smaller one opens it
        alpha_w = gp.operating_pressure_angle_internal(24, 48, x1, x2, A20)
        for da in (0.01, -0.01):
            assert gp.internal_pair_backlash(p, r, aw + da) == pytest.approx(
                -2 * da * math.tan(alpha_w), rel=2e-2)


def test_gear_pair_spec_backlash_and_contact_ratio():
    pair = gp.GearPairSpec(module=2.0, z_ring=48, backlash=0.1)
    res = pair.result()
    assert pair.centre_distance == pytest.approx(pair.ring.pitch_radius / 2)
    assert res.backlash == pytest.approx(0.1, abs=1e-12)
    assert res.interference.ok
    # contact ratio from an explicit construction: line of action through the pitch point P
    # at alpha, tangent to both base circles; intersect it with both tip circles
    p, r = pair.planet, pair.ring
    a = pair.centre_distance
    O, A = np.array([0.0, 0.0]), np.array([a, 0.0])
    P = np.array([r.pitch_radius, 0.0])
    d = np.array([math.sin(A20), math.cos(A20)])  # direction of the line of action

    def hits(c, rad):
        # P + s d on the circle |X - c| = rad
        b = 2 * d @ (P - c)
        cc = (P - c) @ (P - c) - rad ** 2
        disc = math.sqrt(b * b - 4 * cc)
        return np.array([(-b - disc) / 2, (-b + disc) / 2])

    s_planet_tip = hits(A, p.tip_radius)  # planet tip: contact ends here on one side
    s_ring_tip = hits(O, r.tip_radius)
    # the path of contact lies between the two tip crossings nearest P on either side
    s_lo = max(v for v in np.concatenate([s_planet_tip, s_ring_tip]) if v < 0)
    s_hi = min(v for v in np.concatenate([s_planet_tip, s_ring_tip]) if v > 0)
    eps = (s_hi - s_lo) / (math.pi * pair.module * math.cos(A20))
    assert res.contact_ratio == pytest.approx(eps, rel=1e-9)
    assert 1.2 < res.contact_ratio < 3
    d_ = res.to_dict()
    assert d_["spec"]["z_planet"] == 24 and d_["interference"]["ok"]


def test_bad_pair_inputs():
    with pytest.raises(ValueError, match="even"):
        gp.GearPairSpec(module=2.0, z_ring=47)
    with pytest.raises(ValueError, match="undercut"):
        gp.GearPairSpec(module=2.0, z_ring=24)  # planet 12 teeth, no shift
    with pytest.raises(ValueError, match="module"):
        gp.GearPairSpec(module=0.0, z_ring=48)
    with pytest.raises(ValueError, match="backlash"):
        gp.GearPairSpec(module=1.0, z_ring=48, backlash=-0.01)
    # undercut allowed, but a 24-tooth unshifted ring has its tip circle inside its base circle
    with pytest.raises(ValueError, match="base circle"):
        gp.GearPairSpec(module=2.0, z_ring=24, allow_undercut=True)
    # a 0.3 shift on both gears cures those two, but the ring tip, barely outside its base
    # circle, now reaches below the planet's involute (path of contact too long)
    with pytest.raises(ValueError, match="involute .tip. interference"):
        gp.GearPairSpec(module=2.0, z_ring=24, profile_shift=0.3)
    # unshifted 20-degree Cardan pairs need z_ring >= 48 for this reason
    with pytest.raises(ValueError, match="involute .tip. interference"):
        gp.GearPairSpec(module=2.0, z_ring=44)


# --------------------------------------------------------------------------- 2-D mesh simulation


def _outline(g: iv.ToothGeometry, n: int = 30) -> np.ndarray:
    """Dense closed outline (N, 2) of a gear from calculator points only (external gears get
    a radial line below the base circle and a plain root arc)."""
    pts = []
    p = g.angular_pitch
    for k in range(g.teeth):
        c = k * p
        if g.internal:
            right = iv.involute_flank_points(g, -1, n, lobe_index=k)  # tip -> root
            left = iv.involute_flank_points(g, 1, n, lobe_index=k)[::-1]
            ef = float(g.lobe_half_angle(g.root_radius))
            ea = g.tip_half_angle
            root = np.linspace(c - ef, c + ef, n)
            tip = np.linspace(c + ea, c + p - ea, n)
            pts += [right, g.root_radius * np.column_stack([np.cos(root), np.sin(root)]), left,
                    g.tip_radius * np.column_stack([np.cos(tip), np.sin(tip)])]
        else:
            right = iv.involute_flank_points(g, -1, n, lobe_index=k)  # base -> tip
            left = iv.involute_flank_points(g, 1, n, lobe_index=k)[::-1]
            pa = g.tip_half_angle
            pr = g.base_half_angle if g.root_radius < g.base_radius else float(g.lobe_half_angle(g.root_radius))
            tip = np.linspace(c - pa, c + pa, n)
            root = np.linspace(c + pr, c + p - pr, n)
            pts += [right, g.tip_radius * np.column_stack([np.cos(tip), np.sin(tip)]), left,
                    g.root_radius * np.column_stack([np.cos(root), np.sin(root)])]
    return np.concatenate(pts)


def _penetration_count(planet, ring, thetas, phase_offset=0.0):
    """Planet outline points inside ring material at carrier angles ``thetas``, placed by
    :func:`gp.planet_pose` (+ ``phase_offset`` on the planet rotation)."""
    ring_path = Path(_outline(ring))
    pl = _outline(planet, 40)
    bad = 0
    for th in thetas:
        c, rot = gp.planet_pose(th, module=planet.module, z_ring=ring.teeth, z_planet=planet.teeth)
        rot = float(rot) + phase_offset
        R = np.array([[math.cos(rot), -math.sin(rot)], [math.sin(rot), math.cos(rot)]])
        q = pl @ R.T + c
        cand = q[np.hypot(q[:, 0], q[:, 1]) > ring.tip_radius - 1e-9]
        if len(cand):
            bad += int(np.count_nonzero(~ring_path.contains_points(cand, radius=-1e-9)))
    return bad


def test_planet_phase_meshes_at_all_carrier_angles():
    pair = gp.GearPairSpec(module=2.0, z_ring=48, backlash=0.1)
    thetas = np.linspace(-math.pi, math.pi, 97) + 0.0123
    assert gp.planet_phase_for_mesh(48, 24) == 0.0
    assert _penetration_count(pair.planet, pair.ring, thetas) == 0
    # half a planet pitch off: teeth collide
    assert _penetration_count(pair.planet, pair.ring, thetas[:5], math.pi / 24) > 0
    # a ring with a TOOTH on +x needs half a planet pitch
    assert gp.planet_phase_for_mesh(48, 24, math.pi / 48) == pytest.approx(math.pi / 24)
    c, rot = gp.planet_pose(np.array([0.0, 1.0]), module=2.0, z_ring=48)
    assert c.shape == (2, 2) and rot.shape == (2,)
    np.testing.assert_allclose(np.hypot(*c.T), 24.0)
    np.testing.assert_allclose(rot, [0.0, -1.0])


def test_trochoid_check_agrees_with_simulation():
    # 40/44 fails the KHK trochoid check; 24/48 passes: confirm by rolling the outlines.
    def geoms(z1, z2, m=1.0):
        p = iv.ToothGeometry(module=m, teeth=z1, pressure_angle=A20, thinning=0.05)
        r = iv.ToothGeometry(module=m, teeth=z2, pressure_angle=A20, thinning=0.05, internal=True)
        return p, r

    p, r = geoms(40, 44)
    rep = gp.internal_interference(p, r)
    assert rep.trochoid < 0 and not rep.ok
    assert _penetration_count(p, r, np.linspace(-0.6, 0.6, 241)) > 0
    p, r = geoms(24, 48)
    rep = gp.internal_interference(p, r)
    assert rep.ok and rep.trochoid > 0 and rep.involute > 0
    assert _penetration_count(p, r, np.linspace(-0.6, 0.6, 241)) == 0


def test_calculators_name_the_parameter_out_of_domain():
    """ParameterError.param names the argument (so callers map it to their own key); the
    message is the same text as before."""
    from cadgen.errors import ParameterError
    from cadgen.standards import fits
    cases = [
        (lambda: gp.GearPairSpec(module=2.0, z_ring=47), "z_ring"),
        (lambda: gp.GearPairSpec(module=0.0, z_ring=48), "module"),
        (lambda: gp.GearPairSpec(module=2.0, z_ring=24), "profile_shift"),          # undercut
        (lambda: gp.GearPairSpec(module=2.0, z_ring=48, profile_shift=1.5), "profile_shift"),  # pointed
        (lambda: gp.GearPairSpec(module=2.0, z_ring=24, allow_undercut=True), "addendum_coef"),
        (lambda: gp.GearPairSpec(module=2.0, z_ring=44), "addendum_coef"),          # tip interference
        (lambda: gp.GearPairSpec(module=2.0, z_ring=16, allow_undercut=True, addendum_coef=0.3,
                                 dedendum_coef=0.4), "z_ring"),                      # z_R - z_P < 10
        (lambda: iv.split_backlash(0.1, 1.5), "planet_share"),
        (lambda: iv.inv_inverse(-1.0), "y"),
        (lambda: fits.fit("H7/q6", 4.0), "text"),
        (lambda: fits.fit("H7/g6", 600.0), "d"),
    ]
    for call, param in cases:
        with pytest.raises(ParameterError) as info:
            call()
        assert info.value.param == param, (info.value.param, str(info.value))
        assert str(info.value) == info.value.message
    with pytest.raises(ParameterError, match=r"^gear pair interferes: z_R - z_P = 8 < 10$"):
        cases[6][0]()

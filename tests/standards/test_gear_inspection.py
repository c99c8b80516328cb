"""Gear inspection dimensions against textbook closed forms and a measurement on the built solid."""
import math

import pytest

from cadgen.standards.gear_inspection import (ideal_pin, pin_dimension, pin_size, span_length,
                                               span_measurement, span_teeth)
from cadgen.standards.gear_pair import GearPairSpec
from cadgen.standards.involute import ToothGeometry, inv, inv_inverse


def _planet(x=0.0, thinning=0.0, z=24, m=2.0, a=20.0):
    return ToothGeometry(module=m, teeth=z, pressure_angle=math.radians(a), profile_shift=x,
                         thinning=thinning)


def _ring(x=0.0, widening=0.0, z=48, m=2.0, a=20.0):
    return ToothGeometry(module=m, teeth=z, pressure_angle=math.radians(a), profile_shift=x,
                         thinning=widening, internal=True)


@pytest.mark.parametrize("x", [-0.2, 0.0, 0.3])
@pytest.mark.parametrize("thin", [0.0, 0.05])
@pytest.mark.parametrize("k", [2, 3, 4])
def test_span_against_textbook(x, thin, k):
    # ISO 21771 / Niemann: W_k = m cos(a) [(k - 0.5) pi + z inv(a)] + 2 x m sin(a), and a tooth
    # thinned by an arc ds on the reference circle reads ds cos(a) less
    m, z, a = 2.0, 24, math.radians(20)
    g = _planet(x, thin)
    ref = m * math.cos(a) * ((k - 0.5) * math.pi + z * inv(a)) + 2 * x * m * math.sin(a) \
        - thin * math.cos(a)
    assert span_length(g, k) == pytest.approx(ref, abs=1e-12)


def test_span_teeth_textbook_rule():
    # x = 0: k = z alpha / 180 deg + 0.5, rounded (KHK)
    for z in (12, 17, 24, 30, 40, 60):
        g = _planet(z=z)
        assert span_teeth(g) == round(z * 20 / 180 + 0.5)


@pytest.mark.parametrize("x", [0.0, 0.2])
@pytest.mark.parametrize("w", [0.0, 0.05])
@pytest.mark.parametrize("dp", [3.2, 3.36, 3.5])
def test_pins_against_khk(x, w, dp):
    # KHK, internal spur gear, even z: inv(phi) = pi/(2z) + inv(a) - dp/(m z cos a) + 2 x tan(a)/z
    # (+ the widening arc over the reference diameter); M = m z cos(a) / cos(phi) - dp
    m, z, a = 2.0, 48, math.radians(20)
    g = _ring(x, w)
    phi = inv_inverse(math.pi / (2 * z) + inv(a) - dp / (m * z * math.cos(a))
                      + 2 * x * math.tan(a) / z + w / (m * z))
    ref = m * z * math.cos(a) / math.cos(phi) - dp
    assert pin_size(g, dp)[0] == pytest.approx(ref, abs=1e-10)


def test_ideal_pin_touches_on_reference_circle():
    g = _ring()
    dp = ideal_pin(g)
    assert 1.6 * 2 < dp < 1.75 * 2          # KHK: about 1.68 m for alpha = 20 deg, x = 0
    assert pin_size(g, dp)[1] == pytest.approx(g.pitch_radius, abs=1e-9)


def test_limits_bracket_nominal_and_follow_backlash():
    p = GearPairSpec(module=2.0, z_ring=48, backlash=0.1)
    span = span_measurement(p.planet, (0.005, 0.25))
    assert span.lower < span.nominal < span.upper
    # linear in the thinning, slope -cos(alpha)
    assert span.upper - span.lower == pytest.approx((0.25 - 0.005) * math.cos(math.radians(20)))
    pins = pin_dimension(p.ring, (0.005, 0.25))
    assert pins.lower < pins.nominal < pins.upper


def test_span_and_pins_measured_on_built_gears():
    pytest.importorskip("build123d")
    from shapely.geometry import LinearRing, Point

    from cadgen.design.schema import load_design
    from build123d import Axis

    from cadgen.export.cutting import _wire_contour
    from _builds import shapes
    from conftest import ROOT
    d = load_design(ROOT / "designs" / "cardan.toml")
    sh = shapes("cardan")
    from cadgen.design.tables import gear_pair
    pair = gear_pair(d.linkage, d.gears)
    # planet: width of k teeth across the direction normal to their bisector (disc micrometer)
    # the solids' bottom-face wires, sampled to 1e-4 mm (the DXF polylines keep mesh_linear)
    it, solid = sh["planet"]
    pts = _wire_contour(solid.faces().sort_by(Axis.Z)[0].outer_wire(), 1e-4).points(0.005)
    g = pair.planet
    k = span_teeth(g)
    z = g.teeth
    # rotate the planet so that the k-teeth group is symmetric about +x
    beta = (k - 1) * math.pi / z
    sel = []
    for x, y in pts:
        ang = math.remainder(math.atan2(y, x) - beta, 2 * math.pi)
        # the k teeth's involute flanks (the discs reach into the spaces, not to the roots)
        if abs(ang) <= k * math.pi / z and math.hypot(x, y) >= g.base_radius:
            sel.append(-x * math.sin(beta) + y * math.cos(beta))
    measured = max(sel) - min(sel)
    assert measured == pytest.approx(span_length(g, k), abs=2e-3)
    # ring: a pin of the inspection diameter pushed into space 0 (centred on +x) until it
    # touches the built flanks; M = 2 R - dp
    it, solid = sh["ring"]
    wire = next(w for w in solid.faces().sort_by(Axis.Z)[0].inner_wires() if len(w.edges()) > 1)
    ring = LinearRing(_wire_contour(wire, 1e-4).points(0.005))
    gr = pair.ring
    dp = round(ideal_pin(gr), 2)
    # the distance to the flanks grows as the pin enters the space, then falls as the space
    # narrows: start from its largest value
    radii = [gr.tip_radius + (gr.root_radius - gr.tip_radius) * i / 200 for i in range(201)]
    lo = max(radii, key=lambda R: Point(R, 0.0).distance(ring))
    hi = gr.root_radius
    assert Point(lo, 0.0).distance(ring) > dp / 2
    for _ in range(60):
        mid = (lo + hi) / 2
        if Point(mid, 0.0).distance(ring) > dp / 2:
            lo = mid
        else:
            hi = mid
    assert 2 * lo - dp == pytest.approx(pin_size(gr, dp)[0], abs=3e-3)


def test_api_gear_data_matches_formula_and_refuses_a_fourbar():
    from cadgen import gear_data, load_design
    from cadgen.errors import DesignError
    from conftest import ROOT
    d = load_design(ROOT / "designs" / "cardan.toml")
    g = gear_data(d)
    m, z, a = d.linkage.module, d.linkage.ring_teeth // 2, math.radians(d.gears.pressure_angle_deg)
    k = g["planet"]["span"]["k"]
    th = d.gears.backlash * d.gears.planet_share
    want = m * math.cos(a) * ((k - 0.5) * math.pi + z * inv(a)) \
        + 2 * d.gears.profile_shift * m * math.sin(a) - th * math.cos(a)
    assert g["planet"]["span"]["W_k_mm"] == pytest.approx(want, abs=1e-9)
    with pytest.raises(DesignError) as e:
        gear_data(load_design(ROOT / "designs" / "hoeken.toml"))
    assert e.value.key == "linkage.kind"

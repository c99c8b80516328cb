"""Part solids: valid, sized from the layout, bores where the kinematics put the joints."""
import math

import numpy as np
import pytest

pytest.importorskip("build123d")

from cadgen.design.tables import fitted
from cadgen.hardware.layout import PinSpec, PlateSpec, SpacerSpec, outline_polygon

from _builds import BY_NAME, shapes

STEMS = sorted(BY_NAME)


def _cylinders(part):
    """[(radius, (x, y), is_hole)] of the cylindrical faces of a part (part frame)."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Cylinder
    out = []
    for f in part.faces():
        s = BRepAdaptor_Surface(f.wrapped)
        if s.GetType() == GeomAbs_Cylinder:
            c = s.Cylinder()
            p = c.Location()
            out.append((c.Radius(), (p.X(), p.Y())))
    return out


@pytest.mark.parametrize("stem", STEMS)
def test_every_solid_valid(stem):
    for name, (it, part) in shapes(stem).items():
        assert part.is_valid, name
        assert len(part.solids()) == 1, name
        assert part.volume > 0, name
        bb = part.bounding_box()
        assert bb.min.Z == pytest.approx(0, abs=1e-6), name   # every part frame starts at z = 0


@pytest.mark.parametrize("stem", STEMS)
def test_flat_part_volume_matches_outline(stem):
    for name, (it, part) in shapes(stem).items():
        spec = it.spec
        if isinstance(spec, PlateSpec):
            poly = outline_polygon(spec.outline(), 0.02)
            x, y = poly[:, 0], poly[:, 1]
            area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
            area -= sum(math.pi * h.d ** 2 / 4 for h in spec.holes)
            for _, _, d, w, depth in spec.keyways:   # the keyway beyond its bore, by integration
                r, a = d / 2, w / 2
                area -= w * (r + depth) - (a * math.sqrt(r * r - a * a) + r * r * math.asin(a / r))
            assert part.volume == pytest.approx(area * spec.thickness, rel=2e-4), name
        elif isinstance(spec, SpacerSpec):
            v = math.pi / 4 * (spec.outer_diameter ** 2 - spec.inner_diameter ** 2) * spec.length
            assert part.volume == pytest.approx(v, rel=1e-9), name
        elif isinstance(spec, PinSpec):
            v = math.pi / 4 * spec.diameter ** 2 * spec.length
            assert 0.97 * v < part.volume < v, name   # chamfered ends


def _bore_centres(part, d):
    return [c for r, c in _cylinders(part) if abs(2 * r - d) < 1e-9]


@pytest.mark.parametrize("stem", STEMS)
def test_link_bores_and_tracer_hole(stem):
    from _builds import built
    design = built(stem)[0]
    hw = design.hardware
    bore, pin = fitted(hw, hw.pin_diameter)
    sbore, _ = fitted(hw, hw.shaft_diameter)
    S = shapes(stem)
    lk = design.linkage
    if design.kind == "fourbar":
        for name, length, d0, d1 in (("crank", lk.crank, sbore, bore), ("walker", lk.walker, bore, bore)):
            part = S[name][1]
            c0 = _bore_centres(part, d0)
            c1 = [c for c in _bore_centres(part, d1) if math.hypot(*c) > 1e-6]
            assert len(c1) == 1 and any(math.hypot(*c) < 1e-9 for c in c0), name
            assert abs(math.hypot(*c1[0]) - length) < 1e-6, name
        cp = S["coupler"][1]
        cs = _bore_centres(cp, bore)
        got = sorted((round(x, 6), round(y, 6)) for x, y in cs)
        want = sorted({(0.0, 0.0), (round(lk.coupler, 6), 0.0), tuple(round(t, 6) for t in lk.tracer)})
        assert np.allclose(got, want, atol=1e-6)
        assert _cylinders(S["tracer_pin_T"][1])[0][0] * 2 == pytest.approx(pin, abs=1e-9)
    else:
        car = S["carrier"][1]
        c1 = [c for c in _bore_centres(car, bore)]
        assert len(c1) == 1 and abs(math.hypot(*c1[0]) - lk.ring_radius / 2) < 1e-6
        assert any(math.hypot(*c) < 1e-9 for c in _bore_centres(car, sbore))
        from cadgen.hardware.layout import layout
        tl = layout(design).extra["tracer_local"]
        plate = S["tracer_plate"][1]
        assert any(math.dist(c, tl) < 1e-6 for c in _bore_centres(plate, bore))
        assert math.hypot(*tl) == pytest.approx(math.hypot(*lk.tracer), abs=1e-9)


def test_cardan_gears_as_designed():
    from _builds import built
    from cadgen.standards.involute import ToothGeometry
    design = built("cardan")[0]
    S = shapes("cardan")
    ring_it, ring = S["ring"]
    planet_it, planet = S["planet"]
    kr, kp = ring_it.spec.kwargs(), planet_it.spec.kwargs()
    assert kr["teeth"] == design.linkage.ring_teeth and kp["teeth"] == design.linkage.ring_teeth // 2
    # tip circle of the planet from the solid's extent
    g = ToothGeometry(module=kp["module"], teeth=kp["teeth"], pressure_angle=math.radians(kp["pressure_angle_deg"]),
                      profile_shift=kp["profile_shift"], thinning=kp["backlash"])
    bb = planet.bounding_box()
    assert max(bb.max.X, bb.max.Y) <= g.tip_radius + 1e-6
    assert max(bb.max.X, bb.max.Y) > g.tip_radius - kp["module"]
    # the plate screws' tapped holes (tap drill, ISO 2306: M2.5 -> 2.05 mm) go through the planet
    assert len(_bore_centres(planet, 2.05)) == 2


def test_planet_meshes_at_start_pose():
    """At the start pose the placed planet sits in the placed ring without touching it."""
    from _builds import built
    from cadgen.export.formats import matrix_to_location
    from cadgen.hardware.layout import start_transforms
    design = built("cardan")[0]
    S = shapes("cardan")
    T = start_transforms(design)
    ring = S["ring"][1].moved(matrix_to_location(T["ring"]))
    planet = S["planet"][1].moved(matrix_to_location(T["planet"]))
    gap = ring.distance_to(planet)
    assert 0 < gap < design.gears.backlash

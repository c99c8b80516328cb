"""Mass properties: OCCT's recorded centre of mass and inertia against a closed form, and the
CAD-free estimate against the built solids."""
from __future__ import annotations

import math

import pytest

from _builds import built
from cadgen.export.part_props import cached_props
from cadgen.loads.inertia import body_masses, from_props, part_density, part_masses


def test_recorded_inertia_of_a_box_by_hand():
    from build123d import Box, Location
    from cadgen.export.cache import mass_props
    b = Location((1.0, 2.0, 3.0)) * Box(2.0, 4.0, 6.0)
    p = mass_props(b)
    assert p["centroid"] == pytest.approx([1.0, 2.0, 3.0], abs=1e-9)
    V = 48.0
    assert p["inertia"][2][2] == pytest.approx(V * (2 ** 2 + 4 ** 2) / 12, rel=1e-9)   # about the centroid
    assert p["inertia"][0][0] == pytest.approx(V * (4 ** 2 + 6 ** 2) / 12, rel=1e-9)


@pytest.mark.parametrize("stem,tol", [("hoeken", {"plate": 2e-4, "pin": 0.03, "spacer": 1e-3}),
                                       ("cardan", {"plate": 2e-4, "pin": 0.03, "spacer": 1e-3,
                                                   "planet_gear": 0.03})])
def test_estimate_against_the_built_solids(stem, tol):
    # key, hub collar, keyed plates and the pins' keyseat / grooves / chamfers: exact to the
    # trapezoid rule; bearing rings (bd_warehouse's raceway and corner radii not modelled),
    # screws (head fillets), nuts (corner chamfers) 1 %
    tol = {**tol, "pin": 1e-4, "key": 1e-6, "hub": 1e-5, "standard": 0.01}
    d, res, out = built(stem)
    props = cached_props(d, out)
    from cadgen.hardware.layout import layout
    from cadgen.loads.inertia import estimate
    lay = layout(d)
    est = part_masses(d)
    missing = []
    part_masses(d, None, missing)
    assert not missing                     # every moving part has a CAD-free estimate
    # the fixed standard parts too (screws, nuts, washers, the bearing's outer ring)
    for name, p in lay.parts.items():
        if name not in est and name in props and estimate(p.spec, part_density(d, p.spec)) is not None:
            est[name] = estimate(p.spec, part_density(d, p.spec))
    seen = set()
    for name, pm in est.items():
        spec = lay.parts[name].spec
        solid = from_props(props[name], part_density(d, spec))
        assert solid is not None and solid.source == "solid"
        t = tol[spec.family]
        if getattr(spec, "kind", "") == "din471":
            # the estimate is DIN 471's tabulated weight W; bd_warehouse's ring plan is drawn
            # "illustrative" (its docstring) and 1.5-1.7 x heavier: compare the spread only
            # (radius of gyration from the groove to the ring's back, lugs left out)
            assert 0.5 < pm.mass / solid.mass < 1.0, name
            assert pm.izz / pm.mass == pytest.approx(solid.izz / solid.mass, rel=0.15), name
            continue
        seen.add(spec.family)
        assert pm.mass == pytest.approx(solid.mass, rel=t), name
        scale = math.sqrt(solid.izz / solid.mass)          # radius of gyration
        assert math.hypot(pm.cx - solid.cx, pm.cy - solid.cy) <= max(t, 1e-4) * scale * 3, name
        assert pm.izz == pytest.approx(solid.izz, rel=3 * t), name
    assert "plate" in seen
    # the loads read the solids when they are there
    b = body_masses(d, props)
    assert all(n in props for bm in b.values() for n in bm.parts)
    assert all(p.source == "solid" for p in part_masses(d, props).values())

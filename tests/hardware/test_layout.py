"""layout.py: plain part specs, layers, transforms and pairs (no CAD imports needed)."""
import math
import sys

import numpy as np
import pytest

from cadgen.standards import fits
from cadgen.design.schema import load_design
from cadgen.design.tables import fitted
from cadgen.errors import DesignError
from cadgen.hardware.layout import (Arc, Line, PinSpec, PlateSpec, hull_outline, layout, link_outline,
                           outline_polygon, part_transforms)

from conftest import DESIGNS, ROOT

IDS = [p.stem for p in DESIGNS]


@pytest.fixture(scope="module", params=DESIGNS, ids=IDS)
def lay(request):
    d = load_design(request.param)
    return d, layout(d)


def _hole(spec, role):
    hs = [h for h in spec.holes if h.role == role]
    assert len(hs) == 1, (role, spec.holes)
    return hs[0]


def _world(M, x, y, z=0.0):
    return (M @ np.array([x, y, z, 1.0]))[..., :3]


def test_layout_is_cad_free():
    import subprocess
    code = ("import sys; import cadgen.hardware.layout, cadgen.design.schema, cadgen.design.tables; "
            "bad=[m for m in ('build123d','OCP','cadquery','trimesh') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def test_outlines_closed_and_consistent(lay):
    d, L = lay
    for name, p in L.parts.items():
        if not isinstance(p.spec, PlateSpec):
            continue
        segs = p.spec.outline()
        for s1, s2 in zip(segs, segs[1:] + segs[:1]):
            assert math.dist(s1.end, s2.start) < 1e-9, name
        poly = outline_polygon(segs, 0.05)
        x, y = poly[:, 0], poly[:, 1]
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert area > 0, name  # CCW
        for h in p.spec.holes:  # every hole inside its outline, with material around it
            from matplotlib.path import Path as MPath
            assert MPath(poly).contains_point((h.x, h.y)), (name, h)


def test_link_bores(lay):
    d, L = lay
    hw = d.hardware
    bore, pin = fitted(hw, hw.pin_diameter)
    sbore, _ = fitted(hw, hw.shaft_diameter)
    lk = d.linkage
    P = L.parts
    if d.kind == "fourbar":
        for link, length, h0, h1 in (("crank", lk.crank, "shaft A0", "pin A"),
                                     ("walker", lk.walker, "pin B0", "pin B"),
                                     ("coupler", lk.coupler, "pin A", "pin B")):
            a, b = _hole(P[link].spec, h0), _hole(P[link].spec, h1)
            assert abs(math.hypot(b.x - a.x, b.y - a.y) - length) < 1e-6
        assert _hole(P["crank"].spec, "shaft A0").d == pytest.approx(sbore, abs=1e-6)
        assert _hole(P["crank"].spec, "pin A").d == pytest.approx(bore, abs=1e-6)
        t = _hole(P["coupler"].spec, "tracer")
        assert (t.x, t.y) == pytest.approx(lk.tracer, abs=1e-9)
        assert P["pin_A"].spec.diameter == pytest.approx(pin, abs=1e-6)
    else:
        c = P["carrier"].spec
        a, b = _hole(c, "shaft O"), _hole(c, "planet pin")
        assert abs(math.hypot(b.x - a.x, b.y - a.y) - lk.ring_radius / 2) < 1e-6
        t = _hole(P["tracer_plate"].spec, "tracer")
        assert math.hypot(t.x, t.y) == pytest.approx(math.hypot(*lk.tracer), abs=1e-6)


def test_transforms_follow_kinematics(lay):
    d, L = lay
    th = np.linspace(d.motion.start, d.motion.end, 17)
    T = part_transforms(d, th)
    assert all(v.shape == (17, 4, 4) for v in T.values()) and set(T) == set(L.parts)
    m = d.mechanism().motion(th)
    P = L.parts
    tr = np.stack([m.tracer.position.real, m.tracer.position.imag], 1)
    if d.kind == "fourbar":
        A = np.stack([m.A.real, m.A.imag], 1)
        B = np.stack([m.B.real, m.B.imag], 1)
        ok = m.ok
        h = _hole(P["crank"].spec, "pin A")
        np.testing.assert_allclose(_world(T["crank"], h.x, h.y)[ok, :2], A[ok], atol=1e-9)
        h = _hole(P["walker"].spec, "pin B")
        np.testing.assert_allclose(_world(T["walker"], h.x, h.y)[ok, :2], B[ok], atol=1e-9)
        h = _hole(P["coupler"].spec, "pin B")
        np.testing.assert_allclose(_world(T["coupler"], h.x, h.y)[ok, :2], B[ok], atol=1e-9)
        h = _hole(P["coupler"].spec, "tracer")
        np.testing.assert_allclose(_world(T["coupler"], h.x, h.y)[ok, :2], tr[ok], atol=1e-9)
        np.testing.assert_allclose(_world(T["pin_B"], 0, 0)[ok, :2], B[ok], atol=1e-9)
    else:
        h = _hole(P["tracer_plate"].spec, "tracer")
        np.testing.assert_allclose(_world(T["tracer_plate"], h.x, h.y)[:, :2], tr, atol=1e-9)
        np.testing.assert_allclose(_world(T["tracer_pin_T"], 0, 0)[:, :2], tr, atol=1e-9)
        # the planet frame turns with the planet (meshing phase from the involute module)
        from cadgen.standards.gear_pair import planet_pose
        _, rot = planet_pose(th, module=d.linkage.module, z_ring=d.linkage.ring_teeth)
        np.testing.assert_allclose(np.arctan2(T["planet"][:, 1, 0], T["planet"][:, 0, 0]),
                                   np.angle(np.exp(1j * rot)), atol=1e-9)


def _zr(p):
    return (p.z, p.z + p.height)


def _overlap(a, b):
    return min(a[1], b[1]) - max(a[0], b[0]) > 1e-9


def test_layers_and_pins(lay):
    d, L = lay
    P = L.parts
    joined = {frozenset((p.a, p.b)) for p in L.pairs if p.relation == "joint"}
    moving = [n for n, p in P.items() if isinstance(p.spec, PlateSpec) and n != "base"]
    # links are on distinct, non-overlapping layers
    for a, b in zip(moving, moving[1:]):
        if d.kind == "fourbar":
            assert not _overlap(_zr(P[a]), _zr(P[b]))
    # a pin passes only through the parts it joins, except links the layering proved clear
    for n, p in P.items():
        if not isinstance(p.spec, PinSpec):
            continue
        for m in moving:
            if _overlap(_zr(p), _zr(P[m])) and frozenset((n, m)) not in joined:
                assert d.kind == "fourbar" and L.layers["min_stack_clearance"] >= \
                    d.checks.min_clearance, (n, m)
    if d.kind == "cardan":
        # the tracer pin never reaches down into the carrier's layer
        assert P["tracer_pin_T"].z > P["carrier"].z + P["carrier"].height
        assert P["tracer_plate"].z > P["ring"].z + P["ring"].height
    assert not L.warnings


def test_pairs(lay):
    d, L = lay
    n = len(L.parts)
    assert len(L.pairs) == n * (n - 1) // 2
    assert {p.relation for p in L.pairs} <= {"joint", "gear", "free"}
    if d.kind == "cardan":
        assert [(p.a, p.b) for p in L.pairs if p.relation == "gear"] == [("ring", "planet")]
    else:
        rel = {frozenset((p.a, p.b)): p.relation for p in L.pairs}
        assert rel[frozenset(("crank", "coupler"))] == "joint"
        assert rel[frozenset(("crank", "walker"))] == "free"


def test_hull_of_circles():
    # collinear equal circles: a stadium (middle circle skipped)
    segs = hull_outline([(0, 0, 5), (10, 0, 5), (30, 0, 5)])
    assert sum(isinstance(s, Line) for s in segs) == 2 and len(segs) == 4
    # a triangle of circles: 3 lines and 3 arcs whose sweeps add to a full turn
    segs = hull_outline([(0, 0, 5), (40, 0, 5), (10, 30, 5)])
    arcs = [s for s in segs if isinstance(s, Arc)]
    assert len(arcs) == 3 and sum(a.sweep for a in arcs) == pytest.approx(2 * math.pi)
    # unequal radii: tangent lines touch both circles
    def on(p):
        return [k for k, (x, y, r) in enumerate([(0, 0, 8), (30, 0, 3)])
                if abs(math.hypot(p[0] - x, p[1] - y) - r) < 1e-9]
    lines = [s for s in hull_outline([(0, 0, 8), (30, 0, 3)]) if isinstance(s, Line)]
    assert len(lines) == 2
    for s in lines:
        assert sorted(on(s.start) + on(s.end)) == [0, 1]
        # tangent: the line is perpendicular to the radius at its ends
        d = complex(s.x1 - s.x0, s.y1 - s.y0)
        assert abs((complex(*s.start) * d.conjugate()).real) < 1e-9 * abs(d) * 8 or \
            abs((complex(s.x0 - 30, s.y0) * d.conjugate()).real) < 1e-9 * abs(d) * 8


def test_dogbone_fillets_tangent():
    segs = link_outline((0, 0, 8), (30, 0, 6), 8, 3)
    assert segs is not None and len(segs) == 8
    for a, b in zip(segs, segs[1:] + segs[:1]):
        assert math.dist(a.end, b.start) < 1e-9
    assert link_outline((0, 0, 6), (30, 0, 6), 12, 3) is None  # web as wide as the boss


@pytest.mark.parametrize("text,d,hole,shaft", [
    ("H7/g6", 4.0, (0.0, 0.012), (-0.012, -0.004)),
    ("H7/g6", 25.0, (0.0, 0.021), (-0.020, -0.007)),
    ("H8/f7", 10.0, (0.0, 0.022), (-0.028, -0.013)),
    ("H7/p6", 40.0, (0.0, 0.025), (0.026, 0.042)),
    ("H7/k6", 6.0, (0.0, 0.012), (0.001, 0.009)),
    ("G7/h6", 3.0, (0.002, 0.012), (-0.006, 0.0)),
    ("JS7/js6", 50.0, (-0.0125, 0.0125), (-0.008, 0.008)),
    ("H11/d11", 120.0, (0.0, 0.220), (-0.340, -0.120)),
])
def test_iso286(text, d, hole, shaft):
    f = fits.fit(text, d)
    assert (f.hole.lower, f.hole.upper) == pytest.approx(hole, abs=1e-9)
    assert (f.shaft.lower, f.shaft.upper) == pytest.approx(shaft, abs=1e-9)


def test_iso286_errors():
    for bad, msg in (("H7", "hole/shaft like 'H7/g6', got 'H7'"),
                     ("H7/q6", "shaft deviation 'q' not supported"),
                     ("Z7/g6", "hole deviation 'Z' not supported"),
                     ("H3/g6", "IT grade must be one of .*got 3"),
                     ("H7/g13", "IT grade must be one of .*got 13")):
        with pytest.raises(ValueError, match=msg):
            fits.fit(bad, 10.0)
    with pytest.raises(ValueError, match="500"):
        fits.fit("H7/g6", 600.0)
    assert fits.fit("H7/g6", 10).kind == "clearance"
    assert fits.fit("H7/p6", 10).kind == "interference"


@pytest.mark.parametrize("design,key,value,match", [
    ("hoeken", "hardware.boss_diameter", 5.0, "hardware.boss_diameter"),
    ("hoeken", "hardware.link_width", 3.0, "hardware.link_width"),
    ("hoeken", "hardware.fit", "H7/q6", "hardware.fit"),
    ("hoeken", "hardware.pin_diameter", 30.0, "hardware.boss_diameter"),
    ("hoeken", "hardware.pin_protrusion", 2.0, "hardware.pin_protrusion"),
    ("cardan", "gears.face_width", 0, "gears.face_width"),
    ("cardan", "linkage.ring_teeth", 24, "gears.profile_shift"),
    ("cardan", "gears.flange_thickness", 20.0, "gears.flange_thickness"),
    ("cardan", "checks.min_backlash", 0.5, "checks.min_backlash"),
    ("cardan", "hardware.hole_clearance", -1, "hardware.hole_clearance"),
    ("cardan", "gears.bolt_count", -1, "gears.bolt_count"),
    ("cardan", "gears.nonsense", 1, "gears.nonsense"),
    ("hoeken", "hardware.layer_order", "bottom-up", "hardware.layer_order"),
    ("hoeken", "hardware.layer_order", ["crank", "crank", "coupler"], "hardware.layer_order"),
    ("hoeken", "hardware.layer_order", ["crank", "walker"], "hardware.layer_order"),
    ("hoeken", "hardware.layer_order", ["crank", "rocker", "coupler"], "hardware.layer_order"),
    ("hoeken", "hardware.layer_order", [["crank", 1], "coupler"], r"hardware.layer_order[0]"),
    ("cardan", "hardware.layer_order", ["crank", "walker", "coupler"], "hardware.layer_order"),
    ("hoeken", "hardware.pin_extension", 10.0, "hardware.pin_extension"),
    ("hoeken", "hardware.pin_extension", {"A0": -1.0}, "hardware.pin_extension.A0"),
    ("hoeken", "hardware.pin_extension", {"T": 5.0}, "hardware.pin_extension.T"),
    ("cardan", "hardware.pin_extension", {"B0": 5.0}, "hardware.pin_extension.B0"),
    ("hoeken", "hardware.tracer_pin", "sideways", "hardware.tracer_pin"),
    ("cardan", "hardware.tracer_pin", "down", "hardware.tracer_pin"),
    ("cardan", "gears.planet_phase_teeth", "half", "gears.planet_phase_teeth"),
])
def test_bad_hardware_names_key(design, key, value, match):
    with pytest.raises(DesignError, match=match.replace(".", r"\.").replace("[", r"\[")):
        load_design(ROOT / "designs" / f"{design}.toml", {key: value})


def test_shifted_planet_is_accepted():
    d = load_design(ROOT / "designs" / "cardan.toml",
                    {"linkage.ring_teeth": 32, "gears.profile_shift": 0.3, "linkage.tracer": [16.0, 0.0]})
    assert layout(d).parts["planet"].spec.kwargs()["profile_shift"] == 0.3
    with pytest.raises(DesignError, match=r"gears\.profile_shift"):
        load_design(ROOT / "designs" / "cardan.toml", {"linkage.ring_teeth": 32})


def test_clearance_fit():
    d = load_design(ROOT / "designs" / "hoeken.toml", {"hardware.fit": "clearance",
                                                        "hardware.hole_clearance": 0.3})
    P = layout(d).parts
    assert _hole(P["walker"].spec, "pin B").d == pytest.approx(4.3)
    assert P["pin_B"].spec.diameter == pytest.approx(4.0)


def test_layer_order_is_honoured():
    """An explicit order is used as given (even one the search would reject), links may share a
    layer, and the automatic search stays the default."""
    auto = layout(load_design(ROOT / "designs" / "hoeken.toml"))
    d = load_design(ROOT / "designs" / "hoeken.toml",
                    {"hardware.layer_order": ["walker", "coupler", "crank"]})
    L = layout(d)
    t, g = d.hardware.link_thickness, d.hardware.layer_gap
    lift = d.hardware.hub_length - t    # the input hub's collar under the crank lifts every link
    assert [L.parts[n].z for n in ("walker", "coupler", "crank")] == pytest.approx(
        [g + lift, g + t + g + lift, g + 2 * (t + g) + lift])
    assert L.parts["hub_A0"].z + L.parts["hub_A0"].height == pytest.approx(L.parts["crank"].z)
    assert L.layers["order"] == ["walker", "coupler", "crank"] != auto.layers["order"]
    assert len(L.layers["evaluated"]) == 1 and len(auto.layers["evaluated"]) == 6
    # the shaft A0 reaches the crank on top: it crosses walker and coupler layers
    sh = L.parts["shaft_A0"]
    assert sh.z + sh.height == pytest.approx(L.parts["crank"].z + t + d.hardware.pin_protrusion)
    # two links on one layer that never meet: no warning (the gap is measured)
    d2 = load_design(ROOT / "designs" / "hoeken.toml",
                     {"hardware.layer_order": [["crank", "walker"], "coupler"]})
    L2 = layout(d2)
    assert L2.parts["crank"].z == L2.parts["walker"].z
    gap = L2.layers["shared_layers"]["crank|walker"]
    assert gap > 0 and not any("one layer" in w for w in L2.warnings)


def test_pin_ends_facing_in_one_gap_name_pin_protrusion():
    """rau with plain pins in 1 mm gaps: the tracer pin's lower end and the A0 shaft's upper end
    protrude into one gap and pass over each other: 2 x 0.5 + 0.2 > 1 is refused, naming the key
    and what to set."""
    d = load_design(ROOT / "designs" / "rau.toml", {"hardware.pin_protrusion": 0.5, "hardware.joint": "plain",
                                                    "hardware.layer_gap": 1.0})
    with pytest.raises(DesignError, match=r"hardware\.pin_protrusion.*shaft_A0 and tracer_pin_T"
                                          r".*set hardware\.pin_protrusion <= 0\.39 or hardware\.layer_gap >= 1\.22"):
        layout(d)
    # independent: the two ends really face each other across the gap and the paths cross
    L = layout(load_design(ROOT / "designs" / "rau.toml"))
    hw = load_design(ROOT / "designs" / "rau.toml").hardware
    sh, tp = L.parts["shaft_A0"], L.parts["tracer_pin_T"]
    assert tp.z - (sh.z + sh.height) == pytest.approx(hw.layer_gap - 2 * 0.3)
    T = d.mechanism().motion(np.linspace(d.motion.start, d.motion.end, 721)).tracer.position
    assert np.min(np.abs(T)) < sh.spec.diameter / 2 + tp.spec.diameter / 2


def test_spacers_are_reduced_to_clear_the_neighbouring_pin():
    """rau's 6 mm coupler puts pins A and B 6 mm apart: the default 8 mm spacer would touch the
    other pin; the layout reduces it (to 0.1 mm) so that it keeps checks.min_clearance + 2 t."""
    d = load_design(ROOT / "designs" / "rau.toml")
    L = layout(d)
    hw, chk = d.hardware, d.checks
    assert hw.spacer_diameter == 8.0
    red = L.layers["spacer_diameters"]
    assert red and set(red) <= {"spacer_A", "spacer_B"}
    for nm, od in red.items():
        other = "pin_B" if nm == "spacer_A" else "pin_A"
        assert L.parts[nm].spec.outer_diameter == od < 8.0
        # axis distance = the coupler length (A and B are on the coupler)
        assert od / 2 + L.parts[other].spec.diameter / 2 + chk.min_clearance + 2 * chk.mesh_linear \
            <= d.linkage.coupler + 1e-9
        assert od > L.parts[nm].spec.inner_diameter + 1.0
    # no room at all: a clear error naming the key
    with pytest.raises(DesignError, match=r"hardware\.spacer_diameter.*bore \+ 1 mm"):
        layout(load_design(ROOT / "designs" / "rau.toml", {"checks.min_clearance": 1.5,
                                                           "hardware.layer_gap": 2.5}))


def test_placements_are_typed_and_keep_their_text(lay):
    """A part's motion is a Placement; layout.json keeps the text form, read back the same way."""
    import re
    from cadgen.hardware import Body, Placement
    d, L = lay
    T0 = part_transforms(d, [d.motion.start])
    for name, p in L.parts.items():
        mo = p.motion
        assert isinstance(mo, Placement), name
        text = p.to_dict()["motion"]
        assert text == str(mo)
        if text.startswith("point:"):
            assert mo.body is Body.POINT and mo.joint == text[6:]
        elif text.startswith("fixed:"):
            x, y = (float(s) for s in text[6:].split(","))
            assert mo.body is Body.FIXED and mo.at == (x, y)
            assert re.fullmatch(r"fixed:-?\d+\.\d{9},-?\d+\.\d{9}", text)
            assert T0[name][0][:2, 3] == pytest.approx([x, y], abs=0)
        else:
            assert mo.body.value == text and mo.joint is None and mo.at is None
            assert text in ("fixed", "crank", "coupler", "walker", "carrier", "planet")
    with pytest.raises(ValueError):
        Placement(Body.POINT)
    with pytest.raises(ValueError):
        Placement(Body.CRANK, joint="A")

"""hardware.drive = "cross_pin": an ISO 2338 m6 pin through the hub collar and the shaft.

Truths from elsewhere: ISO 2338 table 1 typed by hand on three sizes; the torque capacity by a
hand calculation of the textbook formulas with the numbers written out; Peterson's factors at
the small-hole limit against Kirsch's solution (3 in uniaxial tension, 4 in pure shear) and,
on the net section, against Shigley's figure A-15-10 read by eye; the holes found in the built
solids by point tests; the set screw's socket found by slicing its solid; `cadgen check` and the
BOM against the layout's instances.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from cadgen.design.schema import load_design
from cadgen.hardware.layout import layout
from cadgen.standards import clips_pins as cp
from cadgen.standards import elements as el
from cadgen.validation.elements import drive_features

from conftest import ROOT
from _builds import shared_cache

HOEKEN = ROOT / "designs" / "hoeken.toml"
CARDAN = ROOT / "designs" / "cardan.toml"
SETS = {"hardware.drive": "cross_pin"}


@pytest.fixture(scope="module")
def design():
    return load_design(HOEKEN, SETS)


@pytest.fixture(scope="module")
def lay(design):
    return layout(design)


@pytest.mark.parametrize("d,c,lo,hi", [
    # ISO 2338:1997 table 1: d m6, c ~, l from..to (commercial lengths)
    (1.5, 0.3, 4, 16), (3.0, 0.5, 8, 30), (6.0, 1.2, 12, 60)])
def test_iso2338_by_hand(d, c, lo, hi):
    p = cp.parallel_pin(d)
    assert (p.c, p.short, p.long) == (c, lo, hi)
    assert cp.pin_lengths(p)[0] == lo and cp.pin_lengths(p)[-1] == hi
    assert p.designation(14) == f"ISO 2338 {d:g} m6x14-St"
    with pytest.raises(el.ParameterError) as exc:
        cp.parallel_pin(1.7, "hardware.cross_pin")
    assert exc.value.param == "hardware.cross_pin" and "1.2, 1.5, 2 mm" in exc.value.message


def test_torque_capacity_by_hand(design, lay):
    """6 mm shaft, 16 mm hub, auto pin 1.5 mm (largest ISO 2338 <= 0.3 x 6), the longest
    standard length inside the hub less 2 x 0.25 mm: 14 mm; tau 80, p 50 N/mm^2."""
    info = lay.extra["drive"]
    assert info["cross_pin_diameter_mm"] == 1.5 and info["cross_pin_length_mm"] == 14.0
    shear = 2 * 80 * (math.pi * 1.5 ** 2 / 4) * 6 / 2 / 1000       # 0.848 N m
    shaft = 50 * 1.5 * 6 ** 2 / 6 / 1000                            # 0.450 N m
    hub = 50 * 1.5 * (14 ** 2 - 6 ** 2) / 4 / 1000                  # 3.000 N m
    assert info["torque_limits_Nm"] == pytest.approx({"shear": shear, "shaft": shaft, "hub": hub})
    assert info["torque_capacity_Nm"] == pytest.approx(0.45)
    assert info["cross_pin"] == "ISO 2338 1.5 m6x14-St"


def test_the_pin_passes_through_hub_and_shaft(design, lay):
    sh, hub, pin = lay.parts["shaft_A0"], lay.parts["hub_A0"], lay.parts["cross_pin_A0"]
    (zs, ds), = sh.spec.cross_holes
    zh, dh = hub.spec.cross_hole
    zc = pin.z + pin.height / 2
    assert sh.z + zs == pytest.approx(zc) and hub.z + zh == pytest.approx(zc)
    # the hole at the middle of H7 over the pin's nominal: 1.5 H7 is 0..+10 um
    assert ds == dh == pytest.approx(1.505)
    assert pin.spec.x0 == -7.0 and pin.spec.length == 14.0
    assert pin.motion == sh.motion == hub.motion == lay.parts["crank"].motion
    assert hub.z <= pin.z and pin.z + pin.height <= hub.z + hub.height   # inside the collar
    assert drive_features(lay) == {"shaft_A0": ["cross pin"]}
    assert "key_A0" not in lay.parts and "set_screw_A0" not in lay.parts
    assert not lay.parts["crank"].spec.keyways and not sh.spec.keyseat


def test_the_solids_have_the_holes(lay):
    from build123d import Vector

    from cadgen.hardware.parts.factory import make_part
    hub, sh, pin = (lay.parts[n] for n in ("hub_A0", "shaft_A0", "cross_pin_A0"))
    H = make_part(hub.spec)
    zh = hub.spec.cross_hole[0]
    R = hub.spec.outer_diameter / 2
    for x in (R - 0.5, -(R - 0.5)):          # both walls drilled
        assert not H.is_inside(Vector(x, 0, zh))
        assert H.is_inside(Vector(x, 0, zh + 1.5))
    S = make_part(sh.spec)
    zs = sh.spec.cross_holes[0][0]
    assert not S.is_inside(Vector(0, 0, zs)) and S.is_inside(Vector(0, 0, zs + 1.5))
    P = make_part(pin.spec)
    bb = P.bounding_box()
    assert (bb.min.X, bb.max.X) == pytest.approx((-7.0, 7.0), abs=1e-6)
    assert bb.size.Z == pytest.approx(1.5, abs=1e-6)
    # volume: the cylinder less its two 45 deg chamfers c = 0.3, each (Pappus) the triangle of
    # legs c revolved at the radius of its centroid, r - c / 3
    r, c = 0.75, 0.3
    chamfer = 2 * math.pi * (r - c / 3) * c * c / 2
    assert P.volume == pytest.approx(math.pi * r ** 2 * 14 - 2 * chamfer, rel=1e-6)


def test_peterson_factors():
    # the small-hole limit is Kirsch's hole in an infinite plate: 3 in tension, 4 in pure shear
    kb, kts = cp.cross_hole_kt(1e-4, 6.0)
    assert kb == pytest.approx(3.0, abs=1e-3) and kts * math.sqrt(3) == pytest.approx(4.0, abs=1e-3)
    # on the net section (Z_net = pi D^3 / 32 - d D^2 / 6) Shigley's figure A-15-10 reads about
    # 1.9 at d/D = 0.25 (read by eye)
    kb, _ = cp.cross_hole_kt(1.5, 6.0)
    net = kb * (1 - (1.5 * 36 / 6) / (math.pi * 6 ** 3 / 32))
    assert net == pytest.approx(1.9, abs=0.15)
    with pytest.raises(el.ParameterError):
        cp.cross_hole_kt(3.0, 6.0)


def test_loads_rate_the_cross_hole(design, lay):
    from cadgen import api
    res = api.analyze_loads(design, None)
    rows = [r for r in res.ratings if r.part == "shaft_A0" and r.mode == "cross hole"]
    assert len(rows) == 1
    zc = lay.parts["cross_pin_A0"].z + lay.parts["cross_pin_A0"].height / 2
    assert f"z = {zc:.4g} mm" in rows[0].note
    # the hole at least material: 1.5 H7 is 0..+10 um
    assert lay.extra["drive"]["cross_hole_max_mm"] == pytest.approx(1.510)
    kb, kts = cp.cross_hole_kt(1.510, 6.0)
    assert f"K_t {kb:g} / K_ts {kts:g}" in rows[0].note
    pin = [r for r in res.ratings if r.part == "cross_pin_A0" and r.mode == "double shear"]
    T = max(abs(x) for x in res.ks.torque)
    assert pin[0].value == pytest.approx(4 * T * 1000 / (math.pi * 1.5 ** 2 * 6), rel=1e-9)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "cadgen.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


@pytest.mark.parametrize("sets, key, text", [
    (["hardware.cross_pin=2.5"], "hardware.cross_pin", "d/D 0.417"),
    (["hardware.cross_pin=1.7"], "hardware.cross_pin", "1.2, 1.5, 2 mm"),
    # a collar of 12 - 9 = 3 mm leaves no room for a hole with 1.5 mm walls
    (["hardware.hub_length=13", "hardware.link_thickness=10"], "hardware.cross_pin", "hub"),
])
def test_a_pin_that_does_not_fit_the_hub_is_named(sets, key, text):
    args = ["analyze", str(HOEKEN), "--set", 'hardware.drive="cross_pin"']
    for s in sets:
        args += ["--set", s]
    r = _cli(*args)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and text in lines[0] and "Traceback" not in r.stderr


def test_set_screw_socket_faces_outward():
    """The set screw lies along +x from its point at x0; its socket (hexagon s, depth t) is at
    the outer end, where the key wrench enters: the outer half has less material by the
    socket's volume."""
    from build123d import Box, Pos

    from cadgen.hardware.parts.elements import make_standard
    from cadgen.hardware.specs import StandardSpec
    L, x0 = 4.0, 3.0
    p = make_standard(StandardSpec(kind="iso4026", size="M3", length=L, orient="radial", x0=x0))
    bb = p.bounding_box()
    assert bb.min.X == pytest.approx(x0, abs=1e-6) and bb.max.X == pytest.approx(x0 + L, abs=1e-6)
    mid = x0 + L / 2
    inner = (p & Pos(mid - 5, 0, 0) * Box(10, 20, 20)).volume
    outer = (p & Pos(mid + 5, 0, 0) * Box(10, 20, 20)).volume
    s, t = el.set_screw("M3")
    hexa = 1.5 * math.sqrt(3) * (s / math.sqrt(3)) ** 2
    assert outer < inner
    # the socket (t = 1.2 < L / 2) lies wholly in the outer half; its cone bottom a little more
    assert inner - outer == pytest.approx(hexa * t, rel=0.35)


def test_cross_pin_variants_pass_check_and_bom_counts(design, lay, tmp_path_factory):
    from cadgen import api
    out = shared_cache(tmp_path_factory.mktemp("cross_pin"))
    rep = api.check(design, out, poses=90)
    assert rep.passed, [f"{v.check} {v.subject}: {v.message}" for v in rep.failures()]
    drive = [v for v in rep.verdicts if v.check == "drive"]
    assert drive and drive[0].subject == "cross_pin_A0|hub_A0" and drive[0].passed
    assert any("cross_pin_A0" in v.subject.split("|") for v in rep.verdicts if v.check != "drive")
    api.build(design, out, formats=("step",))
    bom = json.loads((out / design.name / "bom.json").read_text())
    rows = {r["designation"]: r for r in bom["items"] if r["make_buy"] == "bought"}
    assert rows["ISO 2338 1.5 m6x14-St"]["quantity"] == 1


def test_cad_free_masses_match_the_solids(lay):
    """The loads' CAD-free estimates of shaft, hub (both less the cross hole) and pin against
    the built solids' volumes and centroids (density 1)."""
    from cadgen.hardware.parts.factory import make_part
    from cadgen.loads.inertia import estimate
    for n in ("shaft_A0", "hub_A0", "cross_pin_A0"):
        spec = lay.parts[n].spec
        e, p = estimate(spec, 1.0), make_part(spec)
        assert e.mass * 1e6 == pytest.approx(p.volume, rel=1e-5), n
        assert e.cx == pytest.approx(p.center().X, abs=1e-4), n


@pytest.mark.parametrize("path", [HOEKEN, CARDAN], ids=["hoeken", "cardan"])
def test_a_hub_without_its_pin_has_no_drive(path):
    """The cross pin is what turns the hub: found on both designs; without it, or with it out
    of its hole, the drive verdict fails naming the shaft."""
    import dataclasses

    from cadgen.hardware.specs import StandardSpec
    from cadgen.validation.elements import drive_verdicts
    d = load_design(path, SETS)
    L = layout(d)
    j = "A0" if d.kind == "fourbar" else "O"
    assert drive_features(L) == {f"shaft_{j}": ["cross pin"]}
    assert all(v.passed for v in drive_verdicts(d, L))
    pin = L.parts[f"cross_pin_{j}"]
    gone = dataclasses.replace(L, parts={k: v for k, v in L.parts.items() if k != pin.name})
    moved = dataclasses.replace(L, parts={**L.parts, pin.name: dataclasses.replace(pin, z=pin.z + 1.0)})
    short = dataclasses.replace(L, parts={**L.parts, pin.name: dataclasses.replace(
        pin, spec=StandardSpec(**{**pin.spec.__dict__, "length": 5.0, "x0": -2.5}))})
    for bad in (gone, moved, short):
        assert drive_features(bad) == {f"shaft_{j}": []}
        v, = drive_verdicts(d, bad)
        assert not v.passed and f"shaft_{j} has no key" in v.message

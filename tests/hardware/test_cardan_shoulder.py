"""hardware.joint = "shoulder_screw" on the Cardan design: the planet's axle A is an ISO 7379
shoulder screw clamped to the carrier by an ISO 10511 locknut; planet and tracer plate turn on
its shoulder.

Truths from elsewhere: the ISO 286 limits of 8 H7 / 8 f9 by hand, the ISO 273 close hole of M6
(6.4 mm), the stack re-measured from the layout's z ranges, ISO 898-1's tabulated stress area of
M6 (20.1 mm^2) for the pin's shear, the bending arms from the parts' z, the BOM against the
layout's instances, `cadgen check` on the assembled motion.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from cadgen.design.joints import interfaces, joint_play, role_fit
from cadgen.design.schema import load_design
from cadgen.hardware.layout import layout
from cadgen.standards import elements as el

from conftest import ROOT
from _builds import shared_cache

CARDAN = ROOT / "designs" / "cardan.toml"
#: the Cardan pair on an 8 mm shoulder screw: bosses, web and spacers wide enough for 8 mm bores
SETS = {"hardware.joint": "shoulder_screw", "hardware.pin_diameter": 8, "hardware.link_width": 11,
        "hardware.boss_diameter": 16, "hardware.spacer_diameter": 12}


@pytest.fixture(scope="module")
def design():
    return load_design(CARDAN, SETS)


@pytest.fixture(scope="module")
def lay(design):
    return layout(design)


def test_fits_per_role(design):
    hw = design.hardware
    assert role_fit(hw, "cardan", "A", "carrier")[0] == "fixed"
    by = {(i.joint, i.member): i for i in interfaces(design)}
    pl = by[("A", "planet")]
    # 8 H7 0..+15 um over 8 f9 -13..-49 um
    assert (pl.role, pl.fit) == ("turning", "H7/f9")
    assert pl.min_clearance == pytest.approx(0.013) and pl.max_clearance == pytest.approx(0.064)
    ca = by[("A", "carrier")]
    assert ca.role == "fixed" and ca.nominal == 6.0 and ca.max_clearance == pytest.approx(0.4)
    assert joint_play(design)["A"] == pytest.approx(0.4 / 2 + 0.064 / 2)


def test_stack_screw_and_nut(design, lay):
    hw = design.hardware
    sc, nut = el.shoulder_screw(8.0), el.locknut("M6")
    car, pl, tp = (lay.parts[n] for n in ("carrier", "planet", "tracer_plate"))
    screw = lay.parts["pin_A"]
    assert screw.spec.kind == "iso7379" and screw.spec.designation.startswith("ISO 7379 8x")
    step = car.z + car.height
    stack = tp.z + tp.height - step           # planet, plate and the gaps on the shoulder
    L = screw.spec.length
    assert L >= stack + hw.shoulder_play - 1e-9
    shorter = [x for x in el.screw_lengths("iso7379") if sc.short <= x < L]
    assert not shorter or shorter[-1] < stack + hw.shoulder_play
    head_under = screw.z + screw.height - sc.k
    assert head_under == pytest.approx(step + L)
    hs = lay.parts.get("head_spacer_A")
    fill = hs.height if hs is not None else 0.0
    assert head_under - (tp.z + tp.height) - fill == pytest.approx(hw.shoulder_play)
    # the thread through the carrier's ISO 273 close hole, the locknut on its bottom face with
    # a pitch of thread beyond it
    hole = next(h for h in car.spec.holes if h.role == "planet pin")
    assert hole.d == pytest.approx(6.4) and hole.kind == "through"
    n = lay.parts["locknut_A"]
    assert n.height == nut.h and n.z + n.height == pytest.approx(car.z)
    assert n.z - screw.z >= 1.0 - 1e-9
    assert n.z > 0.0                        # above the base's top face
    assert n.motion.rides_link and tuple(n.spec.at) == (design.linkage.ring_radius / 2, 0.0)
    # planet and plate bored for the shoulder (8 H7 mean), the planet's own bore too
    assert pl.spec.kwargs()["bore_diameter"] == pytest.approx(8.0075)
    assert lay.extra["shoulder_screws"]["A"]["play"] == pytest.approx(hw.shoulder_play)


def test_pin_rating_uses_shoulder_and_thread(design, lay):
    from cadgen import api
    res = api.analyze_loads(design, None)
    rows = {r.mode: r for r in res.ratings if r.part == "pin_A"}
    assert {"shear", "bending (shoulder)", "bending (thread)"} <= set(rows)
    F = max(abs(x) for x in res.ks.joints["A"])
    # ISO 898-1 table: stress area of M6 x 1 = 20.1 mm^2
    assert rows["shear"].value == pytest.approx(F / 20.1, rel=2e-3)
    car, pl = lay.parts["carrier"], lay.parts["planet"]
    z_c, z_p = car.z + car.height / 2, pl.z + pl.height / 2
    d_s = math.sqrt(4 * 20.1 / math.pi)
    assert rows["bending (thread)"].value == pytest.approx(32 * F * (z_p - z_c) / (math.pi * d_s ** 3), rel=3e-3)
    step = car.z + car.height
    assert rows["bending (shoulder)"].value == pytest.approx(32 * F * (z_p - step) / (math.pi * 8 ** 3), rel=1e-9)


@pytest.mark.parametrize("over, key, text", [
    ({"hardware.pin_diameter": 7}, "hardware.pin_diameter", "6.5, 8, 10"),
    ({"hardware.link_thickness": 5}, "hardware.link_thickness", "<= 4"),
    ({"hardware.pin_extension": "{A = 5.0}"}, "hardware.pin_extension.A", "shoulder screw"),
])
def test_bad_cardan_shoulder_input_exit_2(over, key, text):
    args = ["analyze", str(CARDAN)]
    for k, v in {**SETS, **over}.items():
        args += ["--set", f'{k}="{v}"' if isinstance(v, str) and not v.startswith("{") else f"{k}={v}"]
    r = subprocess.run([sys.executable, "-m", "cadgen.cli", *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=300)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and text in lines[0] and "Traceback" not in r.stderr


def test_cardan_shoulder_passes_check_and_bom_counts(design, lay, tmp_path_factory):
    from cadgen import api
    out = shared_cache(tmp_path_factory.mktemp("cardan_shoulder"))
    rep = api.check(design, out, poses=90)
    assert rep.passed, [f"{v.check} {v.subject}: {v.message}" for v in rep.failures()]
    subjects = {s for v in rep.verdicts for s in v.subject.split("|")}
    assert {"locknut_A", "pin_A"} <= subjects
    api.build(design, out, formats=("step",))
    bom = json.loads((out / design.name / "bom.json").read_text())
    rows = {r["designation"]: r for r in bom["items"] if r["make_buy"] == "bought"}
    for part in ("pin_A", "locknut_A"):
        des = lay.parts[part].spec.designation
        assert rows[des]["quantity"] == sum(1 for p in lay.parts.values()
                                            if getattr(p.spec, "designation", "") == des)


def test_locknut_over_the_base_names_hub_length(tmp_path):
    """A thin gap and a short cross-pinned hub put the thread's end (b = 11 mm down from the
    carrier's top) into the base: refused naming hardware.hub_length with the least value, and
    that value lays out with the thread's end min_clearance + 2 mesh_linear above the base."""
    over = {**SETS, "hardware.layer_gap": 0.6, "hardware.pin_protrusion": 0.3,
            "hardware.drive": "cross_pin", "hardware.hub_length": 9}
    args = ["check", str(CARDAN), "-o", str(tmp_path)]
    for k, v in over.items():
        args += ["--set", f'{k}="{v}"' if isinstance(v, str) else f"{k}={v}"]
    r = subprocess.run([sys.executable, "-m", "cadgen.cli", *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    line = r.stderr.strip().splitlines()[-1]
    assert "hardware.hub_length" in line and ">= 10.7" in line
    d = load_design(CARDAN, {**over, "hardware.hub_length": 10.7})
    L = layout(d)
    sc = el.shoulder_screw(8.0)
    car = L.parts["carrier"]
    thread_end = car.z + car.height - sc.b
    assert thread_end == pytest.approx(L.parts["pin_A"].z)
    assert thread_end >= d.checks.min_clearance + 2 * d.checks.mesh_linear - 1e-9
    assert not list(tmp_path.iterdir())          # nothing written


def test_sizing_maps_the_screw_and_cross_pin_ratings(design):
    """`cadgen size` grows the pin for a shoulder screw's shear or bending (either section) and
    the shaft for a cross pin's shear (its auto diameter is 0.3 x the shaft's)."""
    from cadgen.loads.sizing import key_of
    from cadgen.loads.strength import Rating
    for mode in ("shear", "bending (shoulder)", "bending (thread)"):
        r = Rating(element="pin A", part="pin_A", mode=mode, value=1.0, unit="MPa", at_deg=0.0,
                   static_safety=1.0, fatigue_safety=1.0, limit=1.0)
        assert key_of(r, design) == "hardware.pin_diameter"
    r = Rating(element="drive cross pin", part="cross_pin_O", mode="double shear", value=1.0,
               unit="MPa", at_deg=0.0, static_safety=1.0, fatigue_safety=1.0, limit=1.0)
    assert key_of(r, load_design(CARDAN, {**SETS, "hardware.drive": "cross_pin"})) == "hardware.shaft_diameter"

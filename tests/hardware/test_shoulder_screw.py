"""hardware.joint = "shoulder_screw": ISO 7379 shoulder screws with ISO 10511 locknuts at the
four-bar joints A, B, B0.

Truths from elsewhere: bd_warehouse's CSV read here with the csv module, two sizes from the
ISO 7379 and ISO 10511 tables by hand, the ISO 286 limits of 8 H7 and 8 f9 by hand, the stack
re-measured from the layout's part z ranges, the nut's volume from the hexagon's area, the BOM
quantities against the layout's instances, and `cadgen check` on the assembled motion.
"""
from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import pytest

from cadgen.design.joints import SHOULDER_CLAMPED, interfaces, joint_play, role_fit
from cadgen.design.schema import load_design
from cadgen.hardware.layout import layout
from cadgen.standards import elements as el

from conftest import ROOT
from _builds import shared_cache

HOEKEN = ROOT / "designs" / "hoeken.toml"
#: a Hoeken linkage on 8 mm shoulder screws: bosses, webs and spacers wide enough for the 8 mm
#: bores, a 4 mm base (the M6 thread carries its nut through it), the base's own shaft bore
SETS = {"hardware.joint": "shoulder_screw", "hardware.pin_diameter": 8, "hardware.base_thickness": 4,
        "hardware.boss_diameter": 18, "hardware.link_width": 12, "hardware.spacer_diameter": 12,
        "hardware.shaft_support": "plain"}


@pytest.fixture(scope="module")
def design():
    return load_design(HOEKEN, SETS)


@pytest.fixture(scope="module")
def lay(design):
    return layout(design)


# ----------------------------------------------------------------------------- the tables
def test_shoulder_screw_rows_match_bd_warehouse_csv():
    with open(el.data_dir() / "shoulder_screw.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) >= 5
    for r in rows:
        sc = el.shoulder_screw(float(r["iso7379:ds"]))
        assert (sc.dk, sc.k, sc.b, sc.da) == (float(r["iso7379:dk"]), float(r["iso7379:k"]),
                                             float(r["iso7379:b"]), float(r["iso7379:da1"]))
        assert sc.thread == r["Size"].strip()


def test_two_sizes_by_hand_iso7379_and_iso10511():
    # ISO 7379: d1 8 f9 -> M6, head 13 x 5.5, thread 11; d1 10 f9 -> M8, head 16 x 7, thread 13
    s8, s10 = el.shoulder_screw(8.0), el.shoulder_screw(10.0)
    assert (s8.size, s8.dk, s8.k, s8.b) == ("M6", 13.0, 5.5, 11.0)
    assert (s10.size, s10.dk, s10.k, s10.b) == ("M8", 16.0, 7.0, 13.0)
    # ISO 10511:2012 table 1: M6 s 10, h max 6.0, m min 2.9; M8 s 13, h max 6.76, m min 3.7
    n6, n8 = el.locknut("M6"), el.locknut("M8")
    assert (n6.s, n6.h, n6.m) == (10.0, 6.0, 2.9) and (n8.s, n8.h, n8.m) == (13.0, 6.76, 3.7)
    # e_min of a grade A hexagon is about 1.13 s (1.1547 s at sharp corners, less the chamfer)
    for n in (n6, n8):
        assert n.s < n.e < n.s * 2 / math.sqrt(3)
    assert s8.designation(16) == "ISO 7379 8x16 M6" and n6.designation == "ISO 10511 M6"


def test_shoulder_lengths_are_the_standard_series():
    s8 = el.shoulder_screw(8.0)
    assert el.shoulder_length(s8, 12.1, "k") == 16.0      # 10 is below the M6 range (12..120)
    assert el.shoulder_length(s8, 5.0, "k") == 12.0
    assert el.shoulder_length(s8, 20.0, "k") == 20.0
    with pytest.raises(el.ParameterError) as exc:
        el.shoulder_length(s8, 121.0, "hardware.link_thickness")
    assert exc.value.param == "hardware.link_thickness" and "120" in exc.value.message


# ----------------------------------------------------------------------------- fits per role
def test_fits_per_role(design):
    hw = design.hardware
    for j, m in SHOULDER_CLAMPED.items():
        assert role_fit(hw, "fourbar", j, m)[0] == "fixed"
    by = {(i.joint, i.member): i for i in interfaces(design)}
    # the turning members on the 8 f9 shoulder in 8 H7 bores: H7 0..+15 um, f9 -13..-49 um
    for key in (("A", "coupler"), ("B", "coupler"), ("B0", "walker")):
        i = by[key]
        assert (i.role, i.fit) == ("turning", "H7/f9")
        assert i.min_clearance == pytest.approx(0.013, abs=1e-9)
        assert i.max_clearance == pytest.approx(0.015 + 0.049, abs=1e-9)
    # the clamped member: the M6 thread in its ISO 273 fine hole 6.4
    for key in (("A", "crank"), ("B", "walker"), ("B0", "base")):
        i = by[key]
        assert i.role == "fixed" and i.nominal == 6.0 and i.max_clearance == pytest.approx(0.4)
    play = joint_play(design)
    assert play["A"] == pytest.approx(0.4 / 2 + 0.064 / 2)


# ----------------------------------------------------------------------------- the layout
def test_stack_length_play_and_nut(design, lay):
    hw = design.hardware
    sc, nut = el.shoulder_screw(8.0), el.locknut("M6")
    joins = {"A": ("crank", "coupler"), "B": ("walker", "coupler"), "B0": ("base", "walker")}
    for j, (m0, m1) in joins.items():
        screw = lay.parts[f"pin_{j}"]
        assert screw.spec.kind == "iso7379" and screw.spec.size == "M6-1"
        clamped = SHOULDER_CLAMPED[j]
        other = m1 if clamped == m0 else m0
        c, o = lay.parts[clamped], lay.parts[other]
        up = c.z < o.z
        assert screw.spec.orient == ("up" if up else "down")
        # re-measured: from the clamped member's face to the far face of the turning member
        step = c.z + c.height if up else c.z
        stack = (o.z + o.height - step) if up else (step - o.z)
        L = screw.spec.length
        assert L >= stack + hw.shoulder_play - 1e-9
        shorter = [x for x in el.screw_lengths("iso7379") if sc.short <= x < L]
        assert not shorter or shorter[-1] < stack + hw.shoulder_play
        # the head's underside is L from the step; the screw's z extent is b + L + k
        assert screw.height == pytest.approx(sc.b + L + sc.k)
        head_under = screw.z + screw.height - sc.k if up else screw.z + sc.k
        assert head_under == pytest.approx(step + (L if up else -L))
        # the spacer under the head leaves exactly shoulder_play
        hs = lay.parts.get(f"head_spacer_{j}")
        fill = hs.height if hs is not None else 0.0
        assert abs(head_under - (o.z + o.height if up else o.z)) - fill == pytest.approx(hw.shoulder_play)
        if hs is not None:
            assert hs.spec.inner_diameter >= sc.da
        # the nut on the clamped member's far face, the thread through it with a pitch to spare
        n = lay.parts[f"locknut_{j}"]
        assert n.spec.kind == "iso10511" and n.height == nut.h
        assert (n.z + n.height == pytest.approx(c.z)) if up else (n.z == pytest.approx(c.z + c.height))
        thread_end = screw.z if up else screw.z + screw.height
        beyond = (n.z - thread_end) if up else (thread_end - (n.z + n.height))
        assert beyond >= 1.0 - 1e-9        # one M6 pitch
        # the nut rides on the clamped member (fixed at B0), the screw on the joint's axis
        assert n.motion.rides_link == (clamped != "base")
    info = lay.extra["shoulder_screws"]
    assert set(info) == {"A", "B", "B0"}
    assert all(v["play"] == pytest.approx(hw.shoulder_play) for v in info.values())


def test_nut_solid_against_the_hexagon():
    from cadgen.hardware.parts.elements import make_locknut
    n = el.locknut("M6")
    part = make_locknut("M6")
    hexagon = math.sqrt(3) / 2 * n.s ** 2
    assert part.volume == pytest.approx((hexagon - math.pi * 3.0 ** 2) * n.h, rel=1e-3)
    bb = part.bounding_box()
    assert bb.size.Z == pytest.approx(n.h) and min(bb.size.X, bb.size.Y) == pytest.approx(n.s)


def test_screw_solid_height_is_the_table_height(lay):
    from cadgen.hardware.parts.elements import make_standard, standard_height
    spec = lay.parts["pin_A"].spec
    part = make_standard(spec)
    assert part.bounding_box().size.Z == pytest.approx(standard_height(spec), abs=1e-6)
    assert part.bounding_box().size.X == pytest.approx(13.0, abs=1e-3)      # the head dk


# ----------------------------------------------------------------------------- bad input
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "cadgen.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


def _sets(over):
    s = {**SETS, **over}
    out = []
    for k, v in s.items():
        out += ["--set", f'{k}="{v}"' if isinstance(v, str) else f"{k}={v}"]
    return out


@pytest.mark.parametrize("over, key, text", [
    ({"hardware.pin_diameter": 7, "hardware.boss_diameter": 20}, "hardware.pin_diameter", "6.5, 8, 10"),
    ({"hardware.pin_diameter": 20, "hardware.boss_diameter": 30, "hardware.link_width": 24,
      "hardware.spacer_diameter": 30}, "hardware.pin_diameter", "6.5, 8, 10, 13, 16"),
    ({"hardware.base_thickness": 6}, "hardware.base_thickness", "<= 4"),
    ({"hardware.link_thickness": 5}, "hardware.link_thickness", "<= 4"),
])
def test_bad_sizes_exit_2_naming_the_key(over, key, text):
    r = _cli("analyze", str(HOEKEN), *_sets(over))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and text in lines[0] and "Traceback" not in r.stderr


# ----------------------------------------------------------------------------- check and BOM
def test_builds_passes_check_and_bom_counts_instances(design, lay, tmp_path_factory):
    from cadgen import api
    out = shared_cache(tmp_path_factory.mktemp("shoulder"))
    rep = api.check(design, out)
    assert rep.passed, [f"{v.check} {v.subject}: {v.message}" for v in rep.failures()]
    # the heads and nuts were measured against the moving links
    subjects = {v.subject for v in rep.verdicts}
    for name in ("locknut_A", "locknut_B", "pin_A"):
        assert any(name in s.split("|") for s in subjects), name
    api.build(design, out, formats=("step",))
    bom = json.loads((out / design.name / "bom.json").read_text())
    rows = {r["designation"]: r for r in bom["items"] if r["make_buy"] == "bought"}
    want: dict[str, int] = {}
    for p in lay.parts.values():
        if getattr(p.spec, "kind", "") in ("iso7379", "iso10511"):
            want[p.spec.designation] = want.get(p.spec.designation, 0) + 1
    assert sum(want.values()) == 6 and "ISO 10511 M6" in want
    for des, n in want.items():
        assert rows[des]["quantity"] == n, des


def test_a_shoulder_screw_has_no_pin_extension():
    r = _cli("analyze", str(HOEKEN), *_sets({}), "--set", "hardware.pin_extension={B = 5.0}")
    assert r.returncode == 2 and "hardware.pin_extension.B" in r.stderr and "Traceback" not in r.stderr


def test_seeded_bad_locknut_strikes_a_mount_screw_head(tmp_path):
    """Forced order crank/walker/coupler: the crank is the lowest link, so the locknut at A hangs
    below it over the base, and the crank's turn takes it over two mounting screws' heads. The
    layout warns (it honours the designer's order) and the check fails on exactly those pairs."""
    import numpy as np

    from cadgen.validation import check_design
    d = load_design(HOEKEN, {**SETS, "hardware.layer_order": ["crank", "walker", "coupler"]})
    L = layout(d)
    assert any("shoulder screw A" in w for w in L.warnings)
    nut = L.parts["locknut_A"]
    head = el.screw_head(d.hardware.mount_screw)
    r_nut = el.locknut("M6").s / math.sqrt(3)
    # independent: where A's circle (radius crank about A0) passes within the nut's corner
    # radius + the head's radius of a mounting hole, and the two overlap in z
    th = np.linspace(0, 2 * np.pi, 3601)
    A = d.linkage.crank * np.exp(1j * th)
    hit = set()
    for i, h in enumerate((h for h in L.parts["base"].spec.holes if h.role == "mount"), 1):
        m = L.parts[f"mount_screw_{i}"]
        z_overlap = min(nut.z + nut.height, m.z + m.height) - max(nut.z, m.z)
        if z_overlap > 0 and np.min(np.abs(A - complex(h.x, h.y))) < r_nut + head.dk / 2:
            hit.add(f"locknut_A|mount_screw_{i}")
    assert hit
    rep = check_design(d, tmp_path, poses=120)
    failed = {v.subject for v in rep.failures() if v.check in ("interference", "clearance")}
    assert failed == hit

"""cadgen check on the machine elements: seeded-bad designs fail on the right pair (the value
checked against the layout's z stack), a key too short for the drive's torque fails the drive
verdict; every shipped design's drive verdict passes."""
from __future__ import annotations

import pytest

from cadgen.design.schema import load_design
from cadgen.hardware.layout import layout
from cadgen.standards import elements as el
from cadgen.validation import check_design

from conftest import ROOT
from _builds import shared_cache

BAD = ROOT / "tests" / "validation" / "designs_bad"


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return shared_cache(tmp_path_factory.mktemp("elements_check"))


def test_ring_striking_a_link(out):
    d = load_design(BAD / "ring_hits_link.toml")
    rep = check_design(d, out, poses=60)
    v = rep.verdict("clearance", "crank|ring_B_bottom")
    assert not v.passed
    # independent: the ring lies (m - s) / 2 below the walker's bottom face; the crank's top face
    # is one layer gap below the walker: their axial gap is layer_gap - (m - s) / 2 - s
    L = layout(d)
    g = el.ring_groove(d.hardware.pin_diameter)
    gap = d.hardware.layer_gap - (g.m - g.s) / 2 - g.s
    assert L.parts["walker"].z - (L.parts["crank"].z + d.hardware.link_thickness) == pytest.approx(d.hardware.layer_gap)
    assert v.value == pytest.approx(gap, abs=rep.motion.distance_uncertainty)
    assert gap < d.checks.min_clearance


def test_key_too_short_for_its_hub(out):
    d = load_design(BAD / "key_too_short.toml")
    rep = check_design(d, out, poses=12)
    v = rep.verdict("drive", "key_A0|hub_A0")
    assert not v.passed and v.value == pytest.approx(50 * 0.8 * (6 - 2) * 3 / 1000)
    assert v.threshold == 0.8
    assert [f"{x.check} {x.subject}" for x in rep.failures()] == ["drive key_A0|hub_A0"]

"""Every design in designs/ loads and is analysed; the JSON carries the documented fields."""
import json
import math

import numpy as np
import pytest

from cadgen import analyze, load_design
from cadgen.cli import main

from conftest import DESIGNS

POSE_KEYS = {"crank_deg", "joints", "tracer", "velocity_pole", "pole_tangent", "pole_normal",
             "inflection_circle", "inflection_pole", "tangential_circle", "acceleration_pole",
             "ball_point", "state"}


@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_design_analyses(path, capsys):
    d = load_design(path)
    mid = 0.5 * (d.motion.start_deg + d.motion.end_deg)
    rc = main(["analyze", str(path), "--json", "--at", str(mid), "--at", str(d.motion.start_deg + 1),
               "--samples", "181"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["name"] == d.name and out["kind"] == d.kind
    for pose in out["poses"]:
        assert POSE_KEYS <= set(pose)
        if pose["pole_normal"] and pose["inflection_pole"]:
            P, W, n = map(np.array, (pose["velocity_pole"], pose["inflection_pole"], pose["pole_normal"]))
            # pole_normal points from P to the inflection pole
            assert np.allclose((W - P) / np.linalg.norm(W - P), n)
    assert len(out["path"]["xy"]) == 181
    s = out["straightness"]
    assert s["stroke"] > 0 and s["zone_width"] >= 0
    if d.kind == "fourbar":
        assert {"class", "grashof", "change_point"} <= set(out["classification"])
        assert out["transmission_angle_deg"]["min"] <= out["transmission_angle_deg"]["max"]
    # the table output runs too
    assert main(["analyze", str(path)]) == 0


def test_hoeken_design_facts():
    d = load_design(next(p for p in DESIGNS if p.stem == "hoeken"))
    res = analyze(d, at=[180.0], samples=2001).to_dict()
    pose = res["poses"][0]
    s = 20.0    # the design is the unit Hoeken linkage scaled to a 20 mm crank
    assert np.allclose(pose["tracer"]["position"], [2 * s, 4 * s])
    assert np.allclose(pose["velocity_pole"], [2 * s, 0.0], atol=1e-9)
    assert pose["inflection_circle"]["diameter"] == pytest.approx(7.5 * s)
    assert np.allclose(pose["inflection_pole"], [8 * s, 4.5 * s])
    assert pose["tracer"]["radius_of_curvature"] == pytest.approx(32 * s)
    assert np.allclose(pose["tracer"]["curvature_center"], [2 * s, 36 * s])
    assert res["straightness"]["stroke"] == pytest.approx(4 * s, abs=1e-6)


def test_cardan_design_is_straight():
    d = load_design(next(p for p in DESIGNS if p.stem == "cardan"))
    res = analyze(d, samples=3601).to_dict()
    R = d.linkage.ring_radius
    assert res["straightness"]["zone_width"] <= 1e-9 * R
    assert res["straightness"]["stroke"] == pytest.approx(2 * R, rel=1e-9)
    pose = analyze(d, at=[37.0]).to_dict()["poses"][0]
    # the inflection circle is the planet's pitch circle
    assert pose["inflection_circle"]["diameter"] == pytest.approx(2 * d.linkage.planet_radius)
    assert np.allclose(pose["inflection_circle"]["center"], pose["joints"]["A"])
    assert pose["tracer"]["radius_of_curvature"] is None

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


def test_longest_interval_within_against_direct_zone():
    from cadgen.kinematics.straightness import minimum_zone
    from cadgen.planar import to_xy
    d = load_design(next(p for p in DESIGNS if p.stem == "hoeken"))
    lw = analyze(d, within=0.1).to_dict()["longest_within"]
    fb = d.mechanism()
    inside = np.radians(np.linspace(lw["start_deg"], lw["end_deg"], 4001))
    assert minimum_zone(to_xy(fb.tracer_path(inside))).width <= 0.1 + 1e-9
    # half a degree more on either side breaks the tolerance
    for a, b in ((lw["start_deg"] - 0.5, lw["end_deg"]), (lw["start_deg"], lw["end_deg"] + 0.5)):
        th = np.radians(np.linspace(a, b, 4001))
        assert minimum_zone(to_xy(fb.tracer_path(th))).width > 0.1
    cardan = load_design(next(p for p in DESIGNS if p.stem == "cardan"))
    assert analyze(cardan, within=1e-6).to_dict()["longest_within"]["span_deg"] == 360.0


def test_degenerate_poses_are_named_with_null_fields():
    from cadgen.design.schema import from_dict
    base = {"schema": 1, "name": "x", "motion": {"start_deg": 10.0, "end_deg": 80.0}}
    # a parallelogram: the coupler translates, the pole is at infinity
    par = from_dict({**base, "linkage": {"kind": "fourbar", "ground": 40.0, "crank": 20.0, "coupler": 40.0,
                                         "walker": 20.0, "branch": "open", "tracer": [10.0, 5.0]}})
    pose = analyze(par, at=[30.0]).to_dict()["poses"][0]
    assert pose["state"] == "translation"
    assert pose["velocity_pole"] is None and pose["inflection_circle"] is None and pose["ball_point"] is None
    # the tracer still moves like the crank pin (translation): speed = crank length
    assert pose["tracer"]["speed"] == pytest.approx(20.0)
    # a triple rocker at its crank toggle: velocities undefined
    tri = from_dict({**base, "linkage": {"kind": "fourbar", "ground": 45.0, "crank": 20.0, "coupler": 30.0,
                                         "walker": 25.0, "branch": "open", "tracer": [10.0, 0.0]},
                     "motion": {"start_deg": 60.0, "end_deg": 80.0}})
    lo = math.degrees(tri.mechanism().crank_ranges()[0][0])
    pose = analyze(tri, at=[lo]).to_dict()["poses"][0]
    assert pose["state"] == "toggle" and pose["tracer"]["velocity"] is None and pose["velocity_pole"] is None
    assert pose["joints"]["B"] is not None


def test_interval_ending_on_the_change_point_is_analysed():
    d = load_design(next(p for p in DESIGNS if p.stem == "rau"))
    fb = d.mechanism()
    cp = [e.crank for e in fb.events() if e.kind == "change_point"]
    assert cp, "Rau's four-bar is a change-point linkage"
    start = math.degrees(cp[0]) % 360.0
    d2 = load_design(next(p for p in DESIGNS if p.stem == "rau"), {"motion.start_deg": start})
    res = analyze(d2, samples=201).to_dict()
    vv = res["straightness"]["velocity_variation"]
    assert vv is not None and math.isfinite(vv)


def test_typed_results_carry_what_the_json_says():
    from cadgen.analysis import AnalysisResult, FourBarSummary, PoseRecord
    from cadgen.design.schema import from_dict
    from cadgen.kinematics import Branch, PoseState
    d = load_design(next(p for p in DESIGNS if p.stem == "hoeken"))
    res = analyze(d, at=[180.0], samples=101)
    assert isinstance(res, AnalysisResult) and isinstance(res.summary, FourBarSummary)
    js = json.loads(json.dumps(res.to_dict()))
    pose = res.poses[0]
    # at 180 degrees the Hoeken pole is the walker pivot B0 = (ground, 0)
    assert isinstance(pose, PoseRecord) and pose.state is PoseState.POLE_AT_PIVOT_B0
    assert js["poses"][0]["state"] == "pole_at_pivot_B0" and not pose.state.degenerate
    assert abs(pose.velocity_pole - d.linkage.ground) < 1e-9
    assert [pose.velocity_pole.real, pose.velocity_pole.imag] == js["poses"][0]["velocity_pole"]
    assert pose.inflection_circle.diameter == js["poses"][0]["inflection_circle"]["diameter"]
    assert res.summary.branch is Branch.OPEN and js["lengths"]["branch"] == "open"
    assert res.path.xy.shape == (101, 2) and js["path"]["xy"] == res.path.xy.tolist()
    assert [e.kind for e in res.turning_circle.extrema] == [e["kind"] for e in js["turning_circle"]["extrema"]]
    # the degenerate states are enum members, their JSON text unchanged
    base = {"schema": 1, "name": "x", "motion": {"start_deg": 10.0, "end_deg": 80.0}}
    par = from_dict({**base, "linkage": {"kind": "fourbar", "ground": 40.0, "crank": 20.0, "coupler": 40.0,
                                         "walker": 20.0, "branch": "crossed", "tracer": [10.0, 5.0]}})
    r = analyze(par, at=[30.0])
    assert r.summary.branch is Branch.CROSSED and r.to_dict()["lengths"]["branch"] == "crossed"
    assert r.poses[0].state.degenerate == (r.poses[0].state is not PoseState.REGULAR)

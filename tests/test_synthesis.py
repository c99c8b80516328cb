"""cadgen synth: specs, optimize / rau, re-verification of every written design, bad specs."""
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from cadgen import analyze, load_design
from cadgen.cli import main
from cadgen.errors import DesignError
from cadgen.kinematics import CardanPair, FourBar
from cadgen.kinematics.synthesis import LineProblem, best_tracer_lp, batch_pose, optimize_line, rau
from cadgen.synth_spec import load_spec, spec_from_dict

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "designs" / "specs"
NORTON = {180: 0.0963, 140: 0.0231, 100: 0.00476, 60: 0.00027}   # % straightness / stroke


def synth(capsys, spec, out, *extra):
    rc = main(["synth", str(spec), "-o", str(out), "--json", "--no-progress", *extra])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return json.loads(cap.out)


def check_written(path: Path, spec_path: Path, fig: dict):
    """The written design, re-loaded and re-analysed, meets its claims and the spec."""
    d = load_design(path)
    res = analyze(d).to_dict()
    spec = load_spec(spec_path)
    st = res["straightness"]
    assert st["zone_width"] == pytest.approx(fig["zone_width_mm"], rel=1e-6, abs=1e-12)
    assert st["stroke"] == pytest.approx(fig["stroke_mm"], rel=1e-9)
    fb = d.mechanism()
    fb.check_interval(d.motion.start, d.motion.end)
    c = spec.constraints
    if spec.line is not None:
        assert st["stroke"] == pytest.approx(spec.line["stroke"], rel=0.01)
        if spec.line["tolerance"] is not None:
            assert st["zone_width"] <= spec.line["tolerance"]
    L = {"crank": fb.crank, "coupler": fb.coupler, "walker": fb.walker, "ground": fb.ground}
    for n, v in c["fixed"].items():
        assert L[n] == pytest.approx(v, rel=1e-12)
    if c["length_step"]:
        for v in L.values():
            assert v / c["length_step"] == pytest.approx(round(v / c["length_step"]), abs=1e-9)
    if c["transmission"]:
        lo, hi = c["transmission"]
        th = np.linspace(0, 2 * math.pi, 7201) if c["transmission_over"] == "turn" else \
            np.linspace(d.motion.start, d.motion.end, 2001)
        mu = np.degrees(fb.transmission_angle(th))
        assert np.nanmin(mu) >= lo - 1e-6 and np.nanmax(mu) <= hi + 1e-6
    if c["crank_rotates"]:
        assert fb.crank_ranges() == [(0.0, 2 * math.pi)]
    if c["footprint"]:
        x0, y0, x1, y1 = c["footprint"]
        m = fb.motion(np.linspace(d.motion.start, d.motion.end, 721))
        pts = np.concatenate([m.A, m.B, m.tracer.position])
        assert pts.real.min() >= x0 and pts.real.max() <= x1
        assert pts.imag.min() >= y0 and pts.imag.max() <= y1
    return d, res


# ------------------------------------------------------------------------------ optimize
def test_hoeken140_beats_norton_and_is_verified(capsys, tmp_path):
    out = tmp_path / "h.toml"
    j = synth(capsys, SPECS / "hoeken140.toml", out)
    d, res = check_written(out, SPECS / "hoeken140.toml", j["figures"])
    st = res["straightness"]
    assert 100 * st["zone_width"] / st["stroke"] <= NORTON[140]
    # Hoeken family: walker = coupler, tracer on AB extended at 2 x coupler, window centred on 180
    fb = d.mechanism()
    assert fb.walker == fb.coupler and fb.tracer == (2 * fb.coupler, 0.0)
    assert 0.5 * (d.motion.start_deg + d.motion.end_deg) == pytest.approx(180.0)
    # Norton's row: ground/crank 2.5, coupler/crank 3.25 (our optimum is close)
    assert fb.ground / fb.crank == pytest.approx(2.5, abs=0.1)
    assert fb.coupler / fb.crank == pytest.approx(3.25, abs=0.1)


def test_same_seed_same_design(capsys, tmp_path):
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    synth(capsys, SPECS / "hoeken140.toml", a, "--seed", "5")
    synth(capsys, SPECS / "hoeken140.toml", b, "--seed", "5")
    assert tomllib.loads(a.read_text()) == tomllib.loads(b.read_text())


def test_general_four_bar_mid_row(capsys, tmp_path):
    """General four-bar, 100 deg window, lengths 0.3..8 crank, tracer within 10 crank of A."""
    out = tmp_path / "g.toml"
    j = synth(capsys, SPECS / "general100.toml", out)
    d, res = check_written(out, SPECS / "general100.toml", j["figures"])
    st = res["straightness"]
    assert 100 * st["zone_width"] / st["stroke"] <= NORTON[100]
    fb = d.mechanism()
    for v in (fb.coupler, fb.walker, fb.ground):
        assert 0.3 - 1e-9 <= v / fb.crank <= 8 + 1e-9
    assert math.hypot(*fb.tracer) <= 10 * fb.crank * (1 + 1e-9)


def test_constrained_guide(capsys, tmp_path):
    out = tmp_path / "c.toml"
    j = synth(capsys, SPECS / "constrained.toml", out)
    check_written(out, SPECS / "constrained.toml", j["figures"])


def test_points_with_timing(capsys, tmp_path):
    out = tmp_path / "p.toml"
    j = synth(capsys, SPECS / "points.toml", out)
    d = load_design(out)
    spec = load_spec(SPECS / "points.toml")
    X = d.mechanism().tracer_path(np.radians(spec.points["crank_deg"]))
    err = np.max(np.abs(X - np.array(spec.points["xy"])))
    assert err == pytest.approx(j["figures"]["max_point_error_mm"], rel=1e-6)
    assert err < 3.0      # five free points; a four-bar has six dimensions here
    mu = np.degrees(d.mechanism().transmission_angle(np.linspace(d.motion.start, d.motion.end, 501)))
    assert mu.min() >= 20 - 1e-6 and mu.max() <= 160 + 1e-6


def test_tracer_fit_is_exact_on_a_known_tracer():
    """The closed-form / LP tracer fit recovers the Hoeken tracer for Hoeken lengths."""
    a, b, c, d = 1.0, 3.25, 3.25, 2.5
    th = np.linspace(math.radians(110), math.radians(250), 201)
    A, e, ok = batch_pose(a, b, c, d, th, 1)
    w, ratio = best_tracer_lp(A, e)
    fb = FourBar(ground=d, crank=a, coupler=b, walker=c, tracer=(w.real, w.imag))
    from cadgen.kinematics.straightness import minimum_zone
    X = fb.tracer_path(th)
    z = minimum_zone(np.c_[X.real, X.imag])
    z_h = minimum_zone(np.c_[(A + 6.5 * e).real, (A + 6.5 * e).imag])
    assert z.width / z.stroke <= z_h.width / z_h.stroke * (1 + 1e-6)   # at least as straight
    assert z.width / z.stroke == pytest.approx(ratio, rel=2e-2)


def test_search_without_feasible_design_exits_1(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text((SPECS / "hoeken140.toml").read_text().replace(
        "window_deg = 140", "window_deg = 140\ntolerance = 1e-6"))
    out = tmp_path / "never.toml"
    rc = main(["synth", str(spec), "-o", str(out), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 1 and "nothing written" in err and not out.exists()


# ------------------------------------------------------------------------------ rau
def test_rau_design_file_matches_the_rau_method(capsys, tmp_path):
    out = tmp_path / "r.toml"
    j = synth(capsys, SPECS / "rau.toml", out)
    assert tomllib.loads(out.read_text()) == tomllib.loads((ROOT / "designs" / "rau.toml").read_text())
    d = load_design(ROOT / "designs" / "rau.toml")
    fb = d.mechanism()
    assert fb.classification().change_point
    fb.check_interval(d.motion.start, d.motion.end)     # one branch, change point not inside
    assert j["figures"]["rau"]["cardan_line_deviation_mm"] <= 0.05


@pytest.mark.parametrize("vertex,e", [("major", 12.0), ("minor", 6.0), ("minor", 36.0)])
def test_rau_deviation_against_cardan_pair(vertex, e):
    """Independent route: the FourBar path against CardanPair's exact line and path."""
    r = rau(ring_radius=48.0, e=e, vertex=vertex, tolerance=0.05)
    fb = FourBar(ground=r.ground, crank=r.crank, coupler=r.coupler, walker=r.walker,
                 branch=r.branch, tracer=r.tracer)
    # the linkage is Rau's: crank = r, coupler = e, walker = vertex curvature radius
    a_, b_ = 24.0 + e, abs(24.0 - e)
    assert r.walker == pytest.approx(b_ ** 2 / a_ if vertex == "major" else a_ ** 2 / b_)
    assert fb.classification().change_point
    t = np.linspace(0.0, r.span, 3001)
    X = fb.tracer_path(r.design_crank + t)
    cp = CardanPair(ring_radius=48.0, tracer=r.cardan_tracer)
    el = cp.ellipse()
    assert el["straight"]                              # the tracer is on the pitch circle
    thc = r.design_crank - r.rotation
    Xc = cp.tracer_path(thc + t) * np.exp(1j * r.rotation)
    u = np.exp(1j * (el["major_angle"] + r.rotation))
    dev = np.abs((X * np.conj(u)).imag)                # distance to the exact Cardan line
    assert np.max(np.abs((Xc * np.conj(u)).imag)) < 1e-9
    assert dev.max() <= 0.05 + 1e-6
    assert dev.max() == pytest.approx(r.line_deviation, abs=2e-4)
    assert np.abs(X[0] - Xc[0]) < 1e-9                 # same point at the design pose
    # near the design pose the line deviation grows like t^3 (measured, both vertices)
    small = np.abs((fb.tracer_path(r.design_crank + np.array([0.005, 0.01])) * np.conj(u)).imag)
    assert small[1] / small[0] == pytest.approx(8.0, rel=0.05)


# ------------------------------------------------------------------------------ bad specs
BASE = """schema = 1
name = "bad"
[synthesis]
method = "optimize"
[synthesis.line]
stroke = 100.0
window_deg = 120
"""


@pytest.mark.parametrize("patch,key", [
    ("window_deg = 120", "synthesis.line.window_deg"),                     # replaced below
    ("", "synthesis.constraints.ratio_bounds.ground"),
    ("", "synthesis.constraints.footprint"),
    ("", "synthesis.line.tolerance"),
    ("", "synthesis.constraints.transmission_deg"),
    ("", "synthesis.constraints.fixed.crank"),
    ("", "synthesis.line.window_fraction"),
    ("", "synthesis.lines"),
    ("", "synthesis.rau.e"),
    ("", "synthesis.method"),
])
def test_bad_spec_exit_2(tmp_path, capsys, patch, key):
    text = {
        "synthesis.line.window_deg": BASE.replace("window_deg = 120", "window_deg = 400"),
        "synthesis.constraints.ratio_bounds.ground":
            BASE + "[synthesis.constraints.ratio_bounds]\nground = [5.0, 2.0]\n",
        "synthesis.constraints.footprint": BASE + "[synthesis.constraints]\nfootprint = [-10, -10, 40, 40]\n",
        "synthesis.line.tolerance": BASE.replace("stroke = 100.0", "stroke = 100.0\ntolerance = 150"),
        "synthesis.constraints.transmission_deg": BASE + "[synthesis.constraints]\ntransmission_deg = [100, 80]\n",
        "synthesis.constraints.fixed.crank":
            BASE + "[synthesis.constraints]\n[synthesis.constraints.bounds]\ncrank = [5, 10]\n"
                   "[synthesis.constraints.fixed]\ncrank = 20\n",
        "synthesis.line.window_fraction": BASE.replace("window_deg = 120", "window_deg = 120\nwindow_fraction = 0.3"),
        "synthesis.lines": BASE.replace("[synthesis.line]", "[synthesis.lines]"),
        "synthesis.rau.e": 'schema = 1\nname = "r"\n[synthesis]\nmethod = "rau"\n[synthesis.rau]\n'
                           'ring_radius = 48.0\ne = 24.0\n',
        "synthesis.method": BASE.replace('method = "optimize"', 'method = "magic"'),
    }[key]
    p = tmp_path / "bad.toml"
    p.write_text(text)
    out = tmp_path / "out.toml"
    rc = main(["synth", str(p), "-o", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and key in err[0], err
    assert not out.exists()


def test_bad_spec_messages_say_why():
    with pytest.raises(DesignError, match="shorter than one turn"):
        spec_from_dict({"synthesis": {"line": {"stroke": 10.0, "window_deg": 361}}})
    with pytest.raises(DesignError, match="empty bounds"):
        spec_from_dict({"synthesis": {"line": {"stroke": 10.0, "window_deg": 100},
                                      "constraints": {"bounds": {"walker": [9.0, 3.0]}}}})
    with pytest.raises(DesignError, match="cannot fit"):
        spec_from_dict({"synthesis": {"line": {"stroke": 500.0, "window_deg": 100},
                                      "constraints": {"footprint": [-50, -50, 50, 50]}}})
    with pytest.raises(DesignError, match="exactly one target"):
        spec_from_dict({"synthesis": {}})
    with pytest.raises(DesignError, match="not a multiple"):
        spec_from_dict({"synthesis": {"line": {"stroke": 10.0, "window_deg": 100},
                                      "constraints": {"length_step": 0.5, "fixed": {"crank": 20.2}}}})


def test_every_example_spec_loads():
    for p in sorted(SPECS.glob("*.toml")):
        load_spec(p)

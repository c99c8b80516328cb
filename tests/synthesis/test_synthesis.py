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
from cadgen.synthesis import load_spec, rau, spec_from_dict
from cadgen.synthesis.kernels import batch_pose, best_tracer_lp

ROOT = Path(__file__).resolve().parents[2]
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
    got, ref = tomllib.loads(out.read_text()), tomllib.loads((ROOT / "designs" / "rau.toml").read_text())
    for table in ("linkage", "motion"):     # designs/rau.toml may add hardware tables of its own
        assert got[table] == ref[table]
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


def _play_by_fourbar(r, th, play, h=1e-5):
    """Independent route for the joint play: per pose, central differences of FourBar paths of
    the perturbed linkage (crank pivot + crank pin offsets make the crank vector, walker pivot +
    walker pin offsets move the walker pivot, re-framed so the walker pivot is on +x), the
    worst case normal to the exact Cardan line: sum_j delta_j |grad_j (n . X)|."""
    el = CardanPair(ring_radius=r.ring_radius, tracer=r.cardan_tracer).ellipse()
    n = 1j * np.exp(1j * (el["major_angle"] + r.rotation))

    def X(t, off):
        v = off["A0"] + off["A"] + r.crank * np.exp(1j * t)
        P = r.ground + off["B0"] + off["B"]
        fb = FourBar(ground=abs(P), crank=abs(v), coupler=r.coupler, walker=r.walker,
                     branch=r.branch, tracer=r.tracer)
        return np.exp(1j * np.angle(P)) * fb.tracer_path(np.array([np.angle(v) - np.angle(P)]))[0] \
            + off["T"]
    out = []
    zero = {k: 0j for k in play}
    for t in th:
        tot = 0.0
        for k in play:
            g = []
            for du in (1.0, 1j):
                ep, em = dict(zero), dict(zero)
                ep[k], em[k] = du * h, -du * h
                g.append(((X(t, ep) - X(t, em)) * np.conj(n)).real / (2 * h))
            tot += play[k] * math.hypot(*g)
        out.append(tot)
    return np.array(out)


def _dev(r, th):
    el = CardanPair(ring_radius=r.ring_radius, tracer=r.cardan_tracer).ellipse()
    u = np.exp(1j * (el["major_angle"] + r.rotation))
    return np.abs((r.fourbar().tracer_path(th) * np.conj(u)).imag)


@pytest.mark.parametrize("clearance", [0.001, 0.007])
def test_rau_interval_by_deviation_plus_joint_play(clearance):
    """The paper's criterion: line deviation + joint play <= tolerance over the interval, and
    widening it by 1 deg at either end breaks it (recomputed through FourBar, not joint_play)."""
    from cadgen.kinematics.joint_play import fourbar_play
    tol = 0.05
    play = fourbar_play(clearance)
    r = rau(ring_radius=48.0, e=6.0, vertex="minor", tolerance=tol, play=play)
    assert r.start_offset > math.radians(1.0)               # away from the change point
    assert 0 < r.usable and r.span < r.branch_limit         # one branch, change point not inside
    r.fourbar().check_interval(r.start, r.end)
    th = np.linspace(r.start, r.end, 161)
    tot = _dev(r, th) + _play_by_fourbar(r, th, play)
    assert tot.max() <= tol + 1e-6
    assert tot.max() == pytest.approx(r.budget, abs=1e-5)
    one = math.radians(1.0)
    for lo, hi in ((r.start - one, r.start), (r.end, r.end + one)):
        w = np.linspace(lo, hi, 41)
        assert (_dev(r, w) + _play_by_fourbar(r, w, play)).max() > tol
    # more play, a shorter interval; without play the deviation-only span
    r0 = rau(ring_radius=48.0, e=6.0, vertex="minor", tolerance=tol)
    assert r.usable < r0.span


def test_rau_clearance_spec_key(capsys, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text((SPECS / "rau.toml").read_text() + "clearance = 0.007\n")
    out = tmp_path / "r.toml"
    j = synth(capsys, spec, out)
    ra = j["figures"]["rau"]
    assert ra["clearance_mm"] == 0.007 and ra["joint_play_mm"]["A"] == pytest.approx(0.014)
    assert ra["deviation_plus_play_mm"] <= 0.05 + 1e-9
    i0, i1 = ra["interval_from_design_pose_deg"]
    assert i0 > 1.0 and ra["usable_span_deg"] == pytest.approx(i1 - i0)
    d = load_design(out)
    assert d.motion.start_deg == pytest.approx(ra["design_crank_deg"] + i0, abs=1e-6)
    bad = (SPECS / "rau.toml").read_text().replace("tolerance = 0.05", "span_deg = 30\nclearance = 0.01")
    with pytest.raises(DesignError, match="clearance"):
        spec_from_dict(tomllib.loads(bad))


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


# ------------------------------------------------------------------------------ ball
def _fd_curvature(fb, th, h=2e-3):
    """Path curvature of the tracer by central finite differences of FourBar.tracer_path."""
    k = np.arange(-2, 3)
    X = fb.tracer_path(np.asarray(th)[:, None] + h * k[None, :])
    d1 = (X[:, 0] - 8 * X[:, 1] + 8 * X[:, 3] - X[:, 4]) / (12 * h)
    d2 = (-X[:, 0] + 16 * X[:, 1] - 30 * X[:, 2] + 16 * X[:, 3] - X[:, 4]) / (12 * h * h)
    return (np.conj(d1) * d2).imag / np.abs(d1) ** 3


def test_ball_design_has_stationary_zero_curvature(capsys, tmp_path):
    out = tmp_path / "b.toml"
    j = synth(capsys, SPECS / "ball.toml", out)
    d = load_design(out)
    fb = d.mechanism()
    pose = math.radians(j["figures"]["ball"]["pose_deg"])
    assert 0.5 * (d.motion.start + d.motion.end) == pytest.approx(pose, abs=1e-9)
    assert d.motion.end_deg - d.motion.start_deg == pytest.approx(60.0, abs=1e-6)
    st = analyze(d).to_dict()["straightness"]
    assert st["stroke"] == pytest.approx(40.0, rel=0.01)
    # curvature and its derivative vanish at the pose (finite differences of the path);
    # compare with the crank joint's curvature scale 1/crank
    s = 0.01
    kap = _fd_curvature(fb, np.array([pose - s, pose, pose + s]))
    assert abs(kap[1]) * fb.crank < 1e-6
    assert abs((kap[2] - kap[0]) / (2 * s)) * fb.crank < 1e-5
    # ... while the second derivative does not (a generic Ball's point, not a higher one)
    assert abs((kap[2] - 2 * kap[1] + kap[0]) / s**2) * fb.crank > 1e-4
    # a point 2 % of the crank away from the tracer is visibly worse
    off = FourBar(ground=fb.ground, crank=fb.crank, coupler=fb.coupler, walker=fb.walker,
                  branch=fb.branch, tracer=(fb.tracer[0] + 0.02 * fb.crank, fb.tracer[1]))
    assert abs(_fd_curvature(off, np.array([pose]))[0]) * fb.crank > 1e-4


def test_ball_window_from_held_crank(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('schema = 1\nname = "bc"\n[synthesis]\nmethod = "ball"\nseed = 2\nmaxiter = 40\n'
                    '[synthesis.ball]\nstroke = 60.0\n[synthesis.constraints]\n'
                    'transmission_deg = [40, 140]\n[synthesis.constraints.fixed]\ncrank = 20.0\n'
                    '[synthesis.constraints.ratio_bounds]\ncoupler = [0.3, 5.0]\n'
                    'walker = [0.3, 5.0]\nground = [0.3, 5.0]\n')
    out = tmp_path / "bc.toml"
    synth(capsys, spec, out)
    j = synth(capsys, spec, tmp_path / "bc2.toml")          # same seed: same design, figures
    assert tomllib.loads((tmp_path / "bc2.toml").read_text()) == tomllib.loads(out.read_text())
    d, res = check_written(out, spec, j["figures"])
    assert d.mechanism().crank == 20.0
    assert res["straightness"]["stroke"] == pytest.approx(60.0, rel=0.01)


def test_ball_tracer_matches_fourbar_instant_geometry():
    from cadgen.kinematics.invariants import instant_geometry
    from cadgen.synthesis import ball_tracer
    rng = np.random.default_rng(3)
    for _ in range(5):
        b, c, d = rng.uniform(2.0, 4.0, 3)
        th = rng.uniform(0, 2 * math.pi)
        fb = FourBar(ground=d, crank=1.0, coupler=b, walker=c)
        m = fb.motion([th])
        if not m.regular[0]:
            continue
        U = instant_geometry(m.coupler).U
        w = ball_tracer(np.array([1.0]), b, c, d, th, 1)
        assert w[0] == pytest.approx(complex((U - m.A)[0] * np.exp(-1j * m.theta3[0])), abs=1e-9)


# ------------------------------------------------------------------------------ positions
def _world_point_check(j, spec, d):
    """Wanted points at the design pose: position, tangent and (FD) curvature on the FourBar."""
    fb = d.mechanism()
    po = j["figures"]["positions"]
    th = math.radians(po["design_crank_deg"])
    rot = np.exp(1j * math.radians(po["frame_rotation_deg"]))
    A0 = complex(*po["pivot_a_mm"])
    A, B, ok = fb.positions(np.array([th]))
    e = (B - A)[0] / fb.coupler
    out = {}
    for key in ("a", "b"):
        p = spec.positions[f"point_{key}"]
        w = ((p["at"] - A0) * np.conj(rot) - A[0]) / e            # its (u, v) on the coupler
        tr = FourBar(ground=fb.ground, crank=fb.crank, coupler=fb.coupler, walker=fb.walker,
                     branch=fb.branch, tracer=(w.real, w.imag))
        X = A0 + tr.tracer_path(np.array([th]))[0] * rot
        assert abs(X - p["at"]) < 1e-6
        h = 1e-4
        v = (tr.tracer_path(np.array([th + h]))[0] - tr.tracer_path(np.array([th - h]))[0]) * rot
        tan = complex(math.cos(p["tangent"]), math.sin(p["tangent"]))
        assert abs((np.conj(tan) * v).imag) / abs(v) < 1e-6
        sgn = 1.0 if (np.conj(tan) * v).real > 0 else -1.0
        out[key] = sgn * _fd_curvature(tr, np.array([th]))[0]
    return out


def test_positions_three_infinitely_close(capsys, tmp_path):
    out = tmp_path / "p.toml"
    j = synth(capsys, SPECS / "positions.toml", out)
    d = load_design(out)
    spec = load_spec(SPECS / "positions.toml")
    kap = _world_point_check(j, spec, d)
    assert kap["a"] == pytest.approx(1 / 20.0, rel=1e-5)          # circle of radius 20 mm
    assert abs(kap["b"]) < 1e-7                                    # straight line
    po = j["figures"]["positions"]
    assert po["pivot_b_mm"] == pytest.approx([80.0, -30.0])        # the given walker pivot
    assert po["pivot_a_mm"] == pytest.approx([-20.0, 0.0], abs=1e-12)   # circle centre
    d.mechanism().check_interval(d.motion.start, d.motion.end)


def test_positions_two_circles_and_a_joint(tmp_path, capsys):
    base = {"schema": 1, "name": "pp", "synthesis": {"method": "positions", "positions": {
        "point_a": {"at": [0.0, 0.0], "tangent_deg": 90.0, "path": "circle", "radius": 20.0},
        "point_b": {"at": [50.0, 10.0], "tangent_deg": 80.0, "path": "circle", "radius": -60.0}}}}
    import tomli_w
    p = tmp_path / "s.toml"
    p.write_text(tomli_w.dumps(base))
    j = synth(capsys, p, tmp_path / "o.toml")
    kap = _world_point_check(j, load_spec(p), load_design(tmp_path / "o.toml"))
    assert kap["a"] == pytest.approx(1 / 20, rel=1e-5) and kap["b"] == pytest.approx(-1 / 60, rel=1e-5)
    # a straight path guided through a given joint (its pivot by Euler-Savary)
    base["synthesis"]["positions"]["point_b"] = {"at": [40.0, 30.0], "tangent_deg": 10.0,
                                                 "path": "line", "joint": [100.0, -40.0]}
    p.write_text(tomli_w.dumps(base))
    j = synth(capsys, p, tmp_path / "o2.toml")
    kap = _world_point_check(j, load_spec(p), load_design(tmp_path / "o2.toml"))
    assert abs(kap["b"]) < 1e-7 and kap["a"] == pytest.approx(1 / 20, rel=1e-5)
    assert j["figures"]["positions"]["joint_b_mm"] == pytest.approx([100.0, -40.0])


def test_positions_finite_third(capsys, tmp_path):
    out = tmp_path / "f.toml"
    j = synth(capsys, SPECS / "positions_finite.toml", out)
    d = load_design(out)
    spec = load_spec(SPECS / "positions_finite.toml")
    _world_point_check(j, spec, d)
    po = j["figures"]["positions"]
    rot = np.exp(1j * math.radians(po["frame_rotation_deg"]))
    A0 = complex(*po["pivot_a_mm"])
    fb = d.mechanism()
    # position 3 is a pose of the linkage at one end of the motion interval
    hits = []
    for th in (d.motion.start, d.motion.end):
        A, B, ok = fb.positions(np.array([th]))
        hits.append(max(abs(A0 + A[0] * rot - spec.positions["finite"][0]),
                        abs(A0 + B[0] * rot - spec.positions["finite"][1])))
    assert min(hits) < 1e-6
    # each pivot is equidistant from positions 1-2 and 3 of its joint
    for key, i in (("a", 0), ("b", 1)):
        piv = complex(*po[f"pivot_{key}_mm"])
        assert abs(piv - spec.positions[f"point_{key}"]["at"]) == pytest.approx(
            abs(piv - spec.positions["finite"][i]), rel=1e-9)


POS = {"point_a": {"at": [0.0, 0.0], "tangent_deg": 90.0, "path": "circle", "radius": 20.0},
       "point_b": {"at": [40.0, 30.0], "tangent_deg": 10.0, "path": "line", "pivot": [80.0, -30.0]}}


@pytest.mark.parametrize("patch,key", [
    ({"point_b": {"at": [40.0, 30.0], "tangent_deg": 10.0, "path": "line"}}, "point_b.joint"),
    ({"point_b": {"at": [40.0, 30.0], "tangent_deg": 90.0, "path": "line", "pivot": [1, 1]}},
     "point_b.tangent_deg"),
    ({"point_a": {"at": [0.0, 0.0], "tangent_deg": 90.0, "path": "circle"}}, "point_a.radius"),
    ({"point_b": {"at": [0.0, 0.0], "tangent_deg": 10.0, "path": "line", "pivot": [1, 1]}}, "point_b.at"),
    ({"third": "finite", "point_a": {"at": [0.0, 0.0], "tangent_deg": 90.0},
      "point_b": {"at": [40.0, 30.0], "tangent_deg": 10.0}}, "finite"),
    ({"third": "finite", "point_b": {"at": [40.0, 30.0], "tangent_deg": 10.0}}, "point_a.path"),
    ({"window_deg": 400}, "window_deg"),
    ({"tracer": "c"}, "tracer"),
    ({"speed": 3}, "speed"),
])
def test_positions_bad_spec_exit_2(tmp_path, capsys, patch, key):
    import tomli_w
    pos = {k: dict(v) for k, v in POS.items()}
    pos.update(patch)
    data = {"schema": 1, "name": "bad", "synthesis": {"method": "positions", "positions": pos}}
    p = tmp_path / "bad.toml"
    p.write_text(tomli_w.dumps(data))
    out = tmp_path / "o.toml"
    rc = main(["synth", str(p), "-o", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    full = f"synthesis.positions.{key}"
    assert rc == 2 and len(err) == 1 and full in err[0], err
    assert not out.exists()
    with pytest.raises(DesignError, match=full.replace(".", r"\.")):
        from cadgen.synthesis import synthesize
        synthesize(spec_from_dict(data))


def test_positions_finite_not_rigid_and_ball_without_scale():
    pos = {"point_a": {"at": [0.0, 0.0], "tangent_deg": 90.0},
           "point_b": {"at": [50.0, 10.0], "tangent_deg": 80.0},
           "third": "finite", "finite": {"a": [3.0, 10.0], "b": [54.0, 20.0]}}
    from cadgen.synthesis import synthesize
    with pytest.raises(DesignError, match=r"synthesis\.positions\.finite\.b: .*rigid"):
        synthesize(spec_from_dict({"synthesis": {"method": "positions", "positions": pos}}))
    with pytest.raises(DesignError, match=r"synthesis\.ball\.window_deg"):
        spec_from_dict({"synthesis": {"method": "ball", "ball": {"stroke": 40.0}}})
    with pytest.raises(DesignError, match=r"synthesis\.ball\.stroke"):
        spec_from_dict({"synthesis": {"method": "ball", "ball": {"window_deg": 40.0}}})

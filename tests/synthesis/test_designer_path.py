"""The designer's path (issue 15, first half): requirements and placement, multi-start,
warnings, flags, did-you-mean, the cannot-assemble message, d_w at a translation."""
import json
import os
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from cadgen import load_design
from cadgen.analysis.envelope import Body, envelope, hull_box_distance
from cadgen.cli import build_parser, main
from cadgen.design import from_dict
from cadgen.errors import DesignError, RequirementFailed
from cadgen.kinematics import FourBar
from cadgen.synthesis import load_spec, synthesize
from _builds import shared_cache

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "designs" / "specs"
HOEKEN = ROOT / "designs" / "hoeken.toml"
CHEBYSHEV = ROOT / "designs" / "chebyshev.toml"


def run(capsys, *argv):
    rc = main(list(argv))
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


# ----------------------------------------------------------------------------- did you mean
def test_unknown_design_key_suggests_the_near_key(capsys):
    rc, _, err = run(capsys, "analyze", str(HOEKEN), "--set", "linkage.cranck=20")
    assert rc == 2 and "linkage.cranck: unknown key; did you mean 'crank'" in err
    rc, _, err = run(capsys, "analyze", str(HOEKEN), "--set", "hardware.pin_diamter=4")
    assert rc == 2 and "did you mean 'pin_diameter'" in err
    rc, _, err = run(capsys, "analyze", str(HOEKEN), "--set", "hardware.zzz=4")
    assert rc == 2 and err.strip().endswith("hardware.zzz: unknown key")


def test_unknown_spec_key_suggests_the_near_key(capsys):
    rc, _, err = run(capsys, "synth", str(SPECS / "hoeken140.toml"), "--set",
                     "synthesis.line.strok=70")
    assert rc == 2 and "synthesis.line.strok: unknown key; did you mean 'stroke'" in err


# ----------------------------------------------------------------------------- flags
@pytest.mark.parametrize("argv", [["build", "d.toml"], ["check", "d.toml"], ["report", "d.toml"],
                                  ["sweep", "d.toml", "--vary", "linkage.crank=1:2:2"],
                                  ["synth", "s.toml"], ["nomogram", "rau"]])
def test_out_and_output_are_one_flag(argv):
    p = build_parser()
    for flag in ("-o", "--out", "--output"):
        assert p.parse_args(argv + [flag, "X"]).out == "X"


def test_synth_without_output_prints_the_design(capsys, tmp_path):
    args = ["synth", str(SPECS / "hoeken140.toml"), "--no-progress", "--starts", "1",
            "--set", "synthesis.maxiter=40"]
    rc, out, err = run(capsys, *args)
    assert rc == 0 and "straightness" in err
    data = tomllib.loads(out)
    assert from_dict(data).name == "hoeken140"
    f = tmp_path / "h.toml"
    assert main(args + ["-o", str(f)]) == 0
    assert f.read_text() == out


def test_synth_json_on_failure_names_the_binding_requirement(capsys, tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text((SPECS / "plate.toml").read_text()
                    .replace("width = 200.0", "width = 100.0").replace("starts = 3", "starts = 1")
                    .replace("keepout = [[150.0, 0.0, 180.0, 30.0]]", "keepout = []"))
    rc, out, err = run(capsys, "synth", str(spec), "--json", "--no-progress")
    assert rc == 1 and "synthesis.plate binds" in err
    j = json.loads(out)
    assert j["ok"] is False and j["binding"]["requirement"] == "synthesis.plate"
    need_w = j["binding"]["needed_mm"][0]
    # independently: the compromise design's envelope at that orientation needs need_w
    d = from_dict(j["compromise"]["design"])
    e = envelope(d)
    assert e["plate_needed"]["width_mm"] == pytest.approx(need_w, abs=0.5)
    assert j["binding"]["short_mm"][0] == pytest.approx(need_w - 100.0, abs=1e-6)


def test_nomogram_refuses_set_and_window_for_other_charts(capsys, tmp_path):
    rc, _, err = run(capsys, "nomogram", "rau", "-o", str(tmp_path / "n"), "--set", "a.b=1")
    assert rc == 2 and "--set: nomogram reads no design" in err
    rc, _, err = run(capsys, "nomogram", "rau", "-o", str(tmp_path / "n"), "--window", "100")
    assert rc == 2 and "--window: applies to the hoeken chart only" in err
    assert not (tmp_path / "n").exists()


@pytest.mark.parametrize("extra, where", [
    (["--no-check", "--poses", "12"], "--poses: applies to the check"),
    (["--no-check", "--no-build", "--no-cache"], "--no-cache: applies to the build and the check"),
])
def test_report_refuses_options_that_do_not_apply(extra, where, capsys, tmp_path):
    rc, _, err = run(capsys, "report", str(HOEKEN), "-o", str(tmp_path), *extra)
    assert rc == 2 and where in err
    assert not any(tmp_path.iterdir())


def test_from_nomogram_refuses_set(capsys, tmp_path):
    rc, _, err = run(capsys, "synth", "--from-nomogram", "rau", "e_over_r=0.25", "span_deg=40",
                     "--set", "synthesis.seed=2")
    assert rc == 2 and "--set: a chart point has no spec keys" in err


@pytest.mark.parametrize("extra, where", [
    (["--samples", "5"], "--samples: is --variants in sweep"),
    (["--variants", "5"], "--variants: applies to --sample lhs only"),
    (["--seed", "3"], "--seed: applies to --sample lhs only"),
    (["--poses", "10"], "--poses: applies to the check step only"),
    (["--format", "step"], "--format: applies to the build step only"),
    (["--sample", "lhs"], "--variants: --sample lhs needs --variants M"),
    (["--scheduler", "tcp://127.0.0.1:1", "--jobs", "2"], "--jobs: sets the local process pool"),
])
def test_sweep_refuses_options_that_do_not_apply(extra, where, capsys, tmp_path):
    rc, _, err = run(capsys, "sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:3", "-o",
                     str(tmp_path), "--no-progress", *extra)
    assert rc == 2 and where in err, err
    assert not (tmp_path / "hoeken").exists()


# ----------------------------------------------------------------------------- messages
def test_cannot_assemble_lists_every_range_and_the_short_length(capsys):
    a, d, b, c = 20.0, 70.0, 50.0, 25.0
    rc, _, err = run(capsys, "analyze", str(HOEKEN), "--set", "motion.start_deg=0",
                     "--set", "motion.end_deg=360", "--set", f"linkage.ground={d}",
                     "--set", f"linkage.walker={c}")
    assert rc == 2
    # law of cosines: |A - B0| = b + c where cos t = (a^2 + d^2 - (b + c)^2) / (2 a d)
    t = math.degrees(math.acos((a * a + d * d - (b + c) ** 2) / (2 * a * d)))
    assert f"cannot be assembled for crank {t:.3f}..{360 - t:.3f} deg" in err
    assert f"assembles for 0.000..{t:.3f}, {360 - t:.3f}..360.000 deg" in err
    assert f"coupler + walker short by {(a + d) - (b + c):.4g} mm" in err


def test_dw_infinite_where_the_coupler_translates(capsys):
    # Hoeken over 60..270 deg: the coupler's angular velocity passes through 0 inside
    rc, out, _ = run(capsys, "analyze", str(HOEKEN), "--set", "motion.start_deg=60", "--json")
    assert rc == 0
    tc = json.loads(out)["turning_circle"]
    assert tc["max"] is None and len(tc["infinite_at_deg"]) == 1
    # independently: the coupler angle of the loop, by central differences, is stationary there
    fb = load_design(HOEKEN).mechanism()
    th = np.radians(np.linspace(60, 270, 20001))
    A, B, _ = fb.positions(th)
    ang = np.unwrap(np.angle(B - A))
    w = np.gradient(ang, th)
    i = np.nonzero(np.sign(w[:-1]) * np.sign(w[1:]) < 0)[0]
    assert len(i) == 1
    assert tc["infinite_at_deg"][0] == pytest.approx(math.degrees(th[i[0]]), abs=0.02)
    rc, out, _ = run(capsys, "analyze", str(HOEKEN), "--set", "motion.start_deg=60")
    assert re.search(r"max infinite at crank \d+\.\d+ deg \(the coupler translates there\)", out)


def test_within_angles_are_in_one_turn(capsys):
    rc, out, _ = run(capsys, "analyze", str(HOEKEN), "--within", "0.5")
    m = re.search(r"within 0.5 mm: crank ([\d.]+)\.\.([\d.]+) deg \(([\d.]+) deg\)", out)
    a, b, span = map(float, m.groups())
    assert 0 <= a < 360 and b == pytest.approx(a + span, abs=2e-3)


# ----------------------------------------------------------------------------- warnings
def test_warnings_transmission_and_toggle_near_the_interval(capsys):
    rc, out, _ = run(capsys, "analyze", str(CHEBYSHEV), "--json")
    w = json.loads(out)["warnings"]
    d = load_design(CHEBYSHEV).linkage
    a, b, c, g = d.crank, d.coupler, d.walker, d.ground
    # transmission angle at crank 40 deg by the law of cosines: s = |A - B0|
    s2 = a * a + g * g - 2 * a * g * math.cos(math.radians(40))
    mu = math.degrees(math.acos((b * b + c * c - s2) / (2 * b * c)))
    assert any(f"transmission angle falls to {mu:.1f} deg" in x for x in w), w
    # the crank's toggle where |A - B0| = c - b
    t = math.degrees(math.acos((a * a + g * g - (c - b) ** 2) / (2 * a * g)))
    assert any(f"a toggle at crank {t:.2f} deg is {40 - t:.2f} deg from the motion" in x for x in w)
    rc, out, _ = run(capsys, "analyze", str(HOEKEN), "--json")
    assert json.loads(out)["warnings"] == []        # Hoeken: 55..65 deg, no event near


def test_rau_requires_a_tolerance_or_span_and_warns_on_a_bare_span(tmp_path):
    text = (SPECS / "rau.toml").read_text()
    with pytest.raises(DesignError, match="synthesis.rau.tolerance: is required"):
        p = tmp_path / "r.toml"
        p.write_text(text.replace("tolerance = 0.05\n", ""))
        load_spec(p)
    p.write_text(text.replace("tolerance = 0.05", "span_deg = 30"))
    out = synthesize(load_spec(p))
    assert any("span_deg 30 deg without a tolerance" in x for x in out.figures["warnings"])


# ----------------------------------------------------------------------------- multi-start
def test_multistart_is_the_best_of_its_seeds_and_repeatable():
    spec = load_spec(SPECS / "general100.toml", {"synthesis.maxiter": 15, "synthesis.starts": 2})
    one = synthesize(spec)
    two = synthesize(spec)
    assert one.data == two.data
    st = one.figures["starts"]
    assert st["seeds"] == [spec.seed, spec.seed + 1]
    singles = {}
    for s in st["seeds"]:
        o = synthesize(load_spec(SPECS / "general100.toml", {"synthesis.maxiter": 15,
                                                             "synthesis.starts": 1,
                                                             "synthesis.seed": s}))
        singles[s] = o.figures["zone_width_mm"] / o.figures["stroke_mm"]
    assert st["best"] == pytest.approx(min(singles.values()), rel=1e-12)
    assert st["worst"] == pytest.approx(max(singles.values()), rel=1e-12)
    best_seed = min(singles, key=singles.get)
    assert f"written: seed {best_seed}" in " ".join(one.header)


def test_time_budget_stops_new_starts():
    spec = load_spec(SPECS / "hoeken140.toml", {"synthesis.maxiter": 20, "synthesis.starts": 5,
                                                "synthesis.time_budget_s": 1e-6})
    out = synthesize(spec)
    assert out.figures["starts"]["seeds"] == [spec.seed]          # the first start always runs
    assert out.figures["starts"]["planned"] == [spec.seed + k for k in range(5)]


# ----------------------------------------------------------------------------- placement
def test_hull_box_distance_against_brute_force():
    rng = np.random.default_rng(3)
    box = (10.0, -5.0, 20.0, 5.0)
    for k in (1, 2, 3):
        c = (rng.uniform(-30, 40, (200, k)) + 1j * rng.uniform(-30, 30, (200, k)))
        d = hull_box_distance(c, box)
        # brute force: points filling the hull (convex combinations) against points of the box
        wts = rng.dirichlet(np.ones(k), 4000) if k > 1 else np.ones((1, 1))
        hull = c @ wts.T                                         # (200, M)
        bx = np.clip(hull.real, box[0], box[2]) + 1j * np.clip(hull.imag, box[1], box[3])
        brute = np.abs(hull - bx).min(axis=1)
        assert np.all(d <= brute + 1e-9)                       # never more than a sampled gap
        assert np.all(brute - d <= 0.6 + 1e-9 if k > 1 else brute - d <= 1e-9)


def test_envelope_bounds_a_dense_sample():
    d = load_design(HOEKEN)
    e = envelope(d)
    fb = d.mechanism()
    th = np.linspace(d.motion.start, d.motion.start + 2 * math.pi, 40001)   # the crank turns fully
    T = fb.tracer_path(th)
    r = d.hardware.boss_diameter / 2
    x0, y0, x1, y1 = e["parts"]["coupler"]["box_mm"]
    pad = e["between_samples_mm"]
    assert T.real.min() - r >= x0 - pad - 1e-9 and T.real.max() + r <= x1 + pad + 1e-9
    assert T.imag.min() - r >= y0 - pad - 1e-9 and T.imag.max() + r <= y1 + pad + 1e-9
    assert T.imag.max() + r == pytest.approx(y1, abs=pad + 1e-6)


def test_requirement_driven_spec_fits_its_plate_and_passes_check(tmp_path):
    from cadgen import check
    from cadgen.hardware import layout
    out = synthesize(load_spec(SPECS / "plate.toml"))
    d = from_dict(out.data)
    hw = d.hardware
    assert hw.plate_size == (200.0, 200.0) and d.checks.tracer_tolerance == 0.4
    e = envelope(d)
    assert e["plate"]["fits"], e["plate"]
    assert all(k["clearance_mm"] > 0 for k in e["plate"]["keepouts"])
    # the stroke runs along the plate's x axis (orientation = "x")
    th = np.linspace(d.motion.start, d.motion.end, 201)
    T = d.mechanism().tracer_path(th) * np.exp(1j * math.radians(hw.plate_angle_deg))
    assert np.ptp(T.imag) < 0.05 and np.ptp(T.real) == pytest.approx(72.0, rel=0.01)
    # the base plate is the plate: its corner centres, back in the plate frame, are inset by R
    base = layout(d).parts["base"].spec
    R = hw.base_margin
    rot = np.exp(1j * math.radians(hw.plate_angle_deg))
    corners = sorted((round(z.real, 6), round(z.imag, 6)) for z in
                     (complex(*hw.plate_origin) + rot * complex(x, y) for x, y, _ in base.bosses))
    assert corners == sorted([(R, R), (200 - R, R), (200 - R, 200 - R), (R, 200 - R)])
    rep = check(d, shared_cache(tmp_path / "out"), poses=24, plot=False)
    v = [x for x in rep.verdicts if x.check == "tracer_tolerance"]
    assert v and v[0].passed and rep.passed, [x.check for x in rep.failures()]
    # the check measures the plate on the meshes: it agrees with the envelope's bound
    pv = [x for x in rep.verdicts if x.check == "plate"][0]
    assert pv.passed
    pad = e["between_samples_mm"] + pv.detail["between_poses_mm"]
    for side, s in e["plate"]["edge_slack_mm"].items():
        mesh = pv.detail["edge_slack_mm"][side]
        assert s + hw.base_margin <= mesh + pad + 1e-6          # the envelope is a bound
        assert s + hw.base_margin == pytest.approx(mesh, abs=pad + 0.05)


def test_keepout_entered_is_reported_and_fails_the_plate():
    d = load_design(HOEKEN, {"hardware.plate_size": [200, 200], "hardware.plate_origin": [50, 60],
                             "hardware.plate_keepout": [[100, 120, 120, 160]]})
    e = envelope(d)
    k = e["plate"]["keepouts"][0]
    assert not e["plate"]["fits"] and k["clearance_mm"] < 0 and k["part"] == "coupler"
    # independently: the tracer's boss enters the box (plate frame) at some crank angle
    fb = d.mechanism()
    T = fb.tracer_path(np.linspace(0, 2 * math.pi, 3601)) + complex(50, 60)
    r = d.hardware.boss_diameter / 2
    dx = np.maximum(np.maximum(100 - T.real, 0), T.real - 120)
    dy = np.maximum(np.maximum(120 - T.imag, 0), T.imag - 160)
    assert np.min(np.hypot(dx, dy)) - r < 0


def test_plate_keys_need_a_plate_and_hold_the_pivots():
    with pytest.raises(DesignError, match="hardware.plate_keepout: needs hardware.plate_size"):
        load_design(HOEKEN, {"hardware.plate_keepout": [[0, 0, 1, 1]]})
    with pytest.raises(DesignError, match="hardware.plate_origin: puts the fixed pivot B0"):
        load_design(HOEKEN, {"hardware.plate_size": [100, 100], "hardware.plate_origin": [70, 50]})


def test_unmet_straightness_with_play_names_it_and_by_how_much(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text((SPECS / "plate.toml").read_text().replace("tolerance = 0.4", "tolerance = 0.1")
                 .replace("starts = 3", "starts = 1"))
    with pytest.raises(RequirementFailed) as ei:
        synthesize(load_spec(p))
    b = ei.value.details["binding"]
    assert b["requirement"] == "synthesis.line.tolerance (basis path+play)"
    assert b["by_mm"] == pytest.approx(b["got_mm"] - 0.1, rel=1e-12) and b["by_mm"] > 0


def test_infeasible_search_names_the_binding_constraint(capsys, tmp_path):
    # a Hoeken crank is stroke / 3.6 = 20 mm over a 140 deg window centred on 180 deg, so its
    # joint A reaches x = -20 cos(20 deg) = -18.8 mm: a footprint from x = -5 mm cannot hold it
    spec = tmp_path / "s.toml"
    spec.write_text((SPECS / "hoeken140.toml").read_text().replace("maxiter = 150", "maxiter = 30")
                    + "\n[synthesis.constraints]\nfootprint = [-5, -5, 150, 150]\n")
    rc, out, err = run(capsys, "synth", str(spec), "--json", "--no-progress", "--starts", "2")
    assert rc == 1, err
    j = json.loads(out)
    assert j["ok"] is False
    assert j["binding"]["constraint"] == "synthesis.constraints.footprint"
    assert "synthesis.constraints.footprint binds" in err and "(all 2 starts)" in err
    d = j["diagnosis"]
    assert d["binding"]["feasible_without"] > 0
    xmin = [r for r in d["constraints"] if r["constraint"].endswith("footprint (xmin)")][0]
    assert xmin["share"] == 0.0
    # without the footprint the same spec is solved (the binding constraint was the only one)
    rc, out, err = run(capsys, "synth", str(SPECS / "hoeken140.toml"), "--json", "--no-progress",
                       "--starts", "1", "--set", "synthesis.maxiter=30")
    assert rc == 0 and json.loads(out)["ok"] is True


# ----------------------------------------------------------------------------- progress
class _Stream:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty", [False, True])
def test_progress_lines_or_bar(tty, monkeypatch):
    from cadgen.commands.progress import Stages
    # a terminal of unknown size (a pty with 0 x 0) must still get its bar
    monkeypatch.setattr("shutil.get_terminal_size", lambda fallback=(80, 24): os.terminal_size((0, 0)))
    s = _Stream(tty)
    st = Stages("check x", stream=s)
    st("meshes")
    st("motion", 0, 50)
    st("motion", 50, 50)
    st("verdicts")
    st.close()
    if tty:
        assert "check x: motion" in s.text and "50/50" in s.text and "pose" in s.text
    else:
        assert s.text.splitlines() == ["check x: meshes ...", "check x: motion (50 poses) ...",
                                       "check x: verdicts ..."]
    q = _Stream(tty)
    st = Stages("check x", quiet=True, stream=q)
    st("motion", 0, 5)
    st.close()
    assert q.text == ""


def test_check_prints_its_stages_and_quiet_one_line(capsys, tmp_path):
    rc, out, err = run(capsys, "check", str(CHEBYSHEV), "-o", str(tmp_path), "--poses", "6",
                       "--no-plot")
    assert rc == 0
    assert "check chebyshev: meshes ..." in err and "check chebyshev: motion (6 poses) ..." in err
    rc, out, err = run(capsys, "check", str(CHEBYSHEV), "-o", str(tmp_path), "--poses", "6",
                       "--no-plot", "-q")
    assert rc == 0 and err == "" and len(out.strip().splitlines()) == 1
    assert out.startswith("chebyshev: PASS")


@pytest.mark.parametrize("a3, against", [((3.0, 10.0), False), ((-3.0, -10.0), True)])
def test_positions_warn_when_the_motion_runs_against_the_tangent(a3, against, tmp_path):
    """Position 3 of point a at a3: the chord from position 1 (0, 0) to it runs along the stated
    tangent (90 deg) when a3.y > 0, against it when a3.y < 0; point b's position 3 follows the
    rigid coupler (the same rotation about a)."""
    text = (SPECS / "positions_finite.toml").read_text()
    a0, b0 = complex(0, 0), complex(50, 10)
    a3_o, b3_o = complex(3, 10), complex(53.417630209, 17.619879536)
    rot = (b3_o - a3_o) / (b0 - a0)
    b3 = complex(*a3) + (b0 - a0) * (rot.conjugate() if against else rot)
    p = tmp_path / "p.toml"
    p.write_text(text.replace("a = [3.0, 10.0]", f"a = [{a3[0]}, {a3[1]}]")
                 .replace("b = [53.417630209, 17.619879536]", f"b = [{b3.real:.9f}, {b3.imag:.9f}]"))
    out = synthesize(load_spec(p))
    chord = complex(*a3) - a0
    assert (chord.imag < 0) == against                       # tangent 90 deg: +y
    w = [x for x in out.figures["warnings"] if "runs against its stated tangent" in x]
    assert bool(w) == against, out.figures["warnings"]


def test_synth_json_on_a_bad_spec(capsys, tmp_path):
    p = tmp_path / "p.toml"
    p.write_text((SPECS / "positions.toml").read_text().replace("tangent_deg = 90.0", "tangent_deg = 0")
                 .replace("tangent_deg = 10.0", "tangent_deg = 180"))
    rc, out, err = run(capsys, "synth", str(p), "--json")
    assert rc == 2
    j = json.loads(out)
    assert j == {"ok": False, "exit_code": 2, "error": err.strip()[len("cadgen synth: "):],
                 "key": "synthesis.positions.point_b.tangent_deg"}


def _placed_xy(mesh, T):
    """xy of the mesh's convex-hull vertices (trimesh's qhull) placed by T (p, 4, 4): a box of
    rigidly moved points is the box of their hull's vertices moved."""
    v = np.asarray(mesh.convex_hull.vertices)
    return v @ np.swapaxes(T[:, :2, :3], 1, 2) + T[:, None, :2, 3]


@pytest.mark.parametrize("name", ["chebyshev", "cardan"])
def test_envelope_against_the_built_meshes(name, tmp_path):
    """Each part's swept box from the joint paths and boss radii holds the box of its built mesh
    moved by the layout's transforms (independent geometry), and is tight to the bound."""
    from cadgen.validation.assembly import assemble, assembly_transforms
    d = load_design(ROOT / "designs" / f"{name}.toml")
    e = envelope(d)
    asm = assemble(d, shared_cache(tmp_path))
    full = name == "cardan" or d.mechanism().crank_ranges() == [(0.0, 2 * math.pi)]
    th = np.linspace(d.motion.start, d.motion.start + 2 * math.pi if full else d.motion.end, 2881)
    T = assembly_transforms(asm, th)
    pad = e["between_samples_mm"] + 0.02                  # + the mesh's chordal tolerance
    for part in (("crank", "walker", "coupler") if name == "chebyshev" else
                 ("carrier", "planet", "tracer_plate")):
        xy = _placed_xy(asm.meshes[part], T[part])
        mesh_box = [xy[..., 0].min(), xy[..., 1].min(), xy[..., 0].max(), xy[..., 1].max()]
        box = e["parts"][part]["box_mm"]
        for k, (b, m) in enumerate(zip(box, mesh_box)):
            outer = b <= m + pad if k < 2 else b >= m - pad
            assert outer, (part, k, b, m)
            assert b == pytest.approx(m, abs=pad + 0.05), (part, k, b, m)
    # every other part's mesh (pins, spacers, rings, hub, bearing, bolts, nuts, washers, screws)
    # lies inside its own envelope body (mounting and ring bolts by name) or the union of them
    from cadgen.analysis.envelope import union_box
    ub = union_box(tuple(p["box_mm"]) for p in e["parts"].values())
    for part, mesh in asm.meshes.items():
        if part == "base" or part not in T:
            continue
        xy = _placed_xy(mesh, T[part])
        box = e["parts"].get(part, {}).get("box_mm", ub)
        assert box[0] <= xy[..., 0].min() + pad and box[1] <= xy[..., 1].min() + pad, part
        assert box[2] >= xy[..., 0].max() - pad and box[3] >= xy[..., 1].max() - pad, part


def test_keepout_over_a_corner_mounting_screw_is_refused(tmp_path):
    """The base's M5 mounting screws sit at the plate's corners inset by the corner radius
    (12 mm): a box over the corner (188, 12) cannot be cleared by any placement."""
    from cadgen.standards import elements as el
    p = tmp_path / "s.toml"
    p.write_text((SPECS / "plate.toml").read_text()
                 .replace("keepout = [[150.0, 0.0, 180.0, 30.0]]",
                          "keepout = [[150.0, 0.0, 185.0, 30.0]]").replace("starts = 3", "starts = 1"))
    # the head (ISO 4762 M5, dk 8.72 mm) reaches x = 188 - 4.36 = 183.64 < 185
    assert 200 - 12 - el.screw_head("M5").dk / 2 < 185
    with pytest.raises(DesignError, match=r"synthesis.plate.keepout\[0\]: .* covers the base's "
                                          r"mounting screw at the plate corner \(188, 12\) mm"):
        synthesize(load_spec(p))


@pytest.mark.parametrize("extra, where", [
    (["--starts", "0"], "--starts: must be in 1..64, got 0"),
    (["--time-budget", "-1"], "--time-budget: must be > 0 s"),
    (["--set", "synthesis.line.basis='path+play'"], "synthesis.line.basis: needs a tolerance"),
    (["--set", "synthesis.line.basis='play'", "--set", "synthesis.line.tolerance=0.1"],
     "synthesis.line.basis: must be one of 'path', 'path+play'"),
    (["--set", "synthesis.plate={width = 100, height = 80, keepout = [[120, 0, 130, 10]]}"],
     "synthesis.plate.keepout[0]: [120.0, 0.0, 130.0, 10.0] lies off the 100 x 80 mm plate"),
    (["--set", "synthesis.plate={width = 100}"], "synthesis.plate.height: is required"),
    (["--set", "synthesis.plate={width = 100, height = 80, orientation = 'z'}"],
     "synthesis.plate.orientation: must be one of 'any', 'x', 'y'"),
    (["--set", "hardware.pin_diametr=4"], "hardware.pin_diametr: unknown key; did you mean 'pin_diameter'"),
])
def test_bad_requirement_inputs_exit_2(extra, where, capsys, tmp_path):
    out = tmp_path / "x.toml"
    rc, _, err = run(capsys, "synth", str(SPECS / "hoeken140.toml"), "-o", str(out),
                     "--no-progress", *extra)
    assert rc == 2 and where in err, err
    assert not out.exists()

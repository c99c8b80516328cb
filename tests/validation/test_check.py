"""cadgen check: good designs pass, bad-on-purpose designs fail with the right pair and a pose
inside the band where they really collide (checked against independent geometry), the pruned /
co-rotated / folded verdicts equal the plain method's, outputs and exit codes."""
from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cadgen.validation import (assemble, assembly_transforms, check_design, poses_of, run_motion,
                               tracer_budget)
from cadgen.cli import main
from cadgen.design.schema import load_design
from cadgen.hardware.layout import layout

from conftest import DESIGNS, ROOT
from _builds import shared_cache

BAD = ROOT / "tests" / "validation" / "designs_bad"
DEFECTS = tomllib.loads((BAD / "defects.toml").read_text())
POSES = 180


@pytest.fixture(scope="session")
def out(tmp_path_factory) -> Path:
    """One output folder (and part cache) for the whole session: parts are built once."""
    return shared_cache(tmp_path_factory.mktemp("check_out"))


@dataclasses.dataclass
class _Report:
    """``out/<name>/check.json`` of a bad design as written by ``cadgen check``, with the
    verdicts as attribute objects and the sampled poses (deg) re-derived from the design."""

    data: dict
    poses_deg: np.ndarray
    stdout: str
    rc: int

    @property
    def passed(self) -> bool:
        return self.data["passed"]

    def verdict(self, check: str, subject: str):
        for v in self.data["verdicts"]:
            if v["check"] == check and v["subject"] == subject:
                return SimpleNamespace(**{**v, "fail_bands": [tuple(x) for x in v["fail_bands"]]})
        raise KeyError((check, subject))

    def failures(self) -> list:
        return [SimpleNamespace(**v) for v in self.data["verdicts"] if not v["passed"]]


def _run_check(path: Path, out: Path, poses: int) -> tuple[int, str]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["check", str(path), "-o", str(out), "--poses", str(poses), "--no-plot"])
    return rc, buf.getvalue()


@pytest.fixture(scope="session")
def bad_reports(out):
    """Every bad design through the CLI: name -> (design, its layout, the check.json report)."""
    reps = {}
    for name in DEFECTS:
        path = BAD / f"{name}.toml"
        d = load_design(path)
        rc, text = _run_check(path, out, POSES)
        data = json.loads((out / d.name / "check.json").read_text())
        reps[name] = (d, layout(d), _Report(data, np.degrees(poses_of(d, POSES)), text, rc))
    return reps


# ----------------------------------------------------------------------------- good designs
@pytest.mark.parametrize("path", DESIGNS, ids=[p.stem for p in DESIGNS])
def test_every_design_passes(path, out, capsys):
    rc = main(["check", str(path), "-o", str(out), "--junit", str(out / f"{path.stem}.xml")])
    text = capsys.readouterr().out
    assert rc == 0, text
    d = load_design(path)
    rep = json.loads((out / d.name / "check.json").read_text())
    assert rep["passed"] and rep["n_poses"] == d.checks.samples
    assert (out / d.name / "check.svg").read_text().lstrip().startswith("<?xml")
    checks = {v["check"] for v in rep["verdicts"]}
    assert {"interference", "clearance", "radial_clearance", "tracer_path", "watertight",
            "tracer_budget_model"} <= checks
    assert ("backlash" in checks) == (d.kind == "cardan")
    assert ("transmission_angle" in checks) == (d.kind == "fourbar")
    # JUnit: one test case per check per pair, no failures
    suite = ET.parse(out / f"{path.stem}.xml").getroot().find("testsuite")
    assert int(suite.get("tests")) == len(rep["verdicts"]) == len(suite.findall("testcase"))
    assert int(suite.get("failures")) == 0


def test_check_json_is_the_same_bytes_twice(out, monkeypatch):
    """check.json carries no clock (the timings and the seconds of the query statistics are
    left out), so two checks of one design in one process setting give the same bytes."""
    monkeypatch.setenv("CADGEN_JOBS", "1")
    path = ROOT / "designs" / "chebyshev.toml"
    runs = []
    for _ in range(2):
        assert main(["check", str(path), "-o", str(out), "--poses", "24"]) == 0
        runs.append((out / load_design(path).name / "check.json").read_bytes())
    assert runs[0] == runs[1]
    d = json.loads(runs[0])
    assert "timings" not in d and d["info"]["stats"]["n_distance"] >= 0
    assert not [k for k in {**d["info"]["stats"], **d["motion"]["stats"]} if k.endswith("_s")]


# ----------------------------------------------------------------------------- bad designs
def test_each_bad_design_fails_with_the_right_pair(bad_reports):
    for name, (d, lay, rep) in bad_reports.items():
        check, subject = DEFECTS[name]["expect"]
        assert rep.rc == 1, (name, rep.stdout)
        assert not rep.passed and rep.data["n_poses"] == POSES, name
        assert rep.data["poses_deg"] == pytest.approx([rep.poses_deg[0], rep.poses_deg[-1]])
        assert f"{check} {subject}" in rep.data["failures"], (name, rep.data["failures"])
        v = rep.verdict(check, subject)
        assert not v.passed and v.message, name
        assert v.fail_bands and v.worst_pose_deg is not None
        # the printed summary names the failing check, pair and amount
        assert f"{d.name}: FAIL" in rep.stdout
        assert f"FAIL {check} {subject}: {v.message}" in rep.stdout, rep.stdout


def test_bad_design_keys_shape_the_layout(bad_reports):
    """The keys that express the defects do what they say (against the sound layouts)."""
    sound = {n: layout(load_design(ROOT / "designs" / f"{n}.toml")) for n in ("chebyshev", "hoeken", "cardan")}
    _, L, _ = bad_reports["same_layer"]
    assert L.parts["walker"].z == L.parts["crank"].z < L.parts["coupler"].z
    assert L.layers["levels"] == {"crank": 0, "walker": 0, "coupler": 1}
    assert any("crank and walker on one layer" in w for w in L.warnings)
    d, L, _ = bad_reports["long_ground_pin"]
    hw = d.hardware
    sh, ok = L.parts["shaft_A0"], sound["hoeken"].parts["shaft_A0"]
    assert sh.z == ok.z and sh.height == pytest.approx(ok.height + 10.0)
    cz = L.parts["coupler"].z
    assert sh.z + sh.height > cz + 1.0                       # the shaft's top is inside the coupler
    assert [L.parts[n].z for n in ("crank", "walker", "coupler")] == \
        [sound["hoeken"].parts[n].z for n in ("crank", "walker", "coupler")]
    d, L, _ = bad_reports["tracer_hits_base"]
    hw = d.hardware
    tp, cp = L.parts["tracer_pin_T"], L.parts["coupler"]
    assert tp.z == pytest.approx(cp.z - hw.tracer_pin_length) == pytest.approx(-3.0)
    assert tp.z + tp.height == pytest.approx(cp.z + cp.height + hw.pin_protrusion)
    d, L, _ = bad_reports["half_tooth"]
    from cadgen.hardware.layout import part_transforms
    th = np.radians([0.0, 37.0, 200.0])
    ang = lambda M: np.arctan2(M[:, 1, 0], M[:, 0, 0])
    bad = part_transforms(d, th)
    good = part_transforms(load_design(ROOT / "designs" / "cardan.toml"), th)
    half = math.pi / (d.linkage.ring_teeth // 2)             # half a planet tooth pitch
    for part in ("planet", "tracer_plate"):
        assert np.allclose(np.angle(np.exp(1j * (ang(bad[part]) - ang(good[part])))), half)
    # the tracer stays on the kinematic path: its hole in the planet frame turned back
    h = next(h for h in L.parts["tracer_plate"].spec.holes if h.role == "tracer")
    M = bad["tracer_plate"]
    T = d.mechanism().motion(th).tracer.position
    assert np.allclose(M[:, 0, 0] * h.x + M[:, 0, 1] * h.y + M[:, 0, 3], T.real, atol=1e-9)


def test_bad_exit_code_and_junit(out):
    junit = out / "bad.xml"
    rc = main(["check", str(BAD / "tight_hole.toml"), "-o", str(out), "--poses", "12",
               "--junit", str(junit), "--no-plot"])
    assert rc == 1
    suite = ET.parse(junit).getroot().find("testsuite")
    failed = {c.get("name") for c in suite.findall("testcase") if c.find("failure") is not None}
    assert "interference coupler|pin_A" in failed and int(suite.get("failures")) == len(failed)


def test_bad_input_exits_2(out, tmp_path):
    assert main(["check", str(tmp_path / "missing.toml"), "-o", str(out)]) == 2
    assert main(["check", str(DESIGNS[0]), "-o", str(out), "--poses", "0"]) == 2
    assert main(["check", str(DESIGNS[0]), "-o", str(out), "--set", "checks.max_backlash=0"]) == 2


@pytest.mark.parametrize("design,setting,key", [
    ("hoeken", 'hardware.layer_order=["crank", "crank", "coupler"]', "hardware.layer_order"),
    ("hoeken", "hardware.pin_extension.A0=-2", "hardware.pin_extension.A0"),
    ("hoeken", "hardware.tracer_pin=sideways", "hardware.tracer_pin"),
    ("cardan", "gears.planet_phase_teeth=half", "gears.planet_phase_teeth"),
    ("rau", "hardware.layer_gap=0.8", "hardware.pin_protrusion"),      # found by the layout
])
def test_bad_new_keys_exit_2_naming_the_key(design, setting, key, out, capsys):
    rc = main(["check", str(ROOT / "designs" / f"{design}.toml"), "-o", str(out), "--set", setting])
    err = capsys.readouterr().err
    assert rc == 2 and key in err, err


def _seg_seg(p1, p2, q1, q2):
    """Distance (n,) between segments [p1, p2] and [q1, q2] (complex arrays)."""
    def ps(p, a, b):
        ab = b - a
        t = np.clip(((p - a) * np.conj(ab)).real / np.abs(ab) ** 2, 0, 1)
        return np.abs(p - (a + t * ab))

    def cross(u, v):
        return (np.conj(u) * v).imag
    d = np.minimum.reduce([ps(p1, q1, q2), ps(p2, q1, q2), ps(q1, p1, p2), ps(q2, p1, p2)])
    hit = ((np.sign(cross(p2 - p1, q1 - p1)) != np.sign(cross(p2 - p1, q2 - p1)))
           & (np.sign(cross(q2 - q1, p1 - q1)) != np.sign(cross(q2 - q1, p2 - q1))))
    return np.where(hit, 0.0, d)


def _fail_mask(rep, v):
    x = rep.poses_deg
    m = np.zeros(len(x), bool)
    for a, b in v.fail_bands:
        m |= (x >= a - 1e-9) & (x <= b + 1e-9)
    return m


def test_same_layer_links_collide_where_they_cross(bad_reports):
    d, lay, rep = bad_reports["same_layer"]
    v = rep.verdict("interference", "crank|walker")
    th = np.radians(rep.poses_deg)
    m = d.mechanism().motion(th)
    hw = d.hardware
    gap = _seg_seg(np.zeros_like(m.A), m.A, np.full_like(m.A, d.linkage.ground), m.B)
    surely = gap < hw.link_width                # the two webs (half-width 4 each) overlap
    never = gap > hw.hub_diameter / 2 + hw.boss_diameter / 2
    fail = _fail_mask(rep, v)
    assert surely.any() and np.all(fail[surely]) and not np.any(fail[never])
    i = int(np.argmin(np.abs(rep.poses_deg - v.worst_pose_deg)))
    assert surely[i]


def _dist_to_hull(p, verts):
    """Distance from point p to the convex polygon verts (complex), 0 inside (independent)."""
    n = len(verts)
    d = np.min([np.abs(p - (verts[k] + np.clip(((p - verts[k]) * np.conj(verts[(k + 1) % n] - verts[k])).real
                                               / np.abs(verts[(k + 1) % n] - verts[k]) ** 2, 0, 1)
                                       * (verts[(k + 1) % n] - verts[k]))) for k in range(n)], axis=0)
    cr = np.array([((verts[(k + 1) % n] - verts[k]) * np.conj(p - verts[k])).imag for k in range(n)])
    inside = np.all(cr <= 0, axis=0) | np.all(cr >= 0, axis=0)
    return np.where(inside, 0.0, d)


def test_long_ground_pin_hits_the_coupler(bad_reports):
    d, lay, rep = bad_reports["long_ground_pin"]
    v = rep.verdict("interference", "coupler|shaft_A0")
    m = d.mechanism().motion(np.radians(rep.poses_deg))
    hw = d.hardware
    r_shaft = lay.parts["shaft_A0"].spec.diameter / 2
    # the coupler is the hull of three equal bosses at A, B and the tracer
    dist = _dist_to_hull(np.zeros(len(m.A), complex), [m.A, m.B, m.tracer.position]) - hw.boss_diameter / 2
    surely, never = dist < -r_shaft - 0.05, dist > r_shaft + 0.05
    fail = _fail_mask(rep, v)
    assert surely.any() and np.all(fail[surely]) and not np.any(fail[never])
    i = int(np.argmin(np.abs(rep.poses_deg - v.worst_pose_deg)))
    assert dist[i] < r_shaft


def test_tracer_pin_hits_the_base(bad_reports):
    from cadgen.hardware.layout import outline_polygon
    d, lay, rep = bad_reports["tracer_hits_base"]
    v = rep.verdict("interference", "base|tracer_pin_T")
    T = d.mechanism().motion(np.radians(rep.poses_deg)).tracer.position
    base = lay.parts["base"].spec
    r = lay.parts["tracer_pin_T"].spec.diameter / 2
    poly = outline_polygon(base.outline(), step=0.2)
    poly = poly[:, 0] + 1j * poly[:, 1]
    from matplotlib.path import Path as MPath
    inside = MPath(np.c_[poly.real, poly.imag]).contains_points(np.c_[T.real, T.imag])
    edge = np.min(np.abs(T[:, None] - poly[None, :]), axis=1)
    hole = np.min([np.abs(T - complex(h.x, h.y)) - h.d / 2 for h in base.holes], axis=0)
    surely = inside & (edge > r + 0.3) & (hole > r + 0.3)     # pin disc entirely over material
    never = ~inside & (edge > r + 0.3)
    fail = _fail_mask(rep, v)
    assert surely.any() and np.all(fail[surely]) and not np.any(fail[never])
    i = int(np.argmin(np.abs(rep.poses_deg - v.worst_pose_deg)))
    assert surely[i]


def test_gear_defects_against_the_plain_intersection(bad_reports, out):
    """Half a tooth out of phase and zero backlash: the teeth overlap at every pose; checked
    against manifold3d intersections of the unfolded placements at a few poses."""
    from cadgen.validation import check_motion_plain, Pair
    for name in ("half_tooth", "low_backlash"):
        d, lay, rep = bad_reports[name]
        asm = assemble(d, out)                    # the meshes cadgen check used (part cache)
        v = rep.verdict(*DEFECTS[name]["expect"])
        assert v.fail_bands == [(rep.poses_deg[0], rep.poses_deg[-1])]
        th = np.radians(np.array([0.0, 13.0, 100.0, 271.0]))
        T = assembly_transforms(asm, th)
        plain = check_motion_plain([asm.bodies["ring"], asm.bodies["planet"]], T,
                                   [Pair(a="ring", b="planet", kind="gear")],
                                   poses_deg=np.degrees(th), mesh_tolerance=asm.mesh_tolerance)
        vol = plain.pairs[0].volume
        if name == "half_tooth":
            # a tooth on a tooth: far more overlap than tessellation slivers
            assert np.all(vol > 1.0)
        else:
            # no designed backlash: by the involute geometry none at the nominal centre distance
            # and -2 tol tan(alpha) at the largest; the meshes touch at rest (the cross-check
            # agrees: backlash -inf, JSON null)
            bv = rep.verdict("backlash", "ring|planet")
            tol = d.hardware.center_distance_tol
            assert bv.value == pytest.approx(-2 * tol * math.tan(math.radians(20)), rel=0.02)
            assert "interfere" in bv.message and bv.threshold[0] == d.checks.min_backlash > 0
            mv = rep.verdict("backlash_mesh", "ring|planet")
            assert mv.value is None and mv.passed


def test_tight_hole_against_the_fit(bad_reports):
    from cadgen.standards.fits import fit
    d, lay, rep = bad_reports["tight_hole"]
    f = fit(d.hardware.fit, d.hardware.pin_diameter)
    assert f.hole.mean < f.shaft.mean                      # the hole is smaller than its pin
    v = rep.verdict("radial_clearance", "pin_A|coupler")
    assert not v.passed and v.detail["nominal_mm"] == pytest.approx((f.hole.mean - f.shaft.mean) / 2)
    iv = rep.verdict("interference", "coupler|pin_A")
    assert iv.fail_bands == [(rep.poses_deg[0], rep.poses_deg[-1])]


# ----------------------------------------------------------------------------- exactness
@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_deduplicated_equals_plain(stem, out):
    """Co-rotated revolved parts (pins, spacers, bearing rings; keyed shafts outside their
    keyseat), the folded gear mesh and the engine's bounds (boxes, vertical cylinders, the axial
    bound of parts turning about a common axis) give the plain method's verdicts, and its
    distances to the mesh uncertainty. Pairs: every joint and gear pair, every pair of a keyed
    shaft, and a seeded sample of the free pairs (40 with a revolved part, 20 without)."""
    from cadgen.validation import check_motion_plain
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    asm = assemble(d, out)
    th = poses_of(d, 8)
    rep, T = run_motion(asm, th, dedup=True)
    rev, keyed = asm.revolved, set(asm.partly_revolved)
    rng = np.random.default_rng(12)

    def sample(prs, k):
        return [prs[i] for i in sorted(rng.choice(len(prs), size=min(k, len(prs)), replace=False))]
    free = [p for p in rep.pairs if p.pair.kind == "free" and not {p.pair.a, p.pair.b} & keyed]
    pairs = ([p for p in rep.pairs if p.pair.kind != "free" or {p.pair.a, p.pair.b} & keyed]
             + sample([p for p in free if {p.pair.a, p.pair.b} & rev], 40)
             + sample([p for p in free if not {p.pair.a, p.pair.b} & rev], 20))
    pairs = [p for p in pairs if np.any(p.distance_exact)]
    assert any(p.pair.kind == "joint" for p in pairs) and len(pairs) > 60
    names = {n for p in pairs for n in (p.pair.a, p.pair.b)}
    plain = check_motion_plain([asm.bodies[n] for n in names], T, [p.pair for p in pairs],
                               poses_deg=np.degrees(th), mesh_tolerance=asm.mesh_tolerance)
    u = rep.distance_uncertainty
    for a, b in zip(pairs, plain.pairs):
        # the plain method samples the poses only: its checks are the first ones (then the
        # between-poses certificate)
        assert [c.passed for c in a.checks[:len(b.checks)]] == [c.passed for c in b.checks], a.pair.label
        ex = a.distance_exact
        assert np.allclose(a.distance[ex], b.distance[ex], atol=u), a.pair.label
        # a bound where it is not measured: never above the plain method's measured distance
        assert np.all(a.distance[~ex] <= b.distance[~ex] + u), a.pair.label
        assert np.allclose(a.volume, b.volume, atol=max(rep.volume_zero, 1e-3)), a.pair.label


def test_tracer_budget_linear_against_sampling():
    d = load_design(ROOT / "designs" / "hoeken.toml")
    tb = tracer_budget(d, samples=1000)
    assert 0 < tb["sampled_normal_max_mm"] <= tb["normal_max_mm"] * (1 + 1e-3)
    # the linear maximiser through the exact loop attains the bound to second order
    assert tb["attained_normal_max_mm"] == pytest.approx(tb["normal_max_mm"], rel=1e-3)
    assert tb["clearance_worst_case_mm"] == pytest.approx(tb["zone_mm"] + 2 * tb["normal_max_mm"])
    # the worst case adds the dimensions' corners (a wider path) to the clearances' play
    assert tb["budget_mm"] >= tb["clearance_worst_case_mm"]
    # zero play: zero displacement
    d0 = load_design(ROOT / "designs" / "hoeken.toml", {
        "hardware.fit": "clearance", "hardware.fixed_fit": "clearance", "hardware.hub_fit": "clearance",
        "hardware.hole_clearance": 0.0, "hardware.shaft_support": "plain"})
    assert tracer_budget(d0, samples=100)["normal_max_mm"] == pytest.approx(0.0, abs=1e-9)


def test_tracer_tolerance_key(out):
    d = load_design(ROOT / "designs" / "hoeken.toml", {"checks.tracer_tolerance": 0.2})
    rep = check_design(d, out, poses=8)
    v = rep.verdict("tracer_tolerance", "tracer")
    assert not v.passed and v.value > 0.2     # straightness 0.195 + joint play > 0.2 mm


def test_check_svg_chart_is_plain_svg_with_curves_limits_and_gaps():
    """check.svg is drawn as SVG text: a polyline per run of finite values (a gap where the
    value is not finite), dashed limit lines, labels, round ticks."""
    from cadgen.validation.svgplot import Panel, chart_svg, nice_ticks
    x = np.arange(0.0, 360.0, 1.0)
    y = 0.5 + 0.1 * np.sin(np.radians(x))
    y[100:110] = np.inf
    text = chart_svg(x, [Panel(curves=[("least clearance", y)], limits=[("min", 0.2)],
                               xlabel="crank angle (deg)", ylabel="mm", title="demo: PASS"),
                         Panel(curves=[("backlash", np.full(len(x), 0.09))],
                               limits=[("", 0.01), ("", 0.5)])])
    root = ET.fromstring(text.split("?>", 1)[1])
    ns = "{http://www.w3.org/2000/svg}"
    assert text.startswith("<?xml") and len(root.findall(f"{ns}polyline")) == 3
    assert len([e for e in root.iter(f"{ns}line") if e.get("stroke-dasharray")]) >= 3
    words = "".join(t.text or "" for t in root.iter(f"{ns}text"))
    assert all(w in words for w in ("demo: PASS", "crank angle (deg)", "least clearance", "min"))
    assert nice_ticks(0.0, 359.0, 9) == [0.0, 50.0, 100.0, 150.0, 200.0, 250.0, 300.0, 350.0]
    assert nice_ticks(0.18, 0.52, 6) == pytest.approx([0.2, 0.3, 0.4, 0.5])


# ----------------------------------------------------------------------------- measured, between
def test_measured_clearances_equal_an_fcl_distance_at_the_reported_pose(out):
    """Every pair's reported least distance is a distance measured at its reported pose: fcl,
    run here on the part meshes placed by the layout's transforms at that crank angle, gives the
    same (to the mesh uncertainty: the engine co-rotates revolved parts about their axes)."""
    import fcl
    d = load_design(ROOT / "designs" / "hoeken.toml")
    rep = check_design(d, out, poses=90)
    asm = assemble(d, out)
    u = rep.motion.distance_uncertainty
    checked = 0
    for pr in rep.motion.pairs:
        if pr.pair.kind != "free":
            continue
        assert pr.min_distance_exact and pr.measured_min_deg is not None
        T = assembly_transforms(asm, np.radians(np.array([pr.measured_min_deg])))
        objs = []
        for n in (pr.pair.a, pr.pair.b):
            m = asm.bodies[n].mesh
            bvh = fcl.BVHModel()
            bvh.beginModel(len(m.vertices), len(m.faces))
            bvh.addSubModel(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64))
            bvh.endModel()
            objs.append(fcl.CollisionObject(bvh, fcl.Transform(T[n][0][:3, :3], T[n][0][:3, 3])))
        truth = max(fcl.distance(*objs, fcl.DistanceRequest(), fcl.DistanceResult()), 0.0)
        assert pr.min_distance == pytest.approx(truth, abs=u + 1e-6), pr.pair.label
        checked += 1
    assert checked > 20
    # the example: walker|spacer_A was reported at its 0.30 mm bound; measured it is 9.5
    v = next(p for p in rep.motion.pairs if {p.pair.a, p.pair.b} == {"walker", "spacer_A"})
    assert v.min_distance > 5.0
    # the per-pose least clearance of check.svg is measured: never below a pair's measurement
    least = rep.series["min_clearance_free"]
    for pr in rep.motion.pairs:
        if pr.pair.kind == "free":
            ex = pr.distance_exact
            assert np.all(least[ex] <= pr.distance[ex] + 1e-12)


def test_collision_between_sampled_poses_fails(bad_reports, out):
    """The stylus pointing down (tracer_hits_base) sweeps through the crank over a band of crank
    angles; sampled so sparsely that no pose falls in that band, the samples see nothing and the
    between-poses certificate still finds the contact, inside the band."""
    d, lay, rep = bad_reports["tracer_hits_base"]
    v = rep.verdict("interference", "crank|tracer_pin_T")
    step = rep.poses_deg[1] - rep.poses_deg[0]
    lo, hi = v.fail_bands[0][0] - step, v.fail_bands[0][1] + step   # the band, widened a step
    choice = None
    for n in range(3, 40):
        pdeg = np.degrees(poses_of(d, n))
        if not np.any((pdeg >= lo) & (pdeg <= hi)):
            choice = n
            break
    assert choice is not None
    r = check_design(d, out, poses=choice)
    iv = r.verdict("interference", "crank|tracer_pin_T")
    bv = r.verdict("between_poses", "crank|tracer_pin_T")
    assert iv.passed and not bv.passed and not r.passed
    assert lo <= bv.detail["found_deg"] <= hi and bv.detail["found_mm"] == 0.0


def test_multi_design_junit_has_an_error_case_for_a_bad_input(out, tmp_path, capsys):
    junit = tmp_path / "multi.xml"
    missing = tmp_path / "missing.toml"
    rc = main(["check", str(ROOT / "designs" / "hoeken.toml"), str(missing), "-o", str(out),
               "--poses", "6", "--no-plot", "--junit", str(junit)])
    err = capsys.readouterr().err
    assert rc == 2 and "missing.toml" in err
    suites = ET.parse(junit).getroot().findall("testsuite")
    bad = [s for s in suites if s.get("errors") == "1"]
    good = [s for s in suites if "hoeken" in s.get("name")]
    assert len(bad) == 1 and bad[0].find("testcase").find("error") is not None
    assert "missing.toml" in bad[0].get("name")
    assert len(good) == 1 and int(good[0].get("tests")) > 50     # the good design was checked


def test_designed_small_backlash_passes_at_default_mesh_settings(out):
    """0.03 mm of designed backlash: the involute geometry gives 0.03 -+ 2 x 0.02 tan 20 deg
    = 0.015..0.045 mm over the centre-distance tolerance, above min_backlash 0.01 mm; on the
    meshes (t = 0.01 mm, u_b = 0.021 mm) it could not be proved, and the mesh reading agrees
    with the involute figure within u_b."""
    d = load_design(ROOT / "designs" / "cardan.toml", {"gears.backlash": 0.03})
    rep = check_design(d, out, poses=24)
    v = rep.verdict("backlash", "ring|planet")
    m = rep.verdict("backlash_mesh", "ring|planet")
    assert v.passed and v.value == pytest.approx(0.03 - 0.04 * math.tan(math.radians(20)), rel=0.02)
    assert m.passed and abs(m.detail["min_mm"] - 0.03) <= m.detail["uncertainty_mm"]
    assert m.detail["min_mm"] - m.detail["uncertainty_mm"] < d.checks.min_backlash  # meshes alone: fail
    assert rep.verdict("interference", "ring|planet").passed

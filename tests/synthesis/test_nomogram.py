"""Nomograms: chart values recomputed by analysing the designs made from them, the Euler-Savary
table against the rolling wheel and a Cardan pose, atomic output, bad inputs exit 2."""
import json
import math

import numpy as np
import pytest

from cadgen import analyze, load_design
from cadgen.cli import main
from cadgen.errors import DesignError
from cadgen.kinematics import CardanPair
from cadgen.kinematics.invariants import instant_geometry
from cadgen.synthesis import synth_from_nomogram
from cadgen.synthesis.nomogram import euler_savary_r0, hoeken_cells, read_csv


def _ratio_percent(design_path):
    st = analyze(load_design(design_path)).to_dict()["straightness"]
    return 100 * st["zone_width"] / st["stroke"]


@pytest.fixture(scope="module")
def hoeken_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("nomo") / "charts"
    assert main(["nomogram", "hoeken", "-o", str(d), "--window", "140"]) == 0
    return d


def test_hoeken_chart_files_and_norton_row(hoeken_dir):
    for ext in ("csv", "svg", "png"):
        assert (hoeken_dir / f"hoeken_140.{ext}").stat().st_size > 1000
    assert (hoeken_dir / "hoeken_140.png").read_bytes()[:4] == b"\x89PNG"
    rows = read_csv(hoeken_dir / "hoeken_140.csv")
    row = next(r for r in rows if r["ground_over_crank"] == 2.5 and r["coupler_over_crank"] == 3.25)
    # Norton table 3-1 (another source): 140 deg window, stroke 3.623 crank lengths, 0.0231 %
    assert row["stroke_over_crank"] == pytest.approx(3.623, abs=1e-3)
    assert row["straightness_per_stroke_percent"] == pytest.approx(0.0231, abs=2e-4)
    # no temporary directory left behind
    assert not [p for p in hoeken_dir.parent.iterdir() if p.name.endswith(".tmp")]


def test_hoeken_chart_point_to_design(hoeken_dir, tmp_path, capsys):
    rows = read_csv(hoeken_dir / "hoeken_140.csv")
    row = next(r for r in rows if r["ground_over_crank"] == 3.0 and r["coupler_over_crank"] == 3.875)
    out = tmp_path / "h.toml"
    rc = main(["synth", "--from-nomogram", "hoeken", "ground_over_crank=3.0",
               "coupler_over_crank=3.875", "window_deg=140", "crank=20", "-o", str(out), "--json"])
    j = json.loads(capsys.readouterr().out)
    assert rc == 0
    d = load_design(out)
    fb = d.mechanism()
    assert (fb.crank, fb.ground, fb.coupler, fb.walker) == (20.0, 60.0, 77.5, 77.5)
    assert fb.tracer == (155.0, 0.0)
    assert _ratio_percent(out) == pytest.approx(row["straightness_per_stroke_percent"], rel=1e-7)
    mu = np.degrees(fb.transmission_angle(np.linspace(d.motion.start, d.motion.end, 1441)))
    assert mu.min() == pytest.approx(row["mu_min_deg"], abs=1e-6)
    assert j["figures"]["nomogram"]["chart_value_percent"] == pytest.approx(
        row["straightness_per_stroke_percent"], rel=1e-12)


def test_rau_chart_point_to_design(tmp_path, capsys, monkeypatch):
    import cadgen.synthesis.nomogram as nm
    # a small grid holding the brief's point keeps the test fast
    monkeypatch.setattr(nm, "RAU_E_RATIOS", (0.25,))
    monkeypatch.setattr(nm, "RAU_SPANS_DEG", (20.0, 40.0))
    monkeypatch.setattr(nm.rau_table, "__defaults__", ((0.25,), (20.0, 40.0)))
    d = tmp_path / "c"
    assert main(["nomogram", "rau", "-o", str(d)]) == 0
    rows = read_csv(d / "rau.csv")
    assert {r["vertex"] for r in rows} == {"major", "minor"}
    row = next(r for r in rows if r["vertex"] == "minor" and r["span_deg"] == 40.0)
    out = tmp_path / "r.toml"
    rc = main(["synth", "--from-nomogram", "rau", "e_over_r=0.25", "span_deg=40", "vertex=minor",
               "R=48", "-o", str(out)])
    capsys.readouterr()
    assert rc == 0
    fb = load_design(out).mechanism()
    assert fb.crank == 24.0 and fb.coupler == 6.0          # r = R/2, e = 0.25 r
    assert _ratio_percent(out) == pytest.approx(row["straightness_per_stroke_percent"], rel=1e-6)
    assert row["stroke_over_r"] * 24.0 == pytest.approx(
        analyze(load_design(out)).to_dict()["straightness"]["stroke"], rel=1e-6)


def test_euler_savary_table_rolling_wheel_and_cardan(tmp_path):
    assert main(["nomogram", "euler-savary", "-o", str(tmp_path / "es")]) == 0
    rows = read_csv(tmp_path / "es" / "euler_savary.csv")
    top = next(r for r in rows if r["psi_deg"] == 90.0 and r["r_over_dw"] == 2.0)
    # a wheel of radius R on a line: d_w = R, its top point (r = 2R) has r0 = -2R
    assert top["r0_over_dw"] == pytest.approx(-2.0, rel=1e-12)
    # a Cardan pose (d_w = 2 r = R at every pose), scaled to unit d_w: the curvature centre of
    # planet points from their velocity and acceleration (not Euler-Savary)
    R = 48.0
    cp = CardanPair(ring_radius=R, tracer=(5.0, 3.0))
    m = cp.motion(np.array([0.7]))
    g = instant_geometry(m.planet)
    assert g.d_w[0] == pytest.approx(R, rel=1e-9)
    for psi in (30.0, 60.0, 90.0):
        for r in (-1.5, -0.5, 0.25, 1.75):
            X = g.from_polar(math.radians(psi), r * g.d_w)[0]
            c = m.planet.point_at(np.array([X])).curvature_center[0]
            ppsi, rr0 = g.polar(np.array([c]))
            r0 = rr0[0] * np.sign(np.cos(ppsi[0] - math.radians(psi)))   # signed along the ray
            row = min((x for x in rows if x["psi_deg"] == psi), key=lambda x: abs(x["r_over_dw"] - r))
            assert row["r_over_dw"] == pytest.approx(r)
            assert r0 / g.d_w[0] == pytest.approx(row["r0_over_dw"], rel=1e-7)
    assert np.isnan(euler_savary_r0(30.0, 0.5))           # on the turning circle: r0 infinite


def test_hoeken_blank_cell_is_nan():
    c = hoeken_cells([4.0], [2.0], 140.0)[0]
    assert math.isnan(c["straightness_per_stroke_percent"])


def test_atomic_rewrite_into_existing_dir(tmp_path):
    d = tmp_path / "x"
    d.mkdir()
    (d / "keep.txt").write_text("mine")
    assert main(["nomogram", "euler-savary", "-o", str(d)]) == 0
    assert (d / "keep.txt").read_text() == "mine" and (d / "euler_savary.csv").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("argv,key", [
    (["rau", "e_over_r=0.25", "vertex=minor", "R=48"], "span_deg"),
    (["rau", "e_over_r=1.0", "span_deg=20", "R=48"], "e_over_r"),
    (["rau", "e_over_r=0.25", "span_deg=80", "vertex=major", "R=48"], "span_deg"),
    (["rau", "e_over_r=0.25", "span_deg=20", "vertex=middle", "R=48"], "vertex"),
    (["rau", "e_over_r=0.25", "span_deg=20", "colour=red", "R=48"], "colour"),
    (["hoeken", "ground_over_crank=2.5", "coupler_over_crank=3.25", "window_deg=140"], "crank"),
    (["hoeken", "ground_over_crank=4.0", "coupler_over_crank=2.0", "window_deg=140", "crank=20"],
     "ground_over_crank"),
    (["hoeken", "ground_over_crank=2.5", "coupler_over_crank=3.25", "window_deg=400", "crank=20"],
     "window_deg"),
])
def test_from_nomogram_bad_inputs_exit_2(argv, key, tmp_path, capsys):
    out = tmp_path / "o.toml"
    rc = main(["synth", "--from-nomogram", *argv, "-o", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"{argv[0]}.{key}" in err[0], err
    assert not out.exists()
    with pytest.raises(DesignError, match=key):
        synth_from_nomogram(argv[0], argv[1:])


def test_nomogram_bad_window_exit_2(tmp_path, capsys):
    rc = main(["nomogram", "hoeken", "-o", str(tmp_path / "h"), "--window", "0"])
    assert rc == 2 and "--window" in capsys.readouterr().err
    assert not (tmp_path / "h").exists()

"""`cadgen build`: every design builds; files are sound; rebuilds are cached; failures are atomic."""
import csv
import json
import math
import shutil
import zipfile

import numpy as np
import pytest

pytest.importorskip("build123d")

from cadgen.cli import main

from _builds import BY_NAME, built
from conftest import ROOT

STEMS = sorted(BY_NAME)


@pytest.mark.parametrize("stem", STEMS)
def test_design_builds_all_files(stem):
    d, res, out = built(stem)
    folder = out / d.name
    man = json.loads((folder / "manifest.json").read_text())
    assert man["design_digest"] == d.digest
    for rel, info in man["files"].items():
        p = folder / rel
        assert p.is_file() and p.stat().st_size == info["bytes"], rel
        import hashlib
        assert hashlib.sha256(p.read_bytes()).hexdigest() == info["sha256"], rel
    for it in res.items:
        assert (folder / "step" / f"{it.name}.step").is_file()
        assert (folder / "stl" / f"{it.name}.stl").is_file()
        if it.flat:
            assert (folder / "dxf" / f"{it.name}.dxf").is_file()
            assert (folder / "svg" / f"{it.name}.svg").is_file()
    assert {"assembly.step", "assembly.3mf", "bom.csv", "bom.json", "layout.json"} <= set(man["files"])
    assert man["tolerances"]["mesh_linear_mm"] == d.checks.mesh_linear
    assert man["versions"]["build123d"]


@pytest.mark.parametrize("stem", STEMS)
def test_stl_watertight(stem):
    import trimesh
    d, res, out = built(stem)
    for it in res.items:
        m = trimesh.load(out / d.name / "stl" / f"{it.name}.stl")
        assert m.is_watertight and m.is_volume and m.volume > 0, it.name
        # the mesh is within the chordal tolerance of the exact volume (inscribed polygons)
        assert m.volume == pytest.approx(it.props["volume"], rel=2e-3), it.name


@pytest.mark.parametrize("stem", STEMS)
def test_step_reimport_volume(stem):
    from build123d import import_step
    d, res, out = built(stem)
    for it in res.items:
        back = import_step(str(out / d.name / "step" / f"{it.name}.step"))
        assert back.volume == pytest.approx(it.props["volume"], rel=1e-6), it.name
    asm = import_step(str(out / d.name / "assembly.step"))
    total = sum(it.props["volume"] * it.quantity for it in res.items)
    assert asm.volume == pytest.approx(total, rel=1e-6)
    assert len(asm.solids()) == sum(it.quantity for it in res.items)


def test_assembly_step_names_and_colours():
    d, res, out = built("hoeken")
    text = (out / d.name / "assembly.step").read_text(errors="replace")
    for name in ("crank", "coupler", "walker", "base", "pin_A"):
        assert f"'{name}'" in text
    assert "COLOUR_RGB" in text


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_3mf(stem):
    import trimesh
    import xml.etree.ElementTree as ET
    d, res, out = built(stem)
    with zipfile.ZipFile(out / d.name / "assembly.3mf") as z:
        assert "[Content_Types].xml" in z.namelist()
        root = ET.fromstring(z.read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    objs = root.findall(".//m:object", ns)
    assert len(objs) == sum(it.quantity for it in res.items)
    assert len(root.findall(".//m:build/m:item", ns)) == len(objs)
    o = objs[0]
    v = np.array([[float(e.get(k)) for k in "xyz"] for e in o.findall(".//m:vertex", ns)])
    f = np.array([[int(e.get(k)) for k in ("v1", "v2", "v3")] for e in o.findall(".//m:triangle", ns)])
    assert trimesh.Trimesh(v, f).is_volume
    try:
        import lib3mf
    except ImportError:
        return
    w = lib3mf.get_wrapper()
    model = w.CreateModel()
    model.QueryReader("3mf").ReadFromFile(str(out / d.name / "assembly.3mf"))
    it = model.GetMeshObjects()
    n = 0
    while it.MoveNext():
        n += 1
    assert n == len(objs)


def test_dxf_has_true_arcs():
    """The outline is one closed LWPOLYLINE whose arcs are true arcs (bulge = tan(sweep / 4)
    of each outline arc); holes are circles at their cutting diameter."""
    import ezdxf

    from cadgen.export.cutting import cut_profile
    from cadgen.hardware.specs import Arc
    d, res, out = built("hoeken")
    doc = ezdxf.readfile(out / d.name / "dxf" / "coupler.dxf")
    kinds = [e.dxftype() for e in doc.modelspace()]
    assert "SPLINE" not in kinds and "ARC" not in kinds and "LINE" not in kinds
    spec = res.items[[i.name for i in res.items].index("coupler")].spec
    (poly,) = doc.modelspace().query('LWPOLYLINE[layer=="OUTLINE"]')
    assert poly.closed
    segs = spec.outline()
    pts = poly.get_points("xyb")
    assert len(pts) == len(segs)
    for (x, y, b), s in zip(pts, segs):
        assert (x, y) == pytest.approx(s.start, abs=1e-8)
        assert b == pytest.approx(math.tan(s.sweep / 4) if isinstance(s, Arc) else 0.0, abs=1e-9)
    radii = sorted(round(e.dxf.radius, 6) for e in doc.modelspace() if e.dxftype() == "CIRCLE")
    prof = cut_profile(spec, "coupler", d)
    assert radii == sorted(round(h.cut_d / 2, 6) for h in prof.holes)
    svg = (out / d.name / "svg" / "coupler.svg").read_text()
    assert " A " in svg


def test_bom():
    d, res, out = built("cardan")
    bom = json.loads((out / d.name / "bom.json").read_text())
    hw = d.hardware
    rows = {r["item"]: r for r in bom["items"]}
    assert rows["ring_spacer"]["quantity"] == d.gears.bolt_count
    assert rows["ring"]["mass_g"] == pytest.approx(rows["ring"]["volume_mm3"] * hw.density / 1000, rel=1e-7)
    assert rows["pin_A"]["material"] == hw.pin_material
    assert rows["carrier"]["stock_thickness_mm"] == hw.link_thickness
    with open(out / d.name / "bom.csv") as fh:
        assert {r["item"] for r in csv.DictReader(fh)} == set(rows)
    # BOM quantities equal the assembly's instances: every part of the layout once, bought parts
    # summed by designation (counted here from the layout's parts, not from the BOM code)
    lay = __import__("cadgen.hardware.layout", fromlist=["layout"]).layout(d)
    inner = [n for n, p in lay.parts.items() if getattr(p.spec, "kind", "") == "bearing_inner"]
    assert len(inner) == 1     # the ball bearing: two rings in the assembly, one bearing to order
    assert sum(r["quantity"] for r in bom["items"]) == len(lay.parts) - len(inner)
    assert sorted(n for r in bom["items"] for n in r["parts"]) == sorted(lay.parts)
    desig = {}
    for n, p in lay.parts.items():
        if hasattr(p.spec, "designation") and n not in inner:
            desig[p.spec.designation] = desig.get(p.spec.designation, 0) + 1
    bought = {r["designation"]: r["quantity"] for r in bom["items"] if r["make_buy"] == "bought"}
    assert bought == desig
    assert bought["ISO 4762 M4x35-8.8"] == d.gears.bolt_count == bought["ISO 4032 M4-8"]
    assert bought["ISO 4762 M2.5x8-8.8"] == 2 and bought["DIN 471 4x0.4"] == 1
    assert bought["ISO 15 626 (6x19x6)"] == 1
    assert rows["ISO 4762 M5x16-8.8"]["optional"] is True
    made = [r for r in bom["items"] if r["make_buy"] == "made"]
    assert all(r["stock"] and r["note"] for r in made)
    assert rows["shaft_O"]["stock"].startswith("round bar Ø8 mm, cut to ")
    assert "mill keyseat 2 N9" in rows["shaft_O"]["note"] and "k6" in rows["shaft_O"]["note"]
    assert "drill Ø2.05 and tap M2.5" in rows["planet"]["note"]


def test_rebuild_is_cached(tmp_path):
    # speed is measured in benchmarks/bench_build.py; here: an unchanged rebuild builds nothing
    d, res, out = built("cardan")
    again = __import__("cadgen.export.pipeline", fromlist=["build"]).build(d, out)
    assert again.cached
    assert again.files == res.files   # same bytes: STEP timestamps are fixed


def test_rebuild_keeps_sweep_results_and_drops_stale_check(tmp_path):
    from cadgen.export.pipeline import build
    d, res, out = built("hoeken")
    (out / d.name / "sweep").mkdir(exist_ok=True)
    (out / d.name / "sweep" / "marker.txt").write_text("variant results")
    (out / d.name / "check.json").write_text("{}")
    build(d, out)
    assert (out / d.name / "sweep" / "marker.txt").read_text() == "variant results"
    assert not (out / d.name / "check.json").exists()
    assert json.loads((out / d.name / "manifest.json").read_text())["files"] == res.files


def test_failed_build_leaves_previous_output(tmp_path):
    from cadgen.export.pipeline import build
    d, res, out = built("hoeken")
    before = json.loads((out / d.name / "manifest.json").read_text())
    with pytest.raises(RuntimeError, match="fail_after"):
        build(d, out, fail_after=3)
    after = json.loads((out / d.name / "manifest.json").read_text())
    assert before == after
    assert not [p for p in out.iterdir() if p.name.startswith(".build-")]


def test_override_builds_elsewhere_and_cli(tmp_path, capsys):
    out = tmp_path / "o"
    # share the part cache so only changed parts are built
    shutil.copytree(built("hoeken")[2] / ".cache", out / ".cache")
    rc = main(["build", str(ROOT / "designs" / "hoeken.toml"), "-o", str(out), "--format", "step,dxf",
               "--set", "hardware.link_thickness=5", "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    files = set(summary["files"])
    assert "assembly.step" in files and "assembly.3mf" not in files
    assert not any(f.startswith("stl/") for f in files)
    assert main(["build", str(ROOT / "designs" / "hoeken.toml"), "-o", str(out),
                 "--set", "hardware.boss_diameter=3"]) == 2
    assert "hardware.boss_diameter" in capsys.readouterr().err
    assert main(["build", str(ROOT / "designs" / "hoeken.toml"), "-o", str(out), "--format", "obj"]) == 2


def test_cadquery_assembly_roundtrip(tmp_path):
    import cadquery as cq
    from cadgen.export.cq_bridge import to_cadquery
    d, res, out = built("hoeken")
    asm = to_cadquery(d, cache_dir=out / ".cache")
    assert isinstance(asm, cq.Assembly)
    names = {c.name for c in asm.children}
    assert names == set(__import__("cadgen.hardware.layout", fromlist=["layout"]).layout(d).parts)
    path = tmp_path / "asm.step"
    asm.export(str(path))
    back = cq.importers.importStep(str(path))
    vols = sorted(s.Volume() for s in back.solids().vals())
    want = sorted(it.props["volume"] for it in res.items for _ in it.instances)
    np.testing.assert_allclose(vols, want, rtol=1e-6)

"""Shop outputs: cutting DXFs (layers, callouts, kerf), nested sheets, gear data, identical bytes."""
import json
import shutil
import math
import subprocess
import sys

import pytest

pytest.importorskip("build123d")

from _builds import BY_NAME, built
from conftest import ROOT

LAYER_SET = {"OUTLINE", "THROUGH", "REAM", "TAP", "MARK"}


def _read(path):
    import ezdxf
    doc = ezdxf.readfile(path)
    auditor = doc.audit()
    assert not auditor.errors, (path, [str(e) for e in auditor.errors])
    return doc


@pytest.mark.parametrize("stem", sorted(BY_NAME))
def test_cutting_files_layers_and_every_hole(stem):
    """Every hole of every cut part is on the layer of its kind, at the pilot / tap drill /
    through diameter, and fitted bores carry their ISO 286 callout."""
    from cadgen.export.cutting import nominal_of
    from cadgen.hardware.specs import GearSpec, PlateSpec
    d, res, out = built(stem)
    folder = out / d.name
    for it in res.items:
        if not isinstance(it.spec, (PlateSpec, GearSpec)):
            continue
        doc = _read(folder / "dxf" / f"{it.name}.dxf")
        assert doc.dxfversion == "AC1024" and doc.header["$INSUNITS"] == 4
        assert LAYER_SET <= {ly.dxf.name for ly in doc.layers}
        msp = doc.modelspace()
        assert not msp.query("SPLINE"), it.name
        circles = {ly: [(c.dxf.center.x, c.dxf.center.y, 2 * c.dxf.radius)
                        for c in msp.query(f'CIRCLE[layer=="{ly}"]')] for ly in LAYER_SET}
        texts = [t.dxf.text for t in msp.query("TEXT")]
        for h in it.spec.holes:
            if h.kind == "ream":
                nom = nominal_of(h.fit, h.d)
                want = ("REAM", nom - d.hardware.ream_allowance)
                # the finished size is the middle of the zone: nominal + the zone's mean deviation
                from cadgen.standards.fits import hole_zone
                assert hole_zone(h.fit, nom).mean == pytest.approx(h.d, abs=1e-6)
                assert f"Ø{nom:g} {h.fit} ream" in texts
            elif h.kind == "tap":
                want = ("TAP", h.d)
                assert any(h.thread in t for t in texts)
            else:
                want = ("THROUGH", h.d)
            assert any(math.hypot(x - h.x, y - h.y) < 1e-6 and abs(dd - want[1]) < 1e-6
                       for x, y, dd in circles[want[0]]), (it.name, h)
        assert it.name in [t.dxf.text for t in msp.query('TEXT[layer=="MARK"]')]
        if isinstance(it.spec, PlateSpec) and d.hardware.fit != "clearance":
            assert msp.query('CIRCLE[layer=="REAM"]'), it.name


def test_ring_and_planet_dxf_are_polylines_within_tolerance():
    from build123d import Axis
    from shapely.geometry import LinearRing, Point

    from _builds import shapes
    d, res, out = built("cardan")
    sh = shapes("cardan")
    for name in ("ring", "planet"):
        doc = _read(out / d.name / "dxf" / f"{name}.dxf")
        polys = list(doc.modelspace().query('LWPOLYLINE[layer=="OUTLINE"]'))
        assert polys and all(p.closed for p in polys)
        # every vertex lies on the solid's bottom-face boundary
        face = sh[name][1].faces().sort_by(Axis.Z)[0]
        from cadgen.export.cutting import _wire_contour
        rings = [LinearRing(_wire_contour(w, 1e-4).points(0.01)) for w in face.wires()]
        for p in polys:
            for x, y, *_ in p.get_points("xyseb")[::7]:
                assert min(r.distance(Point(x, y)) for r in rings) < 2e-3
    texts = [t.dxf.text for t in _read(out / d.name / "dxf" / "planet.dxf").modelspace().query("TEXT")]
    assert any(t.startswith("span W") for t in texts)


def test_kerf_offsets_measured(tmp_path):
    """--kerf K: every outline grows by K/2 and every hole shrinks by K/2 (measured with shapely
    on the files read back)."""
    from shapely.geometry import Polygon
    from cadgen.cli import main
    k = 0.3
    for kerf, sub in ((0.0, "a"), (k, "b")):
        assert main(["build", str(BY_NAME["hoeken"]), "-o", str(tmp_path / sub), "--format", "dxf",
                     "--kerf", str(kerf)]) == 0
    import ezdxf
    from ezdxf import path as dpath
    for part in ("crank", "coupler", "base"):
        docs = [ezdxf.readfile(tmp_path / s / "hoeken" / "dxf" / f"{part}.dxf") for s in "ab"]
        outl = []
        for doc in docs:
            e = doc.modelspace().query('LWPOLYLINE[layer=="OUTLINE"]')[0]
            pts = [(v.x, v.y) for v in dpath.make_path(e).flattening(0.001)]
            outl.append(Polygon(pts))
        a, b = outl
        # offset outward by k/2: b equals a buffered by k/2 (up to the flattening)
        assert b.area > a.area
        assert b.symmetric_difference(a.buffer(k / 2, quad_segs=64)).area < 1e-2 * b.length * 0.01 + 1e-3
        assert b.hausdorff_distance(a) == pytest.approx(k / 2, abs=2e-3)
        for ly in ("REAM", "THROUGH"):
            ca = sorted((c.dxf.center.x, c.dxf.center.y, c.dxf.radius) for c in docs[0].modelspace().query(f'CIRCLE[layer=="{ly}"]'))
            cb = sorted((c.dxf.center.x, c.dxf.center.y, c.dxf.radius) for c in docs[1].modelspace().query(f'CIRCLE[layer=="{ly}"]'))
            assert len(ca) == len(cb)
            for (x0, y0, r0), (x1, y1, r1) in zip(ca, cb):
                assert (x0, y0) == pytest.approx((x1, y1)) and r1 == pytest.approx(r0 - k / 2, abs=1e-9)


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_nesting_places_every_part_inside_without_overlap(stem):
    from shapely.geometry import box

    from cadgen.export.cutting import cut_profile
    from cadgen.export.nesting import is_plate_stock, nest, nest_groups, placed_polygon
    from _builds import shapes
    d, res, out = built(stem)
    sh = shapes(stem)
    profiles = {it.name: cut_profile(it.spec, it.name, d, sh[it.name][1]) for it in res.items
                if is_plate_stock(it.spec)}
    W, H = d.hardware.sheet_size
    s = d.hardware.nest_spacing
    groups = nest_groups(d, res.items, profiles)
    assert sum(q for parts in groups.values() for _, _, q in parts) == \
        sum(it.quantity for it in res.items if is_plate_stock(it.spec))
    for (mat, t), parts in groups.items():
        placed = nest(parts, (W, H), s)
        assert len(placed) == sum(q for _, _, q in parts)
        prof = {n: p for n, p, _ in parts}
        polys = [(pl.sheet, placed_polygon(prof[pl.name], pl)) for pl in placed]
        inner = box(s, s, W - s, H - s)
        for sheet, poly in polys:
            assert inner.buffer(1e-6).contains(poly)
        for i in range(len(polys)):
            for j in range(i + 1, len(polys)):
                if polys[i][0] == polys[j][0]:
                    assert polys[i][1].distance(polys[j][1]) >= s - 1e-6
        assert (out / d.name / "nest").is_dir()


def test_nest_too_small_sheet_names_key(tmp_path, capsys):
    from cadgen.cli import main
    rc = main(["build", str(BY_NAME["hoeken"]), "-o", str(tmp_path), "--format", "dxf",
               "--set", "hardware.sheet_size=[20, 20]"])
    err = capsys.readouterr().err
    assert rc == 2 and "hardware.sheet_size" in err and "Traceback" not in err
    assert not (tmp_path / "hoeken").exists()


def test_gear_data_json():
    from cadgen.design.tables import gear_pair
    from cadgen.standards.involute import inv
    d, res, out = built("cardan")
    g = json.loads((out / d.name / "gear_data.json").read_text())
    pair = gear_pair(d.linkage, d.gears)
    m, z, a = pair.module, pair.z_planet, math.radians(pair.pressure_angle_deg)
    k = g["planet"]["span"]["k"]
    th = pair.planet.thinning
    ref = m * math.cos(a) * ((k - 0.5) * math.pi + z * inv(a)) + 2 * pair.profile_shift * m * math.sin(a) \
        - th * math.cos(a)
    assert g["planet"]["span"]["W_k_mm"] == pytest.approx(ref, abs=1e-9)
    assert g["planet"]["tip_diameter_mm"] == pytest.approx(m * (z + 2 + 2 * pair.profile_shift))
    assert g["ring"]["pins"]["lower_mm"] < g["ring"]["pins"]["M_mm"] < g["ring"]["pins"]["upper_mm"]


def test_step_products_are_bom_items_and_3mf_opens():
    import trimesh
    d, res, out = built("cardan")
    text = (out / d.name / "assembly.step").read_text(errors="replace")
    import re
    products = set(re.findall(r"PRODUCT\('([^']*)'", text)) - {d.name}
    assert products == {it.name for it in res.items}
    scene = trimesh.load(out / d.name / "assembly.3mf")
    assert len(scene.geometry) == sum(it.quantity for it in res.items)


def _build_in_fresh_process(folder, env_extra=None):
    import os
    env = dict(os.environ)
    env.pop("SOURCE_DATE_EPOCH", None)
    env.update(env_extra or {})
    subprocess.run([sys.executable, "-m", "cadgen.cli", "build", str(BY_NAME["cardan"]), "-o",
                    str(folder)], check=True, env=env, cwd=ROOT, capture_output=True)
    return {p.relative_to(folder / "cardan").as_posix(): p.read_bytes()
            for p in sorted((folder / "cardan").rglob("*")) if p.is_file()}


def test_two_builds_give_identical_bytes(tmp_path):
    """Two cold builds in fresh folders and fresh processes (other hash seeds): every file equal;
    SOURCE_DATE_EPOCH changes the dated files only, also when the parts come from the cache."""
    a = _build_in_fresh_process(tmp_path / "a", {"PYTHONHASHSEED": "1"})
    b = _build_in_fresh_process(tmp_path / "b", {"PYTHONHASHSEED": "2"})
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []
    assert b"2000-01-01T00:00:00" in a["assembly.step"]
    # the third build reads a's cache: a cached part or assembly must not carry a's dates
    shutil.copytree(tmp_path / "a" / ".cache", tmp_path / "c" / ".cache")
    c = _build_in_fresh_process(tmp_path / "c", {"SOURCE_DATE_EPOCH": "1700000000"})
    assert b"2023-11-14T22:13:20" in c["assembly.step"]
    changed = {k for k in a if a[k] != c[k]}
    assert "assembly.step" in changed and "assembly.3mf" in changed
    assert "bom.csv" not in changed and "layout.json" not in changed
    pdfs = [k for k in a if k.endswith(".pdf")]
    assert pdfs and all(b"/CreationDate (D:20000101000000" in a[k] for k in pdfs)
    assert all(b"/CreationDate (D:20231114221320" in c[k] for k in pdfs)


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_exploded_view_balloons_are_bom_numbers(stem):
    import re
    d, res, out = built(stem)
    folder = out / d.name
    bom = json.loads((folder / "bom.json").read_text())
    assert [r["no"] for r in bom["items"]] == list(range(1, len(bom["items"]) + 1))
    svg = (folder / "exploded.svg").read_text(encoding="utf-8")
    group = svg[svg.index('<g id="balloon-numbers">'):]
    numbers = [int(n) for n in re.findall(r">(\d+)</text>", group)]
    assert sorted(numbers) == [r["no"] for r in bom["items"]]
    # one balloon circle per item on the balloons layer
    layer = svg[svg.index('id="balloons"'):]
    layer = layer[:layer.index("</g>")]
    assert layer.count("<circle") == len(bom["items"])
    import matplotlib.image as mpimg
    img = mpimg.imread(folder / "exploded.png")
    assert 0.001 < (img[..., :3].mean(axis=2) < 0.5).mean() < 0.5


@pytest.mark.parametrize("args,env,key", [(["--kerf", "-0.1"], {}, "--kerf"),
                                          (["--kerf", "9"], {}, "--kerf"),
                                          ([], {"SOURCE_DATE_EPOCH": "yesterday"}, "SOURCE_DATE_EPOCH")])
def test_bad_kerf_and_date_name_the_key(tmp_path, capsys, monkeypatch, args, env, key):
    from cadgen.cli import main
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    rc = main(["build", str(BY_NAME["hoeken"]), "-o", str(tmp_path), "--format", "dxf,step", *args])
    err = capsys.readouterr().err
    assert rc == 2 and key in err and "Traceback" not in err
    assert not (tmp_path / "hoeken").exists()


def test_report_html_repeats(tmp_path):
    """The report carries no clock time: two reports of one design are the same bytes."""
    from cadgen.cli import main
    for sub in ("a", "b"):
        assert main(["report", str(BY_NAME["hoeken"]), "-o", str(tmp_path / sub), "--no-build",
                     "--no-check", "--no-animation"]) == 0
    a, b = ((tmp_path / s / "hoeken" / "report.html").read_bytes() for s in "ab")
    assert a == b and b"generated" not in a


def test_cached_gear_dxf_follows_the_backlash_limits(tmp_path):
    """The ring's cutting file carries its M_i limits: a change of checks.max_backlash (not in
    the part's spec) rebuilds it from the cache."""
    import ezdxf
    from cadgen.cli import main
    texts = []
    for mx in ("0.5", "0.3"):
        assert main(["build", str(BY_NAME["cardan"]), "-o", str(tmp_path), "--format", "dxf",
                     "--set", f"checks.max_backlash={mx}"]) == 0
        doc = ezdxf.readfile(tmp_path / "cardan" / "dxf" / "ring.dxf")
        texts.append(sorted(t.dxf.text for t in doc.modelspace().query("TEXT")))
    assert texts[0] != texts[1]

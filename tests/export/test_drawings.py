"""Drawings: every hole dimensioned from its datum with its fit's callout; the PDFs open and
render (pdftoppm) and carry the callouts as text (pdftotext)."""
import json
import math
import re
import shutil
import subprocess
from datetime import date

import pytest

pytest.importorskip("build123d")

from _builds import BY_NAME, built

from cadgen.export.pipeline import BOUGHT

STEMS = sorted(BY_NAME)


def _desc(svg_text):
    m = re.search(r'<desc id="cadgen-drawing">(.*?)</desc>', svg_text, re.S)
    assert m
    raw = m.group(1).replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
    return json.loads(raw)


def _expected_callout(h):
    from cadgen.standards import fits
    if h.kind == "ream":
        # the nominal size: the zone's middle is the modelled diameter
        nom = round(h.d * 2) / 2 if abs(h.d - round(h.d * 2) / 2) < 0.05 else None
        assert nom is not None
        z = fits.hole_zone(h.fit, nom)
        assert (z.min + z.max) / 2 == pytest.approx(h.d, abs=1e-6)
        return f"Ø{nom:g} {h.fit} ({z.min:.3f}/{z.max:.3f})"
    if h.kind == "tap":
        return h.thread
    return f"Ø{h.d:g} thru"


@pytest.mark.parametrize("stem", STEMS)
def test_every_hole_dimensioned_with_its_callout(stem):
    from cadgen.hardware.specs import GearSpec, PlateSpec
    d, res, out = built(stem)
    folder = out / d.name / "drawings"
    hw = d.hardware
    made = [it for it in res.items if not isinstance(it.spec, BOUGHT)]
    assert {p.stem for p in folder.glob("*.svg")} == {it.name for it in made}  # bought: none
    for it in made:
        text = (folder / f"{it.name}.svg").read_text(encoding="utf-8")
        meta = _desc(text)
        assert meta["part"] == it.name
        drawn = {t for t in re.findall(r">([^<>]+)</text>", text)}
        holes = list(getattr(it.spec, "holes", ()))
        if isinstance(it.spec, PlateSpec) and holes:
            datum, dk = (holes[0].x, holes[0].y), holes[0].kind
        else:
            datum, dk = (0.0, 0.0), None
        if isinstance(it.spec, GearSpec) and it.spec.kind == "planet":
            dk = "ream"
        for h in holes:
            got = [e for e in meta["holes"] if math.hypot(e["x"] - h.x, e["y"] - h.y) < 1e-6]
            assert got, (it.name, h)
            e = got[0]
            want = _expected_callout(h)
            assert e["callout"].startswith(want), (it.name, e["callout"], want)
            assert e["callout"] in drawn or f"{e.get('pattern')}x {e['callout']}" in drawn
            dist = math.hypot(h.x - datum[0], h.y - datum[1])
            if dist > 1e-6:
                assert e["datum_distance"] == pytest.approx(dist, abs=1e-6)
                if h.kind == "ream" and dk == "ream":
                    assert e["tolerance"] == hw.center_distance_tol
                else:
                    from cadgen.export.drawings import general_tolerance
                    assert e["tolerance"] == general_tolerance(hw.general_tolerance, dist)
                assert e["label"] in drawn
        title = meta["title"]
        assert title["design digest"] == d.digest[:16]
        assert title["general tolerance"] == f"ISO 2768-{hw.general_tolerance}"
        assert str(date.today().year) not in json.dumps(title)   # no clock time on the sheet


def test_iso2768_table():
    from cadgen.export.drawings import general_tolerance
    # ISO 2768-1 Table 1 (class m): 0.5-3: 0.1, 3-6: 0.1, 6-30: 0.2, 30-120: 0.3, 120-400: 0.5
    assert [general_tolerance("m", x) for x in (2, 4, 20, 100, 300, 700)] == \
        [0.1, 0.1, 0.2, 0.3, 0.5, 0.8]
    assert [general_tolerance("f", x) for x in (2, 10, 50)] == [0.05, 0.1, 0.15]
    assert general_tolerance("c", 6.0) == 0.3 and general_tolerance("c", 6.01) == 0.5


@pytest.mark.skipif(shutil.which("pdftoppm") is None or shutil.which("pdftotext") is None,
                    reason="poppler-utils (pdftoppm, pdftotext) not installed: the PDFs cannot be rendered here")
@pytest.mark.parametrize("stem", ["cardan", "hoeken"])
def test_pdf_opens_renders_and_carries_callouts(stem, tmp_path):
    d, res, out = built(stem)
    folder = out / d.name / "drawings"
    both = folder / "drawings.pdf"
    subprocess.run(["pdftoppm", "-png", "-r", "30", str(both), str(tmp_path / "p")], check=True)
    pngs = sorted(tmp_path.glob("p-*.png"))
    made = [it for it in res.items if not isinstance(it.spec, BOUGHT)]
    assert len(pngs) == len(made)
    import matplotlib.image as mpimg
    for p in pngs:
        img = mpimg.imread(p)
        dark = (img[..., :3].mean(axis=2) < 0.5).mean()
        assert 0.001 < dark < 0.5, p       # lines on a white page
    for it in made:
        txt = subprocess.run(["pdftotext", str(folder / f"{it.name}.pdf"), "-"], check=True,
                             capture_output=True, text=True).stdout
        meta = _desc((folder / f"{it.name}.svg").read_text(encoding="utf-8"))
        for e in meta["holes"]:
            assert e["callout"].split(" (")[0] in txt, (it.name, e["callout"])
        assert it.name in txt and "ISO 2768" in txt


def _texts(svg_text):
    """[(x, y, text)] paper mm (y up) of the sheet's texts."""
    got = re.findall(r'<text transform="translate\(([-\d.]+),([-\d.]+)\)[^>]*font-size="([\d.]+)"'
                     r'[^>]*>([^<]*)</text>', svg_text)
    return [(float(x), -float(y), t.replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&"),
             float(z)) for x, y, z, t in got]


def _circles(svg_text):
    i = svg_text.index('id="visible"')
    group = svg_text[i:svg_text.index("</g>", i)]
    return [tuple(map(float, c)) for c in
            re.findall(r'<circle cx="([-\d.e]+)" cy="([-\d.e]+)" r="([-\d.e]+)"', group)]


@pytest.mark.parametrize("stem", STEMS)
def test_hole_tables_give_every_hole_from_the_datum(stem):
    """Parts with many holes get a hole table: per letter a row with X and Y from the datum
    (recomputed here from the part's spec), the hole's callout and its distance from the datum
    with its tolerance; the letter on the plan view stands next to the circle of that hole, whose
    place on the sheet, measured from the datum's circle and divided by the scale, is X, Y."""
    from cadgen.hardware.specs import GearSpec, PlateSpec
    d, res, out = built(stem)
    folder = out / d.name / "drawings"
    tabled = 0
    for it in res.items:
        spec = it.spec
        if not isinstance(spec, (PlateSpec, GearSpec)):
            continue
        text = (folder / f"{it.name}.svg").read_text(encoding="utf-8")
        meta = _desc(text)
        entries = [e for e in meta["holes"] if "letter" in e]
        if not entries:
            continue
        tabled += 1
        s = float(meta["scale"].split(":")[0]) / float(meta["scale"].split(":")[1])
        texts = _texts(text)
        rows = {}
        for x, y, t, z in texts:
            rows.setdefault(round(y, 2), []).append((x, t))
        rows = [[t for _x, t in sorted(r)] for r in rows.values()]
        head = next(r for r in rows if r[:4] == ["HOLE", "X", "Y", "SIZE"])
        assert head[4].startswith("FROM ")
        if isinstance(spec, PlateSpec):
            datum = (spec.holes[0].x, spec.holes[0].y)
            holes = [(h.x, h.y) for h in spec.holes]
        else:                   # the ring's bolt circle, about the gear's axis
            k = spec.kwargs()
            datum = (0.0, 0.0)
            n, R, ph = k["bolt_count"], k["bolt_circle_diameter"] / 2, math.radians(k["bolt_phase_deg"])
            holes = [(R * math.cos(ph + 2 * math.pi * i / n), R * math.sin(ph + 2 * math.pi * i / n))
                     for i in range(n)]
        circles = _circles(text)
        assert len(entries) == len(holes)
        for e, (hx, hy) in zip(entries, holes):
            row = next(r for r in rows if len(r) == 5 and r[0] == e["letter"])
            assert float(row[1]) == pytest.approx(hx - datum[0], abs=0.005)
            assert float(row[2]) == pytest.approx(hy - datum[1], abs=0.005)
            assert row[3] == e["callout"]
            dist = math.hypot(hx - datum[0], hy - datum[1])
            if dist > 1e-6:
                assert row[4] == e["label"] and row[4].endswith(f"±{e['tolerance']:g}")
                assert f"{dist:.2f}" in row[4]
            else:
                assert row[4] == "datum"
        if isinstance(spec, PlateSpec):
            # the letters on the view: each next to its own hole's circle
            r0 = spec.holes[0].d / 2 * s
            c0 = next(c for c in circles if abs(c[2] - r0) < 0.01)
            for e, h in zip(entries, spec.holes):
                lx, ly = next((x, y) for x, y, t, z in texts if t == e["letter"] and z == 3.0)
                near = min(circles, key=lambda c: math.hypot(c[0] - lx, c[1] - ly) - c[2])
                assert near[2] == pytest.approx(h.d / 2 * s, abs=0.01), (it.name, e["letter"])
                assert (near[0] - c0[0]) / s == pytest.approx(h.x - datum[0], abs=0.01)
                assert (near[1] - c0[1]) / s == pytest.approx(h.y - datum[1], abs=0.01)
    if stem in ("cardan", "hoeken"):
        assert tabled >= 1          # their bases have many holes

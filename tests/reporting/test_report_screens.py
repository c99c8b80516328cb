"""The report on any screen, and what its pictures say.

In headless Chromium at 1400 px and 390 px (a phone): no horizontal scroll, no two label boxes
overlapping at any of several poses (also zoomed in, where poles leave the drawing), and a
point off the drawing shown at its edge with its coordinates. Without a browser: the gears'
tooth outlines against the textbook tooth thickness, the d_w chart's log axis, limit lines only
for limits a design sets, the clearance chart's measured / lower-bound split against its own
definition, animation.svg's title, frame-by-frame crank angle and scale bar against the layout.
Screenshots go to ``out/<name>/screens/`` to be looked at.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import numpy as np
import pytest

from cadgen.design.schema import from_dict, load_design
from conftest import ROOT
from test_report import Page, browser  # noqa: F401  (the browser fixture)

SVG = "{http://www.w3.org/2000/svg}"


# ----------------------------------------------------------------------------- gear outlines
def _crossings(poly: np.ndarray, r: float) -> np.ndarray:
    """Polar angles (rad) where the closed polyline crosses the circle of radius r."""
    P = np.vstack([poly, poly[:1]])
    rr = np.hypot(P[:, 0], P[:, 1]) - r
    out = []
    for k in range(len(P) - 1):
        a, b = rr[k], rr[k + 1]
        if a == 0 or a * b < 0:
            t = a / (a - b)
            x, y = P[k] + t * (P[k + 1] - P[k])
            out.append(math.atan2(y, x))
    return np.array(out)


@pytest.mark.parametrize("kind", ["planet", "ring"])
def test_gear_outline_tooth_thickness(kind):
    """The outline crosses the reference pitch circle 2 z times; the planet's tooth there is
    s = m (pi/2 + 2 x tan alpha) minus its backlash share (the ring's space widened by its
    share), the textbook ISO 21771 tooth thickness on the reference circle."""
    from cadgen.reporting.gears2d import planet_outline, ring_outline, tooth_geometry
    m, z, x, bl = 2.0, 24 if kind == "planet" else 48, 0.15, 0.05
    kw = {"module": m, "teeth": z, "pressure_angle_deg": 20.0, "profile_shift": x, "backlash": bl,
          "addendum_coef": 1.0, "dedendum_coef": 1.25, "root_fillet_coef": 0.2}
    g = tooth_geometry(kind, kw)
    poly = planet_outline(g) if kind == "planet" else ring_outline(g)
    r = m * z / 2
    a = _crossings(poly, r)
    assert len(a) == 2 * z
    # the lobe centred on +x: the two crossings nearest angle 0
    near = sorted(a, key=lambda v: abs(v))[:2]
    width = r * abs(near[0] - near[1])
    alpha = math.radians(20.0)
    if kind == "planet":
        want = m * (math.pi / 2 + 2 * x * math.tan(alpha)) - bl
    else:   # internal gear (KHK / ISO 21771 sign for internal gears): positive x widens the space
        want = m * (math.pi / 2 + 2 * x * math.tan(alpha)) + bl
    assert abs(width - want) < 1e-3, (width, want)      # the polyline between exact points: < 1 um
    # tip and root radii as the textbook gives them (external: r_a = r + m (1 + x))
    rad = np.hypot(poly[:, 0], poly[:, 1])
    if kind == "planet":
        assert abs(rad.max() - (r + m * (1 + x))) < 1e-9
        assert abs(rad.min() - (r - m * (1.25 - x))) < 1e-9
    else:
        assert abs(rad.min() - (r - m * (1 - x))) < 1e-9
        assert abs(rad.max() - (r + m * (1.25 + x))) < 1e-9


def test_report_draws_gear_teeth():
    from cadgen.hardware.layout import layout
    from cadgen.reporting.data import outlines_2d
    d = load_design(ROOT / "designs" / "cardan.toml")
    gears = {p["gear"]: p for p in outlines_2d(d, layout(d)) if p.get("gear")}
    assert set(gears) == {"ring", "planet"}
    for kind, p in gears.items():
        poly = np.asarray(p["inner"] if kind == "ring" else p["outline"])
        r = p["circles"][0][2]
        assert len(_crossings(poly, r)) == 2 * p["teeth"]
    assert gears["ring"]["teeth"] == 2 * gears["planet"]["teeth"]       # the Cardan ratio


# ----------------------------------------------------------------------------- charts
def _chart(doc: str, cid: str) -> str:
    m = re.search(rf'<svg class="chart" id="{cid}".*?</svg>', doc, re.S)
    assert m, cid
    return m.group(0)


def _report(tmp_path, data_changes=None, stem="hoeken"):
    from cadgen.reporting import write_report
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    if data_changes:
        data = dict(d.data)
        for k, v in data_changes.items():
            data[k] = dict(data.get(k, {}), **v)
        d = from_dict(data, source="test")
    res, _ = write_report(d, tmp_path, run_build=False, run_check=False)
    return d, res, res.path.read_text()


def test_dw_chart_is_logarithmic_with_infinity_marked(tmp_path):
    from cadgen.kinematics.invariants import instant_geometry
    d, res, doc = _report(tmp_path)
    svg = _chart(doc, "ch-dw")
    assert 'data-ylog="1"' in svg
    root = ET.fromstring(svg)
    ticks = [(float(t.get("y")), float(t.text)) for t in root.iter("text") if t.get("class") == "tick"
             and t.get("text-anchor") == "end"]
    # equal steps of pixel per decade: y is linear in log10(label)
    ys, vs = np.array([t[0] for t in ticks]), np.log10([t[1] for t in ticks])
    fit = np.polyfit(vs, ys, 1)
    assert np.allclose(np.polyval(fit, vs), ys, atol=0.02) and fit[0] < 0
    # Hoeken: the coupler translates at crank 90 deg (the pole at infinity); the chart says so
    m = d.mechanism().motion(np.radians([90.0]))
    assert str(instant_geometry(m.coupler).state[0]) == "translation"
    marks = [t for t in root.iter("text") if "xm" in (t.get("class") or "")]
    assert marks and all(t.text == "\u221e" for t in marks)
    x0, x1 = float(root.get("data-x0")), float(root.get("data-x1"))
    p0, p1 = float(root.get("data-px0")), float(root.get("data-px1"))
    xs = [x0 + (float(t.get("x")) - p0) / (p1 - p0) * (x1 - x0) for t in marks]
    assert any(abs(x - 90.0) < 0.5 for x in xs), xs


def _hlines(svg: str) -> list:
    return [float(v) for v in re.findall(r'<line class="lim"[^>]*y1="([-\d.]+)"', svg)]


def test_limit_lines_only_for_set_limits(tmp_path):
    _, _, doc = _report(tmp_path / "a")
    assert _hlines(_chart(doc, "ch-mu")) == []              # default 0..180: no limit set
    _, _, doc = _report(tmp_path / "b", {"checks": {"transmission_angle": [40.0, 180.0]}})
    svg = _chart(doc, "ch-mu")
    ys = _hlines(svg)
    assert len(ys) == 1
    root = ET.fromstring(svg)
    y0, y1 = float(root.get("data-y0")), float(root.get("data-y1"))
    q0, q1 = float(root.get("data-py0")), float(root.get("data-py1"))
    assert abs(y0 + (ys[0] - q0) / (q1 - q0) * (y1 - y0) - 40.0) < 0.02


def test_least_free_exact_against_its_definition():
    """Exact where a pair at the minimum was measured exactly; a lower bound only where every
    pair at the minimum is a bound; pairs that are joined never count."""
    from cadgen.reporting.render import least_free_exact

    def pr(kind, d, e):
        return SimpleNamespace(pair=SimpleNamespace(kind=kind), distance=np.array(d, float),
                               distance_exact=np.array(e, bool))
    mo = SimpleNamespace(poses_deg=np.arange(4.0), pairs=[
        pr("free", [1.0, 5.0, 2.0, 3.0], [True, False, False, True]),
        pr("free", [4.0, 0.5, 2.0, 3.0], [False, True, True, False]),
        pr("joint", [0.0, 0.0, 0.0, 0.0], [False] * 4)])
    assert least_free_exact(mo) == [True, True, True, True]
    mo.pairs[1].distance_exact[:] = False
    mo.pairs[0].distance_exact[2] = False
    assert least_free_exact(mo) == [True, False, False, True]
    mo.least_free_distance = np.array([1.0, 0.5, 2.0, 3.0])     # measured by the check itself
    assert least_free_exact(mo) == [True] * 4


def test_clearance_chart_marks_lower_bounds():
    from cadgen.reporting.html import _clearance_chart
    px = np.arange(10.0)
    s = {"min_clearance_free": [1.0] * 10, "min_clearance_free_exact": [True] * 4 + [False] * 6}
    svg = _clearance_chart(px, s, 0.2, (0.0, 9.0), [], False)
    lines = re.findall(r'<polyline class="([^"]+)" points="([^"]+)"', svg)
    kinds = {c: len(p.split()) for c, p in lines}
    assert kinds == {"s1": 4, "s1 lb": 7}          # the bound run joined to its measured neighbour
    assert "6 of 10 poses are lower bounds" in svg
    s.pop("min_clearance_free_exact")
    assert "lb" not in _clearance_chart(px, s, 0.2, (0.0, 9.0), [], False)


# ----------------------------------------------------------------------------- animation.svg
@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_animation_has_title_angle_and_scale(stem):
    from cadgen.hardware.layout import layout
    from cadgen.reporting import animation_svg
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    svg = animation_svg(d, frames=40)
    root = ET.fromstring(svg)
    assert root.find(f"{SVG}text[@id='title']").text == d.name
    lo, hi = layout(d).sweep
    full = abs((hi - lo) - 2 * math.pi) < 1e-12
    th = (np.linspace(lo, lo + 2 * math.pi, 41) if full else
          np.concatenate([np.linspace(lo, hi, 21), np.linspace(lo, hi, 21)[-2::-1]]))
    texts = root.findall(f"{SVG}g[@id='crank-angle']/{SVG}text")
    assert len(texts) == len(th)
    for t, a in zip(texts, np.degrees(th)):
        v = float(re.search(r"crank ([-\d.]+)", t.text).group(1))
        assert abs(v - a % 360.0) < 0.051 or abs(abs(v - a % 360.0) - 360.0) < 0.051
    # the scale bar: a round length, drawn at the mechanism's own scale (px per mm of the
    # nested picture's viewBox)
    bar = root.find(f"{SVG}g[@id='scale-bar']")
    L, Lp = float(bar.get("data-mm")), float(bar.get("data-px"))
    mant = L / 10 ** math.floor(math.log10(L))
    assert min(abs(mant - m) for m in (1, 2, 5)) < 1e-9
    inner = root.find(f"{SVG}svg")
    vb = [float(v) for v in inner.get("viewBox").split()]
    assert abs(Lp - L * float(inner.get("width")) / vb[2]) < 1e-3
    x = [float(ln.get("x2")) - float(ln.get("x1")) for ln in bar.findall(f"{SVG}line")][0]
    assert abs(x - Lp) < 2e-3
    assert bar.find(f"{SVG}text").text == f"{L:g} mm"


def test_animation_shows_the_angle_of_the_pose(browser, tmp_path):  # noqa: F811
    from cadgen.reporting import animation_svg
    d = load_design(ROOT / "designs" / "hoeken.toml")
    path = tmp_path / "a.svg"
    path.write_text(animation_svg(d, frames=40, duration=4.0))
    pg = Page(browser, path.resolve().as_uri())
    try:
        page = pg.page
        page.evaluate("document.documentElement.pauseAnimations()")
        n = page.evaluate("document.querySelectorAll('#crank-angle text').length")
        for t in (0.0, 0.9, 2.05, 3.3):
            page.evaluate(f"document.documentElement.setCurrentTime({t})")
            page.wait_for_timeout(50)
            vis = page.evaluate("Array.from(document.querySelectorAll('#crank-angle text'))"
                                ".filter(function(e){return getComputedStyle(e).visibility==='visible';})"
                                ".map(function(e){return +e.dataset.frame;})")
            assert vis == [round(t / 4.0 * (n - 1))], (t, vis)
        pg.assert_clean()
    finally:
        pg.close()


# ----------------------------------------------------------------------------- screens
def _labels(page) -> list:
    return page.evaluate("""Array.from(document.querySelectorAll('#labels text.lbl')).filter(
        function(e){return e.style.display!=='none' && e.textContent;}).map(function(e){
        var r=e.getBoundingClientRect();return {k:e.id,text:e.textContent,off:e.dataset.off==='1',
        b:[r.left,r.top,r.width,r.height]};})""")


def _overlaps(L: list) -> list:
    bad = []
    for i in range(len(L)):
        for j in range(i + 1, len(L)):
            a, b = L[i]["b"], L[j]["b"]
            w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
            h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
            if w > 0.5 and h > 0.5:
                bad.append((L[i]["k"], L[j]["k"], w, h))
    return bad


def _check_offcanvas(page, L: list):
    """Every label marked off the drawing names a point outside the visible drawing, and its
    coordinates; every other label's point is on the drawing."""
    rect = page.evaluate("(function(){var r=document.getElementById('mech').getBoundingClientRect();"
                         "return [r.left,r.top,r.width,r.height];})()")
    for lab in L:
        k = lab["k"][2:]
        if k.startswith("j-"):
            continue
        p = page.evaluate(f"(function(){{var m=document.getElementById('m-{k}');var s=document.getElementById('mech');"
                          f"var pt=s.createSVGPoint();pt.x=+m.getAttribute('cx');pt.y=+m.getAttribute('cy');"
                          f"var q=pt.matrixTransform(m.getScreenCTM());return [q.x,q.y,+m.getAttribute('cx'),"
                          f"+m.getAttribute('cy')];}})()")
        inside = rect[0] <= p[0] <= rect[0] + rect[2] and rect[1] <= p[1] <= rect[1] + rect[3]
        if lab["off"]:
            assert not inside or min(p[0] - rect[0], rect[0] + rect[2] - p[0], p[1] - rect[1],
                                     rect[1] + rect[3] - p[1]) < 20, lab
            xy = re.search(r"\(([-\d.]+), ([-\d.]+)\)", lab["text"])
            assert xy and abs(float(xy.group(1)) - p[2]) <= 0.051 and abs(float(xy.group(2)) - p[3]) <= 0.051
            assert page.evaluate(f"document.getElementById('e-{k}').style.display") != "none"
        else:
            assert inside, lab


@pytest.mark.parametrize("stem", ["hoeken", "cardan", "rau", "chebyshev"])
def test_report_fits_every_screen(browser, tmp_path, stem):  # noqa: F811
    """1400 px and a 390 px phone: no horizontal scroll; at eight poses, and zoomed in, no two
    labels overlap, and a point off the drawing is marked at its edge with its coordinates."""
    d, res, _ = _report(tmp_path, stem=stem)
    shots = ROOT / "out" / stem / "screens"
    shots.mkdir(parents=True, exist_ok=True)
    for width in (1400, 390):
        pg = Page(browser, res.path.resolve().as_uri())
        page = pg.page
        try:
            page.set_viewport_size({"width": width, "height": 900})
            page.wait_for_function("window.cadgenReport && window.cadgenReport.draws > 0", timeout=10_000)
            sw = page.evaluate("document.documentElement.scrollWidth")
            assert sw <= width, (stem, width, sw)
            assert page.evaluate("document.body.scrollWidth") <= width
            n = page.evaluate("cadgenReport.data.frames")
            seen_off = 0
            for zoom in (0, 2):
                for _ in range(zoom):
                    page.click("#zin")
                for i in np.linspace(0, n - 1, 8).round().astype(int):
                    page.evaluate(f"cadgenReport.setPose({int(i)})")
                    L = _labels(page)
                    assert L, (stem, width, i)
                    assert not _overlaps(L), (stem, width, zoom, int(i), _overlaps(L))
                    _check_offcanvas(page, L)
                    seen_off += sum(lab["off"] for lab in L)
            if stem == "hoeken":
                assert seen_off > 0          # C and W leave the drawing there
            page.evaluate("cadgenReport.setPose(cadgenReport.data.start_index)")
            page.click("#zfit")
            page.screenshot(path=str(shots / f"page_{width}.png"), full_page=True)
            page.locator("#mech").screenshot(path=str(shots / f"mech_{width}.png"))
            pg.assert_clean()
        finally:
            pg.close()


@pytest.mark.parametrize("width", [1400, 390])
def test_sweep_page_fits_every_screen(browser, tmp_path, width):  # noqa: F811
    """summary.html of a small sweep: its two pictures load, nothing scrolls sideways (the
    tables scroll in their own box)."""
    from cadgen.sweeps import run_sweep
    res = run_sweep(ROOT / "designs" / "hoeken.toml", ["linkage.crank=18:22:3", "linkage.tracer[0]=95:105:2"],
                    out=tmp_path, jobs=1, progress=False)
    pg = Page(browser, (res.sweep_dir / "summary.html").resolve().as_uri())
    try:
        page = pg.page
        page.set_viewport_size({"width": width, "height": 900})
        page.wait_for_function("Array.from(document.images).every(function(i){return i.complete;})")
        assert page.evaluate("Array.from(document.images).map(function(i){return i.naturalWidth>0;})") == [True, True]
        assert page.evaluate("document.documentElement.scrollWidth") <= width
        shots = ROOT / "out" / "hoeken" / "screens"
        shots.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(shots / f"sweep_{width}.png"), full_page=True)
        pg.assert_clean()
    finally:
        pg.close()


def test_sections_are_a_list_another_stage_extends(tmp_path):
    """A section added through the context appears, in order, as its own <section>; the loads
    hook stays out until the loads stage fills it."""
    from cadgen.reporting.data import collect
    from cadgen.reporting.html import page_sections, render_html
    d = load_design(ROOT / "designs" / "hoeken.toml")
    ctx = collect(d)
    ctx.update(mu_limits=None, mesh=None)
    ids = [s[0] for s in page_sections(ctx)]
    assert ids == ["summary", "motion", "verdicts", "bom"]
    ctx["sections"] = [("extra", "An extra <b>section</b>", lambda c: "<p id=extra-body>42</p>")]
    ctx["loads_html"] = "<p id=loads-body>loads</p>"
    doc = render_html(ctx, d)
    i = [doc.index(f'<section id="sec-{k}">') for k in ("summary", "motion", "verdicts", "bom", "loads", "extra")]
    assert i == sorted(i)
    assert "An extra &lt;b&gt;section&lt;/b&gt;" in doc and "<p id=extra-body>42</p>" in doc

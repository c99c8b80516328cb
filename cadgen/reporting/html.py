"""The report page as one self-contained HTML document (:func:`render_html`).

Knows the page's markup: the section builders (summary, charts, verdicts, build, BOM, the
mechanism drawing's skeleton with its pole and joint labels), the list of sections below the
drawing (:data:`SECTIONS`, extended by later stages), the assets inlined into it (``assets/report.css``,
``assets/app.js``, ``assets/view3d.js`` and the vendored three.js, read through
:mod:`importlib.resources`) and the Content-Security-Policy hashes of exactly the inlined text.
Works on the dict :func:`cadgen.reporting.data.collect` returns; imports numpy, :mod:`.charts`,
:mod:`.escape` and the ground floor (version).
"""
from __future__ import annotations

import base64
import hashlib
import json
import math
import re
from importlib import resources

import numpy as np

from .charts import Chart
from .escape import esc, json_for_script


# ----------------------------------------------------------------------------- assets
def asset_text(name: str) -> str:
    """A file of ``cadgen/reporting/assets/`` (shipped in the wheel) as text."""
    return resources.files("cadgen.reporting").joinpath("assets", name).read_text(encoding="utf-8")


def inline_script(name: str) -> str:
    """One of our scripts, checked to be safe inside ``<script>``."""
    src = asset_text(name)
    if any(bad in src.lower() for bad in ("</script", "<!--", "<script")):
        raise RuntimeError(f"assets/{name} contains a script tag or comment opener; cannot inline it")
    return src


def three_info() -> dict:
    return json.loads(asset_text("three.json"))


def three_classic_script() -> str:
    """The vendored ES module turned into a classic script defining ``CADGEN_THREE``.

    three.module.min.js (0.170) imports nothing and ends in one ``export{a as B,...};``; that
    statement becomes ``return{B:a,...}`` of a strict-mode function, so the page needs no
    module loading (no blob: or data: URL, nothing a CSP or a file:// origin could refuse).
    """
    src = inline_script("three.module.min.js")
    i = src.rfind("export{")
    j = src.find("}", i)
    if i < 0 or j < 0 or src[j + 1:].strip() not in ("", ";"):
        raise RuntimeError("vendored three.js does not end in one export{...} statement")
    if re.match(r"\s*(/\*.*?\*/\s*)*import[\s{*]", src, re.S):
        raise RuntimeError("vendored three.js imports another module (use a self-contained build)")
    names = []
    for spec in src[i + 7:j].split(","):
        local, _, exported = spec.strip().partition(" as ")
        names.append(f"{(exported or local).strip()}:{local.strip()}")
    return ("var CADGEN_THREE=(function(){\"use strict\";\n" + src[:i] + "\nreturn{"
            + ",".join(names) + "};})();")


def _legend_html(kind: str) -> str:
    items = [("#111", "links"), ("#d9480f", "tracer path (working interval)"),
             ("#c62828", "straightness zone"), ("#2255cc", "inflection circle, W"),
             ("#e8590c", "tangential circle"), ("#2b8a3e", "pole tangent / normal"),
             ("#d6336c", "tracer curvature centre C, osculating circle")]
    if kind == "fourbar":
        items.insert(3, ("#7048e8", "collineation axis PQ"))
    marks = [("#e03131", "P velocity pole"), ("#2255cc", "W inflection pole"),
             ("#e8590c", "J acceleration pole"), ("#0b7285", "U Ball's point"),
             ("#d6336c", "C tracer curvature centre")]
    if kind == "fourbar":
        marks.insert(1, ("#7048e8", "Q relative pole"))
    return ('<div class="legend">' + "".join(f"<span><b style='border-color:{c}'></b>{esc(t)}</span>"
                                             for c, t in items)
            + "".join(f"<span><i class='dot' style='background:{c}'></i>{esc(t)}</span>" for c, t in marks)
            + "</div>")


def _kv_table(rows) -> str:
    return ('<div class="tw"><table class="kv">' + "".join(f"<tr><th>{esc(k)}</th><td>{v}</td></tr>"
                                                          for k, v in rows) + "</table></div>")


def _num(v, fmt="{:.4g}") -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "&ndash;"
    if isinstance(v, (int, float)):
        return esc(fmt.format(v))
    return esc(v)


def _bom_html(bom: dict | None) -> str:
    if not bom:
        return '<div class="missing">No BOM: the design was not built (run without --no-build).</div>'
    head = ["item", "qty", "material", "stock", "volume (mm³)", "mass (g)", "total (g)", "parts",
            "description"]
    rows = []
    for r in bom.get("items", []):
        rows.append("<tr>" + "".join([
            f"<td>{esc(r.get('item'))}</td>", f"<td class=num>{_num(r.get('quantity'), '{}')}</td>",
            f"<td>{esc(r.get('material'))}</td>", f"<td>{esc(r.get('stock'))}</td>",
            f"<td class=num>{_num(r.get('volume_mm3'), '{:.1f}')}</td>",
            f"<td class=num>{_num(r.get('mass_g'), '{:.2f}')}</td>",
            f"<td class=num>{_num(r.get('total_mass_g'), '{:.2f}')}</td>",
            f"<td>{esc(' '.join(r.get('parts', [])))}</td>", f"<td>{esc(r.get('description'))}</td>"])
            + "</tr>")
    total = bom.get("total_mass_g")
    return (f'<div class="tw"><table id="bom"><tr>{"".join(f"<th>{h}</th>" for h in head)}</tr>'
            f'{"".join(rows)}<tr><th colspan=6>total mass</th><td class=num>{_num(total, "{:.2f}")}</td>'
            f'<td colspan=2></td></tr></table></div>')


def _verdicts_html(check: dict | None, status: str) -> str:
    if not check:
        return f'<div class="missing" id="check-missing">cadgen check: {esc(status)}.</div>'
    rep = check["report"]
    V = rep.get("verdicts", [])
    bad = [v for v in V if not v.get("passed")]
    head = (f'<p id="check-verdict">cadgen check: <span class="{"pass" if rep.get("passed") else "fail"}">'
            f'{"PASS" if rep.get("passed") else "FAIL"}</span> &mdash; {len(V) - len(bad)} of {len(V)} '
            f'checks hold over {esc(rep.get("n_poses"))} poses ({esc(status)}).</p>')

    def table(vs, tid):
        rows = []
        for v in vs:
            thr = v.get("threshold")
            thr = ", ".join(_num(t) for t in thr) if isinstance(thr, list) else _num(thr)
            bands = ", ".join(f"{a:g}..{b:g}" for a, b in (v.get("fail_bands") or [])[:6])
            rows.append(
                f'<tr><td class="{"pass" if v.get("passed") else "fail"}">{"pass" if v.get("passed") else "FAIL"}'
                f'</td><td>{esc(v.get("check"))}</td><td>{esc(v.get("subject"))}</td>'
                f'<td class=num>{_num(v.get("value"))}</td><td class=num>{thr}</td><td>{esc(v.get("unit"))}</td>'
                f'<td class=num>{_num(v.get("worst_pose_deg"), "{:g}")}</td><td>{esc(bands)}</td>'
                f'<td>{esc(v.get("message"))}</td></tr>')
        return (f'<div class="tw"><table id="{tid}"><tr><th></th><th>check</th><th>subject</th>'
                f'<th>value</th><th>limit</th><th>unit</th><th>worst at (deg)</th>'
                f'<th>fail bands (deg)</th><th>message</th></tr>{"".join(rows)}</table></div>')

    # one row per check kind (worst case), then everything
    kinds: dict = {}
    for v in V:
        kinds.setdefault(v.get("check"), []).append(v)
    summary = []
    for k, vs in kinds.items():
        nb = sum(1 for v in vs if not v.get("passed"))
        summary.append(f"<tr><td class='{'fail' if nb else 'pass'}'>{'FAIL' if nb else 'pass'}</td>"
                       f"<td>{esc(k)}</td><td class=num>{len(vs) - nb} / {len(vs)}</td></tr>")
    out = [head, f'<div class="tw"><table id="check-kinds"><tr><th></th><th>check</th><th>hold</th></tr>'
                 f'{"".join(summary)}</table></div>']
    if bad:
        out.append("<h3>Failures</h3>" + table(bad, "check-failures"))
    tb = (rep.get("info") or {}).get("tracer_budget")
    if tb:
        out.append(_budget_html(tb))
    out.append(f"<details><summary>all {len(V)} verdicts</summary>{table(V, 'check-all')}</details>")
    return "".join(out)


def _budget_html(tb: dict) -> str:
    """The tracer's error budget line: worst case (clearances at least material, with the
    dimensions' corners) first, the statistical figures beside it."""
    st = tb.get("statistical") or {}
    stat = (f"; statistical {_num(st.get('three_sigma_mm'))} mm (mean + 3 sigma), RSS "
            f"{_num(tb.get('rss_mm'))} mm" if st else "")
    clear = tb.get("clearance_worst_case_mm", tb.get("budget_mm"))
    return (f"<p>Tracer error budget, worst case: straightness {_num(tb.get('zone_mm'))} mm + 2 × "
            f"{_num(tb.get('normal_max_mm'))} mm joint play (least material) = {_num(clear)} mm; "
            f"with the centre-distance tolerance <b>{_num(tb.get('budget_mm'))} mm</b>{stat}; over "
            f"{_num((tb.get('interval_deg') or [None])[0], '{:g}')}..."
            f"{_num((tb.get('interval_deg') or [None, None])[-1], '{:g}')} deg.</p>")


def _build_html(build: dict | None) -> str:
    if not build:
        return '<div class="missing" id="build-missing">cadgen build: not run.</div>'
    man = build.get("manifest") or {}
    bom = build.get("bom") or {}
    n = sum(int(r.get("quantity", 0)) for r in bom.get("items", []))
    warns = man.get("warnings") or []
    rows = [("verdict", f'<span class="pass">OK</span> &mdash; {n} parts ({len(bom.get("items", []))} distinct), '
                        f'{len(man.get("files", {}))} files ({esc(build.get("status", ""))})'),
            ("formats", esc(", ".join(man.get("formats", [])))),
            ("mesh tolerance", esc(f"{(man.get('tolerances') or {}).get('mesh_linear_mm', '')} mm, "
                                   f"{(man.get('tolerances') or {}).get('mesh_angular_deg', '')} deg")),
            ("warnings", "<br>".join(esc(w) for w in warns) if warns else "none")]
    return _kv_table(rows)


def _charts_html(ctx: dict) -> str:
    d = ctx["data"]
    deg = np.array(d["crank_deg"])
    xr = (float(deg[0]), float(deg[-1] if not d["full_turn"] else deg[0] + 360.0))
    work = [(d["interval_deg"][0], d["interval_deg"][1], "work")]
    if d["full_turn"]:
        work += [(d["interval_deg"][0] - 360, d["interval_deg"][1] - 360, "work"),
                 (d["interval_deg"][0] + 360, d["interval_deg"][1] + 360, "work")]
    charts = []
    st = ctx["straight"]
    z = ctx["zone"]
    charts.append(Chart(
        "ch-straight", f"Tracer path in its minimum zone ({z.width:.4g} mm)", "position along the zone (mm)",
        "deviation (mm)", (float(st["along"].min()), float(st["along"].max())),
        series=[(st["along"], st["dev"], "s2", f"tracer path, {d['interval_deg'][0]:g}..{d['interval_deg'][1]:g} deg")],
        hlines=[(z.width / 2, "zl", "zone lines"), (-z.width / 2, "zl", "")],
        cursor="zone", caption=f"zone width {z.width:.4g} mm, stroke {z.stroke:.4g} mm (normal "
                               f"direction magnified)").svg())
    geo = d["geo"]
    if geo.get("mu_deg") is not None:
        lim = ctx.get("mu_limits")
        mu = np.array([np.nan if v is None else v for v in geo["mu_deg"]])
        hl = []
        # a limit line only for a bound the design sets (the default 0 / 180 deg sets none)
        if lim and lim[0] > 0.0:
            hl.append((lim[0], "lim", f"checks.transmission_angle lower bound {lim[0]:g} deg"))
        if lim and lim[1] < 180.0:
            hl.append((lim[1], "lim", f"checks.transmission_angle upper bound {lim[1]:g} deg"))
        charts.append(Chart("ch-mu", "Transmission angle", "crank angle (deg)", "deg", xr,
                            series=[(deg, mu, "s1", "transmission angle μ")], hlines=hl,
                            xbands=work).svg())
    sp = np.array([np.nan if v is None else v for v in geo["speed"]])
    charts.append(Chart("ch-speed", "Tracer speed", "crank angle (deg)", "mm/s at 1 rad/s crank", xr,
                        series=[(deg, sp, "s3", "tracer speed |v|")], xbands=work).svg())
    charts.append(_dw_chart(deg, geo, xr, work))
    chk = ctx["check"]
    if chk and chk.get("series"):
        s = chk["series"]
        px = np.asarray(chk["poses_deg"], float)
        rep = chk["report"]
        thr = next((v.get("threshold") for v in rep.get("verdicts", []) if v.get("check") == "clearance"), None)
        fails = [(float(a), float(b), "failband") for v in rep.get("verdicts", []) if not v.get("passed")
                 for a, b in (v.get("fail_bands") or [])]
        merged: list = []
        for a, b, c in sorted(fails):
            if merged and a <= merged[-1][1] + 1.0:
                merged[-1] = (merged[-1][0], max(merged[-1][1], b + 0.5), c)
            else:
                merged.append((a, b + 0.5, c))
        work = work + merged
        if "min_clearance_free" in s:
            charts.append(_clearance_chart(px, s, thr, xr, work, bool(fails)))
        if "backlash_mm" in s:
            v = next((v for v in rep.get("verdicts", []) if v.get("check") == "backlash"), {})
            lim = v.get("threshold") or [None, None]
            charts.append(Chart("ch-backlash", "Circumferential backlash, ring|planet (cadgen check)",
                                "crank angle (deg)", "mm", xr,
                                series=[(px, np.asarray(s["backlash_mm"], float), "s2", "backlash")],
                                hlines=[(lim[0], "lim", "checks.min_backlash / max_backlash"), (lim[1], "lim", "")],
                                xbands=work).svg())
    elif chk:
        charts.append('<div class="missing" id="check-curves-missing">check.json holds no per-pose curves '
                      '(it was read from disk, not run here): run cadgen report without --no-check.</div>')
    else:
        charts.append(f'<div class="missing" id="check-curves-missing">Clearance / backlash curves: '
                      f'cadgen check {esc(ctx["check_status"])}.</div>')
    return '<div class="charts">' + "".join(charts) + "</div>"


def _dw_chart(deg, geo: dict, xr: tuple, work: list) -> str:
    """d_w on a log scale (it grows without bound near a translation of the coupler), with
    "∞" marked at the poses where the coupler translates (the pole at infinity)."""
    dw = np.array([np.nan if v is None else v for v in geo["d_w"]])
    st = geo.get("state") or []
    inf_at = [float(a) for a, k in zip(deg, st) if k == "translation"]
    marks, last = [], None
    for a in inf_at:                    # one mark per run of translating poses
        if last is None or a - last > 2.0:
            marks.append((a, "\u221e", "inf"))
        last = a
    fin = dw[np.isfinite(dw) & (dw > 0)]
    cap = "log scale"
    if marks:
        cap += (f"; \u221e: the coupler translates (pole at infinity, d_w infinite) at "
                + ", ".join(f"{a:g}" for a, _, _ in marks[:6]) + " deg")
    if fin.size:
        cap += f"; {fin.min():.4g} .. {fin.max():.4g} mm where finite"
    return Chart("ch-dw", "Inflection circle diameter", "crank angle (deg)", "d_w (mm, log scale)", xr,
                 series=[(deg, dw, "s4", "d_w")], xbands=work, ylog=True, xmarks=marks,
                 caption=cap).svg()


def _clearance_chart(px, s: dict, thr, xr: tuple, work: list, fails: bool) -> str:
    """The least clearance over the free pairs as the check measured it: solid where the
    least pair's distance is an exact mesh distance, dashed and labelled where every pair was
    farther than the check's query horizon and only a lower bound (bounding spheres / boxes)
    is known (``min_clearance_free_exact``; without that field every value is drawn as a
    reading of unknown kind)."""
    y = np.asarray(s["min_clearance_free"], float)
    y = np.where(np.isfinite(y), y, np.nan)
    ex = s.get("min_clearance_free_exact")
    series = []
    cap = []
    if ex is not None and len(ex) == len(y):
        ex = np.array([bool(v) for v in ex])
        lb = ~ex
        meas = np.where(ex, y, np.nan)
        # a lower-bound run is drawn to its neighbouring measured poses, so the two kinds join
        near = lb.copy()
        near[1:] |= lb[:-1]
        near[:-1] |= lb[1:]
        lower = np.where(near, y, np.nan)
        if ex.any():
            series.append((px, meas, "s1", "measured least clearance (exact mesh distance)"))
        if lb.any():
            series.append((px, lower, "s1 lb", "lower bound only: no pair within the check's query horizon"))
            cap.append(f"{int(lb.sum())} of {len(ex)} poses are lower bounds (dashed)")
    else:
        series.append((px, y, "s1", "least clearance, free pairs"))
    if fails:
        cap.append("red: crank angles where a check fails")
    return Chart("ch-clear", "Least clearance between parts not joined (cadgen check)",
                 "crank angle (deg)", "mm", xr, series=series,
                 hlines=[(thr, "lim", f"checks.min_clearance {thr:g} mm")] if thr is not None else [],
                 xbands=work, caption="; ".join(cap)).svg()


def _summary_html(ctx: dict) -> str:
    an = ctx["analysis"]
    st = an.get("straightness", {})
    rows = []
    if an.get("kind") == "fourbar":
        L = an.get("lengths", {})
        rows.append(("linkage", esc(f"four-bar, ground {L.get('ground')}, crank {L.get('crank')}, "
                                    f"coupler {L.get('coupler')}, walker {L.get('walker')} mm, "
                                    f"branch {L.get('branch')}, tracer (u, v) = {L.get('tracer')}")))
        cl = an.get("classification", {})
        rows.append(("class", esc(f"{cl.get('class')} (Barker {cl.get('barker')})")))
        ta = an.get("transmission_angle_deg", {})
        rows.append(("transmission angle", esc(f"{ta.get('min', float('nan')):.2f} .. "
                                               f"{ta.get('max', float('nan')):.2f} deg over the interval")))
    else:
        g = an.get("gears", {})
        rows.append(("linkage", esc(f"Cardan pair, ring {g.get('ring_teeth')} / planet {g.get('planet_teeth')}"
                                    f" teeth, module {g.get('module')} mm, R = {g.get('ring_pitch_radius')} mm")))
    rows.append(("working interval", esc(f"{an['straightness']['interval_deg'][0]:g} .. "
                                         f"{an['straightness']['interval_deg'][1]:g} deg crank")))
    rows.append(("straightness (minimum zone)", f"<b>{_num(st.get('zone_width'))} mm</b> over a stroke "
                                                f"of {_num(st.get('stroke'))} mm"))
    vv = st.get("velocity_variation")
    rows.append(("velocity variation", _num(vv * 100 if vv is not None else None, "{:.3g}") + " %"))
    return _kv_table(rows)


def _readout_html(kind: str) -> str:
    keys = [("P", "velocity pole P"), ("Q", "relative pole Q"), ("W", "inflection pole W"),
            ("d_w", "inflection circle diameter d_w"), ("d_t", "tangential circle diameter d_t"),
            ("J", "acceleration pole J"), ("U", "Ball's point U"), ("T", "tracer T"),
            ("C", "tracer curvature centre C"), ("rho", "tracer radius of curvature"),
            ("speed", "tracer speed (mm/s at 1 rad/s)"), ("omega", "ω of the moving plane (rad/s)"),
            ("mu", "transmission angle μ")]
    if kind != "fourbar":
        keys = [k for k in keys if k[0] not in ("Q", "mu")]
    return '<div class="readout" id="readout">' + "".join(
        f'<div><span>{esc(t)}</span><span id="v-{k}">&ndash;</span></div>' for k, t in keys) + "</div>"


def _mech_svg(kind: str) -> str:
    """The mechanism drawing; the page script fills in the geometry of the current pose."""
    fb = kind == "fourbar"
    s = ['<svg id="mech" xmlns="http://www.w3.org/2000/svg" preserveAspectRatio="xMidYMid meet">',
         '<g id="world" transform="scale(1,-1)">',
         '<g id="g-parts"></g>', '<polyline id="path-all" class="pathall"/>',
         '<polyline id="path-work" class="pathwork"/>',
         '<line id="zone-lo" class="zoneline"/><line id="zone-hi" class="zoneline"/>',
         '<g id="g-pitch"></g>']
    if fb:
        s += ['<line id="x-A0A" class="ext"/><line id="x-B0B" class="ext"/>',
              '<line id="x-AB" class="ext"/><line id="x-A0B0" class="ext"/>',
              '<line id="l-axis" class="axis"/>']
    s += ['<line id="l-tan" class="ptan"/><line id="l-norm" class="pnorm"/>',
          '<circle id="c-infl" class="infl"/><circle id="c-tang" class="tang"/>',
          '<circle id="c-osc" class="osc"/><line id="l-crad" class="crad"/>',
          '<polyline id="skel" class="sk"/>', '<g id="g-joints"></g>']
    marks = [("P", "#e03131"), ("W", "#2255cc"), ("J", "#e8590c"), ("U", "#0b7285"), ("C", "#d6336c")]
    if fb:
        marks.insert(1, ("Q", "#7048e8"))
    for k, c in marks:
        s.append(f'<circle id="m-{k}" class="mk" fill="{c}" r="1"/>')
    s.append('</g><g id="labels">')
    for k, c in marks:      # an arrow head at the drawing's edge when the point is off it
        s.append(f'<polygon id="e-{k}" class="edge" fill="{c}" style="display:none"/>')
    for k, c in marks:
        s.append(f'<text id="t-{k}" class="lbl" fill="{c}">{k}</text>')
    joints = ("A0", "A", "B", "B0", "T") if fb else ("O", "A", "T")
    for k in joints:
        s.append(f'<text id="t-j-{k}" class="lbl jl" fill="#39414b">{k}</text>')
    s.append('</g></svg>')
    return "".join(s)



#: the page's sections below the drawing, in order: (id, heading, builder(ctx) -> html). A
#: later stage adds one by appending here (or by passing ``extra`` to :func:`page_sections`).
SECTIONS: list = [
    ("summary", "Summary", lambda ctx: _summary_html(ctx)),
    ("motion", "Motion", lambda ctx: _charts_html(ctx)),
    ("verdicts", "Verdicts", lambda ctx: "<h3>cadgen build</h3>" + _build_html(ctx["build"])
     + "<h3>cadgen check</h3>" + _verdicts_html(ctx["check"], ctx["check_status"])),
    ("bom", "Bill of materials", lambda ctx: _bom_html((ctx["build"] or {}).get("bom"))),
    # the loads stage's section, when it has put one in the context (None: no section)
    ("loads", "Loads and strength", lambda ctx: ctx.get("loads_html")),
]


def page_sections(ctx: dict, extra=()) -> list[tuple[str, str, str]]:
    """(id, heading, html) of every section: :data:`SECTIONS`, then ``ctx["sections"]`` and
    ``extra`` (each (id, heading, builder) or (id, heading, html text)); a section whose
    builder gives None is left out."""
    out = []
    for sid, title, body in [*SECTIONS, *ctx.get("sections", ()), *extra]:
        html = body(ctx) if callable(body) else body
        if html is not None:
            out.append((sid, title, html))
    return out


def csp_hash(code: str) -> str:
    """The CSP source expression of one inline script: sha256 of exactly its text."""
    return "'sha256-" + base64.b64encode(hashlib.sha256(code.encode("utf-8")).digest()).decode() + "'"


def render_html(ctx: dict, design) -> str:
    """The page: markup, the inlined CSS and scripts, the JSON data blocks, the CSP."""
    d = ctx["data"]
    info = three_info()
    from ..version import __version__
    mesh = ctx.get("mesh")
    three_js = three_classic_script() if mesh else ""
    css = asset_text("report.css")
    scripts = [inline_script("app.js")] + ([three_js, inline_script("view3d.js")] if mesh else [])
    csp = ("default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src "
           + " ".join(csp_hash(s) for s in scripts) + "; connect-src 'none'; base-uri 'none'; "
           "form-action 'none'")
    chk = ctx["check"]
    if chk:
        ok = chk["report"].get("passed")
        cbadge = f'<span class="{"pass" if ok else "fail"}" id="badge-check">check {"PASS" if ok else "FAIL"}</span>'
    else:
        cbadge = f'<span class="none" id="badge-check">check {esc(ctx["check_status"])}</span>'
    bbadge = ('<span class="pass" id="badge-build">build OK</span>' if ctx["build"] else
              '<span class="none" id="badge-build">build not run</span>')
    rq = ctx.get("requirement")
    if rq:  # the stated tracer tolerance: fails the page whether or not the check ran
        cbadge += (f'<span class="{"pass" if rq["passed"] else "fail"}" id="badge-requirement">'
                   f'tolerance {rq["tolerance_mm"]:g} mm {"PASS" if rq["passed"] else "FAIL"}</span>')
    an = ctx["analysis"]
    st = an.get("straightness", {})
    # no clock time, so two reports of one design are the same bytes: the date only when
    # SOURCE_DATE_EPOCH gives one (the reproducible-builds convention)
    from ..export.reproducible import DEFAULT_DATE, build_date
    when = build_date()
    gen = "" if when == DEFAULT_DATE else f" &middot; dated {esc(when.strftime('%Y-%m-%d %H:%M UTC'))}"
    parts = [
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
        f'<meta http-equiv="Content-Security-Policy" content="{esc(csp)}">',
        '<meta name=viewport content="width=device-width,initial-scale=1">',
        f"<title>{esc(design.name)} &mdash; cadgen report</title><style>{css}</style></head><body>",
        f'<header><h1 id="title">{esc(design.name)}</h1>',
        f'<p class="desc" id="description">{esc(design.description)}</p>',
        f'<div class="badges">{bbadge}{cbadge}<span>{esc(design.kind)}</span>'
        f'<span>straightness {_num(st.get("zone_width"))} mm over {_num(st.get("stroke"))} mm</span>'
        f'<span>interval {esc(f"{design.motion.start_deg:g}..{design.motion.end_deg:g}")} deg</span></div></header>',
        "<main>",
        '<div class="bar"><button id="play" type="button">play</button>'
        f'<input id="pose" type="range" min="0" max="{d["frames"] - 1}" step="1" value="{d["start_index"]}" '
        'aria-label="crank angle"><span id="angle"></span><span id="state"></span></div>',
        '<div class="views"><div class="panel"><h3>Mechanism and its instantaneous kinematic geometry</h3>',
        '<div class="zoom"><button id="zin" type="button">+</button><button id="zout" type="button">&minus;</button>'
        '<button id="zfit" type="button">fit</button></div>',
        _mech_svg(design.kind), _legend_html(design.kind), "</div>",
        '<div class="panel"><h3>Assembly (drag to orbit, wheel to zoom)</h3><div id="view3d">'
        '<canvas id="c3d"></canvas><div class="note" id="note3d"></div></div></div></div>',
        _readout_html(design.kind),
        *(f'<section id="sec-{esc(sid)}"><h2>{esc(title)}</h2>{body}</section>'
          for sid, title, body in page_sections(ctx)),
        "</main>",
        f'<footer>cadgen {esc(__version__)}{gen} &middot; design digest '
        f'{esc(design.digest[:16])} &middot; source {esc(design.source or "")} &middot; three.js '
        f'{esc(info["version"])} (MIT, &copy; 2010-2024 three.js authors) inlined; velocities for a '
        f'crank at 1 rad/s.</footer>',
        f'<script type="application/json" id="cadgen-data">{json_for_script(d)}</script>',
    ]
    if mesh:
        mesh = dict(mesh, three_version=info["version"])
        parts.append(f'<script type="application/json" id="cadgen-mesh">{json_for_script(mesh)}</script>')
    for s in scripts:
        parts.append(f"<script>{s}</script>")
    parts.append("</body></html>\n")
    return "".join(parts)



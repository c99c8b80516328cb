"""The HTML report of a design (``cadgen report``) and its SVG animation.

``out/<name>/report.html`` is one self-contained file: no network at view time (three.js is
inlined from the copy vendored in ``cadgen/report/assets/``; a Content-Security-Policy with
``default-src 'none'`` and per-script hashes keeps it that way and stops any script that is
not ours). Everything is computed here in Python and embedded as JSON; the page only draws:

* kinematic geometry at every slider pose (``instant_geometry`` vectorised over all poses):
  velocity pole P, relative pole Q and collineation axis PQ (four-bar), pole tangent and normal,
  inflection circle and pole W, tangential circle, acceleration pole J, Ball's point U, the
  tracer's curvature centre C;
* per-part (n, 4, 4) transforms from :func:`cadgen.hardware.layout.part_transforms` (3D view and the
  2-D link outlines), and each part's mesh from the built STL files (vertices merged,
  decimated by vertex clustering when a part is very large) as base64 float32 / uint32;
* static SVG charts (tracer path in its minimum zone, transmission angle, tracer speed,
  clearance / backlash from the check) with a cursor the slider moves;
* the BOM and the verdicts of build and check.

Text from a design (name, description, keys, part names) is data: it goes through
:func:`html.escape` in markup and :func:`json_for_script` in ``<script>`` blocks, and the
page's scripts only ever set ``textContent``.

Units: mm, degrees in the page; velocities for a crank at 1 rad/s (mm/s).
"""
from __future__ import annotations

import base64
import datetime as _dt
import hashlib
import html
import json
import math
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..limits import MAX_REPORT_POSES

ASSETS = Path(__file__).resolve().parent / "assets"
MAX_TRIANGLES_PER_PART = 60_000


# ----------------------------------------------------------------------------- escaping
def esc(s) -> str:
    """Text for HTML content or a quoted attribute."""
    return html.escape("" if s is None else str(s), quote=True)


def json_for_script(obj) -> str:
    """JSON safe inside ``<script type="application/json">``: no ``</``, ``<!--``, ``]]>``.

    ``<``, ``>`` and ``&`` become \\u escapes (still the same JSON value), and so do U+2028/9.
    """
    s = json.dumps(obj, separators=(",", ":"), allow_nan=False)
    return (s.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
            .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029"))


def _f(x, nd: int = 6):
    """A float for JSON (None for nan/inf)."""
    if x is None:
        return None
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def _pts(z, nd: int = 6) -> list:
    """Complex array -> [[x, y] | None]."""
    z = np.asarray(z, dtype=complex)
    out = []
    for v in z:
        out.append([round(float(v.real), nd), round(float(v.imag), nd)] if np.isfinite(v) else None)
    return out


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


# ----------------------------------------------------------------------------- three.js
def three_info() -> dict:
    return json.loads((ASSETS / "three.json").read_text())


def three_classic_script() -> str:
    """The vendored ES module turned into a classic script defining ``CADGEN_THREE``.

    three.module.min.js (0.170) imports nothing and ends in one ``export{a as B,...};``; that
    statement becomes ``return{B:a,...}`` of a strict-mode function, so the page needs no
    module loading (no blob: or data: URL, nothing a CSP or a file:// origin could refuse).
    """
    src = (ASSETS / "three.module.min.js").read_text(encoding="utf-8")
    low = src.lower()
    for bad in ("</script", "<!--", "<script"):
        if bad in low:
            raise RuntimeError(f"vendored three.js contains {bad!r}; cannot inline it")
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


# ----------------------------------------------------------------------------- poses
def slider_poses(design) -> np.ndarray:
    """Crank angles (rad) of the slider: the interval the layout (and the check) sweep: a full
    turn in 1 degree steps when the crank turns fully, else the design interval (ends included)."""
    from ..hardware.layout import layout
    lo, hi = layout(design).sweep
    if abs((hi - lo) - 2 * math.pi) < 1e-12:
        return lo + np.arange(360) * (2 * math.pi / 360)
    n = int(min(MAX_REPORT_POSES, max(61, round(math.degrees(hi - lo) / 0.25) + 1)))
    return np.linspace(lo, hi, n)


def _nearest(poses_deg: np.ndarray, at_deg: float) -> int:
    d = (np.asarray(poses_deg) - at_deg + 180.0) % 360.0 - 180.0
    return int(np.argmin(np.abs(d)))


# ----------------------------------------------------------------------------- geometry data
def geometry_data(design, theta: np.ndarray) -> dict:
    """Everything the mechanism drawing needs at every pose (JSON-ready lists, one per pose)."""
    from ..kinematics.invariants import fourbar_poles, instant_geometry
    mech = design.mechanism()
    m = mech.motion(theta)
    fourbar = design.kind == "fourbar"
    body = m.coupler if fourbar else m.planet
    g = instant_geometry(body)
    tr = m.tracer
    n = len(theta)
    state = [str(s) for s in g.state]
    d: dict = {"state": state}
    if fourbar:
        d["joints"] = {"A0": _pts(np.zeros(n)), "A": _pts(m.A), "B": _pts(m.B),
                       "B0": _pts(np.full(n, complex(mech.ground, 0))), "T": _pts(tr.position)}
        P4, Q = fourbar_poles(m.A, m.B, mech.ground)
        Q = np.where(np.isfinite(g.P), Q, np.nan)
        d["Q"] = _pts(Q)
        d["mu_deg"] = [_f(v, 4) for v in np.degrees(m.transmission_angle)]
    else:
        d["joints"] = {"O": _pts(np.zeros(n)), "A": _pts(m.A), "T": _pts(tr.position)}
        d["mu_deg"] = None
    d["P"] = _pts(g.P)
    d["t"] = _pts(g.t, 9)
    d["n"] = _pts(g.n, 9)
    d["W"] = _pts(g.W)
    d["ic"] = _pts(g.inflection_center)
    d["d_w"] = [_f(v) for v in g.d_w]
    tc = np.where(np.isfinite(g.d_t), g.tangential_center, np.nan)
    d["tc"] = _pts(tc)
    d["d_t"] = [_f(v) for v in g.d_t]
    d["J"] = _pts(g.J)
    d["U"] = _pts(g.U)
    d["C"] = _pts(tr.curvature_center)
    kappa = tr.curvature
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(np.isfinite(kappa) & (kappa != 0), 1.0 / np.abs(kappa), np.nan)
    d["rho"] = [_f(v) for v in rho]
    d["speed"] = [_f(v) for v in np.abs(tr.velocity)]
    d["omega"] = [_f(v) for v in body.omega]
    return d


def _rigid(M: np.ndarray) -> tuple:
    """(x, y, angle_rad) of (n, 4, 4) planar transforms."""
    return M[:, 0, 3], M[:, 1, 3], np.arctan2(M[:, 1, 0], M[:, 0, 0])


def outlines_2d(design, lay) -> list:
    """Top-view shapes of the parts in their own frames (mm): outline polygon, holes, circles."""
    from ..hardware.specs import GearSpec, PinSpec, PlateSpec, SpacerSpec, outline_polygon
    out = []
    for name, p in lay.parts.items():
        s = p.spec
        item = {"name": name, "role": p.role, "z": p.z, "colour": list(p.colour[:3])}
        if isinstance(s, PlateSpec):
            poly = outline_polygon(s.outline(), step=max(0.5, 0.02 * max(b[2] for b in s.bosses)))
            item["outline"] = [[round(float(x), 4), round(float(y), 4)] for x, y in poly]
            item["holes"] = [[h.x, h.y, h.d / 2] for h in s.holes]
        elif isinstance(s, GearSpec):
            kw = s.kwargs()
            r = (design.linkage.ring_radius if s.kind == "ring" else design.linkage.planet_radius)
            item["circles"] = [[0.0, 0.0, r]]
            item["gear"] = s.kind
            item["holes"] = [[h.x, h.y, h.d / 2] for h in s.holes]
            item["module"] = kw.get("module", design.linkage.module)
        elif isinstance(s, (PinSpec, SpacerSpec)):
            dia = s.diameter if isinstance(s, PinSpec) else s.outer_diameter
            item["circles"] = [[0.0, 0.0, dia / 2]]
        else:
            continue
        out.append(item)
    return out


# ----------------------------------------------------------------------------- meshes
def read_stl(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Binary or ASCII STL -> (vertices (v, 3) float64, faces (f, 3) int64), vertices merged."""
    data = Path(path).read_bytes()
    tri = None
    if len(data) >= 84:
        (count,) = struct.unpack_from("<I", data, 80)
        if 84 + 50 * count == len(data):
            rec = np.frombuffer(data, dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)),
                                                      ("a", "<u2")]), count=count, offset=84)
            tri = rec["v"].astype(np.float64)
    if tri is None:
        nums = re.findall(rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)
        tri = np.array(nums, dtype=np.float64).reshape(-1, 3, 3)
    flat = tri.reshape(-1, 3)
    v, inv = np.unique(np.round(flat, 6), axis=0, return_inverse=True)
    return v, inv.reshape(-1, 3).astype(np.int64)


def decimate(v: np.ndarray, f: np.ndarray, max_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering on a grid coarse enough to bring the face count near ``max_faces``."""
    if len(f) <= max_faces:
        return v, f
    ext = np.ptp(v, axis=0).max()
    cell = ext / 400.0
    for _ in range(12):
        key = np.floor(v / cell).astype(np.int64)
        uk, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.ravel()
        cnt = np.bincount(inv)
        nv = np.zeros((len(uk), 3))
        for k in range(3):
            nv[:, k] = np.bincount(inv, weights=v[:, k]) / cnt
        nf = inv[f]
        keep = (nf[:, 0] != nf[:, 1]) & (nf[:, 1] != nf[:, 2]) & (nf[:, 0] != nf[:, 2])
        nf = np.unique(np.sort(nf[keep], axis=1), axis=0, return_index=True)[1]
        nf = inv[f][keep][np.sort(nf)]
        if len(nf) <= max_faces:
            return nv, nf
        cell *= 1.4
    return nv, nf


def mesh_data(design, lay, out_dir: Path, bom: dict | None, T: dict) -> dict | None:
    """Meshes of the built parts (from ``out_dir/stl/<item>.stl``) and their per-pose transforms."""
    stl = out_dir / "stl"
    if bom is None or not stl.is_dir():
        return None
    items = {}
    parts = []
    notes = []
    for row in bom.get("items", []):
        path = stl / f"{row['item']}.stl"
        if not path.is_file():
            notes.append(f"{row['item']}: no STL")
            continue
        v, f = read_stl(path)
        n0 = len(f)
        v, f = decimate(v, f, MAX_TRIANGLES_PER_PART)
        if len(f) < n0:
            notes.append(f"{row['item']}: {n0} -> {len(f)} triangles")
        items[row["item"]] = {"pos": _b64(v.astype("<f4")), "idx": _b64(f.astype("<u4")),
                              "triangles": int(len(f))}
        for name in row.get("parts", []):
            if name in lay.parts and name in T:
                parts.append({"name": name, "item": row["item"],
                              "colour": list(lay.parts[name].colour[:3])})
    if not parts:
        return None
    xf = {}
    for p in parts:
        M = T[p["name"]][:, :3, :].reshape(len(T[p["name"]]), 12)
        xf[p["name"]] = _b64(M.astype("<f4"))
    return {"items": items, "parts": parts, "xf": xf, "notes": notes}


# ----------------------------------------------------------------------------- charts (static SVG)
def _nice_ticks(lo: float, hi: float, n: int = 5) -> list:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    t0 = math.ceil(lo / step - 1e-9) * step
    out = []
    x = t0
    while x <= hi + 1e-9 * step:
        out.append(round(x, 10))
        x += step
    return out


def _fmt_tick(v: float) -> str:
    return f"{v:.6g}"


@dataclass
class Chart:
    """A line chart as SVG with a slider cursor (the page's script moves ``.cursor``)."""

    cid: str
    title: str
    xlabel: str
    ylabel: str
    xrange: tuple
    series: list = field(default_factory=list)      # (x, y, css class, label)
    hlines: list = field(default_factory=list)      # (y, css class, label)
    xbands: list = field(default_factory=list)      # (x0, x1, css class)
    ybands: list = field(default_factory=list)      # (y0, y1, css class)
    cursor: str = "angle"                           # angle | zone | none
    ylim: tuple | None = None                       # fixed y range (curves clipped)
    caption: str = ""
    W: int = 560
    H: int = 230

    def svg(self) -> str:
        ml, mr, mt, mb = 62, 14, 26, 40
        W, H = self.W, self.H
        x0, x1 = self.xrange
        ys = [y for _, yy, _, _ in self.series for y in np.asarray(yy, float) if np.isfinite(y)]
        ys += [y for y, _, _ in self.hlines if y is not None and math.isfinite(y)]
        ys += [v for a, b, _ in self.ybands for v in (a, b)]
        if not ys:
            ys = [0.0, 1.0]
        y0, y1 = min(ys), max(ys)
        if self.ylim is not None:
            y0, y1 = self.ylim
        if y1 - y0 < 1e-12 * max(1.0, abs(y0)):
            y0, y1 = y0 - 1.0, y1 + 1.0
        pad = 0.06 * (y1 - y0)
        y0, y1 = y0 - pad, y1 + pad
        px0, px1, py0, py1 = ml, W - mr, H - mb, mt

        def X(x):
            return px0 + (x - x0) / (x1 - x0) * (px1 - px0)

        def Y(y):
            return py0 + (y - y0) / (y1 - y0) * (py1 - py0)

        o = [f'<svg class="chart" id="{esc(self.cid)}" viewBox="0 0 {W} {H}" role="img" '
             f'data-cursor="{self.cursor}" data-x0="{float(x0)!r}" data-x1="{float(x1)!r}" data-px0="{px0}" '
             f'data-px1="{px1}" data-y0="{float(y0)!r}" data-y1="{float(y1)!r}" data-py0="{py0}" '
             f'data-py1="{py1}">',
             f'<text class="ct" x="{ml}" y="16">{esc(self.title)}</text>',
             f'<clipPath id="{esc(self.cid)}-clip"><rect x="{px0}" y="{py1}" width="{px1 - px0}" '
             f'height="{py0 - py1}"/></clipPath>']
        for a, b, cls in self.xbands:
            a, b = max(a, x0), min(b, x1)
            if b > a:
                o.append(f'<rect class="{cls}" x="{X(a):.2f}" y="{py1}" width="{X(b) - X(a):.2f}" '
                         f'height="{py0 - py1}"/>')
        for a, b, cls in self.ybands:
            o.append(f'<rect class="{cls}" x="{px0}" y="{Y(max(a, b)):.2f}" width="{px1 - px0}" '
                     f'height="{abs(Y(a) - Y(b)):.2f}"/>')
        for t in _nice_ticks(x0, x1, 6):
            o.append(f'<line class="grid" x1="{X(t):.2f}" x2="{X(t):.2f}" y1="{py0}" y2="{py1}"/>'
                     f'<text class="tick" x="{X(t):.2f}" y="{py0 + 14}" text-anchor="middle">'
                     f'{_fmt_tick(t)}</text>')
        for t in _nice_ticks(y0, y1, 5):
            o.append(f'<line class="grid" x1="{px0}" x2="{px1}" y1="{Y(t):.2f}" y2="{Y(t):.2f}"/>'
                     f'<text class="tick" x="{px0 - 5}" y="{Y(t) + 4:.2f}" text-anchor="end">'
                     f'{_fmt_tick(t)}</text>')
        o.append(f'<rect class="frame" x="{px0}" y="{py1}" width="{px1 - px0}" height="{py0 - py1}"/>')
        o.append(f'<g clip-path="url(#{esc(self.cid)}-clip)">')
        for y, cls, label in self.hlines:
            if y is None or not math.isfinite(y):
                continue
            o.append(f'<line class="{cls}" x1="{px0}" x2="{px1}" y1="{Y(y):.2f}" y2="{Y(y):.2f}">'
                     f'<title>{esc(label)}</title></line>')
        for xx, yy, cls, label in self.series:
            xx, yy = np.asarray(xx, float), np.asarray(yy, float)
            ok = np.isfinite(xx) & np.isfinite(yy)
            segs, cur = [], []
            for a, b, k in zip(xx, yy, ok):
                if k:
                    cur.append(f"{X(a):.2f},{Y(b):.2f}")
                elif cur:
                    segs.append(cur)
                    cur = []
            if cur:
                segs.append(cur)
            for s in segs:
                o.append(f'<polyline class="{cls}" points="{" ".join(s)}"><title>{esc(label)}</title>'
                         f'</polyline>')
        o.append('</g>')
        if self.cursor == "angle":
            o.append(f'<line class="cursor" x1="{px0}" x2="{px0}" y1="{py0}" y2="{py1}"/>')
        elif self.cursor == "zone":
            o.append('<circle class="cursor-pt" r="4" cx="-10" cy="-10"/>')
        o.append(f'<text class="axl" x="{(px0 + px1) / 2}" y="{H - 6}" text-anchor="middle">'
                 f'{esc(self.xlabel)}</text>')
        o.append(f'<text class="axl" transform="translate(14 {(py0 + py1) / 2}) rotate(-90)" '
                 f'text-anchor="middle">{esc(self.ylabel)}</text>')
        labels = [(cls, lab) for _, _, cls, lab in self.series if lab] + \
                 [(cls, lab) for _, cls, lab in self.hlines if lab]
        o.append('</svg>')
        leg = "".join(f'<span class="lg"><i class="sw {cls}"></i>{esc(lab)}</span>' for cls, lab in labels)
        if self.caption:
            leg += f'<span class="cap">{esc(self.caption)}</span>'
        return f'<figure class="chartbox">{"".join(o)}<figcaption>{leg}</figcaption></figure>'


# ----------------------------------------------------------------------------- collecting
@dataclass
class ReportResult:
    path: Path
    animation: Path | None
    bytes: int
    frames: int
    start_deg: float
    timings: dict


def _straightness(design):
    from ..kinematics.straightness import minimum_zone
    from ..planar import to_xy
    mo = design.motion
    th = np.linspace(mo.start, mo.end, mo.samples)
    xy = to_xy(design.mechanism().tracer_path(th))
    ok = np.isfinite(xy).all(axis=1)
    zone = minimum_zone(xy[ok])
    return th[ok], xy[ok], zone


def collect(design, out_dir: Path, *, at_deg: float | None = None, check: dict | None = None,
            check_status: str = "not run", build: dict | None = None) -> dict:
    """All page data. ``check``: {"report": check.json dict, "series": {...}, "poses_deg": [...]}
    or None; ``build``: {"manifest": ..., "bom": ..., "status": ...} or None."""
    from ..analysis.design_analysis import analyze
    from ..hardware.layout import layout, part_transforms
    lay = layout(design)
    theta = slider_poses(design)
    deg = np.degrees(theta)
    full = abs((theta[-1] - theta[0]) + (theta[1] - theta[0]) - 2 * math.pi) < 1e-9
    mo = design.motion
    if at_deg is None:
        at_deg = 0.5 * (mo.start_deg + mo.end_deg)
    i0 = _nearest(deg, at_deg)
    geo = geometry_data(design, theta)
    T = part_transforms(design, theta)
    parts2d = outlines_2d(design, lay)
    xf2d = {}
    for p in parts2d:
        x, y, a = _rigid(T[p["name"]])
        xf2d[p["name"]] = {"x": [_f(v, 5) for v in x], "y": [_f(v, 5) for v in y],
                           "a": [_f(v, 7) for v in a]}
    # view box: every part outline (and the tracer path) over all poses
    pts = []
    for p in parts2d:
        M = T[p["name"]]
        ok = np.isfinite(M[:, 0, 3])
        loc = np.array(p.get("outline") or [[c[0] + c[2] * math.cos(a), c[1] + c[2] * math.sin(a)]
                                             for c in p.get("circles", []) for a in np.linspace(0, 2 * math.pi, 16)])
        if loc.size == 0:
            continue
        if p["role"] == "base":
            pts.append(loc)
            continue
        for k in np.flatnonzero(ok)[:: max(1, len(theta) // 90)]:
            R = M[k, :2, :2]
            pts.append(loc @ R.T + M[k, :2, 3])
    th_w, xy_w, zone = _straightness(design)
    pts.append(xy_w)
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    span = hi - lo
    padv = 0.12 * span.max()
    view = [float(lo[0] - padv), float(lo[1] - padv), float(span[0] + 2 * padv), float(span[1] + 2 * padv)]

    an = analyze(design, samples=mo.samples).to_dict()
    dev = zone.deviation(xy_w)
    along = (xy_w - np.asarray(zone.start)) @ np.asarray(zone.direction)
    path_all = _pts(design.mechanism().tracer_path(np.linspace(theta[0], theta[-1] if not full else
                                                               theta[0] + 2 * math.pi, 721)), 4)
    data = {
        "name": design.name, "kind": design.kind,
        "frames": int(len(theta)), "crank_deg": [round(float(v), 6) for v in deg],
        "full_turn": bool(full), "start_index": i0,
        "interval_deg": [mo.start_deg, mo.end_deg],
        "view": view, "geo": geo, "parts2d": parts2d, "xf2d": xf2d,
        "path_all": path_all, "path_work": _pts(xy_w[:, 0] + 1j * xy_w[:, 1], 4),
        "zone": {"width": zone.width, "stroke": zone.stroke, "direction": list(zone.direction),
                 "normal": list(zone.normal), "start": list(zone.start), "end": list(zone.end),
                 "offset_low": zone.offset_low, "offset_high": zone.offset_high,
                 "offset_mid": zone.offset_mid},
        "pivots": ({"A0": [0.0, 0.0], "B0": [design.linkage.ground, 0.0]} if design.kind == "fourbar"
                   else {"O": [0.0, 0.0]}),
        "ring_radius": design.linkage.ring_radius if design.kind == "cardan" else None,
        "planet_radius": design.linkage.planet_radius if design.kind == "cardan" else None,
    }
    return {"data": data, "analysis": an, "T": T, "lay": lay, "theta": theta, "zone": zone,
            "straight": {"th": th_w, "along": along, "dev": dev}, "check": check,
            "check_status": check_status, "build": build}


# ----------------------------------------------------------------------------- HTML
CSS = """
:root{--ink:#1d232b;--mut:#66707c;--line:#d9dde3;--bg:#f6f7f9;--ok:#1a7f37;--bad:#c62828;
--acc:#2255cc}
*{box-sizing:border-box}body{margin:0;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,
sans-serif;color:var(--ink);background:var(--bg)}
header{padding:18px 24px 10px;background:#fff;border-bottom:1px solid var(--line)}
h1{margin:0;font-size:22px}h2{font-size:16px;margin:22px 0 8px}
.desc{color:var(--mut);margin:4px 0 8px;white-space:pre-wrap}
.badges span{display:inline-block;margin:2px 6px 2px 0;padding:2px 9px;border-radius:10px;
font-size:12px;background:#eef1f5;border:1px solid var(--line)}
.badges .pass{background:#e6f4ea;color:var(--ok);border-color:#b7dfc2;font-weight:600}
.badges .fail{background:#fdecea;color:var(--bad);border-color:#f5c2c0;font-weight:600}
.badges .none{color:var(--mut)}
main{padding:0 24px 40px;max-width:1500px;margin:0 auto}
.bar{position:sticky;top:0;z-index:5;display:flex;gap:12px;align-items:center;padding:10px 0;
background:var(--bg);border-bottom:1px solid var(--line)}
.bar input[type=range]{flex:1}.bar button{font:inherit;padding:3px 12px;border:1px solid #aab;
border-radius:5px;background:#fff;cursor:pointer}
#angle{font-variant-numeric:tabular-nums;min-width:150px;font-weight:600}
#state{color:var(--mut);min-width:160px}
.views{display:grid;grid-template-columns:minmax(0,1.25fr) minmax(0,1fr);gap:14px;margin-top:12px}
.panel{background:#fff;border:1px solid var(--line);border-radius:8px;padding:8px;position:relative}
.panel h3{margin:0 0 6px;font-size:13px;color:var(--mut);font-weight:600}
#mech{width:100%;height:560px;display:block;background:#fff;cursor:grab;touch-action:none}
#view3d{height:560px;position:relative}#c3d{width:100%;height:100%;display:block;border-radius:4px}
.note{position:absolute;left:12px;bottom:10px;color:var(--mut);font-size:12px}
.zoom{position:absolute;right:14px;top:8px}.zoom button{font:inherit;font-size:12px;padding:1px 7px}
.legend{display:flex;flex-wrap:wrap;gap:4px 14px;font-size:12px;color:var(--mut);margin-top:4px}
.legend b{display:inline-block;width:14px;height:0;border-top:2px solid;vertical-align:middle;
margin-right:4px}
.legend .dot{display:inline-block;width:8px;height:8px;border-radius:50%;margin-right:4px;vertical-align:middle}
table{border-collapse:collapse;background:#fff;font-size:13px}
td,th{border:1px solid var(--line);padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f0f2f5;font-weight:600}td.num{text-align:right;font-variant-numeric:tabular-nums}
.readout{display:grid;grid-template-columns:repeat(auto-fill,minmax(260px,1fr));gap:0 18px;margin-top:10px}
.readout div{display:flex;justify-content:space-between;border-bottom:1px dotted var(--line);padding:2px 0}
.readout span:last-child{font-variant-numeric:tabular-nums}
.charts{display:grid;grid-template-columns:repeat(auto-fill,minmax(480px,1fr));gap:14px}
figure.chartbox{margin:0;background:#fff;border:1px solid var(--line);border-radius:8px;padding:6px}
svg.chart{width:100%;height:auto;display:block;font-size:11px}
svg.chart .ct{font-weight:600;font-size:13px;fill:var(--ink)}svg.chart .tick{fill:var(--mut)}
svg.chart .axl{fill:var(--mut);font-size:12px}svg.chart .grid{stroke:#eceef1}
svg.chart .frame{fill:none;stroke:#9aa3ad}
svg.chart polyline{fill:none;stroke-width:1.6}
.s1{stroke:#2255cc}.s2{stroke:#d9480f}.s3{stroke:#2b8a3e}.s4{stroke:#7048e8}.s0{stroke:#adb5bd}
.lim{stroke:#c62828;stroke-dasharray:5 3;stroke-width:1.2}.zl{stroke:#c62828;stroke-width:1.2}
.work{fill:#e7f0ff}.failband{fill:#c62828;fill-opacity:.18}.okband{fill:#eaf6ec}
svg.chart .cursor{stroke:#111;stroke-width:1;stroke-dasharray:3 2}
svg.chart .cursor-pt{fill:#d9480f;stroke:#fff;stroke-width:1.5}
figcaption{font-size:12px;color:var(--mut);padding:2px 6px}
.lg{margin-right:12px}.cap{margin-left:6px}.sw{display:inline-block;width:16px;height:0;border-top:2px solid;
vertical-align:middle;margin-right:4px}
.sw.s1{border-color:#2255cc}.sw.s2{border-color:#d9480f}.sw.s3{border-color:#2b8a3e}
.sw.s4{border-color:#7048e8}.sw.lim{border-top:2px dashed #c62828}.sw.zl{border-color:#c62828}
.sw.s0{border-color:#adb5bd}
.pass{color:var(--ok);font-weight:600}.fail{color:var(--bad);font-weight:600}
.missing{padding:14px;background:#fff;border:1px dashed #c7ccd3;border-radius:8px;color:var(--mut)}
details{margin-top:8px}summary{cursor:pointer;color:var(--acc)}
footer{color:var(--mut);font-size:12px;padding:20px 24px}
/* mechanism drawing */
#mech .part{stroke:#39414b;stroke-width:1;vector-effect:non-scaling-stroke;fill-opacity:.22}
#mech .part.base{fill-opacity:.07}
#mech .hole{fill:#fff;stroke:#39414b;stroke-width:.8;vector-effect:non-scaling-stroke}
#mech .pathall{fill:none;stroke:#adb5bd;stroke-width:1;vector-effect:non-scaling-stroke}
#mech .pathwork{fill:none;stroke:#d9480f;stroke-width:2;vector-effect:non-scaling-stroke}
#mech .zoneline{stroke:#c62828;stroke-width:.8;stroke-dasharray:6 3;vector-effect:non-scaling-stroke}
#mech .sk{stroke:#111;stroke-width:2.2;vector-effect:non-scaling-stroke;fill:none}
#mech .ext{stroke:#868e96;stroke-width:.8;stroke-dasharray:2 3;vector-effect:non-scaling-stroke}
#mech .axis{stroke:#7048e8;stroke-width:1.1;stroke-dasharray:8 4;vector-effect:non-scaling-stroke}
#mech .ptan{stroke:#2b8a3e;stroke-width:1.1;vector-effect:non-scaling-stroke}
#mech .pnorm{stroke:#2b8a3e;stroke-width:1.1;stroke-dasharray:10 3 2 3;vector-effect:non-scaling-stroke}
#mech .infl{fill:none;stroke:#2255cc;stroke-width:1.4;vector-effect:non-scaling-stroke}
#mech .tang{fill:none;stroke:#e8590c;stroke-width:1.2;stroke-dasharray:7 4;vector-effect:non-scaling-stroke}
#mech .osc{fill:none;stroke:#d6336c;stroke-width:.9;stroke-dasharray:2 3;vector-effect:non-scaling-stroke}
#mech .crad{stroke:#d6336c;stroke-width:.9;vector-effect:non-scaling-stroke}
#mech .pitch{fill:none;stroke:#39414b;stroke-width:1;stroke-dasharray:4 3;vector-effect:non-scaling-stroke}
#mech .joint{fill:#fff;stroke:#111;stroke-width:1.5;vector-effect:non-scaling-stroke}
#mech .mk{stroke:#fff;stroke-width:1;vector-effect:non-scaling-stroke}
#mech .lbl{font-weight:600;paint-order:stroke;stroke:#fff;stroke-linejoin:round}
"""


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
    return "<table>" + "".join(f"<tr><th>{esc(k)}</th><td>{v}</td></tr>" for k, v in rows) + "</table>"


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
    return (f'<table id="bom"><tr>{"".join(f"<th>{h}</th>" for h in head)}</tr>{"".join(rows)}'
            f'<tr><th colspan=6>total mass</th><td class=num>{_num(total, "{:.2f}")}</td>'
            f'<td colspan=2></td></tr></table>')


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
        return (f'<table id="{tid}"><tr><th></th><th>check</th><th>subject</th><th>value</th>'
                f'<th>limit</th><th>unit</th><th>worst at (deg)</th><th>fail bands (deg)</th>'
                f'<th>message</th></tr>{"".join(rows)}</table>')

    # one row per check kind (worst case), then everything
    kinds: dict = {}
    for v in V:
        kinds.setdefault(v.get("check"), []).append(v)
    summary = []
    for k, vs in kinds.items():
        nb = sum(1 for v in vs if not v.get("passed"))
        summary.append(f"<tr><td class='{'fail' if nb else 'pass'}'>{'FAIL' if nb else 'pass'}</td>"
                       f"<td>{esc(k)}</td><td class=num>{len(vs) - nb} / {len(vs)}</td></tr>")
    out = [head, f'<table id="check-kinds"><tr><th></th><th>check</th><th>hold</th></tr>{"".join(summary)}</table>']
    if bad:
        out.append("<h3>Failures</h3>" + table(bad, "check-failures"))
    tb = (rep.get("info") or {}).get("tracer_budget")
    if tb:
        out.append(f"<p>Tracer error budget: straightness {_num(tb.get('zone_mm'))} mm + 2 × "
                   f"{_num(tb.get('normal_max_mm'))} mm joint play = <b>{_num(tb.get('budget_mm'))} mm</b>"
                   f" over {_num((tb.get('interval_deg') or [None])[0], '{:g}')}..."
                   f"{_num((tb.get('interval_deg') or [None, None])[-1], '{:g}')} deg.</p>")
    out.append(f"<details><summary>all {len(V)} verdicts</summary>{table(V, 'check-all')}</details>")
    return "".join(out)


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
        if lim:
            hl = [(lim[0], "lim", f"checks.transmission_angle [{lim[0]:g}, {lim[1]:g}] deg"), (lim[1], "lim", "")]
        charts.append(Chart("ch-mu", "Transmission angle", "crank angle (deg)", "deg", xr,
                            series=[(deg, mu, "s1", "transmission angle μ")], hlines=hl,
                            xbands=work).svg())
    sp = np.array([np.nan if v is None else v for v in geo["speed"]])
    charts.append(Chart("ch-speed", "Tracer speed", "crank angle (deg)", "mm/s at 1 rad/s crank", xr,
                        series=[(deg, sp, "s3", "tracer speed |v|")], xbands=work).svg())
    dw = np.array([np.nan if v is None else v for v in geo["d_w"]])
    fin = dw[np.isfinite(dw)]
    ylim = None
    if fin.size and fin.max() > 6 * np.percentile(fin, 75):   # near a translation d_w blows up
        ylim = (0.0, float(6 * np.percentile(fin, 75)))
    charts.append(Chart("ch-dw", "Inflection circle diameter", "crank angle (deg)", "d_w (mm)", xr,
                        series=[(deg, dw, "s4", "d_w")], xbands=work, ylim=ylim,
                        caption="clipped: d_w grows without bound where the coupler translates"
                        if ylim else "").svg())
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
            y = np.asarray(s["min_clearance_free"], float)
            y = np.where(np.isfinite(y), y, np.nan)
            charts.append(Chart("ch-clear", "Least clearance between parts not joined (cadgen check)",
                                "crank angle (deg)", "mm", xr,
                                series=[(px, y, "s1", "least clearance, free pairs")],
                                hlines=[(thr, "lim", f"checks.min_clearance {thr:g} mm")] if thr is not None else [],
                                xbands=work, caption="red: crank angles where a check fails" if fails else "").svg())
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
    ids = ["g-parts"]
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
    for k, c in marks:
        s.append(f'<text id="t-{k}" class="lbl" fill="{c}">{k}</text>')
    s.append('</g></svg>')
    del ids
    return "".join(s)


APP_JS = r"""
(function(){
"use strict";
function J(id){return JSON.parse(document.getElementById(id).textContent);}
var D=J("cadgen-data"),G=D.geo,N=D.frames;
var NS="http://www.w3.org/2000/svg";
var svg=document.getElementById("mech");
function $(id){return document.getElementById(id);}
function el(tag,attrs,parent){var e=document.createElementNS(NS,tag);for(var k in attrs)e.setAttribute(k,attrs[k]);if(parent)parent.appendChild(e);return e;}
function show(e,on){e.style.display=on?"":"none";}
var view=D.view.slice(),home=D.view.slice();
function setView(){svg.setAttribute("viewBox",view[0]+" "+(-(view[1]+view[3]))+" "+view[2]+" "+view[3]);}
setView();
// static: part shapes, path, zone
var partEls={};
D.parts2d.slice().sort(function(a,b){return a.z-b.z;}).forEach(function(p){
  var g=el("g",{"class":"pg","data-part":p.name},$("g-parts"));
  var col="rgb("+p.colour.map(function(c){return Math.round(c*255);}).join(",")+")";
  if(p.outline){el("polygon",{"class":"part "+p.role,points:p.outline.map(function(q){return q.join(",");}).join(" "),fill:col},g);}
  (p.circles||[]).forEach(function(c){el("circle",{"class":p.gear?"pitch":"part "+p.role,cx:c[0],cy:c[1],r:c[2],fill:col},g);});
  if(p.gear==="planet"){var c=p.circles[0];el("line",{"class":"pitch",x1:0,y1:0,x2:c[2],y2:0},g);}
  (p.holes||[]).forEach(function(h){el("circle",{"class":"hole",cx:h[0],cy:h[1],r:h[2]},g);});
  partEls[p.name]=g;
});
function poly(pts){return pts.filter(function(q){return q;}).map(function(q){return q.join(",");}).join(" ");}
$("path-all").setAttribute("points",poly(D.path_all));
$("path-work").setAttribute("points",poly(D.path_work));
var Z=D.zone;
function zline(id,off){var nx=Z.normal[0],ny=Z.normal[1],dx=Z.direction[0],dy=Z.direction[1];
  var s0=Z.start[0]*dx+Z.start[1]*dy,s1=Z.end[0]*dx+Z.end[1]*dy;
  var e=$(id);e.setAttribute("x1",nx*off+dx*s0);e.setAttribute("y1",ny*off+dy*s0);e.setAttribute("x2",nx*off+dx*s1);e.setAttribute("y2",ny*off+dy*s1);}
zline("zone-lo",Z.offset_low);zline("zone-hi",Z.offset_high);
var jointEls={};
Object.keys(G.joints).forEach(function(k){jointEls[k]=el("circle",{"class":"joint",r:1},$("g-joints"));});
var hasQ=!!G.Q;
// helpers
function big(){return 40*Math.hypot(home[2],home[3])+40*Math.hypot(view[2],view[3]);}
function lineThrough(id,p,d){var e=$(id);if(!e)return;if(!p||!d||!isFinite(d[0])){show(e,false);return;}
  var n=Math.hypot(d[0],d[1]);if(!(n>0)){show(e,false);return;}var L=big()/n;show(e,true);
  e.setAttribute("x1",p[0]-L*d[0]);e.setAttribute("y1",p[1]-L*d[1]);e.setAttribute("x2",p[0]+L*d[0]);e.setAttribute("y2",p[1]+L*d[1]);}
function lineAB(id,a,b){lineThrough(id,a,(a&&b)?[b[0]-a[0],b[1]-a[1]]:null);}
function circle(id,c,r){var e=$(id);if(!c||r===null||!isFinite(r)||r<=0){show(e,false);return;}show(e,true);
  e.setAttribute("cx",c[0]);e.setAttribute("cy",c[1]);e.setAttribute("r",r);}
function mark(k,p){var m=$("m-"+k),t=$("t-"+k);if(!m)return;var u=view[2]/110;
  if(!p){show(m,false);show(t,false);m.removeAttribute("data-x");m.removeAttribute("data-y");return;}
  show(m,true);show(t,true);m.setAttribute("cx",p[0]);m.setAttribute("cy",p[1]);m.setAttribute("r",u*0.75);
  m.setAttribute("data-x",p[0]);m.setAttribute("data-y",p[1]);
  t.setAttribute("x",p[0]+u);t.setAttribute("y",-p[1]-u);t.setAttribute("font-size",u*3.2);t.setAttribute("stroke-width",u*0.5);}
function fmtP(p){return p?("("+p[0].toFixed(3)+", "+p[1].toFixed(3)+")"):"\u2013";}
function fmtN(v,d){return (v===null||v===undefined||!isFinite(v))?"\u2013":v.toFixed(d===undefined?3:d);}
function setText(id,s){var e=$(id);if(e)e.textContent=s;}
var R=window.cadgenReport={data:D,pose:-1,listeners:[],draws:0,
  onPose:function(f){this.listeners.push(f);if(this.pose>=0)f(this.pose);},
  setPose:function(i){i=Math.max(0,Math.min(N-1,Math.round(i)));this.pose=i;draw(i);
    for(var k=0;k<this.listeners.length;k++){try{this.listeners[k](i);}catch(e){console.error(e);}}}};
function draw(i){
  var u=view[2]/110;
  D.parts2d.forEach(function(p){var x=D.xf2d[p.name],g=partEls[p.name];
    if(x.x[i]===null){show(g,false);return;}show(g,true);
    g.setAttribute("transform","translate("+x.x[i]+" "+x.y[i]+") rotate("+(x.a[i]*180/Math.PI)+")");});
  var j=G.joints;
  Object.keys(j).forEach(function(k){var p=j[k][i],e=jointEls[k];if(!p){show(e,false);return;}show(e,true);
    e.setAttribute("cx",p[0]);e.setAttribute("cy",p[1]);e.setAttribute("r",u*0.55);});
  var sk=D.kind==="fourbar"?[j.A0[i],j.A[i],j.T[i],j.B[i],j.A[i],j.B[i],j.B0[i]]:[j.O[i],j.A[i],j.T[i]];
  $("skel").setAttribute("points",sk.every(function(q){return q;})?poly(sk):"");
  var P=G.P[i],t=G.t[i],n=G.n[i];
  if(D.kind==="fourbar"){lineAB("x-A0A",j.A0[i],j.A[i]);lineAB("x-B0B",j.B0[i],j.B[i]);
    lineAB("x-AB",j.A[i],j.B[i]);lineAB("x-A0B0",j.A0[i],j.B0[i]);
    if(P&&G.Q[i])lineAB("l-axis",P,G.Q[i]);else show($("l-axis"),false);}
  lineThrough("l-tan",P,t);lineThrough("l-norm",P,n);
  circle("c-infl",G.ic[i],G.d_w[i]===null?null:G.d_w[i]/2);
  circle("c-tang",G.tc[i],G.d_t[i]===null?null:G.d_t[i]/2);
  var C=G.C[i],T=j.T[i];circle("c-osc",C,G.rho[i]);
  var cr=$("l-crad");if(C&&T){show(cr,true);cr.setAttribute("x1",T[0]);cr.setAttribute("y1",T[1]);cr.setAttribute("x2",C[0]);cr.setAttribute("y2",C[1]);}else show(cr,false);
  mark("P",P);if(hasQ)mark("Q",G.Q[i]);mark("W",G.W[i]);mark("J",G.J[i]);mark("U",G.U[i]);mark("C",C);
  setText("angle","crank "+D.crank_deg[i].toFixed(2)+"\u00b0");
  setText("state",G.state[i]==="regular"?"":("pose: "+G.state[i]));
  setText("v-P",fmtP(P));setText("v-Q",hasQ?fmtP(G.Q[i]):"");setText("v-W",fmtP(G.W[i]));
  setText("v-d_w",fmtN(G.d_w[i])+" mm");setText("v-d_t",fmtN(G.d_t[i])+" mm");setText("v-J",fmtP(G.J[i]));
  setText("v-U",fmtP(G.U[i]));setText("v-T",fmtP(T));setText("v-C",fmtP(C));setText("v-rho",fmtN(G.rho[i])+" mm");
  setText("v-speed",fmtN(G.speed[i]));setText("v-omega",fmtN(G.omega[i],4));
  if(G.mu_deg)setText("v-mu",fmtN(G.mu_deg[i],2)+"\u00b0");
  // chart cursors
  var a=D.crank_deg[i];
  document.querySelectorAll("svg.chart").forEach(function(c){var ds=c.dataset;
    var x0=+ds.x0,x1=+ds.x1,p0=+ds.px0,p1=+ds.px1;
    if(ds.cursor==="angle"){var cu=c.querySelector(".cursor");var px=p0+(a-x0)/(x1-x0)*(p1-p0);
      cu.setAttribute("x1",px);cu.setAttribute("x2",px);show(cu,px>=p0-0.5&&px<=p1+0.5);}
    else if(ds.cursor==="zone"){var pt=c.querySelector(".cursor-pt");var lo=D.interval_deg[0],hi=D.interval_deg[1];
      var aa=a;while(aa<lo-1e-9&&D.full_turn)aa+=360;var inside=T&&aa>=lo-1e-9&&aa<=hi+1e-9;
      if(!inside){show(pt,false);return;}
      var s=(T[0]-Z.start[0])*Z.direction[0]+(T[1]-Z.start[1])*Z.direction[1],dv=T[0]*Z.normal[0]+T[1]*Z.normal[1]-Z.offset_mid;
      var y0=+ds.y0,y1=+ds.y1,q0=+ds.py0,q1=+ds.py1;show(pt,true);
      pt.setAttribute("cx",p0+(s-x0)/(x1-x0)*(p1-p0));pt.setAttribute("cy",q0+(dv-y0)/(y1-y0)*(q1-q0));}
  });
  R.draws++;svg.setAttribute("data-pose",i);
}
// slider, play
var sl=$("pose");sl.max=N-1;sl.value=D.start_index;
sl.addEventListener("input",function(){R.setPose(+sl.value);});
var playing=false,last=0,acc=0,dir=1,btn=$("play");
function step(ts){if(!playing)return;if(last){acc+=(ts-last)/1000*N/6;}last=ts;var k=Math.floor(acc);
  if(k>0){acc-=k;var i=R.pose+dir*k;
    if(D.full_turn){i=((i%N)+N)%N;}else if(i>=N-1){i=N-1;dir=-1;}else if(i<=0){i=0;dir=1;}
    sl.value=i;R.setPose(i);}
  requestAnimationFrame(step);}
btn.addEventListener("click",function(){playing=!playing;btn.textContent=playing?"pause":"play";last=0;acc=0;if(playing)requestAnimationFrame(step);});
// zoom / pan of the drawing
function zoom(f,cx,cy){if(cx===undefined){cx=view[0]+view[2]/2;cy=view[1]+view[3]/2;}
  view=[cx-(cx-view[0])*f,cy-(cy-view[1])*f,view[2]*f,view[3]*f];setView();draw(R.pose);}
$("zin").addEventListener("click",function(){zoom(1/1.5);});
$("zout").addEventListener("click",function(){zoom(1.5);});
$("zfit").addEventListener("click",function(){view=home.slice();setView();draw(R.pose);});
function toWorld(ev){var r=svg.getBoundingClientRect(),s=Math.max(view[2]/r.width,view[3]/r.height);
  var ox=(r.width-view[2]/s)/2,oy=(r.height-view[3]/s)/2;
  return [view[0]+(ev.clientX-r.left-ox)*s,view[1]+view[3]-(ev.clientY-r.top-oy)*s,s];}
svg.addEventListener("wheel",function(ev){ev.preventDefault();var w=toWorld(ev);zoom(Math.exp(ev.deltaY*0.0015),w[0],w[1]);},{passive:false});
var drag=null;
svg.addEventListener("pointerdown",function(ev){drag=[ev.clientX,ev.clientY];svg.setPointerCapture(ev.pointerId);});
svg.addEventListener("pointermove",function(ev){if(!drag)return;var w=toWorld(ev),s=w[2];
  view[0]-=(ev.clientX-drag[0])*s;view[1]+=(ev.clientY-drag[1])*s;drag=[ev.clientX,ev.clientY];setView();});
svg.addEventListener("pointerup",function(){drag=null;});
R.setPose(D.start_index);
})();
"""

VIEW3D_JS = r"""
(function(){
"use strict";
var R=window.cadgenReport,note=document.getElementById("note3d"),canvas=document.getElementById("c3d");
var src=document.getElementById("cadgen-mesh");
if(!src){note.textContent="3D view: no meshes (the design was not built).";return;}
if(typeof CADGEN_THREE==="undefined"){note.textContent="3D view: three.js did not load.";return;}
var T=CADGEN_THREE,M=JSON.parse(src.textContent);
var renderer;
try{renderer=new T.WebGLRenderer({canvas:canvas,antialias:true,preserveDrawingBuffer:true});}
catch(e){note.textContent="3D view unavailable: WebGL could not start.";return;}
renderer.setPixelRatio(Math.min(window.devicePixelRatio||1,2));
var scene=new T.Scene();scene.background=new T.Color(0xf3f4f6);
var cam=new T.PerspectiveCamera(30,1,1,100000);cam.up.set(0,0,1);
scene.add(new T.HemisphereLight(0xffffff,0x7c838c,2.0));
var sun=new T.DirectionalLight(0xffffff,2.2);sun.position.set(0.6,-0.9,1.6);scene.add(sun);
var sun2=new T.DirectionalLight(0xffffff,0.7);sun2.position.set(-1,0.8,0.4);scene.add(sun2);
function bytes(b64){var s=atob(b64),u=new Uint8Array(s.length);for(var i=0;i<s.length;i++)u[i]=s.charCodeAt(i);return u.buffer;}
var geos={},xf={},meshes={},box=new T.Box3();
Object.keys(M.items).forEach(function(k){var it=M.items[k],g=new T.BufferGeometry();
  g.setAttribute("position",new T.BufferAttribute(new Float32Array(bytes(it.pos)),3));
  g.setIndex(new T.BufferAttribute(new Uint32Array(bytes(it.idx)),1));g.computeVertexNormals();
  g.computeBoundingSphere();geos[k]={g:g,e:new T.EdgesGeometry(g,35)};});
M.parts.forEach(function(p){
  var c=new T.Color().setRGB(p.colour[0],p.colour[1],p.colour[2],T.SRGBColorSpace);
  var mat=new T.MeshStandardMaterial({color:c,metalness:0.15,roughness:0.55,flatShading:true,
    polygonOffset:true,polygonOffsetFactor:1,polygonOffsetUnits:1});
  var m=new T.Mesh(geos[p.item].g,mat);m.matrixAutoUpdate=false;m.name=p.name;
  var ln=new T.LineSegments(geos[p.item].e,new T.LineBasicMaterial({color:0x2a2f36,transparent:true,opacity:0.35}));
  ln.matrixAutoUpdate=false;m.add(ln);scene.add(m);meshes[p.name]=m;xf[p.name]=new Float32Array(bytes(M.xf[p.name]));});
function setPose(i){Object.keys(meshes).forEach(function(k){var a=xf[k],o=12*i,m=meshes[k];
  if(!isFinite(a[o])){m.visible=false;return;}m.visible=true;
  m.matrix.set(a[o],a[o+1],a[o+2],a[o+3],a[o+4],a[o+5],a[o+6],a[o+7],a[o+8],a[o+9],a[o+10],a[o+11],0,0,0,1);
  m.matrixWorldNeedsUpdate=true;});}
// frame the whole motion: bounding box over a few poses
var n=R.data.frames;for(var s=0;s<n;s+=Math.max(1,Math.floor(n/12))){setPose(s);scene.updateMatrixWorld(true);
  Object.keys(meshes).forEach(function(k){if(meshes[k].visible)box.expandByObject(meshes[k]);});}
var ctr=box.getCenter(new T.Vector3()),rad=box.getSize(new T.Vector3()).length()/2;
var az=-0.55,el=0.75,dist=rad/Math.sin(cam.fov*Math.PI/360)*0.92;
function place(){cam.position.set(ctr.x+dist*Math.cos(el)*Math.sin(az),ctr.y-dist*Math.cos(el)*Math.cos(az),ctr.z+dist*Math.sin(el));
  cam.lookAt(ctr);cam.near=dist/100;cam.far=dist*10;cam.updateProjectionMatrix();}
var frames=0;
function render(){renderer.render(scene,cam);frames++;canvas.setAttribute("data-frames",frames);canvas.setAttribute("data-pose",R.pose);}
function resize(){var w=canvas.clientWidth,h=canvas.clientHeight;if(!w||!h)return;renderer.setSize(w,h,false);cam.aspect=w/h;place();render();}
new ResizeObserver(resize).observe(canvas);
var drag=null;
canvas.addEventListener("pointerdown",function(e){drag=[e.clientX,e.clientY];canvas.setPointerCapture(e.pointerId);});
canvas.addEventListener("pointermove",function(e){if(!drag)return;az-=(e.clientX-drag[0])*0.008;
  el=Math.max(-1.5,Math.min(1.5,el+(e.clientY-drag[1])*0.008));drag=[e.clientX,e.clientY];place();render();});
canvas.addEventListener("pointerup",function(){drag=null;});
canvas.addEventListener("wheel",function(e){e.preventDefault();dist*=Math.exp(e.deltaY*0.0012);place();render();},{passive:false});
R.three={matrix:function(name){return Array.prototype.slice.call(meshes[name].matrix.elements);},
  visible:function(name){return meshes[name].visible;},parts:Object.keys(meshes)};
note.textContent=M.parts.length+" parts, three.js "+M.three_version+(M.notes.length?" ("+M.notes.join("; ")+")":"");
place();
R.onPose(function(i){setPose(i);render();});
})();
"""


def _csp_hash(code: str) -> str:
    return "'sha256-" + base64.b64encode(hashlib.sha256(code.encode("utf-8")).digest()).decode() + "'"


def render_html(ctx: dict, design) -> str:
    d = ctx["data"]
    info = three_info()
    from ..version import __version__
    mesh = ctx.get("mesh")
    three_js = three_classic_script() if mesh else ""
    scripts = [APP_JS] + ([three_js, VIEW3D_JS] if mesh else [])
    csp = ("default-src 'none'; img-src data:; style-src 'unsafe-inline'; script-src "
           + " ".join(_csp_hash(s) for s in scripts) + "; connect-src 'none'; base-uri 'none'; "
           "form-action 'none'")
    chk = ctx["check"]
    if chk:
        ok = chk["report"].get("passed")
        cbadge = f'<span class="{"pass" if ok else "fail"}" id="badge-check">check {"PASS" if ok else "FAIL"}</span>'
    else:
        cbadge = f'<span class="none" id="badge-check">check {esc(ctx["check_status"])}</span>'
    bbadge = ('<span class="pass" id="badge-build">build OK</span>' if ctx["build"] else
              '<span class="none" id="badge-build">build not run</span>')
    an = ctx["analysis"]
    st = an.get("straightness", {})
    gen = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
        f'<meta http-equiv="Content-Security-Policy" content="{esc(csp)}">',
        '<meta name=viewport content="width=device-width,initial-scale=1">',
        f"<title>{esc(design.name)} &mdash; cadgen report</title><style>{CSS}</style></head><body>",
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
        "<h2>Summary</h2>", _summary_html(ctx),
        "<h2>Motion</h2>", _charts_html(ctx),
        "<h2>Verdicts</h2><h3>cadgen build</h3>", _build_html(ctx["build"]),
        "<h3>cadgen check</h3>", _verdicts_html(chk, ctx["check_status"]),
        "<h2>Bill of materials</h2>", _bom_html((ctx["build"] or {}).get("bom")),
        "</main>",
        f'<footer>cadgen {esc(__version__)} &middot; generated {esc(gen)} &middot; design digest '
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


# ----------------------------------------------------------------------------- SVG animation
def animation_svg(design, *, frames: int = 120, duration: float = 6.0) -> str:
    """The mechanism's top view as an SVG animated with SMIL: each part's outline moved by
    nested translate / rotate ``animateTransform`` taken from :func:`part_transforms` (a full
    turn when the crank turns fully, else forth and back over the interval)."""
    from ..hardware.layout import layout, part_transforms
    lay = layout(design)
    lo, hi = lay.sweep
    full = abs((hi - lo) - 2 * math.pi) < 1e-12
    if full:
        th = np.linspace(lo, lo + 2 * math.pi, frames + 1)
    else:
        f = np.linspace(lo, hi, frames // 2 + 1)
        th = np.concatenate([f, f[-2::-1]])
    T = part_transforms(design, th)
    shapes = outlines_2d(design, lay)
    path = design.mechanism().tracer_path(np.linspace(lo, hi, 721))
    pts = []
    for p in shapes:
        M = T[p["name"]]
        loc = np.array(p.get("outline") or [[c[0] + c[2] * math.cos(a), c[1] + c[2] * math.sin(a)]
                                             for c in p.get("circles", []) for a in np.linspace(0, 2 * math.pi, 16)])
        for k in range(0, len(th), max(1, len(th) // 40)):
            if np.isfinite(M[k, 0, 3]):
                pts.append(loc @ M[k, :2, :2].T + M[k, :2, 3])
    allp = np.vstack(pts)
    lo_, hi_ = allp.min(axis=0), allp.max(axis=0)
    pad = 0.06 * (hi_ - lo_).max()
    x0, y0 = lo_ - pad
    w, h = (hi_ - lo_) + 2 * pad
    dur = f"{duration:g}s"
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{x0:.3f} {-(y0 + h):.3f} {w:.3f} {h:.3f}" '
         f'width="{800}" height="{800 * h / w:.0f}">',
         f"<title>{esc(design.name)}: {esc(design.description)}</title>",
         f'<rect x="{x0:.3f}" y="{-(y0 + h):.3f}" width="{w:.3f}" height="{h:.3f}" fill="#ffffff"/>',
         '<g transform="scale(1,-1)" stroke="#39414b" stroke-width="0.4" stroke-linejoin="round">']
    ok = np.isfinite(path)
    o.append('<polyline fill="none" stroke="#d9480f" stroke-width="0.8" points="'
             + " ".join(f"{z.real:.3f},{z.imag:.3f}" for z in path[ok]) + '"/>')
    for p in sorted(shapes, key=lambda s: s["z"]):
        col = "#%02x%02x%02x" % tuple(int(round(c * 255)) for c in p["colour"])
        body = []
        if p.get("outline"):
            body.append(f'<polygon fill="{col}" fill-opacity="{0.25 if p["role"] == "base" else 0.75}" points="'
                        + " ".join(f"{x:.3f},{y:.3f}" for x, y in p["outline"]) + '"/>')
        for c in p.get("circles", []):
            if p.get("gear"):
                body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="{col}" '
                            f'fill-opacity="{0.2 if p["gear"] == "ring" else 0.6}"/>')
                if p["gear"] == "planet":
                    body.append(f'<line x1="0" y1="0" x2="{c[2]:.3f}" y2="0"/>')
            else:
                body.append(f'<circle cx="{c[0]:g}" cy="{c[1]:g}" r="{c[2]:.3f}" fill="{col}"/>')
        for hx, hy, hr in p.get("holes", []):
            body.append(f'<circle cx="{hx:g}" cy="{hy:g}" r="{hr:.3f}" fill="#ffffff"/>')
        M = T[p["name"]]
        x, y, a = _rigid(M)
        name = esc(p["name"])
        if not np.isfinite(x).all():
            x, y, a = (np.where(np.isfinite(v), v, np.nan) for v in (x, y, a))
            good = np.isfinite(x)
            if not good.any():
                continue
            idx = np.arange(len(x))
            x, y, a = (np.interp(idx, idx[good], v[good]) for v in (x, y, a))
        ad = np.degrees(np.unwrap(a))
        moving = np.ptp(x) > 1e-9 or np.ptp(y) > 1e-9 or np.ptp(ad) > 1e-9
        if not moving:
            o.append(f'<g id="{name}" transform="translate({x[0]:.4f} {y[0]:.4f}) rotate({ad[0]:.4f})">'
                     + "".join(body) + "</g>")
            continue
        tv = ";".join(f"{u:.4f} {v:.4f}" for u, v in zip(x, y))
        rv = ";".join(f"{v:.3f}" for v in ad)
        o.append(f'<g id="{name}"><animateTransform attributeName="transform" type="translate" '
                 f'values="{tv}" dur="{dur}" repeatCount="indefinite"/><g>'
                 f'<animateTransform attributeName="transform" type="rotate" values="{rv}" dur="{dur}" '
                 f'repeatCount="indefinite"/>' + "".join(body) + "</g></g>")
    o.append("</g></svg>\n")
    return "".join(o)


# ----------------------------------------------------------------------------- the command's core
def write_report(design, out: str | Path = "out", *, run_build: bool = True, run_check: bool = True,
                 cache: bool = True, at_deg: float | None = None, poses: int | None = None,
                 animation: bool = True, log=None) -> tuple[ReportResult, object]:
    """Build (unless ``run_build`` is False), check (unless ``run_check`` is False), then write
    ``out/<name>/report.html`` and ``animation.svg`` atomically. Returns (result, check report
    or None)."""
    import time
    from ..fileio import atomic_write
    t0 = time.perf_counter()
    out = Path(out)
    folder = out / design.name
    timings = {}
    build = None
    if run_build:
        from ..export.pipeline import build as do_build
        t = time.perf_counter()
        res = do_build(design, out, cache=cache)
        timings["build_s"] = time.perf_counter() - t
        build = {"status": "run by cadgen report" + (" (all parts cached)" if res.cached else "")}
        if log:
            log(f"{design.name}: built {sum(i.quantity for i in res.items)} parts "
                f"[{timings['build_s']:.2f} s]")
    elif (folder / "bom.json").is_file():
        build = {"status": "read from an earlier cadgen build (--no-build)"}
    if build is not None:
        build["bom"] = json.loads((folder / "bom.json").read_text())
        mf = folder / "manifest.json"
        build["manifest"] = json.loads(mf.read_text()) if mf.is_file() else {}
    check = None
    crep = None
    status = "not run"
    if run_check:
        from ..validation import check_design, write_json, write_svg
        t = time.perf_counter()
        crep = check_design(design, out, poses=poses, cache=cache)
        folder.mkdir(parents=True, exist_ok=True)
        write_json(crep, folder / "check.json")
        write_svg(crep, folder / "check.svg")
        timings["check_s"] = time.perf_counter() - t
        status = "run by cadgen report"
        check = {"report": json.loads((folder / "check.json").read_text()),
                 "series": {k: [_f(v) for v in np.asarray(a, float)] for k, a in crep.series.items()},
                 "poses_deg": [float(x) for x in crep.poses_deg]}
        if log:
            log(f"{design.name}: check {'PASS' if crep.passed else 'FAIL'} [{timings['check_s']:.2f} s]")
    else:
        cj = folder / "check.json"
        if cj.is_file() and not run_build:
            status = "read from an earlier check.json (--no-check)"
            rep = json.loads(cj.read_text())
            check = {"report": rep, "series": rep.get("series"), "poses_deg": rep.get("poses_deg")}
            if not (isinstance(check["series"], dict) and isinstance(check["poses_deg"], list)
                    and check["series"] and all(len(v) == len(check["poses_deg"]) for v in check["series"].values())):
                check["series"] = None
        else:
            status = "not run (--no-check)"
    t = time.perf_counter()
    ctx = collect(design, folder, at_deg=at_deg, check=check, check_status=status, build=build)
    ctx["mu_limits"] = list(design.checks.transmission_angle) or None
    ctx["mesh"] = mesh_data(design, ctx["lay"], folder, (build or {}).get("bom"), ctx["T"])
    doc = render_html(ctx, design)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / "report.html", doc)
    anim = None
    if animation:
        anim = folder / "animation.svg"
        atomic_write(anim, animation_svg(design))
    timings["report_s"] = time.perf_counter() - t
    timings["total_s"] = time.perf_counter() - t0
    d = ctx["data"]
    return ReportResult(path=folder / "report.html", animation=anim, bytes=len(doc.encode()),
                        frames=d["frames"], start_deg=d["crank_deg"][d["start_index"]],
                        timings=timings), crep

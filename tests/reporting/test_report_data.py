"""The report's page data without a browser: one planar motion per body rebuilds every part's
transform, simplified meshes stay within their stated tolerance, the page inlines exactly the
asset files and hashes exactly what it inlines, the result is a frozen record.

Truths come from elsewhere: ``part_transforms`` called here, the analytic annulus surface,
the asset files read from disk and sha256 computed here.
"""
from __future__ import annotations

import base64
import dataclasses
import hashlib
import html
import math
import re

import numpy as np
import pytest

from cadgen.design.schema import load_design
from conftest import ROOT

ASSETS = ROOT / "cadgen" / "reporting" / "assets"


def _matrix(x, y, a, z):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_body_motions_rebuild_part_transforms(stem):
    from cadgen.hardware.layout import layout, part_transforms
    from cadgen.reporting import body_motions, slider_poses
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    theta = slider_poses(d)
    T = part_transforms(d, theta)
    names = list(layout(d).parts)
    bodies, where = body_motions(T, names)
    assert set(where) == set(names)
    assert len(bodies) < len(names)                       # parts that ride together share one
    assert any(len(b) == 1 for b in bodies) and any(len(b) == len(theta) for b in bodies)
    for name in names:
        k, z = where[name]
        b = bodies[k]
        for i in (0, len(theta) // 3, len(theta) - 1):
            x, y, a = (float(v) for v in b[0 if len(b) == 1 else i])
            want = T[name][i]
            if not np.isfinite(want).all():
                assert not math.isfinite(x), name
                continue
            assert np.allclose(_matrix(x, y, a, z), want, atol=1e-4), (name, i)


def _annulus_distance(p, r_min, r_max, h):
    """Distance of points (k, 3) to the surface of the solid annulus (centred, axis z)."""
    r = np.hypot(p[:, 0], p[:, 1])
    dz = np.abs(p[:, 2]) - h / 2
    cyl = [np.hypot(r - rc, np.maximum(dz, 0.0)) for rc in (r_min, r_max)]
    cap = np.hypot(dz, np.maximum(r - r_max, 0.0) + np.maximum(r_min - r, 0.0))
    return np.minimum(np.minimum(*cyl), cap)


def test_simplified_mesh_within_tolerance(tmp_path):
    import trimesh
    from cadgen.reporting import read_stl, simplify
    r_min, r_max, h, n, tol = 10.0, 20.0, 5.0, 400, 0.02
    m = trimesh.creation.annulus(r_min=r_min, r_max=r_max, height=h, sections=n)
    path = tmp_path / "a.stl"
    path.write_bytes(m.export(file_type="stl"))
    v, f = read_stl(path)
    v2, f2 = simplify(v, f, tol)
    assert len(f2) < len(f) / 2
    # a subset of the original vertices
    orig = {tuple(q) for q in v.astype(np.float32)}
    assert all(tuple(q) in orig for q in v2.astype(np.float32))
    # every point of the shown surface within tol of the true one (plus the STL's own chord sag)
    rng = np.random.default_rng(1)
    w = rng.dirichlet([1, 1, 1], size=len(f2))
    pts = np.einsum("fk,fkd->fd", w, v2[f2])
    sag = r_max * (1 - math.cos(math.pi / n))
    assert _annulus_distance(np.vstack([pts, v2]), r_min, r_max, h).max() <= tol + sag + 1e-5
    # and the volume agrees to the area times the tolerance
    vol = np.einsum("ij,ij->i", v2[f2[:, 0]], np.cross(v2[f2[:, 1]], v2[f2[:, 2]])).sum() / 6
    true = math.pi * (r_max ** 2 - r_min ** 2) * h
    area = 2 * math.pi * (r_max ** 2 - r_min ** 2) + 2 * math.pi * (r_max + r_min) * h
    assert abs(vol - true) <= area * (tol + sag)


def test_mesh_item_encoding(tmp_path):
    import trimesh
    from cadgen.reporting.data import mesh_item
    m = trimesh.creation.cylinder(radius=3, height=10, sections=64)
    path = tmp_path / "pin.stl"
    path.write_bytes(m.export(file_type="stl"))
    item, n0, note = mesh_item(path)
    assert n0 == len(m.faces) and note == ""
    pos = np.frombuffer(base64.b64decode(item["pos"]), "<f4").reshape(-1, 3)
    assert item["index"] == "u16"
    idx = np.frombuffer(base64.b64decode(item["idx"]), "<u2").reshape(-1, 3)
    assert len(idx) == item["triangles"] and idx.max() < len(pos)
    assert np.allclose(pos.min(axis=0), m.bounds[0], atol=1e-5)
    assert np.allclose(pos.max(axis=0), m.bounds[1], atol=1e-5)


def test_page_inlines_the_asset_files_and_hashes_them(tmp_path):
    from cadgen.reporting import write_report
    res, _ = write_report(load_design(ROOT / "designs" / "chebyshev.toml"), tmp_path,
                          run_build=False, run_check=False, animation=False)
    doc = res.path.read_text(encoding="utf-8")
    css = re.search(r"<style>(.*?)</style>", doc, re.S).group(1)
    assert css == (ASSETS / "report.css").read_text(encoding="utf-8")
    scripts = re.findall(r"<script>(.*?)</script>", doc, re.S)
    assert scripts == [(ASSETS / "app.js").read_text(encoding="utf-8")]
    csp = html.unescape(re.search(r'http-equiv="Content-Security-Policy" content="([^"]*)"', doc).group(1))
    want = {"'sha256-" + base64.b64encode(hashlib.sha256(s.encode()).digest()).decode() + "'"
            for s in scripts}
    src = re.search(r"script-src ([^;]*);", csp).group(1).split()
    assert set(src) == want
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.bytes = 0
    assert res.bytes == len(doc.encode("utf-8")) and res.animation is None

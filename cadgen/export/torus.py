"""A torus band (an edge fillet turned all round an axis) meshed afresh between its two boundary
circles, as OCCT discretized them.

OCCT's mesher cuts a torus face far finer than its tolerances ask: at 5 deg a 0.3 mm fillet of a
bearing ring or a socket screw's head becomes 10368 triangles (144 steps round, 36 across), where
5 deg and 0.01 mm need about a quarter of them; at coarser angles it leaves the surface farther
than the linear deflection asked (measured: 0.015-0.03 mm at 0.01 mm). :func:`remesh_band`
keeps the face's boundary vertices exactly (the neighbouring faces share them, so the solid's
mesh stays closed) and lays rows of vertices on the exact surface between them: rows apart by at
most the angular tolerance and by a sag of at most t / 2 across, each row's steps round by at
most the angular tolerance and a sag of at most t / 2 at its radius, neighbouring rows joined by
a zipper of triangles. Every vertex lies on the surface; a point of a triangle departs from it
by at most about the sum of the two sags.

Knows OCP's torus adaptor and numpy; imports OCP lazily. Units: mm, radians.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["remesh_band"]


def remesh_band(face_w, v: np.ndarray, t: np.ndarray, linear: float, angular_rad: float):
    """(vertices, triangles) of a torus face ``face_w`` meshed afresh, keeping the boundary
    vertices of its OCCT triangulation (``v`` (n, 3), ``t`` (m, 3), outward), or None when the
    face is not a full band between two circles of constant minor angle (then OCCT's stays)."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Torus
    ad = BRepAdaptor_Surface(face_w)
    if ad.GetType() != GeomAbs_Torus:
        return None
    tor = ad.Torus()
    ax = tor.Position()
    o = np.array(ax.Location().Coord())
    X, Y, Z = (np.array(d.Coord()) for d in (ax.XDirection(), ax.YDirection(), ax.Direction()))
    R, r = tor.MajorRadius(), tor.MinorRadius()
    if not (r > 0 and R > r):
        return None
    # the seam's nodes come twice (two parameter values, one point): merged first
    _, first, inv = np.unique(np.round(v / 1e-9).astype(np.int64), axis=0, return_index=True,
                              return_inverse=True)
    v, t = v[first], inv.ravel()[t]
    loc = (v - o) @ np.stack([X, Y, Z], 1)                   # torus frame
    rho = np.hypot(loc[:, 0], loc[:, 1])
    u = np.arctan2(loc[:, 1], loc[:, 0])
    w_abs = np.arctan2(loc[:, 2], rho - R)                  # minor angle
    ref = math.atan2(float(np.sin(w_abs).mean()), float(np.cos(w_abs).mean()))
    w = np.angle(np.exp(1j * (w_abs - ref))) + ref           # continuous across +-pi
    # boundary vertices: on the edges used by one triangle
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key, cnt = np.unique(np.sort(e, axis=1), axis=0, return_counts=True)
    bnd = np.unique(key[cnt == 1])
    if len(bnd) < 6:
        return None
    wb = w[bnd]
    w0, w1 = float(wb.min()), float(wb.max())
    lo, hi = bnd[np.abs(wb - w0) < 1e-7], bnd[np.abs(wb - w1) < 1e-7]
    if len(lo) + len(hi) != len(bnd) or len(lo) < 3 or len(hi) < 3 or w1 - w0 < 1e-6:
        return None
    for ring in (lo, hi):         # each a full circle: no gap wider than two edge steps
        us = np.sort(u[ring])
        if max(np.diff(us).max(), 2 * math.pi - (us[-1] - us[0])) > min(2 * angular_rad, math.pi / 4):
            return None
    # the rows across, then the steps round each row
    step_w = min(angular_rad, 2 * math.acos(max(-1.0, 1 - linear / 2 / r)))
    n_w = max(1, math.ceil((w1 - w0) / step_w - 1e-9))
    rows = [v[lo[np.argsort(u[lo])]]]
    for j in range(1, n_w):
        wj = w0 + (w1 - w0) * j / n_w
        rj = R + r * math.cos(wj)
        step_u = min(angular_rad, 2 * math.acos(max(-1.0, 1 - linear / 2 / rj)))
        m = max(3, math.ceil(2 * math.pi / step_u - 1e-9))
        uj = 2 * math.pi * np.arange(m) / m - math.pi
        pts = np.stack([rj * np.cos(uj), rj * np.sin(uj), np.full(m, r * math.sin(wj))], 1)
        rows.append(o + pts @ np.stack([X, Y, Z]))
    rows.append(v[hi[np.argsort(u[hi])]])
    verts = np.vstack(rows)
    starts = np.cumsum([0] + [len(q) for q in rows])
    tris = []
    for j in range(len(rows) - 1):
        tris.append(_zipper(_angles(rows[j], o, X, Y), _angles(rows[j + 1], o, X, Y), starts[j], starts[j + 1]))
    tris = np.vstack(tris)
    # outward as OCCT's triangles: the sign of their normals along the surface normal
    def sign(V, T):
        n = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
        c = V[T].mean(axis=1)
        cl = (c - o) @ np.stack([X, Y, Z], 1)
        rr = np.hypot(cl[:, 0], cl[:, 1])
        ring_c = np.stack([cl[:, 0] * R / rr, cl[:, 1] * R / rr, np.zeros(len(c))], 1)
        out = (cl - ring_c) @ np.stack([X, Y, Z])            # from the minor circle's centre
        return np.sign(np.einsum("ij,ij->i", n, out).sum())
    if sign(verts, tris) != sign(v, t):
        tris = tris[:, ::-1]
    return verts, tris


def _angles(row: np.ndarray, o, X, Y) -> np.ndarray:
    d = row - o
    return np.arctan2(d @ Y, d @ X)


def _zipper(ua: np.ndarray, ub: np.ndarray, oa: int, ob: int) -> np.ndarray:
    """Triangles joining two closed rows of increasing angles ``ua``, ``ub`` (vertex numbers from
    ``oa``, ``ob``): each step advances the row whose next vertex comes first round."""
    na, nb = len(ua), len(ub)
    # start both rows at the vertex nearest to angle -pi
    ia0, ib0 = int(np.argmin(ua)), int(np.argmin(ub))
    a = np.r_[ua[ia0:], ua[:ia0] + 2 * math.pi]
    b = np.r_[ub[ib0:], ub[:ib0] + 2 * math.pi]
    ia_idx = (np.arange(na) + ia0) % na
    ib_idx = (np.arange(nb) + ib0) % nb
    a = np.r_[a, a[0] + 2 * math.pi]
    b = np.r_[b, b[0] + 2 * math.pi]
    out = []
    i = k = 0
    while i < na or k < nb:
        if k >= nb or (i < na and a[i + 1] <= b[k + 1]):
            out.append((oa + ia_idx[i], oa + ia_idx[(i + 1) % na], ob + ib_idx[k % nb]))
            i += 1
        else:
            out.append((oa + ia_idx[i % na], ob + ib_idx[(k + 1) % nb], ob + ib_idx[k]))
            k += 1
    return np.array(out, dtype=np.int64)

"""Torus bands meshed afresh (cadgen.export.torus.remesh_band) inside mesh_shape: on the parts
whose fillets OCCT over-refines (a bearing ring's four edge fillets, a socket screw's head), the
mesh is a closed volume of the solid's volume, every vertex lies on the surface and every point
within the linear tolerance of it (OCCT's exact point-to-shape distance at vertices, triangle
centres and edge midpoints, where a chord departs most from a curved surface), with a fraction
of OCCT's triangles."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cadgen.export.meshes import _mesh_clean, face_triangles, mesh_shape, to_trimesh


def _part(name):
    from bd_warehouse.fastener import SocketHeadCapScrew
    from cadgen.hardware.parts.elements import _bearing_rings
    if name == "M5 socket screw":
        return SocketHeadCapScrew("M5-0.8", 16, "iso4762", simple=True)
    return _bearing_rings("M6-19-6")[0 if name == "bearing inner ring" else 1]


def _occt_count(shape, linear, angular):
    _mesh_clean(shape.wrapped, linear, angular)
    return sum(len(face_triangles(f.wrapped)[1]) for f in shape.faces())


@pytest.mark.parametrize("name", ["bearing inner ring", "bearing outer ring", "M5 socket screw"])
def test_torus_bands_are_within_tolerance_closed_and_lighter(name):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt
    shape = _part(name)
    linear, angular = 0.01, math.radians(5.0)
    m = to_trimesh(*mesh_shape(shape, linear, angular))
    assert m.is_volume
    assert m.volume == pytest.approx(shape.volume, abs=m.area * linear)
    assert len(m.faces) < 0.4 * _occt_count(shape, linear, angular)
    v, f = np.asarray(m.vertices), np.asarray(m.faces)
    rng = np.random.default_rng(3)
    tri = v[f[rng.choice(len(f), size=300, replace=False)]]
    pts = np.vstack([tri[:, 0], tri.mean(axis=1), 0.5 * (tri[:, 0] + tri[:, 1]),
                     0.5 * (tri[:, 1] + tri[:, 2]), 0.5 * (tri[:, 2] + tri[:, 0])])
    shell = shape.shells()[0].wrapped if len(shape.shells()) == 1 else shape.wrapped
    d = np.array([BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex(),
                                             shell).Value() for p in pts])
    assert d[:300].max() < 1e-9                      # the vertices lie on the surface
    assert 0.2 * linear < d.max() <= linear          # chords leave it, by no more than asked


def test_torus_band_rows_step_within_the_angular_tolerance():
    """Round the axis the new rows step by at most the angular tolerance (the 5 deg of the STL),
    across by at most it too: a ring's fillet of 90 deg gets 18 steps across, not OCCT's 36."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Torus
    from cadgen.export.torus import remesh_band
    shape = _part("bearing outer ring")
    linear, angular = 0.01, math.radians(5.0)
    _mesh_clean(shape.wrapped, linear, angular)
    n = 0
    for face in shape.faces():
        if BRepAdaptor_Surface(face.wrapped).GetType() != GeomAbs_Torus:
            continue
        v0, t0 = face_triangles(face.wrapped)
        v, t = remesh_band(face.wrapped, v0, t0, linear, angular)
        n += 1
        ang = np.sort(np.arctan2(v[:, 1], v[:, 0]))
        assert np.diff(ang).max() <= angular + 1e-9
        zs = np.unique(np.round(v[:, 2], 9))
        assert 19 <= len(zs) <= 20                     # 18 steps over the quarter circle
        assert len(t) < 0.4 * len(t0)
    assert n == 4


def test_a_torus_face_that_is_no_full_band_keeps_occts_mesh():
    """Half a torus (turned 180 deg: its boundary is two minor circles, no band between two
    circles of constant minor angle) and a full torus (no boundary): both left to OCCT, and the
    solids' meshes still closed."""
    from build123d import Torus
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Torus
    from cadgen.export.torus import remesh_band
    linear, angular = 0.01, math.radians(5.0)
    for solid in (Torus(10.0, 2.0, major_angle=180.0), Torus(10.0, 2.0)):
        _mesh_clean(solid.wrapped, linear, angular)
        faces = [f for f in solid.faces() if BRepAdaptor_Surface(f.wrapped).GetType() == GeomAbs_Torus]
        assert faces
        for f in faces:
            v, t = face_triangles(f.wrapped)
            assert remesh_band(f.wrapped, v, t, linear, angular) is None
        assert to_trimesh(*mesh_shape(solid, linear, angular)).is_volume

"""Bearing rings meshed by revolution of their meridian section (cadgen.export.meshes.mesh_revolved):
every point of the mesh within the linear tolerance of the true surface (OCCT's exact
point-to-shape distance at vertices, triangle centres and edge midpoints, where a chord departs
most from a curved surface), steps about the axis within the angular tolerance, a closed volume of
the solid's volume, and far fewer triangles than OCCT's mesher gives the same ring."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cadgen.export.meshes import mesh_revolved, mesh_shape, part_mesh, to_trimesh


@pytest.mark.parametrize("which", [0, 1])
def test_revolved_bearing_ring_mesh_is_within_tolerance_and_closed(which):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt
    from cadgen.hardware.parts.elements import _bearing_rings
    ring = _bearing_rings("M6-19-6")[which]
    linear, angular = 0.01, math.radians(5.0)
    v, f = mesh_revolved(ring, linear, angular)
    m = to_trimesh(v, f)
    assert m.is_volume and len(m.faces) == len(f)
    assert m.volume == pytest.approx(ring.volume, abs=m.area * linear)
    assert m.volume < ring.volume                     # chords cut inside a convex meridian
    assert len(f) < 0.4 * len(mesh_shape(ring, linear, angular)[1])
    rng = np.random.default_rng(3)
    tri = v[f[rng.choice(len(f), size=300, replace=False)]]
    pts = np.vstack([tri[:, 0], tri.mean(axis=1), 0.5 * (tri[:, 0] + tri[:, 1]),
                     0.5 * (tri[:, 1] + tri[:, 2]), 0.5 * (tri[:, 2] + tri[:, 0])])
    shell = ring.shells()[0].wrapped
    d = np.array([BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex(),
                                             shell).Value() for p in pts])
    assert d[:300].max() < 1e-9                      # the vertices lie on the surface
    assert 0.2 * linear < d.max() <= linear          # chords leave it, by no more than asked
    # turning about z in steps of at most the angular tolerance
    ang = np.unique(np.round(np.arctan2(v[:, 1], v[:, 0]), 9))
    assert np.diff(ang).max() <= angular + 1e-9


def test_part_mesh_revolves_bearing_rings():
    from cadgen.hardware.parts.elements import _bearing_rings
    from cadgen.hardware.specs import StandardSpec
    from build123d import Compound
    inner, _ = _bearing_rings("M6-19-6")
    spec = StandardSpec(kind="bearing_inner", size="M6-19-6")
    v, f = part_mesh(Compound([inner]), spec, 0.01, math.radians(5.0))
    assert np.array_equal(f, mesh_revolved(inner, 0.01, math.radians(5.0))[1])


def test_occt_mesh_of_a_socket_screw_is_within_tolerance_at_the_defaults():
    """The parts left to OCCT's mesher rely on its deflection: an ISO 4762 M5 screw at the
    default tolerance (0.01 mm, 5 deg), measured as above."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt
    from bd_warehouse.fastener import SocketHeadCapScrew
    screw = SocketHeadCapScrew("M5-0.8", 16, "iso4762", simple=True)
    v, f = mesh_shape(screw, 0.01, math.radians(5.0))
    rng = np.random.default_rng(5)
    tri = v[f[rng.choice(len(f), size=300, replace=False)]]
    pts = np.vstack([tri.mean(axis=1), 0.5 * (tri[:, 0] + tri[:, 1]), 0.5 * (tri[:, 1] + tri[:, 2]),
                     0.5 * (tri[:, 2] + tri[:, 0])])
    shell = screw.shells()[0].wrapped if len(screw.shells()) == 1 else screw.wrapped
    d = max(BRepExtrema_DistShapeShape(BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex(),
                                       shell).Value() for p in pts)
    assert d <= 0.01

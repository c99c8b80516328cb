"""Every part of the shipped designs is meshed within the design's mesh tolerance t of its exact
surface: the premise of every distance the check reports (docs/check.md, "Mesh tolerance
accounting"), which for the faces OCCT's BRepMesh triangulates (all but prisms and torus bands)
rests on OCCT honouring its deflection. Measured with OCCT's exact point-to-shape distance to
the part's boundary from sampled vertices (on the surface) and triangle centres and edge
midpoints (where a chord leaves a curved surface most): at most t."""
from __future__ import annotations

import numpy as np
import pytest

from cadgen.design.schema import load_design

from _builds import shared_cache
from conftest import ROOT


@pytest.mark.parametrize("stem", ["hoeken", "cardan"])
def test_every_check_mesh_is_within_the_mesh_tolerance_of_its_shape(stem, tmp_path_factory):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex
    from OCP.BRepExtrema import BRepExtrema_DistShapeShape
    from OCP.gp import gp_Pnt
    from cadgen.export.cache import PartCache
    from cadgen.export.meshes import cached_mesh
    from cadgen.export.pipeline import items, layout, mesh_key, mesh_tolerance
    out = shared_cache(tmp_path_factory.mktemp(f"mesh_dev_{stem}"))
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    pc = PartCache(out / ".cache")
    mk, tol = mesh_key(d), mesh_tolerance(d)
    t = tol[0]
    rng = np.random.default_rng(5)
    worst = {}
    for it in items(layout(d)):
        v, f = cached_mesh(pc, it, mk, tol, store=True)
        shells = [s.wrapped for s in pc.shape(it).shells()]
        tri = v[f[rng.choice(len(f), size=min(150, len(f)), replace=False)]]
        chords = np.vstack([tri.mean(axis=1), 0.5 * (tri[:, 0] + tri[:, 1]),
                            0.5 * (tri[:, 1] + tri[:, 2]), 0.5 * (tri[:, 2] + tri[:, 0])])

        def dist(p):
            vx = BRepBuilderAPI_MakeVertex(gp_Pnt(*map(float, p))).Vertex()
            return min(BRepExtrema_DistShapeShape(vx, s).Value() for s in shells)
        on = max(dist(p) for p in tri[:, 0])
        worst[it.name] = max(dist(p) for p in chords)
        assert on < 1e-6, (it.name, on)                           # vertices on the surface
        assert worst[it.name] <= t, (it.name, worst[it.name], t)  # chords within t of it
    # the sample reaches the curved faces' chord error: somewhere it is a sizeable part of t
    assert max(worst.values()) > 0.3 * t

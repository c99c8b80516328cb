"""Keyed shafts co-rotated with their neighbours, exactly: a pin or shaft with a keyseat or a
flat is a surface of revolution about its own axis everywhere outside that feature's z slab, so
turning it about its axis changes its geometry only inside the slab. For a partner that turns
about the shaft's axis relative to it (a retaining ring, the base, the bearing seat), the
co-rotated pair has one relative pose; its one measured distance ``d`` is the distance at every
pose and between them when the partner keeps clear of everything the turning slab can hold:

* the partner's z extent (its mesh, widened by the mesh tolerance t) stays ``gap_z`` away from
  the slab, or
* the partner (its mesh less t) stays ``gap_c`` away from a convex prism holding the shaft's
  turned envelope over the slab (the keyseat and the flat only remove material; no partner
  vertex inside it, so the surface distance fcl gives is the distance to the solid prism),

with ``d + 2t < max(gap_z, gap_c)``. The true distance d* is the least of the distance to the
shaft outside the slab (the same in every rotation) and to the shaft inside it (at least the
gap); the co-rotated d*, within 2t of ``d``, is then below the gap, so it is the distance
outside the slab, which is d* at every pose and between them (the meshes read it to 2t, as
for every revolved part). :func:`slab_gap`, :class:`SlabGuard`. Otherwise the pair is checked as it moves.

Part of the validation stage, beside :mod:`cadgen.validation.motion`; sees bodies, transforms
and slabs. May import numpy, trimesh and the engine modules. Units: mm.
"""
from __future__ import annotations

import math

import numpy as np
import trimesh

from .axial import pair_bound
from .bodies import Body
from .queries import Queries

__all__ = ["slab_gap", "SlabGuard", "PRISM_SIDES"]

#: sides of the prism circumscribing the slab's triangles
PRISM_SIDES = 64


def slab_gap(T_s: np.ndarray, T_p: np.ndarray, hull_p: np.ndarray, slabs, t: float) -> float:
    """Least z distance (mm) of a partner (its vertices ``hull_p``, or its hull's: the same
    extent; own frame; transforms ``T_p`` (n, 4, 4)) from the ``slabs`` of the shaft's own frame
    (transforms ``T_s``), its extent widened by the mesh tolerance ``t``; -inf unless the
    partner moves in the shaft's xy plane only (then the gap holds between the poses too)."""
    M = np.einsum("nji,njk->nik", T_s[:, :3, :3], T_p[:, :3, :3])
    tz = np.einsum("nj,nj->n", T_s[:, :3, 2], T_p[:, :3, 3] - T_s[:, :3, 3])
    if np.abs(M[:, 2, 2] - 1.0).max() > 1e-9 or np.ptp(tz) > 1e-9:
        return -math.inf
    z = hull_p @ M[0, 2, :] + tz[0]
    zlo, zhi = float(z.min()) - t, float(z.max()) + t
    return min(max(k0 - zhi, zlo - k1) for k0, k1 in slabs)


class SlabGuard:
    """The convex prism (a :class:`Body`, the shaft's own frame) holding the shaft's true solid
    within its slabs (the turned envelope: the keyseat and the flat only remove material there),
    and a partner's distance from it, a lower bound of its distance from that part of the
    shaft in any rotation."""

    def __init__(self, shaft: Body, slabs) -> None:
        v = np.asarray(shaft.mesh.vertices, float)
        # the mesh's vertices lie on the true surface: the turned radius is their largest
        rho = float(np.hypot(v[:, 0], v[:, 1]).max())
        self.z0 = float(min(k0 for k0, _ in slabs))
        self.z1 = float(max(k1 for _, k1 in slabs))
        # trimesh's prism has its corners on the circle of radius r: its sides are r cos(pi/n)
        # from the axis, at least the turned radius
        self.r = rho / math.cos(math.pi / PRISM_SIDES) * (1 + 1e-9)
        prism = trimesh.creation.cylinder(radius=self.r, height=self.z1 - self.z0, sections=PRISM_SIDES)
        prism.apply_translation([0.0, 0.0, 0.5 * (self.z0 + self.z1)])
        self.body = Body(name=f"{shaft.name}#slab", mesh=prism)

    def gap(self, partner: Body, M: np.ndarray, q: Queries, t: float, need: float | None = None) -> float:
        """Lower bound (mm) of the true partner's distance from the prism: the distance of the
        partner's mesh (placed by ``M``, partner frame -> shaft frame) from it less the mesh
        tolerance ``t``; 0 when a partner vertex lies inside it (fcl gives surface distances:
        with no vertex inside, a partner triangle inside the prism would cross its surface).
        ``need``: the caller only asks whether the bound exceeds it, so the axial bound of the
        prism and the partner (:func:`~cadgen.validation.axial.pair_bound`, no BVH: a partner
        around the shaft's axis, a housing or the ring gear) less t is returned when it does."""
        pv = np.asarray(partner.mesh.vertices) @ M[:3, :3].T + M[:3, 3]
        # inside the prism's circumscribed circle (a little more than the prism): counted inside
        inner = (np.hypot(pv[:, 0], pv[:, 1]) <= self.r) & (pv[:, 2] >= self.z0) & (pv[:, 2] <= self.z1)
        if inner.any():
            return 0.0
        if need is not None:
            b = pair_bound(self.body, partner, M) - t
            if b > need:
                return b
        oa, ob = q.obj(self.body, 0), q.obj(partner, 1)
        oa.place(np.eye(4))
        ob.place(M)
        return q.distance(oa, ob) - t


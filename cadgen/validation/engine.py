"""Generic assembled-motion check: meshes + per-pose rigid transforms + pair lists -> report.

This module knows no linkages. It sees rigid bodies (a triangle mesh in the body's own frame),
one 4x4 homogeneous transform per body per sampled pose (body frame -> world), and a list of
body pairs to check. It returns, per pair and pose, the intersection volume (interference)
and the least distance (clearance), with pass/fail verdicts, worst poses and failing bands;
and it measures the free rotation of one body about an axis until it touches another
(rotational backlash of a gear mesh).

Units: lengths in mm, volumes in mm^3, angles in rad unless a name ends in ``_deg``
(pose labels, usually the crank angle, are only labels: nothing is computed from them).

How it stays fast (see ARCHITECTURE.md, "Mesh checks"):

* every collision structure is built ONCE per body (:class:`Body`): an fcl BVH, a manifold3d
  ``Manifold``, a bounding sphere and the convex-hull vertices; later only transforms move;
* before any mesh query, a lower bound of the distance of every pair at ALL poses is computed
  at once with numpy from the bounding spheres and the world axis-aligned boxes of the convex
  hulls (for planar layers, the box gap along z is the layer gap). Where it is positive the
  pair cannot touch: the volume is exactly 0 and no mesh query runs;
* where contact cannot be excluded, one exact fcl query settles contact: ``distance`` is 0
  exactly when the surfaces meet (about 0.05 ms then, and the distance is needed anyway when
  they do not), or ``collide`` first with ``collide_first=True``. Only on contact does
  manifold3d compute the intersection volume (5-10 ms). fcl only tests surfaces, so a body
  entirely inside another is caught by a winding-number test of one vertex (run only where
  the world boxes nest);
* fcl ``distance`` runs only where it can bind: where the lower bound is at most
  ``threshold + uncertainty + distance_margin`` (margin 0 by default). Elsewhere the lower
  bound is reported and flagged as such (``distance_exact`` is False);
* a relative pose of a pair that repeats (to 1e-7: a pin fixed in its link, bodies at rest
  relative to each other) is measured once.

Tessellation. A clearance read on meshes is good to about twice the mesh tolerance ``t``
(each of the two surfaces may sit up to ``t`` from the true one, inward on convex faces and
outward on concave ones): ``distance_uncertainty = 2 t``. The verdicts are conservative:

* clearance passes at a pose only if ``distance - 2 t >= min_clearance`` (so a design must
  keep its clearance with a margin of ``2 t``; a reading within the uncertainty fails);
* interference passes at a pose only if ``volume <= max_interference_volume + t**3``
  (``t**3`` is the numerical zero of a volume read on a mesh of tolerance ``t``: touching
  faces can leave slivers of that size); an unmeasurable volume (a mesh that is not
  watertight) fails.

Bands of failing poses are runs of consecutive pose *indices*; a run that wraps from the last
pose to the first of a full turn is reported as two bands.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Iterator, Literal, Mapping, Sequence

import numpy as np

try:  # soft optional dependencies: fail with a message saying what to install
    import fcl
    import manifold3d
    import trimesh
except ImportError as exc:  # pragma: no cover - exercised only in a broken environment
    raise ImportError(
        "cadgen.validation.engine needs trimesh, manifold3d and python-fcl: "
        "pip install trimesh manifold3d python-fcl (they are in cadgen's pyproject.toml)"
    ) from exc

__all__ = [
    "Body",
    "Pair",
    "Check",
    "PairReport",
    "MotionReport",
    "Backlash",
    "check_motion",
    "check_motion_plain",
    "rotational_backlash",
    "circumferential_backlash",
    "watertight",
    "trimesh_to_manifold",
    "manifold_to_trimesh",
]

PairKind = Literal["free", "joint", "gear"]
_KINDS = ("free", "joint", "gear")
_RIGID_TOL = 1e-6  # |R^T R - I| and |det R - 1| above this: not a rigid transform
#: relative poses of a pair equal to this quantum (rotation entries; translations in mm) are
#: one pose: measured once (a pin fixed in its link, bodies at rest, a repeating motion)
_DEDUP_QUANTUM = 1e-7


# --------------------------------------------------------------------------------------------
# conversions
# --------------------------------------------------------------------------------------------
def trimesh_to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    """A manifold3d ``Manifold`` of a trimesh (vertices as float32, faces as uint32).

    The result's ``status()`` is not ``NoError`` when the mesh is not a closed 2-manifold.
    """
    return manifold3d.Manifold(
        manifold3d.Mesh(
            vert_properties=np.ascontiguousarray(mesh.vertices, dtype=np.float32),
            tri_verts=np.ascontiguousarray(mesh.faces, dtype=np.uint32),
        )
    )


def manifold_to_trimesh(m: manifold3d.Manifold) -> trimesh.Trimesh:
    """A trimesh of a manifold3d ``Manifold``; ``process=False`` keeps it watertight."""
    mm = m.to_mesh()
    return trimesh.Trimesh(
        vertices=np.asarray(mm.vert_properties, dtype=np.float64)[:, :3],
        faces=np.asarray(mm.tri_verts, dtype=np.int64),
        process=False,
    )


def _bvh(mesh: trimesh.Trimesh) -> fcl.BVHModel:
    model = fcl.BVHModel()
    verts = np.ascontiguousarray(mesh.vertices, dtype=np.float64)
    faces = np.ascontiguousarray(mesh.faces, dtype=np.int64)
    model.beginModel(len(verts), len(faces))
    model.addSubModel(verts, faces)
    model.endModel()
    return model


def _fcl_transform(T: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def _rigid_inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms, shape (..., 4, 4)."""
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    out = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, t)
    out[..., 3, 3] = 1.0
    return out


# --------------------------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Body:
    """A rigid part: a triangle mesh in the body's own frame (mm).

    ``layer_z`` is the z band (mm, body frame) the layout gives the part; when given it must
    contain the mesh (a part sticking out of its layer is a layout error, raised here). The
    pruning itself always uses the mesh's own extent, so a loose band costs nothing.

    The collision structures (fcl BVH, manifold3d Manifold, bounding sphere, convex-hull
    vertices) are built once, here, and shared by every check.
    """

    name: str
    mesh: trimesh.Trimesh
    layer_z: tuple[float, float] | None = None

    _bvh: fcl.BVHModel = field(init=False, repr=False, compare=False)
    _manifold: manifold3d.Manifold | None = field(init=False, repr=False, compare=False)
    #: bounding-sphere centre (3,) and radius, body frame (mm)
    _centre: np.ndarray = field(init=False, repr=False, compare=False)
    _radius: float = field(init=False, repr=False, compare=False)
    #: convex-hull vertices (k, 3), body frame: exact world AABBs under any rigid transform
    _hull: np.ndarray = field(init=False, repr=False, compare=False)
    #: triangle corners (F, 3, 3), body frame, for winding-number containment tests
    _tri: np.ndarray = field(init=False, repr=False, compare=False)
    _watertight: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError("Body.name must be a non-empty string")
        mesh = self.mesh
        if not isinstance(mesh, trimesh.Trimesh):
            raise ValueError(f"body {self.name!r}: mesh must be a trimesh.Trimesh")
        if len(mesh.faces) == 0 or len(mesh.vertices) < 4:
            raise ValueError(f"body {self.name!r}: mesh is empty")
        verts = np.asarray(mesh.vertices, dtype=np.float64)
        if not np.all(np.isfinite(verts)):
            raise ValueError(f"body {self.name!r}: mesh has non-finite vertices")
        zlo, zhi = float(verts[:, 2].min()), float(verts[:, 2].max())
        if self.layer_z is not None:
            lo, hi = (float(v) for v in self.layer_z)
            if not lo <= hi:
                raise ValueError(f"body {self.name!r}: layer_z {self.layer_z} is not (low, high)")
            slack = 1e-6 * max(1.0, float(np.ptp(verts)))
            if zlo < lo - slack or zhi > hi + slack:
                raise ValueError(
                    f"body {self.name!r}: mesh spans z [{zlo:g}, {zhi:g}] mm, outside its "
                    f"layer_z [{lo:g}, {hi:g}] mm"
                )
            object.__setattr__(self, "layer_z", (lo, hi))
        lo3, hi3 = verts.min(axis=0), verts.max(axis=0)
        centre = 0.5 * (lo3 + hi3)
        radius = float(np.sqrt(((verts - centre) ** 2).sum(axis=1).max()))
        try:
            hull = np.asarray(mesh.convex_hull.vertices, dtype=np.float64)
        except Exception:  # flat or degenerate point set: all vertices still bound it
            hull = verts
        man = trimesh_to_manifold(mesh)
        ok = man.status() == manifold3d.Error.NoError and not man.is_empty()
        object.__setattr__(self, "_bvh", _bvh(mesh))
        object.__setattr__(self, "_manifold", man if ok else None)
        object.__setattr__(self, "_centre", centre)
        object.__setattr__(self, "_radius", radius)
        object.__setattr__(self, "_hull", hull)
        object.__setattr__(self, "_tri", verts[np.asarray(mesh.faces)])
        object.__setattr__(self, "_watertight", bool(ok and mesh.is_watertight))

    @property
    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """(centre (3,), radius) of a sphere containing the mesh, body frame, mm."""
        return self._centre.copy(), self._radius

    def winding_number(self, points: np.ndarray) -> np.ndarray:
        """Generalised winding number of the mesh at ``points`` (m, 3) in the body frame.

        About 1 inside a closed outward-oriented mesh and 0 outside. Shape (m,).
        """
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        out = np.empty(len(p))
        for i, q in enumerate(p):
            d = self._tri - q  # (F, 3, 3)
            a, b, c = d[:, 0], d[:, 1], d[:, 2]
            la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
            num = np.einsum("ij,ij->i", a, np.cross(b, c))
            den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc
                   + np.einsum("ij,ij->i", a, c) * lb + np.einsum("ij,ij->i", b, c) * la)
            out[i] = np.arctan2(num, den).sum() / (2.0 * math.pi)
        return out

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "triangles": int(len(self.mesh.faces)),
            "layer_z": None if self.layer_z is None else list(self.layer_z),
            "watertight": self._watertight,
            "bounding_radius": self._radius,
        }


@dataclass(frozen=True, kw_only=True)
class Pair:
    """Two bodies to check against each other.

    * ``"free"``: not joined by design; must keep ``min_clearance`` (mm, required) at every pose;
    * ``"joint"``: a pin in its bore, modelled with its real clearance in the meshes; checked for
      interference like any pair, its least distance is reported as the radial clearance and
      checked against ``min_clearance`` when given;
    * ``"gear"``: a gear mesh; interference and least distance are reported, the distance is
      checked only when ``min_clearance`` is given (backlash: :func:`rotational_backlash`).

    Every pair is checked for interference: intersection volume <= ``max_interference_volume``
    (mm^3).
    """

    a: str
    b: str
    kind: PairKind
    min_clearance: float | None = None
    max_interference_volume: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"pair ({self.a}, {self.b}): kind {self.kind!r} not one of {_KINDS}")
        if self.a == self.b:
            raise ValueError(f"pair ({self.a}, {self.b}): a body cannot be paired with itself")
        if self.kind == "free" and self.min_clearance is None:
            raise ValueError(f"pair ({self.a}, {self.b}): a 'free' pair needs min_clearance (mm)")
        if self.min_clearance is not None and not (
            math.isfinite(self.min_clearance) and self.min_clearance >= 0
        ):
            raise ValueError(f"pair ({self.a}, {self.b}): min_clearance must be >= 0 mm")
        if not (math.isfinite(self.max_interference_volume) and self.max_interference_volume >= 0):
            raise ValueError(f"pair ({self.a}, {self.b}): max_interference_volume must be >= 0")

    @property
    def label(self) -> str:
        return f"{self.a}|{self.b}"


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------
def _jf(x: float) -> float | None:
    """A JSON-able float: nan and infinities become None."""
    x = float(x)
    return x if math.isfinite(x) else None


def _bands(fail: np.ndarray, poses_deg: np.ndarray) -> tuple[tuple[float, float], ...]:
    """Contiguous runs of True in ``fail`` as (first, last) pose labels."""
    if not fail.any():
        return ()
    idx = np.flatnonzero(fail)
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    return tuple((float(poses_deg[s]), float(poses_deg[e])) for s, e in zip(starts, ends))


@dataclass(frozen=True, kw_only=True)
class Check:
    """One verdict of one pair over all poses.

    ``name`` is ``"interference_volume"`` (value mm^3, passes if ``value <= threshold``),
    ``"clearance"`` or ``"radial_clearance"`` (value mm, passes if
    ``value - uncertainty >= threshold``). ``worst_*`` is the pose with the largest volume or
    the least distance; ``worst_exact`` is False when the worst distance is only a lower bound
    (all poses were farther than the query horizon). ``fail_bands`` lists (first, last) pose
    labels (deg) of the runs of failing poses.
    """

    name: str
    threshold: float | None
    uncertainty: float
    passed: bool
    worst_index: int
    worst_pose_deg: float
    worst_value: float
    worst_exact: bool
    n_fail: int
    fail_bands: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "threshold": None if self.threshold is None else float(self.threshold),
            "uncertainty": float(self.uncertainty),
            "passed": bool(self.passed),
            "worst_index": int(self.worst_index),
            "worst_pose_deg": float(self.worst_pose_deg),
            "worst_value": _jf(self.worst_value),
            "worst_exact": bool(self.worst_exact),
            "n_fail": int(self.n_fail),
            "fail_bands": [list(b) for b in self.fail_bands],
        }


@dataclass(frozen=True, kw_only=True)
class PairReport:
    """Per-pose results of one pair; arrays have shape (n_poses,).

    ``volume``: intersection volume (mm^3); 0 where the cheap bounds exclude contact, nan where
    it cannot be measured (a body's mesh is not watertight). ``distance``: least distance (mm),
    0 where the bodies touch or overlap; exact where ``distance_exact``, else a lower bound
    (bounding spheres / world boxes). ``contact``: fcl found touching or overlapping surfaces,
    or one body lies inside the other. ``checks``: the interference check, then the clearance
    check when one applies.
    """

    pair: Pair
    volume: np.ndarray
    distance: np.ndarray
    distance_exact: np.ndarray
    contact: np.ndarray
    checks: tuple[Check, ...]

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def interference(self) -> Check:
        return self.checks[0]

    @property
    def clearance(self) -> Check | None:
        return self.checks[1] if len(self.checks) > 1 else None

    @property
    def min_distance(self) -> float:
        return float(np.min(self.distance))

    @property
    def min_distance_exact(self) -> bool:
        return bool(self.distance_exact[int(np.argmin(self.distance))])

    def to_dict(self, *, per_pose: bool = True) -> dict:
        i = int(np.argmin(self.distance))
        d = {
            "a": self.pair.a,
            "b": self.pair.b,
            "kind": self.pair.kind,
            "passed": self.passed,
            "max_volume": _jf(np.max(self.volume)) if not np.isnan(self.volume).any() else None,
            "min_distance": _jf(self.distance[i]),
            "min_distance_exact": bool(self.distance_exact[i]),
            "min_distance_index": i,
            "checks": [c.to_dict() for c in self.checks],
        }
        if self.pair.kind == "joint":
            d["radial_clearance"] = d["min_distance"]
        if per_pose:
            d["volume"] = [_jf(v) for v in self.volume]
            d["distance"] = [_jf(v) for v in self.distance]
            d["distance_exact"] = [bool(v) for v in self.distance_exact]
        return d


@dataclass(frozen=True, kw_only=True)
class MotionReport:
    """Result of :func:`check_motion`: one :class:`PairReport` per pair, in input order.

    ``distance_uncertainty = 2 * mesh_tolerance`` (mm): a clearance read on meshes is good to
    about twice the mesh tolerance; the verdicts allow for it conservatively (module docstring).
    ``stats`` counts the mesh queries and the wall time (s).
    """

    poses_deg: np.ndarray
    pairs: tuple[PairReport, ...]
    mesh_tolerance: float
    distance_uncertainty: float
    volume_zero: float
    distance_margin: float
    method: str
    stats: Mapping[str, float]

    @property
    def passed(self) -> bool:
        return all(p.passed for p in self.pairs)

    def pair(self, a: str, b: str) -> PairReport:
        for p in self.pairs:
            if {p.pair.a, p.pair.b} == {a, b}:
                return p
        raise KeyError(f"no pair ({a}, {b}) in this report")

    def failures(self) -> list[tuple[str, str, Check]]:
        return [(p.pair.a, p.pair.b, c) for p in self.pairs for c in p.checks if not c.passed]

    def to_dict(self, *, per_pose: bool = True) -> dict:
        return {
            "passed": self.passed,
            "method": self.method,
            "n_poses": int(len(self.poses_deg)),
            "poses_deg": [float(x) for x in self.poses_deg] if per_pose else None,
            "mesh_tolerance": float(self.mesh_tolerance),
            "distance_uncertainty": float(self.distance_uncertainty),
            "volume_zero": float(self.volume_zero),
            "distance_margin": float(self.distance_margin),
            "note": (
                "A clearance read on meshes is good to about twice the mesh tolerance "
                f"(+/- {self.distance_uncertainty:g} mm here). Verdicts are conservative: "
                "clearance passes only if distance - uncertainty >= min_clearance; "
                "interference passes only if volume <= max_interference_volume + volume_zero. "
                "Distances flagged not exact are lower bounds from bounding spheres and boxes "
                "(for layered parts, the layer gap), used only where they clear the threshold."
            ),
            "stats": {k: float(v) for k, v in self.stats.items()},
            "pairs": [p.to_dict(per_pose=per_pose) for p in self.pairs],
        }


# --------------------------------------------------------------------------------------------
# validation and cheap bounds
# --------------------------------------------------------------------------------------------
def _validate(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    poses_deg: np.ndarray,
    mesh_tolerance: float,
) -> tuple[dict[str, Body], dict[str, np.ndarray], np.ndarray]:
    by_name: dict[str, Body] = {}
    for b in bodies:
        if not isinstance(b, Body):
            raise ValueError(f"bodies must be Body instances, got {type(b).__name__}")
        if b.name in by_name:
            raise ValueError(f"duplicate body name {b.name!r}")
        by_name[b.name] = b
    poses = np.asarray(poses_deg, dtype=np.float64)
    if poses.ndim != 1 or len(poses) == 0:
        raise ValueError(f"poses_deg must have shape (n,), n >= 1; got shape {poses.shape}")
    n = len(poses)
    if not (math.isfinite(mesh_tolerance) and mesh_tolerance >= 0):
        raise ValueError(f"mesh_tolerance must be a finite length >= 0 mm, got {mesh_tolerance}")
    used = sorted({p.a for p in pairs} | {p.b for p in pairs})
    Ts: dict[str, np.ndarray] = {}
    for name in used:
        if name not in by_name:
            raise ValueError(f"pair names body {name!r}, which is not among the bodies")
        if name not in transforms:
            raise ValueError(f"no transforms for body {name!r}")
        T = np.asarray(transforms[name], dtype=np.float64)
        if T.shape != (n, 4, 4):
            raise ValueError(
                f"transforms[{name!r}] must have shape ({n}, 4, 4) (one per pose), got {T.shape}"
            )
        if not np.all(np.isfinite(T)):
            bad = np.flatnonzero(~np.isfinite(T).all(axis=(1, 2)))
            raise ValueError(f"transforms[{name!r}] is not finite at pose indices {bad[:10].tolist()}")
        R = T[:, :3, :3]
        orth = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max(axis=(1, 2))
        det = np.linalg.det(R)
        last = np.abs(T[:, 3] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=1)
        bad = np.flatnonzero((orth > _RIGID_TOL) | (np.abs(det - 1) > _RIGID_TOL) | (last > 0))
        if len(bad):
            raise ValueError(
                f"transforms[{name!r}] is not a rigid transform at pose indices {bad[:10].tolist()}"
            )
        Ts[name] = T
    seen = set()
    for p in pairs:
        key = frozenset((p.a, p.b))
        if key in seen:
            raise ValueError(f"pair ({p.a}, {p.b}) is listed twice")
        seen.add(key)
    return by_name, Ts, poses


@dataclass(frozen=True)
class _Placed:
    centre: np.ndarray  # (n, 3) world bounding-sphere centres
    lo: np.ndarray  # (n, 3) world AABB of the mesh
    hi: np.ndarray  # (n, 3)


def _place(body: Body, T: np.ndarray) -> _Placed:
    """World bounding sphere and exact world AABB of the mesh at every pose (vectorised)."""
    R, t = T[:, :3, :3], T[:, :3, 3]
    centre = np.einsum("nij,j->ni", R, body._centre) + t
    lo = np.empty_like(t)
    hi = np.empty_like(t)
    for ax in range(3):  # one axis at a time: (n, k) floats, not (n, 3, k)
        proj = R[:, ax, :] @ body._hull.T
        lo[:, ax] = proj.min(axis=1)
        hi[:, ax] = proj.max(axis=1)
    return _Placed(centre, lo + t, hi + t)


def _lower_bounds(pa: _Placed, ra: float, pb: _Placed, rb: float) -> dict[str, np.ndarray]:
    """Distance lower bounds over all poses, each (n,): sphere gap, box gap, z (layer) gap."""
    sphere = np.linalg.norm(pa.centre - pb.centre, axis=1) - ra - rb
    sep = np.maximum(pb.lo - pa.hi, pa.lo - pb.hi)  # (n, 3) per-axis box separation
    box = np.linalg.norm(np.maximum(sep, 0.0), axis=1)
    a_in_b = np.all((pa.lo >= pb.lo) & (pa.hi <= pb.hi), axis=1)
    b_in_a = np.all((pb.lo >= pa.lo) & (pb.hi <= pa.hi), axis=1)
    return {"sphere": sphere, "box": box, "z": sep[:, 2], "lb": np.maximum(sphere, box),
            "a_in_b": a_in_b, "b_in_a": b_in_a}


# --------------------------------------------------------------------------------------------
# verdicts (shared by the pruned and the plain method)
# --------------------------------------------------------------------------------------------
def _pair_report(
    pair: Pair,
    poses: np.ndarray,
    volume: np.ndarray,
    distance: np.ndarray,
    exact: np.ndarray,
    contact: np.ndarray,
    u: float,
    vol_zero: float,
) -> PairReport:
    vol_for_worst = np.where(np.isnan(volume), np.inf, volume)
    iw = int(np.argmax(vol_for_worst))
    vfail = np.isnan(volume) | (volume > pair.max_interference_volume + vol_zero)
    checks = [
        Check(
            name="interference_volume",
            threshold=pair.max_interference_volume,
            uncertainty=vol_zero,
            passed=not vfail.any(),
            worst_index=iw,
            worst_pose_deg=float(poses[iw]),
            worst_value=float(volume[iw]),
            worst_exact=True,
            n_fail=int(vfail.sum()),
            fail_bands=_bands(vfail, poses),
        )
    ]
    idist = int(np.argmin(distance))
    if pair.min_clearance is not None or pair.kind == "joint":
        thr = pair.min_clearance
        dfail = (distance - u < thr) if thr is not None else np.zeros(len(poses), bool)
        checks.append(
            Check(
                name="radial_clearance" if pair.kind == "joint" else "clearance",
                threshold=thr,
                uncertainty=u,
                passed=not dfail.any(),
                worst_index=idist,
                worst_pose_deg=float(poses[idist]),
                worst_value=float(distance[idist]),
                worst_exact=bool(exact[idist]),
                n_fail=int(dfail.sum()),
                fail_bands=_bands(dfail, poses),
            )
        )
    for arr in (volume, distance, exact, contact):
        arr.setflags(write=False)
    return PairReport(pair=pair, volume=volume, distance=distance, distance_exact=exact,
                      contact=contact, checks=tuple(checks))


class _Queries:
    """Per-call fcl objects (the BVHs are shared) and query counters."""

    def __init__(self) -> None:
        self.objs: dict[tuple[str, int], fcl.CollisionObject] = {}
        self.n = {"collide": 0, "distance": 0, "intersection": 0, "winding": 0}
        self.t = {"collide": 0.0, "distance": 0.0, "intersection": 0.0, "winding": 0.0}

    def obj(self, body: Body, slot: int) -> fcl.CollisionObject:
        key = (body.name, slot)
        o = self.objs.get(key)
        if o is None:
            o = self.objs[key] = fcl.CollisionObject(body._bvh, fcl.Transform())
        return o

    def collide(self, oa, ob) -> bool:
        t0 = time.perf_counter()
        hit = fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
        self.t["collide"] += time.perf_counter() - t0
        self.n["collide"] += 1
        return hit

    def distance(self, oa, ob) -> float:
        t0 = time.perf_counter()
        d = fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())
        self.t["distance"] += time.perf_counter() - t0
        self.n["distance"] += 1
        return max(float(d), 0.0)

    def volume(self, a: Body, b: Body, M: np.ndarray) -> float:
        if a._manifold is None or b._manifold is None:
            return math.nan
        t0 = time.perf_counter()
        v = (a._manifold ^ b._manifold.transform(M[:3, :4])).volume()
        self.t["intersection"] += time.perf_counter() - t0
        self.n["intersection"] += 1
        return float(v)

    def inside(self, outer: Body, inner: Body, M_inner_in_outer: np.ndarray) -> bool:
        t0 = time.perf_counter()
        p = M_inner_in_outer[:3, :3] @ inner.mesh.vertices[0] + M_inner_in_outer[:3, 3]
        w = float(outer.winding_number(p[None])[0])
        self.t["winding"] += time.perf_counter() - t0
        self.n["winding"] += 1
        return abs(w) > 0.5

    def stats(self, wall: float) -> dict[str, float]:
        out = {f"n_{k}": float(v) for k, v in self.n.items()}
        out.update({f"t_{k}_s": v for k, v in self.t.items()})
        out["wall_s"] = wall
        return out


# --------------------------------------------------------------------------------------------
# the checks
# --------------------------------------------------------------------------------------------
def check_motion(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    *,
    poses_deg: np.ndarray,
    mesh_tolerance: float,
    distance_margin: float = 0.0,
    collide_first: bool = False,
) -> MotionReport:
    """Interference and clearance of every pair at every pose, with pruning.

    ``transforms[name]`` has shape (n_poses, 4, 4): body frame -> world, rigid, mm.
    ``poses_deg`` (n_poses,) labels the poses (usually the crank angle) in the report.
    ``mesh_tolerance`` (mm) is the largest distance of a mesh from its true surface.
    ``distance_margin`` (mm): exact distances are computed wherever the cheap lower bound is
    at most ``threshold + 2*mesh_tolerance + distance_margin`` (threshold 0 for pairs without
    a clearance requirement); elsewhere the lower bound is reported.

    Where contact cannot be excluded, the first exact test is fcl ``distance`` (0 exactly when
    the surfaces meet, about 0.05 ms then); ``collide_first=True`` runs fcl ``collide`` before
    it instead (about 0.3 ms, wasted wherever the bodies turn out apart, e.g. every pin in its
    bore at every pose). Either way manifold3d computes a volume only where fcl found contact
    or a nesting test found one body inside the other.

    Only bodies named in ``pairs`` need transforms. Raises ValueError on bad input.
    """
    t_start = time.perf_counter()
    by_name, Ts, poses = _validate(bodies, transforms, pairs, poses_deg, mesh_tolerance)
    if not (math.isfinite(distance_margin) and distance_margin >= 0):
        raise ValueError("distance_margin must be >= 0 mm")
    u = 2.0 * mesh_tolerance
    vol_zero = mesh_tolerance ** 3
    n = len(poses)
    placed = {name: _place(by_name[name], T) for name, T in Ts.items()}
    inv = {name: _rigid_inverse(T) for name, T in Ts.items()}
    q = _Queries()
    pruned = {"pairposes": 0, "by_layer": 0, "by_sphere_or_box": 0, "lower_bound_only": 0,
              "repeated_relative_pose": 0}
    reports = []
    for pair in pairs:
        A, B = by_name[pair.a], by_name[pair.b]
        lb = _lower_bounds(placed[pair.a], A._radius, placed[pair.b], B._radius)
        horizon = (pair.min_clearance or 0.0) + u + distance_margin
        volume = np.zeros(n)
        distance = lb["lb"].copy()
        exact = np.zeros(n, dtype=bool)
        contact = np.zeros(n, dtype=bool)
        maybe = lb["lb"] <= 0.0  # contact cannot be excluded
        near = (~maybe) & (lb["lb"] <= horizon)  # disjoint, but the distance can bind
        pruned["pairposes"] += n
        pruned["by_layer"] += int(np.count_nonzero(lb["z"] > 0))
        pruned["by_sphere_or_box"] += int(np.count_nonzero(~maybe))
        pruned["lower_bound_only"] += int(np.count_nonzero(~maybe & ~near))
        idx = np.flatnonzero(maybe | near)
        if len(idx):
            M_all = np.einsum("nij,njk->nik", inv[pair.a][idx], Ts[pair.b][idx])  # b in a's frame
            oa, ob = q.obj(A, 0), q.obj(B, 1)
            done: dict[bytes, int] = {}  # relative pose -> pose index already measured
            keys = np.round(M_all[:, :3, :4] / _DEDUP_QUANTUM).astype(np.int64)
            for i, M, key in zip(idx, M_all, keys):
                k = key.tobytes()
                j = done.get(k)
                if j is not None:  # same relative pose (to 1e-7): same geometry, same answer
                    volume[i], distance[i] = volume[j], distance[j]
                    exact[i], contact[i] = exact[j], contact[j]
                    pruned["repeated_relative_pose"] += 1
                    continue
                done[k] = i
                ob.setTransform(_fcl_transform(M))
                if maybe[i] and collide_first:
                    hit = q.collide(oa, ob)
                    d = 0.0 if hit else q.distance(oa, ob)
                else:
                    # fcl distance is 0 exactly when the surfaces meet: the same exact test as
                    # collide, and as cheap when they do (0.05 ms); when they do not, the
                    # distance is needed anyway, so a collide first would be wasted
                    d = q.distance(oa, ob)
                    hit = d <= 0.0
                if maybe[i] and not hit and lb["b_in_a"][i]:
                    hit = q.inside(A, B, M)
                if maybe[i] and not hit and lb["a_in_b"][i]:
                    hit = q.inside(B, A, _rigid_inverse(M))
                exact[i] = True
                if hit:
                    volume[i] = q.volume(A, B, M)
                    distance[i] = 0.0
                    contact[i] = True
                else:
                    distance[i] = d
        reports.append(_pair_report(pair, poses, volume, distance, exact, contact, u, vol_zero))
    stats = q.stats(time.perf_counter() - t_start)
    stats.update({f"pruned_{k}" if k != "pairposes" else "pair_poses": float(v)
                  for k, v in pruned.items()})
    return MotionReport(poses_deg=poses, pairs=tuple(reports), mesh_tolerance=float(mesh_tolerance),
                        distance_uncertainty=u, volume_zero=vol_zero,
                        distance_margin=float(distance_margin), method="pruned", stats=stats)


def check_motion_plain(
    bodies: Sequence[Body],
    transforms: Mapping[str, np.ndarray],
    pairs: Sequence[Pair],
    *,
    poses_deg: np.ndarray,
    mesh_tolerance: float,
    distances: bool = True,
) -> MotionReport:
    """Reference method without pruning: manifold3d intersection of every pair at every pose
    and, when ``distances``, fcl distance at every pose (0 where the volume is positive).

    Same inputs, units and verdict rules as :func:`check_motion`; all distances are exact.
    With ``distances=False`` the distance columns are nan-free zeros flagged not exact and the
    clearance verdicts are meaningless: that mode only times the plain interference method.
    """
    t_start = time.perf_counter()
    by_name, Ts, poses = _validate(bodies, transforms, pairs, poses_deg, mesh_tolerance)
    u = 2.0 * mesh_tolerance
    vol_zero = mesh_tolerance ** 3
    n = len(poses)
    q = _Queries()
    reports = []
    for pair in pairs:
        A, B = by_name[pair.a], by_name[pair.b]
        volume = np.zeros(n)
        distance = np.zeros(n)
        exact = np.full(n, distances)
        contact = np.zeros(n, dtype=bool)
        ma, mb = A._manifold, B._manifold
        oa, ob = q.obj(A, 0), q.obj(B, 1)
        for i in range(n):
            Ta, Tb = Ts[pair.a][i], Ts[pair.b][i]
            if ma is None or mb is None:
                volume[i] = math.nan
            else:
                t0 = time.perf_counter()
                volume[i] = (ma.transform(Ta[:3, :4]) ^ mb.transform(Tb[:3, :4])).volume()
                q.t["intersection"] += time.perf_counter() - t0
                q.n["intersection"] += 1
            if distances:
                if volume[i] > 0:
                    distance[i] = 0.0
                    contact[i] = True
                else:
                    oa.setTransform(_fcl_transform(Ta))
                    ob.setTransform(_fcl_transform(Tb))
                    distance[i] = q.distance(oa, ob)
                    contact[i] = distance[i] == 0.0
        reports.append(_pair_report(pair, poses, volume, distance, exact, contact, u, vol_zero))
    return MotionReport(poses_deg=poses, pairs=tuple(reports), mesh_tolerance=float(mesh_tolerance),
                        distance_uncertainty=u, volume_zero=vol_zero, distance_margin=math.inf,
                        method="plain", stats=q.stats(time.perf_counter() - t_start))


# --------------------------------------------------------------------------------------------
# watertightness
# --------------------------------------------------------------------------------------------
def watertight(bodies: Sequence[Body]) -> dict[str, bool]:
    """name -> True when the mesh is a closed, consistently oriented 2-manifold (trimesh) that
    manifold3d accepts (so its volumes can be measured)."""
    return {b.name: b._watertight for b in bodies}


# --------------------------------------------------------------------------------------------
# backlash
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Backlash:
    """Free rotation (rad) of body b about its axis, each way from its placed pose, until it
    first touches body a. Unpacks as ``ccw, cw = result``.

    ``ccw_rad`` is the rotation in the positive sense about ``axis_dir`` (right-hand rule),
    ``cw_rad`` in the negative sense, both given as positive numbers.
    ``interfering``: the bodies already touch at the nominal pose; both values are then
    ``-inf`` (so any minimum-backlash test fails). ``inf`` means no contact within
    ``max_angle_rad`` that way (the bodies do not engage). Each finite value is bracketed to
    ``tol_rad`` and is the largest sampled angle found free (a lower bound within tol).
    A mesh reading: its tessellation uncertainty is about ``2 * mesh_tolerance / r`` rad at a
    contact radius r.
    """

    ccw_rad: float
    cw_rad: float
    interfering: bool
    tol_rad: float
    n_collide: int
    n_distance: int

    def __iter__(self) -> Iterator[float]:
        return iter((self.ccw_rad, self.cw_rad))

    @property
    def total_rad(self) -> float:
        return self.ccw_rad + self.cw_rad

    def to_dict(self) -> dict:
        return {"ccw_rad": _jf(self.ccw_rad), "cw_rad": _jf(self.cw_rad),
                "interfering": self.interfering, "tol_rad": self.tol_rad,
                "n_collide": self.n_collide, "n_distance": self.n_distance}


def _axis_rotation(point: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    k = axis
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = point - R @ point
    return T


def rotational_backlash(
    gear_a: Body,
    T_a: np.ndarray,
    gear_b: Body,
    T_b: np.ndarray,
    axis_point: np.ndarray,
    axis_dir: np.ndarray,
    *,
    max_angle_rad: float,
    tol_rad: float,
    max_step_rad: float | None = None,
) -> Backlash:
    """Free rotation of ``gear_b`` about its own axis, each way, until it touches ``gear_a``.

    ``T_a``, ``T_b`` (4, 4): body -> world. ``axis_point`` (3,) mm and ``axis_dir`` (3,) give
    b's rotation axis in world coordinates. The bracketing scan is conservative advancement:
    from a free angle with least distance d, no point of b moves more than ``r_max * step``
    (r_max: b's farthest vertex from the axis), so a step of ``d / r_max`` cannot reach
    contact and no tooth can be jumped over, whatever the tooth-angle scale; steps are capped
    by ``max_step_rad`` (default ``max_angle_rad / 16``). When the step falls below ``tol_rad``
    the contact is bracketed with fcl collide and bisected to ``tol_rad``.
    Returns a :class:`Backlash`; ``ccw, cw = rotational_backlash(...)`` works.
    """
    T_a = np.asarray(T_a, dtype=np.float64)
    T_b = np.asarray(T_b, dtype=np.float64)
    p = np.asarray(axis_point, dtype=np.float64).reshape(3)
    k = np.asarray(axis_dir, dtype=np.float64).reshape(3)
    if T_a.shape != (4, 4) or T_b.shape != (4, 4):
        raise ValueError("T_a and T_b must have shape (4, 4)")
    if not np.linalg.norm(k) > 0:
        raise ValueError("axis_dir must be a non-zero vector")
    if not (max_angle_rad > 0 and tol_rad > 0):
        raise ValueError("max_angle_rad and tol_rad must be > 0")
    k = k / np.linalg.norm(k)
    cap = max_step_rad if max_step_rad is not None else max_angle_rad / 16
    oa = fcl.CollisionObject(gear_a._bvh, _fcl_transform(T_a))
    ob = fcl.CollisionObject(gear_b._bvh, fcl.Transform())
    counts = {"c": 0, "d": 0}
    wv = np.asarray(gear_b.mesh.vertices) @ T_b[:3, :3].T + T_b[:3, 3] - p
    r_max = float(np.linalg.norm(wv - np.outer(wv @ k, k), axis=1).max())
    r_max = max(r_max, 1e-12)

    def place(theta: float) -> None:
        ob.setTransform(_fcl_transform(_axis_rotation(p, k, theta) @ T_b))

    def hits(theta: float) -> bool:
        place(theta)
        counts["c"] += 1
        return fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0

    def dist(theta: float) -> float:
        place(theta)
        counts["d"] += 1
        return max(float(fcl.distance(oa, ob, fcl.DistanceRequest(), fcl.DistanceResult())), 0.0)

    if hits(0.0):
        return Backlash(ccw_rad=-math.inf, cw_rad=-math.inf, interfering=True, tol_rad=tol_rad,
                        n_collide=counts["c"], n_distance=counts["d"])

    def one_way(sign: float) -> float:
        free = 0.0  # largest angle known free
        while True:
            d = dist(sign * free)
            step = min(d / r_max, cap)
            if step >= tol_rad:
                free = min(free + step, max_angle_rad)  # safe by the chord bound
                if free >= max_angle_rad:
                    return math.inf
                continue
            # close to contact: bracket with collide in steps of tol
            trial = free + tol_rad
            if trial > max_angle_rad:
                return math.inf
            if not hits(sign * trial):
                free = trial
                continue
            lo, hi = free, trial
            while hi - lo > tol_rad / 8:
                mid = 0.5 * (lo + hi)
                if hits(sign * mid):
                    hi = mid
                else:
                    lo = mid
            return lo

    ccw = one_way(+1.0)
    cw = one_way(-1.0)
    return Backlash(ccw_rad=ccw, cw_rad=cw, interfering=False, tol_rad=tol_rad,
                    n_collide=counts["c"], n_distance=counts["d"])


def circumferential_backlash(angle_rad: float | np.ndarray, pitch_radius: float) -> float | np.ndarray:
    """Circumferential backlash (mm, an arc on the pitch circle) of a free rotation (rad) of a
    gear of pitch radius ``pitch_radius`` (mm): ``angle * radius``."""
    if not pitch_radius > 0:
        raise ValueError("pitch_radius must be > 0 mm")
    return np.asarray(angle_rad, dtype=np.float64) * pitch_radius if np.ndim(angle_rad) else \
        float(angle_rad) * pitch_radius

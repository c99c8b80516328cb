"""Backlash of the validation engine: the free rotation of one body about an axis, each way,
until it touches another (:func:`rotational_backlash`, a gear mesh's rotational backlash), and
its arc on a pitch circle (:func:`circumferential_backlash`).

Part of the generic engine: it knows bodies and transforms (mm, rad), never a linkage or a
gear table. It may import numpy, python-fcl and the engine modules
:mod:`~cadgen.validation.bodies`, :mod:`~cadgen.validation.meshes` and
:mod:`~cadgen.validation.reports`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator

import fcl
import numpy as np

from .bodies import Body
from .meshes import bvh_of, fcl_transform
from .reports import json_float

__all__ = ["Backlash", "rotational_backlash", "circumferential_backlash", "Reach"]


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
        return {"ccw_rad": json_float(self.ccw_rad), "cw_rad": json_float(self.cw_rad),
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


def _in_frame(T: np.ndarray, point: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    Rt = np.asarray(T[:3, :3]).T
    return Rt @ (point - T[:3, 3]), Rt @ axis


def within(body: Body, points: np.ndarray, axes: np.ndarray, radius: float) -> np.ndarray:
    """Per triangle of ``body``: whether some vertex lies within ``radius`` plus the triangle's
    longest edge of one of the axis lines (``points``, unit ``axes``, (m, 3) each, body frame).
    Each vertex's least distance from the lines is taken once (numpy, no compiled code to load
    for a call made once per check)."""
    V = np.asarray(body.mesh.vertices, dtype=np.float64)
    F = np.asarray(body.mesh.faces)
    tri = body.triangles
    edge = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    near = np.full(len(V), np.inf)
    for p, k in zip(points, axes):
        t = V - p
        near = np.minimum(near, np.linalg.norm(t - np.outer(t @ k, k), axis=1))
    return near[F].min(axis=1) - edge <= radius


@dataclass(frozen=True)
class Reach:
    """The triangles of body ``name`` that come within ``radius`` (mm) of any of several axis
    lines (``points``, ``axes``: (m, 3) each, in the body's frame), as one fcl BVH, or None
    when that is nearly all of them (:meth:`of`). A dropped triangle lies wholly farther than
    ``radius`` from every axis (each of its points is within its longest edge of a vertex); the
    kept ones carry the body's own vertices in their own order, so a query against a body
    within r of one of the axes that finds a contact, or a distance below ``radius - r``, gets
    the very answer of the whole mesh. ``faces``: the kept triangles' rows of the body's faces
    (None with ``bvh``)."""

    name: str
    points: np.ndarray
    axes: np.ndarray
    radius: float
    bvh: object
    faces: np.ndarray | None = None

    @classmethod
    def of(cls, body: Body, T: np.ndarray, points: np.ndarray, axis: np.ndarray, radius: float) -> "Reach":
        """``T`` (m, 4, 4) places the body, ``points`` (m, 3) and the unit ``axis`` (3,) are in
        world coordinates: one axis per placement."""
        pb, kb = map(np.array, zip(*(_in_frame(Ti, pi, axis) for Ti, pi in zip(T, points))))
        keep = within(body, pb, kb, float(radius))
        bvh = faces = None
        if keep.sum() <= 0.8 * len(keep):
            faces = np.asarray(body.mesh.faces)[keep]
            used, local = np.unique(faces, return_inverse=True)
            bvh = bvh_of(np.asarray(body.mesh.vertices)[used], local.reshape(faces.shape))
        return cls(body.name, pb, kb, float(radius), bvh, faces)

    def covers(self, body: Body, T: np.ndarray, point: np.ndarray, axis: np.ndarray, radius: float) -> bool:
        """Whether it holds every triangle of ``body`` within ``radius`` of that axis (world)."""
        pb, kb = _in_frame(T, point, axis)
        return (body.name == self.name and radius <= self.radius
                and bool(np.any(np.all(self.points == pb, axis=1) & np.all(self.axes == kb, axis=1))))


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
    reach: Reach | None = None,
) -> Backlash:
    """Free rotation of ``gear_b`` about its own axis, each way, until it touches ``gear_a``.

    ``T_a``, ``T_b`` (4, 4): body -> world. ``axis_point`` (3,) mm and ``axis_dir`` (3,) give
    b's rotation axis in world coordinates. The bracketing scan is conservative advancement:
    from a free angle with least distance d, no point of b moves more than ``r_max * step``
    (r_max: b's farthest vertex from the axis), so a step of ``d / r_max`` cannot reach
    contact and no tooth can be jumped over, whatever the tooth-angle scale; steps are capped
    by ``max_step_rad`` (default ``max_angle_rad / 16``). When the step falls below ``tol_rad``
    the contact is bracketed with fcl collide and bisected to ``tol_rad``. Only a's triangles
    within reach of b are queried (:class:`Reach`; one built for several poses of a sweep may be
    passed as ``reach``, and is used where it covers this pose): the same answers, sooner.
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
    counts = {"c": 0, "d": 0}
    wv = np.asarray(gear_b.mesh.vertices) @ T_b[:3, :3].T + T_b[:3, 3] - p
    r_max = float(np.linalg.norm(wv - np.outer(wv @ k, k), axis=1).max())
    r_max = max(r_max, 1e-12)
    # b, turned about the axis, stays within r_max of it: a's triangles farther than
    # r_max + 2 r_max cap from the axis can neither touch it nor come nearer than 2 r_max cap,
    # and from r_max cap on a step is the full cap whatever the distance (the scan is unchanged)
    radius = r_max * (1 + 2 * cap)
    if reach is None or not reach.covers(gear_a, T_a, p, k, radius):
        reach = Reach.of(gear_a, T_a[None], p[None], k, radius)
    oa = fcl.CollisionObject(gear_a.bvh if reach.bvh is None else reach.bvh, fcl_transform(T_a))
    ob = fcl.CollisionObject(gear_b.bvh, fcl.Transform())

    def place(theta: float) -> None:
        ob.setTransform(fcl_transform(_axis_rotation(p, k, theta) @ T_b))

    def hits(theta: float) -> bool:
        place(theta)
        counts["c"] += 1
        return fcl.collide(oa, ob, fcl.CollisionRequest(), fcl.CollisionResult()) > 0

    def dist(theta: float) -> float:
        """The least distance: exact below 2 r_max cap, above it at least that (the same step)."""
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

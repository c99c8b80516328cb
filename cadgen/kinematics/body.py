"""Motion of a rigid moving plane (coupler, planet) over an array of input angles.

A plane's motion is held as a reference point p fixed in the plane (its position, velocity,
acceleration and jerk) plus the plane's angle, angular velocity, angular acceleration and its
derivative, all for an input (crank or carrier) turning at a constant 1 rad/s. Every
coupler-point quantity and every instantaneous invariant follows from these eight arrays, so
the four-bar and the Cardan pair share one implementation of :mod:`.invariants`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..planar import to_xy


@dataclass(frozen=True, kw_only=True)
class PointMotion:
    """Position (mm), velocity (mm/s), acceleration (mm/s^2), jerk (mm/s^3) of a plane point.

    All complex arrays of the input-angle shape; nan where the pose does not exist; None above
    the ``order`` asked of :meth:`BodyMotion.point_at`.
    """

    position: np.ndarray
    velocity: np.ndarray | None
    acceleration: np.ndarray | None = None
    jerk: np.ndarray | None = None

    @property
    def speed(self) -> np.ndarray:
        return np.abs(self.velocity)

    @property
    def curvature(self) -> np.ndarray:
        """Signed path curvature cross(v, a) / |v|^3 (1/mm); nan where v = 0."""
        v, a = self.velocity, self.acceleration
        sp = np.abs(v)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(sp > 0, (np.conj(v) * a).imag / sp**3, np.nan)

    @property
    def curvature_center(self) -> np.ndarray:
        """Centre of curvature X + i v |v|^2 / cross(v, a) (complex; nan where straight or at rest)."""
        v, a = self.velocity, self.acceleration
        c = (np.conj(v) * a).imag
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(c != 0, self.position + 1j * v * np.abs(v) ** 2 / c, np.nan + 0j)

    def to_dict(self) -> dict:
        return {
            "position": to_xy(self.position).tolist(),
            "velocity": to_xy(self.velocity).tolist(),
            "acceleration": to_xy(self.acceleration).tolist(),
            "jerk": to_xy(self.jerk).tolist(),
        }


@dataclass(frozen=True, kw_only=True)
class BodyMotion:
    """Rigid-plane motion for an input at 1 rad/s; arrays of the input-angle shape.

    ref, v_ref, a_ref, j_ref: complex (mm, mm/s, mm/s^2, mm/s^3) of the reference point.
    angle (rad), omega (rad/s), alpha (rad/s^2), alpha_dot (rad/s^3) of the plane.
    ok: bool mask where the pose exists and the derivatives are defined.
    """

    input_angle: np.ndarray
    ref: np.ndarray
    v_ref: np.ndarray
    a_ref: np.ndarray
    j_ref: np.ndarray
    angle: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    ok: np.ndarray

    def local_to_world(self, local) -> np.ndarray:
        """Plane-fixed offsets (complex, in the plane frame) -> world positions (complex)."""
        return self.ref + np.asarray(local, dtype=complex) * np.exp(1j * self.angle)

    def point_at(self, x, *, order: int = 3) -> PointMotion:
        """Motion of the plane point that is at world position x (complex, broadcast) now;
        derivatives up to ``order`` (0..3), the others None."""
        r = np.asarray(x, dtype=complex) - self.ref
        w, al, ald = self.omega, self.alpha, self.alpha_dot
        if order not in (0, 1, 2, 3):
            raise ValueError(f"order must be 0..3, got {order!r}")
        velocity = self.v_ref + 1j * w * r if order >= 1 else None
        acceleration = self.a_ref + (1j * al - w * w) * r if order >= 2 else None
        jerk = self.j_ref + (1j * (ald - w**3) - 3.0 * w * al) * r if order >= 3 else None
        return PointMotion(position=np.asarray(x, dtype=complex) + 0 * r, velocity=velocity,
                           acceleration=acceleration, jerk=jerk)

    def point(self, local, *, order: int = 3) -> PointMotion:
        """Motion of the plane point with the given plane-frame offset (complex) from ref."""
        return self.point_at(self.local_to_world(local), order=order)

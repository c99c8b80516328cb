"""Cardan gear pair: a planet of pitch radius r = R/2 rolling inside a fixed ring of radius R.

Carrier (crank) angle theta: planet centre A = r e^{i theta}; the planet turns by -theta.
A tracer (x, y) relative to A at theta = 0 sits at A + (x + i y) e^{-i theta}.
|(x, y)| = r: a straight diameter of the ring; else an ellipse, semi-axes r + e and |r - e|.
Carrier at a constant +1 rad/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..planar import to_xy
from .body import BodyMotion, PointMotion


@dataclass(frozen=True, kw_only=True)
class CardanMotion:
    """Carrier angles theta (n,), planet centre A, planet angle (-theta), tracer motion."""

    theta: np.ndarray
    A: np.ndarray
    planet_angle: np.ndarray
    planet: BodyMotion
    tracer: PointMotion
    ok: np.ndarray

    def point(self, xy) -> PointMotion:
        return self.planet.point(complex(xy[0], xy[1]))

    def to_dict(self) -> dict:
        return {"crank_deg": np.degrees(self.theta).tolist(), "A": to_xy(self.A).tolist(),
                "tracer": to_xy(self.tracer.position).tolist()}


@dataclass(frozen=True, kw_only=True)
class CardanPair:
    """ring_radius R (mm, pitch); tracer (x, y) from the planet centre at carrier angle 0 (mm)."""

    ring_radius: float
    tracer: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self):
        R = self.ring_radius
        if not (isinstance(R, (int, float)) and math.isfinite(R) and R > 0):
            raise ValueError(f"ring_radius: must be > 0, got {R!r}")
        object.__setattr__(self, "tracer", (float(self.tracer[0]), float(self.tracer[1])))

    @property
    def planet_radius(self) -> float:
        return self.ring_radius / 2.0

    @property
    def eccentricity(self) -> float:
        """e = |(x, y)|: the tracer's distance from the planet centre (mm)."""
        return math.hypot(*self.tracer)

    def ellipse(self) -> dict:
        """Analytic tracer path: semi-axes (r + e, |r - e|) and the major-axis direction (rad).

        The tracer point w = e e^{i phi} traces X = r e^{i t} + e e^{i(phi - t)}: writing
        t = s + phi / 2 gives X = e^{i phi/2} ((r + e) cos s + i (r - e) sin s), so the major
        axis lies at angle phi / 2.
        """
        r, e = self.planet_radius, self.eccentricity
        phi = math.atan2(self.tracer[1], self.tracer[0])
        return {"semi_major": r + e, "semi_minor": abs(r - e), "major_angle": phi / 2.0,
                "straight": math.isclose(e, r, rel_tol=0, abs_tol=1e-12 * self.ring_radius)}

    def plane_motion(self, theta, *, order: int = 3) -> BodyMotion:
        """The planet plane over carrier angles theta (rad) (exact at every order: ``order`` is
        accepted for symmetry with :meth:`FourBar.plane_motion`)."""
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        A = self.planet_radius * np.exp(1j * th)
        one = np.ones_like(th)
        return BodyMotion(
            input_angle=th, ref=A, v_ref=1j * A, a_ref=-A, j_ref=-1j * A,
            angle=-th, omega=-one, alpha=0 * one, alpha_dot=0 * one, ok=np.ones(th.shape, bool),
        )

    def motion(self, theta, tracer=None) -> CardanMotion:
        body = self.plane_motion(theta)
        th, A = body.input_angle, body.ref
        xy = self.tracer if tracer is None else tracer
        tr = body.point(complex(xy[0], xy[1]))
        return CardanMotion(theta=th, A=A, planet_angle=-th, planet=body, tracer=tr, ok=body.ok)

    def tracer_path(self, theta, tracer=None) -> np.ndarray:
        th = np.asarray(theta, dtype=float)
        xy = self.tracer if tracer is None else tracer
        return self.planet_radius * np.exp(1j * th) + complex(*xy) * np.exp(-1j * th)

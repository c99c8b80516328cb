"""The four-bar loop in closed form, broadcast over link lengths, branches and crank angles.

The one implementation of the loop solution that every caller shares: :class:`.FourBar`
(one linkage, many angles), synthesis (a population of linkages), sweeps (many designs) and
the tests of the numba kernel in :mod:`.fast`. Pure numpy; imports only the ground floor and
:mod:`.body`.

Conventions (docs/kinematics.md): A0 = 0, B0 = d on +x; a crank, b coupler, c walker,
d ground; sigma = +1 open, -1 crossed. The crank turns at a constant +1 rad/s. With
z2 = A, z3 = B - A, z4 = B - B0 the loop a e^{i t2} + b e^{i t3} - c e^{i t4} - d = 0 is
differentiated once, twice and three times; each derivative is the real 2x2 system
s3 z3 - s4 z4 = y, solved by Cramer's rule with determinant cross(z3, z4) = b c sin(mu),
singular exactly at toggles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..planar import circle_circle, cross
from ..tolerances import TOL
from .body import BodyMotion


def solve2(z3, z4, y):
    """Solve s3 z3 - s4 z4 = y for real s3, s4 (complex z3, z4, y, broadcast)."""
    den = cross(z3, z4)
    with np.errstate(invalid="ignore", divide="ignore"):
        return cross(y, z4) / den, cross(y, z3) / den


@dataclass(frozen=True, kw_only=True)
class LoopSolution:
    """The loop at every broadcast point; complex points, nan where unassembled.

    ok: the loop closes; regular: ok and not at a toggle. The rates (rad/s, rad/s^2, rad/s^3)
    are nan where not regular, and None above the requested ``order``.
    """

    theta: np.ndarray
    A: np.ndarray
    B: np.ndarray
    ok: np.ndarray
    regular: np.ndarray
    z3: np.ndarray
    z4: np.ndarray
    omega3: np.ndarray | None = None
    omega4: np.ndarray | None = None
    alpha3: np.ndarray | None = None
    alpha4: np.ndarray | None = None
    alpha3_dot: np.ndarray | None = None
    alpha4_dot: np.ndarray | None = None

    def coupler(self) -> BodyMotion:
        """The coupler plane (reference point A) as a :class:`BodyMotion`; rates not solved
        (below ``order``) are nan."""
        z2 = self.A

        def rate(x):
            return np.full(np.shape(z2), np.nan) if x is None else x
        return BodyMotion(
            input_angle=self.theta, ref=z2, v_ref=1j * z2, a_ref=-z2, j_ref=-1j * z2,
            angle=np.where(self.ok, np.angle(self.z3), np.nan), omega=rate(self.omega3),
            alpha=rate(self.alpha3), alpha_dot=rate(self.alpha3_dot), ok=self.regular,
        )


def solve_loop(a, b, c, d, theta, sigma, *, order: int = 3) -> LoopSolution:
    """Positions and, up to ``order`` (0..3), the coupler and walker rates of four-bars.

    a, b, c, d (mm), theta (rad) and sigma (+1 / -1) broadcast against each other, e.g.
    columns (P, 1) of P linkages against angles (N,) give (P, N) arrays.
    """
    if order not in (0, 1, 2, 3):
        raise ValueError(f"order must be 0..3, got {order!r}")
    th = np.asarray(theta, dtype=float)
    A = a * np.exp(1j * th)
    B, ok = circle_circle(A, b, d + 0j, c, sigma)
    z2, z3, z4 = A, B - A, B - d
    with np.errstate(invalid="ignore", divide="ignore"):
        sin_mu = cross(z3, z4) / (b * c)
        regular = ok & (np.abs(sin_mu) > TOL.toggle)
    th = np.broadcast_to(th, np.shape(A))
    rates: dict = {}
    if order >= 1:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # velocity: w3 z3 - w4 z4 = -z2
            w3, w4 = solve2(z3, z4, -z2)
            rates.update(omega3=w3, omega4=w4)
            if order >= 2:
                # acceleration: i(al3 z3 - al4 z4) = z2 + w3^2 z3 - w4^2 z4
                k = z2 + w3 * w3 * z3 - w4 * w4 * z4
                al3, al4 = solve2(z3, z4, -1j * k)
                rates.update(alpha3=al3, alpha4=al4)
            if order >= 3:
                # jerk: i(al3' z3 - al4' z4) = i z2 + (i w3^3 + 3 w3 al3) z3 - (i w4^3 + 3 w4 al4) z4
                k = 1j * z2 + (1j * w3**3 + 3 * w3 * al3) * z3 - (1j * w4**3 + 3 * w4 * al4) * z4
                ald3, ald4 = solve2(z3, z4, -1j * k)
                rates.update(alpha3_dot=ald3, alpha4_dot=ald4)
        rates = {k: np.where(regular, v, np.nan) for k, v in rates.items()}
    return LoopSolution(theta=th, A=A, B=B, ok=ok, regular=regular, z3=z3, z4=z4, **rates)


def cos_transmission(a, b, c, d, theta):
    """cos of the transmission angle mu by the cosine law, broadcast (mu depends on the crank
    angle only through cos theta)."""
    return (b * b + c * c - a * a - d * d + 2 * a * d * np.cos(theta)) / (2 * b * c)

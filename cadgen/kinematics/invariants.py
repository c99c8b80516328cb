"""Instantaneous kinematic geometry of a moving plane (vectorised over poses).

From a :class:`~cadgen.kinematics.body.BodyMotion` (reference point with v, a, j; plane angle
with omega, alpha, alpha_dot; input at 1 rad/s) this module computes, at every pose:

- the velocity pole P (zero velocity), the pole normal n (unit, from P to the inflection pole W)
  and the pole tangent t (n = i t);
- the inflection (turning) circle: through P, diameter vector a_P / omega^2, so W = P + a_P/omega^2
  and d_w = |a_P| / omega^2, where a_P is the acceleration of the plane point at P;
- the tangential circle: through P, diameter vector i a_P / alpha, d_t = |a_P| / |alpha|, its
  tangential pole T on t, and delta with tan(delta) = |alpha| / omega^2 (d_t / d_w = cot delta);
- the acceleration pole J = P + a_P / (omega^2 - i alpha);
- Euler-Savary (1/r - 1/r0 = 1/(d_w sin psi), psi from t, signed distances along the ray) and
  its inverse;
- the cubic of stationary curvature 1/r = 1/(M sin psi) + 1/(N cos psi) (circling points) with
  its conjugate curve of centring points, and Ball's point U (cubic x inflection circle, not P):
  tan psi_U = N (1/d_w - 1/M), r_U = d_w sin psi_U.

Degenerate poses get a named ``state`` (:class:`~cadgen.kinematics.states.PoseState`) and nan
fields (None in the analysis JSON), never garbage: UNASSEMBLED, TOGGLE (derivatives undefined),
TRANSLATION (omega = 0: P at infinity), INFLECTION_DEGENERATE (a_P = 0: the inflection circle
shrinks to P). Four-bar poses add the relative pole Q and the collineation axis PQ (see
:func:`fourbar_poles`); the analysis names POLE_AT_PIVOT_A0 / _B0 (P on a ground pivot: the
fields stay defined, that pivot's line is the pole tangent).

Imports numpy, the ground floor (planar, tolerances) and :mod:`.body`, :mod:`.states`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..planar import CNAN, dot, line_intersection, unit
from ..tolerances import TOL
from .body import BodyMotion
from .states import PoseState


@dataclass(frozen=True, kw_only=True)
class InstantGeometry:
    """Arrays of the pose shape (n,). Complex points in mm; nan where undefined at that pose."""

    body: BodyMotion
    state: np.ndarray          # object array of PoseState (a StrEnum: compares equal to its text)
    P: np.ndarray
    a_P: np.ndarray
    t: np.ndarray
    n: np.ndarray
    d_w: np.ndarray
    W: np.ndarray
    d_t: np.ndarray
    T: np.ndarray
    J: np.ndarray
    delta: np.ndarray
    inv_M: np.ndarray          # 1/M (1/mm); 0 where M is infinite
    inv_N: np.ndarray
    U: np.ndarray              # Ball's point

    @property
    def inflection_center(self) -> np.ndarray:
        return 0.5 * (self.P + self.W)

    @property
    def tangential_center(self) -> np.ndarray:
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.P + 0.5j * self.a_P / self.body.alpha

    @property
    def defined(self) -> np.ndarray:
        """Poses where the pole-based invariants exist (P finite, inflection circle proper)."""
        return np.isfinite(self.d_w)

    # ---------------------------------------------------------------- ray coordinates
    def polar(self, X):
        """(psi, r): angle of X - P from t (rad) and |X - P| (mm), per pose."""
        with np.errstate(invalid="ignore", divide="ignore"):
            z = (np.asarray(X, dtype=complex) - self.P) / self.t
        return np.angle(z), np.abs(z)

    def from_polar(self, psi, r):
        with np.errstate(invalid="ignore"):
            return self.P + self.t * np.asarray(r) * np.exp(1j * np.asarray(psi))

    # ---------------------------------------------------------------- Euler-Savary
    def curvature_center(self, X) -> np.ndarray:
        """Curvature centre X0 of the path of the plane point at X, by Euler-Savary (complex).

        nan where X lies on the inflection circle (straight path: X0 at infinity) or at P.
        """
        psi, r = self.polar(X)
        with np.errstate(invalid="ignore", divide="ignore"):
            inv_r0 = 1.0 / r - 1.0 / (self.d_w * np.sin(psi))
            r0 = 1.0 / inv_r0
            ok = np.isfinite(r0) & (np.abs(inv_r0) * np.abs(self.d_w) > 1e-12) & (r > 0)
        return np.where(ok, self.from_polar(psi, r0), CNAN)

    def point_for_center(self, X0) -> np.ndarray:
        """Inverse Euler-Savary: the plane point on the ray P->X0 whose curvature centre is X0."""
        psi, r0 = self.polar(X0)
        with np.errstate(invalid="ignore", divide="ignore"):
            inv_r = 1.0 / r0 + 1.0 / (self.d_w * np.sin(psi))
            r = 1.0 / inv_r
            ok = np.isfinite(r) & (np.abs(inv_r) > 0) & (r0 > 0)
        return np.where(ok, self.from_polar(psi, r), CNAN)

    def point_on_ray(self, psi, r0):
        """Inverse Euler-Savary on a ray: point distance r (signed) for centre distance r0."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return 1.0 / (1.0 / np.asarray(r0) + 1.0 / (self.d_w * np.sin(psi)))

    # ---------------------------------------------------------------- cubic of stationary curvature
    def circling_radius(self, psi):
        """r(psi) of the circling-point curve: 1/r = 1/(M sin psi) + 1/(N cos psi)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return 1.0 / (self.inv_M / np.sin(psi) + self.inv_N / np.cos(psi))

    def circling_points(self, i: int, num: int = 721) -> np.ndarray:
        """Points (complex, (k,)) of the circling-point curve at pose i (nan gaps at asymptotes)."""
        g = self[i]
        psi = np.linspace(-math.pi / 2, math.pi / 2, num)
        with np.errstate(invalid="ignore", divide="ignore"):
            r = 1.0 / (g.inv_M[0] / np.sin(psi) + g.inv_N[0] / np.cos(psi))
        pts = g.P[0] + g.t[0] * r * np.exp(1j * psi)
        return np.where(np.abs(r) < 1e3 * max(g.d_w[0], 1e-9), pts, CNAN)

    def centering_points(self, i: int, num: int = 721) -> np.ndarray:
        """The conjugate curve (centres of curvature of the circling points) at pose i."""
        g = self[i]
        psi = np.linspace(-math.pi / 2, math.pi / 2, num)
        with np.errstate(invalid="ignore", divide="ignore"):
            inv_r = g.inv_M[0] / np.sin(psi) + g.inv_N[0] / np.cos(psi)
            r0 = 1.0 / (inv_r - 1.0 / (g.d_w[0] * np.sin(psi)))
        pts = g.P[0] + g.t[0] * r0 * np.exp(1j * psi)
        return np.where(np.abs(r0) < 1e3 * max(g.d_w[0], 1e-9), pts, CNAN)

    def __getitem__(self, idx) -> "InstantGeometry":
        idx = np.atleast_1d(np.arange(len(self.P))[idx])
        body = BodyMotion(**{k: getattr(self.body, k)[idx] for k in BodyMotion.__dataclass_fields__})
        kw = {k: getattr(self, k)[idx] for k in self.__dataclass_fields__ if k != "body"}
        return InstantGeometry(body=body, **kw)


@dataclass(frozen=True)
class _Pole:
    """The velocity pole and the inflection circle's diameter vector at every pose, with the
    masks that name the degenerate poses (the first steps of :func:`instant_geometry`)."""

    reg: np.ndarray        # derivatives defined
    moving: np.ndarray     # reg and omega != 0
    proper: np.ndarray     # moving and d_w > 0
    wsafe: np.ndarray      # omega where moving, else 1
    P: np.ndarray
    a_P: np.ndarray
    diam: np.ndarray       # a_P / omega^2 (from P to the inflection pole W)
    d_w: np.ndarray        # |diam| where proper, else nan


def _pole(body: BodyMotion) -> _Pole:
    w, al = body.omega, body.alpha
    reg = body.ok & np.isfinite(w)
    scale = np.maximum(np.abs(body.v_ref), 1.0)
    moving = reg & (np.abs(w) > TOL.omega * scale)
    wsafe = np.where(moving, w, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        P = np.where(moving, body.ref + 1j * body.v_ref / wsafe, CNAN)
        a_P = body.a_ref + (1j * al - w * w) * (P - body.ref)
        diam = a_P / (wsafe * wsafe)
        d_w = np.abs(diam)
        proper = moving & (d_w > TOL.length)
        d_w = np.where(proper, d_w, np.nan)
    return _Pole(reg=reg, moving=moving, proper=proper, wsafe=wsafe, P=P, a_P=a_P, diam=diam,
                 d_w=d_w)


def inflection_diameter(body: BodyMotion) -> np.ndarray:
    """d_w (mm) at every pose of ``body``, nan where undefined: the ``d_w`` field of
    :func:`instant_geometry` alone (the turning-circle curve of a densely sampled interval)."""
    return _pole(body).d_w


def instant_geometry(body: BodyMotion) -> InstantGeometry:
    """All pole-based invariants of the moving plane at every pose of ``body``."""
    w, al = body.omega, body.alpha
    pole = _pole(body)
    reg, moving, proper = pole.reg, pole.moving, pole.proper
    P, a_P, diam, d_w = pole.P, pole.a_P, pole.diam, pole.d_w
    assembled = np.isfinite(body.ref)
    state = np.full(w.shape, PoseState.REGULAR, dtype=object)
    state[~assembled] = PoseState.UNASSEMBLED
    state[assembled & ~reg] = PoseState.TOGGLE
    state[reg & ~moving] = PoseState.TRANSLATION
    state[moving & ~proper] = PoseState.INFLECTION_DEGENERATE
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(proper, unit(diam), CNAN)
        t = -1j * n
        W = np.where(proper, P + diam, CNAN)
        alpha_ok = proper & (np.abs(al) > TOL.omega * w * w)
        d_t = np.where(alpha_ok, np.abs(a_P) / np.abs(np.where(alpha_ok, al, 1.0)), np.nan)
        tc = P + 0.5j * a_P / np.where(alpha_ok, al, 1.0)
        T = np.where(alpha_ok, P + 2.0 * dot(tc - P, t) * t, CNAN)
        J = np.where(proper, P + a_P / (w * w - 1j * al), CNAN)
        delta = np.where(proper, np.arctan2(np.abs(al), w * w), np.nan)

        # cubic of stationary curvature. On the ray X = P + rho e (e = t e^{i psi}) the
        # stationarity cross(v, j)|v|^2 - 3 cross(v, a)(v . a) is exactly c2 rho^2 + c3 rho^3
        # (the rho^4 terms cancel); with j_P = jt t + jn n the root gives
        # 1/rho = 1/(M sin psi) + 1/(N cos psi),
        # 1/M = (omega jt + 3 omega^2 |a_P|) / (3 |a_P|^2), 1/N = (omega jn - 3 alpha |a_P|) / (3 |a_P|^2).
        K = 1j * (body.alpha_dot - w**3) - 3.0 * w * al
        j_P = body.j_ref + K * (P - body.ref)
        aP = np.abs(a_P)
        jt, jn = dot(j_P, t), dot(j_P, n)
        inv_M = (w * jt + 3.0 * w * w * aP) / (3.0 * aP * aP)
        inv_N = (w * jn - 3.0 * al * aP) / (3.0 * aP * aP)
        inv_M = np.where(proper, inv_M, np.nan)
        inv_N = np.where(proper, inv_N, np.nan)
        psi_u = np.arctan2(1.0 / d_w - inv_M, inv_N)
        r_u = d_w * np.sin(psi_u)
        U = np.where(proper & (np.abs(r_u) > TOL.length), P + t * r_u * np.exp(1j * psi_u), CNAN)
    return InstantGeometry(body=body, state=state, P=P, a_P=a_P, t=t, n=n, d_w=d_w, W=W, d_t=d_t,
                           T=T, J=J, delta=delta, inv_M=inv_M, inv_N=inv_N, U=U)


def fourbar_poles(A, B, d: float):
    """Four-bar pole geometry from the joints: (P, Q) complex arrays.

    P = line(A0, A) x line(B0, B) (velocity pole), Q = line(A, B) x line(A0, B0) (relative pole);
    nan where the lines are parallel (P or Q at infinity).
    """
    B0 = complex(d, 0.0)
    P, _ = line_intersection(0j * A, A, B0 + 0j * B, B - B0)
    Q, _ = line_intersection(A, B - A, 0j * A, B0 + 0j * A)
    return P, Q


__all__ = ["InstantGeometry", "instant_geometry", "inflection_diameter", "fourbar_poles"]

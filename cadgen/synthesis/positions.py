"""Synthesis from infinitely close positions (paper, section 3): :func:`positions` and
:class:`PositionsResult`.

Two wanted coupler points with their path directions at the design pose fix the pole; each
fixed pivot lies on its path normal (a finite third position, a circular path's centre, or an
Euler-Savary curvature centre on the inflection circle's construction places it). World frame
mm, rad. May import :mod:`cadgen.kinematics` and the ground floor; no other method module, no
spec, no CAD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics.fourbar import FourBar
from ..kinematics.invariants import InstantGeometry


@dataclass(frozen=True, kw_only=True)
class PositionsResult:
    """Four-bar from infinitely close positions (paper, section 3).

    World frame (the spec's, mm): pole ``P`` of positions 1-2, pivots ``A0``, ``B0``, coupler
    joints ``JA``, ``JB`` and the wanted points ``X`` = (point a, point b) at the design pose;
    for three infinitely close positions also the inflection circle (``W``, ``d_w``).
    cadgen frame: z' = (z - A0) conj(``frame``), so A0' = 0 and B0' = (ground, 0).
    ``tracer_key`` 'a' or 'b': the wanted point written as the design's tracer (u, v).
    """

    P: complex
    A0: complex
    B0: complex
    JA: complex
    JB: complex
    X: tuple[complex, complex]
    W: complex | None
    d_w: float | None
    frame: complex
    crank: float
    coupler: float
    walker: float
    ground: float
    branch: int
    design_crank: float
    tracer: tuple[float, float]
    tracer_key: str
    crank3: float | None = None

    def to_frame(self, z):
        return (np.asarray(z, dtype=complex) - self.A0) * np.conj(self.frame)

    def to_world(self, z):
        return self.A0 + np.asarray(z, dtype=complex) * self.frame

    def fourbar(self):
        return FourBar(ground=self.ground, crank=self.crank, coupler=self.coupler,
                       walker=self.walker, branch=self.branch, tracer=self.tracer)

    def uv(self, z_world) -> tuple[float, float]:
        """Coupler-frame (u, v) of a world point at the design pose."""
        A, B = self.to_frame(self.JA), self.to_frame(self.JB)
        w = (self.to_frame(z_world) - A) / ((B - A) / abs(B - A))
        return float(w.real), float(w.imag)


def _pole_plane(P: complex, t: complex, d_w: float):
    """An InstantGeometry holding only the pole, pole tangent and d_w (what Euler-Savary needs)."""
    one = lambda z: np.array([z])  # noqa: E731
    nan = np.array([np.nan])
    cn = np.array([np.nan + 0j])
    return InstantGeometry(body=None, state=np.array(["regular"], dtype=object), P=one(P),
                           a_P=cn, t=one(t), n=one(1j * t), d_w=one(d_w), W=one(P + 1j * t * d_w),
                           d_t=nan, T=cn, J=cn, delta=nan, inv_M=nan, inv_N=nan, U=cn)


def _lines_meet(p1, d1, p2, d2):
    den = (np.conj(d1) * d2).imag
    if abs(den) <= 1e-12 * abs(d1) * abs(d2):
        return None
    s = (np.conj(p2 - p1) * d2).imag / den
    return p1 + s * d1


def positions(*, at, tangent, centre=(None, None), joint=(None, None), pivot=(None, None),
              third="infinitesimal", finite=None, tracer=None) -> PositionsResult:
    """Four-bar whose coupler points a, b pass through ``at`` (complex pair, mm) with the path
    directions ``tangent`` (rad pair) at the design pose.

    Positions 1-2 infinitely close: the pole P is where the path normals meet; each fixed pivot
    lies on its normal P-X.
    ``third='finite'``: position 3 of the two points, ``finite`` = (a3, b3); the pivot is where the
    normal meets the perpendicular bisector of X X3.
    ``third='infinitesimal'`` (three infinitely close positions): a circular path (``centre``
    given) has its pivot at the centre; a straight path (centre None) puts its point on the
    inflection circle, so its joint is another coupler point: ``joint`` (world point at the pose;
    pivot = its Euler-Savary curvature centre) or ``pivot`` (joint = the point on the ray P-pivot
    whose centre it is, inverse Euler-Savary). The inflection circle passes through P and the
    inflection points of rays P-a and P-b (1/r_i = 1/r - 1/r0 on each ray).
    Errors: ValueError("<key>: why"), key relative to [synthesis.positions].
    """
    X = (complex(at[0]), complex(at[1]))
    T = tuple(complex(math.cos(t), math.sin(t)) for t in tangent)
    keys = ("a", "b")
    if abs(X[0] - X[1]) <= 1e-9 * (1 + abs(X[0])):
        raise ValueError("point_b.at: coincides with point_a")
    P = _lines_meet(X[0], 1j * T[0], X[1], 1j * T[1])
    if P is None:
        raise ValueError("point_b.tangent_deg: the path normals of a and b are parallel: the "
                         "pole of positions 1-2 is at infinity (a translation), no fixed pivots")
    scale = abs(X[0] - X[1])
    for i in range(2):
        if abs(X[i] - P) <= 1e-9 * scale:
            raise ValueError(f"point_{keys[i]}.at: lies on the pole of positions 1-2 (both normals "
                             "meet there): its velocity would be zero")
    if abs(((X[1] - P) * np.conj(X[0] - P)).imag) <= 1e-9 * scale * scale:
        raise ValueError("point_b.at: a, b and the pole are collinear: the normals coincide")
    W = d_w = None
    if third == "finite":
        if finite is None:
            raise ValueError("finite: is required when third = 'finite'")
        X3 = (complex(finite[0]), complex(finite[1]))
        if abs(abs(X3[0] - X3[1]) - scale) > 1e-6 * scale:
            raise ValueError(f"finite.b: |a3 - b3| = {abs(X3[0] - X3[1]):.6g} mm differs from "
                             f"|a - b| = {scale:.6g} mm: position 3 is not a position of the "
                             "same rigid coupler")
        piv = []
        for i in range(2):
            if abs(X3[i] - X[i]) <= 1e-9 * scale:
                raise ValueError(f"finite.{keys[i]}: position 3 coincides with position 1-2")
            m = 0.5 * (X[i] + X3[i])
            q = _lines_meet(X[i], 1j * T[i], m, 1j * (X3[i] - X[i]))
            if q is None:
                raise ValueError(f"finite.{keys[i]}: position 3 lies on the tangent through "
                                 f"point_{keys[i]}: the pivot would be at infinity")
            piv.append(q)
        J = X
    else:
        ip = []
        for i in range(2):
            u = (X[i] - P) / abs(X[i] - P)
            r = abs(X[i] - P)
            if centre[i] is None:
                ip.append(X[i])
                continue
            r0 = ((complex(centre[i]) - P) * np.conj(u)).real
            if abs(r0 - r) <= 1e-9 * scale:
                raise ValueError(f"point_{keys[i]}.radius: the centre coincides with the point")
            inv = 1.0 / r - 1.0 / r0 if abs(r0) > 0 else math.inf
            if abs(inv) <= 1e-12 / scale:
                raise ValueError(f"point_{keys[i]}.radius: the inflection point of ray P-{keys[i]} "
                                 "is at infinity (the inflection circle degenerates)")
            ip.append(P + u / inv)
        # circle through P, ip[0], ip[1]
        z1, z2 = ip[0] - P, ip[1] - P
        den = 2 * (np.conj(z1) * z2).imag
        if abs(den) <= 1e-12 * abs(z1) * abs(z2):
            raise ValueError("point_b: the inflection points of both rays and the pole are "
                             "collinear: no inflection circle")
        cc = -1j * (abs(z1) ** 2 * z2 - abs(z2) ** 2 * z1) / den
        W = P + 2 * cc
        d_w = float(abs(2 * cc))
        n = 2 * cc / d_w
        g = _pole_plane(P, -1j * n, d_w)
        piv, J = [], []
        for i in range(2):
            if centre[i] is not None:
                if joint[i] is not None or pivot[i] is not None:
                    raise ValueError(f"point_{keys[i]}.joint: a circular path is its own joint "
                                     "(pivot at the centre); joint/pivot are for straight paths")
                piv.append(complex(centre[i]))
                J.append(X[i])
                continue
            if (joint[i] is None) == (pivot[i] is None):
                raise ValueError(f"point_{keys[i]}.joint: a straight path puts point {keys[i]} on "
                                 "the inflection circle (its pivot would be at infinity): give "
                                 "exactly one of joint or pivot ([x, y] mm) for the link that "
                                 "guides it")
            if joint[i] is not None:         # pivot = the joint's curvature centre
                jz = complex(joint[i])
                pz = found = complex(g.curvature_center(jz)[0])
                why = (f"point_{keys[i]}.joint: lies on the inflection circle or the pole: its "
                       "curvature centre is at infinity")
            else:                            # joint = the coupler point centred on the pivot
                pz = complex(pivot[i])
                jz = found = complex(g.point_for_center(pz)[0])
                why = (f"point_{keys[i]}.pivot: no coupler point on the ray from the pole has "
                       "its curvature centre there")
            if not (np.isfinite(found) and abs(found - P) < 1e6 * scale):
                raise ValueError(why)
            piv.append(pz)
            J.append(jz)
        J = tuple(J)
    A0, B0 = piv
    if abs(B0 - A0) <= 1e-9 * scale:
        raise ValueError("point_b: both fixed pivots coincide: no ground link")
    for i, (jz, pz) in enumerate(zip(J, piv)):
        if abs(jz - pz) <= 1e-9 * scale:
            raise ValueError(f"point_{keys[i]}: the joint coincides with its pivot (zero link)")
    if abs(J[0] - J[1]) <= 1e-9 * scale:
        raise ValueError("point_b.joint: both joints coincide (zero coupler)")
    frame = (B0 - A0) / abs(B0 - A0)
    to = lambda z: (z - A0) * np.conj(frame)  # noqa: E731
    Ja, Jb, B0f = to(J[0]), to(J[1]), to(B0)
    sigma = 1 if ((np.conj(B0f - Ja) * (Jb - Ja)).imag) > 0 else -1
    if tracer is None:
        tracer = "b" if centre[1] is None else ("a" if centre[0] is None else "b")
    Xt = to(X[0] if tracer == "a" else X[1])
    ew = (Jb - Ja) / abs(Jb - Ja)
    w = (Xt - Ja) / ew
    crank3 = None
    if third == "finite":
        crank3 = float(np.angle(to(X3[0])))
    return PositionsResult(P=complex(P), A0=complex(A0), B0=complex(B0), JA=complex(J[0]),
                           JB=complex(J[1]), X=X, W=None if W is None else complex(W), d_w=d_w,
                           frame=complex(frame), crank=float(abs(Ja)), coupler=float(abs(Jb - Ja)),
                           walker=float(abs(Jb - B0f)), ground=float(abs(B0 - A0)), branch=sigma,
                           design_crank=float(np.angle(Ja)), tracer=(float(w.real), float(w.imag)),
                           tracer_key=tracer, crank3=crank3)

"""Exact, vectorised kinematics of the planar four-bar (crank, coupler, walker, ground).

Conventions (docs/kinematics.md): A0 = 0, B0 = d (on +x); a = crank A0A, b = coupler AB,
c = walker B0B, d = ground. Branch sigma = sign(cross(B0 - A, B - A)) is given, never guessed:
:class:`~cadgen.kinematics.states.Branch` OPEN = +1, CROSSED = -1. The crank turns at a
constant +1 rad/s; angles in rad. Loop: a e^{i t2} + b e^{i t3} - c e^{i t4} - d = 0, solved by
:func:`.loop.solve_loop` (the one closed form). Imports numpy, the ground floor and the
sibling modules body, loop, states.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..planar import to_xy
from ..tolerances import TOL
from .body import BodyMotion, PointMotion
from .loop import solve_loop
from .states import Branch

TWO_PI = 2.0 * math.pi


def branch_sign(branch) -> int:
    """'open' / 'crossed' / +1 / -1 (or a :class:`Branch`) -> +1 / -1 (ValueError otherwise)."""
    return int(Branch.parse(branch))


@dataclass(frozen=True, kw_only=True)
class Event:
    """A named crank angle: 'toggle' (transmission angle 0/180: the crank cannot pass),
    'change_point' (all four joints collinear: the two branches meet), 'walker_limit'
    (crank and coupler collinear: the walker reverses; 'extended' or 'folded')."""

    kind: str
    crank: float
    detail: str = ""

    def to_dict(self) -> dict:
        return {"kind": self.kind, "crank_deg": math.degrees(self.crank), "detail": self.detail}


@dataclass(frozen=True, kw_only=True)
class Classification:
    """Barker classification. T1 = d + b - a - c, T2 = d + c - a - b, T3 = b + c - d - a."""

    signs: str
    name: str
    grashof: bool
    change_point: bool
    T: tuple[float, float, float]

    def to_dict(self) -> dict:
        return {"class": self.name, "barker": self.signs, "grashof": self.grashof,
                "change_point": self.change_point, "T": list(self.T)}


_BARKER = {
    "+++": "crank-rocker",
    "--+": "double-crank",
    "-+-": "double-rocker (Grashof)",
    "+--": "rocker-crank",
    "++-": "triple-rocker (longest ground)",
    "---": "triple-rocker (longest crank)",
    "+-+": "triple-rocker (longest coupler)",
    "-++": "triple-rocker (longest walker)",
}


@dataclass(frozen=True, kw_only=True)
class FourBarMotion:
    """Four-bar state over crank angles theta (shape (n,)); complex points, nan where unassembled.

    ok: the loop closes; regular: ok and not at a toggle (derivatives defined there).
    omega3/alpha3/alpha3_dot of the coupler, omega4/alpha4 of the walker (rad/s, rad/s^2, rad/s^3).
    """

    theta: np.ndarray
    ok: np.ndarray
    regular: np.ndarray
    A: np.ndarray
    B: np.ndarray
    theta3: np.ndarray
    theta4: np.ndarray
    omega3: np.ndarray
    omega4: np.ndarray
    alpha3: np.ndarray
    alpha4: np.ndarray
    alpha3_dot: np.ndarray
    alpha4_dot: np.ndarray
    transmission_angle: np.ndarray
    coupler: BodyMotion
    tracer: PointMotion

    def point(self, uv) -> PointMotion:
        """Motion of a coupler point given by (u, v) in the coupler frame (mm)."""
        u, v = uv
        return self.coupler.point(complex(u, v))

    def to_dict(self) -> dict:
        return {
            "crank_deg": np.degrees(self.theta).tolist(),
            "ok": self.ok.tolist(),
            "A": to_xy(self.A).tolist(),
            "B": to_xy(self.B).tolist(),
            "tracer": to_xy(self.tracer.position).tolist(),
        }


@dataclass(frozen=True, kw_only=True)
class FourBar:
    """A planar four-bar; lengths in mm, tracer (u, v) in the coupler frame (origin A, u along A->B)."""

    ground: float
    crank: float
    coupler: float
    walker: float
    branch: int = 1
    tracer: tuple[float, float] = (0.0, 0.0)
    _sigma: int = field(init=False, repr=False, compare=False, default=1)

    def __post_init__(self):
        for key in ("ground", "crank", "coupler", "walker"):
            val = getattr(self, key)
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise ValueError(f"{key}: must be > 0, got {val!r}")
        object.__setattr__(self, "_sigma", branch_sign(self.branch))
        object.__setattr__(self, "tracer", (float(self.tracer[0]), float(self.tracer[1])))

    @property
    def sigma(self) -> int:
        return self._sigma

    @property
    def branch_kind(self) -> Branch:
        """The branch as a :class:`Branch` (its ``label`` is "open" / "crossed")."""
        return Branch(self._sigma)

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        """(a, b, c, d) = (crank, coupler, walker, ground)."""
        return self.crank, self.coupler, self.walker, self.ground

    # ---------------------------------------------------------------- positions and motion
    def positions(self, theta):
        """A, B (complex arrays) and the assembly mask for crank angles theta (rad)."""
        a, b, c, d = self.lengths
        sol = solve_loop(a, b, c, d, theta, self.sigma, order=0)
        return sol.A, sol.B, sol.ok

    def motion(self, theta, tracer=None) -> FourBarMotion:
        """Positions, velocities, accelerations and jerks over crank angles theta (rad).

        Analytic (differentiated loop equations, :func:`.loop.solve_loop`), constant crank
        speed 1 rad/s; no loop per pose. tracer: optional (u, v) overriding the design tracer.
        """
        a, b, c, d = self.lengths
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        sol = solve_loop(a, b, c, d, th, self.sigma, order=3)
        ok = sol.ok
        with np.errstate(invalid="ignore"):
            cos_mu = (b * b + c * c - np.abs(sol.A - d) ** 2) / (2 * b * c)
        mu = np.arccos(np.clip(cos_mu, -1.0, 1.0))
        body = sol.coupler()
        uv = self.tracer if tracer is None else tracer
        tr = body.point(complex(uv[0], uv[1]))
        return FourBarMotion(
            theta=th, ok=ok, regular=sol.regular, A=sol.A, B=sol.B,
            theta3=np.where(ok, np.angle(sol.z3), np.nan),
            theta4=np.where(ok, np.angle(sol.z4), np.nan),
            omega3=sol.omega3, omega4=sol.omega4, alpha3=sol.alpha3, alpha4=sol.alpha4,
            alpha3_dot=sol.alpha3_dot, alpha4_dot=sol.alpha4_dot,
            transmission_angle=np.where(ok, mu, np.nan), coupler=body, tracer=tr,
        )

    def plane_motion(self, theta, *, order: int = 3) -> BodyMotion:
        """The coupler plane alone over crank angles theta (rad), rates up to ``order`` (0..3,
        nan above it): the cheap route when the joint angles, the transmission angle and the
        walker are not needed (the same numbers as ``motion(theta).coupler``)."""
        a, b, c, d = self.lengths
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        return solve_loop(a, b, c, d, th, self.sigma, order=order).coupler()

    def tracer_path(self, theta, tracer=None) -> np.ndarray:
        """Tracer positions only (complex), the cheap path for optimisers."""
        A, B, ok = self.positions(theta)
        uv = self.tracer if tracer is None else tracer
        e = (B - A) / self.coupler
        return A + complex(uv[0], uv[1]) * e

    # ---------------------------------------------------------------- classification
    def classification(self) -> Classification:
        a, b, c, d = self.lengths
        T = (d + b - a - c, d + c - a - b, b + c - d - a)
        scale = max(a, b, c, d)
        zero = [abs(t) <= TOL.relative * scale for t in T]
        signs = "".join("+" if t > 0 else "-" for t in T)
        s, l = min(a, b, c, d), max(a, b, c, d)
        pq = a + b + c + d - s - l
        change = any(zero)
        grashof = s + l <= pq + TOL.relative * scale
        name = "change-point" if change else _BARKER[signs]
        if change:
            signs = "".join("0" if z else ("+" if t > 0 else "-") for t, z in zip(T, zero))
        return Classification(signs=signs, name=name, grashof=grashof, change_point=change,
                              T=tuple(float(t) for t in T))

    def transmission_angle(self, theta) -> np.ndarray:
        """Transmission angle mu in [0, pi] (rad) from the cosine law; nan where unassembled."""
        a, b, c, d = self.lengths
        th = np.asarray(theta, dtype=float)
        cm = (b * b + c * c - a * a - d * d + 2 * a * d * np.cos(th)) / (2 * b * c)
        with np.errstate(invalid="ignore"):
            return np.where(np.abs(cm) <= 1 + TOL.relative, np.arccos(np.clip(cm, -1, 1)), np.nan)

    # ---------------------------------------------------------------- crank range and events
    def _cos_limits(self):
        """cos(theta) bounds of the assembled set: c_hi <= cos(theta) <= c_lo."""
        a, b, c, d = self.lengths
        c_lo = (a * a + d * d - (b - c) ** 2) / (2 * a * d)   # L >= |b - c|
        c_hi = (a * a + d * d - (b + c) ** 2) / (2 * a * d)   # L <= b + c
        return c_hi, c_lo

    def crank_ranges(self) -> list[tuple[float, float]]:
        """Crank intervals (start, end), rad, end > start, where the loop closes (either branch).

        [(0, 2 pi)] for a crank that turns fully; two mirror intervals or one interval for a
        rocking crank; [] if the linkage never assembles. The ends are toggles of the crank.
        """
        c_hi, c_lo = self._cos_limits()
        eps = TOL.relative
        if c_lo < -1 - eps or c_hi > 1 + eps or c_hi > c_lo + eps:
            return []
        p1 = 0.0 if c_lo >= 1 - eps else math.acos(c_lo)
        p2 = math.pi if c_hi <= -1 + eps else math.acos(c_hi)
        if p1 == 0.0 and p2 == math.pi:
            return [(0.0, TWO_PI)]
        if p1 == 0.0:
            return [(-p2, p2)]
        if p2 == math.pi:
            return [(p1, TWO_PI - p1)]
        return [(p1, p2), (-p2, -p1)]

    def events(self) -> list[Event]:
        """Toggle, change-point and walker-limit crank angles in [0, 2 pi) on this branch."""
        a, b, c, d = self.lengths
        out: list[Event] = []
        c_hi, c_lo = self._cos_limits()
        eps = 1e-12
        for cval, what in ((c_lo, "coupler and walker folded (|b - c|)"),
                           (c_hi, "coupler and walker extended (b + c)")):
            if abs(cval) > 1 + TOL.relative:
                continue
            if abs(abs(cval) - 1) <= TOL.relative:
                th = 0.0 if cval > 0 else math.pi
                out.append(Event(kind="change_point", crank=th,
                                 detail=f"all joints collinear, {what}"))
            else:
                th = math.acos(cval)
                out.append(Event(kind="toggle", crank=th, detail=what))
                out.append(Event(kind="toggle", crank=TWO_PI - th, detail=what))
        for ell, what in ((a + b, "extended"), (abs(b - a), "folded")):
            if ell <= eps:
                continue
            cb = (ell * ell + d * d - c * c) / (2 * ell * d)
            if abs(cb) > 1 + TOL.relative:
                continue
            beta = math.acos(max(-1.0, min(1.0, cb)))
            for bb in (beta, -beta):
                th = bb if (what == "extended" or a > b) else bb - math.pi
                A, B, ok = self.positions(np.array([th]))
                if ok[0] and abs(abs(B[0]) - ell) <= 1e-7 * max(a, b, c, d):
                    out.append(Event(kind="walker_limit", crank=th % TWO_PI, detail=what))
        uniq: dict[tuple[str, float], Event] = {}
        for ev in out:
            uniq.setdefault((ev.kind, round(ev.crank, 12)), ev)
        return sorted(uniq.values(), key=lambda e: e.crank)

    def events_in(self, start: float, end: float) -> list[Event]:
        """Events strictly inside the crank interval (start, end), rad, with their crank angles
        unwrapped into that interval."""
        res = []
        for ev in self.events():
            k0 = math.ceil((start - ev.crank) / TWO_PI)
            th = ev.crank + k0 * TWO_PI
            while th < end:
                if start + TOL.angle < th < end - TOL.angle:
                    res.append(Event(kind=ev.kind, crank=th, detail=ev.detail))
                th += TWO_PI
        return sorted(res, key=lambda e: e.crank)

    def unassembled_in(self, start: float, end: float) -> list[tuple[float, float]]:
        """Sub-intervals of [start, end] (rad) where the loop does not close."""
        ranges = self.crank_ranges()
        if ranges == [(0.0, TWO_PI)]:
            return []
        # assembled set as intervals unwrapped around [start, end]
        covered = []
        for lo, hi in ranges:
            k = math.floor((start - hi) / TWO_PI)
            while lo + k * TWO_PI < end:
                covered.append((lo + k * TWO_PI, hi + k * TWO_PI))
                k += 1
        covered.sort()
        gaps, cur = [], start
        for lo, hi in covered:
            if hi <= cur:
                continue
            if lo > cur + TOL.angle:
                gaps.append((cur, min(lo, end)))
            cur = max(cur, hi)
            if cur >= end:
                break
        if cur < end - TOL.angle:
            gaps.append((cur, end))
        return [(lo, hi) for lo, hi in gaps if hi - lo > TOL.angle]

    def check_interval(self, start: float, end: float) -> None:
        """ValueError (naming the crank angles, in degrees) if the interval leaves the assembled
        set or crosses a toggle or change point; a design's motion interval must not."""
        gaps = self.unassembled_in(start, end)
        if gaps:
            raise ValueError(self._assembly_text(gaps))
        for ev in self.events_in(start, end):
            if ev.kind in ("toggle", "change_point"):
                raise ValueError(f"the motion interval crosses a {ev.kind.replace('_', ' ')} at crank "
                                 f"{math.degrees(ev.crank):.3f} deg ({ev.detail})")

    def _assembly_text(self, gaps) -> str:
        """Every crank range of the interval where the loop does not close, every range where it
        does (the whole turn, [0, 360) deg), and which length is short: the diagonal A-B0 must
        lie within |coupler - walker| .. coupler + walker."""
        deg = math.degrees
        no = ", ".join(f"{deg(lo):.3f}..{deg(hi):.3f}" for lo, hi in gaps)
        parts = []
        for lo, hi in self.crank_ranges():          # in [0, 360), split where one crosses 0
            a, span = deg(lo) % 360.0, deg(hi - lo)
            parts += ([(a, a + span)] if a + span <= 360.0 + 1e-9 or span >= 360.0 - 1e-9
                      else [(a, 360.0), (0.0, a + span - 360.0)])
        yes = ("for " + ", ".join(f"{a:.3f}..{b:.3f}" for a, b in sorted(parts)) + " deg"
               if parts else "at no crank angle")
        b, c = self.coupler, self.walker
        s_max = s_min = None
        for lo, hi in gaps:
            th = np.linspace(lo, hi, 721)
            s = np.abs(self.crank * np.exp(1j * th) - self.ground)
            s_max = float(s.max()) if s_max is None else max(s_max, float(s.max()))
            s_min = float(s.min()) if s_min is None else min(s_min, float(s.min()))
        why = []
        if s_max > b + c:
            why.append(f"the diagonal A-B0 reaches {s_max:.4g} mm, more than coupler + walker "
                       f"{b + c:.4g} mm (coupler + walker short by {s_max - b - c:.4g} mm)")
        if s_min < abs(b - c):
            lng, sht = ("coupler", "walker") if b > c else ("walker", "coupler")
            why.append(f"the diagonal A-B0 falls to {s_min:.4g} mm, less than {lng} - {sht} "
                       f"{abs(b - c):.4g} mm ({sht} short by {abs(b - c) - s_min:.4g} mm)")
        return (f"the linkage cannot be assembled for crank {no} deg (it assembles {yes}); "
                + "; ".join(why))

    def limit_positions(self) -> dict | None:
        """Walker limit positions on this branch and the time ratio (crank CCW at constant speed).

        Returns {extended_deg, folded_deg, forward_deg, return_deg, time_ratio} or None when the
        walker has not two limit positions (the crank does not turn fully).
        """
        ev = {e.detail: e.crank for e in self.events() if e.kind == "walker_limit"}
        if "extended" not in ev or "folded" not in ev or self.crank_ranges() != [(0.0, TWO_PI)]:
            return None
        te, tf = ev["extended"], ev["folded"]
        fwd = (tf - te) % TWO_PI
        ret = TWO_PI - fwd
        return {"extended_deg": math.degrees(te), "folded_deg": math.degrees(tf),
                "forward_deg": math.degrees(fwd), "return_deg": math.degrees(ret),
                "time_ratio": max(fwd, ret) / min(fwd, ret)}

    def transmission_extrema(self, start: float, end: float) -> dict:
        """Exact min and max of the transmission angle over [start, end] (rad) and where.

        mu depends on theta only through cos(theta), so its extrema over an interval are at the
        ends or at theta = 0, pi (mod 2 pi) inside it.
        """
        cands = [start, end]
        for base in (0.0, math.pi):
            k = math.ceil((start - base) / TWO_PI)
            th = base + k * TWO_PI
            while th <= end:
                cands.append(th)
                th += TWO_PI
        cands = np.array(cands)
        mu = self.transmission_angle(cands)
        i_min, i_max = int(np.nanargmin(mu)), int(np.nanargmax(mu))
        return {"min": float(mu[i_min]), "min_at": float(cands[i_min]),
                "max": float(mu[i_max]), "max_at": float(cands[i_max])}

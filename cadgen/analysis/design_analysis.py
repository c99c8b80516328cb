"""`cadgen.analyze(design, at=[...], samples=N)`: the kinematic report of a design.

Pure numpy (no CAD import): positions and derivatives at chosen crank angles, the pole
geometry of the source paper at each, the path over the motion interval and its ISO
straightness, the four-bar's class, transmission angle, events and crank range, and the
turning-circle diameter against crank angle with its extrema. Results are the typed records of
:mod:`.results`. Imports the design schema, the kinematics and the ground floor.
"""
from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..design.schema import Design
from ..errors import DesignError
from ..kinematics.extrema import extrema
from ..kinematics.invariants import fourbar_poles, inflection_diameter, instant_geometry
from ..kinematics.states import PoseState
from ..kinematics.straightness import longest_interval_within, straightness, velocity_variation
from ..limits import MAX_SAMPLES
from ..planar import to_xy, unit
from .results import (AnalysisResult, Axis, CardanSummary, Circle, FourBarSummary, PoseRecord,
                      SampledPath, StraightnessSummary, TracerRecord, TurningCircle)

#: from this many path samples on, the minimum zone runs in a second thread (below it the
#: thread costs more than it saves)
PARALLEL_SAMPLES = 100_000

CNAN = complex(math.nan, math.nan)


def _motion(design: Design, theta: np.ndarray):
    mech = design.mechanism()
    return mech, mech.motion(theta)


def _circle(center, diameter) -> Circle | None:
    return Circle(center=complex(center), diameter=float(diameter)) if np.isfinite(diameter) else None


def pose_records(design: Design, at_deg) -> list[PoseRecord]:
    """Full pole geometry at each crank angle in ``at_deg`` (degrees)."""
    at_deg = [float(a) for a in at_deg]
    if not at_deg:
        return []
    th = np.radians(np.array(at_deg))
    mech, m = _motion(design, th)
    fourbar = design.kind == "fourbar"
    body = m.coupler if fourbar else m.planet
    g = instant_geometry(body)
    tr = m.tracer
    es_center = g.curvature_center(tr.position)
    kappa_all = tr.curvature
    cc_all = tr.curvature_center
    inflection_c, tangential_c = g.inflection_center, g.tangential_center
    if fourbar:
        _, Q = fourbar_poles(m.A, m.B, mech.ground)
        scale = max(mech.lengths)
        pivots = ((PoseState.POLE_AT_PIVOT_A0, 0j),
                  (PoseState.POLE_AT_PIVOT_B0, complex(mech.ground, 0)))
    out = []
    for i, deg in enumerate(at_deg):
        state = PoseState(g.state[i])
        P = complex(g.P[i])
        kw: dict = {}
        if fourbar:
            joints = {"A": complex(m.A[i]), "B": complex(m.B[i])}
            if state is PoseState.REGULAR:
                for name, piv in pivots:
                    if abs(g.P[i] - piv) <= 1e-9 * scale:
                        state = name
            q = complex(Q[i]) if np.isfinite(P) else CNAN
            axis = unit(q - P) if np.isfinite(q) else CNAN
            kw.update(transmission_angle_deg=float(np.degrees(m.transmission_angle[i])),
                      relative_pole=q,
                      collineation_axis=Axis(point=P, direction=complex(axis)) if np.isfinite(axis) else None)
        else:
            joints = {"A": complex(m.A[i]), "O": 0j}
            kw["planet_angle_deg"] = float(np.degrees(m.planet_angle[i]))
        kappa = kappa_all[i]
        tracer = TracerRecord(
            position=complex(tr.position[i]), velocity=complex(tr.velocity[i]),
            acceleration=complex(tr.acceleration[i]), jerk=complex(tr.jerk[i]),
            speed=float(abs(tr.velocity[i])), curvature=float(kappa),
            radius_of_curvature=float(1.0 / abs(kappa)) if np.isfinite(kappa) and kappa != 0 else math.nan,
            curvature_center=complex(cc_all[i]),
            curvature_center_euler_savary=complex(es_center[i]))
        out.append(PoseRecord(
            fourbar=fourbar, crank_deg=deg, state=state, joints=joints, tracer=tracer,
            omega=float(body.omega[i]), alpha=float(body.alpha[i]), velocity_pole=P,
            pole_tangent=complex(g.t[i]), pole_normal=complex(g.n[i]),
            inflection_circle=_circle(inflection_c[i], g.d_w[i]), inflection_pole=complex(g.W[i]),
            tangential_circle=_circle(tangential_c[i], g.d_t[i]), tangential_pole=complex(g.T[i]),
            acceleration_pole=complex(g.J[i]), delta_deg=float(np.degrees(g.delta[i])),
            stationary_curvature=((float(g.inv_M[i]), float(g.inv_N[i]))
                                  if np.isfinite(g.inv_M[i]) else None),
            ball_point=complex(g.U[i]), **kw))
    return out


def sample_interval(design: Design, samples: int) -> np.ndarray:
    mo = design.motion
    return np.linspace(mo.start, mo.end, samples)


def search_domain(design: Design) -> tuple[float, float, bool]:
    """Crank domain (rad) reachable on the design's branch from its motion interval: the full
    turn (periodic) when the crank turns and no change point lies on the way, else the crank
    range holding the interval, cut at change points. (start, end, periodic)."""
    mo = design.motion
    if design.kind != "fourbar":
        return mo.start, mo.start + 2 * math.pi, True
    fb = design.mechanism()
    ranges = fb.crank_ranges()
    cps = [e.crank for e in fb.events() if e.kind == "change_point"]
    if ranges == [(0.0, 2 * math.pi)] and not cps:
        return mo.start, mo.start + 2 * math.pi, True
    lo, hi = mo.start - 2 * math.pi, mo.end + 2 * math.pi
    for r0, r1 in ranges:
        k = math.floor((mo.start - r0) / (2 * math.pi))
        a, b = r0 + k * 2 * math.pi, r1 + k * 2 * math.pi
        if a - 1e-9 <= mo.start and mo.end <= b + 1e-9:
            lo, hi = a, b
    for c in cps:
        for k in range(-2, 3):
            x = c + 2 * math.pi * k
            if x <= mo.start + 1e-12:
                lo = max(lo, x)
            elif x >= mo.end - 1e-12:
                hi = min(hi, x)
    return lo, hi, False


def translation_poses(th: np.ndarray, omega: np.ndarray) -> tuple[float, ...]:
    """Crank angles (rad) inside the samples where the coupler's angular velocity changes sign
    (linear interpolation between the two samples): the coupler translates for an instant and
    its inflection circle degenerates to a line, d_w infinite."""
    w = np.asarray(omega, float)
    ok = np.isfinite(w[:-1]) & np.isfinite(w[1:])
    i = np.nonzero(ok & (np.sign(w[:-1]) * np.sign(w[1:]) < 0))[0]
    t = th[i] + (th[i + 1] - th[i]) * w[i] / (w[i] - w[i + 1])
    exact = np.nonzero(np.isfinite(w) & (w == 0))[0]
    return tuple(sorted(float(x) for x in np.r_[t, th[exact]]))


def longest_within(design: Design, tolerance: float, samples: int = 3600) -> dict:
    """The longest crank interval (over :func:`search_domain`) whose tracer path stays within a
    minimum-zone straightness of ``tolerance`` mm."""
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
        raise DesignError("--within", f"must be > 0 (mm), got {tolerance}")
    lo, hi, periodic = search_domain(design)
    th = np.linspace(lo, hi, samples, endpoint=not periodic)
    mech = design.mechanism()
    p = mech.tracer_path(th)
    ok = np.isfinite(p)
    th, p = th[ok], p[ok]
    iv = longest_interval_within(th, to_xy(p), float(tolerance), periodic=periodic)
    d = iv.to_dict()
    d.pop("zone", None)
    if periodic and iv.count >= len(th):       # the whole turn stays within the tolerance
        d.update(start_deg=math.degrees(lo), end_deg=math.degrees(lo) + 360.0, span_deg=360.0,
                 start=lo, end=lo + 2 * math.pi)
    d["domain_deg"] = [math.degrees(lo), math.degrees(hi)]
    d["samples"] = int(len(th))
    return d


def _summary(design: Design, mech) -> FourBarSummary | CardanSummary:
    if design.kind == "fourbar":
        mo = design.motion
        return FourBarSummary(
            classification=mech.classification(),
            transmission=mech.transmission_extrema(mo.start, mo.end),
            crank_ranges=tuple(mech.crank_ranges()), limit_positions=mech.limit_positions(),
            events=tuple(mech.events()), events_in_interval=tuple(mech.events_in(mo.start, mo.end)),
            ground=mech.ground, crank=mech.crank, coupler=mech.coupler, walker=mech.walker,
            branch=mech.branch_kind, tracer=mech.tracer)
    lk = design.linkage
    el = mech.ellipse()
    return CardanSummary(ring_teeth=lk.ring_teeth, planet_teeth=lk.planet_teeth, module=lk.module,
                         ring_pitch_radius=lk.ring_radius, planet_pitch_radius=lk.planet_radius,
                         semi_major=el["semi_major"], semi_minor=el["semi_minor"],
                         major_angle=el["major_angle"], straight=el["straight"])


def analyze(design: Design, at=(), samples: int | None = None,
            within: float | None = None) -> AnalysisResult:
    """Analyse a design; ``at`` crank angles in degrees; ``samples`` path points over the
    interval (also used for straightness; default the design's motion.samples); ``within``: a
    straightness tolerance (mm) for which the longest crank interval is reported."""
    if samples is not None and not (2 <= int(samples) <= MAX_SAMPLES):
        raise DesignError("--samples", f"must be in 2..{MAX_SAMPLES}, got {samples}")
    n = int(samples) if samples is not None else design.motion.samples
    th = sample_interval(design, n)
    mech = design.mechanism()
    body = mech.plane_motion(th, order=2)           # d_w needs the plane's rates up to alpha
    tracer = body.point(complex(*mech.tracer), order=1)
    xy = to_xy(tracer.position)
    # an interval may end on a toggle or change point, where velocities are undefined: the
    # velocity variation is taken over the poses where they exist
    speed = np.abs(tracer.velocity)
    finite = np.isfinite(speed)
    # the minimum zone (its convex hull) is the largest single cost of a dense sample; numpy
    # releases the GIL in its array operations, so a second thread overlaps it with the
    # turning-circle curve on the second core (the same computations either way)
    pool = ThreadPoolExecutor(1) if n >= PARALLEL_SAMPLES else None
    zone = pool.submit(straightness, th, xy, None) if pool else None
    vv = None
    if finite.sum() >= 2 and np.nanmean(speed) > 0:
        vv = velocity_variation(speed[finite])
    d_w = inflection_diameter(body)
    defined = np.isfinite(d_w).any()
    inf_at = translation_poses(th, body.omega)
    turning = TurningCircle(extrema=tuple(extrema(th, d_w)),
                            min=float(np.nanmin(d_w)) if defined else math.nan,
                            max=(math.inf if inf_at else float(np.nanmax(d_w)) if defined
                                 else math.nan), infinite_at=inf_at,
                            theta=None if samples is None else th,
                            d_w=None if samples is None else d_w)
    if pool:
        st = zone.result()
        pool.shutdown()
    else:
        st = straightness(th, xy, None)
    return AnalysisResult(
        name=design.name, kind=design.kind, summary=_summary(design, mech),
        poses=tuple(pose_records(design, at)),
        path=None if samples is None else SampledPath(theta=th, xy=xy),
        straightness=StraightnessSummary(
            interval_deg=(design.motion.start_deg, design.motion.end_deg), samples=n,
            zone_width=st.zone_width, stroke=st.stroke, velocity_variation=vv),
        turning_circle=turning,
        longest_within=None if within is None else longest_within(design, within))

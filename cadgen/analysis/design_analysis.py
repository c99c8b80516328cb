"""`cadgen.analyze(design, at=[...], samples=N)`: the kinematic report of a design.

Pure numpy (no CAD import): positions and derivatives at chosen crank angles, the pole
geometry of the source paper at each, the path over the motion interval and its ISO
straightness, the four-bar's class, transmission angle, events and crank range, and the
turning-circle diameter against crank angle with its extrema.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..design.schema import Design
from ..limits import MAX_SAMPLES
from ..errors import DesignError
from ..kinematics.invariants import extrema, fourbar_poles, instant_geometry, num, pt
from ..planar import to_xy, unit
from ..tolerances import TOL


@dataclass(frozen=True, kw_only=True)
class PoseReport:
    crank_deg: float
    data: dict

    def to_dict(self) -> dict:
        return dict(self.data)


@dataclass(frozen=True, kw_only=True)
class Analysis:
    name: str
    kind: str
    summary: dict
    poses: tuple[PoseReport, ...]
    path: dict | None
    straightness: dict
    turning_circle: dict
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = {"name": self.name, "kind": self.kind}
        d.update(self.summary)
        d["poses"] = [p.to_dict() for p in self.poses]
        if self.path is not None:
            d["path"] = self.path
        d["straightness"] = self.straightness
        d["turning_circle"] = self.turning_circle
        d.update(self.extra)
        return d


def _motion(design: Design, theta: np.ndarray):
    mech = design.mechanism()
    return mech, mech.motion(theta)


def pose_reports(design: Design, at_deg) -> list[PoseReport]:
    """Full pole geometry at each crank angle in ``at_deg`` (degrees)."""
    at_deg = [float(a) for a in at_deg]
    if not at_deg:
        return []
    th = np.radians(np.array(at_deg))
    mech, m = _motion(design, th)
    body = m.coupler if design.kind == "fourbar" else m.planet
    g = instant_geometry(body)
    tr = m.tracer
    out = []
    if design.kind == "fourbar":
        P4, Q = fourbar_poles(m.A, m.B, mech.ground)
        scale = max(mech.lengths)
    for i, deg in enumerate(at_deg):
        state = str(g.state[i])
        joints = {"A": pt(m.A[i])}
        rep: dict = {"crank_deg": deg}
        if design.kind == "fourbar":
            joints["B"] = pt(m.B[i])
            if state == "regular":
                for name, piv in (("A0", 0j), ("B0", complex(mech.ground, 0))):
                    if abs(g.P[i] - piv) <= 1e-9 * scale:
                        state = f"pole_at_pivot_{name}"
            rep["transmission_angle_deg"] = num(np.degrees(m.transmission_angle[i]))
        else:
            joints["O"] = [0.0, 0.0]
            rep["planet_angle_deg"] = num(np.degrees(m.planet_angle[i]))
        rep["joints"] = joints
        rep["state"] = state
        cc = tr.curvature_center[i]
        kappa = tr.curvature[i]
        rep["tracer"] = {
            "position": pt(tr.position[i]), "velocity": pt(tr.velocity[i]),
            "acceleration": pt(tr.acceleration[i]), "jerk": pt(tr.jerk[i]),
            "speed": num(abs(tr.velocity[i])),
            "curvature": num(kappa),
            "radius_of_curvature": num(1.0 / abs(kappa)) if np.isfinite(kappa) and kappa != 0 else None,
            "curvature_center": pt(cc),
            "curvature_center_euler_savary": pt(g.curvature_center(tr.position)[i]),
        }
        rep["omega"] = num(body.omega[i])
        rep["alpha"] = num(body.alpha[i])
        rep["velocity_pole"] = pt(g.P[i])
        if design.kind == "fourbar":
            q = Q[i] if np.isfinite(g.P[i]) else complex(np.nan, np.nan)
            rep["relative_pole"] = pt(q)
            axis = unit(q - g.P[i]) if np.isfinite(q) else complex(np.nan, np.nan)
            rep["collineation_axis"] = ({"point": pt(g.P[i]), "direction": pt(axis)}
                                        if np.isfinite(axis) else None)
        rep["pole_tangent"] = pt(g.t[i])
        rep["pole_normal"] = pt(g.n[i])
        rep["inflection_circle"] = ({"center": pt(g.inflection_center[i]), "diameter": num(g.d_w[i])}
                                    if np.isfinite(g.d_w[i]) else None)
        rep["inflection_pole"] = pt(g.W[i])
        rep["tangential_circle"] = ({"center": pt(g.tangential_center[i]), "diameter": num(g.d_t[i])}
                                    if np.isfinite(g.d_t[i]) else None)
        rep["tangential_pole"] = pt(g.T[i])
        rep["acceleration_pole"] = pt(g.J[i])
        rep["delta_deg"] = num(np.degrees(g.delta[i]))
        rep["stationary_curvature"] = ({"inv_M": num(g.inv_M[i]), "inv_N": num(g.inv_N[i])}
                                       if np.isfinite(g.inv_M[i]) else None)
        rep["ball_point"] = pt(g.U[i])
        if state in ("unassembled", "toggle", "translation", "inflection_degenerate"):
            for k in ("pole_tangent", "pole_normal", "inflection_pole", "ball_point",
                      "acceleration_pole", "tangential_pole"):
                rep.setdefault(k, None)
        out.append(PoseReport(crank_deg=deg, data=rep))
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


def longest_within(design: Design, tolerance: float, samples: int = 3600) -> dict:
    """The longest crank interval (over :func:`search_domain`) whose tracer path stays within a
    minimum-zone straightness of ``tolerance`` mm."""
    if not (isinstance(tolerance, (int, float)) and math.isfinite(tolerance) and tolerance > 0):
        raise DesignError("--within", f"must be > 0 (mm), got {tolerance}")
    from ..kinematics.straightness import longest_interval_within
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


def analyze(design: Design, at=(), samples: int | None = None, within: float | None = None) -> Analysis:
    """Analyse a design; ``at`` crank angles in degrees; ``samples`` path points over the
    interval (also used for straightness; default the design's motion.samples); ``within``: a
    straightness tolerance (mm) for which the longest crank interval is reported."""
    if samples is not None and not (2 <= int(samples) <= MAX_SAMPLES):
        raise DesignError("--samples", f"must be in 2..{MAX_SAMPLES}, got {samples}")
    n = int(samples) if samples is not None else design.motion.samples
    th = sample_interval(design, n)
    mech, m = _motion(design, th)
    body = m.coupler if design.kind == "fourbar" else m.planet
    xy = to_xy(m.tracer.position)
    from ..kinematics.straightness import straightness
    # an interval may end on a toggle or change point, where velocities are undefined: the
    # velocity variation is taken over the poses where they exist
    speed = np.abs(m.tracer.velocity)
    finite = np.isfinite(speed)
    st = straightness(th, xy, None)
    sdict = st.to_dict()
    if finite.sum() >= 2 and np.nanmean(speed) > 0:
        from ..kinematics.straightness import velocity_variation
        sdict["velocity_variation"] = velocity_variation(speed[finite])
    else:
        sdict["velocity_variation"] = None
    g = instant_geometry(body)
    ext = extrema(th, g.d_w)
    turning = {"extrema": [{"kind": e["kind"], "crank_deg": math.degrees(e["theta"]),
                            "d_w": e["value"]} for e in ext],
               "min": num(np.nanmin(g.d_w)) if np.isfinite(g.d_w).any() else None,
               "max": num(np.nanmax(g.d_w)) if np.isfinite(g.d_w).any() else None}
    summary: dict = {}
    extra: dict = {}
    if design.kind == "fourbar":
        cl = mech.classification()
        summary["classification"] = {"class": cl.name, "grashof": cl.grashof,
                                     "change_point": cl.change_point, "barker": cl.signs}
        te = mech.transmission_extrema(design.motion.start, design.motion.end)
        summary["transmission_angle_deg"] = {
            "min": math.degrees(te["min"]), "min_at_deg": math.degrees(te["min_at"]),
            "max": math.degrees(te["max"]), "max_at_deg": math.degrees(te["max_at"])}
        summary["crank_ranges_deg"] = [[math.degrees(a), math.degrees(b)] for a, b in mech.crank_ranges()]
        summary["limit_positions"] = mech.limit_positions()
        summary["events"] = [e.to_dict() for e in mech.events()]
        summary["events_in_interval"] = [e.to_dict() for e in mech.events_in(design.motion.start,
                                                                                 design.motion.end)]
        summary["lengths"] = {"ground": mech.ground, "crank": mech.crank, "coupler": mech.coupler,
                              "walker": mech.walker, "branch": design.linkage.branch,
                              "tracer": list(mech.tracer)}
    else:
        summary["gears"] = {"ring_teeth": design.linkage.ring_teeth,
                            "planet_teeth": design.linkage.planet_teeth,
                            "module": design.linkage.module,
                            "ring_pitch_radius": design.linkage.ring_radius,
                            "planet_pitch_radius": design.linkage.planet_radius}
        el = mech.ellipse()
        summary["ellipse"] = {"semi_major": el["semi_major"], "semi_minor": el["semi_minor"],
                              "major_angle_deg": math.degrees(el["major_angle"]),
                              "straight": el["straight"]}
    path = None
    if samples is not None:
        path = {"crank_deg": np.degrees(th).tolist(), "xy": xy.tolist()}
        turning["crank_deg"] = np.degrees(th).tolist()
        turning["d_w"] = [num(v) for v in g.d_w]
    poses = tuple(pose_reports(design, at))
    if within is not None:
        extra["longest_within"] = longest_within(design, within)
    return Analysis(name=design.name, kind=design.kind, summary=summary, poses=poses, path=path,
                    straightness={"interval_deg": [design.motion.start_deg, design.motion.end_deg],
                                  "samples": n, **{k: v for k, v in sdict.items()
                                                   if k in ("zone_width", "stroke",
                                                            "velocity_variation")}},
                    turning_circle=turning, extra=extra)

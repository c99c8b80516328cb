"""The typed results of :func:`cadgen.analysis.analyze`: frozen dataclasses with attributes.

Quantities are held as numbers (complex points, floats in the units their names say, nan where
undefined) and arrays for the sampled curves; ``to_dict()`` turns them into the JSON object of
``cadgen analyze --json`` (points as [x, y], undefined values as None, crank angles in degrees),
key for key and in the same order as before the types existed.

Knows the kinematics' result types (:class:`~cadgen.kinematics.fourbar.Classification`,
:class:`~cadgen.kinematics.fourbar.Event`, :class:`~cadgen.kinematics.extrema.Extremum`,
the :mod:`~cadgen.kinematics.states` enums); imports numpy and the kinematics only.
"""
from __future__ import annotations

import gc
import math
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from ..kinematics.extrema import Extremum
from ..kinematics.fourbar import Classification, Event
from ..kinematics.states import Branch, PoseState

__all__ = ["pt", "num", "num_list", "Circle", "Axis", "TracerRecord", "PoseRecord",
           "FourBarSummary", "CardanSummary", "SampledPath", "TurningCircle",
           "StraightnessSummary", "AnalysisResult"]

CNAN = complex(math.nan, math.nan)


# ---------------------------------------------------------------------------- JSON conversions
def pt(z) -> list[float] | None:
    """Complex scalar -> [x, y], or None when undefined."""
    z = complex(z)
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        return None
    return [z.real, z.imag]


def num(x) -> float | None:
    """Real scalar -> float, or None when not finite."""
    x = float(x)
    return x if math.isfinite(x) else None


def num_list(a: np.ndarray) -> list[float | None]:
    """Real array (n,) -> [num(a_0), ...], converted in bulk (nan / inf -> None)."""
    a = np.asarray(a, dtype=float)
    out = a.tolist()
    for i in np.flatnonzero(~np.isfinite(a)).tolist():
        out[i] = None
    return out


@contextmanager
def _gc_paused():
    """Pause the cyclic garbage collector while millions of small lists are built (it would
    otherwise traverse them again and again: ten times the cost for a 10^6-point path); the
    lists form no cycles, so nothing is left for it to collect."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _deg_pairs(pairs) -> list[list[float]]:
    return [[math.degrees(a), math.degrees(b)] for a, b in pairs]


# ---------------------------------------------------------------------------- one pose
@dataclass(frozen=True, kw_only=True)
class Circle:
    """A circle through the pole: centre (complex, mm) and diameter (mm)."""

    center: complex
    diameter: float

    def to_dict(self) -> dict:
        return {"center": pt(self.center), "diameter": num(self.diameter)}


@dataclass(frozen=True, kw_only=True)
class Axis:
    """A line: a point on it and its unit direction (complex)."""

    point: complex
    direction: complex

    def to_dict(self) -> dict:
        return {"point": pt(self.point), "direction": pt(self.direction)}


@dataclass(frozen=True, kw_only=True)
class TracerRecord:
    """The tracer at one pose: position (mm) and its derivatives for a crank at 1 rad/s
    (complex), speed (mm/s), signed path curvature (1/mm) with its radius and centre (from the
    derivatives and, independently, by Euler-Savary); nan where undefined."""

    position: complex
    velocity: complex
    acceleration: complex
    jerk: complex
    speed: float
    curvature: float
    radius_of_curvature: float
    curvature_center: complex
    curvature_center_euler_savary: complex

    def to_dict(self) -> dict:
        return {"position": pt(self.position), "velocity": pt(self.velocity),
                "acceleration": pt(self.acceleration), "jerk": pt(self.jerk),
                "speed": num(self.speed), "curvature": num(self.curvature),
                "radius_of_curvature": num(self.radius_of_curvature),
                "curvature_center": pt(self.curvature_center),
                "curvature_center_euler_savary": pt(self.curvature_center_euler_savary)}


@dataclass(frozen=True, kw_only=True)
class PoseRecord:
    """The full pole geometry at one crank angle (degrees). Points complex (mm), nan where
    undefined; ``relative_pole`` / ``collineation_axis`` and ``transmission_angle_deg`` belong
    to four-bars, ``planet_angle_deg`` to Cardan pairs (None for the other kind)."""

    fourbar: bool
    crank_deg: float
    state: PoseState
    joints: dict[str, complex]
    transmission_angle_deg: float | None = None
    planet_angle_deg: float | None = None
    tracer: TracerRecord
    omega: float
    alpha: float
    velocity_pole: complex
    relative_pole: complex = CNAN
    collineation_axis: Axis | None = None
    pole_tangent: complex
    pole_normal: complex
    inflection_circle: Circle | None
    inflection_pole: complex
    tangential_circle: Circle | None
    tangential_pole: complex
    acceleration_pole: complex
    delta_deg: float
    stationary_curvature: tuple[float, float] | None     # (1/M, 1/N) in 1/mm
    ball_point: complex

    def to_dict(self) -> dict:
        d: dict = {"crank_deg": self.crank_deg}
        if self.fourbar:
            d["transmission_angle_deg"] = num(self.transmission_angle_deg)
        else:
            d["planet_angle_deg"] = num(self.planet_angle_deg)
        d["joints"] = {k: pt(z) for k, z in self.joints.items()}
        d["state"] = self.state.value
        d["tracer"] = self.tracer.to_dict()
        d["omega"] = num(self.omega)
        d["alpha"] = num(self.alpha)
        d["velocity_pole"] = pt(self.velocity_pole)
        if self.fourbar:
            d["relative_pole"] = pt(self.relative_pole)
            d["collineation_axis"] = _opt(self.collineation_axis)
        sc = self.stationary_curvature
        d.update(pole_tangent=pt(self.pole_tangent), pole_normal=pt(self.pole_normal),
                 inflection_circle=_opt(self.inflection_circle),
                 inflection_pole=pt(self.inflection_pole),
                 tangential_circle=_opt(self.tangential_circle),
                 tangential_pole=pt(self.tangential_pole),
                 acceleration_pole=pt(self.acceleration_pole), delta_deg=num(self.delta_deg),
                 stationary_curvature=(None if sc is None else
                                       {"inv_M": num(sc[0]), "inv_N": num(sc[1])}),
                 ball_point=pt(self.ball_point))
        return d


def _opt(x):
    return None if x is None else x.to_dict()


# ---------------------------------------------------------------------------- whole interval
@dataclass(frozen=True, kw_only=True)
class FourBarSummary:
    """A four-bar's class, transmission angle extrema over the motion interval (rad, from
    :meth:`FourBar.transmission_extrema`), crank ranges (rad), walker limits, events (all, and
    those inside the interval) and its dimensions (mm)."""

    classification: Classification
    transmission: dict
    crank_ranges: tuple[tuple[float, float], ...]
    limit_positions: dict | None
    events: tuple[Event, ...]
    events_in_interval: tuple[Event, ...]
    ground: float
    crank: float
    coupler: float
    walker: float
    branch: Branch
    tracer: tuple[float, float]

    def to_dict(self) -> dict:
        cl, te = self.classification, self.transmission
        return {
            "classification": {"class": cl.name, "grashof": cl.grashof,
                               "change_point": cl.change_point, "barker": cl.signs},
            "transmission_angle_deg": {
                "min": math.degrees(te["min"]), "min_at_deg": math.degrees(te["min_at"]),
                "max": math.degrees(te["max"]), "max_at_deg": math.degrees(te["max_at"])},
            "crank_ranges_deg": _deg_pairs(self.crank_ranges),
            "limit_positions": self.limit_positions,
            "events": [e.to_dict() for e in self.events],
            "events_in_interval": [e.to_dict() for e in self.events_in_interval],
            "lengths": {"ground": self.ground, "crank": self.crank, "coupler": self.coupler,
                        "walker": self.walker, "branch": self.branch.label,
                        "tracer": list(self.tracer)},
        }


@dataclass(frozen=True, kw_only=True)
class CardanSummary:
    """A Cardan pair's gears (teeth, module, pitch radii in mm) and its analytic tracer ellipse
    (semi-axes in mm, major-axis angle in rad, straight: a diameter of the ring)."""

    ring_teeth: int
    planet_teeth: int
    module: float
    ring_pitch_radius: float
    planet_pitch_radius: float
    semi_major: float
    semi_minor: float
    major_angle: float
    straight: bool

    def to_dict(self) -> dict:
        return {"gears": {"ring_teeth": self.ring_teeth, "planet_teeth": self.planet_teeth,
                          "module": self.module, "ring_pitch_radius": self.ring_pitch_radius,
                          "planet_pitch_radius": self.planet_pitch_radius},
                "ellipse": {"semi_major": self.semi_major, "semi_minor": self.semi_minor,
                            "major_angle_deg": math.degrees(self.major_angle),
                            "straight": self.straight}}


@dataclass(frozen=True, kw_only=True, eq=False)
class SampledPath:
    """The tracer path over the motion interval: crank angles theta (n,) rad, points xy (n, 2) mm."""

    theta: np.ndarray
    xy: np.ndarray


@dataclass(frozen=True, kw_only=True, eq=False)
class TurningCircle:
    """The inflection-circle diameter d_w (mm) over the interval: its interior extrema (theta
    in rad), its least and largest value (nan when nowhere defined) and, when the path was
    asked for, the sampled curve (theta rad, d_w mm with nan where undefined)."""

    extrema: tuple[Extremum, ...]
    min: float
    max: float
    theta: np.ndarray | None = None
    d_w: np.ndarray | None = None
    #: crank angles (rad) where the coupler's angular velocity passes through 0 (it translates
    #: for an instant): d_w is infinite there, and ``max`` is inf
    infinite_at: tuple[float, ...] = ()

    def to_dict(self, crank_deg: list | None = None) -> dict:
        d = {"extrema": [{"kind": e.kind, "crank_deg": math.degrees(e.theta), "d_w": e.value}
                         for e in self.extrema],
             "min": num(self.min), "max": num(self.max),
             "infinite_at_deg": [math.degrees(t) for t in self.infinite_at]}
        if self.theta is not None:
            d["crank_deg"] = list(crank_deg) if crank_deg is not None else np.degrees(self.theta).tolist()
            d["d_w"] = num_list(self.d_w)
        return d


@dataclass(frozen=True, kw_only=True)
class StraightnessSummary:
    """Minimum-zone straightness of the path over the motion interval (degrees) with
    ``samples`` points: zone width and stroke (mm), velocity variation (None where undefined)."""

    interval_deg: tuple[float, float]
    samples: int
    zone_width: float
    stroke: float
    velocity_variation: float | None

    def to_dict(self) -> dict:
        return {"interval_deg": list(self.interval_deg), "samples": self.samples,
                "zone_width": self.zone_width, "stroke": self.stroke,
                "velocity_variation": self.velocity_variation}


@dataclass(frozen=True, kw_only=True, eq=False)
class AnalysisResult:
    """The kinematic report of a design (what ``cadgen analyze`` prints).

    ``summary`` is a :class:`FourBarSummary` or a :class:`CardanSummary` (by ``kind``);
    ``path`` and the sampled turning-circle curve are present when samples were asked for;
    ``longest_within`` when a straightness tolerance was.
    """

    name: str
    kind: str
    summary: FourBarSummary | CardanSummary
    poses: tuple[PoseRecord, ...]
    path: SampledPath | None
    straightness: StraightnessSummary
    turning_circle: TurningCircle
    longest_within: dict | None = field(default=None)

    def to_dict(self) -> dict:
        d = {"name": self.name, "kind": self.kind}
        d.update(self.summary.to_dict())
        d["poses"] = [p.to_dict() for p in self.poses]
        crank_deg = None
        with _gc_paused():
            if self.path is not None:
                crank_deg = np.degrees(self.path.theta).tolist()
                d["path"] = {"crank_deg": crank_deg, "xy": self.path.xy.tolist()}
            d["straightness"] = self.straightness.to_dict()
            d["turning_circle"] = self.turning_circle.to_dict(crank_deg)
        if self.longest_within is not None:
            d["longest_within"] = self.longest_within
        return d

"""The Cardan gears' tooth outlines as polylines for the report's 2-D view and animation.svg.

Knows the involute tooth geometry of :mod:`cadgen.standards.involute` (``ToothGeometry``) and
the keyword arguments of the hardware's gear specs (:class:`cadgen.hardware.specs.GearSpec`,
the same numbers the solids are built from). It traces the outline the solid builder
(``cadgen.hardware.parts.gears``) makes with B-splines and arcs, as points: exact involute
points on every flank, the radial line and root fillet of a planet whose root circle lies
below its base circle, arcs at the tip and root. Imports numpy and the standards only (no CAD
kernel: the report's page data must not need one).
"""
from __future__ import annotations

import math

import numpy as np

from ..standards.involute import ToothGeometry, roll_angle_at, root_fillet_radius

__all__ = ["tooth_geometry", "planet_outline", "ring_outline", "FLANK_POINTS", "ARC_STEP_DEG", "ARC_SAG_MM"]

#: points per involute flank (exact involute points; the drawing joins them by straight lines)
FLANK_POINTS = 24
#: angular step of the tip / root / fillet arcs (deg), unless the chord of a larger step stays
#: within ARC_SAG_MM of the arc (the small root fillets)
ARC_STEP_DEG = 1.5
ARC_SAG_MM = 0.002


def tooth_geometry(kind: str, kw: dict) -> ToothGeometry:
    """The tooth geometry of a ring (``kind="ring"``) or planet spec's keyword arguments, as
    ``RingGearSpec.tooth`` / ``PlanetGearSpec.tooth`` make it."""
    return ToothGeometry(module=kw["module"], teeth=int(kw["teeth"]),
                         pressure_angle=math.radians(kw.get("pressure_angle_deg", 20.0)),
                         profile_shift=kw.get("profile_shift", 0.0),
                         addendum_coef=kw.get("addendum_coef", 1.0),
                         dedendum_coef=kw.get("dedendum_coef", 1.25),
                         thinning=kw.get("backlash", 0.0), internal=kind == "ring",
                         root_fillet_coef=0.0 if kind == "ring" else kw.get("root_fillet_coef", 0.0))


def _arc(r: float, a0: float, a1: float, cx: float = 0.0, cy: float = 0.0) -> list:
    # steps of ARC_STEP_DEG at most, coarser where the chord stays within ARC_SAG_MM of the arc
    step = max(math.radians(ARC_STEP_DEG), 2 * math.acos(max(-1.0, 1 - ARC_SAG_MM / r)) if r > 0 else 0.0)
    n = max(2, int(math.ceil(abs(a1 - a0) / step)) + 1)
    a = np.linspace(a0, a1, n)
    return list(zip(cx + r * np.cos(a), cy + r * np.sin(a)))


def _flank(g: ToothGeometry, side: int, centre: float, r_from: float, r_to: float) -> list:
    rb = g.base_radius
    t = np.linspace(roll_angle_at(r_from, rb), roll_angle_at(r_to, rb), FLANK_POINTS)
    r = rb * np.sqrt(1.0 + t * t)
    a = centre + side * g.lobe_half_angle(r)
    return list(zip(r * np.cos(a), r * np.sin(a)))


def _polar(r: float, a: float) -> tuple:
    return (r * math.cos(a), r * math.sin(a))



def _fillet(p0: tuple, cc: tuple, p1: tuple) -> list:
    a0 = math.atan2(p0[1] - cc[1], p0[0] - cc[0])
    a1 = math.atan2(p1[1] - cc[1], p1[0] - cc[0])
    da = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi       # the short way round
    rho = math.hypot(p0[0] - cc[0], p0[1] - cc[1])
    return _arc(rho, a0, a0 + da, cc[0], cc[1])


def planet_outline(g: ToothGeometry) -> np.ndarray:
    """(k, 2) closed CCW outline (mm) of an external gear, tooth 0 centred on +x."""
    z, p = g.teeth, g.angular_pitch
    rb, ra, rf = g.base_radius, g.tip_radius, g.root_radius
    psi_a = g.tip_half_angle
    below = rf < rb
    rho = root_fillet_radius(g)
    psi_root = g.base_half_angle if below else float(g.lobe_half_angle(rf))
    if below and rho > 0:
        d = math.asin(rho / (rf + rho))
        r_foot = math.sqrt(rf * rf + 2 * rf * rho)
    else:
        d, r_foot = 0.0, rf
    pts: list = []
    for k in range(z):
        c = k * p
        b_r, b_l = c - psi_root, c + psi_root
        if below:
            if rho > 0:
                pts += _fillet(_polar(rf, b_r - d), _polar(rf + rho, b_r - d), _polar(r_foot, b_r))
            pts += [_polar(r_foot, b_r), _polar(rb, b_r)]
            pts += _flank(g, -1, c, rb, ra)
        else:
            pts += _flank(g, -1, c, rf, ra)
        pts += _arc(ra, c - psi_a, c + psi_a)
        if below:
            pts += _flank(g, +1, c, ra, rb)
            pts += [_polar(rb, b_l), _polar(r_foot, b_l)]
            if rho > 0:
                pts += _fillet(_polar(r_foot, b_l), _polar(rf + rho, b_l + d), _polar(rf, b_l + d))
        else:
            pts += _flank(g, +1, c, ra, rf)
        pts += _arc(rf, b_l + d, c + p - psi_root - d)
    return _dedup(pts)


def ring_outline(g: ToothGeometry) -> np.ndarray:
    """(k, 2) closed CCW outline (mm) of an internal gear's teeth (the hole the teeth line),
    space 0 centred on +x."""
    z, p = g.teeth, g.angular_pitch
    ra, rf = g.tip_radius, g.root_radius
    eta_a, eta_f = g.tip_half_angle, float(g.lobe_half_angle(rf))
    pts: list = []
    for k in range(z):
        c = k * p
        pts += _flank(g, -1, c, ra, rf)
        pts += _arc(rf, c - eta_f, c + eta_f)
        pts += _flank(g, +1, c, rf, ra)
        pts += _arc(ra, c + eta_a, c + p - eta_a)
    return _dedup(pts)


def _dedup(pts: list) -> np.ndarray:
    a = np.asarray(pts, float)
    keep = np.ones(len(a), bool)
    keep[1:] = np.hypot(*(np.diff(a, axis=0).T)) > 1e-9
    a = a[keep]
    if len(a) > 1 and math.hypot(*(a[-1] - a[0])) <= 1e-9:
        a = a[:-1]
    return a

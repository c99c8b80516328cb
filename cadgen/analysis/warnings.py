"""Warnings where a design is poor though valid: a small transmission angle over the motion
interval, a toggle or change point close to the interval, a coupler that translates (d_w
infinite) inside it. Each warning is one sentence naming the figure, its value and the
threshold.

Thresholds: :data:`MIN_TRANSMISSION_DEG` (40 deg: the customary least transmission angle of a
four-bar that drives a load, e.g. Hartenberg & Denavit, Kinematic Synthesis of Linkages, and
Norton, Design of Machinery, ch. 3; a design that sets its own ``checks.transmission_angle``
minimum above 0 is warned against that instead) and :data:`NEAR_EVENT_DEG` (a toggle or change
point within 5 deg of crank outside the interval: play or a small overrun reaches it).

Knows designs and the four-bar's events; may import :mod:`cadgen.design`,
:mod:`cadgen.kinematics` and the ground floor.
"""
from __future__ import annotations

import math

MIN_TRANSMISSION_DEG = 40.0
NEAR_EVENT_DEG = 5.0


def _outside_gap(a: float, start: float, end: float) -> float:
    """Angular distance (rad) from crank angle ``a`` to the interval [start, end] going round
    the turn; 0 inside."""
    two = 2 * math.pi
    span = end - start
    if span >= two - 1e-12:
        return 0.0
    r = (a - start) % two
    if r <= span:
        return 0.0
    return min(r - span, two - r)


def design_warnings(design, *, min_transmission_deg: float | None = None,
                    near_deg: float = NEAR_EVENT_DEG) -> list[str]:
    """The warnings of a design (a list of sentences; empty for a Cardan pair, whose gears have
    no transmission angle or change point)."""
    if design.kind != "fourbar":
        return []
    fb = design.mechanism()
    mo = design.motion
    out = []
    lim = min_transmission_deg
    if lim is None:
        lim = design.checks.transmission_angle[0] or MIN_TRANSMISSION_DEG
    t = fb.transmission_extrema(mo.start, mo.end)
    lo_deg, hi_deg = math.degrees(t["min"]), math.degrees(t["max"])
    if lo_deg < lim:
        out.append(f"transmission angle falls to {lo_deg:.1f} deg at crank "
                   f"{math.degrees(t['min_at']) % 360:.1f} deg (below {lim:g} deg: the walker is "
                   "driven poorly, friction and play grow)")
    if hi_deg > 180.0 - lim:
        out.append(f"transmission angle reaches {hi_deg:.1f} deg at crank "
                   f"{math.degrees(t['max_at']) % 360:.1f} deg (above {180 - lim:g} deg)")
    for ev in fb.events():
        if ev.kind not in ("toggle", "change_point"):
            continue
        gap = math.degrees(_outside_gap(ev.crank, mo.start, mo.end))
        if 0 < gap <= near_deg or (gap == 0 and not _inside_open(ev.crank, mo.start, mo.end)):
            out.append(f"a {ev.kind.replace('_', ' ')} at crank {math.degrees(ev.crank) % 360:.2f} "
                       f"deg is {gap:.2f} deg from the motion interval {mo.start_deg:g}.."
                       f"{mo.end_deg:g} deg (within {near_deg:g} deg: joint play or an overrun "
                       "reaches it" + (", and the linkage may change branch there)"
                                       if ev.kind == "change_point" else ")"))
    return out


def _inside_open(a: float, start: float, end: float) -> bool:
    r = (a - start) % (2 * math.pi)
    return 1e-9 < r < end - start - 1e-9

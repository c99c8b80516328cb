"""The Cardan gear mesh from its involute geometry (:func:`involute_backlash`, :func:`backlash_range`):
the circumferential backlash of the designed teeth at the carrier's centre distance and at its
extremes, and each flank's share of it with the planet's phase, over the motion.

Model. The ring and planet are the involute teeth of :class:`cadgen.standards.gear_pair.GearPairSpec`
(designed tooth thinning and space widening, profile shift, module, pressure angle); they run
at the carrier's bore centre distance ``a = R / 2``, which ``hardware.center_distance_tol`` lets
lie anywhere in ``a +- tol``. The backlash on the operating pitch circle
``j(a_w) = e_w(ring) - s_w(planet)`` (:func:`cadgen.standards.gear_pair.internal_pair_backlash`)
is the same at every carrier angle: two involutes in mesh keep a constant normal gap along the
line of action (the base pitch is constant), as long as a pair of flanks is in contact, i.e. the
transverse contact ratio is at least 1 (checked, and reported). A phase error of the planet
(``gears.planet_phase_teeth``, in planet tooth pitches, mod 1) turns it by ``delta`` = that
fraction of the operating circular pitch: one flank's gap becomes ``j / 2 - delta`` and the
other's ``j / 2 + delta``; a negative gap is interference (a quarter or half tooth out of phase).

The joints' play lets the planet's centre move within the carrier and shaft clearances; the
teeth then set the planet, which is why the play is not a further reduction of the backlash
here (it is one of the tracer's error budget terms). Part of the analysis stage (the error
budget uses it). Knows designs ([linkage], [gears], [hardware] center_distance_tol). May import
the design tables, the standards and the ground floor. Units: mm, rad.
"""
from __future__ import annotations

import math

from ..design.tables import gear_pair
from ..standards.gear_pair import (contact_ratio_internal, internal_pair_backlash,
                                   pressure_angle_at_centre_distance)

__all__ = ["involute_backlash", "backlash_range"]


def involute_backlash(design, centre_distance: float | None = None) -> dict:
    """Backlash (mm) of the designed involute teeth at ``centre_distance`` (default the carrier's
    nominal ``R / 2``): total, each flank's gap with the planet's phase error, the operating
    pressure angle (rad) and the contact ratio."""
    spec = gear_pair(design.linkage, design.gears)
    p, r = spec.planet, spec.ring
    a = spec.centre_distance if centre_distance is None else float(centre_distance)
    aw = pressure_angle_at_centre_distance(spec.module, p.teeth, r.teeth, spec.pressure_angle, a)
    j = internal_pair_backlash(p, r, a)
    rw = p.base_radius / math.cos(aw)
    frac = design.gears.planet_phase_teeth % 1.0
    frac = frac - 1.0 if frac > 0.5 else frac
    delta = frac * 2 * math.pi * rw / p.teeth
    return {"total_mm": j, "ccw_mm": j / 2 - delta, "cw_mm": j / 2 + delta,
            "least_flank_mm": j / 2 - abs(delta), "phase_error_mm": delta,
            "centre_distance_mm": a, "operating_pressure_angle_rad": aw,
            "contact_ratio": contact_ratio_internal(p, r, a), "operating_pitch_radius_mm": rw}


def backlash_range(design) -> dict:
    """The involute backlash at the nominal centre distance and at ``a -+ center_distance_tol``
    (the least and the largest): {nominal, min, max (mm), least flank gap at either extreme,
    contact ratio at the largest distance}."""
    a = design.linkage.ring_radius / 2
    tol = design.hardware.center_distance_tol
    nom = involute_backlash(design, a)
    ends = [involute_backlash(design, a + s * tol) for s in (-1.0, 1.0)]
    lo = min(ends, key=lambda b: b["total_mm"])
    hi = max(ends, key=lambda b: b["total_mm"])
    return {"nominal_mm": nom["total_mm"], "min_mm": lo["total_mm"], "max_mm": hi["total_mm"],
            "least_flank_mm": min(nom["least_flank_mm"], lo["least_flank_mm"]),
            "phase_error_mm": nom["phase_error_mm"], "center_distance_tol_mm": tol,
            "contact_ratio_min": min(b["contact_ratio"] for b in (nom, *ends)),
            "operating_pressure_angle_rad": nom["operating_pressure_angle_rad"],
            "pitch_radius_mm": nom["operating_pitch_radius_mm"]}

"""Tooth-thickness inspection dimensions of the Cardan pair, for the gear shop (pure numbers).

* **Planet (external): span measurement** ``W_k``, the base tangent length over ``k`` teeth
  (a disc micrometer across ``k`` teeth touches two opposite flanks on a line tangent to the
  base circle): ``W_k = (k - 1) p_b + s_b`` with the base pitch ``p_b = 2 pi r_b / z`` and the
  base tooth thickness ``s_b = 2 r_b (psi + inv alpha)``, ``psi`` the tooth's half angle on the
  reference circle (from :class:`~cadgen.standards.involute.ToothGeometry`, so profile shift
  and the backlash thinning are in it). ``k`` is the count whose contact points lie nearest to
  the reference circle (contact radius ``sqrt(r_b^2 + (W_k / 2)^2)``).
* **Ring (internal): dimension between pins** ``M_i`` (balls of the same diameter read the same
  on a spur gear): a pin of diameter ``d_p`` in a space touches both flanks with its centre on
  the radius ``r_b / cos phi``, ``inv phi = eta + inv alpha - d_p / d_b`` (``eta`` the space's
  half angle on the reference circle); ``M_i = 2 r_b / cos phi - d_p`` for an even tooth count,
  ``2 r_b cos(pi / 2z) / cos phi - d_p`` for an odd one. The pin is the one that touches the
  flanks on the reference circle, ``d_p = d_b (tan alpha - tan(alpha - eta))``, rounded to
  0.01 mm (a gauge pin size); its contact radius is reported.

Tolerances from the designed backlash: the circumferential backlash at the pitch circle is
the planet's tooth thinning plus the ring's space widening (the pair runs at its fixed centre
distance). A pair passes ``cadgen check`` while its backlash lies in [``checks.min_backlash``,
``checks.max_backlash``]; each gear is given its share (``gears.planet_share``) of those
limits, so the planet's tooth thinning lies in ``share * [j_min, j_max]`` and the ring's
widening in ``(1 - share) * [j_min, j_max]``. ``W_k`` changes by ``-cos(alpha)`` per mm of
thinning (exactly: it is linear in the thickness); ``M_i`` is recomputed at both limits.
These are the acceptance limits of each gear measured against a nominal mate; the worst case
of both at their limits is the band itself (j_min .. j_max).

Knows: the involute calculator's geometry. Imports :mod:`cadgen.standards.involute` and the
standard library.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .involute import ToothGeometry, inv, inv_inverse

__all__ = ["PinDimension", "SpanMeasurement", "pin_dimension", "span_measurement",
           "span_teeth"]


@dataclass(frozen=True)
class SpanMeasurement:
    k: int
    nominal: float
    upper: float          # at the least thinning (thickest tooth: least backlash)
    lower: float          # at the most thinning (thinnest tooth: most backlash)
    contact_radius: float

    def to_dict(self) -> dict:
        return {"k": self.k, "W_k_mm": self.nominal, "upper_mm": self.upper, "lower_mm": self.lower,
                "contact_diameter_mm": 2 * self.contact_radius}


@dataclass(frozen=True)
class PinDimension:
    pin_diameter: float
    nominal: float
    upper: float          # at the most widening (widest space: most backlash)
    lower: float          # at the least widening
    contact_radius: float

    def to_dict(self) -> dict:
        return {"pin_diameter_mm": self.pin_diameter, "M_mm": self.nominal, "upper_mm": self.upper,
                "lower_mm": self.lower, "contact_diameter_mm": 2 * self.contact_radius}


def _psi(g: ToothGeometry) -> float:
    """Half angle (rad) of the lobe (planet tooth, ring space) on the reference circle."""
    return g.lobe_pitch_width / (2 * g.pitch_radius)


def span_length(g: ToothGeometry, k: int) -> float:
    """Base tangent length W_k (mm) of an external gear over ``k`` teeth."""
    if g.internal:
        raise ValueError("span_length needs an external gear")
    rb = g.base_radius
    return rb * (2 * math.pi * (k - 1) / g.teeth + 2 * (_psi(g) + inv(g.pressure_angle)))


def span_teeth(g: ToothGeometry) -> int:
    """The k whose contact points lie nearest to the reference circle."""
    rb, r = g.base_radius, g.pitch_radius
    return min(range(1, g.teeth), key=lambda k: abs(math.hypot(rb, span_length(g, k) / 2) - r))


def span_measurement(g: ToothGeometry, thinning_range: tuple[float, float]) -> SpanMeasurement:
    """W_k of the planet as built (``g.thinning``) and at the ends of ``thinning_range`` (mm)."""
    k = span_teeth(g)
    w = span_length(g, k)
    lo_t, hi_t = thinning_range
    return SpanMeasurement(k=k, nominal=w, upper=span_length(replace(g, thinning=lo_t), k),
                           lower=span_length(replace(g, thinning=hi_t), k),
                           contact_radius=math.hypot(g.base_radius, w / 2))


def ideal_pin(g: ToothGeometry) -> float:
    """The pin diameter that touches the ring's flanks on the reference circle."""
    a = g.pressure_angle
    return 2 * g.base_radius * (math.tan(a) - math.tan(a - _psi(g)))


def pin_size(g: ToothGeometry, d_p: float) -> tuple[float, float]:
    """(M_i, contact radius) of pins of diameter ``d_p`` in an internal gear."""
    if not g.internal:
        raise ValueError("pin_size needs an internal gear")
    rb, a = g.base_radius, g.pressure_angle
    phi = float(inv_inverse(_psi(g) + inv(a) - d_p / (2 * rb)))
    rc = rb / math.cos(phi)
    factor = 1.0 if g.teeth % 2 == 0 else math.cos(math.pi / (2 * g.teeth))
    # contact point: along the flank normal (tangent to the base circle) from the pin centre
    r_contact = math.hypot(rb, rb * math.tan(phi) + d_p / 2)
    return 2 * rc * factor - d_p, r_contact


def pin_dimension(g: ToothGeometry, widening_range: tuple[float, float],
                  d_p: float | None = None) -> PinDimension:
    """M_i of the ring as built (``g.thinning``: its widening) and at the ends of
    ``widening_range`` (mm); ``d_p`` defaults to the ideal pin rounded to 0.01 mm."""
    if d_p is None:
        d_p = round(ideal_pin(g), 2)
    m, rc = pin_size(g, d_p)
    lo_w, hi_w = widening_range
    return PinDimension(pin_diameter=d_p, nominal=m,
                        upper=pin_size(replace(g, thinning=hi_w), d_p)[0],
                        lower=pin_size(replace(g, thinning=lo_w), d_p)[0], contact_radius=rc)


def gear_data(pair, min_backlash: float, max_backlash: float) -> dict:
    """The gear data tables of both gears of a :class:`~cadgen.standards.gear_pair.GearPairSpec`:
    module, teeth, pressure angle, profile shift, reference/tip/root diameters and the
    inspection dimension with its limits."""
    p, r = pair.planet, pair.ring
    s = pair.planet_share
    span = span_measurement(p, (s * min_backlash, s * max_backlash))
    pins = pin_dimension(r, ((1 - s) * min_backlash, (1 - s) * max_backlash))

    def table(g, what, check):
        return {"gear": what, "module_mm": g.module, "teeth": g.teeth,
                "pressure_angle_deg": math.degrees(g.pressure_angle),
                "profile_shift": g.profile_shift, "reference_diameter_mm": 2 * g.pitch_radius,
                "base_diameter_mm": 2 * g.base_radius, "tip_diameter_mm": 2 * g.tip_radius,
                "root_diameter_mm": 2 * g.root_radius,
                "backlash_share_mm": g.thinning, **check}

    return {"planet": table(p, "external spur gear", {"span": span.to_dict()}),
            "ring": table(r, "internal spur gear", {"pins": pins.to_dict()}),
            "backlash_mm": {"design": pair.backlash, "min": min_backlash, "max": max_backlash},
            "centre_distance_mm": pair.centre_distance}

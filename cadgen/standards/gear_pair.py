"""The Cardan (internal) gear pair: a planet of ``z_ring / 2`` teeth inside a fixed ring.

Knows: the internal-pair formulas (operating pressure angle, centre distance, backlash, contact
ratio), the interference checks, :class:`GearPairSpec` / :class:`GearPairResult`, and the
planet's phase and pose. Conventions and formulas: see :mod:`cadgen.standards.involute`, which
this module builds on. Imports :mod:`cadgen.standards.involute`, numpy and the ground floor; a
parameter out of its domain raises :class:`cadgen.errors.ParameterError` naming it.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..errors import ParameterError
from .involute import (ToothGeometry, inv, inv_inverse, is_undercut, min_profile_shift_no_undercut,
                       split_backlash)

__all__ = [
    "operating_pressure_angle_internal",
    "centre_distance_internal",
    "pressure_angle_at_centre_distance",
    "internal_pair_backlash",
    "contact_ratio_internal",
    "InterferenceReport",
    "internal_interference",
    "GearPairSpec",
    "GearPairResult",
    "planet_phase_for_mesh",
    "planet_pose",
]

# --------------------------------------------------------------------------- internal pair


def operating_pressure_angle_internal(z_planet: int, z_ring: int, x_planet: float,
                                      x_ring: float, pressure_angle: float) -> float:
    """Zero-backlash operating pressure angle (rad) of an internal pair with shifts:
    ``inv(alpha_w) = 2 tan(alpha) (x_ring - x_planet) / (z_ring - z_planet) + inv(alpha)``."""
    if z_ring <= z_planet:
        raise ParameterError("z_ring", "internal pair needs z_ring > z_planet")
    y = 2 * math.tan(pressure_angle) * (x_ring - x_planet) / (z_ring - z_planet) + inv(pressure_angle)
    if y < 0:
        raise ParameterError("x_ring", "profile shifts give a negative inv(alpha_w); no operating pressure angle")
    return inv_inverse(y)


def centre_distance_internal(module: float, z_planet: int, z_ring: int, pressure_angle: float,
                             x_planet: float = 0.0, x_ring: float = 0.0) -> float:
    """Zero-backlash centre distance (mm) of an internal pair:
    ``a_w = (z_ring - z_planet) m / 2 * cos(alpha) / cos(alpha_w)``; ``(z_R - z_P) m / 2``
    without shift difference."""
    a_w = operating_pressure_angle_internal(z_planet, z_ring, x_planet, x_ring, pressure_angle)
    return (z_ring - z_planet) * module / 2 * math.cos(pressure_angle) / math.cos(a_w)


def pressure_angle_at_centre_distance(module: float, z_planet: int, z_ring: int,
                                      pressure_angle: float, centre_distance: float) -> float:
    """Operating pressure angle (rad) when an internal pair runs at ``centre_distance`` (mm):
    ``cos(alpha_w) = a cos(alpha) / a_w``, ``a = (z_R - z_P) m / 2``."""
    a = (z_ring - z_planet) * module / 2
    c = a * math.cos(pressure_angle) / centre_distance
    if not 0 < c <= 1:
        raise ParameterError("centre_distance", f"centre distance {centre_distance} mm too small for the base circles")
    return math.acos(c)


def internal_pair_backlash(planet: ToothGeometry, ring: ToothGeometry,
                           centre_distance: float | None = None) -> float:
    """Circumferential backlash (mm, arc on the operating pitch circle) of an internal pair.

    ``j_wt = e_w(ring) - s_w(planet)`` with both widths taken on the operating pitch circles
    ``r_b / cos(alpha_w)``; ``alpha_w`` from the actual ``centre_distance`` (default: the
    reference ``(z_R - z_P) m / 2``). Negative means the teeth overlap (do not assemble).
    """
    _check_pair(planet, ring)
    if centre_distance is None:
        centre_distance = (ring.teeth - planet.teeth) * planet.module / 2
    aw = pressure_angle_at_centre_distance(planet.module, planet.teeth, ring.teeth,
                                           planet.pressure_angle, centre_distance)
    rw1 = planet.base_radius / math.cos(aw)
    rw2 = ring.base_radius / math.cos(aw)
    s_w1 = 2 * rw1 * planet.lobe_half_angle(rw1)
    e_w2 = 2 * rw2 * ring.lobe_half_angle(rw2)
    return float(e_w2 - s_w1)


def contact_ratio_internal(planet: ToothGeometry, ring: ToothGeometry,
                           centre_distance: float | None = None) -> float:
    """Transverse contact ratio of an internal pair:
    ``[sqrt(r_a1^2 - r_b1^2) - sqrt(r_a2^2 - r_b2^2) + a_w sin(alpha_w)] / (pi m cos alpha)``
    (ring tip radius ``r_a2`` is its inner circle)."""
    _check_pair(planet, ring)
    if centre_distance is None:
        centre_distance = (ring.teeth - planet.teeth) * planet.module / 2
    aw = pressure_angle_at_centre_distance(planet.module, planet.teeth, ring.teeth,
                                           planet.pressure_angle, centre_distance)
    g = (math.sqrt(planet.tip_radius ** 2 - planet.base_radius ** 2)
         - math.sqrt(max(ring.tip_radius ** 2 - ring.base_radius ** 2, 0.0))
         + centre_distance * math.sin(aw))
    return g / (math.pi * planet.module * math.cos(planet.pressure_angle))


def _check_pair(planet: ToothGeometry, ring: ToothGeometry) -> None:
    if planet.internal or not ring.internal:
        raise ParameterError("planet", "pair needs an external planet and an internal ring")
    if not math.isclose(planet.module, ring.module) or not math.isclose(
            planet.pressure_angle, ring.pressure_angle):
        raise ParameterError("ring", "planet and ring must share module and pressure angle")


# --------------------------------------------------------------------------- interference


@dataclass(frozen=True)
class InterferenceReport:
    """Internal-pair interference checks (True = passes). Values are the margins (>0 passes).

    * ``ring_tip_outside_base``: the ring tip circle lies outside the ring's base circle, so
      the ring flank is involute up to its tip (KHK "involute interference" of the internal
      gear itself; needs ``z_R >= 34`` for unshifted 20-degree full-depth teeth).
    * ``involute``: the ring tip meets the planet only on the planet's involute, i.e. the end
      of the path of contact on the ring tip lies beyond the tangent point T1 of the planet's
      base circle: ``sqrt(r_a2^2 - r_b2^2) - a_w sin(alpha_w) >= 0`` (KHK).
    * ``trochoid``: the planet tip corner does not cut the ring tooth tip while leaving mesh:
      ``theta1 z1/z2 + inv(alpha_w) - inv(alpha_a2) - theta2 >= 0`` (KHK).
    * ``trimming``: the planet can be moved radially out of mesh (only needed for radial
      assembly; a Cardan planet is assembled axially, so a failure here is only reported).
    * ``tooth_difference``: the classic rule ``z_R - z_P >= 10`` for 20-degree full-depth
      teeth (>= 12 below 20 degrees, >= 7 at 25 degrees and above); a rule of thumb only.
    * ``tip_clearance``: planet tip vs ring root and ring tip vs planet root, radially along
      the line of centres (mm).
    """

    ring_tip_outside_base: float
    involute: float
    trochoid: float
    trimming: float
    tooth_difference: int
    tooth_difference_required: int
    tip_clearance_planet: float
    tip_clearance_ring: float

    @property
    def ok(self) -> bool:
        """All checks needed for an axially assembled pair pass (trimming is not needed)."""
        return (self.ring_tip_outside_base >= 0 and self.involute >= 0 and self.trochoid >= 0
                and self.tooth_difference >= self.tooth_difference_required
                and self.tip_clearance_planet > 0 and self.tip_clearance_ring > 0)

    def failures(self, *, radial_assembly: bool = False) -> list[str]:
        out = []
        if self.ring_tip_outside_base < 0:
            out.append("ring tip circle inside ring base circle")
        if self.involute < 0:
            out.append("involute (tip) interference: ring tip reaches the planet's non-involute root")
        if self.trochoid < 0:
            out.append("trochoid interference: planet tip cuts the ring tooth tip")
        if radial_assembly and self.trimming < 0:
            out.append("trimming interference: planet cannot be moved radially out of mesh")
        if self.tooth_difference < self.tooth_difference_required:
            out.append(f"z_R - z_P = {self.tooth_difference} < {self.tooth_difference_required}")
        if self.tip_clearance_planet <= 0:
            out.append("planet tip touches the ring root circle")
        if self.tip_clearance_ring <= 0:
            out.append("ring tip touches the planet root circle")
        return out

    def to_dict(self) -> dict:
        d = asdict(self)
        d["ok"] = self.ok
        return d


def _classic_tooth_difference(pressure_angle: float) -> int:
    deg = math.degrees(pressure_angle)
    if deg < 20 - 1e-9:
        return 12
    if deg < 25 - 1e-9:
        return 10
    return 7


def internal_interference(planet: ToothGeometry, ring: ToothGeometry,
                          centre_distance: float | None = None) -> InterferenceReport:
    """Run the internal-pair interference checks of :class:`InterferenceReport`."""
    _check_pair(planet, ring)
    a = (ring.teeth - planet.teeth) * planet.module / 2 if centre_distance is None else centre_distance
    aw = pressure_angle_at_centre_distance(planet.module, planet.teeth, ring.teeth,
                                           planet.pressure_angle, a)
    z1, z2 = planet.teeth, ring.teeth
    ra1, ra2 = planet.tip_radius, ring.tip_radius
    rb1, rb2 = planet.base_radius, ring.base_radius
    m_base = ra2 - rb2
    if ra2 < rb2:
        return InterferenceReport(m_base, -1.0, -1.0, -1.0, z2 - z1, _classic_tooth_difference(planet.pressure_angle),
                                  ring.root_radius - (a + ra1), (ra2 - a) - planet.root_radius)
    aa1 = math.acos(rb1 / ra1)
    aa2 = math.acos(rb2 / ra2)
    involute_margin = math.sqrt(ra2 ** 2 - rb2 ** 2) - a * math.sin(aw)
    # trochoid (KHK)
    c1 = (ra2 ** 2 - ra1 ** 2 - a ** 2) / (2 * a * ra1)
    c2 = (a ** 2 + ra2 ** 2 - ra1 ** 2) / (2 * a * ra2)
    if abs(c1) > 1 or abs(c2) > 1:
        trochoid = 1.0  # tip circles do not intersect: the planet tip never reaches the ring tip
    else:
        th1 = math.acos(c1) + inv(aa1) - inv(aw)
        th2 = math.acos(c2)
        trochoid = th1 * z1 / z2 + inv(aw) - inv(aa2) - th2
    # trimming (KHK)
    q1 = (1 - (math.cos(aa1) / math.cos(aa2)) ** 2) / (1 - (z1 / z2) ** 2)
    q2 = ((math.cos(aa2) / math.cos(aa1)) ** 2 - 1) / ((z2 / z1) ** 2 - 1)
    if q1 < 0 or q2 < 0 or q1 > 1 or q2 > 1:
        trimming = 1.0 if (q1 < 0 or q2 < 0) else -1.0
    else:
        t1 = math.asin(math.sqrt(q1))
        t2 = math.asin(math.sqrt(q2))
        trimming = t1 + inv(aa1) - inv(aw) - (z2 / z1) * (t2 + inv(aa2) - inv(aw))
    return InterferenceReport(
        ring_tip_outside_base=m_base,
        involute=involute_margin,
        trochoid=trochoid,
        trimming=trimming,
        tooth_difference=z2 - z1,
        tooth_difference_required=_classic_tooth_difference(planet.pressure_angle),
        tip_clearance_planet=ring.root_radius - (a + ra1),
        tip_clearance_ring=(ra2 - a) - planet.root_radius,
    )


# --------------------------------------------------------------------------- Cardan pair


@dataclass(frozen=True, kw_only=True)
class GearPairSpec:
    """A Cardan gear pair: planet of ``z_ring/2`` teeth inside a fixed ring of ``z_ring``.

    Units: module and backlash in mm, pressure angle in degrees (``pressure_angle`` gives rad).
    ``backlash`` is the circumferential backlash on the pitch circle; ``planet_share`` of it is
    taken by thinning the planet tooth, the rest by widening the ring space. The Cardan pair
    runs at the fixed centre distance ``R/2 = m z_ring / 4``, so the two profile shifts must be
    equal (``x_ring == x_planet``; a shift that differs changes the centre distance).
    """

    module: float
    z_ring: int
    pressure_angle_deg: float = 20.0
    backlash: float = 0.1
    planet_share: float = 0.5
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25
    planet_root_fillet_coef: float = 0.2
    allow_undercut: bool = False

    def __post_init__(self):
        if not (self.module > 0 and math.isfinite(self.module)):
            raise ParameterError("module", f"module must be > 0 mm, got {self.module}")
        if int(self.z_ring) != self.z_ring or self.z_ring % 2:
            raise ParameterError("z_ring", f"z_ring must be an even integer (planet has z_ring/2 teeth), got {self.z_ring}")
        if self.z_ring < 8:
            raise ParameterError("z_ring", f"z_ring must be >= 8, got {self.z_ring}")
        if not 0 < self.pressure_angle_deg < 45:
            raise ParameterError("pressure_angle_deg", f"pressure_angle_deg must be in (0, 45), got {self.pressure_angle_deg}")
        if self.backlash < 0:
            raise ParameterError("backlash", f"backlash must be >= 0 mm, got {self.backlash}")
        if (not self.allow_undercut
                and is_undercut(self.z_planet, self.pressure_angle, self.profile_shift, self.addendum_coef)):
            xmin = min_profile_shift_no_undercut(self.z_planet, self.pressure_angle, self.addendum_coef)
            raise ParameterError("profile_shift", f"planet with {self.z_planet} teeth is undercut at profile shift "
                             f"{self.profile_shift}: needs profile_shift >= {xmin:.3f}")
        # building the geometries runs their own checks; then the pair's interference checks
        rep = internal_interference(self.planet, self.ring, self.centre_distance)
        if not rep.ok:
            fails = rep.failures()
            # the tooth-count rule alone is the ring's tooth count; every other check is the tips'
            alone = len(fails) == 1 and rep.tooth_difference < rep.tooth_difference_required
            raise ParameterError("z_ring" if alone else "addendum_coef",
                                 "gear pair interferes: " + "; ".join(fails))

    @property
    def z_planet(self) -> int:
        return self.z_ring // 2

    @property
    def pressure_angle(self) -> float:
        return math.radians(self.pressure_angle_deg)

    @property
    def centre_distance(self) -> float:
        """``R / 2`` (mm): planet centre to ring centre."""
        return self.module * self.z_ring / 4

    @property
    def planet(self) -> ToothGeometry:
        th, _ = split_backlash(self.backlash, self.planet_share)
        return ToothGeometry(module=self.module, teeth=self.z_planet, pressure_angle=self.pressure_angle,
                             profile_shift=self.profile_shift, addendum_coef=self.addendum_coef,
                             dedendum_coef=self.dedendum_coef, thinning=th, internal=False,
                             root_fillet_coef=self.planet_root_fillet_coef)

    @property
    def ring(self) -> ToothGeometry:
        _, wi = split_backlash(self.backlash, self.planet_share)
        return ToothGeometry(module=self.module, teeth=self.z_ring, pressure_angle=self.pressure_angle,
                             profile_shift=self.profile_shift, addendum_coef=self.addendum_coef,
                             dedendum_coef=self.dedendum_coef, thinning=wi, internal=True)

    def result(self) -> GearPairResult:
        p, r = self.planet, self.ring
        a = self.centre_distance
        return GearPairResult(
            spec=self, centre_distance=a,
            operating_pressure_angle=pressure_angle_at_centre_distance(
                self.module, p.teeth, r.teeth, self.pressure_angle, a),
            backlash=internal_pair_backlash(p, r, a),
            contact_ratio=contact_ratio_internal(p, r, a),
            interference=internal_interference(p, r, a),
            planet_tip_width=p.tip_width,
        )

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(z_planet=self.z_planet, centre_distance=self.centre_distance,
                 planet=self.planet.to_dict(), ring=self.ring.to_dict())
        return d


@dataclass(frozen=True)
class GearPairResult:
    """Derived numbers of a :class:`GearPairSpec` (mm, rad)."""

    spec: GearPairSpec
    centre_distance: float
    operating_pressure_angle: float
    backlash: float
    contact_ratio: float
    interference: InterferenceReport
    planet_tip_width: float
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"spec": self.spec.to_dict(), "centre_distance": self.centre_distance,
                "operating_pressure_angle": self.operating_pressure_angle,
                "backlash": self.backlash, "contact_ratio": self.contact_ratio,
                "interference": self.interference.to_dict(),
                "planet_tip_width": self.planet_tip_width, **self.extra}


def planet_phase_for_mesh(z_ring: int, z_planet: int, ring_space_angle: float = 0.0) -> float:
    """Planet's own rotation (rad) that puts it in mesh at carrier angle 0.

    Conventions: ring centre O = (0, 0), fixed, with a tooth SPACE centred at polar angle
    ``ring_space_angle`` (0 for cadgen's ring: space on +x; pass ``pi / z_ring`` for a ring
    with a tooth on +x). The planet's own frame has a TOOTH centred on its +x axis. At carrier
    angle ``theta`` the planet centre is ``A = (R - r) e^{i theta}`` and the planet frame is
    rotated by ``phase - theta (z_ring - z_planet) / z_planet`` (rolling without slip; for the
    Cardan pair ``z_ring = 2 z_planet`` this is ``phase - theta``): a point at own-frame offset
    ``u`` sits at ``A + u e^{i phase} e^{-i theta}``.

    A ring space is on the line of centres when ``theta = ring_space_angle + 2 pi k / z_ring``;
    requiring a planet tooth there for every k gives ``phase = ring_space_angle * z_ring /
    z_planet`` (mod the planet's angular pitch). Returned in ``[0, 2 pi / z_planet)``.
    """
    if z_ring <= z_planet:
        raise ParameterError("z_ring", "z_ring must exceed z_planet")
    ph = ring_space_angle * z_ring / z_planet
    return float(ph % (2 * math.pi / z_planet))


def planet_pose(theta, *, module: float, z_ring: int, z_planet: int | None = None,
                ring_space_angle: float = 0.0):
    """Planet placement at carrier angles ``theta`` (rad, shape ``(n,)`` or scalar).

    Returns ``(centre, rotation)``: centre ``(n, 2)`` mm at ``(R - r) e^{i theta}`` and the
    planet frame's rotation ``(n,)`` rad (see :func:`planet_phase_for_mesh`).
    """
    z_planet = z_ring // 2 if z_planet is None else z_planet
    theta = np.asarray(theta, dtype=float)
    d = (z_ring - z_planet) * module / 2
    centre = np.stack([d * np.cos(theta), d * np.sin(theta)], axis=-1)
    rot = planet_phase_for_mesh(z_ring, z_planet, ring_space_angle) - theta * (z_ring - z_planet) / z_planet
    return centre, rot

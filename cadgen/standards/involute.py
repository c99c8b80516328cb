"""Involute spur-gear calculators for the Cardan pair (pure numpy; no CAD imports).

Conventions used everywhere in this module:

* lengths in mm, angles in radians (only ``GearPairSpec.pressure_angle_deg`` is in degrees);
* a gear's own frame has its centre at the origin and its first *lobe* centred on the +x axis.
  The lobe is the tooth of an external gear and the tooth **space** of an internal gear: an
  internal gear's space is bounded by the same involutes as the tooth of an external gear of
  the same tooth count. So the ring gear has a tooth SPACE centred on +x, the planet a TOOTH;
* "left" flank (``side=+1``) lies at positive polar angle of the lobe, "right" (``side=-1``)
  at negative polar angle;
* profile shift ``x`` follows KHK / ISO 21771 in the sign used for internal gears: positive
  ``x`` moves the whole profile radially *outward* (away from the axis) for both kinds,
  so an internal gear's space widens: ``e = m (pi/2 + 2 x tan alpha)``;
* circumferential backlash is an arc length on the (operating) pitch circle. It is made by
  thinning the planet tooth and widening the ring space, each measured as an arc on its own
  reference pitch circle (``ToothGeometry.thinning``).

Formulas: pitch radius ``m z / 2``, base radius ``r_p cos(alpha)``; a flank point at radius
``r`` has polar angle ``inv(phi) = tan(phi) - phi`` from the start of its involute, with
``cos(phi) = r_b / r``. Internal-pair formulas (operating pressure angle, contact ratio,
involute / trochoid / trimming interference) are those of the KHK technical reference and
of Colbourne, "The Geometry of Involute Gears".
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = [
    "inv",
    "inv_inverse",
    "pitch_radius",
    "base_radius",
    "tip_radius",
    "root_radius",
    "pressure_angle_at",
    "roll_angle_at",
    "involute_polar_angle",
    "tooth_thickness_pitch",
    "space_width_pitch",
    "tooth_thickness_at",
    "chordal_tooth_thickness_at",
    "space_width_at",
    "chordal_space_width_at",
    "split_backlash",
    "operating_pressure_angle_internal",
    "centre_distance_internal",
    "pressure_angle_at_centre_distance",
    "internal_pair_backlash",
    "contact_ratio_internal",
    "undercut_limit_teeth",
    "min_profile_shift_no_undercut",
    "is_undercut",
    "min_teeth_without_undercut",
    "InterferenceReport",
    "internal_interference",
    "ToothGeometry",
    "involute_flank_points",
    "involute_string_points",
    "GearPairSpec",
    "GearPairResult",
    "planet_phase_for_mesh",
    "planet_pose",
]

# --------------------------------------------------------------------------- basics


def inv(a):
    """Involute function ``tan(a) - a``; ``a`` in radians, scalar or array (same shape out).

    Below 0.02 rad the Taylor series is used (``tan a - a`` cancels catastrophically there)."""
    a = np.asarray(a, dtype=float)
    a2 = a * a
    series = a * a2 * (1 / 3 + a2 * (2 / 15 + a2 * (17 / 315 + a2 * (62 / 2835 + a2 * 1382 / 155925))))
    out = np.where(np.abs(a) < 0.02, series, np.tan(a) - a)
    return float(out) if out.ndim == 0 else out


def inv_inverse(y, *, tol: float = 1e-15, max_iter: int = 50):
    """Inverse of :func:`inv` on ``[0, pi/2)``: the angle ``a`` (rad) with ``tan a - a = y``.

    ``y >= 0``, scalar or array. Newton's method on ``tan a - a`` from the series start
    ``a0 = (3 y)^(1/3)`` (clipped below pi/2); converges to machine precision.
    """
    y = np.asarray(y, dtype=float)
    if np.any(y < 0) or np.any(~np.isfinite(y)):
        raise ValueError("inv_inverse: argument must be finite and >= 0")
    a = np.minimum(np.cbrt(3.0 * y), 1.5)
    # a better start for large y: atan(y + a) with a the previous guess
    a = np.where(y > 0.5, np.arctan(y + np.arctan(y + 1.0)), a)
    for _ in range(max_iter):
        t = np.tan(a)
        f = np.asarray(inv(a)) - y  # the series branch of inv avoids cancellation near 0
        step = np.where(y == 0, 0.0, f / np.maximum(t * t, 1e-300))  # d/da inv = tan^2 a
        a_new = np.clip(a - step, 0.0, np.pi / 2 - 1e-12)
        done = np.all(np.abs(a_new - a) <= tol * np.abs(a_new))
        a = a_new
        if done:
            break
    a = np.where(y == 0, 0.0, a)
    return float(a) if a.ndim == 0 else a


def pitch_radius(module: float, teeth: int) -> float:
    """Reference pitch radius ``m z / 2`` (mm)."""
    return module * teeth / 2.0


def base_radius(module: float, teeth: int, pressure_angle: float) -> float:
    """Base radius ``m z cos(alpha) / 2`` (mm); ``pressure_angle`` in rad."""
    return pitch_radius(module, teeth) * math.cos(pressure_angle)


def tip_radius(module: float, teeth: int, *, addendum_coef: float = 1.0,
               profile_shift: float = 0.0, internal: bool = False) -> float:
    """Tip radius (mm). External: ``r_p + m (h_a + x)``; internal (the inner circle of the
    ring's teeth): ``r_p - m (h_a - x)``."""
    r_p = pitch_radius(module, teeth)
    if internal:
        return r_p - module * (addendum_coef - profile_shift)
    return r_p + module * (addendum_coef + profile_shift)


def root_radius(module: float, teeth: int, *, dedendum_coef: float = 1.25,
                profile_shift: float = 0.0, internal: bool = False) -> float:
    """Root radius (mm). External: ``r_p - m (h_f - x)``; internal (outer circle of the
    ring's spaces): ``r_p + m (h_f + x)``."""
    r_p = pitch_radius(module, teeth)
    if internal:
        return r_p + module * (dedendum_coef + profile_shift)
    return r_p - module * (dedendum_coef - profile_shift)


def pressure_angle_at(r, r_b):
    """Profile pressure angle ``phi = acos(r_b / r)`` (rad) at radius ``r >= r_b``; array in,
    array out (nan below the base circle)."""
    r = np.asarray(r, dtype=float)
    with np.errstate(invalid="ignore"):
        out = np.where(r >= r_b, np.arccos(np.clip(r_b / r, -1.0, 1.0)), np.nan)
    return float(out) if out.ndim == 0 else out


def roll_angle_at(r, r_b):
    """Roll (unwinding) angle ``t = tan(phi) = sqrt((r/r_b)^2 - 1)`` (rad) of the involute
    point at radius ``r``; nan below the base circle."""
    r = np.asarray(r, dtype=float)
    with np.errstate(invalid="ignore"):
        out = np.where(r >= r_b, np.sqrt(np.maximum((r / r_b) ** 2 - 1.0, 0.0)), np.nan)
    return float(out) if out.ndim == 0 else out


def involute_polar_angle(r, r_b):
    """Polar angle (rad) of the involute point at radius ``r``, measured from the point where
    the involute leaves the base circle of radius ``r_b``: ``inv(acos(r_b / r))``."""
    phi = pressure_angle_at(r, r_b)
    return inv(phi)


# --------------------------------------------------------------------------- thickness


def tooth_thickness_pitch(module: float, pressure_angle: float, profile_shift: float = 0.0,
                          thinning: float = 0.0) -> float:
    """External tooth arc thickness on the reference pitch circle (mm):
    ``m (pi/2 + 2 x tan alpha) - thinning``."""
    return module * (math.pi / 2 + 2 * profile_shift * math.tan(pressure_angle)) - thinning


def space_width_pitch(module: float, pressure_angle: float, profile_shift: float = 0.0,
                      widening: float = 0.0) -> float:
    """Internal-gear space arc width on the reference pitch circle (mm):
    ``m (pi/2 + 2 x tan alpha) + widening``."""
    return module * (math.pi / 2 + 2 * profile_shift * math.tan(pressure_angle)) + widening


def _lobe_half_angle(r, module, teeth, pressure_angle, lobe_pitch_width):
    r_p = pitch_radius(module, teeth)
    r_b = r_p * math.cos(pressure_angle)
    return lobe_pitch_width / (2 * r_p) + inv(pressure_angle) - involute_polar_angle(r, r_b)


def tooth_thickness_at(r, module: float, teeth: int, pressure_angle: float,
                       profile_shift: float = 0.0, thinning: float = 0.0):
    """Arc tooth thickness (mm) of an external gear at radius ``r`` (>= base radius):
    ``2 r (s_p / (2 r_p) + inv(alpha) - inv(phi_r))``. Array in, array out."""
    s_p = tooth_thickness_pitch(module, pressure_angle, profile_shift, thinning)
    r = np.asarray(r, dtype=float)
    out = 2 * r * _lobe_half_angle(r, module, teeth, pressure_angle, s_p)
    return float(out) if np.ndim(out) == 0 else out


def chordal_tooth_thickness_at(r, module: float, teeth: int, pressure_angle: float,
                               profile_shift: float = 0.0, thinning: float = 0.0):
    """Chordal tooth thickness (mm) of an external gear at radius ``r``: ``2 r sin(psi_r)``."""
    s_p = tooth_thickness_pitch(module, pressure_angle, profile_shift, thinning)
    r = np.asarray(r, dtype=float)
    out = 2 * r * np.sin(_lobe_half_angle(r, module, teeth, pressure_angle, s_p))
    return float(out) if np.ndim(out) == 0 else out


def space_width_at(r, module: float, teeth: int, pressure_angle: float,
                   profile_shift: float = 0.0, widening: float = 0.0):
    """Arc space width (mm) of an internal gear at radius ``r`` (>= base radius)."""
    e_p = space_width_pitch(module, pressure_angle, profile_shift, widening)
    r = np.asarray(r, dtype=float)
    out = 2 * r * _lobe_half_angle(r, module, teeth, pressure_angle, e_p)
    return float(out) if np.ndim(out) == 0 else out


def chordal_space_width_at(r, module: float, teeth: int, pressure_angle: float,
                           profile_shift: float = 0.0, widening: float = 0.0):
    """Chordal space width (mm) of an internal gear at radius ``r``."""
    e_p = space_width_pitch(module, pressure_angle, profile_shift, widening)
    r = np.asarray(r, dtype=float)
    out = 2 * r * np.sin(_lobe_half_angle(r, module, teeth, pressure_angle, e_p))
    return float(out) if np.ndim(out) == 0 else out


def split_backlash(backlash: float, planet_share: float = 0.5) -> tuple[float, float]:
    """Split a circumferential backlash ``j`` (mm, arc on the pitch circle) into
    ``(planet tooth thinning, ring space widening)``, both arcs in mm on the reference pitch
    circles. ``planet_share`` in [0, 1] is the fraction taken by the planet."""
    if backlash < 0:
        raise ValueError(f"backlash must be >= 0 mm, got {backlash}")
    if not 0.0 <= planet_share <= 1.0:
        raise ValueError(f"planet_share must be in [0, 1], got {planet_share}")
    return backlash * planet_share, backlash * (1.0 - planet_share)


# --------------------------------------------------------------------------- internal pair


def operating_pressure_angle_internal(z_planet: int, z_ring: int, x_planet: float,
                                      x_ring: float, pressure_angle: float) -> float:
    """Zero-backlash operating pressure angle (rad) of an internal pair with shifts:
    ``inv(alpha_w) = 2 tan(alpha) (x_ring - x_planet) / (z_ring - z_planet) + inv(alpha)``."""
    if z_ring <= z_planet:
        raise ValueError("internal pair needs z_ring > z_planet")
    y = 2 * math.tan(pressure_angle) * (x_ring - x_planet) / (z_ring - z_planet) + inv(pressure_angle)
    if y < 0:
        raise ValueError("profile shifts give a negative inv(alpha_w); no operating pressure angle")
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
        raise ValueError(f"centre distance {centre_distance} mm too small for the base circles")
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
        raise ValueError("pair needs an external planet and an internal ring")
    if not math.isclose(planet.module, ring.module) or not math.isclose(
            planet.pressure_angle, ring.pressure_angle):
        raise ValueError("planet and ring must share module and pressure angle")


# --------------------------------------------------------------------------- undercut


def undercut_limit_teeth(pressure_angle: float, addendum_coef: float = 1.0) -> float:
    """Theoretical least tooth count of an unshifted external gear cut by a rack without
    undercut: ``2 h_a / sin^2(alpha)`` (17.097 at 20 degrees)."""
    return 2 * addendum_coef / math.sin(pressure_angle) ** 2


def min_profile_shift_no_undercut(teeth: int, pressure_angle: float,
                                  addendum_coef: float = 1.0) -> float:
    """Least profile shift coefficient without rack-cutter undercut:
    ``x_min = h_a - z sin^2(alpha) / 2`` (negative for large gears)."""
    return addendum_coef - teeth * math.sin(pressure_angle) ** 2 / 2


#: accepted undercut depth (in modules): the practical "17 teeth at 20 degrees" rule keeps
#: z = 17, whose x_min is 0.0057 (an undercut of 0.0057 m).
UNDERCUT_TOLERANCE = 0.01


def is_undercut(teeth: int, pressure_angle: float, profile_shift: float = 0.0,
                addendum_coef: float = 1.0, tol: float = UNDERCUT_TOLERANCE) -> bool:
    """True when ``x < x_min - tol`` (undercut deeper than ``tol`` modules)."""
    return profile_shift < min_profile_shift_no_undercut(teeth, pressure_angle, addendum_coef) - tol


def min_teeth_without_undercut(pressure_angle: float, addendum_coef: float = 1.0,
                               tol: float = UNDERCUT_TOLERANCE) -> int:
    """Smallest unshifted tooth count that :func:`is_undercut` accepts (17 at 20 degrees)."""
    z = 3
    while is_undercut(z, pressure_angle, 0.0, addendum_coef, tol):
        z += 1
    return z


# --------------------------------------------------------------------------- geometry object


@dataclass(frozen=True, kw_only=True)
class ToothGeometry:
    """One gear's tooth geometry (mm, rad). ``internal=True`` for the ring.

    ``thinning`` is the arc (mm, on the reference pitch circle) by which the planet's tooth is
    made thinner, or by which the ring's space is made wider, for backlash.
    ``root_fillet_coef`` (in modules) is the fillet radius between the radial root segment
    and the root circle of an external gear whose root circle lies below its base circle.
    """

    module: float
    teeth: int
    pressure_angle: float
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25
    thinning: float = 0.0
    internal: bool = False
    root_fillet_coef: float = 0.0

    def __post_init__(self):
        if not (self.module > 0 and math.isfinite(self.module)):
            raise ValueError(f"module must be > 0 mm, got {self.module}")
        if int(self.teeth) != self.teeth or self.teeth < 4:
            raise ValueError(f"teeth must be an integer >= 4, got {self.teeth}")
        if not 0 < self.pressure_angle < math.radians(45):
            raise ValueError(f"pressure angle must be in (0, 45) degrees, got "
                             f"{math.degrees(self.pressure_angle)}")
        if self.addendum_coef <= 0 or self.dedendum_coef <= 0:
            raise ValueError("addendum and dedendum coefficients must be > 0")
        if self.root_fillet_coef < 0:
            raise ValueError("root_fillet_coef must be >= 0")
        if self.tip_half_angle <= 0:
            raise ValueError(f"{'space' if self.internal else 'tooth'} is pointed at its "
                             f"tip circle (tip width {self.tip_width:.4f} mm): lower the "
                             "addendum or the profile shift")
        if self.internal:
            if self.tip_radius < self.base_radius:
                raise ValueError(
                    f"internal gear tip circle r_a={self.tip_radius:.3f} mm lies inside its base "
                    f"circle r_b={self.base_radius:.3f} mm (involute interference; needs about "
                    f"z >= {math.ceil(2 * (self.addendum_coef - self.profile_shift) / (1 - math.cos(self.pressure_angle)))})")
            if self.lobe_half_angle(self.root_radius) <= 0:
                raise ValueError("ring space is pointed before the root circle")
        else:
            if self.root_radius <= 0:
                raise ValueError("root circle radius <= 0")
            if self.tooth_at_root_half_angle >= math.pi / self.teeth:
                raise ValueError("teeth overlap at the root circle: too few teeth or too much shift")

    # radii
    @property
    def pitch_radius(self) -> float:
        return pitch_radius(self.module, self.teeth)

    @property
    def base_radius(self) -> float:
        return base_radius(self.module, self.teeth, self.pressure_angle)

    @property
    def tip_radius(self) -> float:
        return tip_radius(self.module, self.teeth, addendum_coef=self.addendum_coef,
                          profile_shift=self.profile_shift, internal=self.internal)

    @property
    def root_radius(self) -> float:
        return root_radius(self.module, self.teeth, dedendum_coef=self.dedendum_coef,
                           profile_shift=self.profile_shift, internal=self.internal)

    @property
    def angular_pitch(self) -> float:
        return 2 * math.pi / self.teeth

    @property
    def lobe_pitch_width(self) -> float:
        """Arc width (mm) on the reference pitch circle of the lobe (tooth or ring space)."""
        if self.internal:
            return space_width_pitch(self.module, self.pressure_angle, self.profile_shift, self.thinning)
        return tooth_thickness_pitch(self.module, self.pressure_angle, self.profile_shift, self.thinning)

    def lobe_half_angle(self, r):
        """Half angle (rad) of the lobe at radius ``r`` (>= base radius): the flank point at
        ``r`` lies at polar angle ``+-lobe_half_angle(r)``. Array in, array out."""
        return _lobe_half_angle(r, self.module, self.teeth, self.pressure_angle, self.lobe_pitch_width)

    @property
    def base_half_angle(self) -> float:
        """Lobe half angle (rad) at the base circle, where the involutes start."""
        return self.lobe_pitch_width / (2 * self.pitch_radius) + inv(self.pressure_angle)

    @property
    def tip_half_angle(self) -> float:
        return float(self.lobe_half_angle(self.tip_radius))

    @property
    def tip_width(self) -> float:
        """Arc width (mm) of the lobe at the tip circle."""
        return 2 * self.tip_radius * self.tip_half_angle

    @property
    def tooth_at_root_half_angle(self) -> float:
        """External gear: tooth half angle (rad) where the flank meets the root region."""
        r = max(self.root_radius, self.base_radius)
        return float(self.lobe_half_angle(r))

    @property
    def flank_radii(self) -> tuple[float, float]:
        """(inner, outer) radius (mm) of the involute part of each flank."""
        if self.internal:
            return self.tip_radius, self.root_radius
        return max(self.base_radius, self.root_radius), self.tip_radius

    def tooth_thickness(self, r):
        """Arc width (mm) of the *material* tooth at radius ``r`` (both kinds)."""
        r = np.asarray(r, dtype=float)
        lobe = 2 * r * self.lobe_half_angle(r)
        return 2 * np.pi * r / self.teeth - lobe if self.internal else lobe

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(pitch_radius=self.pitch_radius, base_radius=self.base_radius,
                 tip_radius=self.tip_radius, root_radius=self.root_radius,
                 tip_width=self.tip_width)
        return d


def involute_flank_points(geom: ToothGeometry, side: int = 1, n: int = 50, *,
                          r_start: float | None = None, r_end: float | None = None,
                          lobe_index: int = 0) -> np.ndarray:
    """Exact points (mm), shape ``(n, 2)``, of one involute flank in the gear's own frame.

    ``side=+1``: the lobe's left flank (positive polar angle), ``-1``: right flank. The lobe
    ``lobe_index`` is centred at polar angle ``lobe_index * 2 pi / z`` (a tooth of an external
    gear, a space of an internal gear). Points run from ``r_start`` to ``r_end`` (default: the
    involute part of the flank, :attr:`ToothGeometry.flank_radii`) and are spaced uniformly in
    the roll angle ``t = sqrt((r/r_b)^2 - 1)``.
    """
    if side not in (1, -1):
        raise ValueError("side must be +1 (left) or -1 (right)")
    if n < 2:
        raise ValueError("n must be >= 2")
    r0, r1 = geom.flank_radii
    r0 = r0 if r_start is None else r_start
    r1 = r1 if r_end is None else r_end
    rb = geom.base_radius
    if min(r0, r1) < rb * (1 - 1e-12):
        raise ValueError("flank radii must be >= the base radius")
    t = np.linspace(roll_angle_at(max(r0, rb), rb), roll_angle_at(max(r1, rb), rb), n)
    r = rb * np.sqrt(1 + t * t)
    ang = side * geom.lobe_half_angle(r) + lobe_index * geom.angular_pitch
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def involute_string_points(r_b: float, t, start_angle: float = 0.0, sense: int = 1) -> np.ndarray:
    """Involute by the unwinding-string construction (independent of :func:`inv`).

    A taut string leaves the base circle (radius ``r_b``) at polar angle ``start_angle``; when
    unwound by roll angle ``t`` (rad, array shape ``(n,)``) its end sits at the tangent point
    ``T = r_b u(start + sense t)`` plus the tangent vector of length ``r_b t`` pointing back
    along the unwound arc. ``sense=+1`` unwinds counter-clockwise (the curve's polar angle
    grows with ``t``). Returns ``(n, 2)`` mm.
    """
    t = np.asarray(t, dtype=float)
    b = start_angle + sense * t
    tx, ty = r_b * np.cos(b), r_b * np.sin(b)
    # unit tangent of the circle at b pointing backwards (towards the start of the string)
    dx, dy = sense * np.sin(b), -sense * np.cos(b)
    return np.column_stack([tx + r_b * t * dx, ty + r_b * t * dy])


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
            raise ValueError(f"module must be > 0 mm, got {self.module}")
        if int(self.z_ring) != self.z_ring or self.z_ring % 2:
            raise ValueError(f"z_ring must be an even integer (planet has z_ring/2 teeth), got {self.z_ring}")
        if self.z_ring < 8:
            raise ValueError(f"z_ring must be >= 8, got {self.z_ring}")
        if not 0 < self.pressure_angle_deg < 45:
            raise ValueError(f"pressure_angle_deg must be in (0, 45), got {self.pressure_angle_deg}")
        if self.backlash < 0:
            raise ValueError(f"backlash must be >= 0 mm, got {self.backlash}")
        if (not self.allow_undercut
                and is_undercut(self.z_planet, self.pressure_angle, self.profile_shift, self.addendum_coef)):
            xmin = min_profile_shift_no_undercut(self.z_planet, self.pressure_angle, self.addendum_coef)
            raise ValueError(f"planet with {self.z_planet} teeth is undercut at profile shift "
                             f"{self.profile_shift}: needs profile_shift >= {xmin:.3f}")
        # building the geometries runs their own checks; then the pair's interference checks
        rep = internal_interference(self.planet, self.ring, self.centre_distance)
        if not rep.ok:
            raise ValueError("gear pair interferes: " + "; ".join(rep.failures()))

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
        raise ValueError("z_ring must exceed z_planet")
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

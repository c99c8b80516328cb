"""Involute spur-gear formulas and one gear's tooth geometry (pure numpy; no CAD imports).

Knows: the involute function, radii, tooth and space widths, the backlash split, undercut, and
:class:`ToothGeometry` with its exact flank points. The internal pair (ring and planet together,
interference, :class:`~cadgen.standards.gear_pair.GearPairSpec`, phase) is
:mod:`cadgen.standards.gear_pair`. Imports numpy and the ground floor (:mod:`cadgen.errors`):
a parameter out of its domain raises :class:`cadgen.errors.ParameterError` naming it.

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
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError

__all__ = [
    "root_fillet_radius",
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
    "undercut_limit_teeth",
    "min_profile_shift_no_undercut",
    "is_undercut",
    "min_teeth_without_undercut",
    "ToothGeometry",
    "involute_flank_points",
    "involute_string_points",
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
        raise ParameterError("y", "inv_inverse: argument must be finite and >= 0")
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
        raise ParameterError("backlash", f"backlash must be >= 0 mm, got {backlash}")
    if not 0.0 <= planet_share <= 1.0:
        raise ParameterError("planet_share", f"planet_share must be in [0, 1], got {planet_share}")
    return backlash * planet_share, backlash * (1.0 - planet_share)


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
            raise ParameterError("module", f"module must be > 0 mm, got {self.module}")
        if int(self.teeth) != self.teeth or self.teeth < 4:
            raise ParameterError("teeth", f"teeth must be an integer >= 4, got {self.teeth}")
        if not 0 < self.pressure_angle < math.radians(45):
            raise ParameterError("pressure_angle", f"pressure angle must be in (0, 45) degrees, got "
                             f"{math.degrees(self.pressure_angle)}")
        if self.addendum_coef <= 0 or self.dedendum_coef <= 0:
            raise ParameterError("addendum_coef", "addendum and dedendum coefficients must be > 0")
        if self.root_fillet_coef < 0:
            raise ParameterError("root_fillet_coef", "root_fillet_coef must be >= 0")
        if self.tip_half_angle <= 0:
            raise ParameterError("profile_shift", f"{'space' if self.internal else 'tooth'} is pointed at its "
                             f"tip circle (tip width {self.tip_width:.4f} mm): lower the "
                             "addendum or the profile shift")
        if self.internal:
            if self.tip_radius < self.base_radius:
                raise ParameterError(
                    "addendum_coef",
                    f"internal gear tip circle r_a={self.tip_radius:.3f} mm lies inside its base "
                    f"circle r_b={self.base_radius:.3f} mm (involute interference; needs about "
                    f"z >= {math.ceil(2 * (self.addendum_coef - self.profile_shift) / (1 - math.cos(self.pressure_angle)))})")
            if self.lobe_half_angle(self.root_radius) <= 0:
                raise ParameterError("profile_shift", "ring space is pointed before the root circle")
        else:
            if self.root_radius <= 0:
                raise ParameterError("teeth", "root circle radius <= 0")
            if self.tooth_at_root_half_angle >= math.pi / self.teeth:
                raise ParameterError("profile_shift", "teeth overlap at the root circle: too few teeth or too much shift")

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
        raise ParameterError("side", "side must be +1 (left) or -1 (right)")
    if n < 2:
        raise ParameterError("n", "n must be >= 2")
    r0, r1 = geom.flank_radii
    r0 = r0 if r_start is None else r_start
    r1 = r1 if r_end is None else r_end
    rb = geom.base_radius
    if min(r0, r1) < rb * (1 - 1e-12):
        raise ParameterError("r_start", "flank radii must be >= the base radius")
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


def root_fillet_radius(g: "ToothGeometry") -> float:
    """The planet's usable root fillet radius (mm): ``root_fillet_coef`` modules, shrunk below
    the largest fillet that fits between the root circle, the base circle and the next tooth
    space, 0 when none (the planet solid, the report's 2D teeth and the tooth-root rating all
    use this one rule)."""
    rf, rb = g.root_radius, g.base_radius
    if g.root_fillet_coef <= 0 or rf >= rb:
        return 0.0
    s = math.sin(math.pi / g.teeth - g.base_half_angle)
    limit = min((rb * rb - rf * rf) / (2 * rf), rf * s / (1 - s))
    rho = min(g.root_fillet_coef * g.module, 0.999 * limit)
    return rho if rho > 1e-3 else 0.0

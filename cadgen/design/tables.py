"""The optional design tables beyond [linkage] and [motion]: [hardware], [gears], [checks], [load].

Each table is a frozen, keyword-only dataclass (:class:`Hardware`, :class:`Gears`,
:class:`Checks`) whose fields declare, once, their type, default and value check (the field's
metadata, see :func:`key`); :data:`TABLE_KEYS` is derived from them (name -> {key: (check,
default)}, what the loader and ``cadgen sweep --vary`` read). :func:`check_tables` holds the
cross-table rules. Every key is documented in docs/hardware.md. Lengths in mm, angles in
degrees, density in g/cm^3.

Knows: the tables' keys and their rules. Imports :mod:`cadgen.design.values`, the standards
(ISO fits, involute gear pair) and the ground floor; never :mod:`cadgen.design.schema` (which
imports this module) and no CAD.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from typing import Any, Callable

from ..errors import DesignError, ParameterError
from ..standards import fits
from ..standards.gear_pair import GearPairSpec
from ..standards.involute import is_undercut, min_profile_shift_no_undercut
from .values import boolean, count, nonneg, number, pair, poses_count, positive, string


# ----------------------------------------------------------------------------- table-only checks
def fit_text(key: str, v: Any) -> str:
    """'clearance' or an ISO 286 fit like 'H7/g6'."""
    s = string(key, v)
    if s == "clearance":
        return s
    try:
        fits.parse_fit(s)
    except ValueError as exc:
        raise DesignError(key, f"{exc} (or 'clearance' to use hardware.hole_clearance)") from None
    return s


#: the links a four-bar stacks (hardware.layer_order names them)
FOURBAR_LINKS = ("crank", "walker", "coupler")
#: joints whose pin hardware.pin_extension may lengthen, per linkage kind
EXTENDABLE_PINS = {"fourbar": ("A0", "B0", "A", "B"), "cardan": ("O", "A")}


def layer_order(key: str, v: Any):
    """"auto", or the links bottom-up: each entry a link name or a list of link names that share
    one layer, e.g. ["walker", "crank", "coupler"] or [["crank", "walker"], "coupler"]."""
    if v == "auto":
        return v
    if not isinstance(v, list) or not v:
        raise DesignError(key, f'must be "auto" or a list of the links bottom-up, e.g. '
                               f'["crank", "walker", "coupler"], got {v!r}')
    out = []
    for k, e in enumerate(v):
        names = e if isinstance(e, list) else [e]
        if not names or not all(isinstance(n, str) for n in names):
            raise DesignError(f"{key}[{k}]", f"must be a link name or a list of link names, got {e!r}")
        out.append(tuple(names))
    return tuple(out)


def pin_extension(key: str, v: Any) -> dict:
    """{joint: extra length (mm) at the pin's top end}, e.g. {A0 = 10.0}."""
    if not isinstance(v, dict):
        raise DesignError(key, f"must be a table of joint = mm, e.g. {{A0 = 10.0}}, got {v!r}")
    return {str(j): nonneg(f"{key}.{j}", x) for j, x in v.items()}


#: the joint kinds (hardware.joint) and the input drives (hardware.drive)
JOINT_KINDS = ("pin_ring", "plain", "shoulder_screw")
DRIVE_KINDS = ("key", "dflat")
SHAFT_SUPPORTS = ("bearing", "plain")


def one_of(choices: tuple[str, ...]) -> Callable[[str, Any], str]:
    """A check: the value is one of ``choices`` (the message lists them)."""
    def check(key: str, v: Any) -> str:
        if v not in choices:
            raise DesignError(key, f"unknown {key.split('.')[-1]} {v!r} (use one of "
                                   f"{', '.join(repr(c) for c in choices)})")
        return v
    return check


def metric_size(key: str, v: Any) -> str:
    """A metric coarse thread size, e.g. "M4" (checked against the standard's tables)."""
    from ..standards.elements import thread_of
    s = string(key, v)
    try:
        thread_of(s, key)
    except ParameterError as exc:
        raise DesignError(key, exc.message) from None
    return s


def auto_or_positive(key: str, v: Any):
    return v if v == "auto" else positive(key, v)


def iso2768_class(key: str, v: Any) -> str:
    """An ISO 2768-1 general tolerance class for lengths: "f", "m", "c" or "v"."""
    if v not in ("f", "m", "c", "v"):
        raise DesignError(key, f'must be an ISO 2768-1 class "f", "m", "c" or "v", got {v!r}')
    return v


def sheet(key: str, v: Any) -> tuple[float, float]:
    """[width, height] of a stock sheet (mm), both > 0."""
    w, h = pair(key, v)
    if w <= 0 or h <= 0:
        raise DesignError(key, f"must be [width, height] > 0 mm, got {v!r}")
    return (w, h)


def tolerance_basis(key: str, v: Any) -> str:
    """What checks.tracer_tolerance is held to: the worst case or the statistical (3 sigma) figure."""
    if v not in ("worst_case", "statistical"):
        raise DesignError(key, f'must be "worst_case" or "statistical", got {v!r}')
    return v


def up_down(key: str, v: Any) -> str:
    if v not in ("up", "down"):
        raise DesignError(key, f'must be "up" or "down", got {v!r}')
    return v


def plate_size(key: str, v: Any) -> tuple[float, float]:
    """[width, height] of the base plate (mm), or [0, 0]: sized around the pivots."""
    w, h = pair(key, v)
    if (w, h) != (0.0, 0.0) and (w <= 0 or h <= 0):
        raise DesignError(key, f"must be [width, height] > 0 mm (or [0, 0]: sized to the "
                               f"pivots), got [{w:g}, {h:g}]")
    return (w, h)


def keepout_boxes(key: str, v: Any) -> tuple:
    """A list of [xmin, ymin, xmax, ymax] boxes (mm, plate frame)."""
    if not isinstance(v, list):
        raise DesignError(key, f"must be a list of [xmin, ymin, xmax, ymax] boxes, got {v!r}")
    out = []
    for i, b in enumerate(v):
        if not isinstance(b, list) or len(b) != 4:
            raise DesignError(f"{key}[{i}]", f"must be [xmin, ymin, xmax, ymax] (mm), got {b!r}")
        x0, y0, x1, y1 = (number(f"{key}[{i}][{j}]", x) for j, x in enumerate(b))
        if x1 <= x0 or y1 <= y0:
            raise DesignError(f"{key}[{i}]", f"is an empty box: {b!r}")
        out.append((x0, y0, x1, y1))
    return tuple(out)


# ----------------------------------------------------------------------------- the tables
def key(check: Callable[[str, Any], Any], default: Any):
    """A table field: its value check and default, declared once."""
    if isinstance(default, dict):
        return dataclasses.field(default_factory=dict, metadata={"check": check, "default": default})
    return dataclasses.field(default=default, metadata={"check": check, "default": default})


class _Table:
    """What the three tables share: their key table and their plain-dict form."""

    @classmethod
    def keys(cls) -> dict[str, tuple[Callable, Any]]:
        """{key: (check, default)} in declaration order."""
        return {f.name: (f.metadata["check"], f.metadata["default"]) for f in fields(cls)}

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True, kw_only=True)
class Hardware(_Table):
    material: str = key(string, "aluminium 6082")
    density: float = key(positive, 2.70)                 # g/cm^3
    pin_material: str = key(string, "steel")             # pins and shafts
    pin_density: float = key(positive, 7.85)             # g/cm^3
    link_thickness: float = key(positive, 4.0)           # stock of links, carrier, tracer plate
    link_width: float = key(positive, 8.0)               # web width of two-joint links (<= boss)
    boss_diameter: float = key(positive, 12.0)           # boss around every pin bore of a link
    hub_diameter: float = key(positive, 16.0)            # input hub (crank at A0, carrier at O)
    pin_diameter: float = key(positive, 4.0)             # nominal joint pin diameter
    shaft_diameter: float = key(positive, 6.0)           # nominal input shaft diameter
    fit: str = key(fit_text, "H7/g6")                    # ISO 286 running fit, or "clearance"
    hole_clearance: float = key(nonneg, 0.2)             # diametral clearance when fit = "clearance"
    center_distance_tol: float = key(nonneg, 0.02)       # +- on every link's bore centre distance
    min_wall: float = key(positive, 1.5)                 # least material around a bore
    layer_gap: float = key(positive, 2.0)                # axial gap between stacked parts
    fillet_radius: float = key(nonneg, 3.0)              # fillets between link web and bosses
    spacer_diameter: float = key(positive, 8.0)          # outer diameter of spacers and washers
    pin_protrusion: float = key(nonneg, 0.5)             # pin end beyond the outermost joined part
    tracer_pin: str = key(up_down, "up")                 # the stylus points up or down
    tracer_pin_length: float = key(positive, 15.0)       # stylus length beyond the tracer's part
    shaft_extension: float = key(positive, 15.0)         # input shaft length below the base
    base_thickness: float = key(positive, 6.0)
    base_margin: float = key(positive, 12.0)             # base beyond pivots / ring flange
    mount_hole_diameter: float = key(positive, 5.5)      # base mounting holes (M5 clearance)
    plate_screw_diameter: float = key(positive, 2.7)     # screws fixing the tracer plate (M2.5)
    layer_order: Any = key(layer_order, "auto")          # four-bar links bottom-up, or "auto"
    pin_extension: dict = key(pin_extension, {})         # {joint: mm} extra pin length at its top
    plate_size: tuple[float, float] = key(plate_size, (0.0, 0.0))   # base plate W x H (0: auto)
    plate_origin: tuple[float, float] = key(pair, (0.0, 0.0))       # A0 / O on the plate (mm)
    plate_angle_deg: float = key(number, 0.0)            # linkage x axis on the plate (deg)
    plate_keepout: tuple = key(keepout_boxes, ())        # plate-frame boxes no part may enter
    # ---- machine elements (docs/hardware.md, "Machine elements")
    joint: str = key(one_of(JOINT_KINDS), "pin_ring")    # pins held by DIN 471 rings, or plain pins
    fixed_fit: str = key(fit_text, "H7/p6")              # a pin held in its member (base, stylus)
    shoulder_play: float = key(nonneg, 0.1)              # axial running play on a shoulder screw (mm)
    hub_fit: str = key(fit_text, "H7/k6")                # the input hub on its shaft
    drive: str = key(one_of(DRIVE_KINDS), "key")         # DIN 6885 key, or D-flat + set screw
    shaft_support: str = key(one_of(SHAFT_SUPPORTS), "bearing")   # ball bearing in the base, or its bore
    hub_length: float = key(positive, 12.0)              # input hub length along the shaft
    key_length: Any = key(auto_or_positive, "auto")      # DIN 6885 key length, or the longest that fits
    key_pressure: float = key(positive, 50.0)            # allowable key flank pressure (N/mm^2)
    set_screw: str = key(metric_size, "M3")              # ISO 4029 set screw in the hub
    ring_bolt: str = key(metric_size, "M4")              # Cardan ring flange: ISO 4762 + 7089 + 4032
    plate_screw: str = key(metric_size, "M2.5")          # tracer plate into tapped planet holes
    mount_screw: str = key(metric_size, "M5")            # base mounting screws (optional in the BOM)
    general_tolerance: str = key(iso2768_class, "m")     # ISO 2768-1 class of untoleranced sizes
    ream_allowance: float = key(positive, 0.2)           # diametral stock left in a hole to ream
    sheet_size: tuple[float, float] = key(sheet, (500.0, 300.0))  # stock sheet for nesting
    nest_spacing: float = key(nonneg, 3.0)               # least gap between nested parts and edge


@dataclass(frozen=True, kw_only=True)
class Gears(_Table):
    pressure_angle_deg: float = key(positive, 20.0)
    face_width: float = key(positive, 8.0)
    backlash: float = key(nonneg, 0.1)                   # circumferential, at the pitch circle (mm)
    planet_share: float = key(nonneg, 0.5)               # share of the backlash taken by the planet
    profile_shift: float = key(number, 0.0)              # x (same on ring and planet)
    addendum_coef: float = key(positive, 1.0)
    dedendum_coef: float = key(positive, 1.25)
    planet_root_fillet_coef: float = key(nonneg, 0.2)
    rim_thickness: float = key(positive, 5.0)            # ring material beyond its root circle
    flange_thickness: float = key(positive, 4.0)         # ring mounting flange
    flange_width: float = key(positive, 12.0)            # flange radial width beyond the rim
    bolt_count: int = key(count, 6)
    bolt_hole_diameter: float = key(positive, 4.5)
    allow_undercut: bool = key(boolean, False)
    planet_phase_teeth: float = key(number, 0.0)         # extra planet phase in tooth pitches


@dataclass(frozen=True, kw_only=True)
class Checks(_Table):
    samples: int = key(poses_count, 360)                 # poses the motion checker samples
    min_clearance: float = key(nonneg, 0.2)              # least gap between parts not joined
    min_backlash: float = key(nonneg, 0.01)              # least gear backlash over the motion
    max_backlash: float = key(positive, 0.5)             # largest gear backlash over the motion
    max_interference_volume: float = key(nonneg, 0.0)    # allowed overlap of two parts (mm^3)
    transmission_angle: tuple[float, float] = key(pair, (0.0, 180.0))  # [min, max] (deg)
    tracer_tolerance: float = key(nonneg, 0.0)           # straightness + joint play budget (mm)
    tolerance_basis: str = key(tolerance_basis, "worst_case")  # or "statistical" (3 sigma)
    mesh_linear: float = key(positive, 0.01)             # STL/3MF chordal tolerance (mm)
    mesh_angular_deg: float = key(positive, 5.0)         # STL/3MF angular tolerance (deg)
    min_safety: float = key(nonneg, 0.0)                 # least static and fatigue safety (0: off)
    min_drive_torque: float = key(nonneg, 0.25)          # least torque the input drive holds (N m)


def window(key: str, v: Any):
    """"motion" (the design's crank interval) or [start, end] crank angles (deg), start < end."""
    if v == "motion":
        return v
    lo, hi = pair(key, v)
    if not lo < hi <= lo + 360.0:
        raise DesignError(key, f'must be "motion" or [start, end] deg with start < end <= start + 360, '
                               f"got [{_f(lo)}, {_f(hi)}]")
    return (lo, hi)


def gravity(key: str, v: Any):
    """"off", or the acceleration of gravity [gx, gy, gz] (m/s^2) in the design's world frame
    (z up from the base plate)."""
    if v == "off":
        return v
    if not isinstance(v, list) or len(v) != 3:
        raise DesignError(key, f'must be "off" or [gx, gy, gz] in m/s^2, e.g. [0, 0, -9.81], got {v!r}')
    return tuple(number(f"{key}[{i}]", x) for i, x in enumerate(v))


def fraction(key: str, v: Any) -> float:
    x = nonneg(key, v)
    if x >= 1:
        raise DesignError(key, f"must be in [0, 1), got {_f(x)}")
    return x


@dataclass(frozen=True, kw_only=True)
class Load(_Table):
    """The [load] table: speed, process force, gravity, friction, duty (docs/loads.md)."""

    crank_speed_rpm: float = key(nonneg, 540.0)          # constant input speed (ISO 500: 540, 1000)
    force: tuple[float, float] = key(pair, (0.0, 0.0))   # constant force on the tracer [Fx, Fy] (N)
    work_force: float = key(nonneg, 0.0)                 # force against the tracer's velocity (N)
    work_window_deg: Any = key(window, "motion")         # crank interval of the work stroke
    gravity: Any = key(gravity, (0.0, 0.0, -9.81))       # [gx, gy, gz] m/s^2, or "off"
    friction: float = key(fraction, 0.0)                 # joint friction coefficient (Coulomb)
    duty_cycles: float = key(positive, 1e7)              # load cycles over the life (fatigue)
    flywheel_coefficient: float = key(positive, 0.02)    # speed fluctuation (w_max - w_min) / w_mean


#: table name -> its dataclass, in file order
TABLE_TYPES: dict[str, type[_Table]] = {"hardware": Hardware, "gears": Gears, "checks": Checks,
                                        "load": Load}
#: table name -> {key: (check, default)}
TABLE_KEYS: dict[str, dict[str, tuple[Callable, Any]]] = {n: t.keys() for n, t in TABLE_TYPES.items()}


# ----------------------------------------------------------------------------- derived sizes
def fitted(hw: Hardware, nominal: float, fit: str | None = None) -> tuple[float, float]:
    """(bore, pin) diameters (mm) for a joint of nominal size under ``fit`` (default
    hardware.fit).

    ISO fit: each at the middle of its tolerance zone. "clearance": the pin at nominal, the bore
    at nominal + hole_clearance.
    """
    fit = hw.fit if fit is None else fit
    if fit == "clearance":
        return nominal + hw.hole_clearance, nominal
    ft = fits.fit(fit, nominal)
    return ft.hole.mean, ft.shaft.mean


def bore(hw: Hardware) -> float:
    return fitted(hw, hw.pin_diameter)[0]


def shaft_bore(hw: Hardware) -> float:
    return fitted(hw, hw.shaft_diameter)[0]


def gear_pair(linkage, g: Gears) -> GearPairSpec:
    """The Cardan gear pair of a Cardan linkage spec and its [gears] table."""
    return GearPairSpec(module=linkage.module, z_ring=linkage.ring_teeth,
                        pressure_angle_deg=g.pressure_angle_deg, backlash=g.backlash,
                        planet_share=g.planet_share, profile_shift=g.profile_shift,
                        addendum_coef=g.addendum_coef, dedendum_coef=g.dedendum_coef,
                        planet_root_fillet_coef=g.planet_root_fillet_coef,
                        allow_undercut=g.allow_undercut)


# ----------------------------------------------------------------------------- validators
def _f(x: float) -> str:
    return f"{x:.4g}"


def check_elements(kind: str, hw: Hardware) -> None:
    """The machine elements exist in their standards' tables for this design's sizes: the DIN
    6885 key (or the set screw) of the shaft, a key length that fits the hub, the DIN 471 rings
    of pins and shaft. DesignError names the key and the nearest valid values."""
    from ..standards import elements as el
    for fk, names in (("fixed_fit", ("pin_diameter",)), ("hub_fit", ("shaft_diameter",))):
        f = getattr(hw, fk)
        if hw.joint == "plain" or f == "clearance":
            continue
        for name in names:
            try:
                fits.fit(f, getattr(hw, name))
            except ValueError as exc:
                raise DesignError(f"hardware.{fk}", f"{exc} (for hardware.{name})") from None
    try:
        el.thread_of(hw.set_screw, "hardware.set_screw")
        if hw.drive == "key":
            k = el.parallel_key(hw.shaft_diameter, "hardware.shaft_diameter")
            lengths = el.key_lengths(k.b)
            if hw.key_length == "auto":
                if not any(x <= hw.hub_length - 1.0 + 1e-9 for x in lengths):
                    raise DesignError("hardware.hub_length",
                                      f"{_f(hw.hub_length)} mm is too short for the shortest DIN 6885 "
                                      f"{k.b:g}x{k.h:g} key ({lengths[0]} mm) with 0.5 mm to each hub "
                                      f"face: set hardware.hub_length >= {lengths[0] + 1:g}")
            else:
                if not any(abs(hw.key_length - x) < 1e-9 for x in lengths):
                    raise DesignError("hardware.key_length",
                                      f"{_f(hw.key_length)} mm is not a DIN 6885 length for a "
                                      f"{k.b:g}x{k.h:g} key (nearest: {el.nearest(hw.key_length, lengths)})")
                if hw.key_length > hw.hub_length - 1.0 + 1e-9:
                    raise DesignError("hardware.key_length",
                                      f"{_f(hw.key_length)} mm does not fit the {_f(hw.hub_length)} mm "
                                      f"hub with 0.5 mm to each face (hardware.hub_length; valid lengths: "
                                      f"{', '.join(str(x) for x in lengths if x <= hw.hub_length - 1.0) or 'none'})")
        elif hw.set_screw not in el.SET_SCREW_TEST_TORQUE:
            raise DesignError("hardware.set_screw", f"{hw.set_screw} has no tabulated ISO 898-5 test "
                                                    f"torque (nearest: {el.nearest(hw.set_screw, el.SET_SCREW_TEST_TORQUE)})")
        if hw.joint == "pin_ring":
            el.ring_groove(hw.pin_diameter, "hardware.pin_diameter")
        if hw.joint == "shoulder_screw":
            if kind != "fourbar":
                raise DesignError("hardware.joint", f'"shoulder_screw" is built for four-bar joints '
                                                    f'only; a {kind} design uses "pin_ring" or "plain"')
            sc = el.shoulder_screw(hw.pin_diameter, "hardware.pin_diameter")
            try:
                el.locknut(sc.size, "hardware.pin_diameter")
            except ParameterError:
                ok = [f"{x:g}" for x in sorted(float(r["iso7379:ds"]) for r in
                                                  el.table("shoulder_screw.csv").values())
                      if el.shoulder_screw(x).size in el.LOCKNUT_ISO10511]
                raise DesignError("hardware.pin_diameter",
                                  f"{hw.pin_diameter:g} mm: the ISO 7379 screw's thread {sc.size} has no "
                                  f"ISO 10511 locknut tabulated (shoulder diameters with one: "
                                  f"{', '.join(ok)} mm)") from None
            for j_ in ("A", "B", "B0"):
                if hw.pin_extension.get(j_):
                    raise DesignError(f"hardware.pin_extension.{j_}",
                                      f"joint {j_} is a shoulder screw with hardware.joint = "
                                      f'"shoulder_screw": it has no pin end to extend (A0 may be)')
            # the thread (length b) passes the clamped member (a link, or the base at B0) and
            # carries the whole locknut with one pitch beyond it: b - thickness >= h + P
            nut = el.locknut(sc.size, "hardware.pin_diameter")
            pitch = float(el.thread_of(sc.size).split("-")[1])
            most = sc.b - nut.h - pitch
            for key_, t_ in (("hardware.base_thickness", hw.base_thickness),
                             ("hardware.link_thickness", hw.link_thickness)):
                if t_ > most + 1e-9:
                    raise DesignError(key_, f"{t_:g} mm: the ISO 7379 {sc.ds:g} mm {sc.size} shoulder "
                                            f"screw's {sc.b:g} mm thread through a member this thick "
                                            f"leaves {sc.b - t_:g} mm for the {nut.h:g} mm "
                                            f"{nut.designation} locknut and one {pitch:g} mm pitch "
                                            f"beyond it: set {key_} <= "
                                            f"{math.floor(most * 100 + 1e-9) / 100:g} (or a larger "
                                            f"hardware.pin_diameter)")
        el.ring_groove(hw.shaft_diameter, "hardware.shaft_diameter")
        if hw.shaft_support == "bearing":
            el.ball_bearing(hw.shaft_diameter, hw.base_thickness, "hardware.shaft_diameter")
    except ParameterError as exc:
        raise DesignError(exc.param, exc.message) from None
    d_screw = float(hw.set_screw.lstrip("M"))
    if hw.hub_length - hw.link_thickness < d_screw + 2 * hw.min_wall:
        raise DesignError("hardware.hub_length",
                          f"{_f(hw.hub_length)} mm leaves a hub collar of "
                          f"{_f(hw.hub_length - hw.link_thickness)} mm beside the "
                          f"{_f(hw.link_thickness)} mm link: too short for the {hw.set_screw} set "
                          f"screw with hardware.min_wall (needs >= "
                          f"{_f(hw.link_thickness + d_screw + 2 * hw.min_wall)})")


def check_hardware(kind: str, lk, hw: Hardware) -> None:
    for name in ("pin_diameter", "shaft_diameter"):
        try:
            if hw.fit != "clearance":
                fits.fit(hw.fit, getattr(hw, name))
        except ValueError as exc:
            raise DesignError(f"hardware.{name}", f"{exc} (for hardware.fit {hw.fit!r})") from None
    check_elements(kind, hw)
    hole, pin = fitted(hw, hw.pin_diameter)
    shole, _ = fitted(hw, hw.shaft_diameter)
    wall = hw.min_wall
    if hole + 2 * wall > hw.boss_diameter:
        raise DesignError("hardware.boss_diameter",
                          f"{_f(hw.boss_diameter)} mm leaves less than hardware.min_wall "
                          f"{_f(wall)} mm around the {_f(hole)} mm pin bore")
    if shole + 2 * wall > hw.hub_diameter:
        raise DesignError("hardware.hub_diameter",
                          f"{_f(hw.hub_diameter)} mm leaves less than hardware.min_wall "
                          f"{_f(wall)} mm around the {_f(shole)} mm shaft bore")
    if hw.link_width <= hole:
        raise DesignError("hardware.link_width",
                          f"{_f(hw.link_width)} mm is not wider than the {_f(hole)} mm pin bore")
    if hw.link_width > hw.boss_diameter:
        raise DesignError("hardware.link_width",
                          f"{_f(hw.link_width)} mm exceeds hardware.boss_diameter "
                          f"{_f(hw.boss_diameter)} mm")
    if hw.spacer_diameter < hole + 2 * 0.5:
        raise DesignError("hardware.spacer_diameter",
                          f"{_f(hw.spacer_diameter)} mm leaves less than 0.5 mm wall around the "
                          f"{_f(hole)} mm pin bore")
    if hw.pin_protrusion >= hw.layer_gap and hw.pin_protrusion > 0:
        raise DesignError("hardware.pin_protrusion",
                          f"{_f(hw.pin_protrusion)} mm must be less than hardware.layer_gap "
                          f"{_f(hw.layer_gap)} mm (a pin end would touch the next layer)")
    if hw.mount_hole_diameter >= hw.base_margin * 2 - 2 * wall:
        raise DesignError("hardware.mount_hole_diameter",
                          f"{_f(hw.mount_hole_diameter)} mm does not fit in hardware.base_margin "
                          f"{_f(hw.base_margin)} mm")
    order = hw.layer_order
    if order != "auto":
        if kind != "fourbar":
            raise DesignError("hardware.layer_order",
                              'applies to four-bars only (the Cardan stack base, carrier, gears, '
                              'tracer plate is fixed); remove it or set "auto"')
        names = [n for layer in order for n in layer]
        for n in names:
            if n not in FOURBAR_LINKS:
                raise DesignError("hardware.layer_order",
                                  f"unknown link {n!r} (the links are {', '.join(FOURBAR_LINKS)})")
        for n in FOURBAR_LINKS:
            if names.count(n) != 1:
                raise DesignError("hardware.layer_order",
                                  f"must name each of {', '.join(FOURBAR_LINKS)} exactly once "
                                  f"({n!r} appears {names.count(n)} times)")
    allowed = EXTENDABLE_PINS[kind]
    for j in hw.pin_extension:
        if j not in allowed:
            hint = (" (the tracer pin's length is hardware.tracer_pin_length)" if j == "T" else "")
            raise DesignError(f"hardware.pin_extension.{j}",
                              f"is not a pin of this {kind} (use {', '.join(allowed)}){hint}")
    if kind == "cardan" and hw.tracer_pin != "up":
        raise DesignError("hardware.tracer_pin",
                          '"down" does not apply to a Cardan pair: the tracer lies inside the '
                          "planet's tooth band, so a downward stylus would run into the gears")
    if kind == "fourbar":
        need = hole + wall
        for name in ("crank", "coupler", "walker"):
            L = getattr(lk, name)
            if L < need:
                raise DesignError(f"linkage.{name}",
                                  f"{_f(L)} mm is too short for two {_f(hole)} mm pin bores with "
                                  f"hardware.min_wall {_f(wall)} mm between them (needs >= "
                                  f"{_f(need)} mm; lower hardware.pin_diameter)")
        if lk.crank < (shole + hole) / 2 + wall:
            raise DesignError("linkage.crank",
                              f"{_f(lk.crank)} mm is too short for the {_f(shole)} mm shaft bore and "
                              f"the {_f(hole)} mm pin bore")
        u, v = lk.tracer
        for name, (x, y) in (("A", (0.0, 0.0)), ("B", (lk.coupler, 0.0))):
            if 0 < math.hypot(u - x, v - y) < need:
                raise DesignError("linkage.tracer",
                                  f"the tracer hole is {_f(math.hypot(u - x, v - y))} mm from joint "
                                  f"{name}: its bore would cut the {name} bore (needs >= {_f(need)} mm "
                                  "or exactly 0 to share the pin)")


#: a gear-pair calculator's parameter -> the design key it comes from (others: linkage.ring_teeth)
GEAR_PARAM_KEYS = {
    "module": "linkage.module",
    "pressure_angle_deg": "gears.pressure_angle_deg",
    "backlash": "gears.backlash",
    "planet_share": "gears.planet_share",
    "profile_shift": "gears.profile_shift",
    "addendum_coef": "gears.addendum_coef",
    "dedendum_coef": "gears.dedendum_coef",
    "root_fillet_coef": "gears.planet_root_fillet_coef",
}


def check_gears(kind: str, lk, hw: Hardware, g: Gears) -> None:
    if kind != "cardan":
        return
    if not 0 < g.pressure_angle_deg < 45:
        raise DesignError("gears.pressure_angle_deg", f"must be in (0, 45), got {_f(g.pressure_angle_deg)}")
    if g.planet_share > 1:
        raise DesignError("gears.planet_share", f"must be in [0, 1], got {_f(g.planet_share)}")
    alpha = math.radians(g.pressure_angle_deg)
    zp = lk.ring_teeth // 2
    if not g.allow_undercut and is_undercut(zp, alpha, g.profile_shift, g.addendum_coef):
        xmin = min_profile_shift_no_undercut(zp, alpha, g.addendum_coef)
        raise DesignError("gears.profile_shift",
                          f"the {zp}-tooth planet is undercut at profile shift {_f(g.profile_shift)}: "
                          f"needs gears.profile_shift >= {xmin:.3f} (or gears.allow_undercut = true)")
    try:
        gp = gear_pair(lk, g)
    except ParameterError as exc:
        raise DesignError(GEAR_PARAM_KEYS.get(exc.param, "linkage.ring_teeth"), exc.message) from None
    except ValueError as exc:   # a math domain error deep in a formula
        raise DesignError("linkage.ring_teeth", str(exc)) from None
    if g.flange_thickness > g.face_width:
        raise DesignError("gears.flange_thickness",
                          f"{_f(g.flange_thickness)} mm exceeds gears.face_width {_f(g.face_width)} mm")
    if g.bolt_count and g.bolt_hole_diameter + 2 * hw.min_wall > g.flange_width:
        raise DesignError("gears.bolt_hole_diameter",
                          f"{_f(g.bolt_hole_diameter)} mm leaves less than hardware.min_wall in the "
                          f"{_f(g.flange_width)} mm gears.flange_width")
    if g.bolt_count > 1:
        r_bc = gp.ring.root_radius + g.rim_thickness + g.flange_width / 2
        if 2 * r_bc * math.sin(math.pi / g.bolt_count) <= max(g.bolt_hole_diameter, hw.spacer_diameter) + 0.5:
            raise DesignError("gears.bolt_count", f"{g.bolt_count} bolts do not fit on the flange")
    hole = bore(hw)
    root = gp.planet.root_radius
    # the planet carries the pin bore and two screws fixing the tracer plate
    screw = hw.plate_screw_diameter
    if hole / 2 + hw.min_wall + screw + hw.min_wall > root - max(lk.module, 1.0):
        raise DesignError("hardware.pin_diameter",
                          f"the {_f(hole)} mm planet pin bore and the plate screws leave too little "
                          f"material under the planet root circle ({_f(2 * root)} mm)")
    e = math.hypot(*lk.tracer)
    if 0 < e < hole + hw.min_wall:
        raise DesignError("linkage.tracer",
                          f"the tracer is {_f(e)} mm from the planet centre: its hole would cut the "
                          f"planet pin bore (needs >= {_f(hole + hw.min_wall)} mm)")
    if lk.ring_radius / 2 < (shaft_bore(hw) + hole) / 2 + hw.min_wall:
        raise DesignError("hardware.shaft_diameter",
                          "the carrier is too short for the shaft bore and the planet pin bore")


def check_checks(kind: str, c: Checks, g: Gears) -> None:
    if kind == "cardan":
        if c.min_backlash >= g.backlash and g.backlash > 0:
            raise DesignError("checks.min_backlash",
                              f"{_f(c.min_backlash)} mm is not below the designed gears.backlash "
                              f"{_f(g.backlash)} mm")
    if c.max_backlash <= c.min_backlash:
        raise DesignError("checks.max_backlash",
                          f"{_f(c.max_backlash)} mm is not above checks.min_backlash "
                          f"{_f(c.min_backlash)} mm")
    lo, hi = c.transmission_angle
    if not 0 <= lo <= hi <= 180:
        raise DesignError("checks.transmission_angle",
                          f"must be [min, max] with 0 <= min <= max <= 180 deg, got [{_f(lo)}, {_f(hi)}]")
    if c.mesh_angular_deg >= 90:
        raise DesignError("checks.mesh_angular_deg", f"must be < 90, got {_f(c.mesh_angular_deg)}")


def check_plate(kind: str, lk, hw: Hardware) -> None:
    """A set plate (hardware.plate_size) must hold its corner radius and the fixed pivots."""
    w, h = hw.plate_size
    if (w, h) == (0.0, 0.0):
        for name in ("plate_keepout", "plate_origin", "plate_angle_deg"):
            if getattr(hw, name) != Hardware.keys()[name][1]:
                raise DesignError(f"hardware.{name}", "needs hardware.plate_size (the plate it "
                                                      "places the mechanism on)")
        return
    R = hw.base_margin
    if 2 * R >= min(w, h):
        raise DesignError("hardware.plate_size", f"[{_f(w)}, {_f(h)}] mm is too small for its "
                                                 f"corner radius hardware.base_margin {_f(R)} mm")
    ang = math.radians(hw.plate_angle_deg)
    ox, oy = hw.plate_origin
    pivots = [("A0" if kind == "fourbar" else "O", 0.0)]
    if kind == "fourbar":
        pivots.append(("B0", lk.ground))
    r = max(hw.hub_diameter, hw.boss_diameter, hw.spacer_diameter) / 2
    for name, x in pivots:
        px, py = ox + x * math.cos(ang), oy + x * math.sin(ang)
        if not (r <= px <= w - r and r <= py <= h - r):
            raise DesignError("hardware.plate_origin",
                              f"puts the fixed pivot {name} at ({_f(px)}, {_f(py)}) mm, off the "
                              f"[{_f(w)}, {_f(h)}] mm plate (or within {_f(r)} mm of its edge)")


def check_tables(kind: str, linkage, hw: Hardware, g: Gears, c: Checks) -> None:
    """The cross-table rules, in order: hardware, gears, checks (DesignError names the key)."""
    check_hardware(kind, linkage, hw)
    check_plate(kind, linkage, hw)
    check_gears(kind, linkage, hw, g)
    check_checks(kind, c, g)

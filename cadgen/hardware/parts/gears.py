"""Cardan gear pair solids: a fixed internal ring gear and the planet gear rolling in it.

Frames (see :mod:`cadgen.standards.involute`): each gear's axis is the z axis, its teeth occupy
``0 <= z <= face_width``. The ring has a tooth SPACE centred on +x, the planet a TOOTH
centred on +x; :func:`cadgen.standards.gear_pair.planet_phase_for_mesh` gives the planet rotation that
meshes them (0 for these frames).

Flanks are true involutes: each flank is one B-spline edge interpolating exact involute
points at parameters equal to the roll angle ``t`` (the involute is analytic in ``t``), which
keeps the deviation below 1e-5 mm at 16 points per flank (checked in the tests against the
calculator). Tip and root are exact circular arcs. Below the base circle the planet flank
continues as a radial line (tangent to the involute there) into a circular root fillet
tangent to the root circle (``root_fillet_coef`` modules, shrunk to fit; 0 gives a sharp
corner). The ring's root and tip corners are sharp.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from build123d import Edge, Face, Location, Part, Solid, Wire, extrude
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.GC import GC_MakeArcOfCircle
from OCP.GeomAPI import GeomAPI_Interpolate
from OCP.gp import gp_Pnt
from OCP.TColgp import TColgp_HArray1OfPnt
from OCP.TColStd import TColStd_HArray1OfReal

from ...standards.gear_pair import GearPairSpec
from ...standards.involute import ToothGeometry, roll_angle_at, root_fillet_radius, split_backlash

__all__ = ["PlanetGearSpec", "RingGearSpec", "gear_specs_from_pair", "make_planet_gear",
           "make_ring_gear", "planet_profile_edges", "planet_profile_face", "planet_profile_wire",
           "ring_profile_edges", "ring_profile_face", "ring_profile_wire"]

FLANK_POINTS = 16


def _pos(name: str, value: float) -> None:
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be > 0 mm, got {value}")


@dataclass(frozen=True, kw_only=True)
class PlanetGearSpec:
    """External planet gear (mm; ``pressure_angle_deg`` in degrees).

    ``backlash`` is this gear's share of the circumferential backlash: the tooth is thinned by
    this arc (mm) on its reference pitch circle.
    """

    module: float
    teeth: int
    face_width: float
    bore_diameter: float
    pressure_angle_deg: float = 20.0
    backlash: float = 0.0
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25
    root_fillet_coef: float = 0.2

    def __post_init__(self):
        _pos("face_width", self.face_width)
        _pos("bore_diameter", self.bore_diameter)
        if self.backlash < 0:
            raise ValueError(f"backlash must be >= 0 mm, got {self.backlash}")
        g = self.tooth  # runs the tooth checks
        if self.bore_diameter / 2 > g.root_radius - max(self.module, 1.0):
            raise ValueError(f"bore_diameter {self.bore_diameter} mm leaves less than "
                             f"max(module, 1 mm) of material under the root circle "
                             f"(root diameter {2 * g.root_radius:.3f} mm)")

    @property
    def pressure_angle(self) -> float:
        return math.radians(self.pressure_angle_deg)

    @property
    def tooth(self) -> ToothGeometry:
        return ToothGeometry(module=self.module, teeth=self.teeth, pressure_angle=self.pressure_angle,
                             profile_shift=self.profile_shift, addendum_coef=self.addendum_coef,
                             dedendum_coef=self.dedendum_coef, thinning=self.backlash,
                             internal=False, root_fillet_coef=self.root_fillet_coef)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True, kw_only=True)
class RingGearSpec:
    """Fixed internal ring gear with a bottom mounting flange (mm; angles in degrees).

    The rim's outer radius is ``root radius + rim_thickness``; the flange (``0 <= z <=
    flange_thickness``) reaches ``flange_outer_diameter / 2`` and carries ``bolt_count`` holes
    of ``bolt_hole_diameter`` on ``bolt_circle_diameter``, the first at ``bolt_phase_deg``.
    ``backlash`` is this gear's share: the space is widened by this arc (mm) on its reference
    pitch circle.
    """

    module: float
    teeth: int
    face_width: float
    rim_thickness: float
    flange_thickness: float
    flange_outer_diameter: float
    bolt_circle_diameter: float
    bolt_hole_diameter: float
    bolt_count: int
    bolt_phase_deg: float = 0.0
    pressure_angle_deg: float = 20.0
    backlash: float = 0.0
    profile_shift: float = 0.0
    addendum_coef: float = 1.0
    dedendum_coef: float = 1.25

    def __post_init__(self):
        for k in ("face_width", "rim_thickness", "flange_thickness", "flange_outer_diameter",
                  "bolt_circle_diameter", "bolt_hole_diameter"):
            _pos(k, getattr(self, k))
        if self.backlash < 0:
            raise ValueError(f"backlash must be >= 0 mm, got {self.backlash}")
        if self.flange_thickness > self.face_width:
            raise ValueError(f"flange_thickness {self.flange_thickness} mm exceeds face_width "
                             f"{self.face_width} mm")
        if int(self.bolt_count) != self.bolt_count or self.bolt_count < 0:
            raise ValueError(f"bolt_count must be an integer >= 0, got {self.bolt_count}")
        g = self.tooth
        r_out = g.root_radius + self.rim_thickness
        rbc, rh = self.bolt_circle_diameter / 2, self.bolt_hole_diameter / 2
        if self.flange_outer_diameter / 2 <= r_out:
            raise ValueError(f"flange_outer_diameter {self.flange_outer_diameter} mm must exceed the "
                             f"rim diameter {2 * r_out:.3f} mm")
        if self.bolt_count:
            if rbc - rh <= r_out or rbc + rh >= self.flange_outer_diameter / 2:
                raise ValueError(f"bolt holes (circle {self.bolt_circle_diameter} mm, hole "
                                 f"{self.bolt_hole_diameter} mm) must lie between the rim "
                                 f"(diameter {2 * r_out:.3f} mm) and the flange edge")
            if self.bolt_count > 1 and 2 * rbc * math.sin(math.pi / self.bolt_count) <= 2 * rh:
                raise ValueError("bolt_hole_diameter too large: neighbouring bolt holes overlap")

    @property
    def pressure_angle(self) -> float:
        return math.radians(self.pressure_angle_deg)

    @property
    def rim_outer_radius(self) -> float:
        return self.tooth.root_radius + self.rim_thickness

    @property
    def tooth(self) -> ToothGeometry:
        return ToothGeometry(module=self.module, teeth=self.teeth, pressure_angle=self.pressure_angle,
                             profile_shift=self.profile_shift, addendum_coef=self.addendum_coef,
                             dedendum_coef=self.dedendum_coef, thinning=self.backlash, internal=True)

    def to_dict(self) -> dict:
        return asdict(self)


def gear_specs_from_pair(pair: GearPairSpec, *, face_width: float, bore_diameter: float,
                         rim_thickness: float | None = None, flange_thickness: float | None = None,
                         flange_width: float | None = None, bolt_count: int = 6,
                         bolt_hole_diameter: float | None = None) -> tuple[RingGearSpec, PlanetGearSpec]:
    """Ring and planet specs of a :class:`cadgen.standards.involute.GearPairSpec` (mm).

    Defaults: rim 2.5 m, flange a third of the face width thick (a mid-face section stays
    clear of its top face) and ``3 * bolt hole`` wide, bolt
    holes ``max(3.4, 1.5 m)`` mm centred in the flange.
    """
    m = pair.module
    th, wi = split_backlash(pair.backlash, pair.planet_share)
    rim = 2.5 * m if rim_thickness is None else rim_thickness
    hole = max(3.4, 1.5 * m) if bolt_hole_diameter is None else bolt_hole_diameter
    fw = 3.0 * hole if flange_width is None else flange_width
    ft = face_width / 3 if flange_thickness is None else flange_thickness
    r_root = pair.ring.root_radius
    r_rim = r_root + rim
    ring = RingGearSpec(module=m, teeth=pair.z_ring, face_width=face_width, rim_thickness=rim,
                        flange_thickness=ft, flange_outer_diameter=2 * (r_rim + fw),
                        bolt_circle_diameter=2 * (r_rim + fw / 2), bolt_hole_diameter=hole,
                        bolt_count=bolt_count, bolt_phase_deg=180.0 / max(bolt_count, 1),
                        pressure_angle_deg=pair.pressure_angle_deg, backlash=wi,
                        profile_shift=pair.profile_shift, addendum_coef=pair.addendum_coef,
                        dedendum_coef=pair.dedendum_coef)
    planet = PlanetGearSpec(module=m, teeth=pair.z_planet, face_width=face_width,
                            bore_diameter=bore_diameter, pressure_angle_deg=pair.pressure_angle_deg,
                            backlash=th, profile_shift=pair.profile_shift,
                            addendum_coef=pair.addendum_coef, dedendum_coef=pair.dedendum_coef,
                            root_fillet_coef=pair.planet_root_fillet_coef)
    return ring, planet


# --------------------------------------------------------------------------- 2-D profiles


def _pnt(x: float, y: float) -> gp_Pnt:
    return gp_Pnt(float(x), float(y), 0.0)


def _polar(r: float, a: float) -> gp_Pnt:
    return _pnt(r * math.cos(a), r * math.sin(a))


def _arc3(p1: gp_Pnt, p2: gp_Pnt, p3: gp_Pnt) -> Edge:
    """Circular arc through three points (what ``Edge.make_three_point_arc`` builds)."""
    return Edge(BRepBuilderAPI_MakeEdge(GC_MakeArcOfCircle(p1, p2, p3).Value()).Edge())


def _line(p1: gp_Pnt, p2: gp_Pnt) -> Edge:
    return Edge(BRepBuilderAPI_MakeEdge(p1, p2).Edge())


def _arc(r: float, a0: float, a1: float) -> Edge:
    """Circular arc about the origin, radius r, from angle a0 to a1 (rad, a1 > a0)."""
    return _arc3(_polar(r, a0), _polar(r, 0.5 * (a0 + a1)), _polar(r, a1))


def _spline(pts, parameters) -> Edge:
    """B-spline interpolating ``pts`` at ``parameters`` (what ``Edge.make_spline`` builds,
    tolerance 1e-6, without build123d's per-point Vector conversions)."""
    arr = TColgp_HArray1OfPnt(1, len(pts))
    for i, p in enumerate(pts):
        arr.SetValue(i + 1, p)
    par = TColStd_HArray1OfReal(1, len(parameters))
    for i, u in enumerate(parameters):
        par.SetValue(i + 1, float(u))
    builder = GeomAPI_Interpolate(arr, par, False, 1e-6)
    builder.Perform()
    if not builder.IsDone():
        raise ValueError("B-spline interpolation failed")
    return Edge(BRepBuilderAPI_MakeEdge(builder.Curve()).Edge())


def _fillet_arc(p0: gp_Pnt, cc: gp_Pnt, p1: gp_Pnt, rho: float) -> Edge:
    """Arc of radius rho about cc from p0 to p1 (through the bisector of the two radii)."""
    def unit(x, y):
        m = math.sqrt(x * x + y * y + 0.0)
        return x / m, y / m
    u0 = unit(p0.X() - cc.X(), p0.Y() - cc.Y())
    u1 = unit(p1.X() - cc.X(), p1.Y() - cc.Y())
    mx, my = unit(u0[0] + u1[0], u0[1] + u1[1])
    return _arc3(p0, _pnt(cc.X() + mx * rho, cc.Y() + my * rho), p1)


def _flank_edge(g: ToothGeometry, side: int, centre: float, r_from: float, r_to: float,
                n: int = FLANK_POINTS) -> Edge:
    """Involute flank spline from radius r_from to r_to, lobe centred at angle ``centre``."""
    rb = g.base_radius
    t = np.linspace(roll_angle_at(r_from, rb), roll_angle_at(r_to, rb), n)
    r = rb * np.sqrt(1.0 + t * t)
    a = centre + side * g.lobe_half_angle(r)
    pts = [_pnt(ri * math.cos(ai), ri * math.sin(ai)) for ri, ai in zip(r, a)]
    # interpolate at parameters proportional to arc length (rb t^2 / 2 from the base circle):
    # the roll angle itself has zero speed at the base circle, which leaves a degenerate spline
    # end that OCCT's mesher folds (non-manifold STL edges)
    s = 0.5 * t * t
    par = list(s) if s[-1] > s[0] else list(-s)
    return _spline(pts, par)



def planet_profile_edges(g: ToothGeometry) -> list[Edge]:
    """Closed CCW outline of an external gear in its own frame (tooth 0 on +x)."""
    if g.internal:
        raise ValueError("planet_profile_edges needs an external gear geometry")
    z, p = g.teeth, g.angular_pitch
    rb, ra, rf = g.base_radius, g.tip_radius, g.root_radius
    psi_a = g.tip_half_angle
    below = rf < rb
    rho = root_fillet_radius(g)
    psi_root = g.base_half_angle if below else float(g.lobe_half_angle(rf))
    if below and rho > 0:
        d = math.asin(rho / (rf + rho))
        r_foot = math.sqrt(rf * rf + 2 * rf * rho)  # where the fillet meets the radial line
    else:
        d, r_foot = 0.0, rf
    edges: list[Edge] = []
    for k in range(z):
        c = k * p
        b_r, b_l = c - psi_root, c + psi_root  # root-region angles of right / left flank
        # right side, going up
        if below:
            if rho > 0:
                edges.append(_fillet_arc(_polar(rf, b_r - d), _polar(rf + rho, b_r - d),
                                         _polar(r_foot, b_r), rho))
            edges.append(_line(_polar(r_foot, b_r), _polar(rb, b_r)))
            edges.append(_flank_edge(g, -1, c, rb, ra))
        else:
            edges.append(_flank_edge(g, -1, c, rf, ra))
        edges.append(_arc(ra, c - psi_a, c + psi_a))
        # left side, going down
        if below:
            edges.append(_flank_edge(g, +1, c, ra, rb))
            edges.append(_line(_polar(rb, b_l), _polar(r_foot, b_l)))
            if rho > 0:
                edges.append(_fillet_arc(_polar(r_foot, b_l), _polar(rf + rho, b_l + d),
                                         _polar(rf, b_l + d), rho))
        else:
            edges.append(_flank_edge(g, +1, c, ra, rf))
        edges.append(_arc(rf, b_l + d, c + p - psi_root - d))
    return edges


def ring_profile_edges(g: ToothGeometry) -> list[Edge]:
    """Closed CCW outline of an internal gear's teeth in its own frame (space 0 on +x)."""
    if not g.internal:
        raise ValueError("ring_profile_edges needs an internal gear geometry")
    z, p = g.teeth, g.angular_pitch
    ra, rf = g.tip_radius, g.root_radius
    eta_a, eta_f = g.tip_half_angle, float(g.lobe_half_angle(rf))
    edges: list[Edge] = []
    for k in range(z):
        c = k * p
        edges.append(_flank_edge(g, -1, c, ra, rf))
        edges.append(_arc(rf, c - eta_f, c + eta_f))
        edges.append(_flank_edge(g, +1, c, rf, ra))
        edges.append(_arc(ra, c + eta_a, c + p - eta_a))
    return edges


def planet_profile_wire(g: ToothGeometry) -> Wire:
    return Wire(planet_profile_edges(g))


def ring_profile_wire(g: ToothGeometry) -> Wire:
    return Wire(ring_profile_edges(g))


def planet_profile_face(spec: PlanetGearSpec, holes=()) -> Face:
    """The planet's 2-D section (tooth outline minus the bore and the extra through ``holes``,
    ``(x, y, diameter)`` triples) in the z=0 plane."""
    bore = Wire.make_circle(spec.bore_diameter / 2)
    extra = [Wire.make_circle(d / 2).moved(Location((x, y, 0))) for x, y, d in holes]
    return Face(planet_profile_wire(spec.tooth), [bore, *extra])


def ring_profile_face(spec: RingGearSpec) -> Face:
    """The ring's 2-D section above the flank (rim circle minus the tooth outline)."""
    return Face(Wire.make_circle(spec.rim_outer_radius), [ring_profile_wire(spec.tooth)])


# --------------------------------------------------------------------------- solids


def _check_solid(part: Part, what: str) -> Part:
    if not part.is_valid or part.volume <= 0:
        raise RuntimeError(f"{what}: OCCT produced an invalid solid")
    return part


def make_planet_gear(spec: PlanetGearSpec, *, holes=(), check: bool = True) -> Part:
    """External involute planet gear with a central bore and extra through ``holes`` (``(x, y,
    diameter)`` triples, in the section before the one extrusion); teeth on ``0 <= z <=
    face_width``. ``check=True`` runs OCCT's BRepCheck and a volume > 0 test."""
    part = extrude(planet_profile_face(spec, holes), amount=spec.face_width)
    return _check_solid(part, "planet gear") if check else part


def _circle_wire(r: float, x: float = 0.0, y: float = 0.0, z: float = 0.0):
    """A CCW (about +z) circle of radius r centred at (x, y, z) as a ``TopoDS_Wire``."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire
    from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pnt
    edge = BRepBuilderAPI_MakeEdge(gp_Circ(gp_Ax2(gp_Pnt(x, y, z), gp_Dir(0, 0, 1)), r)).Edge()
    return BRepBuilderAPI_MakeWire(edge).Wire()


def _wall(wire, dz: float):
    """(side faces, bottom wire, top wire) of a wire swept by dz along +z; the walls share the
    wires' edges with the caps built on them."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Vec
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    mk = BRepPrimAPI_MakePrism(wire, gp_Vec(0, 0, dz))
    faces, exp = [], TopExp_Explorer(mk.Shape(), TopAbs_FACE)
    while exp.More():
        faces.append(exp.Current())
        exp.Next()
    return faces, TopoDS.Wire_s(mk.FirstShape()), TopoDS.Wire_s(mk.LastShape())


def _cap(z: float, outer, inner):
    """A planar face at height z (normal +z): CCW ``outer`` wire minus the CCW ``inner`` wires,
    with its edges' curves on the plane stored (BRepCheck and the mass properties then read
    them instead of projecting every edge again; meshes are unchanged)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.BRepLib import BRepLib
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    mk = BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(0, 0, z), gp_Dir(0, 0, 1)), outer, True)
    for w in inner:
        mk.Add(TopoDS.Wire_s(w.Reversed()))
    face = mk.Face()
    exp = TopExp_Explorer(face, TopAbs_EDGE)
    while exp.More():
        BRepLib.BuildPCurveForEdgeOnPlane_s(TopoDS.Edge_s(exp.Current()), face)
        exp.Next()
    return face


def make_ring_gear(spec: RingGearSpec, *, check: bool = True) -> Part:
    """Internal involute ring gear, rim and bottom bolt flange; teeth on ``0..face_width``.

    The stepped solid is assembled face by face (no boolean): tooth walls over the full face
    width, the rim wall above the flange, the flange and bolt-hole walls, and three caps (bottom
    at z = 0, flange top, top) built on the very edges of the walls, so the shell is closed by
    construction (the same faces, edges, volume and bounding box as the former fuse of a
    flange prism to the toothed rim; only the caps and the rim wall mesh in another node
    order, the STL volume agrees to 1e-6 mm^3). A wall swept from a CCW wire faces away from the region the wire
    encloses: right for the tooth and bolt-hole walls (that region is a hole), reversed for the
    rim and flange walls; the bottom cap is reversed to face -z. ``check=True`` runs OCCT's
    BRepCheck and a volume > 0 test."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Shell, TopoDS_Solid
    fw, ft = spec.face_width, spec.flange_thickness
    teeth, t0, t1 = _wall(ring_profile_wire(spec.tooth).wrapped, fw)
    rim, r0, r1 = _wall(_circle_wire(spec.rim_outer_radius, z=ft), fw - ft)
    flange, f0, f1 = _wall(_circle_wire(spec.flange_outer_diameter / 2), ft)
    holes, h0, h1 = [], [], []
    for i in range(spec.bolt_count):
        a = math.radians(spec.bolt_phase_deg) + 2 * math.pi * i / spec.bolt_count
        c = _polar(spec.bolt_circle_diameter / 2, a)
        walls, w0, w1 = _wall(_circle_wire(spec.bolt_hole_diameter / 2, c.X(), c.Y()), ft)
        holes += walls
        h0.append(w0)
        h1.append(w1)
    faces = [*teeth, *holes, *(f.Reversed() for f in (*rim, *flange)),
             _cap(0.0, f0, [t0, *h0]).Reversed(), _cap(ft, f1, [r0, *h1]), _cap(fw, r1, [t1])]
    b = BRep_Builder()
    shell, solid = TopoDS_Shell(), TopoDS_Solid()
    b.MakeShell(shell)
    for f in faces:
        b.Add(shell, f)
    shell.Closed(True)
    b.MakeSolid(solid)
    b.Add(solid, shell)
    part = Part([Solid(solid)])
    return _check_solid(part, "ring gear") if check else part

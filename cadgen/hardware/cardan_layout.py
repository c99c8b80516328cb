"""The Cardan layout: base, carrier, the ring gear on spacers with the planet, tracer plate.

Knows: the fixed Cardan stack (the tracer pin on the top layer, pointing up), the gear specs
of the ring and the planet (backlash split, planet phase), the plate screws, the base with the
ring's bolts. Imports the design tables (the gear pair), the standards (phase, backlash split),
:mod:`cadgen.hardware.specs`, :mod:`cadgen.hardware.model`, :mod:`cadgen.hardware.builder`;
no CAD.
"""
from __future__ import annotations

import math

import numpy as np

from ..design.tables import fitted, gear_pair
from ..standards.gear_pair import planet_phase_for_mesh
from ..standards.involute import split_backlash
from .builder import Builder, base_plate, fit_info, fitted_hole, revolved_clearance
from .model import Layout, Placement
from .specs import GearSpec, Hole, PlateSpec, SpacerSpec


def planet_phase(design) -> float:
    """Rotation (rad) of the planet's frame at carrier angle 0: the phase that meshes with the
    ring (:func:`cadgen.standards.gear_pair.planet_phase_for_mesh`) plus ``gears.planet_phase_teeth``
    planet tooth pitches (0 for a sound design; 0.5 puts the planet's teeth on the ring's)."""
    z = design.linkage.ring_teeth
    extra = design.gears.planet_phase_teeth
    return planet_phase_for_mesh(z, z // 2, 0.0) + extra * 2 * math.pi / (z // 2)


def cardan_layout(design) -> Layout:
    """The layout of a Cardan design: base, carrier, ring on spacers and planet, tracer plate."""
    hw = design.hardware
    gt = design.gears
    lk = design.linkage
    pair = gear_pair(lk, gt)
    th_p, wi_r = split_backlash(pair.backlash, pair.planet_share)
    r = lk.ring_radius / 2
    bore_d, pin_d = fitted(hw, hw.pin_diameter)
    sbore_d, shaft_d = fitted(hw, hw.shaft_diameter)
    t, g, fw = hw.link_thickness, hw.layer_gap, gt.face_width
    Rb, Rh = hw.boss_diameter / 2, hw.hub_diameter / 2
    tb, pp = hw.base_thickness, hw.pin_protrusion
    wall = hw.min_wall
    warnings = []

    z_car = g
    z_gear = z_car + t + g
    z_plate = z_gear + fw + g
    # ---- ring gear with its flange on spacers
    r_rim = pair.ring.root_radius + gt.rim_thickness
    fwid = gt.flange_width
    nb = gt.bolt_count
    bolt_phase = 180.0 / max(nb, 1)
    ring_params = dict(module=lk.module, teeth=lk.ring_teeth, face_width=fw,
                       rim_thickness=gt.rim_thickness, flange_thickness=gt.flange_thickness,
                       flange_outer_diameter=round(2 * (r_rim + fwid), 6),
                       bolt_circle_diameter=round(2 * (r_rim + fwid / 2), 6),
                       bolt_hole_diameter=gt.bolt_hole_diameter, bolt_count=nb,
                       bolt_phase_deg=bolt_phase, pressure_angle_deg=gt.pressure_angle_deg,
                       backlash=wi_r, profile_shift=gt.profile_shift,
                       addendum_coef=gt.addendum_coef, dedendum_coef=gt.dedendum_coef)
    ring = GearSpec(kind="ring", params=tuple(sorted(ring_params.items())))
    # ---- planet with the screws that fix the tracer plate
    e_vec = complex(*lk.tracer) * complex(math.cos(-planet_phase(design)), math.sin(-planet_phase(design)))
    e = abs(e_vec)
    screw = hw.plate_screw_diameter
    rs = bore_d / 2 + wall + screw / 2
    arm = math.atan2(e_vec.imag, e_vec.real) if e > 0 else 0.0
    screws = tuple(Hole(round(rs * math.cos(arm + s), 9), round(rs * math.sin(arm + s), 9), screw, "plate screw")
                   for s in (math.pi / 2, -math.pi / 2))
    planet_params = dict(module=lk.module, teeth=lk.ring_teeth // 2, face_width=fw,
                         bore_diameter=round(bore_d, 6), pressure_angle_deg=gt.pressure_angle_deg,
                         backlash=th_p, profile_shift=gt.profile_shift,
                         addendum_coef=gt.addendum_coef, dedendum_coef=gt.dedendum_coef,
                         root_fillet_coef=gt.planet_root_fillet_coef)
    planet = GearSpec(kind="planet", params=tuple(sorted(planet_params.items())), holes=screws)
    # ---- carrier: hub at O, arm to the planet pin
    carrier = PlateSpec(bosses=((0.0, 0.0, Rh), (r, 0.0, Rb)),
                        holes=(fitted_hole(hw, 0.0, 0.0, sbore_d, "shaft O"), fitted_hole(hw, r, 0.0, bore_d, "planet pin")),
                        thickness=t, shape="link", web_width=hw.link_width, fillet=hw.fillet_radius)
    # ---- tracer plate in the planet frame
    R_hub_p = rs + screw / 2 + wall
    R_hub_p = max(R_hub_p, Rb)
    plate_holes = [fitted_hole(hw, 0.0, 0.0, bore_d, "planet pin"), *screws]
    bosses = [(0.0, 0.0, R_hub_p)]
    if e > 0:
        tx, ty = round(e_vec.real, 9), round(e_vec.imag, 9)
        bosses.append((tx, ty, Rb))
        plate_holes.append(fitted_hole(hw, tx, ty, bore_d, "tracer"))
    plate = PlateSpec(bosses=tuple(bosses), holes=tuple(plate_holes), thickness=t, shape="link",
                      web_width=hw.link_width, fillet=hw.fillet_radius)
    # ---- base
    reach = r + max(Rb, hw.spacer_diameter / 2)
    r_bc = r_rim + fwid / 2
    sp_od = gt.bolt_hole_diameter + 2 * wall
    if reach + design.checks.min_clearance > r_bc - sp_od / 2:
        warnings.append("the carrier arm reaches the ring's spacers")
    bolts = [(r_bc * math.cos(math.radians(bolt_phase) + 2 * math.pi * i / nb),
              r_bc * math.sin(math.radians(bolt_phase) + 2 * math.pi * i / nb)) for i in range(nb)]
    R_fl = r_rim + fwid
    base = base_plate(hw, [(-R_fl, -R_fl), (R_fl, R_fl)],
                       [fitted_hole(hw, 0.0, 0.0, sbore_d, "shaft O")]
                       + [Hole(round(x, 9), round(y, 9), gt.bolt_hole_diameter, "ring bolt") for x, y in bolts],
                       0.0)

    B_ = Builder(design)
    B_.add("base", "base", base, -tb, tb, Placement.fixed(), True, "base plate: shaft bearing and ring mount")
    B_.add("carrier", "carrier", carrier, z_car, t, Placement.on("carrier"), True, "crank (carrier): hub at O, arm to the planet pin")
    for i, (x, y) in enumerate(bolts):
        sp = SpacerSpec(outer_diameter=round(sp_od, 6), inner_diameter=gt.bolt_hole_diameter, length=z_gear)
        nm = f"ring_spacer_{i + 1}"
        B_.add(nm, "spacer", sp, 0.0, z_gear, Placement.fixed(x, y), True, "ring standoff")
        B_.join(nm, "base", "ring bolt")
    B_.add("ring", "ring", GearSpec(kind="ring", params=ring.params), z_gear, fw, Placement.fixed(), False,
           "internal ring gear with mounting flange")
    for i in range(nb):
        B_.join(f"ring_spacer_{i + 1}", "ring", "ring bolt")
    B_.add("planet", "planet", planet, z_gear, fw, Placement.on("planet"), True, "planet gear")
    B_.add("tracer_plate", "tracer_plate", plate, z_plate, t, Placement.on("planet"), True,
           "tracer plate fixed to the planet")
    B_.join("planet", "tracer_plate", "plate screws")
    ext = hw.pin_extension
    B_.pin_stack("O", [("base", -tb, 0.0), ("carrier", z_car, z_car + t)], diameter=shaft_d,
                 bore_d=sbore_d, bottom=-tb - hw.shaft_extension,
                 top=z_car + t + pp + ext.get("O", 0.0), role="shaft",
                 description="input shaft at the ring centre",
                 ends=("shaft", "extension" if ext.get("O") else "protrusion"))
    B_.pin_stack("A", [("carrier", z_car, z_car + t), ("planet", z_gear, z_gear + fw),
                       ("tracer_plate", z_plate, z_plate + t)], diameter=pin_d, bore_d=bore_d,
                 bottom=z_car - pp, top=z_plate + t + pp + ext.get("A", 0.0),
                 description="planet pin",
                 ends=("protrusion", "extension" if ext.get("A") else "protrusion"))
    if e > 0:
        B_.pin_stack("T", [("tracer_plate", z_plate, z_plate + t)], diameter=pin_d, bore_d=bore_d,
                     bottom=z_plate - pp, top=z_plate + t + hw.tracer_pin_length,
                     role="tracer_pin", description="tracer pin (stylus)",
                     ends=("protrusion", "stylus"))
    mo = design.mechanism().motion(np.linspace(0.0, 2 * math.pi, 721))
    post = revolved_clearance(B_, {"O": np.zeros(721, complex), "A": mo.A,
                                    "T": mo.tracer.position}, design, warnings)
    res = pair.result()
    return Layout(name=design.name, kind="cardan", parts=B_.parts,
                  pairs=B_.pairs(gear_pairs=[("ring", "planet", "involute mesh")]),
                  layers={"order": ["carrier", "gears", "tracer_plate"],
                          "z": {"carrier": z_car, "gears": z_gear, "tracer_plate": z_plate}, **post},
                  start=design.motion.start, sweep=(0.0, 2 * math.pi), warnings=tuple(warnings),
                  extra={"fits": fit_info(hw), "planet_phase": planet_phase(design),
                         "tracer_local": [e_vec.real, e_vec.imag],
                         "gear_pair": {"centre_distance": res.centre_distance, "backlash": res.backlash,
                                       "contact_ratio": res.contact_ratio,
                                       "interference_ok": res.interference.ok}})

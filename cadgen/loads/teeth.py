"""Gear tooth strength of the Cardan pair in the manner of ISO 6336: root bending of the planet
with Y_F and Y_S from our actual tooth profile, and the contact stress of the internal pair.

Knows: the planet's real root region (the involute down to the base circle, a radial line
below it and a circular fillet of radius rho tangent to the root circle, the construction of
:mod:`cadgen.hardware.parts.gears`, restated here without CAD), the ISO 6336-3 critical
section (where the fillet's tangent makes 30 deg with the tooth centreline), the bending arm
h_Fe of the load applied along the line of action at the outer point of single pair tooth
contact (method B, contact ratio in [1, 2); otherwise the tip, the whole load on one tooth: a
bound), and from them

  Y_F = 6 (h_Fe / m) cos(alpha_Fen) / ((s_Fn / m)^2 cos(alpha_n))             (ISO 6336-3, 6.2)
  Y_S = (1.2 + 0.13 L) q_s^(1 / (1.21 + 2.3 / L)),  L = s_Fn / h_Fe,  q_s = s_Fn / (2 rho_F)
  sigma_F = F_t / (b m) Y_F Y_S                                               (Y_eps = Y_beta = 1)

and the contact stress of the internal pair (ISO 6336-2): sigma_H = Z_H Z_E sqrt(F_t / (b d1)
(u - 1) / u) with u = z_ring / z_planet (the internal pair's relative curvature),
Z_H = sqrt(2 / (cos alpha sin alpha)) for a spur pair at the standard centre distance (the same
profile shift on both gears keeps alpha_w = alpha), Z_E = sqrt(1 / (pi ((1 - nu1^2) / E1 +
(1 - nu2^2) / E2))), Z_eps = 1. Simplified (docs/loads.md): K_A = K_V = K_Fbeta = K_Falpha = 1 (the load history is computed, not taken
from an application factor; the dynamic factor of these small, slow pairs is not modelled).
Imports numpy, math and the standards (tooth geometry).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..standards.involute import ToothGeometry, root_fillet_radius



@dataclass(frozen=True)
class RootSection:
    """The ISO 6336-3 critical section of one tooth (mm, rad): chord s_Fn, bending arm h_Fe,
    fillet radius rho_F there, load angle alpha_Fen; Y_F, Y_S."""

    s_Fn: float
    h_Fe: float
    rho_F: float
    alpha_Fen: float
    Y_F: float
    Y_S: float
    tangent_deg: float

    def to_dict(self) -> dict:
        return {"s_Fn_mm": self.s_Fn, "h_Fe_mm": self.h_Fe, "rho_F_mm": self.rho_F,
                "alpha_Fen_deg": math.degrees(self.alpha_Fen), "Y_F": self.Y_F, "Y_S": self.Y_S,
                "tangent_deg": self.tangent_deg}


def _root_points(g: ToothGeometry, n: int = 4001):
    """The right flank of tooth 0 (centreline on +x) below the base circle: points (complex),
    unit tangents (pointing up the flank), local radius of curvature (inf on the line)."""
    rf, rb = g.root_radius, g.base_radius
    rho = root_fillet_radius(g)
    if rf >= rb:      # no radial part: the involute meets the root circle in a sharp corner
        b = float(g.lobe_half_angle(rf))
        P = rf * np.exp(-1j * b)
        return np.array([P]), np.array([np.exp(-1j * b)]), np.array([0.0])
    b = g.base_half_angle
    e = np.exp(-1j * b)                    # along the radial line (outward)
    pts, tan, rad = [], [], []
    if rho > 0:
        d = math.asin(rho / (rf + rho))
        C = (rf + rho) * np.exp(-1j * (b + d))
        foot = math.sqrt(rf * rf + 2 * rf * rho) * e
        a0 = np.angle(rf * np.exp(-1j * (b + d)) - C)   # touching the root circle
        a1 = np.angle(foot - C)                          # touching the radial line
        da = (a1 - a0 + math.pi) % (2 * math.pi) - math.pi
        s = np.linspace(0, 1, n)
        ang = a0 + da * s
        pts.append(C + rho * np.exp(1j * ang))
        t = 1j * np.exp(1j * ang) * np.sign(da)
        tan.append(t)
        rad.append(np.full(n, rho))
        r0 = math.sqrt(rf * rf + 2 * rf * rho)
    else:
        r0 = rf
    rr = np.linspace(r0, rb, 200)
    pts.append(rr * e)
    tan.append(np.full(200, e))
    rad.append(np.full(200, np.inf))
    return np.concatenate(pts), np.concatenate(tan), np.concatenate(rad)


def single_contact_radius(planet: ToothGeometry, ring: ToothGeometry) -> float:
    """Radius (mm) on the planet of the outer point of single pair tooth contact (ISO 6336-3
    method B's load point): one base pitch p_b = pi m cos(alpha) back along the line of action
    from the planet's tip, for a contact ratio in [1, 2). Below 1 the tip; at 2 or more (usual
    for an internal Cardan pair) there is no single contact: the whole load at the tip, a bound
    (ISO's deep-tooth method with load sharing is not modelled)."""
    from ..standards.gear_pair import contact_ratio_internal
    if not 1 <= contact_ratio_internal(planet, ring) < 2:
        return planet.tip_radius
    return base_pitch_below_tip(planet)


def base_pitch_below_tip(g: ToothGeometry) -> float:
    """Radius (mm) of the flank point one base pitch from the tip along the line of action:
    sqrt(r_b^2 + (sqrt(r_a^2 - r_b^2) - p_b)^2), p_b = pi m cos(alpha)."""
    rb, ra = g.base_radius, g.tip_radius
    pb = math.pi * g.module * math.cos(g.pressure_angle)
    return math.sqrt(rb * rb + (math.sqrt(ra * ra - rb * rb) - pb) ** 2)


def root_section(g: ToothGeometry, load_radius: float | None = None) -> RootSection:
    """The 30-degree tangent section of the planet tooth and its Y_F, Y_S for the load at
    ``load_radius`` (mm; default the tip) along the line of action."""
    m, alpha = g.module, g.pressure_angle
    P, T, rho = _root_points(g)
    # angle between the flank tangent and the tooth centreline (+x)
    ang = np.degrees(np.abs(np.angle(T * np.sign(T.real + 1e-300))))
    k = int(np.argmin(np.abs(ang - 30.0)))
    Pc = P[k]
    s_Fn = 2 * abs(Pc.imag)
    rho_F = float(rho[k]) if np.isfinite(rho[k]) else float(np.nanmin(rho[np.isfinite(rho)])) if np.isfinite(rho).any() else 0.0
    # the load on the right flank at radius ra, along the line of action (tangent to the base circle)
    rb = g.base_radius
    ra = g.tip_radius if load_radius is None else float(load_radius)
    bt = float(g.lobe_half_angle(ra))
    Ptip = ra * np.exp(-1j * bt)
    alpha_a = math.acos(rb / ra)
    # the line of action at the tip is tangent to the base circle at polar angle
    # theta_Q = tan(alpha_a) - beta_b; the force pushing into the right flank points along
    # e^{i (theta_Q + 90 deg)} = radial e^{i (90 deg + alpha_a)}: alpha_Fen = alpha_a - gamma_a
    normal = np.exp(1j * (math.pi / 2 + alpha_a - bt))
    # where the load line meets the centreline (y = 0)
    tpar = -Ptip.imag / normal.imag
    xL = (Ptip + tpar * normal).real
    h_Fe = xL - Pc.real
    alpha_Fen = math.atan2(-normal.real, normal.imag)        # from the perpendicular to the centreline
    Y_F = 6 * (h_Fe / m) * math.cos(alpha_Fen) / ((s_Fn / m) ** 2 * math.cos(alpha))
    L = s_Fn / h_Fe
    q_s = s_Fn / (2 * rho_F) if rho_F > 0 else math.inf
    Y_S = (1.2 + 0.13 * L) * q_s ** (1 / (1.21 + 2.3 / L)) if math.isfinite(q_s) else math.inf
    return RootSection(s_Fn=float(s_Fn), h_Fe=float(h_Fe), rho_F=rho_F, alpha_Fen=float(alpha_Fen),
                       Y_F=float(Y_F), Y_S=float(Y_S), tangent_deg=float(ang[k]))


def root_stress(Ft, g: ToothGeometry, face_width: float, load_radius: float | None = None) -> np.ndarray:
    """Tooth root stress sigma_F (MPa) for tangential tooth forces ``Ft`` (N)."""
    rs = root_section(g, load_radius)
    return np.abs(Ft) / (face_width * g.module) * rs.Y_F * rs.Y_S


def zone_factor(alpha: float) -> float:
    """Z_H of a spur pair at alpha_w = alpha (ISO 6336-2)."""
    return math.sqrt(2 / (math.cos(alpha) * math.sin(alpha)))


def elasticity_factor(E1: float, nu1: float, E2: float, nu2: float) -> float:
    """Z_E (sqrt(MPa)) of two materials (E in MPa)."""
    return math.sqrt(1 / (math.pi * ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)))


def contact_stress(Ft, planet: ToothGeometry, z_ring: int, face_width: float, ZE: float) -> np.ndarray:
    """Nominal contact stress sigma_H (MPa) of the internal pair at tangential forces ``Ft`` (N)."""
    d1 = 2 * planet.pitch_radius
    u = z_ring / planet.teeth
    return zone_factor(planet.pressure_angle) * ZE * np.sqrt(np.abs(Ft) / (face_width * d1) * (u - 1) / u)

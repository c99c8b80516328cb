"""Newton-Euler kinetostatics of the four-bar and the Cardan pair, vectorised over poses.

Knows: the bodies' accelerations at a constant input speed (the kinematics' rates at 1 rad/s
scaled by Omega and Omega^2), the external loads of the [load] table (a constant tracer force,
a work force against the tracer's velocity over a crank window, in-plane gravity), Coulomb
friction at the joints, and from them per pose: the reaction at every joint, the input
torque and power, the shaking force and moment on the base, the kinetic energy and the
powers of every load (for the energy balance), and over the cycle the speed fluctuation and
the flywheel. Cardan: the tooth force (tangential at the pitch point, radial = |Ft| tan
alpha towards the planet centre), the planet pin and the carrier's shaft force.

Model (docs/loads.md): rigid bodies in the plane of motion; the input turns at a constant
speed (the torque returned is what keeps it constant); revolute joints without play; the
tooth force acts at the pitch point along the line of action (one pair in contact, no tooth
friction); out-of-plane gravity loads the pins axially only and is not in the in-plane
reactions. Signs: every joint force is the force *on* the joint's first member *from* the
second (``JOINTS``); torque and moments counter-clockwise positive (N m). Internally SI (m, kg,
N); positions in mm at the boundary.

Imports numpy, the design (the [load] table), the kinematics through the design, the hardware
layout (the planet phase) and :mod:`.inertia`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .inertia import BodyMass, body_masses

#: joint -> (the member the force acts on, the member it comes from); "ground" is the base
JOINTS = {"fourbar": {"A0": ("crank", "ground"), "A": ("coupler", "crank"),
                      "B": ("coupler", "walker"), "B0": ("walker", "ground")},
          "cardan": {"O": ("carrier", "ground"), "A": ("planet", "carrier"),
                     "mesh": ("planet", "ring")}}
FRICTION_ITERATIONS = 30


def rpm_to_rad_s(rpm: float) -> float:
    return rpm * 2 * math.pi / 60.0


@dataclass(frozen=True, kw_only=True)
class LoadCase:
    """The loads in SI: speed (rad/s), tracer force (complex N), work force (N) over the crank
    window (rad) or None (no work stroke), in-plane gravity (complex m/s^2), friction
    coefficient, pin radius per joint (m)."""

    speed: float
    force: complex = 0j
    work_force: float = 0.0
    window: tuple[float, float] | None = None
    gravity: complex = 0j
    gravity_z: float = 0.0
    friction: float = 0.0
    pin_radius: dict = field(default_factory=dict)

    @classmethod
    def of(cls, design) -> LoadCase:
        ld = design.load
        w = ((design.motion.start, design.motion.end) if ld.work_window_deg == "motion"
             else tuple(math.radians(x) for x in ld.work_window_deg))
        g = (0.0, 0.0, 0.0) if ld.gravity == "off" else ld.gravity
        hw = design.hardware
        rp, rs = hw.pin_diameter / 2000.0, hw.shaft_diameter / 2000.0
        radius = ({"A0": rs, "A": rp, "B": rp, "B0": rp} if design.kind == "fourbar"
                  else {"O": rs, "A": rp, "mesh": 0.0})
        return cls(speed=rpm_to_rad_s(ld.crank_speed_rpm), force=complex(*ld.force),
                   work_force=ld.work_force, window=w if ld.work_force > 0 else None,
                   gravity=complex(g[0], g[1]), gravity_z=g[2], friction=ld.friction,
                   pin_radius=radius)


def in_window(theta, window) -> np.ndarray:
    """True where crank angles ``theta`` (rad) fall in ``window`` (rad, taken modulo a turn)."""
    lo, hi = window
    th = np.asarray(theta, float)
    return ((th - lo) % (2 * math.pi) <= (hi - lo) + 1e-12) | np.isclose(th, hi)


def tracer_force(theta, v_tracer, load: LoadCase) -> np.ndarray:
    """The force on the tracer (complex N): the constant force plus, in the work window, the
    work force against the tracer's velocity ``v_tracer`` (complex, any scale)."""
    F = np.full(np.shape(theta), load.force, dtype=complex)
    if load.window is not None and load.work_force > 0:
        sp = np.abs(v_tracer)
        with np.errstate(invalid="ignore", divide="ignore"):
            dirn = np.where(sp > 0, v_tracer / sp, 0)
        F = F - np.where(in_window(theta, load.window), load.work_force * dirn, 0)
    return F


def cross(a, b):
    """z of a x b for complex-coded planar vectors."""
    return (np.conj(a) * b).imag


@dataclass(frozen=True, kw_only=True)
class BodyState:
    """A body over poses at speed Omega, SI: centroid G (m), its velocity and acceleration,
    angular velocity and acceleration."""

    G: np.ndarray
    vG: np.ndarray
    aG: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray


def _state(ref, v_ref, a_ref, angle, omega, alpha, c_local, W) -> BodyState:
    """From rates at 1 rad/s (mm) and a centroid offset in the body frame (mm) to SI at W rad/s."""
    r = c_local * np.exp(1j * angle)
    G = ref + r
    v = v_ref + 1j * omega * r
    a = a_ref + (1j * alpha - omega * omega) * r
    return BodyState(G=G * 1e-3, vG=v * W * 1e-3, aG=a * W * W * 1e-3, omega=omega * W,
                     alpha=alpha * W * W)


@dataclass(frozen=True, kw_only=True)
class Kinetostatics:
    """Per-pose loads over crank angles ``theta`` (rad, (n,)).

    joints: joint -> force on its first member from its second (complex N), see ``JOINTS``;
    points: joint -> its position (complex mm); torque: input torque (N m); power (W);
    shaking_force (complex N) and shaking_moment (N m, about the origin): what the moving
    parts and the drive put on the base; kinetic (J) and the powers (W) of the tracer load,
    gravity and friction (friction as a loss, >= 0); tracer_force (complex N); extra: the
    Cardan tooth force (tangential, radial; N) and flank reversals.
    """

    kind: str
    theta: np.ndarray
    speed: float
    joints: dict
    points: dict
    torque: np.ndarray
    power: np.ndarray
    shaking_force: np.ndarray
    shaking_moment: np.ndarray
    kinetic: np.ndarray
    reduced_inertia: np.ndarray
    load_power: np.ndarray
    gravity_power: np.ndarray
    friction_power: np.ndarray
    tracer_force: np.ndarray
    relative_rates: dict
    bodies: dict
    extra: dict = field(default_factory=dict)

    def magnitude(self, joint: str) -> np.ndarray:
        return np.abs(self.joints[joint])


def _kinetic(states: dict, bodies: dict) -> np.ndarray:
    return sum(0.5 * bodies[b].mass * np.abs(s.vG) ** 2 + 0.5 * bodies[b].izz * 1e-6 * s.omega ** 2
               for b, s in states.items())


def _fourbar(design, th, bodies, load: LoadCase) -> Kinetostatics:
    lk = design.linkage
    d = lk.ground
    W = load.speed
    fb = design.mechanism()
    m = fb.motion(th)
    cp = m.coupler
    one, zero = np.ones_like(th), np.zeros_like(th)
    z0 = np.zeros_like(th, dtype=complex)
    B0 = z0 + complex(d, 0)
    st = {"crank": _state(z0, z0, z0, th, one, zero, bodies["crank"].centroid, W),
          "coupler": _state(cp.ref, cp.v_ref, cp.a_ref, cp.angle, cp.omega, cp.alpha,
                            bodies["coupler"].centroid, W),
          "walker": _state(B0, z0, z0, m.theta4, m.omega4, m.alpha4, bodies["walker"].centroid, W)}
    T = m.tracer
    Fp = tracer_force(th, T.velocity, load)
    pts = {"A0": z0, "A": m.A, "B": m.B, "B0": B0}
    P = {k: v * 1e-3 for k, v in pts.items()}
    Tm = T.position * 1e-3
    g = load.gravity
    order = ("crank", "coupler", "walker")
    joints = JOINTS["fourbar"]
    names = list(joints)
    n = th.shape[0]
    M = np.zeros((n, 9, 9))
    rhs0 = np.zeros((n, 9))
    for bi, b in enumerate(order):
        s, bm = st[b], bodies[b]
        ext = bm.mass * g + (Fp if b == "coupler" else 0)
        rhs0[:, 3 * bi] = (bm.mass * s.aG - ext).real
        rhs0[:, 3 * bi + 1] = (bm.mass * s.aG - ext).imag
        mom = bm.izz * 1e-6 * s.alpha - (cross(Tm - s.G, Fp) if b == "coupler" else 0)
        rhs0[:, 3 * bi + 2] = mom
        for k, j in enumerate(names):
            on, frm = joints[j]
            sign = 1.0 if on == b else (-1.0 if frm == b else 0.0)
            if sign == 0:
                continue
            r = P[j] - s.G
            M[:, 3 * bi, 2 * k] = sign
            M[:, 3 * bi + 1, 2 * k + 1] = sign
            M[:, 3 * bi + 2, 2 * k] = -sign * r.imag
            M[:, 3 * bi + 2, 2 * k + 1] = sign * r.real
    M[:, 2, 8] = 1.0                    # the input torque acts on the crank
    ok = m.regular & np.isfinite(rhs0).all(axis=1)
    w = {"crank": st["crank"].omega, "coupler": st["coupler"].omega, "walker": st["walker"].omega,
         "ground": zero}
    rel = {j: w[joints[j][0]] - w[joints[j][1]] for j in names}
    mu = load.friction
    Ms = np.where(ok[:, None, None], M, np.eye(9))
    Minv = np.linalg.inv(Ms) if mu > 0 else None     # friction changes the right side only
    x = np.zeros((n, 9))
    fric = {j: zero for j in names}
    for _ in range(FRICTION_ITERATIONS if mu > 0 else 1):
        rhs = rhs0.copy()
        for j in names:
            on, frm = joints[j]
            tau = fric[j]       # friction torque on `on` from `frm`
            rhs[:, 3 * order.index(on) + 2] -= tau
            if frm != "ground":
                rhs[:, 3 * order.index(frm) + 2] += tau
        b = np.where(ok[:, None], rhs, 0.0)
        x_new = (np.einsum("nij,nj->ni", Minv, b) if Minv is not None
                 else np.linalg.solve(Ms, b[..., None])[..., 0])
        F = {j: x_new[:, 2 * k] + 1j * x_new[:, 2 * k + 1] for k, j in enumerate(names)}
        fric = {j: -mu * load.pin_radius.get(j, 0.0) * np.abs(F[j]) * np.sign(rel[j]) for j in names}
        done = np.allclose(x_new[ok], x[ok], rtol=1e-13, atol=1e-12)
        x = x_new
        if done:
            break
    nan = ~ok
    F = {j: np.where(nan, np.nan, x[:, 2 * k] + 1j * x[:, 2 * k + 1]) for k, j in enumerate(names)}
    torque = np.where(nan, np.nan, x[:, 8])
    ground = [j for j in names if joints[j][1] == "ground"]
    shake_F = -sum(F[j] for j in ground)
    shake_M = -sum(cross(P[j], F[j]) + fric[j] for j in ground) - torque
    kin = _kinetic(st, bodies)
    red = 2 * kin / W ** 2 if W > 0 else _kinetic(
        {b: _state_unit(b, st, th, m, cp, bodies, B0, z0, one, zero) for b in order}, bodies) * 2
    load_p = (np.conj(Fp) * T.velocity * W * 1e-3).real
    grav_p = sum(bodies[b].mass * (np.conj(g) * st[b].vG).real for b in order)
    fric_p = sum(np.abs(fric[j] * rel[j]) for j in names)
    return Kinetostatics(kind="fourbar", theta=th, speed=W, joints=F, points=pts, torque=torque,
                         power=torque * W, shaking_force=shake_F, shaking_moment=shake_M,
                         kinetic=kin, reduced_inertia=red, load_power=load_p, gravity_power=grav_p,
                         friction_power=fric_p, tracer_force=Fp, relative_rates=rel,
                         bodies=dict(bodies), extra={"ok": ok})


def _state_unit(b, st, th, m, cp, bodies, B0, z0, one, zero):
    """A body's state at 1 rad/s (for the reduced inertia at zero speed)."""
    if b == "crank":
        return _state(z0, z0, z0, th, one, zero, bodies[b].centroid, 1.0)
    if b == "coupler":
        return _state(cp.ref, cp.v_ref, cp.a_ref, cp.angle, cp.omega, cp.alpha, bodies[b].centroid, 1.0)
    return _state(B0, z0, z0, m.theta4, m.omega4, m.alpha4, bodies[b].centroid, 1.0)


def _cardan(design, th, bodies, load: LoadCase) -> Kinetostatics:
    from ..hardware.layout import planet_phase
    lk = design.linkage
    W = load.speed
    r = lk.ring_radius / 2
    alpha_p = math.radians(design.gears.pressure_angle_deg)
    ph = planet_phase(design)
    one, zero = np.ones_like(th), np.zeros_like(th)
    z0 = np.zeros_like(th, dtype=complex)
    A = r * np.exp(1j * th)
    car = _state(z0, z0, z0, th, one, zero, bodies["carrier"].centroid, W)
    pla = _state(A, 1j * A, -A, -th + ph, -one, zero, bodies["planet"].centroid, W)
    tl = design.mechanism().motion(th).tracer
    Fp = tracer_force(th, tl.velocity, load)
    g = load.gravity
    mc, mp = bodies["carrier"], bodies["planet"]
    Am, Tm, Pm = A * 1e-3, tl.position * 1e-3, 2 * A * 1e-3
    e_r = A / r                                   # outward radial unit at the pitch point
    e_t = 1j * e_r
    rm = r * 1e-3
    mu = load.friction
    rp, rs = load.pin_radius.get("A", 0.0), load.pin_radius.get("O", 0.0)
    tauA = zero                                   # friction torque on the planet from the carrier
    tauO = zero                                   # friction torque on the carrier from the ground
    w_rel_A = (pla.omega - car.omega)
    for _ in range(FRICTION_ITERATIONS if mu > 0 else 1):
        # planet, moments about A: r Ft + M_ext + tauA = I alpha + (G - A) x m a_G
        rhs = (mp.izz * 1e-6 * pla.alpha + cross(pla.G - Am, mp.mass * pla.aG)
               - cross(pla.G - Am, mp.mass * g) - cross(Tm - Am, Fp) - tauA)
        Ft = rhs / rm
        F_mesh = Ft * e_t - np.abs(Ft) * math.tan(alpha_p) * e_r
        F_A = mp.mass * pla.aG - mp.mass * g - Fp - F_mesh
        F_O = mc.mass * car.aG - mc.mass * g + F_A
        new_A = -mu * rp * np.abs(F_A) * np.sign(w_rel_A)
        new_O = -mu * rs * np.abs(F_O) * np.sign(car.omega)
        done = np.allclose(new_A, tauA, rtol=1e-13, atol=1e-15) and np.allclose(new_O, tauO, rtol=1e-13, atol=1e-15)
        tauA, tauO = new_A, new_O
        if done:
            break
    # carrier, moments about O: T + A x (-F_A) + Gc x m g + tauO - tauA = I alpha + Gc x m a_Gc
    torque = (mc.izz * 1e-6 * car.alpha + cross(car.G, mc.mass * car.aG) + cross(Am, F_A)
              - cross(car.G, mc.mass * g) - tauO + tauA)
    F = {"O": F_O, "A": F_A, "mesh": F_mesh}
    pts = {"O": z0, "A": A, "mesh": 2 * A}
    shake_F = -(F_O + F_mesh)
    shake_M = -(cross(Pm, F_mesh) + tauO) - torque
    st = {"carrier": car, "planet": pla}
    kin = _kinetic(st, bodies)
    if W > 0:
        red = 2 * kin / W ** 2
    else:
        st1 = {"carrier": _state(z0, z0, z0, th, one, zero, mc.centroid, 1.0),
               "planet": _state(A, 1j * A, -A, -th + ph, -one, zero, mp.centroid, 1.0)}
        red = 2 * _kinetic(st1, bodies)
    load_p = (np.conj(Fp) * tl.velocity * W * 1e-3).real
    grav_p = sum(bodies[b].mass * (np.conj(g) * st[b].vG).real for b in st)
    fric_p = np.abs(tauA * w_rel_A) + np.abs(tauO * car.omega)
    s = np.sign(Ft)
    flips = np.nonzero((s[1:] * s[:-1]) < 0)[0]
    return Kinetostatics(kind="cardan", theta=th, speed=W, joints=F, points=pts, torque=torque,
                         power=torque * W, shaking_force=shake_F, shaking_moment=shake_M,
                         kinetic=kin, reduced_inertia=red, load_power=load_p, gravity_power=grav_p,
                         friction_power=fric_p, tracer_force=Fp,
                         relative_rates={"O": car.omega, "A": w_rel_A, "mesh": zero},
                         bodies=dict(bodies),
                         extra={"ok": np.ones(th.shape, bool), "tooth_tangential": Ft,
                                "tooth_radial": np.abs(Ft) * math.tan(alpha_p),
                                "flank_reversals": th[flips]})


def kinetostatics(design, theta, bodies: dict[str, BodyMass] | None = None, *,
                  load: LoadCase | None = None) -> Kinetostatics:
    """The loads of ``design`` at crank angles ``theta`` (rad) for its [load] table (or
    ``load``), with the bodies' mass properties ``bodies`` (default: estimated from the layout)."""
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    bodies = bodies if bodies is not None else body_masses(design)
    load = load or LoadCase.of(design)
    return (_fourbar if design.kind == "fourbar" else _cardan)(design, th, bodies, load)


def cycle_summary(ks: Kinetostatics, coefficient: float, full_turn: bool) -> dict:
    """Over a full turn: the energy fluctuation (J) of the torque about its mean, the flywheel
    inertia I = dE / (Cs Omega^2) for the coefficient ``coefficient`` (Norton, Design of
    Machinery, eq. 11.20), and the speed fluctuation the linkage's own mean reduced inertia
    alone would give (an estimate: dE / (I_mean Omega^2)). None where not a full turn."""
    T = ks.torque
    out = {"torque_mean_Nm": float(np.nanmean(T)), "torque_peak_Nm": float(np.nanmax(np.abs(T))),
           "power_peak_W": float(np.nanmax(np.abs(ks.power))), "power_mean_W": float(np.nanmean(ks.power))}
    W = ks.speed
    if not full_turn or not np.isfinite(T).all() or W <= 0:
        out.update(energy_fluctuation_J=None, flywheel_kg_m2=None, own_speed_fluctuation=None)
        return out
    th = ks.theta
    dth = np.diff(th)
    E = np.concatenate([[0.0], np.cumsum(0.5 * (T[1:] + T[:-1] - 2 * np.mean(0.5 * (T[1:] + T[:-1]))) * dth)])
    dE = float(E.max() - E.min())
    I_mean = float(np.mean(ks.reduced_inertia))
    out.update(energy_fluctuation_J=dE, flywheel_kg_m2=dE / (coefficient * W * W),
               own_speed_fluctuation=dE / (I_mean * W * W) if I_mean > 0 else None,
               reduced_inertia_mean_kg_m2=I_mean)
    return out

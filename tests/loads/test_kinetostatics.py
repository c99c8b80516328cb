"""Kinetostatics: energy balance over the cycle, the static limit by hand, the Cardan tooth
force against torque / pitch radius, shaking force by Newton's second law for the whole linkage."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cadgen.design import load_design
from cadgen.loads.inertia import BodyMass, body_masses
from cadgen.loads.kinetostatics import LoadCase, cycle_summary, kinetostatics
from tests.conftest import ROOT


def design(name, **over):
    return load_design(ROOT / "designs" / f"{name}.toml", over or None)


def _energy_residual(d, load, n=721):
    full = d.mechanism().motion(np.linspace(0, 2 * math.pi, 721)).ok.all()
    lo, hi = (0.0, 2 * math.pi) if full else (d.motion.start + 1e-3, d.motion.end - 1e-3)
    th = np.linspace(lo, hi, n)
    ks = kinetostatics(d, th, load=load)
    W = load.speed
    h = 1e-4      # d/dt KE = Omega dKE/dtheta, by a fourth-order central difference

    def ke(x):
        return kinetostatics(d, x, load=load).kinetic
    dKE = (-ke(th + 2 * h) + 8 * ke(th + h) - 8 * ke(th - h) + ke(th - 2 * h)) / (12 * h) * W
    lhs = ks.power
    rhs = dKE - ks.load_power - ks.gravity_power + ks.friction_power
    scale = np.nanmax(np.abs(lhs))
    return np.nanmax(np.abs(lhs - rhs)) / scale, ks


@pytest.mark.parametrize("name", ["hoeken", "chebyshev", "cardan"])
@pytest.mark.parametrize("mu", [0.0, 0.15])
def test_energy_balance_pointwise(name, mu):
    """input power = d/dt kinetic energy - load power - gravity power + friction loss."""
    d = design(name)
    load = LoadCase(speed=1000 * 2 * math.pi / 60, force=complex(12.0, -7.0), work_force=25.0,
                    window=(math.radians(100), math.radians(250)), gravity=complex(0.0, -9.81),
                    friction=mu, pin_radius=LoadCase.of(d).pin_radius)
    err, ks = _energy_residual(d, load)
    assert err < 1e-8
    if mu > 0:
        assert np.nanmin(ks.friction_power) >= 0 and np.nanmax(ks.friction_power) > 0


def test_energy_over_the_cycle_and_flywheel():
    """Over a full turn with gravity and inertia only (conservative) the input work is zero;
    the flywheel is dE / (Cs Omega^2) of the energy fluctuation of the torque."""
    d = design("hoeken", **{"load.gravity": [0.0, -9.81, 0.0]})
    th = np.linspace(0, 2 * math.pi, 14401)
    ks = kinetostatics(d, th)
    work = np.trapezoid(ks.torque, th)
    assert abs(work) < 1e-7 * np.max(np.abs(ks.torque)) * 2 * math.pi
    s = cycle_summary(ks, 0.02, True)
    E = np.concatenate([[0], np.cumsum(0.5 * (ks.torque[1:] + ks.torque[:-1]) * np.diff(th))])
    assert s["energy_fluctuation_J"] == pytest.approx(E.max() - E.min(), rel=1e-4)
    assert s["flywheel_kg_m2"] == pytest.approx(s["energy_fluctuation_J"] / (0.02 * ks.speed ** 2))


def test_static_limit_hoeken_by_hand():
    """Hoeken at crank 180 deg (A = (-20, 0), B = (10, 40), tracer (40, 80)), at rest, no
    gravity, 30 N along +x on the tracer: the walker is a two-force member, so the coupler's
    moment about A gives its force k = 80 Fx / 48 = 50 N along B0->B, and the crank torque is
    -A x (F + F_B) = 0.8 N m."""
    d = design("hoeken")
    load = LoadCase(speed=0.0, force=complex(30.0, 0.0))
    ks = kinetostatics(d, [math.pi], load=load)
    assert ks.torque[0] == pytest.approx(0.8, rel=1e-12)
    assert ks.joints["B"][0] == pytest.approx(complex(-30, 40), rel=1e-12)
    assert ks.joints["B0"][0] == pytest.approx(complex(-30, 40), rel=1e-12)
    assert ks.joints["A0"][0] == pytest.approx(complex(0, -40), rel=1e-12)
    assert ks.joints["A"][0] == pytest.approx(complex(0, -40), rel=1e-12)


def test_cardan_tooth_force_is_torque_over_pitch_radius():
    """At rest, a force F on the tracer: the planet's moment about its centre is carried by the
    teeth alone, so Ft = -(T - A) x F / r (r the planet's pitch radius), the radial part
    |Ft| tan(alpha) towards the planet centre, and the input torque is -F . dX/dtheta (virtual
    work, X = r e^{i t} + w e^{-i t})."""
    d = design("cardan", **{"linkage.tracer": [15.0, 5.0]})
    r = d.linkage.ring_radius / 2
    w = complex(15.0, 5.0)
    th = np.linspace(0.1, 6.0, 13)
    F = complex(40.0, -25.0)
    ks = kinetostatics(d, th, load=LoadCase(speed=0.0, force=F))
    A = r * np.exp(1j * th)
    X = A + w * np.exp(-1j * th)
    Ft = -((np.conj(X - A) * F).imag) / r
    np.testing.assert_allclose(ks.extra["tooth_tangential"], Ft, rtol=1e-12, atol=1e-12)
    alpha = math.radians(d.gears.pressure_angle_deg)
    np.testing.assert_allclose(ks.extra["tooth_radial"], np.abs(Ft) * math.tan(alpha), rtol=1e-12)
    radial = (ks.joints["mesh"] * np.conj(A / r)).real
    np.testing.assert_allclose(radial, -np.abs(Ft) * math.tan(alpha), rtol=1e-12, atol=1e-12)
    dX = 1j * A - 1j * w * np.exp(-1j * th)
    np.testing.assert_allclose(ks.torque, -(np.conj(F) * dX).real * 1e-3, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("name", ["hoeken", "cardan"])
def test_shaking_force_is_the_momentum_rate(name):
    """The force on the base = sum of the loads on the links - sum m a_G (Newton for the whole
    moving linkage), with the bodies' accelerations by finite differences of their centroids."""
    d = design(name, **{"load.gravity": [3.0, -9.81, 0.0], "load.force": [5.0, 2.0]})
    bodies = body_masses(d)
    th = np.linspace(0, 2 * math.pi, 20001)
    ks = kinetostatics(d, th, bodies)
    W = ks.speed
    mom = 0
    from cadgen.hardware.layout import part_transforms  # noqa: F401 (frames documented there)
    for b, bm in bodies.items():
        G = _centroid_path(d, b, bm, th)
        aG = np.gradient(np.gradient(G, th, edge_order=2), th, edge_order=2) * W * W * 1e-3
        mom = mom + bm.mass * aG
    g = complex(3.0, -9.81)
    M = sum(bm.mass for bm in bodies.values())
    expect = ks.tracer_force + M * g - mom
    inner = slice(10, -10)
    scale = np.max(np.abs(ks.shaking_force))
    assert np.max(np.abs(ks.shaking_force - expect)[inner]) < 1e-5 * scale


def _centroid_path(d, body, bm: BodyMass, th):
    """World centroid (mm) of a body from the four-bar / Cardan positions alone."""
    if d.kind == "fourbar":
        m = d.mechanism().motion(th)
        frame = {"crank": (0j, np.exp(1j * th)), "coupler": (m.A, (m.B - m.A) / d.linkage.coupler),
                 "walker": (complex(d.linkage.ground, 0), (m.B - d.linkage.ground) / d.linkage.walker)}
    else:
        from cadgen.hardware.layout import planet_phase
        r = d.linkage.ring_radius / 2
        frame = {"carrier": (0j, np.exp(1j * th)),
                 "planet": (r * np.exp(1j * th), np.exp(1j * (planet_phase(d) - th)))}
    o, e = frame[body]
    return o + bm.centroid * e


@pytest.mark.parametrize("name,tracer", [("hoeken", None), ("cardan", [10.0, 6.0])])
def test_shaking_moment_is_the_angular_momentum_rate(name, tracer):
    """The moment on the base about the origin = the loads' moments - dH/dt (H the moving
    parts' angular momentum about the origin, by finite differences of the centroid paths and
    the body angles), the drive's reaction included."""
    over = {"load.gravity": [3.0, -9.81, 0.0], "load.force": [5.0, 2.0]}
    if tracer:
        over["linkage.tracer"] = tracer
    d = design(name, **over)
    bodies = body_masses(d)
    th = np.linspace(0, 2 * math.pi, 20001)
    ks = kinetostatics(d, th, bodies)
    W = ks.speed
    H = 0
    for b, bm in bodies.items():
        G = _centroid_path(d, b, bm, th) * 1e-3
        vG = np.gradient(G, th, edge_order=2) * W
        ang = np.unwrap(np.angle(_frame_dir(d, b, th)))
        w = np.gradient(ang, th, edge_order=2) * W
        H = H + bm.mass * (np.conj(G) * vG).imag + bm.izz * 1e-6 * w
    dH = np.gradient(H, th, edge_order=2) * W
    Tm = d.mechanism().motion(th).tracer.position * 1e-3
    g = complex(3.0, -9.81)
    ext = (np.conj(Tm) * ks.tracer_force).imag + sum(
        bm.mass * (np.conj(_centroid_path(d, b, bm, th) * 1e-3) * g).imag for b, bm in bodies.items())
    expect = ext - dH
    inner = slice(10, -10)
    scale = max(np.max(np.abs(ks.shaking_moment)), np.max(np.abs(ext)))
    assert np.max(np.abs(ks.shaking_moment - expect)[inner]) < 1e-5 * scale


def _frame_dir(d, body, th):
    if d.kind == "fourbar":
        m = d.mechanism().motion(th)
        return {"crank": np.exp(1j * th), "coupler": m.B - m.A, "walker": m.B - d.linkage.ground}[body]
    return {"carrier": np.exp(1j * th), "planet": np.exp(-1j * th)}[body]

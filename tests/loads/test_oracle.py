"""Kinetostatics against an independent multibody model in sympy.physics.mechanics.

The oracle builds each mechanism from reference frames and points (its own loop closure, solved
by sympy's nsolve; its own velocity and acceleration constraints, solved symbolically), takes
the mass centres' accelerations and the bodies' angular momenta from sympy.physics.mechanics,
and solves Newton-Euler for the joint reactions and the input torque. cadgen's closed forms
must give the same joint forces and input torque to 1e-9 relative at random poses, speeds and
loads.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import Point, ReferenceFrame, RigidBody, dynamicsymbols, inertia

from cadgen.design import load_design
from cadgen.hardware.layout import planet_phase
from cadgen.loads.inertia import BodyMass
from cadgen.loads.kinetostatics import LoadCase, kinetostatics
from tests.conftest import ROOT

RTOL = 1e-9


def _rand_bodies(rng, names, scale):
    return {n: BodyMass(float(rng.uniform(0.005, 0.2)),
                        complex(rng.uniform(-0.3, 1.2) * scale, rng.uniform(-0.4, 0.4) * scale),
                        float(rng.uniform(0.5, 50.0)), (n,)) for n in names}


def _rand_load(rng, design):
    ang = rng.uniform(0, 2 * math.pi)
    return LoadCase(speed=float(rng.uniform(5, 110)),
                    force=complex(rng.uniform(-50, 50), rng.uniform(-50, 50)),
                    work_force=float(rng.uniform(0, 80)), window=(0.0, 2 * math.pi),
                    gravity=9.81 * complex(math.cos(ang), math.sin(ang)), friction=0.0,
                    pin_radius={})


def _solve(eqs, unknowns):
    sol = sp.solve(eqs, unknowns, dict=True)
    assert len(sol) == 1
    return {k: float(v) for k, v in sol[0].items()}


def fourbar_oracle(lk, bodies, load, theta):
    """Joint forces (on first member from second, as cadgen.loads.JOINTS) and the torque."""
    a, b, c, d = (lk.crank * 1e-3, lk.coupler * 1e-3, lk.walker * 1e-3, lk.ground * 1e-3)
    u, v = (lk.tracer[0] * 1e-3, lk.tracer[1] * 1e-3)
    t = dynamicsymbols._t
    q2, q3, q4 = dynamicsymbols("q2 q3 q4")
    N = ReferenceFrame("N")
    F1, F2, F3 = N.orientnew("F1", "Axis", [q2, N.z]), N.orientnew("F2", "Axis", [q3, N.z]), \
        N.orientnew("F3", "Axis", [q4, N.z])
    O = Point("A0")
    O.set_vel(N, 0)
    A = O.locatenew("A", a * F1.x)
    B = A.locatenew("B", b * F2.x)
    B0 = O.locatenew("B0", d * N.x)
    loop = (B.pos_from(O) - B0.pos_from(O) - c * F3.x)
    eq = [loop.dot(N.x), loop.dot(N.y)]
    W = load.speed
    # positions by nsolve from a guess on the design branch
    fb_guess = _guess(lk, theta)
    s3, s4 = sp.symbols("s3 s4")
    pos_eq = [e.subs({q2: theta, q3: s3, q4: s4}) for e in eq]
    root = sp.nsolve(pos_eq, [s3, s4], fb_guess, tol=1e-30, prec=40)
    th3, th4 = float(root[0]), float(root[1])
    # velocity and acceleration constraints
    d1 = [sp.diff(e, t) for e in eq]
    d2 = [sp.diff(e, t, 2) for e in eq]
    w3, w4, a3, a4 = sp.symbols("w3 w4 a3 a4")
    subs_pos = {q2: theta, q3: th3, q4: th4}
    rep1 = {q2.diff(t): W, q3.diff(t): w3, q4.diff(t): w4}
    rep2 = {q2.diff(t, 2): 0, q3.diff(t, 2): a3, q4.diff(t, 2): a4}
    vs = _solve([e.subs(rep2).subs(rep1).subs(subs_pos) for e in d1], [w3, w4])
    acc = _solve([e.subs(rep2).subs(rep1).subs(subs_pos).subs(vs) for e in d2], [a3, a4])
    num = {**{q2.diff(t, 2): 0, q3.diff(t, 2): acc[a3], q4.diff(t, 2): acc[a4]},
           **{q2.diff(t): W, q3.diff(t): vs[w3], q4.diff(t): vs[w4]}, **subs_pos}

    second = {k: num[k] for k in (q2.diff(t, 2), q3.diff(t, 2), q4.diff(t, 2))}
    first = {k: num[k] for k in (q2.diff(t), q3.diff(t), q4.diff(t))}

    def val(expr):   # derivatives first, then the coordinates
        return float(sp.sympify(expr).subs(second).subs(first).subs(subs_pos))

    def vec(V):
        return complex(val(V.dot(N.x)), val(V.dot(N.y)))

    frames = {"crank": (F1, O), "coupler": (F2, A), "walker": (F3, B0)}
    G, rb = {}, {}
    for n, (F, origin) in frames.items():
        bm = bodies[n]
        G[n] = origin.locatenew(f"G_{n}", bm.centroid.real * 1e-3 * F.x + bm.centroid.imag * 1e-3 * F.y)
        rb[n] = RigidBody(n, G[n], F, bm.mass, (inertia(F, 0, 0, bm.izz * 1e-6), G[n]))
    Tp = A.locatenew("T", u * F2.x + v * F2.y)
    vT = vec(Tp.pos_from(O).dt(N))
    Fp = load.force
    if load.window is not None and load.work_force > 0:
        Fp = Fp - load.work_force * vT / abs(vT)
    g = load.gravity
    X = sp.symbols("x0:9")
    Fj = {"A0": X[0] * N.x + X[1] * N.y, "A": X[2] * N.x + X[3] * N.y,
          "B": X[4] * N.x + X[5] * N.y, "B0": X[6] * N.x + X[7] * N.y}
    pts = {"A0": O, "A": A, "B": B, "B0": B0}
    on = {"A0": ("crank", None), "A": ("coupler", "crank"), "B": ("coupler", "walker"),
          "B0": ("walker", None)}
    Fpv = Fp.real * N.x + Fp.imag * N.y
    eqs = []
    for n in frames:
        bm = bodies[n]
        force = bm.mass * (g.real * N.x + g.imag * N.y)
        moment = 0 * N.z
        for j, (m_on, m_from) in on.items():
            s = 1 if m_on == n else (-1 if m_from == n else 0)
            if s:
                force += s * Fj[j]
                moment += pts[j].pos_from(G[n]).cross(s * Fj[j])
        if n == "coupler":
            force += Fpv
            moment += Tp.pos_from(G[n]).cross(Fpv)
        if n == "crank":
            moment += X[8] * N.z
        ma = bm.mass * G[n].pos_from(O).dt(N).dt(N)
        Hdot = rb[n].angular_momentum(G[n], N).dt(N)
        lhs_f = force - ma
        lhs_m = moment - Hdot
        eqs += [_num(lhs_f.dot(N.x), val, X), _num(lhs_f.dot(N.y), val, X), _num(lhs_m.dot(N.z), val, X)]
    sol = _solve(eqs, list(X))
    F = {j: complex(sol[X[2 * k]], sol[X[2 * k + 1]]) for k, j in enumerate(on)}
    return F, sol[X[8]]


def _num(expr, val, X):
    """A linear equation in the unknowns X with every other symbol evaluated numerically."""
    expr = sp.expand(expr)
    coeffs = [val(expr.coeff(x)) for x in X]
    rest = val(expr.subs({x: 0 for x in X}))
    return sum(cf * x for cf, x in zip(coeffs, X)) + rest


def _guess(lk, theta):
    from cadgen.kinematics import FourBar
    fb = FourBar(ground=lk.ground, crank=lk.crank, coupler=lk.coupler, walker=lk.walker,
                 branch=lk.branch, tracer=lk.tracer)
    m = fb.motion([theta])
    # perturbed: nsolve must find the root itself
    return [float(m.theta3[0]) + 0.01, float(m.theta4[0]) - 0.01]


def _close(x, y):
    scale = max(abs(y), 1e-12)
    return abs(x - y) <= RTOL * scale


@pytest.mark.parametrize("name,seed", [("hoeken", 1), ("chebyshev", 2), ("hoeken", 3)])
def test_fourbar_matches_sympy_mechanics(name, seed):
    design = load_design(ROOT / "designs" / f"{name}.toml")
    rng = np.random.default_rng(seed)
    bodies = _rand_bodies(rng, ("crank", "coupler", "walker"), design.linkage.crank)
    load = _rand_load(rng, design)
    thetas = rng.uniform(design.motion.start, design.motion.end, 3)
    ks = kinetostatics(design, thetas, bodies, load=load)
    for k, th in enumerate(thetas):
        F, T = fourbar_oracle(design.linkage, bodies, load, float(th))
        scale = max(abs(f) for f in F.values())
        for j, f in F.items():
            assert abs(ks.joints[j][k] - f) <= RTOL * scale, (j, ks.joints[j][k], f)
        assert _close(ks.torque[k], T), (ks.torque[k], T)


def cardan_oracle(design, bodies, load, theta):
    lk = design.linkage
    r = lk.ring_radius / 2 * 1e-3
    alpha = math.radians(design.gears.pressure_angle_deg)
    ph = planet_phase(design)
    t = dynamicsymbols._t
    q = dynamicsymbols("q")
    N = ReferenceFrame("N")
    C = N.orientnew("C", "Axis", [q, N.z])
    P = N.orientnew("P", "Axis", [-q + ph, N.z])
    O = Point("O")
    O.set_vel(N, 0)
    A = O.locatenew("A", r * C.x)
    pitch = O.locatenew("pitch", 2 * r * C.x)
    # the rolling condition: the planet point at the pitch point has zero velocity
    Ppt = A.locatenew("Pp", r * C.x)
    W = load.speed
    def val(e):
        return float(sp.sympify(e).subs(q.diff(t, 2), 0).subs(q.diff(t), W).subs(q, theta))
    v_planet_point = A.pos_from(O).dt(N) + P.ang_vel_in(N).cross(Ppt.pos_from(A))
    assert abs(val(v_planet_point.dot(N.x))) < 1e-12 and abs(val(v_planet_point.dot(N.y))) < 1e-12
    bc, bp = bodies["carrier"], bodies["planet"]
    Gc = O.locatenew("Gc", bc.centroid.real * 1e-3 * C.x + bc.centroid.imag * 1e-3 * C.y)
    Gp = A.locatenew("Gp", bp.centroid.real * 1e-3 * P.x + bp.centroid.imag * 1e-3 * P.y)
    tl = design.mechanism().tracer
    # the tracer (x, y) from the planet centre at q = 0 turns with the planet by -q
    T0 = N.orientnew("T0", "Axis", [-q, N.z])
    Tpt = A.locatenew("T", tl[0] * 1e-3 * T0.x + tl[1] * 1e-3 * T0.y)
    vT = complex(val(Tpt.pos_from(O).dt(N).dot(N.x)), val(Tpt.pos_from(O).dt(N).dot(N.y)))
    Fp = load.force
    if load.window is not None and load.work_force > 0:
        Fp = Fp - load.work_force * vT / abs(vT)
    Fpv = Fp.real * N.x + Fp.imag * N.y
    g = load.gravity.real * N.x + load.gravity.imag * N.y
    RBc = RigidBody("carrier", Gc, C, bc.mass, (inertia(C, 0, 0, bc.izz * 1e-6), Gc))
    RBp = RigidBody("planet", Gp, P, bp.mass, (inertia(P, 0, 0, bp.izz * 1e-6), Gp))
    X = sp.symbols("x0:6")       # F_O (2), F_A (2), Ft, T
    for s in (1, -1):
        Fmesh = X[4] * C.y - s * X[4] * math.tan(alpha) * C.x
        FO, FA = X[0] * N.x + X[1] * N.y, X[2] * N.x + X[3] * N.y
        eqs = []
        fp = bp.mass * g + FA + Fmesh + Fpv - bp.mass * Gp.pos_from(O).dt(N).dt(N)
        mp = (A.pos_from(Gp).cross(FA) + pitch.pos_from(Gp).cross(Fmesh) + Tpt.pos_from(Gp).cross(Fpv)
              - RBp.angular_momentum(Gp, N).dt(N))
        fc = bc.mass * g + FO - FA - bc.mass * Gc.pos_from(O).dt(N).dt(N)
        mc = (O.pos_from(Gc).cross(FO) + A.pos_from(Gc).cross(-FA) + X[5] * N.z
              - RBc.angular_momentum(Gc, N).dt(N))
        for e in (fp.dot(N.x), fp.dot(N.y), mp.dot(N.z), fc.dot(N.x), fc.dot(N.y), mc.dot(N.z)):
            eqs.append(_num(e, val, X))
        sol = _solve(eqs, list(X))
        if s * sol[X[4]] >= 0:
            break
    F = {"O": complex(sol[X[0]], sol[X[1]]), "A": complex(sol[X[2]], sol[X[3]])}
    et = complex(-math.sin(theta), math.cos(theta))
    er = complex(math.cos(theta), math.sin(theta))
    F["mesh"] = sol[X[4]] * et - s * sol[X[4]] * math.tan(alpha) * er
    return F, sol[X[5]], sol[X[4]]


@pytest.mark.parametrize("tracer,seed", [((24.0, 0.0), 4), ((10.0, 7.0), 5)])
def test_cardan_matches_sympy_mechanics(tracer, seed):
    design = load_design(ROOT / "designs" / "cardan.toml", {"linkage.tracer": list(tracer)})
    rng = np.random.default_rng(seed)
    bodies = _rand_bodies(rng, ("carrier", "planet"), 10.0)
    load = _rand_load(rng, design)
    thetas = rng.uniform(0, 2 * math.pi, 3)
    ks = kinetostatics(design, thetas, bodies, load=load)
    for k, th in enumerate(thetas):
        F, T, Ft = cardan_oracle(design, bodies, load, float(th))
        scale = max(abs(f) for f in F.values())
        for j, f in F.items():
            assert abs(ks.joints[j][k] - f) <= RTOL * scale, (j, ks.joints[j][k], f)
        assert _close(ks.torque[k], T)
        assert _close(ks.extra["tooth_tangential"][k], Ft)

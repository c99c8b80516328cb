"""Joint play: the tracer displacement caused by the joints' radial clearances (pure numpy).

Model. Every joint j may sit anywhere within its play ``delta_j`` (mm): the second member of
the joint is offset from the first by a vector ``e_j`` with ``|e_j| <= delta_j`` (a floating
pin in two bores of radial clearance c each: ``delta = 2 c``, the bore minus the pin diameter;
a stylus in one bore: ``delta = c``). A scalar joint (the planet's rotation within the gear
backlash, ``"phi"``: an arc on its pitch circle) has ``|e_j| <= delta_j`` on the real line.

Linearised, the tracer moves by ``sum_j J_j e_j`` with ``J_j`` the 2-column Jacobian of the
exact loop (central differences, step ``h``). Its worst case along a unit direction n is the
support function ``sum_j delta_j |J_j^T n|`` (:func:`worst_case`), attained by
``e_j = delta_j J_j^T n / |J_j^T n|`` to second order (:func:`attained`). Cross-checked by
random clearance vectors through the exact loop (:func:`sampled_max`).

Conventions: points and offsets are complex (x + i y, mm); crank angles ``theta`` (rad) may
have any shape S; every per-pose result has shape S (the direction n may be a complex scalar or
broadcast against S). ``nan`` where the perturbed loop does not close. A *tracer function*
maps offsets ``{name: complex (broadcastable against S)}`` to tracer positions (complex, S or
a broadcast of it); :func:`fourbar_tracer_fn` and :func:`cardan_tracer_fn` build them.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

import numpy as np

TracerFn = Callable[[Mapping[str, complex | np.ndarray]], np.ndarray]
SCALAR_JOINTS = ("phi",)

__all__ = ["FOURBAR_JOINTS", "fourbar_tracer", "fourbar_tracer_fn", "cardan_tracer_fn",
           "fourbar_play", "jacobian", "worst_case", "worst_case_magnitude", "sampled_max", "maximiser",
           "attained", "exact_worst_case"]

#: the four-bar's joints: base->crank at A0, base->walker at B0, crank->coupler at A,
#: walker->coupler at B, coupler->stylus at T
FOURBAR_JOINTS = ("A0", "B0", "A", "B", "T")


def fourbar_tracer(theta, e, *, crank: float, coupler: float, walker: float, ground: float,
                   sigma: int, tracer) -> np.ndarray:
    """Exact tracer (complex, mm) at crank angles theta (rad, shape S) with joint offsets
    e = {A0, B0, A, B, T} (complex mm, broadcast against S): each moves the second member of a
    joint relative to the first. ``tracer`` is the coupler-frame point u + i v (complex or a
    (u, v) pair; an array broadcasts). Branch sigma = sign(cross(B0 - A, B - A))
    (docs/kinematics.md).
    nan where the perturbed loop does not close."""
    a, b, c, d = crank, coupler, walker, ground
    theta = np.asarray(theta, float)
    Ac = e["A0"] + a * np.exp(1j * theta) + e["A"]
    Bc_centre = d + e["B0"] + e["B"]                 # walker circle centre, seen by the coupler
    g = Bc_centre - Ac
    L = np.abs(g)
    x = (b * b - c * c + L * L) / (2 * L)
    h2 = b * b - x * x
    h = np.sqrt(np.where(h2 >= 0, h2, np.nan))
    u = g / L
    B = Ac + x * u + 1j * sigma * h * u
    uv = complex(*tracer) if isinstance(tracer, tuple) else tracer
    return Ac + uv * (B - Ac) / b + e["T"]


def fourbar_tracer_fn(fb, theta, tracer=None) -> TracerFn:
    """Tracer function of a :class:`~cadgen.kinematics.fourbar.FourBar` at crank angles theta
    (rad, shape S); ``tracer`` (complex u + i v, broadcastable) overrides ``fb.tracer``."""
    th = np.asarray(theta, float)
    tr = complex(*fb.tracer) if tracer is None else tracer

    def fn(e):
        return fourbar_tracer(th, e, crank=fb.crank, coupler=fb.coupler, walker=fb.walker,
                              ground=fb.ground, sigma=fb.sigma, tracer=tr)
    return fn


def cardan_tracer_fn(theta, *, planet_radius: float, tracer) -> TracerFn:
    """Tracer function of a Cardan pair at carrier angles theta (rad, shape S): joints O (carrier
    on its shaft), A (planet pin in carrier and planet), T (stylus in its bore) and the scalar
    phi (the planet's free rotation within the gear backlash, an arc on its pitch circle, mm).
    ``tracer`` is the planet-frame point (complex or (x, y), mm)."""
    th = np.asarray(theta, float)
    r = float(planet_radius)
    local = complex(*tracer) if isinstance(tracer, tuple) else tracer

    def fn(e):
        A = e["O"] + r * np.exp(1j * th) + e["A"]
        phi = np.real(e["phi"]) / r
        return A + local * np.exp(-1j * th) * np.exp(1j * phi) + e["T"]
    return fn


def fourbar_play(clearance: float) -> dict[str, float]:
    """Joint play (mm) of a four-bar whose every bore has radial clearance ``clearance`` (mm):
    a floating pin or shaft in two bores (A0, B0, A, B) 2 c, the stylus in one bore (T) c."""
    c = float(clearance)
    return {"A0": 2 * c, "B0": 2 * c, "A": 2 * c, "B": 2 * c, "T": c}


def jacobian(tracer: TracerFn, names, h: float = 1e-6) -> dict[str, list[np.ndarray]]:
    """{joint: columns}: d tracer / d e_j by central differences (step h, mm). A planar joint has
    two columns (d/dx, d/dy), a scalar joint (``phi``) one; each column complex, shape S."""
    zero = {k: 0j for k in names}
    J = {}
    for k in names:
        cols = []
        for du in ((1.0, 0.0), (0.0, 1.0)) if k not in SCALAR_JOINTS else ((1.0, 0.0),):
            ep, em = dict(zero), dict(zero)
            ep[k] = complex(*du) * h
            em[k] = -complex(*du) * h
            cols.append((tracer(ep) - tracer(em)) / (2 * h))
        J[k] = cols
    return J


def worst_case(J: Mapping[str, list], deltas: Mapping[str, float], direction) -> np.ndarray:
    """Linearised worst-case tracer displacement (mm, shape S) along the unit complex
    direction(s) ``direction``: ``sum_j delta_j |J_j^T n|``."""
    tot = 0.0
    for k in deltas:
        comps = [np.real(c * np.conj(direction)) for c in J[k]]   # n . column
        tot = tot + deltas[k] * (np.sqrt(sum(x * x for x in comps)) if k not in SCALAR_JOINTS
                                 else np.abs(comps[0]))
    return tot


def worst_case_magnitude(J, deltas, n_dirs: int = 181) -> np.ndarray:
    """Linearised worst-case displacement magnitude (mm, shape S): the support function's
    maximum over ``n_dirs`` directions in [0, pi]."""
    dirs = np.exp(1j * np.linspace(0, math.pi, n_dirs))
    return np.max(np.stack([worst_case(J, deltas, dv) for dv in dirs]), axis=0)


def sampled_max(tracer: TracerFn, deltas: Mapping[str, float], direction, *, samples: int = 2000,
                rng: np.random.Generator | None = None, shape=None, batch: int = 50) -> np.ndarray:
    """Largest |displacement . n| (mm, shape S) over ``samples`` random clearance vectors
    through the exact loop (half on the clearance circles, the extreme set, half inside), in
    batches of ``batch``. ``shape`` is S (default: that of the unperturbed tracer)."""
    rng = np.random.default_rng(0) if rng is None else rng
    names = list(deltas)
    p0 = tracer({k: 0j for k in names})
    shape = np.shape(p0) if shape is None else tuple(shape)
    bs = (batch,) + (1,) * len(shape)
    samp = np.zeros(np.broadcast_shapes(shape, np.shape(direction)))
    for _ in range(samples // batch):
        e = {}
        for k in names:
            rad = deltas[k] * np.where(rng.random(bs) < 0.5, 1.0, np.sqrt(rng.random(bs)))
            if k in SCALAR_JOINTS:
                e[k] = rad * rng.choice([-1.0, 1.0], size=bs)
            else:
                e[k] = rad * np.exp(2j * math.pi * rng.random(bs))
        dpos = tracer(e) - p0
        samp = np.fmax(samp, np.nanmax(np.abs(np.real(dpos * np.conj(direction))), axis=0))
    return samp


def maximiser(J, deltas, direction) -> dict[str, np.ndarray]:
    """The linear maximiser {joint: offset (complex mm, shape S)} along direction n."""
    e_star = {}
    for k in deltas:
        if k in SCALAR_JOINTS:
            e_star[k] = deltas[k] * np.sign(np.real(J[k][0] * np.conj(direction)))
        else:
            g2 = np.real(J[k][0] * np.conj(direction)) + 1j * np.real(J[k][1] * np.conj(direction))
            e_star[k] = deltas[k] * g2 / np.where(np.abs(g2) > 0, np.abs(g2), 1.0)
    return e_star


def attained(tracer: TracerFn, J, deltas, direction) -> np.ndarray:
    """Displacement . n (mm, shape S) of the linear maximiser through the exact loop: equals
    :func:`worst_case` to second order in the play."""
    p0 = tracer({k: 0j for k in deltas})
    return np.real((tracer(maximiser(J, deltas, direction)) - p0) * np.conj(direction))


def exact_worst_case(tracer: TracerFn, deltas: Mapping[str, float], direction, *,
                     iterations: int = 4, h: float = 1e-6) -> np.ndarray:
    """The worst-case displacement along n (mm, shape S) through the exact loop: starting from
    the linear maximiser, the offsets are re-aimed along the exact loop's gradient at the
    current offsets (the maximiser of the loop linearised there) ``iterations`` times; the
    displacement of the last offsets through the exact loop is returned (nan where the loop
    does not close). Converges to the exact maximum where the loop is smooth on the scale of the
    play (the support function is then nearly linear)."""
    names = list(deltas)
    p0 = tracer({k: 0j for k in names})
    J = jacobian(tracer, names, h)
    e = maximiser(J, deltas, direction)
    for _ in range(iterations):
        def shifted(off, e=e):
            return tracer({k: e[k] + off[k] for k in names})
        e = maximiser(jacobian(shifted, names, h), deltas, direction)
    return np.real((tracer(e) - p0) * np.conj(direction))

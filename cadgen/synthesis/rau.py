"""Rau's approximate-Cardan four-bar from a Cardan pair (ring radius R, tracer offset e,
ellipse vertex 'major' or 'minor'): :func:`rau` and :class:`RauResult`.

The walker is the vertex radius of curvature of the planet point E's ellipse, pivoted at its
curvature centre; the tracer is a point of the planet's pitch circle, chosen by the deviation
from the exact Cardan line (optionally plus the linearised joint play). mm and rad. May import
:mod:`.kernels`, :mod:`cadgen.kinematics` and the ground floor; no other method module, no
spec, no CAD.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import joint_play as jp
from ..kinematics.cardan import CardanPair
from ..kinematics.fourbar import FourBar
from .kernels import TWO_PI, batch_pose


@dataclass(frozen=True, kw_only=True)
class RauResult:
    """Rau's four-bar (mm, rad, in the four-bar frame: crank pivot O at 0, walker pivot on +x).

    The Cardan frame maps onto the four-bar frame by the rotation ``rotation`` (rad) and carrier
    angle theta_c maps onto crank angle theta_c + rotation. The interval starts at the design
    pose (the change point: all joints collinear) and runs ``span`` on ``branch``. With joint
    play, the interval is ``[design_crank + start_offset, design_crank + span]``: it starts away
    from the change point, where the play's effect on the tracer is unbounded.
    """

    ring_radius: float
    e: float
    vertex: str
    crank: float
    coupler: float
    walker: float
    ground: float
    branch: int
    tracer: tuple[float, float]
    tracer_angle: float
    rotation: float
    design_crank: float
    cardan_tracer: tuple[float, float]
    span: float
    branch_limit: float
    line_deviation: float
    position_deviation: float
    tolerance: float | None

    start_offset: float = 0.0
    #: joint play {A0, B0, A, B, T} (mm) the span was chosen with (None: deviation only)
    play: dict | None = None
    #: max over the interval of the linearised worst-case joint-play displacement normal to the
    #: exact Cardan line (mm; None without play)
    play_deviation: float | None = None
    #: max over the interval of line deviation + joint-play displacement (mm; None without play)
    budget: float | None = None

    @property
    def start(self) -> float:
        """Motion start: just past the change point (velocities are undefined on it)."""
        return self.design_crank + self.start_offset

    @property
    def end(self) -> float:
        return self.design_crank + self.span

    @property
    def usable(self) -> float:
        """Length of the motion interval (rad)."""
        return self.span - self.start_offset

    def fourbar(self):
        return FourBar(ground=self.ground, crank=self.crank, coupler=self.coupler,
                       walker=self.walker, branch=self.branch, tracer=self.tracer)

    def cardan(self):
        return CardanPair(ring_radius=self.ring_radius, tracer=self.cardan_tracer)

    def cardan_line(self):
        """(point, unit direction) of the exact Cardan line in the four-bar frame."""
        el = self.cardan().ellipse()
        return 0j, complex(math.cos(el["major_angle"] + self.rotation),
                           math.sin(el["major_angle"] + self.rotation))


def _rau_geometry(R, e, vertex):
    r = R / 2.0
    if vertex == "major":
        thc = 0.0
        E0 = complex(r + e, 0.0)
        rho = (r - e) ** 2 / (r + e)
    else:
        thc = math.pi / 2
        E0 = 1j * (r - e)
        rho = (r + e) ** 2 / abs(r - e)
    A0 = r * complex(math.cos(thc), math.sin(thc))
    C = E0 * (1.0 - rho / abs(E0))
    return r, thc, A0, E0, rho, C


def _rau_paths(R, e, vertex, tracer_angles, t):
    """Four-bar and Cardan tracer paths (four-bar frame) for tracer angles (K,) and offsets
    t (N,) from the design pose, plus (fourbar params, rotation, design crank, line dirs)."""
    r, thc, A0, E0, rho, C = _rau_geometry(R, e, vertex)
    rot = -math.atan2(C.imag, C.real)
    d = abs(C)
    ae = (E0 - A0) / e                                   # unit A->E at the design pose
    th_star = thc + rot
    # branch on the t > 0 side, from the Cardan pose a little past the design pose
    dt = 1e-3
    Ac = r * np.exp(1j * (thc + dt))
    Ec = Ac + (E0 - A0) * np.exp(-1j * dt)
    rr = np.exp(1j * rot)
    Af, Ef = Ac * rr, Ec * rr
    sigma = 1 if ((np.conj(d - Af) * (Ef - Af)).imag) > 0 else -1
    beta = np.asarray(tracer_angles, dtype=float)[:, None]
    w = r * np.exp(1j * beta)                             # coupler-frame tracer (u + i v)
    A, eu, ok = batch_pose(r, e, rho, d, th_star + t[None, :] + 0 * beta, sigma)
    Xf = A + w * eu
    k = w * ae                                            # planet offset (world, design pose)
    kc = k * np.exp(1j * thc)                             # CardanPair tracer (at carrier 0)
    thcs = thc + t[None, :]
    Xc = (r * np.exp(1j * thcs) + kc * np.exp(-1j * thcs)) * rr
    # exact Cardan line direction: angle(kc) / 2 (CardanPair.ellipse), rotated
    ldir = np.exp(1j * (np.angle(kc[:, 0]) / 2.0 + rot))
    return dict(r=r, e=e, rho=rho, d=d, rot=rot, th_star=th_star, sigma=sigma, w=w[:, 0],
                kc=kc[:, 0], Xf=Xf, Xc=Xc, ok=ok, ldir=ldir)


def _rau_budget(R, e, vertex, betas, t, play):
    """Line deviation and linearised worst-case joint-play displacement normal to the exact
    Cardan line (mm, both (K, N)) for tracer angles betas (K,) at offsets t (N,) from the design
    pose; ``play`` {A0, B0, A, B, T} (mm, see :mod:`cadgen.kinematics.joint_play`). nan /
    inf where the loop does not close."""
    P = _rau_paths(R, e, vertex, betas, t)
    ldir = P["ldir"][:, None]
    dev = np.where(P["ok"], np.abs((P["Xf"] * np.conj(ldir)).imag), np.inf)
    th = P["th_star"] + np.asarray(t, float)[None, :]
    w = P["w"][:, None]

    def fn(off):
        return jp.fourbar_tracer(th, off, crank=P["r"], coupler=P["e"], walker=P["rho"],
                                 ground=P["d"], sigma=P["sigma"], tracer=w)
    J = jp.jacobian(fn, list(play))
    pl = jp.worst_case(J, play, 1j * ldir)
    pl = np.where(P["ok"] & np.isfinite(pl), pl, np.inf)
    return dev, pl, P


def _runs(mask):
    """(start, stop) index of the longest run of True in each row of mask (K, N); stop
    exclusive, (0, 0) for a row without True."""
    K, N = mask.shape
    best = np.zeros((K, 2), dtype=int)
    for k in range(K):
        m = np.r_[False, mask[k], False].astype(np.int8)
        d = np.diff(m)
        st, en = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        if st.size:
            j = int(np.argmax(en - st))
            best[k] = st[j], en[j]
    return best


def _bisect(f, good, bad, iters=50):
    """The crossing of f (<= 0 at good, > 0 at bad) between good and bad."""
    for _ in range(iters):
        m = 0.5 * (good + bad)
        if f(m) <= 0:
            good = m
        else:
            bad = m
    return good


def rau(*, ring_radius: float, e: float, vertex: str = "major", tracer_angle: float | None = None,
        tolerance: float | None = None, span: float | None = None, step: float = math.radians(0.05),
        n_angles: int = 360, start_offset: float = math.radians(0.1),
        play: dict | None = None) -> RauResult:
    """Rau's approximate-Cardan four-bar.

    ring_radius R (mm; planet r = R/2), e (mm, the planet point E's distance from the planet
    centre, e != r), vertex 'major' / 'minor' of E's ellipse. The walker is the vertex radius of
    curvature (b^2/a or a^2/b) pivoted at the curvature centre; crank = r, coupler = e.
    The tracer is a point of the planet's pitch circle at ``tracer_angle`` (rad, from A->E in the
    coupler frame); None picks the best one on a grid of ``n_angles``.
    Give ``tolerance`` (mm, deviation from the exact Cardan line) to get the largest usable span
    from the design pose, or ``span`` (rad) to get the deviation over it; with neither, the span
    is the branch limit (next toggle) less 1 degree. The motion interval starts
    ``start_offset`` past the design pose: the design pose is the change point, where the
    velocities are undefined. ValueError on impossible input.

    ``play`` {A0, B0, A, B, T} (mm; :func:`cadgen.kinematics.joint_play.fourbar_play` of a
    radial clearance), with ``tolerance``: the paper's criterion (section 2). The interval is
    the longest crank interval on the branch (after the design pose, before the branch limit
    less 1 degree) where, at every pose, the deviation from the exact Cardan line plus the
    linearised worst-case joint-play displacement normal to that line is <= tolerance; it
    starts away from the change point (where the play's effect is unbounded). Grid ``step``,
    ends refined by bisection; the tracer angle with the longest interval is chosen.
    """
    R, e = float(ring_radius), float(e)
    if not (R > 0 and e > 0):
        raise ValueError("ring_radius and e must be > 0")
    r = R / 2
    if abs(e - r) <= 1e-9 * R:
        raise ValueError(f"e = r = {r:g} mm: E runs on an exact straight line, its vertex "
                         "radius is 0 or infinite and there is no four-bar to build")
    if vertex not in ("major", "minor"):
        raise ValueError(f"vertex must be 'major' or 'minor', got {vertex!r}")
    geo = _rau_paths(R, e, vertex, [0.0], np.zeros(1))
    fb0 = FourBar(ground=geo["d"], crank=geo["r"], coupler=e, walker=geo["rho"],
                  branch=geo["sigma"])
    ths = geo["th_star"]
    # branch limit: the next toggle / change point / unassembled crank after the design pose
    lim = TWO_PI
    for ev in fb0.events():
        if ev.kind in ("toggle", "change_point"):
            dd = (ev.crank - ths) % TWO_PI
            if dd > 1e-6:
                lim = min(lim, dd)
    gaps = fb0.unassembled_in(ths, ths + TWO_PI)
    if gaps:
        lim = min(lim, gaps[0][0] - ths)
    if play is not None and tolerance is None:
        raise ValueError("joint play needs a tolerance (mm) to choose the interval by")
    if play is not None and set(play) != {"A0", "B0", "A", "B", "T"}:
        raise ValueError(f"play must give A0, B0, A, B, T; got {sorted(play)}")
    if play is not None and not all(v >= 0 and math.isfinite(v) for v in play.values()):
        raise ValueError("play must be finite and >= 0")
    if span is not None and span > lim:
        raise ValueError(f"span {math.degrees(span):.3f} deg passes the branch limit "
                         f"{math.degrees(lim):.3f} deg from the design pose")
    tmax = span if span is not None else lim - math.radians(1.0)
    if tmax <= 0:
        raise ValueError("the branch has no usable crank range")
    n = max(int(math.ceil(tmax / step)) + 1, 3)
    t = np.linspace(0.0, tmax, n)
    betas = np.array([tracer_angle]) if tracer_angle is not None else \
        np.linspace(0, TWO_PI, n_angles, endpoint=False)
    if play is not None:
        return _rau_with_play(R, e, vertex, betas, t, tolerance, play, lim)
    P = _rau_paths(R, e, vertex, betas, t)
    ldir = P["ldir"]
    dev = np.abs((P["Xf"] * np.conj(ldir)[:, None]).imag)          # distance to the line
    dev = np.where(P["ok"], dev, np.inf)
    cm = np.maximum.accumulate(dev, axis=1)
    if tolerance is not None:
        within = cm <= tolerance
        idx = np.where(within.any(axis=1), within.shape[1] - 1 - np.argmax(within[:, ::-1], axis=1), 0)
        # contiguous from 0: cm is monotone, so the last True is the extent
        spans = t[idx]
        k = int(np.argmax(spans - 1e-12 * cm[np.arange(len(betas)), idx]))
        sp = float(spans[k])
        iend = int(idx[k])
    else:
        k = int(np.argmin(cm[:, -1]))
        sp = float(tmax)
        iend = n - 1
    pos = float(np.max(np.abs(P["Xf"][k, : iend + 1] - P["Xc"][k, : iend + 1])))
    return _rau_result(R, e, vertex, P, k, betas, lim, span=sp,
                       line_deviation=float(cm[k, iend]), position_deviation=pos,
                       tolerance=tolerance, start_offset=min(start_offset, 0.5 * sp))


def _rau_result(R, e, vertex, P, k, betas, lim, **interval) -> RauResult:
    """The RauResult of tracer angle ``betas[k]`` of the paths ``P`` (:func:`_rau_paths`);
    ``interval``: span, deviations, tolerance, start offset (and play figures)."""
    w = P["w"][k]
    return RauResult(ring_radius=R, e=e, vertex=vertex, crank=P["r"], coupler=e,
                     walker=P["rho"], ground=P["d"], branch=P["sigma"],
                     tracer=(float(w.real), float(w.imag)), tracer_angle=float(betas[k]),
                     rotation=P["rot"], design_crank=P["th_star"],
                     cardan_tracer=(float(P["kc"][k].real), float(P["kc"][k].imag)),
                     branch_limit=float(lim), **interval)


def _rau_with_play(R, e, vertex, betas, t, tol, play, lim):
    dev, pl, P = _rau_budget(R, e, vertex, betas, t, play)
    tot = dev + pl
    ok = tot <= tol
    ok[:, 0] = False                                    # never the change point itself
    runs = _runs(ok)
    length = t[np.maximum(runs[:, 1] - 1, 0)] - t[runs[:, 0]]
    length = np.where(runs[:, 1] > runs[:, 0], length, -1.0)
    if length.max() < 0:
        k, i0, i1, ts, te = int(np.argmin(np.nanmin(tot, axis=1))), 0, 0, 0.0, 0.0
    else:
        k = int(np.argmax(length))
        i0, i1 = int(runs[k, 0]), int(runs[k, 1]) - 1
        beta = betas[k:k + 1]

        def f(x):
            d_, p_, _ = _rau_budget(R, e, vertex, beta, np.array([x]), play)
            return float(d_[0, 0] + p_[0, 0]) - tol
        ts = _bisect(f, t[i0], t[i0 - 1]) if i0 > 0 else float(t[i0])
        te = _bisect(f, t[i1], t[i1 + 1]) if i1 + 1 < len(t) else float(t[i1])
    tt = np.unique(np.r_[ts, t[(t > ts) & (t < te)], te])
    dv, pv, Q = _rau_budget(R, e, vertex, betas[k:k + 1], tt, play)
    pos = float(np.max(np.abs(Q["Xf"][0] - Q["Xc"][0])))
    return _rau_result(R, e, vertex, P, k, betas, lim, span=float(te),
                       line_deviation=float(dv.max()), position_deviation=pos, tolerance=tol,
                       start_offset=float(ts), play={k_: float(v) for k_, v in play.items()},
                       play_deviation=float(pv.max()), budget=float((dv + pv).max()))

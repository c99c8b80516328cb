"""Straight-line synthesis of four-bars: constructions and nonlinear programming.

Pure numpy/scipy (no CAD, no TOML). Lengths in crank units or mm as stated, angles in rad.

Constructions
    :func:`rau`        Rau's approximate-Cardan four-bar from a Cardan pair (ring radius R,
                       tracer offset e, ellipse vertex 'major' or 'minor').
    :func:`ball_tracer` / :func:`ball_search`   the tracer at Ball's point of a pose, and a search
                       over proportions and pose for the best Ball's-point line.
    :func:`positions`  synthesis from infinitely close positions (paper, section 3).

Nonlinear programming (:func:`optimize_line`, :func:`optimize_points`)
    Global phase: scipy ``differential_evolution`` (seeded, ``polish=False``, vectorised: the
    whole population and all window angles are evaluated in one numpy call). For a general
    four-bar the search runs over the link lengths and the window start only: the tracer path
    X_k = A_k + w e_k (w = u + i v, e_k the unit vector A->B) is linear in w, and so is the
    line-fit residual in the homogeneous unknowns z = (q, q w, c) (q = conj of the line direction,
    not normalised): r_k = Im(q A_k) + Im(q w e_k) - c, and the chord stroke Re(q (X_N - X_0)) is
    linear in z too. The ratio (residual / stroke) is homogeneous of degree 0 in z, so the best
    tracer for given lengths is a 5x5 linear solve (least squares, sharpened towards the minimax
    by Lawson reweighting) and, exactly, a small LP (:func:`best_tracer_lp`).
    Local phase: SLSQP on the smooth epigraph form of the minimum zone
    (min 2h / S subject to |Im(e^{-i phi} X_k) - m| <= h) with every constraint as a constraint.
    The caller re-verifies the result with the kinematic core before writing anything.
"""
from __future__ import annotations

import math
import warnings
import time
from dataclasses import dataclass, field

import numpy as np

from ..kinematics.loop import cos_transmission, solve_loop

TWO_PI = 2.0 * math.pi
LINKS = ("crank", "coupler", "walker", "ground")


# =============================================================================== batch kinematics
def batch_pose(a, b, c, d, theta, sigma):
    """A, e = unit(B - A), ok for parameter columns (P, 1) and angles theta (P, N) or (N,)."""
    sol = solve_loop(a, b, c, d, theta, sigma, order=0)
    return sol.A, sol.z3 / b, sol.ok


batch_cos_mu = cos_transmission


def zone_width_batch(X, iters: int = 60, span: float = 0.35):
    """Approximate minimum-zone (width, stroke, angle) of P paths X (P, N) complex, vectorised.

    Golden-section search of the zone direction near the end-to-end chord (a straight-ish path
    has its zone direction within a few width/stroke radians of the chord). Upper bound of the
    exact width; used by the global phase only.
    """
    ch = X[:, -1] - X[:, 0]
    ch = np.where(np.abs(ch) > 0, ch, 1.0)
    t0 = ch / np.abs(ch)
    Y = (X - X[:, :1]) * np.conj(t0)[:, None]

    def width(phi):
        Z = Y * np.exp(-1j * phi)[:, None]
        im = Z.imag
        return im.max(axis=1) - im.min(axis=1)

    g = (math.sqrt(5) - 1) / 2
    lo = np.full(X.shape[0], -span)
    hi = np.full(X.shape[0], span)
    for _ in range(iters):
        x1 = hi - g * (hi - lo)
        x2 = lo + g * (hi - lo)
        left = width(x1) < width(x2)
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
    phi = 0.5 * (lo + hi)
    Z = Y * np.exp(-1j * phi)[:, None]
    w = Z.imag.max(axis=1) - Z.imag.min(axis=1)
    s = Z.real.max(axis=1) - Z.real.min(axis=1)
    return w, s, np.angle(t0) + phi


def fit_tracer_batch(A, e, lawson: int = 12, ridge: float = 1e-12):
    """Best tracer w = u + i v (P,) for each row of A, e (P, N): least squares straightness /
    stroke, Lawson-reweighted towards the minimax. Rows with nan give nan."""
    P, N = A.shape
    F = np.stack([A.imag, A.real, e.imag, e.real, -np.ones_like(A.real)], axis=-1)   # (P,N,5)
    dA = A[:, -1] - A[:, 0]
    de = e[:, -1] - e[:, 0]
    s = np.stack([dA.real, -dA.imag, de.real, -de.imag, np.zeros(P)], axis=-1)       # (P,5)
    wts = np.full((P, N), 1.0 / N)
    eye = np.eye(5) * ridge
    z = None
    for it in range(lawson + 1):
        Q = np.einsum("pn,pni,pnj->pij", wts, F, F)
        scale = np.einsum("pii->p", Q)[:, None, None]
        Q = Q + eye * np.where(np.isfinite(scale), scale, 1.0)
        try:
            z = np.linalg.solve(Q, s[..., None])[..., 0]
        except np.linalg.LinAlgError:
            z = np.full((P, 5), np.nan)
        r = np.abs(np.einsum("pni,pi->pn", F, z))
        if it < lawson:
            wts = wts * r
            tot = wts.sum(axis=1, keepdims=True)
            wts = np.where(tot > 0, wts / np.where(tot > 0, tot, 1.0), 1.0 / N)
            wts = np.maximum(wts, 1e-12)
    q = z[:, 0] + 1j * z[:, 1]
    om = z[:, 2] + 1j * z[:, 3]
    with np.errstate(invalid="ignore", divide="ignore"):
        return om / q


def best_tracer_lp(A, e, radius=None):
    """Exact minimax straightness / chord-stroke tracer for one path family (A, e: (N,)).

    LP in z = (q_r, q_i, w_r, w_i, c, h): minimise h subject to |F z| <= h, s . z = 1.
    Returns (tracer w, ratio 2h) or (None, inf). ``radius`` (tracer distance bound) is applied
    afterwards by scaling w (the LP cannot hold |w| <= R exactly).
    """
    from scipy.optimize import linprog
    N = A.shape[0]
    F = np.stack([A.imag, A.real, e.imag, e.real, -np.ones(N)], axis=-1)
    dA, de = A[-1] - A[0], e[-1] - e[0]
    s = np.array([dA.real, -dA.imag, de.real, -de.imag, 0.0])
    one = -np.ones((N, 1))
    A_ub = np.vstack([np.hstack([F, one]), np.hstack([-F, one])])
    res = linprog(np.r_[np.zeros(5), 1.0], A_ub=A_ub, b_ub=np.zeros(2 * N),
                  A_eq=np.r_[s, 0.0][None, :], b_eq=[1.0],
                  bounds=[(None, None)] * 5 + [(0, None)], method="highs")
    if res.status != 0:
        return None, math.inf
    z = res.x
    w = complex(z[2], z[3]) / complex(z[0], z[1])
    if radius is not None and abs(w) > radius:
        w = w * radius / abs(w)
    return w, 2 * z[5]


# =============================================================================== problem
@dataclass(frozen=True, kw_only=True)
class LineProblem:
    """A straight-line synthesis problem in crank units (crank = 1), scaled to mm at the end.

    window        crank window (rad), 0 < window < 2 pi
    start         window start (rad) or None (free, searched)
    family        'general' (tracer fitted anywhere within ``tracer_radius`` crank lengths of
                  A) or 'hoeken' (walker = coupler, tracer on AB extended, AP = 2 coupler)
    branch        +1 open / -1 crossed
    ratio_bounds  (lo, hi) per link in crank lengths: {'coupler', 'walker', 'ground'}
    stroke        wanted stroke (mm); the design is scaled to it: mm = stroke / S per crank unit
    mm_bounds     {link: (lo, hi)} in mm (applied through the scale)
    fixed         {link: mm} links held at a length (equality through the scale)
    min_transmission / max_transmission  (rad) over the window (or the whole turn with
                  ``transmission_full_turn``); None = off
    crank_rotates True: Grashof crank-rocker (Barker +++) required; False: not required
    footprint     (xmin, ymin, xmax, ymax) mm box for joints and tracer over the window, or None
    max_velocity_variation  (v_max - v_min) / v_mean over the window, or None
    samples       window samples in the search
    """

    window: float
    start: float | None = None
    family: str = "general"
    branch: int = 1
    ratio_bounds: dict = field(default_factory=lambda: {"coupler": (0.3, 8.0), "walker": (0.3, 8.0),
                                                        "ground": (0.3, 8.0)})
    tracer_radius: float = 10.0
    stroke: float = 100.0
    mm_bounds: dict = field(default_factory=dict)
    fixed: dict = field(default_factory=dict)
    min_transmission: float | None = None
    max_transmission: float | None = None
    transmission_full_turn: bool = False
    crank_rotates: bool | None = None
    footprint: tuple | None = None
    max_velocity_variation: float | None = None
    samples: int = 121

    # ---------------------------------------------------------------- variable layout
    @property
    def names(self) -> list[str]:
        if self.family == "hoeken":
            v = ["coupler", "ground"]
        else:
            v = ["coupler", "walker", "ground"]
        if self.start is None:
            v.append("start")
        return v

    def de_bounds(self) -> list[tuple[float, float]]:
        out = []
        for n in self.names:
            if n == "start":
                out.append((-math.pi, math.pi))
            else:
                out.append(tuple(self.ratio_bounds[n]))
        return out

    def unpack(self, Y):
        """Y (D, P) -> dict of (P, 1) arrays: a, b, c, d, t0 (crank units, rad)."""
        Y = np.atleast_2d(np.asarray(Y, dtype=float))
        cols = {n: Y[i][:, None] for i, n in enumerate(self.names)}
        P = Y.shape[1]
        one = np.ones((P, 1))
        b = cols["coupler"]
        c = b if self.family == "hoeken" else cols["walker"]
        d = cols["ground"]
        t0 = cols["start"] if "start" in cols else one * self.start
        return {"a": one, "b": b, "c": c, "d": d, "t0": t0}

    def thetas(self, t0, n=None):
        n = self.samples if n is None else n
        return t0 + self.window * np.linspace(0.0, 1.0, n)[None, :]


# =============================================================================== evaluation
def _violations(prob: LineProblem, p, X, ok, theta, stroke_units):
    """Constraint values g >= 0 (P, m) for the parameter columns p, paths X (P, N)."""
    a, b, c, d = p["a"], p["b"], p["c"], p["d"]
    g = []
    scale = prob.stroke / np.where(stroke_units > 0, stroke_units, np.nan)[:, None]   # mm / unit
    lens = {"crank": a, "coupler": b, "walker": c, "ground": d}
    for k, (lo, hi) in prob.mm_bounds.items():
        L = scale * lens[k]
        g += [(L - lo) / max(lo, 1.0), (hi - L) / max(hi, 1.0)]
    for k, val in prob.fixed.items():
        L = scale * lens[k]
        # held within 0.5 %: the finished design is rescaled to hold it exactly, which moves
        # the stroke by the same factor (the stroke tolerance is 1 %)
        g.append(5e-3 - np.abs(L - val) / val)
    if prob.min_transmission is not None or prob.max_transmission is not None:
        th = theta
        if prob.transmission_full_turn:
            th = np.linspace(0, TWO_PI, 73)[None, :] + 0 * a
        else:
            th = np.concatenate([theta, _interior_0pi(theta)], axis=1)
        cm = batch_cos_mu(a, b, c, d, th)
        if prob.min_transmission is not None:   # mu >= lo  <=>  cos mu <= cos lo ; mu <= pi - lo
            lo = prob.min_transmission
            g.append((math.cos(lo) - np.nanmax(np.abs(cm), axis=1, keepdims=True))
                     if prob.max_transmission is None else (math.cos(lo) - np.nanmax(cm, axis=1, keepdims=True)))
        if prob.max_transmission is not None:
            g.append(np.nanmin(cm, axis=1, keepdims=True) - math.cos(prob.max_transmission))
    if prob.crank_rotates:
        T1, T2, T3 = d + b - a - c, d + c - a - b, b + c - d - a
        g += [T1, T2, T3]
    if prob.footprint is not None:
        x0, y0, x1, y1 = prob.footprint
        A, e, _ = batch_pose(a, b, c, d, theta, prob.branch)
        A, e = np.where(np.isfinite(A), A, 1e30), np.where(np.isfinite(e), e, 0)
        pts = np.concatenate([A, A + b * e, X, d + 0 * A[:, :1], 0 * A[:, :1]], axis=1) * scale
        with warnings.catch_warnings():   # an unassembled candidate has no points: nan = infeasible
            warnings.simplefilter("ignore", RuntimeWarning)
            g += [(np.nanmin(pts.real, axis=1, keepdims=True) - x0) / prob.stroke,
                  (x1 - np.nanmax(pts.real, axis=1, keepdims=True)) / prob.stroke,
                  (np.nanmin(pts.imag, axis=1, keepdims=True) - y0) / prob.stroke,
                  (y1 - np.nanmax(pts.imag, axis=1, keepdims=True)) / prob.stroke]
    if prob.max_velocity_variation is not None:
        v = np.abs(np.diff(X, axis=1))
        vm = np.nanmean(v, axis=1, keepdims=True)
        vv = (np.nanmax(v, axis=1, keepdims=True) - np.nanmin(v, axis=1, keepdims=True)) / vm
        g.append(prob.max_velocity_variation - vv)
    if not g:
        return np.zeros((X.shape[0], 0))
    return np.hstack([np.broadcast_to(x, (X.shape[0], x.shape[1])) if x.shape[0] == X.shape[0]
                      else x for x in g])


def _interior_0pi(theta):
    """Multiples of pi inside each row's [theta0, theta_end] (else the row's first angle)."""
    t0, t1 = theta[:, :1], theta[:, -1:]
    out = []
    for base in (0.0, math.pi):
        k = np.ceil((t0 - base) / TWO_PI)
        th = base + k * TWO_PI
        out.append(np.where(th <= t1, th, t0))
    return np.hstack(out)


def evaluate_line(prob: LineProblem, Y, *, exact_zone=False):
    """Objective (zone / stroke) and details for columns Y (D, P). Returns dict of arrays."""
    p = prob.unpack(Y)
    a, b, c, d, t0 = p["a"], p["b"], p["c"], p["d"], p["t0"]
    theta = prob.thetas(t0)
    A, e, ok = batch_pose(a, b, c, d, theta, prob.branch)
    # the window must not cross a toggle / change point: the transmission angle must stay
    # strictly inside (0, pi) on the window including its interior multiples of pi
    th_all = np.concatenate([theta, _interior_0pi(theta)], axis=1)
    cm = batch_cos_mu(a, b, c, d, th_all)
    margin = 1.0 - np.max(np.abs(cm), axis=1)          # > 0 required
    allok = ok.all(axis=1) & (margin > 1e-9)
    Asafe = np.where(ok, A, 0.0)
    esafe = np.where(ok, e, 1.0)
    if prob.family == "hoeken":
        w = (2.0 * b[:, 0]).astype(complex)
    else:
        w = fit_tracer_batch(Asafe, esafe)
        bad = ~np.isfinite(w)
        w = np.where(bad, 0.0, w)
        big = np.abs(w) > prob.tracer_radius
        w = np.where(big, w * prob.tracer_radius / np.where(big, np.abs(w), 1.0), w)
    X = Asafe + w[:, None] * esafe
    width, stroke, ang = zone_width_batch(X)
    g = _violations(prob, p, X, ok, theta, stroke)
    viol = np.sum(np.maximum(-g, 0.0), axis=1) if g.shape[1] else np.zeros(X.shape[0])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = width / stroke
    feasible = allok & (viol <= 0) & np.isfinite(ratio) & (stroke > 1e-6)
    return {"ratio": ratio, "w": w, "feasible": feasible, "viol": viol, "margin": margin,
            "allok": allok, "stroke": stroke, "angle": ang, "width": width}


def _penalised(prob: LineProblem, Y):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ev = evaluate_line(prob, Y)
    f = np.where(ev["feasible"], ev["ratio"], np.nan)
    pen = 10.0 + ev["viol"] + np.where(ev["allok"], 0.0, 10.0 + np.maximum(-ev["margin"], 0))
    return np.where(np.isfinite(f), f, pen)


# =============================================================================== polish (SLSQP)
def _polish_line(prob: LineProblem, y0, w0, maxiter=200):
    """SLSQP on the epigraph form over (outer vars, [u, v], phi, m, h). Returns (y, w)."""
    from scipy.optimize import minimize
    D = len(prob.names)
    general = prob.family != "hoeken"
    p = prob.unpack(np.asarray(y0)[:, None])
    theta = prob.thetas(p["t0"])
    A, e, ok = batch_pose(p["a"], p["b"], p["c"], p["d"], theta, prob.branch)
    X = A + w0 * e
    from ..kinematics.straightness import minimum_zone
    xy = np.stack([X[0].real, X[0].imag], axis=1)
    z = minimum_zone(xy)
    phi = z.angle
    m = z.offset_mid
    h = 0.5 * z.width
    x0 = list(y0) + ([w0.real, w0.imag] if general else []) + [phi, m, h]
    x0 = np.array(x0, dtype=float)
    scale_h = max(h, 1e-12)

    def parts(xv):
        xv = np.atleast_2d(xv)                   # (K, nv)
        Y = xv[:, :D].T
        pp = prob.unpack(Y)
        th = prob.thetas(pp["t0"])
        A, e, ok = batch_pose(pp["a"], pp["b"], pp["c"], pp["d"], th, prob.branch)
        if general:
            w = (xv[:, D] + 1j * xv[:, D + 1])[:, None]
        else:
            w = 2.0 * pp["b"]
        X = A + w * e
        ph, mm, hh = xv[:, -3:-2], xv[:, -2:-1], xv[:, -1:]
        rot = X * np.exp(-1j * ph)
        r = rot.imag - mm
        S = rot.real[:, -1:] - rot.real[:, :1]
        return pp, th, A, e, ok, X, r, S, hh, w

    def cons(xv):
        pp, th, A, e, ok, X, r, S, hh, w = parts(xv)
        K = X.shape[0]
        out = [(hh - r) / scale_h, (hh + r) / scale_h]
        th_all = np.concatenate([th, _interior_0pi(th)], axis=1)
        cm = batch_cos_mu(pp["a"], pp["b"], pp["c"], pp["d"], th_all)
        out.append(1.0 - 1e-7 - np.abs(cm))                  # assembled, no toggle crossing
        g = _violations(prob, pp, X, ok, th, S[:, 0])
        if g.shape[1]:
            out.append(g)
        if general:
            out.append((prob.tracer_radius ** 2 - np.abs(w) ** 2) / prob.tracer_radius ** 2)
        return np.hstack([np.broadcast_to(o, (K, o.shape[1])) for o in out])

    def jac_batch(fun, xv):
        hstep = 1e-7 * np.maximum(1.0, np.abs(xv))
        hstep[-1] = 1e-4 * scale_h
        hstep[-2] = 1e-7
        E = np.diag(hstep)
        Xp = xv[None, :] + E
        Xm = xv[None, :] - E
        fp = fun(Xp)
        fm = fun(Xm)
        return ((fp - fm) / (2 * hstep[:, None])).T

    def fob(xv):
        pp, th, A, e, ok, X, r, S, hh, w = parts(xv)
        return 100.0 * 2.0 * hh[:, 0] / S[:, 0]

    lb = [lo for lo, _ in prob.de_bounds()] + ([-prob.tracer_radius] * 2 if general else []) \
        + [None, None, 0.0]
    ub = [hi for _, hi in prob.de_bounds()] + ([prob.tracer_radius] * 2 if general else []) \
        + [None, None, None]
    # the start bound is only a search range, not a constraint
    for i, n in enumerate(prob.names):
        if n == "start":
            lb[i], ub[i] = None, None
    res = minimize(lambda xv: float(fob(xv[None, :])[0]), x0,
                   jac=lambda xv: jac_batch(fob, xv)[0],
                   constraints=[{"type": "ineq", "fun": lambda xv: cons(xv[None, :])[0],
                                 "jac": lambda xv: jac_batch(lambda Z: cons(Z), xv)}],
                   bounds=list(zip(lb, ub)), method="SLSQP",
                   options={"maxiter": maxiter, "ftol": 1e-14})
    xs = res.x
    y = xs[:D]
    w = complex(xs[D], xs[D + 1]) if general else complex(2.0 * prob.unpack(y[:, None])["b"][0, 0])
    return y, w


# =============================================================================== drivers
@dataclass(frozen=True, kw_only=True)
class LineResult:
    """A synthesised straight-line four-bar in crank units; ``scale`` mm per crank unit."""

    a: float
    b: float
    c: float
    d: float
    start: float
    window: float
    tracer: complex
    branch: int
    ratio: float                  # minimum-zone width / stroke (re-measured on ``samples``)
    width_units: float
    stroke_units: float
    scale: float
    evaluations: int
    seconds: float
    history: list = field(default_factory=list)

    def fourbar_mm(self):
        from ..kinematics.fourbar import FourBar
        s = self.scale
        return FourBar(ground=self.d * s, crank=self.a * s, coupler=self.b * s, walker=self.c * s,
                       branch=self.branch, tracer=(self.tracer.real * s, self.tracer.imag * s))


def measure_line(a, b, c, d, branch, tracer, start, window, samples=2001):
    """Exact minimum-zone (width, stroke) of the tracer path over the window (crank units)."""
    from ..kinematics.fourbar import FourBar
    from ..kinematics.straightness import minimum_zone
    fb = FourBar(ground=d, crank=a, coupler=b, walker=c, branch=branch,
                 tracer=(tracer.real, tracer.imag))
    th = np.linspace(start, start + window, samples)
    X = fb.tracer_path(th)
    if not np.all(np.isfinite(X)):
        return math.inf, 0.0
    z = minimum_zone(np.stack([X.real, X.imag], axis=1))
    return z.width, z.stroke


def optimize_line(prob: LineProblem, *, seed: int = 0, maxiter: int = 200, popsize: int = 20,
                  tol: float = 1e-10, polish: bool = True, progress=None, verify_samples=2001,
                  polish_starts: int = 3):
    """Global DE + SLSQP polish. Returns a :class:`LineResult` or None when nothing feasible."""
    from scipy.optimize import differential_evolution
    t_start = time.perf_counter()
    counter = {"n": 0}
    best_hist = []

    def fun(Yt):
        Yt = np.atleast_2d(Yt)
        if Yt.shape[0] != len(prob.names):
            Yt = Yt.T
        counter["n"] += Yt.shape[1]
        return _penalised(prob, Yt)

    pop_store = {}

    def cb(intermediate_result):
        best_hist.append(float(intermediate_result.fun))
        pop_store["pop"] = getattr(intermediate_result, "population", None)
        if progress is not None:
            progress(len(best_hist), maxiter, float(intermediate_result.fun))

    res = differential_evolution(fun, prob.de_bounds(), seed=seed, maxiter=maxiter,
                                 popsize=popsize, tol=tol, atol=0, polish=False, vectorized=True,
                                 updating="deferred", init="sobol" if False else "latinhypercube",
                                 mutation=(0.5, 1.0), recombination=0.9, callback=cb)
    cands = [np.array(res.x)]
    if "pop" in pop_store and pop_store["pop"] is not None and polish_starts > 1:
        pop = np.asarray(pop_store["pop"])
        f = fun(pop.T)
        for i in np.argsort(f)[: polish_starts * 4]:
            if len(cands) >= polish_starts:
                break
            if all(np.max(np.abs(pop[i] - c0) / (np.abs(c0) + 1e-3)) > 1e-3 for c0 in cands):
                cands.append(pop[i])
    best = None
    for y0 in cands:
        ev = evaluate_line(prob, y0[:, None])
        if not ev["feasible"][0]:
            continue
        w0 = complex(ev["w"][0])
        y, w = y0, w0
        if prob.family != "hoeken":       # exact tracer for these lengths (LP), then polish
            p = prob.unpack(y0[:, None])
            A, e, _ = batch_pose(p["a"], p["b"], p["c"], p["d"], prob.thetas(p["t0"]), prob.branch)
            wl, _ = best_tracer_lp(A[0], e[0], radius=prob.tracer_radius)
            if wl is not None:
                w = wl
        if polish:
            try:
                yp, wp = _polish_line(prob, y, w)
                if _feasible_point(prob, yp, wp):
                    y, w = yp, wp
            except (ValueError, np.linalg.LinAlgError):
                pass
        if not _feasible_point(prob, y, w):
            continue
        p = prob.unpack(np.asarray(y)[:, None])
        a, b, c, d, t0 = (float(p[k][0, 0]) for k in ("a", "b", "c", "d", "t0"))
        width, stroke = measure_line(a, b, c, d, prob.branch, w, t0, prob.window, verify_samples)
        ratio = width / stroke if stroke > 0 else math.inf
        if best is None or ratio < best[0]:
            best = (ratio, a, b, c, d, t0, w, width, stroke)
    if best is None:
        return None
    ratio, a, b, c, d, t0, w, width, stroke = best
    return LineResult(a=a, b=b, c=c, d=d, start=t0, window=prob.window, tracer=w,
                      branch=prob.branch, ratio=ratio, width_units=width, stroke_units=stroke,
                      scale=prob.stroke / stroke, evaluations=counter["n"],
                      seconds=time.perf_counter() - t_start, history=best_hist)


def _feasible_point(prob: LineProblem, y, w) -> bool:
    """Constraint check of one point with a given tracer (sampled as in the search)."""
    p = prob.unpack(np.asarray(y, dtype=float)[:, None])
    if prob.family != "hoeken" and abs(w) > prob.tracer_radius * (1 + 1e-9):
        return False
    for i, n in enumerate(prob.names):
        if n != "start":
            lo, hi = prob.ratio_bounds[n]
            if not (lo - 1e-12 <= y[i] <= hi + 1e-12):
                return False
    theta = prob.thetas(p["t0"])
    A, e, ok = batch_pose(p["a"], p["b"], p["c"], p["d"], theta, prob.branch)
    if not ok.all():
        return False
    th_all = np.concatenate([theta, _interior_0pi(theta)], axis=1)
    if np.max(np.abs(batch_cos_mu(p["a"], p["b"], p["c"], p["d"], th_all))) >= 1 - 1e-9:
        return False
    X = A + w * e
    _, stroke, _ = zone_width_batch(X)
    g = _violations(prob, p, X, ok, theta, stroke)
    return bool(g.size == 0 or np.all(g >= -1e-9))


# =============================================================================== Rau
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
        from ..kinematics.fourbar import FourBar
        return FourBar(ground=self.ground, crank=self.crank, coupler=self.coupler,
                       walker=self.walker, branch=self.branch, tracer=self.tracer)

    def cardan(self):
        from ..kinematics.cardan import CardanPair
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
    from ..kinematics import joint_play as jp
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
    from ..kinematics.fourbar import FourBar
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
    w = P["w"][k]
    return RauResult(ring_radius=R, e=e, vertex=vertex, crank=P["r"], coupler=e,
                     walker=P["rho"], ground=P["d"], branch=P["sigma"],
                     tracer=(float(w.real), float(w.imag)), tracer_angle=float(betas[k]),
                     rotation=P["rot"], design_crank=P["th_star"],
                     cardan_tracer=(float(P["kc"][k].real), float(P["kc"][k].imag)),
                     span=sp, branch_limit=float(lim), line_deviation=float(cm[k, iend]),
                     position_deviation=pos, tolerance=tolerance,
                     start_offset=min(start_offset, 0.5 * sp))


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
    w = P["w"][k]
    return RauResult(ring_radius=R, e=e, vertex=vertex, crank=P["r"], coupler=e,
                     walker=P["rho"], ground=P["d"], branch=P["sigma"],
                     tracer=(float(w.real), float(w.imag)), tracer_angle=float(betas[k]),
                     rotation=P["rot"], design_crank=P["th_star"],
                     cardan_tracer=(float(P["kc"][k].real), float(P["kc"][k].imag)),
                     span=float(te), branch_limit=float(lim), line_deviation=float(dv.max()),
                     position_deviation=pos, tolerance=tol, start_offset=float(ts),
                     play={k_: float(v) for k_, v in play.items()},
                     play_deviation=float(pv.max()), budget=float((dv + pv).max()))


# =============================================================================== points
@dataclass(frozen=True, kw_only=True)
class PointsProblem:
    """Path generation through target points (mm, four-bar frame), with or without timing.

    crank (rad, one per point) prescribes the crank angle of each point (timing); None lets the
    search place them. bounds: {link: (lo, hi)} mm; tracer_box: (lo, hi) for u and v (mm).
    """

    targets: np.ndarray
    crank: np.ndarray | None
    bounds: dict
    tracer_box: tuple[float, float]
    branch: int = 1
    min_transmission: float | None = None
    crank_rotates: bool | None = None
    samples: int = 181

    names = ("crank", "coupler", "walker", "ground", "u", "v")

    def de_bounds(self):
        return [tuple(self.bounds[n]) for n in LINKS] + [tuple(self.tracer_box)] * 2


def _points_eval(prob: PointsProblem, Y):
    Y = np.atleast_2d(Y)
    a, b, c, d, u, v = (Y[i][:, None] for i in range(6))
    w = u + 1j * v
    T = prob.targets[None, :]
    if prob.crank is not None:
        th = prob.crank[None, :] + 0 * a
        A, e, ok = batch_pose(a, b, c, d, th, prob.branch)
        X = A + w * e
        dist = np.abs(X - T)
        f = np.max(np.where(ok, dist, np.inf), axis=1)
        span_th = th
    else:
        th = np.linspace(0, TWO_PI, prob.samples, endpoint=False)[None, :] + 0 * a
        A, e, ok = batch_pose(a, b, c, d, th, prob.branch)
        X = np.where(ok, A + w * e, np.nan)
        D = np.abs(X[:, None, :] - T[:, :, None])            # (P, m, N)
        D = np.where(np.isfinite(D), D, np.inf)
        f = np.max(np.min(D, axis=2), axis=1)
        span_th = None
    pen = np.zeros(Y.shape[1])
    if prob.min_transmission is not None:
        tt = span_th if span_th is not None else th
        cm = batch_cos_mu(a, b, c, d, tt)
        okc = np.where(ok, np.abs(cm), 0.0)
        pen += np.maximum(np.max(okc, axis=1) - math.cos(prob.min_transmission), 0) * 1e3
    if prob.crank_rotates:
        T1, T2, T3 = d + b - a - c, d + c - a - b, b + c - d - a
        pen += (np.maximum(-T1, 0) + np.maximum(-T2, 0) + np.maximum(-T3, 0))[:, 0] * 1e3
    scale = float(np.max(np.abs(prob.targets))) + 1.0
    f = np.where(np.isfinite(f), f, 1e3 * scale)
    return f + pen


def optimize_points(prob: PointsProblem, *, seed=0, maxiter=300, popsize=20, progress=None):
    """DE + SLSQP epigraph polish of the largest distance to the targets. Returns dict or None."""
    from scipy.optimize import differential_evolution, minimize
    t0 = time.perf_counter()
    cnt = {"n": 0}

    def fun(Y):
        Y = np.atleast_2d(Y)
        if Y.shape[0] != 6:
            Y = Y.T
        cnt["n"] += Y.shape[1]
        return _points_eval(prob, Y)

    it = {"k": 0}

    def cb(intermediate_result):
        res = intermediate_result
        it["k"] += 1
        if progress is not None:
            progress(it["k"], maxiter, float(res.fun))

    res = differential_evolution(fun, prob.de_bounds(), seed=seed, maxiter=maxiter,
                                 popsize=popsize, tol=1e-10, polish=False, vectorized=True,
                                 updating="deferred", callback=cb)
    y = np.array(res.x)
    m = len(prob.targets)
    fb = _fb(y, prob.branch)
    if prob.crank is not None:
        th = np.array(prob.crank, dtype=float)
    else:
        thg = np.linspace(0, TWO_PI, 2 * prob.samples, endpoint=False)
        X = fb.tracer_path(thg)
        D = np.abs(X[None, :] - prob.targets[:, None])
        th = thg[np.argmin(np.where(np.isfinite(D), D, np.inf), axis=1)]
        th = _compact_angles(th)
    nv = 6 + (0 if prob.crank is not None else m)
    x0 = np.r_[y, [] if prob.crank is not None else th, 0.0]
    h0 = float(np.max(np.abs(_path_at(x0[:6], th, prob.branch) - prob.targets)))
    x0[-1] = h0 if np.isfinite(h0) else 1.0

    def unpack(xv):
        thv = prob.crank if prob.crank is not None else xv[6:6 + m]
        return xv[:6], np.asarray(thv, dtype=float), xv[-1]

    def cons(xv):
        yv, thv, h = unpack(xv)
        a, b, c, d = yv[:4]
        X = _path_at(yv, thv, prob.branch)
        g = [h * h - np.abs(X - prob.targets) ** 2]
        grid = np.linspace(thv.min(), thv.max(), 48)
        cm = batch_cos_mu(a, b, c, d, np.r_[grid, _interior_0pi(np.array([[thv.min(), thv.max()]]))[0]])
        g.append(1 - 1e-6 - np.abs(cm))
        if prob.min_transmission is not None:
            g.append(math.cos(prob.min_transmission) - np.abs(cm))
        if prob.crank_rotates:
            g.append(np.array([d + b - a - c, d + c - a - b, b + c - d - a]))
        return np.concatenate([np.nan_to_num(np.atleast_1d(x), nan=-1.0) for x in g])

    bnds = prob.de_bounds() + ([(None, None)] * (0 if prob.crank is not None else m)) + [(0, None)]
    try:
        r2 = minimize(lambda xv: xv[-1], x0, jac=lambda xv: np.r_[np.zeros(nv), 1.0],
                      constraints=[{"type": "ineq", "fun": cons}], bounds=bnds, method="SLSQP",
                      options={"maxiter": 300, "ftol": 1e-12})
        cand = [r2.x, x0]
    except (ValueError, np.linalg.LinAlgError):
        cand = [x0]
    best = None
    for xv in cand:
        yv, thv, _ = unpack(xv)
        if np.any(cons(xv)[m:] < -1e-9):
            continue
        X = _path_at(yv, thv, prob.branch)
        err = float(np.max(np.abs(X - prob.targets)))
        if np.isfinite(err) and (best is None or err < best["error"]):
            best = {"y": yv, "crank": thv, "error": err}
    if best is None:
        return None
    best.update(evaluations=cnt["n"], seconds=time.perf_counter() - t0)
    return best


def _fb(y, branch):
    from ..kinematics.fourbar import FourBar
    return FourBar(crank=float(y[0]), coupler=float(y[1]), walker=float(y[2]), ground=float(y[3]),
                   branch=branch, tracer=(float(y[4]), float(y[5])))


def _path_at(y, th, branch):
    A, e, ok = batch_pose(y[0], y[1], y[2], y[3], np.asarray(th, dtype=float), branch)
    return np.where(ok, A + complex(y[4], y[5]) * e, np.nan)


def _compact_angles(th):
    """Unwrap angles (rad) into the shortest interval holding them all (complement of the
    largest circular gap)."""
    th = np.mod(np.asarray(th, dtype=float), TWO_PI)
    s = np.sort(th)
    gaps = np.diff(np.r_[s, s[0] + TWO_PI])
    k = int(np.argmax(gaps))
    start = s[(k + 1) % len(s)]
    return start + np.mod(th - start, TWO_PI)


# =============================================================================== Ball's point
def batch_body(a, b, c, d, theta, sigma):
    """Coupler-plane motion (BodyMotion, reference point A) of P four-bars at one pose each.

    a, b, c, d, theta: arrays (P,) (crank units or mm, rad), through the same loop solution as
    :meth:`FourBar.motion` (:func:`cadgen.kinematics.loop.solve_loop`), so the whole DE
    population goes through :func:`~cadgen.kinematics.invariants.instant_geometry` at once.
    """
    a, b, c, d, th = (np.asarray(x, dtype=float) for x in np.broadcast_arrays(a, b, c, d, theta))
    return solve_loop(a, b, c, d, th, sigma, order=3).coupler()


def ball_tracer(a, b, c, d, pose, sigma):
    """Ball's point of the coupler at crank angle ``pose`` as coupler-frame tracers w = u + i v
    (complex, (P,)); nan where the pose is degenerate. Uses ``instant_geometry(body).U``."""
    from ..kinematics.invariants import instant_geometry
    import warnings
    body = batch_body(a, b, c, d, pose, sigma)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        U = instant_geometry(body).U
        return (U - body.ref) * np.exp(-1j * body.angle)


@dataclass(frozen=True, kw_only=True)
class BallResult:
    """Best Ball's-point line found (crank units: crank = 1; multiply by ``scale`` for mm).

    pose: design crank angle (rad, the window is centred on it); window (rad); tracer w (complex,
    coupler frame); ratio = zone / stroke over the window (search estimate, the caller re-measures).
    """

    a: float
    b: float
    c: float
    d: float
    pose: float
    window: float
    tracer: complex
    ratio: float
    stroke_units: float
    scale: float
    evaluations: int
    seconds: float


def _ball_eval(prob: "LineProblem", Y, pose_fixed, stroke_units, n_wide=241):
    """Objective for columns Y (D, P): zone / stroke of the Ball's-point path over the window
    centred on the pose. ``prob.window`` is the window, or with ``stroke_units`` (stroke / crank,
    a held crank) the window is the symmetric one whose chord extent gives that stroke."""
    import warnings
    Y = np.atleast_2d(np.asarray(Y, dtype=float))
    P = Y.shape[1]
    b, c, d = Y[0], Y[1], Y[2]
    pose = np.full(P, pose_fixed) if pose_fixed is not None else Y[3]
    a = np.ones(P)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        w = ball_tracer(a, b, c, d, pose, prob.branch)
        good = np.isfinite(w) & (np.abs(w) <= prob.tracer_radius)
        w = np.where(good, w, 0.0)
        if stroke_units is None:
            half = np.full(P, 0.5 * prob.window)
        else:
            # chord extent along the pose tangent, symmetric offsets up to +-175 deg
            h = np.linspace(0.0, math.radians(175.0), n_wide)[None, :]
            Ap, ep, okp = batch_pose(a[:, None], b[:, None], c[:, None], d[:, None],
                                     pose[:, None] + h, prob.branch)
            Am, em, okm = batch_pose(a[:, None], b[:, None], c[:, None], d[:, None],
                                     pose[:, None] - h, prob.branch)
            Xp, Xm = Ap + w[:, None] * ep, Am + w[:, None] * em
            t = Xp[:, 1] - Xm[:, 1]
            t = t / np.where(np.abs(t) > 0, np.abs(t), 1.0)
            ext = ((Xp - Xm) * np.conj(t)[:, None]).real
            ext = np.where(okp & okm, ext, -np.inf)
            ext = np.maximum.accumulate(np.where(np.isfinite(ext), ext, -np.inf), axis=1)
            reach = ext >= stroke_units
            k = np.argmax(reach, axis=1)
            has = reach[np.arange(P), k]
            k = np.maximum(k, 1)
            e0, e1 = ext[np.arange(P), k - 1], ext[np.arange(P), k]
            f = np.clip((stroke_units - e0) / np.where(e1 > e0, e1 - e0, 1.0), 0, 1)
            half = np.where(has, h[0, k - 1] + f * (h[0, k] - h[0, k - 1]), math.pi)
            good &= has
        t0 = pose - half
        theta = t0[:, None] + (2 * half)[:, None] * np.linspace(0.0, 1.0, prob.samples)[None, :]
        A, e, ok = batch_pose(a[:, None], b[:, None], c[:, None], d[:, None], theta, prob.branch)
        th_all = np.concatenate([theta, _interior_0pi(theta)], axis=1)
        cm = batch_cos_mu(a[:, None], b[:, None], c[:, None], d[:, None], th_all)
        margin = 1.0 - np.max(np.abs(cm), axis=1)
        allok = ok.all(axis=1) & (margin > 1e-9) & good
        X = np.where(ok, A + w[:, None] * e, 0.0)
        width, stroke, _ = zone_width_batch(X)
        p = {"a": a[:, None], "b": b[:, None], "c": c[:, None], "d": d[:, None]}
        g = _violations(prob, p, X, ok, theta, stroke)
        viol = np.sum(np.maximum(-g, 0.0), axis=1) if g.shape[1] else np.zeros(P)
        ratio = width / np.where(stroke > 1e-9, stroke, np.nan)
    feasible = allok & (viol <= 0) & np.isfinite(ratio)
    pen = 10.0 + viol + np.where(allok, 0.0, 10.0 + np.maximum(-margin, 0))
    return np.where(feasible, ratio, np.nan_to_num(pen, nan=30.0, posinf=30.0)), \
        {"w": w, "half": half, "stroke": stroke, "feasible": feasible, "ratio": ratio}


def ball_search(prob: "LineProblem", *, pose=None, crank_mm=None, seed=0, maxiter=200,
                popsize=15, progress=None) -> BallResult | None:
    """Search proportions (coupler, walker, ground in crank lengths, within
    ``prob.ratio_bounds``) and the pose (rad; or hold ``pose``) for the straightest Ball's-point
    line. The tracer is always Ball's point U of the pose (not fitted); the window is
    ``prob.window`` centred on the pose, or, with ``crank_mm`` (a held crank), the symmetric
    window over which U travels ``prob.stroke`` mm. DE (seeded, vectorised) then Nelder-Mead.
    The design scale is stroke / (stroke in crank units), or ``crank_mm``. None if nothing
    feasible was found."""
    from scipy.optimize import differential_evolution, minimize
    t_start = time.perf_counter()
    su = None if crank_mm is None else prob.stroke / crank_mm
    bounds = [tuple(prob.ratio_bounds[n]) for n in ("coupler", "walker", "ground")]
    if pose is None:
        bounds.append((-math.pi, math.pi))
    cnt = {"n": 0}

    def fun(Y):
        Y = np.atleast_2d(np.asarray(Y, dtype=float))
        if Y.shape[0] != len(bounds):
            Y = Y.T
        cnt["n"] += Y.shape[1]
        return _ball_eval(prob, Y, pose, su)[0]

    it = {"k": 0}

    def cb(intermediate_result):
        it["k"] += 1
        if progress is not None:
            progress(it["k"], maxiter, float(intermediate_result.fun))

    res = differential_evolution(fun, bounds, seed=seed, maxiter=maxiter, popsize=popsize,
                                 tol=1e-10, polish=False, vectorized=True, updating="deferred",
                                 callback=cb)
    x = np.array(res.x)
    lo = np.array([bd[0] for bd in bounds])
    hi = np.array([bd[1] for bd in bounds])
    r2 = minimize(lambda y: float(fun(np.clip(y, lo, hi)[:, None])[0]), x, method="Nelder-Mead",
                  options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 2000})
    if r2.fun < res.fun:
        x = np.clip(r2.x, lo, hi)
    f, info = _ball_eval(prob, x[:, None], pose, su)
    if not info["feasible"][0]:
        return None
    th = float(pose if pose is not None else x[3])
    S = float(info["stroke"][0])
    scale = crank_mm if crank_mm is not None else prob.stroke / S
    return BallResult(a=1.0, b=float(x[0]), c=float(x[1]), d=float(x[2]), pose=th,
                      window=float(2 * info["half"][0]), tracer=complex(info["w"][0]),
                      ratio=float(f[0]), stroke_units=S, scale=float(scale),
                      evaluations=cnt["n"], seconds=time.perf_counter() - t_start)


# =============================================================================== positions
@dataclass(frozen=True, kw_only=True)
class PositionsResult:
    """Four-bar from infinitely close positions (paper, section 3).

    World frame (the spec's, mm): pole ``P`` of positions 1-2, pivots ``A0``, ``B0``, coupler
    joints ``JA``, ``JB`` and the wanted points ``X`` = (point a, point b) at the design pose;
    for three infinitely close positions also the inflection circle (``W``, ``d_w``).
    cadgen frame: z' = (z - A0) conj(``frame``), so A0' = 0 and B0' = (ground, 0).
    ``tracer_key`` 'a' or 'b': the wanted point written as the design's tracer (u, v).
    """

    P: complex
    A0: complex
    B0: complex
    JA: complex
    JB: complex
    X: tuple[complex, complex]
    W: complex | None
    d_w: float | None
    frame: complex
    crank: float
    coupler: float
    walker: float
    ground: float
    branch: int
    design_crank: float
    tracer: tuple[float, float]
    tracer_key: str
    crank3: float | None = None

    def to_frame(self, z):
        return (np.asarray(z, dtype=complex) - self.A0) * np.conj(self.frame)

    def to_world(self, z):
        return self.A0 + np.asarray(z, dtype=complex) * self.frame

    def fourbar(self):
        from ..kinematics.fourbar import FourBar
        return FourBar(ground=self.ground, crank=self.crank, coupler=self.coupler,
                       walker=self.walker, branch=self.branch, tracer=self.tracer)

    def uv(self, z_world) -> tuple[float, float]:
        """Coupler-frame (u, v) of a world point at the design pose."""
        A, B = self.to_frame(self.JA), self.to_frame(self.JB)
        w = (self.to_frame(z_world) - A) / ((B - A) / abs(B - A))
        return float(w.real), float(w.imag)


def _pole_plane(P: complex, t: complex, d_w: float):
    """An InstantGeometry holding only the pole, pole tangent and d_w (what Euler-Savary needs)."""
    from ..kinematics.invariants import InstantGeometry
    one = lambda z: np.array([z])  # noqa: E731
    nan = np.array([np.nan])
    cn = np.array([np.nan + 0j])
    return InstantGeometry(body=None, state=np.array(["regular"], dtype=object), P=one(P),
                           a_P=cn, t=one(t), n=one(1j * t), d_w=one(d_w), W=one(P + 1j * t * d_w),
                           d_t=nan, T=cn, J=cn, delta=nan, inv_M=nan, inv_N=nan, U=cn)


def _lines_meet(p1, d1, p2, d2):
    den = (np.conj(d1) * d2).imag
    if abs(den) <= 1e-12 * abs(d1) * abs(d2):
        return None
    s = (np.conj(p2 - p1) * d2).imag / den
    return p1 + s * d1


def positions(*, at, tangent, centre=(None, None), joint=(None, None), pivot=(None, None),
              third="infinitesimal", finite=None, tracer=None) -> PositionsResult:
    """Four-bar whose coupler points a, b pass through ``at`` (complex pair, mm) with the path
    directions ``tangent`` (rad pair) at the design pose.

    Positions 1-2 infinitely close: the pole P is where the path normals meet; each fixed pivot
    lies on its normal P-X.
    ``third='finite'``: position 3 of the two points, ``finite`` = (a3, b3); the pivot is where the
    normal meets the perpendicular bisector of X X3.
    ``third='infinitesimal'`` (three infinitely close positions): a circular path (``centre``
    given) has its pivot at the centre; a straight path (centre None) puts its point on the
    inflection circle, so its joint is another coupler point: ``joint`` (world point at the pose;
    pivot = its Euler-Savary curvature centre) or ``pivot`` (joint = the point on the ray P-pivot
    whose centre it is, inverse Euler-Savary). The inflection circle passes through P and the
    inflection points of rays P-a and P-b (1/r_i = 1/r - 1/r0 on each ray).
    Errors: ValueError("<key>: why"), key relative to [synthesis.positions].
    """
    X = (complex(at[0]), complex(at[1]))
    T = tuple(complex(math.cos(t), math.sin(t)) for t in tangent)
    keys = ("a", "b")
    if abs(X[0] - X[1]) <= 1e-9 * (1 + abs(X[0])):
        raise ValueError("point_b.at: coincides with point_a")
    P = _lines_meet(X[0], 1j * T[0], X[1], 1j * T[1])
    if P is None:
        raise ValueError("point_b.tangent_deg: the path normals of a and b are parallel: the "
                         "pole of positions 1-2 is at infinity (a translation), no fixed pivots")
    scale = abs(X[0] - X[1])
    for i in range(2):
        if abs(X[i] - P) <= 1e-9 * scale:
            raise ValueError(f"point_{keys[i]}.at: lies on the pole of positions 1-2 (both normals "
                             "meet there): its velocity would be zero")
    if abs(((X[1] - P) * np.conj(X[0] - P)).imag) <= 1e-9 * scale * scale:
        raise ValueError("point_b.at: a, b and the pole are collinear: the normals coincide")
    W = d_w = None
    if third == "finite":
        if finite is None:
            raise ValueError("finite: is required when third = 'finite'")
        X3 = (complex(finite[0]), complex(finite[1]))
        if abs(abs(X3[0] - X3[1]) - scale) > 1e-6 * scale:
            raise ValueError(f"finite.b: |a3 - b3| = {abs(X3[0] - X3[1]):.6g} mm differs from "
                             f"|a - b| = {scale:.6g} mm: position 3 is not a position of the "
                             "same rigid coupler")
        piv = []
        for i in range(2):
            if abs(X3[i] - X[i]) <= 1e-9 * scale:
                raise ValueError(f"finite.{keys[i]}: position 3 coincides with position 1-2")
            m = 0.5 * (X[i] + X3[i])
            q = _lines_meet(X[i], 1j * T[i], m, 1j * (X3[i] - X[i]))
            if q is None:
                raise ValueError(f"finite.{keys[i]}: position 3 lies on the tangent through "
                                 f"point_{keys[i]}: the pivot would be at infinity")
            piv.append(q)
        J = X
    else:
        ip = []
        for i in range(2):
            u = (X[i] - P) / abs(X[i] - P)
            r = abs(X[i] - P)
            if centre[i] is None:
                ip.append(X[i])
                continue
            r0 = ((complex(centre[i]) - P) * np.conj(u)).real
            if abs(r0 - r) <= 1e-9 * scale:
                raise ValueError(f"point_{keys[i]}.radius: the centre coincides with the point")
            inv = 1.0 / r - 1.0 / r0 if abs(r0) > 0 else math.inf
            if abs(inv) <= 1e-12 / scale:
                raise ValueError(f"point_{keys[i]}.radius: the inflection point of ray P-{keys[i]} "
                                 "is at infinity (the inflection circle degenerates)")
            ip.append(P + u / inv)
        # circle through P, ip[0], ip[1]
        z1, z2 = ip[0] - P, ip[1] - P
        den = 2 * (np.conj(z1) * z2).imag
        if abs(den) <= 1e-12 * abs(z1) * abs(z2):
            raise ValueError("point_b: the inflection points of both rays and the pole are "
                             "collinear: no inflection circle")
        cc = -1j * (abs(z1) ** 2 * z2 - abs(z2) ** 2 * z1) / den
        W = P + 2 * cc
        d_w = float(abs(2 * cc))
        n = 2 * cc / d_w
        g = _pole_plane(P, -1j * n, d_w)
        piv, J = [], []
        for i in range(2):
            if centre[i] is not None:
                if joint[i] is not None or pivot[i] is not None:
                    raise ValueError(f"point_{keys[i]}.joint: a circular path is its own joint "
                                     "(pivot at the centre); joint/pivot are for straight paths")
                piv.append(complex(centre[i]))
                J.append(X[i])
                continue
            if (joint[i] is None) == (pivot[i] is None):
                raise ValueError(f"point_{keys[i]}.joint: a straight path puts point {keys[i]} on "
                                 "the inflection circle (its pivot would be at infinity): give "
                                 "exactly one of joint or pivot ([x, y] mm) for the link that "
                                 "guides it")
            if joint[i] is not None:
                jz = complex(joint[i])
                c0 = complex(g.curvature_center(jz)[0])
                if not (np.isfinite(c0) and abs(c0 - P) < 1e6 * scale):
                    raise ValueError(f"point_{keys[i]}.joint: lies on the inflection circle or "
                                     "the pole: its curvature centre is at infinity")
                piv.append(c0)
                J.append(jz)
            else:
                pz = complex(pivot[i])
                jz = complex(g.point_for_center(pz)[0])
                if not (np.isfinite(jz) and abs(jz - P) < 1e6 * scale):
                    raise ValueError(f"point_{keys[i]}.pivot: no coupler point on the ray from "
                                     "the pole has its curvature centre there")
                piv.append(pz)
                J.append(jz)
        J = tuple(J)
    A0, B0 = piv
    if abs(B0 - A0) <= 1e-9 * scale:
        raise ValueError("point_b: both fixed pivots coincide: no ground link")
    for i, (jz, pz) in enumerate(zip(J, piv)):
        if abs(jz - pz) <= 1e-9 * scale:
            raise ValueError(f"point_{keys[i]}: the joint coincides with its pivot (zero link)")
    if abs(J[0] - J[1]) <= 1e-9 * scale:
        raise ValueError("point_b.joint: both joints coincide (zero coupler)")
    frame = (B0 - A0) / abs(B0 - A0)
    to = lambda z: (z - A0) * np.conj(frame)  # noqa: E731
    Ja, Jb, B0f = to(J[0]), to(J[1]), to(B0)
    sigma = 1 if ((np.conj(B0f - Ja) * (Jb - Ja)).imag) > 0 else -1
    if tracer is None:
        tracer = "b" if centre[1] is None else ("a" if centre[0] is None else "b")
    Xt = to(X[0] if tracer == "a" else X[1])
    ew = (Jb - Ja) / abs(Jb - Ja)
    w = (Xt - Ja) / ew
    crank3 = None
    if third == "finite":
        crank3 = float(np.angle(to(X3[0])))
    return PositionsResult(P=complex(P), A0=complex(A0), B0=complex(B0), JA=complex(J[0]),
                           JB=complex(J[1]), X=X, W=None if W is None else complex(W), d_w=d_w,
                           frame=complex(frame), crank=float(abs(Ja)), coupler=float(abs(Jb - Ja)),
                           walker=float(abs(Jb - B0f)), ground=float(abs(B0 - A0)), branch=sigma,
                           design_crank=float(np.angle(Ja)), tracer=(float(w.real), float(w.imag)),
                           tracer_key=tracer, crank3=crank3)

"""Path generation through target points (mm, four-bar frame), with or without prescribed
crank angles: :class:`PointsProblem` and :func:`optimize_points` (DE, then SLSQP on the epigraph
form of the largest distance to the targets).

May import :mod:`.kernels`, :mod:`cadgen.kinematics` and the ground floor; no other method
module, no spec, no CAD.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..kinematics.fourbar import FourBar
from ..kinematics.loop import cos_transmission
from .kernels import LINKS, TWO_PI, batch_pose, compact_angles, grashof_terms, window_cos_mu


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
        cm = cos_transmission(a, b, c, d, tt)
        okc = np.where(ok, np.abs(cm), 0.0)
        pen += np.maximum(np.max(okc, axis=1) - math.cos(prob.min_transmission), 0) * 1e3
    if prob.crank_rotates:
        T1, T2, T3 = grashof_terms(a, b, c, d)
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
        th = compact_angles(th)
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
        cm = window_cos_mu(a, b, c, d, grid[None, :])[0]
        g.append(1 - 1e-6 - np.abs(cm))
        if prob.min_transmission is not None:
            g.append(math.cos(prob.min_transmission) - np.abs(cm))
        if prob.crank_rotates:
            g.append(np.array(grashof_terms(a, b, c, d)))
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
    return FourBar(crank=float(y[0]), coupler=float(y[1]), walker=float(y[2]), ground=float(y[3]),
                   branch=branch, tracer=(float(y[4]), float(y[5])))


def _path_at(y, th, branch):
    A, e, ok = batch_pose(y[0], y[1], y[2], y[3], np.asarray(th, dtype=float), branch)
    return np.where(ok, A + complex(y[4], y[5]) * e, np.nan)

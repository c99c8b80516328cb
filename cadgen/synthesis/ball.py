"""Straight lines from Ball's point: :func:`ball_tracer` (the tracer at Ball's point U of a
pose) and :func:`ball_search` (proportions and pose searched for the straightest Ball's-point
line), with :class:`BallResult`.

The problem is a :class:`~cadgen.synthesis.line.LineProblem` (its bounds, constraints and
window); the tracer is always U of the pose, never fitted. Crank units inside. May import
:mod:`.kernels`, :class:`.line.LineProblem` (the problem it solves), :mod:`cadgen.kinematics`
and the ground floor; no spec, no CAD.
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ..kinematics.invariants import instant_geometry
from .kernels import batch_body, batch_pose, penalty, violations, window_cos_mu, zone_width_batch
from .line import LineProblem


def ball_tracer(a, b, c, d, pose, sigma):
    """Ball's point of the coupler at crank angle ``pose`` as coupler-frame tracers w = u + i v
    (complex, (P,)); nan where the pose is degenerate. Uses ``instant_geometry(body).U``."""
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


def _ball_eval(prob: LineProblem, Y, pose_fixed, stroke_units, n_wide=241):
    """Objective for columns Y (D, P): zone / stroke of the Ball's-point path over the window
    centred on the pose. ``prob.window`` is the window, or with ``stroke_units`` (stroke / crank,
    a held crank) the window is the symmetric one whose chord extent gives that stroke."""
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
        cm = window_cos_mu(a[:, None], b[:, None], c[:, None], d[:, None], theta)
        margin = 1.0 - np.max(np.abs(cm), axis=1)
        allok = ok.all(axis=1) & (margin > 1e-9) & good
        X = np.where(ok, A + w[:, None] * e, 0.0)
        width, stroke, _ = zone_width_batch(X)
        p = {"a": a[:, None], "b": b[:, None], "c": c[:, None], "d": d[:, None]}
        g = violations(prob, p, X, ok, theta, stroke)
        viol = np.sum(np.maximum(-g, 0.0), axis=1) if g.shape[1] else np.zeros(P)
        ratio = width / np.where(stroke > 1e-9, stroke, np.nan)
    feasible = allok & (viol <= 0) & np.isfinite(ratio)
    pen = penalty(viol, allok, margin)
    return np.where(feasible, ratio, np.nan_to_num(pen, nan=30.0, posinf=30.0)), \
        {"w": w, "half": half, "stroke": stroke, "feasible": feasible, "ratio": ratio}


def ball_search(prob: LineProblem, *, pose=None, crank_mm=None, seed=0, maxiter=200,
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

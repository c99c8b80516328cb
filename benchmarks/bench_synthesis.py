"""Straight-line synthesis benchmark: Norton's Hoeken rows, the general four-bar, transmission
angle >= 40 deg, and the same objective through pylinkage 1.3.0's optimiser (particle swarm)
with the same evaluation budget, in the same run.

    .venv/bin/python benchmarks/bench_synthesis.py [--quick]

Straightness is the ISO minimum zone / stroke over the window, re-measured on 2001 samples with
cadgen.kinematics.straightness.minimum_zone. Bounds: every length 0.3..8 crank lengths; general
four-bar tracer within 10 crank lengths of A; Hoeken family walker = coupler, AP = 2 coupler,
window centred on 180 deg.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
warnings.simplefilter("ignore", RuntimeWarning)

from cadgen.synthesis.line import LineProblem, measure_line, optimize_line, penalised  # noqa: E402

NORTON = {180: 0.0963, 140: 0.0231, 100: 0.00476, 60: 0.00027}


def hoeken(W, **kw):
    w = math.radians(W)
    return LineProblem(window=w, start=math.pi - w / 2, family="hoeken", **kw)


def general(W, **kw):
    return LineProblem(window=math.radians(W), family="general", **kw)


def row(prob, seed=1, maxiter=200, popsize=20):
    r = optimize_line(prob, seed=seed, maxiter=maxiter, popsize=popsize)
    return r


def pylinkage_same_objective(prob, budget, seed=1, n_particles=40):
    """pylinkage's particle swarm minimising the same penalised objective (same search
    variables and bounds), budget = number of objective evaluations."""
    from pylinkage.optimization import particle_swarm_optimization

    class _Stub:           # the swarm only asks the linkage for its coordinates
        def get_coords(self):
            return ()

        def get_constraints(self):
            return ()

    def score(_linkage, dims, _pos):
        return float(penalised(prob, np.asarray(dims)[:, None])[0])

    lo = [b[0] for b in prob.de_bounds()]
    hi = [b[1] for b in prob.de_bounds()]
    np.random.seed(seed)
    iters = max(1, budget // n_particles)
    t = time.perf_counter()
    ens = particle_swarm_optimization(score, _Stub(), dimensions=len(lo), n_particles=n_particles,
                                      iterations=iters, bounds=(lo, hi), order_relation=min,
                                      verbose=False)
    dt = time.perf_counter() - t
    try:
        best = np.asarray(ens[0].dimensions if hasattr(ens[0], "dimensions") else ens.dimensions[0])
    except Exception:      # pragma: no cover - Ensemble API differences
        best = np.asarray(ens.best.dimensions)
    p = prob.unpack(best[:, None])
    a, b, c, d, t0 = (float(p[k][0, 0]) for k in ("a", "b", "c", "d", "t0"))
    w = complex(2 * b, 0)
    width, stroke = measure_line(a, b, c, d, prob.branch, w, t0, prob.window)
    return width / stroke, dt, iters * n_particles


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    print("Hoeken family (walker = coupler, AP = 2 coupler, window centred on 180 deg, "
          "lengths 0.3..8 crank, no transmission constraint)")
    print(f"{'window':>7} {'Norton %':>10} {'cadgen %':>12} {'x better':>9} {'ground':>8} "
          f"{'coupler':>8} {'evals':>7} {'s':>6}")
    for W, nort in NORTON.items():
        r = row(hoeken(W), maxiter=150)
        print(f"{W:>7} {nort:>10.5f} {100 * r.ratio:>12.6g} {nort / (100 * r.ratio):>9.2f} "
              f"{r.d:>8.4f} {r.b:>8.4f} {r.evaluations:>7} {r.seconds:>6.2f}", flush=True)
    print("\nGeneral four-bar (lengths 0.3..8 crank, tracer within 10 crank of A, window start free)")
    print(f"{'window':>7} {'Norton %':>10} {'cadgen %':>12} {'x better':>9} {'coupler':>8} "
          f"{'walker':>8} {'ground':>8} {'tracer u,v':>18} {'start':>7} {'evals':>7} {'s':>6}")
    for W, nort in NORTON.items():
        r = row(general(W), maxiter=150 if args.quick else 300, popsize=15)
        print(f"{W:>7} {nort:>10.5f} {100 * r.ratio:>12.6g} {nort / (100 * r.ratio):>9.2f} "
              f"{r.b:>8.4f} {r.c:>8.4f} {r.d:>8.4f} {r.tracer.real:>8.4f},{r.tracer.imag:>8.4f} "
              f"{math.degrees(r.start):>7.2f} {r.evaluations:>7} {r.seconds:>6.2f}", flush=True)
    print("\nTransmission angle >= 40 deg over the window (40..140 deg)")
    print(f"{'window':>7} {'family':>8} {'cadgen %':>12} {'mu min..max':>14} {'s':>6}")
    for W in NORTON:
        for fam, mk in (("hoeken", hoeken), ("general", general)):
            prob = mk(W, min_transmission=math.radians(40), max_transmission=math.radians(140))
            r = row(prob, maxiter=150, popsize=15)
            if r is None:
                print(f"{W:>7} {fam:>8} {'infeasible':>12}")
                continue
            from cadgen.kinematics import FourBar
            fb = FourBar(ground=r.d, crank=r.a, coupler=r.b, walker=r.c, branch=1)
            te = fb.transmission_extrema(r.start, r.start + r.window)
            print(f"{W:>7} {fam:>8} {100 * r.ratio:>12.6g} "
                  f"{math.degrees(te['min']):>6.2f}..{math.degrees(te['max']):<6.2f} {r.seconds:>6.2f}",
                  flush=True)
    print("\n140 deg Hoeken case: cadgen DE + SLSQP vs pylinkage particle swarm, same objective, "
          "same evaluation budget")
    prob = hoeken(140)
    t = time.perf_counter()
    r = row(prob, maxiter=150)
    t_c = time.perf_counter() - t
    ratio_p, t_p, ev_p = pylinkage_same_objective(prob, r.evaluations)
    print(f"  cadgen     {100 * r.ratio:.6g} %  in {t_c:.3f} s  ({r.evaluations} evaluations; "
          f"within 1 % of Norton: {100 * r.ratio <= 1.01 * NORTON[140]}, <= 20 s: {t_c <= 20})")
    print(f"  pylinkage  {100 * ratio_p:.6g} %  in {t_p:.3f} s  ({ev_p} evaluations)")
    print(f"  ratios (pylinkage / cadgen): time {t_p / t_c:.2f}x, straightness {ratio_p / r.ratio:.3f}x")


if __name__ == "__main__":
    main()

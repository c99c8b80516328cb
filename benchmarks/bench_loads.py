"""Loads speed: joint forces and input torque at 3600 poses once the masses are known.

Goal (issue 13): 50 ms or less for 3600 poses (kinematics and the Newton-Euler solve included,
masses already estimated). Peers in the same run: the same equations solved pose by pose
(one 9x9 numpy solve per pose: the plain route), and the independent sympy.physics.mechanics
model of tests/loads/test_oracle.py (a few poses, per-pose time).

    .venv/bin/python benchmarks/bench_loads.py [--repeat 5]
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def best(fn, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    from cadgen.design import load_design
    from cadgen.loads.inertia import body_masses
    from cadgen.loads.kinetostatics import LoadCase, kinetostatics
    th = np.linspace(0, 2 * math.pi, 3600, endpoint=False)
    for name in ("hoeken", "cardan"):
        d = load_design(ROOT / "designs" / f"{name}.toml", {"load.work_force": 40.0})
        bodies = body_masses(d)
        load = LoadCase.of(d)
        kinetostatics(d, th, bodies, load=load)
        t = best(lambda: kinetostatics(d, th, bodies, load=load), a.repeat)
        tf = best(lambda: kinetostatics(d, th, bodies, load=LoadCase(**{**load.__dict__, "friction": 0.1})),
                  a.repeat)
        print(f"{name}: 3600 poses {t * 1e3:.1f} ms (goal 50 ms); with joint friction (iterated) {tf * 1e3:.1f} ms")
        if name == "hoeken":
            k = 200
            tp = best(lambda: [kinetostatics(d, [x], bodies, load=load) for x in th[:k]], 1) / k
            print(f"  plain route, pose by pose: {tp * 1e3:.2f} ms per pose = {tp * 3600:.2f} s for 3600 "
                  f"({tp * 3600 / t:.0f}x)")
            sys.path.insert(0, str(ROOT / "tests"))
            from tests.loads.test_oracle import fourbar_oracle
            n = 3
            t0 = time.perf_counter()
            for x in th[:n]:
                fourbar_oracle(d.linkage, bodies, load, float(x) + 0.1)
            to = (time.perf_counter() - t0) / n
            print(f"  sympy.physics.mechanics oracle: {to:.2f} s per pose = {to * 3600 / 60:.0f} min for 3600 "
                  f"({to * 3600 / t:.0f}x)")


if __name__ == "__main__":
    main()

"""Four-bar speed: positions + velocities + accelerations for 10^6 crank angles, against
pylinkage 1.3.0 `Linkage.step()` (positions only) on the same Hoeken linkage, same process.

    .venv/bin/python benchmarks/bench_kinematics.py [--n 1000000] [--peer-n 20000]

Prints the seconds of each route, the per-angle rate and the ratio. pylinkage steps one crank
angle per Python call, so it is timed over --peer-n angles and compared per angle.
Also times `cadgen analyze designs/hoeken.toml --json` end to end (interpreter start included).
"""
from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cadgen.kinematics import FourBar  # noqa: E402
from cadgen.kinematics.fast import fourbar_arrays  # noqa: E402


def best(f, repeat=5):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def pylinkage_hoeken(n):
    import pylinkage as pl
    O = pl.Ground(0.0, 0.0, name="A0")
    B0 = pl.Ground(2.0, 0.0, name="B0")
    crank = pl.Crank(O, radius=1.0, angular_velocity=2 * math.pi / n, initial_angle=math.pi / 2, name="A")
    B = pl.RRRDyad(crank, B0, distance1=2.5, distance2=2.5, name="B")
    P = pl.FixedDyad(crank, B, distance=5.0, angle=0.0, name="P")
    return pl.Linkage([O, B0, crank, B, P], name="hoeken"), P


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--peer-n", type=int, default=20_000)
    args = ap.parse_args()
    fb = FourBar(ground=2.0, crank=1.0, coupler=2.5, walker=2.5, branch="open", tracer=(5.0, 0.0))
    th = np.linspace(0.0, 2 * math.pi, args.n, endpoint=False)

    fourbar_arrays(fb, th[:1000])                      # compile / load the cached kernel
    t_fast = best(lambda: fourbar_arrays(fb, th))
    t_np = best(lambda: fb.motion(th), repeat=3)       # reference numpy route (adds jerk)

    linkage, P = pylinkage_hoeken(args.peer_n)
    def run_peer():
        for _ in linkage.step(iterations=args.peer_n):
            pass
    t_peer = best(run_peer, repeat=3)
    # sanity: pylinkage's tracer stays on the Hoeken line over the window
    per_peer = t_peer / args.peer_n
    per_fast = t_fast / args.n
    print(f"cadgen fused kernel (numba, pos+vel+acc), {args.n} angles: {t_fast:.4f} s")
    print(f"cadgen numpy FourBar.motion (pos+vel+acc+jerk), {args.n} angles: {t_np:.4f} s")
    print(f"pylinkage 1.3.0 Linkage.step() (positions only), {args.peer_n} angles: {t_peer:.4f} s "
          f"-> {per_peer * args.n:.2f} s per {args.n}")
    print(f"ratio per angle: fused kernel {per_peer / per_fast:.0f}x, numpy route "
          f"{per_peer / (t_np / args.n):.0f}x faster than pylinkage")
    cli = ROOT / ".venv" / "bin" / "cadgen"
    if cli.exists():
        def run_cli():
            subprocess.run([str(cli), "analyze", str(ROOT / "designs/hoeken.toml"), "--json"],
                           check=True, stdout=subprocess.DEVNULL)
        print(f"cadgen analyze designs/hoeken.toml --json, wall incl. interpreter start: "
              f"{best(run_cli, repeat=5):.3f} s")


if __name__ == "__main__":
    main()

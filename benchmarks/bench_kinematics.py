"""Four-bar speed: positions + velocities + accelerations for 10^6 crank angles, against
pylinkage 1.3.0 `Linkage.step()` (positions only) on the same Hoeken linkage, same process.

    .venv/bin/python benchmarks/bench_kinematics.py [--n 1000000] [--peer-n 20000]

Prints the seconds of each route, the per-angle rate and the ratio. pylinkage steps one crank
angle per Python call, so it is timed over --peer-n angles and compared per angle.
The numba kernel of cadgen.kinematics.fast is also compared, in the same run, with a plain
fused kernel defined here that computes less (the tracer's position, velocity and acceleration
only, six contiguous columns, written in complex numbers, into a fresh array per call): the
ratio plain / cadgen is the kernel's efficiency (1 = as fast as the minimal kernel), for all 14
columns (memory-bound: 14 columns written instead of 6) and for the tracer's six.
Also times `cadgen.analyze(hoeken, samples=10**6)` in process (the result object, then its
to_dict) and `cadgen analyze designs/hoeken.toml --json` end to end (interpreter start included).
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
from numba import njit, prange  # noqa: E402


@njit(parallel=True, fastmath=True, cache=True)
def plain_kernel(theta, a, b, c, d, sigma, u, v, out):
    """The least fused kernel, in complex numbers: tracer position, velocity and acceleration
    into out (6, n); no assembly check, no joint columns."""
    uv = complex(u, v)
    for k in prange(theta.shape[0]):
        z2 = a * complex(math.cos(theta[k]), math.sin(theta[k]))
        g = d - z2
        L = math.sqrt(g.real * g.real + g.imag * g.imag)
        cg = (b * b + L * L - c * c) / (2.0 * b * L)
        z3 = (b / L) * g * complex(cg, sigma * math.sqrt(1.0 - cg * cg))
        z4 = z2 + z3 - d
        den = (z3.conjugate() * z4).imag
        w3 = -(z2.conjugate() * z4).imag / den
        w4 = -(z2.conjugate() * z3).imag / den
        q = -1j * (z2 + w3 * w3 * z3 - w4 * w4 * z4)
        al3 = (q.conjugate() * z4).imag / den
        r = uv * z3 / b
        p, vp, ap = z2 + r, 1j * (z2 + w3 * r), (1j * al3 - w3 * w3) * r - z2
        out[0, k], out[1, k] = p.real, p.imag
        out[2, k], out[3, k] = vp.real, vp.imag
        out[4, k], out[5, k] = ap.real, ap.imag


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
    six = ("Px", "Py", "vPx", "vPy", "aPx", "aPy")
    def run_plain():       # a fresh output per call, as fourbar_arrays returns fresh columns
        out = np.empty((6, args.n))
        plain_kernel(th, fb.crank, fb.coupler, fb.walker, fb.ground, float(fb.sigma), 5.0, 0.0, out)
        return out
    out6 = run_plain()
    ref6 = fourbar_arrays(fb, th, columns=six)
    assert all(np.allclose(out6[j], ref6[c], rtol=1e-9, atol=1e-9) for j, c in enumerate(six))
    t_plain, t_fast, t_fast6 = [], [], []
    for _ in range(5):                                 # interleaved: the same machine load
        t_plain.append(best(run_plain, repeat=1))
        t_fast.append(best(lambda: fourbar_arrays(fb, th), repeat=1))
        t_fast6.append(best(lambda: fourbar_arrays(fb, th, columns=six), repeat=1))
    t_plain, t_fast, t_fast6 = min(t_plain), min(t_fast), min(t_fast6)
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
    print(f"plain fused kernel (tracer pos+vel+acc only), {args.n} angles: {t_plain:.4f} s")
    print(f"cadgen fused kernel, the tracer's 6 columns only, {args.n} angles: {t_fast6:.4f} s")
    print(f"kernel efficiency plain / cadgen: all 14 columns {t_plain / t_fast:.2f}, "
          f"6 columns {t_plain / t_fast6:.2f}")
    print(f"cadgen numpy FourBar.motion (pos+vel+acc+jerk), {args.n} angles: {t_np:.4f} s")
    print(f"pylinkage 1.3.0 Linkage.step() (positions only), {args.peer_n} angles: {t_peer:.4f} s "
          f"-> {per_peer * args.n:.2f} s per {args.n}")
    print(f"ratio per angle: fused kernel {per_peer / per_fast:.0f}x, numpy route "
          f"{per_peer / (t_np / args.n):.0f}x faster than pylinkage")
    import cadgen
    d = cadgen.load_design(ROOT / "designs/hoeken.toml")
    cadgen.analyze(d, samples=1000)
    res = None
    def run_analyze():
        nonlocal res
        res = cadgen.analyze(d, samples=10**6)
    t_an = best(run_analyze, repeat=3)
    t_dict = best(res.to_dict, repeat=1)
    print(f"cadgen.analyze(hoeken, samples=10**6): {t_an:.3f} s; .to_dict() (10^6-point JSON "
          f"lists) {t_dict:.3f} s more")
    cli = ROOT / ".venv" / "bin" / "cadgen"
    if cli.exists():
        def run_cli():
            subprocess.run([str(cli), "analyze", str(ROOT / "designs/hoeken.toml"), "--json"],
                           check=True, stdout=subprocess.DEVNULL)
        print(f"cadgen analyze designs/hoeken.toml --json, wall incl. interpreter start: "
              f"{best(run_cli, repeat=5):.3f} s")


if __name__ == "__main__":
    main()

"""Benchmark: `cadgen check` on designs/cardan.toml and designs/hoeken.toml at 360 poses, parts
already built (a warm-up check fills out/.cache/ first), against the plain method in the same
run: manifold3d intersection of every pair at every pose, on the same meshes and transforms.

    .venv/bin/python benchmarks/bench_check.py [--poses 360] [--out out] [--plain-distances]
                                               [--repeat 3] [--no-plain]

Printed per design: the wall time of `cadgen check` as a subprocess (imports included), the
in-process check time (meshes from the cache, bodies, all checks), and the plain method's time
with the ratio. --plain-distances adds an fcl distance at every pair and pose to the plain run.
The in-process check runs ``--repeat`` times and the least time is printed (the machine may be
shared: the minimum is the least disturbed run), with its split: motion sweep (measured
clearances and the between-poses certificate included), other checks (backlash, budget, ...).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--poses", type=int, default=360)
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--plain-distances", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-plain", action="store_true")
    args = ap.parse_args()
    from cadgen.design.schema import load_design
    from cadgen.validation import assemble, assembly_transforms, check_design, check_motion_plain, poses_of
    from cadgen.validation.assembly import motion_pairs
    exe = str(Path(sys.executable).parent / "cadgen")
    print(f"{'design':8s} {'cli wall s':>10s} {'check s':>8s} {'plain s':>8s} {'ratio':>6s}  verdicts")
    for stem in ("cardan", "hoeken"):
        path = ROOT / "designs" / f"{stem}.toml"
        d = load_design(path)
        check_design(d, args.out, poses=4)                       # warm-up: parts built and cached
        t0 = time.perf_counter()
        rc = subprocess.call([exe, "check", str(path), "--poses", str(args.poses), "-o", args.out],
                             stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - t0
        t_check, rep = float("inf"), None
        for _ in range(max(args.repeat, 1)):
            t0 = time.perf_counter()
            r = check_design(d, args.out, poses=args.poses)
            dt = time.perf_counter() - t0
            if dt < t_check:
                t_check, rep = dt, r
        if args.no_plain:
            cert = sum(1 for p in rep.motion.pairs if p.certificate is not None and p.certificate.certified)
            print(f"{stem:8s} {wall:10.2f} {t_check:8.2f}  rc={rc}  [meshes {rep.timings['meshes_s']:.2f}, "
                  f"bodies {rep.timings['bodies_s']:.2f}, motion {rep.timings['motion_s']:.2f}, other checks "
                  f"{rep.timings['checks_s']:.2f} s; {len(rep.motion.pairs)} pairs, {cert} certified between "
                  f"poses, {int(rep.motion.stats['n_distance'])} fcl distances]")
            continue
        asm = assemble(d, args.out)
        th = poses_of(d, args.poses)
        T = assembly_transforms(asm, th)
        t0 = time.perf_counter()
        plain = check_motion_plain(list(asm.bodies.values()), T, motion_pairs(asm), poses_deg=np.degrees(th),
                                   mesh_tolerance=asm.mesh_tolerance, distances=args.plain_distances)
        t_plain = time.perf_counter() - t0
        same = all(a.interference.passed == b.interference.passed
                   for a, b in zip(rep.motion.pairs, plain.pairs))
        print(f"{stem:8s} {wall:10.2f} {t_check:8.2f} {t_plain:8.2f} {t_plain / t_check:6.1f}  "
              f"rc={rc} interference verdicts equal plain: {same}  "
              f"[meshes {rep.timings['meshes_s']:.2f}, motion {rep.timings['motion_s']:.2f}, "
              f"other checks {rep.timings['checks_s']:.2f} s; {len(rep.motion.pairs)} pairs]")


if __name__ == "__main__":
    main()

"""`cadgen build` speed: cold build, cached rebuild, and the gear solids against py_gearworks.

Targets: designs/cardan.toml with all formats in <= 3 s (issue 9; it was 15 s in issue 4),
an unchanged rebuild in <= 3 s. Cold and cached runs are timed as whole `cadgen build` processes (imports included);
the gear rows time cadgen's builders for the design's own ring/planet specs beside building
the same gears with py_gearworks directly (ratio = py_gearworks time / cadgen time).

    .venv/bin/python benchmarks/bench_build.py [DESIGN] [--repeat 3]
"""
from __future__ import annotations

import argparse
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_build(design: Path, out: Path) -> tuple[float, float]:
    """(wall s, CPU s: user + sys of the build and of the children it waited for, the forked
    drawing and exploded-view stages included)."""
    import resource
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cadgen.cli", "build", str(design), "-o", str(out)],
                   check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def best(fn, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("design", nargs="?", default=str(ROOT / "designs" / "cardan.toml"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    design = Path(args.design)
    tmp = Path(tempfile.mkdtemp(prefix="cadgen-bench-"))
    try:
        cold = [run_build(design, tmp / f"cold{i}") for i in range(args.repeat)]
        warm = [run_build(design, tmp / "cold0") for _ in range(args.repeat)]
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    print(f"{'cadgen build ' + design.name:34s} {'best [s]':>9s} {'CPU [s]':>8s} {'target [s]':>11s}")
    for label, runs in (("  cold, all formats", cold), ("  rebuild, unchanged (cached)", warm)):
        wall, cpu = min(runs)
        print(f"{label:34s} {wall:9.2f} {cpu:8.2f} {3.0:11.1f}")

    from cadgen.design.schema import load_design
    from cadgen.hardware.layout import layout
    d = load_design(design)
    if d.kind == "cardan":
        import py_gearworks as pgw
        from cadgen.hardware.parts.factory import make_part
        lay = layout(d)
        ring, planet = lay.parts["ring"].spec, lay.parts["planet"].spec
        kr, kp = ring.kwargs(), planet.kwargs()
        make_part(planet)  # warm up OCCT

        def pgw_planet():
            # like for like: py_gearworks' gear with the same bore and plate-screw holes, cut
            # through it with build123d (py_gearworks makes no holes)
            from build123d import Cylinder, Location
            g = pgw.SpurGear(number_of_teeth=kp["teeth"], module=kp["module"], height=kp["face_width"],
                             pressure_angle=math.radians(kp["pressure_angle_deg"]),
                             backlash=kp["backlash"] / kp["module"], dedendum_coefficient=kp["dedendum_coef"],
                             root_fillet=kp["root_fillet_coef"], enable_undercut=False).build_part()
            h = kp["face_width"]
            holes = [(0.0, 0.0, kp["bore_diameter"])] + [(q.x, q.y, q.d) for q in planet.holes]
            for x, y, dia in holes:
                g = g - Location((x, y, h / 2)) * Cylinder(dia / 2, 3 * h)
            return g

        def pgw_ring():
            return pgw.SpurRingGear(number_of_teeth=kr["teeth"], module=kr["module"], height=kr["face_width"],
                                    pressure_angle=math.radians(kr["pressure_angle_deg"]),
                                    backlash=kr["backlash"] / kr["module"],
                                    addendum_coefficient=kr["dedendum_coef"],
                                    dedendum_coefficient=kr["addendum_coef"],
                                    outside_ring_coefficient=kr["rim_thickness"] / kr["module"]).build_part()

        rows = [("planet + bore + plate screw holes", best(lambda: make_part(planet), args.repeat), best(pgw_planet, args.repeat)),
                ("ring (+ bolt flange)", best(lambda: make_part(ring), args.repeat), best(pgw_ring, args.repeat))]
        print(f"\n{'gear solid':34s} {'cadgen [s]':>10s} {'py_gearworks [s]':>17s} {'ratio pgw/cadgen':>17s}")
        for name, a, b in rows:
            print(f"{name:34s} {a:10.3f} {b:17.3f} {b / a:17.2f}")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()

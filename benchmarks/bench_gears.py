"""Build time of the Cardan gear pair: cadgen.hardware.parts.gears vs py_gearworks 0.0.24 directly.

Same gears (ring 48 / planet 24 teeth, module 2 mm, 20 degrees, face 6 mm, 0.1 mm
backlash). cadgen's ring also carries its bolt flange; py_gearworks builds a plain ring of
the same rim thickness. Prints the best of ``--repeat`` runs per gear and the ratios
(py_gearworks time / cadgen time; > 1 means cadgen is faster).

    .venv/bin/python benchmarks/bench_gears.py [--repeat 3]
"""
from __future__ import annotations

import argparse
import math
import time


def best(fn, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    import py_gearworks as pgw

    from cadgen.standards.gear_pair import GearPairSpec
    from cadgen.hardware.parts.gears import gear_specs_from_pair, make_planet_gear, make_ring_gear  # noqa: I001

    m, z_ring, fw, j = 2.0, 48, 6.0, 0.1
    pair = GearPairSpec(module=m, z_ring=z_ring, backlash=j)
    ring_spec, planet_spec = gear_specs_from_pair(pair, face_width=fw, bore_diameter=10.0)

    def pgw_planet():
        # py_gearworks' backlash is a coefficient of the module, split per gear
        g = pgw.SpurGear(number_of_teeth=z_ring // 2, module=m, height=fw,
                         pressure_angle=math.radians(20), backlash=j / 2 / m,
                         dedendum_coefficient=1.25, root_fillet=0.2, enable_undercut=False)
        return g.build_part()

    def pgw_ring():
        g = pgw.SpurRingGear(number_of_teeth=z_ring, module=m, height=fw,
                             pressure_angle=math.radians(20), backlash=j / 2 / m,
                             addendum_coefficient=1.25, dedendum_coefficient=1.0,
                             outside_ring_coefficient=2.5)
        return g.build_part()

    # warm up imports / OCCT
    make_planet_gear(planet_spec)
    pgw_planet()

    tp, tr = best(pgw_planet, args.repeat), best(pgw_ring, args.repeat)
    print(f"{'gear':24s} {'cadgen [s]':>11s} {'py_gearworks [s]':>17s} {'ratio pgw/cadgen':>17s}")
    for check in (False, True):
        tag = "checked" if check else "unchecked"
        rows = [
            (f"planet ({tag})", best(lambda: make_planet_gear(planet_spec, check=check), args.repeat), tp),
            (f"ring+flange ({tag})", best(lambda: make_ring_gear(ring_spec, check=check), args.repeat), tr),
        ]
        for name, a, b in rows:
            print(f"{name:24s} {a:11.3f} {b:17.3f} {b / a:17.2f}")
        ta, tb = sum(r[1] for r in rows), sum(r[2] for r in rows)
        print(f"{'pair (' + tag + ')':24s} {ta:11.3f} {tb:17.3f} {tb / ta:17.2f}")
    from build123d import extrude

    from cadgen.hardware.parts.gears import ring_profile_face
    a = best(lambda: extrude(ring_profile_face(ring_spec), amount=fw), args.repeat)
    print(f"{'ring, no flange':24s} {a:11.3f} {tr:17.3f} {tr / a:17.2f}   (like for like)")
    print("checked = cadgen also runs BRepCheck + volume on each solid; py_gearworks runs none.")


if __name__ == "__main__":
    main()

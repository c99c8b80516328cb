"""Benchmark: pruned check_motion against the plain method, same assembly, same run.

A synthetic layered four-bar (base plate, crank, coupler, rocker, four floating pins: 8 bodies,
a few thousand triangles each) over 360 poses; every pair of bodies is checked (28 pairs):
pins against the two links they join as "joint" pairs, everything else as "free" pairs.
The kinematics are an inline circle intersection: this file knows no cadgen linkage code.

    .venv/bin/python benchmarks/bench_motion_check.py [--poses 360] [--sections 256]
                                                      [--plain-distances]

"plain" is the issue's reference: manifold3d intersection of every pair at every pose.
With --plain-distances the plain run also reads an fcl distance at every pose (the same
information as the pruned report; much slower).
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np
import trimesh

from cadgen.validation import (
    Body,
    Pair,
    check_motion,
    check_motion_plain,
    manifold_to_trimesh,
    trimesh_to_manifold,
)

THICK, GAP, PIN_R, CLEAR = 3.0, 0.5, 2.0, 0.1
A, D = np.array([0.0, 0.0]), np.array([40.0, 0.0])
CRANK, COUPLER, ROCKER = 15.0, 45.0, 35.0


def layer(i: int) -> tuple[float, float]:
    z0 = i * (THICK + GAP)
    return z0, z0 + THICK


def link_mesh(length: float, width: float, z: tuple[float, float], sections: int):
    """A flat bar with round ends and a bore at each end, from (0,0) to (length,0)."""
    import manifold3d as m3

    h = z[1] - z[0]
    bar = m3.Manifold.cube((length, width, h)).translate((0, -width / 2, z[0]))
    end = m3.Manifold.cylinder(h, width / 2, circular_segments=sections).translate((0, 0, z[0]))
    bore = m3.Manifold.cylinder(h + 2, PIN_R + CLEAR, circular_segments=sections)
    bore = bore.translate((0, 0, z[0] - 1))
    solid = bar + end + end.translate((length, 0, 0)) - bore - bore.translate((length, 0, 0))
    return manifold_to_trimesh(solid)


def pin_mesh(z0: float, z1: float, sections: int):
    m = trimesh.creation.cylinder(radius=PIN_R, height=z1 - z0, sections=sections)
    m.apply_translation((0, 0, 0.5 * (z0 + z1)))
    return m


def planar(theta, origin) -> np.ndarray:
    theta = np.asarray(theta, dtype=float)
    T = np.tile(np.eye(4), (len(theta), 1, 1))
    c, s = np.cos(theta), np.sin(theta)
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
    T[:, 0, 3], T[:, 1, 3] = origin[:, 0], origin[:, 1]
    return T


def assembly(n_poses: int, sections: int):
    phi = np.linspace(0, 2 * np.pi, n_poses, endpoint=False)
    B = A + CRANK * np.c_[np.cos(phi), np.sin(phi)]
    # C: circle(B, coupler) meets circle(D, rocker), upper branch
    d = np.linalg.norm(D - B, axis=1)
    a = (COUPLER ** 2 - ROCKER ** 2 + d ** 2) / (2 * d)
    h = np.sqrt(COUPLER ** 2 - a ** 2)
    u = (D - B) / d[:, None]
    C = B + a[:, None] * u + h[:, None] * np.c_[-u[:, 1], u[:, 0]]
    def ang(P, Q):
        P = np.broadcast_to(P, Q.shape)
        return np.arctan2(Q[:, 1] - P[:, 1], Q[:, 0] - P[:, 0])
    n = n_poses
    base = trimesh_to_manifold(trimesh.creation.box((70.0, 20.0, THICK)))
    base = base.translate((20.0, -12.0, THICK / 2))  # under A and D, with bores
    import manifold3d as m3

    bore = m3.Manifold.cylinder(THICK + 2, PIN_R + CLEAR, circular_segments=sections)
    base = base - bore.translate((0, 0, -1)) - bore.translate((40, 0, -1))
    base = base + m3.Manifold.cylinder(THICK, 10, circular_segments=sections).translate((0, 0, 0))
    base = base + m3.Manifold.cylinder(THICK, 10, circular_segments=sections).translate((40, 0, 0))
    base = base - bore.translate((0, 0, -1)) - bore.translate((40, 0, -1))
    meshes = {
        "base": manifold_to_trimesh(base),
        "crank": link_mesh(CRANK, 12.0, layer(1), sections),
        "coupler": link_mesh(COUPLER, 12.0, layer(2), sections),
        "rocker": link_mesh(ROCKER, 12.0, layer(3), sections),
        "pinA": pin_mesh(0.2, layer(1)[1] - 0.2, sections),
        "pinB": pin_mesh(layer(1)[0] + 0.2, layer(2)[1] - 0.2, sections),
        "pinC": pin_mesh(layer(2)[0] + 0.2, layer(3)[1] - 0.2, sections),
        "pinD": pin_mesh(0.2, layer(3)[1] - 0.2, sections),
    }
    eye = np.tile(np.eye(4), (n, 1, 1))
    tf = {
        "base": eye,
        "crank": planar(phi, np.tile(A, (n, 1))),
        "coupler": planar(ang(B, C), B),
        "rocker": planar(ang(D, C), np.tile(D, (n, 1))),
        # floating pins: each turns with the first link it joins (slowly, to be general)
        "pinA": planar(0.5 * phi, np.tile(A, (n, 1))),
        "pinB": planar(phi, B),
        "pinC": planar(ang(B, C), C),
        "pinD": planar(ang(D, C), np.tile(D, (n, 1))),
    }
    bodies = [Body(name=k, mesh=m) for k, m in meshes.items()]
    joints = {("pinA", "base"), ("pinA", "crank"), ("pinB", "crank"), ("pinB", "coupler"),
              ("pinC", "coupler"), ("pinC", "rocker"), ("pinD", "base"), ("pinD", "rocker")}
    names = list(meshes)
    pairs = []
    for i, a_ in enumerate(names):
        for b_ in names[i + 1:]:
            if (a_, b_) in joints or (b_, a_) in joints:
                pairs.append(Pair(a=a_, b=b_, kind="joint", min_clearance=0.05))
            else:
                pairs.append(Pair(a=a_, b=b_, kind="free", min_clearance=0.2))
    return bodies, tf, pairs, np.degrees(phi)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=360)
    ap.add_argument("--sections", type=int, default=256, help="segments per circle")
    ap.add_argument("--plain-distances", action="store_true")
    args = ap.parse_args()
    t0 = time.perf_counter()
    bodies, tf, pairs, poses = assembly(args.poses, args.sections)
    t_build = time.perf_counter() - t0
    tris = {b.name: len(b.mesh.faces) for b in bodies}
    tol = (PIN_R + CLEAR) * (1 - math.cos(math.pi / args.sections))
    print(f"{len(bodies)} bodies, triangles {tris}; {len(pairs)} pairs x {args.poses} poses; "
          f"mesh tolerance {tol:.4f} mm; bodies built in {t_build:.2f} s")

    t0 = time.perf_counter()
    fast = check_motion(bodies, tf, pairs, poses_deg=poses, mesh_tolerance=tol)
    t_fast = time.perf_counter() - t0
    s = fast.stats
    print(f"pruned: {t_fast:.2f} s  (collide {int(s['n_collide'])} / {s['t_collide_s']:.2f} s, "
          f"distance {int(s['n_distance'])} / {s['t_distance_s']:.2f} s, intersection "
          f"{int(s['n_intersection'])} / {s['t_intersection_s']:.2f} s; pair-poses settled "
          f"by bounds: {int(s['pruned_lower_bound_only'])}, as a repeated relative pose: "
          f"{int(s['pruned_repeated_relative_pose'])}, of {int(s['pair_poses'])})")
    for a_, b_, c in fast.failures():
        print(f"  FAIL {a_}|{b_} {c.name}: worst {c.worst_value:.4g} at {c.worst_pose_deg:.1f} deg, "
              f"bands {c.fail_bands[:3]}{'...' if len(c.fail_bands) > 3 else ''}")

    t0 = time.perf_counter()
    plain = check_motion_plain(bodies, tf, pairs, poses_deg=poses, mesh_tolerance=tol,
                               distances=args.plain_distances)
    t_plain = time.perf_counter() - t0
    label = "plain (intersection + distance at every pose)" if args.plain_distances else \
        "plain (manifold3d intersection at every pose)"
    print(f"{label}: {t_plain:.2f} s ({int(plain.stats['n_intersection'])} intersections)")
    for pf, pp in zip(fast.pairs, plain.pairs):
        assert np.allclose(pf.volume, pp.volume, rtol=1e-5, atol=1e-6), pf.pair.label
        assert pf.interference.passed == pp.interference.passed, pf.pair.label
    print(f"ratio plain / pruned: {t_plain / t_fast:.1f}x  (same interference verdicts)")


if __name__ == "__main__":
    main()

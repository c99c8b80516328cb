"""The design's motion through the engine, deduplicated: co-rotated revolved parts, the folded
gear pair (:func:`run_motion`), and the gear backlash over the motion (:func:`backlash_sweep`).

Speed, and why it is exact (the tests compare against the plain method):

* pins, shafts, spacers and washers are surfaces of revolution about their own z axis. Their
  placement about that axis is arbitrary, so for each pair the revolved body is turned about
  its own axis to co-rotate with its partner. The world geometry is unchanged (to the
  tessellation of the revolved body, which is within the mesh uncertainty already allowed),
  and a pin in its bore then has ONE relative pose over the whole motion: the engine measures
  it once (its repeated-relative-pose rule). Bearing rings are revolved too;
* a keyed shaft is revolved outside its keyseat's slab: co-rotated with a partner that turns
  about its axis where the partner keeps clear of that slab (:mod:`cadgen.validation.keyed`;
  kept only when every distance read stays below the partner's gap to the slab, else the pair
  is checked as it moves);
* the gear pair is periodic: a carrier rotation of one ring tooth pitch ``2 pi / z_ring`` with
  the planet turned one planet tooth pitch is the same tooth geometry. Every pose is folded
  into ``[0, pitch)`` and the distinct folded poses are measured once (15 for 360 poses of a
  48-tooth ring). The ring's bolt holes and the planet's screw holes break that symmetry but
  never come near the teeth;
* everything else is the engine's pruning (layers, bounding spheres and boxes over all poses).

Knows assemblies (:mod:`cadgen.validation.assembly`) and the Cardan gear data of a design. May
import the ground floor, :mod:`cadgen.validation.assembly` and the engine modules. Units: mm,
mm^3; crank angles in rad, pose labels in deg.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .assembly import Assembly, alias_body, assembly_transforms, motion_pairs
from .backlash import Reach, rotational_backlash
from .continuity import Motion
from .engine import check_motion
from .keyed import SlabGuard, slab_gap
from .meshes import rigid_inverse
from .nearest import triangle_spheres
from .queries import Queries, lower_bounds, place

__all__ = ["run_motion", "backlash_sweep", "fold_gear", "rz", "turned", "z_angle"]


def rz(phi: np.ndarray) -> np.ndarray:
    """Rotations about z by ``phi`` (rad) as 4x4 transforms, shape ``phi.shape + (4, 4)``."""
    phi = np.asarray(phi, float)
    R = np.zeros(phi.shape + (4, 4))
    c, s = np.cos(phi), np.sin(phi)
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -s, s, c
    R[..., 2, 2] = R[..., 3, 3] = 1.0
    return R


def turned(M: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """``M @ rz(phi)`` for transforms M (n, 4, 4): the first two columns turned, the others
    kept (at the engine's 2520 fine samples 0.17 ms against 0.30 ms for building rz and the
    stacked 4x4 product)."""
    phi = np.asarray(phi, float)
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    out = M.copy()
    out[:, :, 0] = M[:, :, 0] * c + M[:, :, 1] * s
    out[:, :, 1] = M[:, :, 1] * c - M[:, :, 0] * s
    return out


def z_angle(T: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) about z of transforms (n, 4, 4)."""
    return np.arctan2(T[:, 1, 0], T[:, 0, 0])


def fold_gear(asm: Assembly, theta: np.ndarray) -> np.ndarray | None:
    """Carrier angles folded into one ring tooth pitch (the gear mesh repeats), or None."""
    if asm.design.kind != "cardan":
        return None
    p = 2 * math.pi / asm.design.linkage.ring_teeth
    f = np.mod(theta, p)
    f = np.where(np.isclose(f, p, rtol=0, atol=1e-12), 0.0, f)
    return f


def run_motion(asm: Assembly, theta: np.ndarray, *, dedup: bool = True):
    """The engine over all pairs: co-rotated revolved bodies and a folded gear pair when
    ``dedup``; otherwise the layout's transforms as they are."""
    T = assembly_transforms(asm, theta)
    pairs = motion_pairs(asm)
    poses = np.degrees(theta)
    if not dedup:
        return check_motion(list(asm.bodies.values()), T, pairs, poses_deg=poses,
                            mesh_tolerance=asm.mesh_tolerance), T
    rev = asm.revolved
    part = asm.partly_revolved
    ang = {n: z_angle(M) for n, M in T.items()}
    folded = fold_gear(asm, theta)
    Tf = assembly_transforms(asm, folded) if folded is not None else None
    t = asm.mesh_tolerance
    gaps = {}
    for pr in pairs:
        if pr.kind != "gear" and pr.a not in rev and pr.b not in rev and (pr.a in part or pr.b in part):
            s_, p_ = (pr.a, pr.b) if pr.a in part else (pr.b, pr.a)
            # worth it where co-rotating makes the relative pose constant (p turns about s's
            # axis) and the pair is near enough to be measured at every pose otherwise
            M0 = rigid_inverse(T[s_]) @ T[p_]
            Mc = rigid_inverse(turned(T[s_], ang[p_] - ang[s_])) @ T[p_]
            if np.abs(M0 - M0[0]).max() <= 1e-7 or np.abs(Mc - Mc[0]).max() > 1e-7:
                continue
            A, B = asm.bodies[pr.a], asm.bodies[pr.b]
            lb = lower_bounds(place(A, T[pr.a][:1]), A.sphere_radius, place(B, T[pr.b][:1]), B.sphere_radius)["lb"]
            gz = slab_gap(T[s_], T[p_], asm.bodies[p_].vertices, part[s_], t)
            if float(lb[0]) > max((pr.min_clearance or 0.0) + 2 * t, gz):
                continue   # far: pruned as it moves, and its distance would exceed the gap
            gaps[(pr.a, pr.b)] = (s_, p_, gz, Mc[0])
    full = len(theta) > 1 and abs(theta[0] + 2 * math.pi * (1 - 1 / len(theta)) - theta[-1]) < 1e-9

    def run(plain: set):
        bodies, trans, new_pairs = {}, {}, []
        recipe: dict[str, tuple[str, str | None]] = {}  # key -> (part, partner it co-rotates with)
        corot = {}                                       # pair index -> slab gap it relies on

        def use(name, M, tag=""):
            key = name + tag
            if key not in bodies:
                bodies[key] = asm.bodies[name] if not tag else alias_body(asm.bodies[name], key)
                trans[key] = M
                recipe[key] = (name, tag[1:] if tag.startswith("@") and tag != "@fold" else None)
            return key

        for j, pr in enumerate(pairs):
            a, b = pr.a, pr.b
            g = gaps.get((a, b))
            if pr.kind == "gear" and Tf is not None:
                ka, kb = use(a, Tf[a], "@fold"), use(b, Tf[b], "@fold")
                _crop_fixed_gear(bodies, ka, kb, Tf[a], Tf[b])
            elif b in rev and a not in rev:
                ka = use(a, T[a])
                kb = use(b, turned(T[b], ang[a] - ang[b]), f"@{a}")
            elif a in rev:
                kb = use(b, T[b])
                ka = use(a, turned(T[a], ang[b] - ang[a]), f"@{b}")
            elif g is not None and j not in plain:
                # a keyed shaft is revolved outside its keyseat's slab: co-rotated when the
                # partner stays clear of that slab (kept only if every distance is below the gap)
                corot[j] = g
                if g[0] == b:
                    ka, kb = use(a, T[a]), use(b, turned(T[b], ang[a] - ang[b]), f"@{a}")
                else:
                    kb, ka = use(b, T[b]), use(a, turned(T[a], ang[b] - ang[a]), f"@{b}")
            else:
                ka, kb = use(a, T[a]), use(b, T[b])
            new_pairs.append(replace(pr, a=ka, b=kb))

        last: dict = {}

        def at(names, s):
            # the parts' transforms at s, kept for the next call at the same parameters (the
            # engine asks for the fine samples' transforms one body at a time)
            s = np.asarray(s, float)
            sk = s.tobytes()
            Ts = last.get(sk)
            if Ts is None:
                last.clear()
                Ts = last[sk] = assembly_transforms(asm, s)
            out = {}
            for key in names:
                part_, partner = recipe[key]
                M = Ts[part_]
                out[key] = M.copy() if partner is None else turned(M, z_angle(Ts[partner]) - z_angle(M))
            return out

        pair_params = {}
        if folded is not None:
            for pr in new_pairs:
                if pr.kind == "gear":
                    pair_params[(pr.a, pr.b)] = (folded, 2 * math.pi / asm.design.linkage.ring_teeth)
        mo = Motion(params=np.asarray(theta, float), at=at, period=2 * math.pi if full else None,
                    pair_params=pair_params)
        rep = check_motion(list(bodies.values()), trans, new_pairs, poses_deg=poses,
                           mesh_tolerance=t, motion=mo, least_free=True)
        return rep, corot

    rep, corot = run(set())
    # the co-rotated keyed shafts hold only where every distance read (and its 2t) stays below
    # the partner's gap to what the keyseat's slab can hold: otherwise that pair is checked as
    # it moves (keyed.py)
    guards, q = {}, Queries()
    bad = set()
    for j, (s_, p_, gz, Mc) in corot.items():
        d = _largest_read(rep.pairs[j])
        if d + 2 * t < gz:
            continue
        if s_ not in guards:
            guards[s_] = SlabGuard(asm.bodies[s_], part[s_])
        if not d + 2 * t < guards[s_].gap(asm.bodies[p_], Mc, q, t, need=d + 2 * t):
            bad.add(j)
    if bad:
        rep, _ = run(bad)
    if q.n["distance"]:
        st = dict(rep.stats)
        st["n_distance"] = st.get("n_distance", 0.0) + q.n["distance"]
        st["t_distance_s"] = st.get("t_distance_s", 0.0) + q.t["distance"]
        rep = replace(rep, stats=st)
    # report under the part names
    fixed = tuple(replace(pr_rep, pair=pr_orig) for pr_orig, pr_rep in zip(pairs, rep.pairs))
    return replace(rep, pairs=fixed, method="pruned+co-rotated+folded"), T


def _largest_read(r) -> float:
    """The largest distance of a pair report (measured or bound, and its measured least)."""
    d = np.asarray(r.distance, float)
    m = r.measured_min if r.measured_min is not None else -math.inf
    return float(max(d.max() if d.size else math.inf, m))


#: margin (mm) of the fixed gear's crop beyond the turning gear's reach (:func:`_crop_fixed_gear`)
CROP_MARGIN = 2.0


def _crop_fixed_gear(bodies: dict, ka: str, kb: str, Ta: np.ndarray, Tb: np.ndarray) -> None:
    """Give the fixed gear ``ka`` (the ring) the BVH of only its triangles within reach of the
    turning gear ``kb`` over the folded poses (:class:`cadgen.validation.backlash.Reach`: the
    kept triangles are the ring's own, so every contact, and every distance below
    ``CROP_MARGIN``, is the one the whole ring gives; gear distances are the tooth gaps, well
    below it, and a pose between two folded ones moves the planet's axis by far less). The
    interference volume still uses the whole ring."""
    planet = bodies[kb]
    r = float(np.linalg.norm(np.asarray(planet.mesh.vertices)[:, :2], axis=1).max())
    z = np.array([0.0, 0.0, 1.0])
    keys = np.unique(np.round(Tb[:, :3, 3] / 1e-9).astype(np.int64), axis=0, return_index=True)[1]
    reach = Reach.of(bodies[ka], Ta[keys], Tb[keys][:, :3, 3], z, r + CROP_MARGIN)
    if reach.bvh is not None:
        # the cropped triangles serve fcl (the BVH) and the bracket's point queries alike
        ring = alias_body(bodies[ka], ka)
        object.__setattr__(ring, "bvh", reach.bvh)
        object.__setattr__(ring, "tri_near", triangle_spheres(ring.mesh.vertices, reach.faces))
        bodies[ka] = ring


def backlash_sweep(asm: Assembly, theta: np.ndarray, *, max_poses: int = 5) -> dict | None:
    """Circumferential backlash (mm, on the planet's pitch circle) of the Cardan gear mesh measured
    on the meshes: the planet turned about its own axis each way until it touches the ring
    (:func:`cadgen.validation.backlash.rotational_backlash`), at (at most ``max_poses``, evenly
    chosen) distinct poses folded into one ring tooth pitch; ``theta_rad`` are the poses it
    measured (every pose with one of those folded angles)."""
    if asm.design.kind != "cardan" or "planet" not in asm.bodies or "ring" not in asm.bodies:
        return None
    lk = asm.design.linkage
    zp = lk.ring_teeth // 2
    rp = lk.module * zp / 2
    folded = fold_gear(asm, theta)
    keys = np.round(folded / 1e-9).astype(np.int64)
    uniq, inv = np.unique(keys, return_inverse=True)
    if len(uniq) > max_poses:  # a cross-check of the involute figure: a few phases of the mesh
        pick = np.unique(np.linspace(0, len(uniq) - 1, max_poses).round().astype(int))
        sel = np.isin(inv, pick)
        folded, theta, inv = folded[sel], np.asarray(theta)[sel], inv[sel]
        uniq = uniq[pick]
        inv = np.searchsorted(pick, inv)
    rep_idx = np.array([np.flatnonzero(inv == k)[0] for k in range(len(uniq))])
    Tf = assembly_transforms(asm, folded[rep_idx])
    ccw = np.empty(len(uniq))
    cw = np.empty(len(uniq))
    tol = 2e-4 / rp          # 0.2 um on the pitch circle
    n_q = 0
    z = np.array([0.0, 0.0, 1.0])
    planet = asm.bodies["planet"]
    # the ring's triangles within reach of the planet at any of these poses, cropped once
    r_planet = float(np.linalg.norm(np.asarray(planet.mesh.vertices)[:, :2], axis=1).max())
    reach = Reach.of(asm.bodies["ring"], Tf["ring"], Tf["planet"][:, :3, 3], z,
                     (r_planet + 1e-6) * (1 + 2 * (math.pi / zp) / 16) + 1e-6)
    for k in range(len(uniq)):
        Tp = Tf["planet"][k]
        bl = rotational_backlash(asm.bodies["ring"], Tf["ring"][k], planet, Tp,
                                 axis_point=Tp[:3, 3], axis_dir=z,
                                 max_angle_rad=math.pi / zp, tol_rad=tol, reach=reach)
        ccw[k], cw[k] = bl.ccw_rad, bl.cw_rad
        n_q += bl.n_collide + bl.n_distance
    alpha = math.radians(asm.design.gears.pressure_angle_deg)
    return {"theta_rad": np.asarray(theta, float),
            "ccw_mm": ccw[inv] * rp, "cw_mm": cw[inv] * rp, "total_mm": (ccw + cw)[inv] * rp,
            "pitch_radius": rp, "n_distinct": int(len(uniq)), "n_queries": int(n_q),
            # each flank may sit t off along its normal: 2 t / cos(alpha) along the pitch circle
            "uncertainty_mm": 2 * asm.mesh_tolerance / math.cos(alpha), "tol_mm": tol * rp}

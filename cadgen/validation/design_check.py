"""Assembled-motion validation of a design: built meshes moved by the kinematics (``cadgen check``).

The wiring from a design to the generic engine :mod:`cadgen.validation.engine`:

design -> :func:`cadgen.hardware.layout.layout` (part specs, z layers, pairs) -> meshes of the built parts
(the part cache of :mod:`cadgen.export.pipeline`: a part already built by ``cadgen build`` is loaded from
``out/.cache/parts/<spec hash>/part-<mesh key>.npz``; a missing one is built and stored there in
the same files, so ``cadgen build`` reuses it) -> :class:`~cadgen.validation.engine.Body` ->
transforms from :func:`cadgen.hardware.layout.part_transforms` over the poses -> pairs with the
thresholds of ``[checks]`` -> :class:`CheckReport`.

Checks (see docs/check.md): interference and clearance of every pair at every pose; the radial
clearance of every pin in its bore (the fit, and the meshes); the gear mesh of the Cardan pair
(interference and circumferential backlash, measured on the meshes over one tooth pitch of
carrier rotation: the mesh repeats); the tracer-pin centre against the kinematic path; the
transmission angle; watertight meshes; the tracer's error budget (joint clearances, linearised
and cross-checked by sampling, plus the kinematic straightness) against ``checks.tracer_tolerance``.

Speed, and why it is exact (the tests compare against the plain method):

* pins, shafts, spacers and washers are surfaces of revolution about their own z axis. Their
  placement about that axis is arbitrary, so for each pair the revolved body is turned about
  its own axis to co-rotate with its partner. The world geometry is unchanged (to the
  tessellation of the revolved body, which is within the mesh uncertainty already allowed),
  and a pin in its bore then has ONE relative pose over the whole motion: the engine measures
  it once (its repeated-relative-pose rule);
* the gear pair is periodic: a carrier rotation of one ring tooth pitch ``2 pi / z_ring`` with
  the planet turned one planet tooth pitch is the same tooth geometry. Every pose is folded
  into ``[0, pitch)`` and the distinct folded poses are measured once (15 for 360 poses of a
  48-tooth ring). The ring's bolt holes and the planet's screw holes break that symmetry but
  never come near the teeth;
* everything else is the engine's pruning (layers, bounding spheres and boxes over all poses).

Units: mm, mm^3, degrees in files and reports, radians inside.
"""
from __future__ import annotations

import copy
import io
import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..hardware.layout import GearSpec, PinSpec, PlateSpec, SpacerSpec, layout, part_transforms
from ..limits import MAX_POSES

__all__ = ["Assembly", "assemble", "assembly_transforms", "check_design", "CheckReport",
           "poses_of", "tracer_budget", "write_junit", "write_svg"]

REVOLVED = (PinSpec, SpacerSpec)


# ----------------------------------------------------------------------------- the assembly
@dataclass
class Assembly:
    """A design's parts as meshes, ready to move.

    ``lay`` is ``layout(design)``, the layout the meshes were built from (defects such as a
    part out of phase or on the wrong layer are design keys, so they are in the layout).
    Transforms: :func:`assembly_transforms`.
    """

    design: object
    lay: object
    meshes: dict
    bodies: dict
    mesh_tolerance: float
    timings: dict = field(default_factory=dict)

    @property
    def revolved(self) -> set[str]:
        return {n for n, p in self.lay.parts.items() if isinstance(p.spec, REVOLVED)}


def _mesh_tolerance(design) -> float:
    """Largest distance (mm) of a mesh from its true surface: the chordal tolerance
    ``checks.mesh_linear`` (the angular tolerance only ever makes the mesh finer)."""
    return float(design.table("checks")["mesh_linear"])


def part_meshes(design, lay, out: str | Path = "out", *, cache: bool = True) -> dict:
    """name -> trimesh of every part of ``lay`` at the design's mesh tolerance (the part cache
    of :func:`cadgen.export.pipeline.part_meshes`); instances of one spec share one mesh."""
    import trimesh
    from ..export.pipeline import part_meshes as cached_meshes
    meshes, by_arrays = {}, {}
    for name, (v, f) in cached_meshes(design, lay, out, cache=cache, by="part").items():
        key = (id(v), id(f))
        if key not in by_arrays:
            by_arrays[key] = trimesh.Trimesh(vertices=v, faces=f, process=False)
        meshes[name] = by_arrays[key]
    return meshes


def assemble(design, out: str | Path = "out", *, cache: bool = True) -> Assembly:
    """Meshes and collision bodies of every part (built parts come from the cache)."""
    from .engine import Body
    t0 = time.perf_counter()
    lay = layout(design)
    meshes = part_meshes(design, lay, out, cache=cache)
    t1 = time.perf_counter()
    by_mesh: dict[int, object] = {}
    bodies = {}
    for name, m in meshes.items():
        proto = by_mesh.get(id(m))
        if proto is None:
            bodies[name] = by_mesh[id(m)] = Body(name=name, mesh=m)
        else:  # same mesh (one spec, several instances): share the collision structures
            bodies[name] = _alias(proto, name)
    t2 = time.perf_counter()
    return Assembly(design=design, lay=lay, meshes=meshes, bodies=bodies,
                    mesh_tolerance=_mesh_tolerance(design),
                    timings={"meshes_s": t1 - t0, "bodies_s": t2 - t1})


def _alias(body, name: str):
    """A Body sharing another's mesh and collision structures under another name."""
    b = copy.copy(body)
    object.__setattr__(b, "name", name)
    return b


def _rz(phi: np.ndarray) -> np.ndarray:
    phi = np.asarray(phi, float)
    R = np.zeros(phi.shape + (4, 4))
    c, s = np.cos(phi), np.sin(phi)
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, -s, s, c
    R[..., 2, 2] = R[..., 3, 3] = 1.0
    return R


def _angle(T: np.ndarray) -> np.ndarray:
    return np.arctan2(T[:, 1, 0], T[:, 0, 0])


def assembly_transforms(asm: Assembly, theta) -> dict[str, np.ndarray]:
    """World transform (n, 4, 4) of every part at crank angles ``theta`` (rad), from the layout."""
    return part_transforms(asm.design, theta)


#: a sane bound on sampled poses (every pose is a mesh query per pair): 100 per degree


def poses_of(design, n: int | None = None) -> np.ndarray:
    """Crank angles (rad): ``n`` (default ``checks.samples``) over a full turn when the crank
    turns fully (the Cardan carrier always), else over the design interval (ends included)."""
    lay = layout(design)
    key = "checks.samples" if n is None else "--poses"
    n = int(design.table("checks")["samples"] if n is None else n)
    if not 1 <= n <= MAX_POSES:
        from ..errors import DesignError
        raise DesignError(key, f"must be in 1..{MAX_POSES}, got {n}")
    lo, hi = lay.sweep
    if abs((hi - lo) - 2 * math.pi) < 1e-12:
        return lo + np.arange(n) * (2 * math.pi / n)
    return np.linspace(lo, hi, n) if n > 1 else np.array([lo])


# ----------------------------------------------------------------------------- report
@dataclass
class Verdict:
    """One check (of one pair, or of the design): JUnit test case ``check`` in ``subject``."""

    check: str
    subject: str
    passed: bool
    value: float | None = None
    threshold: object = None
    unit: str = ""
    worst_pose_deg: float | None = None
    fail_bands: list = field(default_factory=list)
    message: str = ""
    detail: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"check": self.check, "subject": self.subject, "passed": bool(self.passed),
                "value": _jf(self.value), "threshold": self.threshold, "unit": self.unit,
                "worst_pose_deg": _jf(self.worst_pose_deg),
                "fail_bands": [[float(a), float(b)] for a, b in self.fail_bands],
                "message": self.message, **({"detail": self.detail} if self.detail else {})}


def _jf(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass
class CheckReport:
    name: str
    poses_deg: np.ndarray
    verdicts: list
    motion: object                     # MotionReport
    series: dict                       # per-pose curves for the plot
    info: dict
    timings: dict

    @property
    def passed(self) -> bool:
        return all(v.passed for v in self.verdicts)

    def failures(self) -> list:
        return [v for v in self.verdicts if not v.passed]

    def verdict(self, check: str, subject: str) -> Verdict:
        for v in self.verdicts:
            if v.check == check and v.subject == subject:
                return v
        raise KeyError((check, subject))

    def to_dict(self, *, per_pose: bool = False) -> dict:
        return {"name": self.name, "passed": self.passed, "n_poses": int(len(self.poses_deg)),
                "poses_deg": [float(x) for x in self.poses_deg] if per_pose else
                [float(self.poses_deg[0]), float(self.poses_deg[-1])],
                "failures": [f"{v.check} {v.subject}" for v in self.failures()],
                "verdicts": [v.to_dict() for v in self.verdicts],
                "info": self.info, "timings": self.timings,
                "motion": self.motion.to_dict(per_pose=per_pose)}


# ----------------------------------------------------------------------------- the checks
def _pairs(asm: Assembly):
    from .engine import Pair
    chk = asm.design.table("checks")
    out = []
    for p in asm.lay.pairs:
        out.append(Pair(a=p.a, b=p.b, kind=p.relation,
                        min_clearance=chk["min_clearance"] if p.relation == "free" else None,
                        max_interference_volume=chk["max_interference_volume"]))
    return out


def _fold_gear(asm: Assembly, theta: np.ndarray) -> np.ndarray | None:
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
    from .engine import check_motion
    T = assembly_transforms(asm, theta)
    pairs = _pairs(asm)
    poses = np.degrees(theta)
    if not dedup:
        return check_motion(list(asm.bodies.values()), T, pairs, poses_deg=poses,
                            mesh_tolerance=asm.mesh_tolerance), T
    rev = asm.revolved
    bodies, trans, new_pairs = {}, {}, []
    ang = {n: _angle(M) for n, M in T.items()}
    folded = _fold_gear(asm, theta)
    Tf = assembly_transforms(asm, folded) if folded is not None else None

    def use(name, M, tag=""):
        key = name + tag
        if key not in bodies:
            bodies[key] = asm.bodies[name] if not tag else _alias(asm.bodies[name], key)
            trans[key] = M
        return key

    for pr in pairs:
        a, b = pr.a, pr.b
        if pr.kind == "gear" and Tf is not None:
            ka, kb = use(a, Tf[a], "@fold"), use(b, Tf[b], "@fold")
        elif b in rev and a not in rev:
            ka = use(a, T[a])
            kb = use(b, T[b] @ _rz(ang[a] - ang[b]), f"@{a}")
        elif a in rev:
            kb = use(b, T[b])
            ka = use(a, T[a] @ _rz(ang[b] - ang[a]), f"@{b}")
        else:
            ka, kb = use(a, T[a]), use(b, T[b])
        new_pairs.append(replace(pr, a=ka, b=kb))
    rep = check_motion(list(bodies.values()), trans, new_pairs, poses_deg=poses,
                       mesh_tolerance=asm.mesh_tolerance)
    # report under the part names
    from .reports import MotionReport
    fixed = []
    for pr_orig, pr_rep in zip(pairs, rep.pairs):
        fixed.append(replace(pr_rep, pair=pr_orig))
    rep = MotionReport(poses_deg=rep.poses_deg, pairs=tuple(fixed), mesh_tolerance=rep.mesh_tolerance,
                       distance_uncertainty=rep.distance_uncertainty, volume_zero=rep.volume_zero,
                       distance_margin=rep.distance_margin, method="pruned+co-rotated+folded",
                       stats=rep.stats)
    return rep, T


def _pin_bores(asm: Assembly) -> dict:
    """(pin part, bored part) -> (pin diameter, bore diameter) for every pin/shaft in a hole."""
    lay = asm.lay
    out = {}
    for p in lay.pairs:
        if p.relation != "joint":
            continue
        for pin, other in ((p.a, p.b), (p.b, p.a)):
            ps, os_ = lay.parts[pin].spec, lay.parts[other].spec
            if not isinstance(ps, PinSpec) or isinstance(os_, PinSpec):
                continue
            if isinstance(os_, SpacerSpec):
                out[(pin, other)] = (ps.diameter, os_.inner_diameter)
            elif isinstance(os_, (PlateSpec, GearSpec)):
                holes = list(os_.holes)
                if isinstance(os_, GearSpec) and "bore_diameter" in os_.kwargs():
                    from ..hardware.layout import Hole
                    holes.append(Hole(0.0, 0.0, os_.kwargs()["bore_diameter"], "bore"))
                tag = p.via.split()[-1] if p.via else ""
                cand = [h for h in holes if tag and tag in h.role] or holes
                # the hole whose centre is on the pin axis at the start pose
                out[(pin, other)] = (ps.diameter, _coaxial_hole(asm, pin, other, cand))
    return out


def _coaxial_hole(asm, pin, other, holes) -> float:
    T = assembly_transforms(asm, np.array([asm.lay.start]))
    M = np.linalg.inv(T[other][0]) @ T[pin][0]
    x, y = M[0, 3], M[1, 3]
    best = min(holes, key=lambda h: math.hypot(h.x - x, h.y - y)) if holes else None
    return best.d if best is not None else math.nan


def backlash_sweep(asm: Assembly, theta: np.ndarray) -> dict | None:
    """Circumferential backlash (mm, on the planet's pitch circle) of the Cardan gear mesh at
    every pose: the planet turned about its own axis each way until it touches the ring
    (:func:`cadgen.validation.engine.rotational_backlash`), at the distinct poses folded into one
    ring tooth pitch."""
    if asm.design.kind != "cardan" or "planet" not in asm.bodies or "ring" not in asm.bodies:
        return None
    from .backlash import rotational_backlash
    lk = asm.design.linkage
    zp = lk.ring_teeth // 2
    rp = lk.module * zp / 2
    folded = _fold_gear(asm, theta)
    keys = np.round(folded / 1e-9).astype(np.int64)
    uniq, inv = np.unique(keys, return_inverse=True)
    rep_idx = np.array([np.flatnonzero(inv == k)[0] for k in range(len(uniq))])
    Tf = assembly_transforms(asm, folded[rep_idx])
    ccw = np.empty(len(uniq))
    cw = np.empty(len(uniq))
    tol = 2e-4 / rp          # 0.2 um on the pitch circle
    n_q = 0
    for k in range(len(uniq)):
        Tp = Tf["planet"][k]
        bl = rotational_backlash(asm.bodies["ring"], Tf["ring"][k], asm.bodies["planet"], Tp,
                                 axis_point=Tp[:3, 3], axis_dir=np.array([0.0, 0.0, 1.0]),
                                 max_angle_rad=math.pi / zp, tol_rad=tol)
        ccw[k], cw[k] = bl.ccw_rad, bl.cw_rad
        n_q += bl.n_collide + bl.n_distance
    alpha = math.radians(asm.design.table("gears")["pressure_angle_deg"])
    return {"ccw_mm": ccw[inv] * rp, "cw_mm": cw[inv] * rp, "total_mm": (ccw + cw)[inv] * rp,
            "pitch_radius": rp, "n_distinct": int(len(uniq)), "n_queries": int(n_q),
            # each flank may sit t off along its normal: 2 t / cos(alpha) along the pitch circle
            "uncertainty_mm": 2 * asm.mesh_tolerance / math.cos(alpha), "tol_mm": tol * rp}


# ----------------------------------------------------------------------------- tracer budget
def _fourbar_tracer(fb, theta, e):
    """Exact tracer with joint offsets e (see :func:`cadgen.kinematics.joint_play.fourbar_tracer`)."""
    from ..kinematics.joint_play import fourbar_tracer_fn
    return fourbar_tracer_fn(fb, theta)(e)


def tracer_budget(design, theta: np.ndarray | None = None, *, samples: int = 2000, seed: int = 0) -> dict:
    """The tracer's error budget over the design interval (mm).

    Every joint j may sit anywhere within its radial play ``delta_j`` (a floating pin in two
    bores: the bore minus pin diameter; the stylus in its bore: half of it). Linearised: the
    tracer displacement is ``sum_j J_j e_j`` (J_j by central differences of the exact loop);
    its worst case along a unit direction n is ``sum_j delta_j |J_j^T n|``. ``normal`` is that
    along the normal of the minimum-zone line of the path (the straightness error); the
    straightness of the real path is at most ``zone + 2 * normal_max``. Cross-checked by
    ``samples`` random clearance vectors per pose through the exact (nonlinear) loop; the
    sampled maximum must not exceed the linear bound by more than second order.
    """
    from ..design.tables import fitted
    from ..kinematics import joint_play as jp
    from ..kinematics.straightness import minimum_zone
    from ..planar import to_xy
    hw = design.table("hardware")
    bore_d, pin_d = fitted(hw, hw["pin_diameter"])
    sbore_d, shaft_d = fitted(hw, hw["shaft_diameter"])
    dp, ds = max(bore_d - pin_d, 0.0), max(sbore_d - shaft_d, 0.0)  # play; none in a press fit
    if theta is None:
        theta = np.linspace(design.motion.start, design.motion.end, 361)
    th = np.asarray(theta, float)
    mech = design.mechanism()
    path = mech.motion(th).tracer.position
    ok = np.isfinite(path)
    zone = minimum_zone(to_xy(path[ok]))
    n_vec = complex(*zone.normal)
    rng = np.random.default_rng(seed)
    if design.kind == "fourbar":
        deltas = {"A0": ds, "B0": dp, "A": dp, "B": dp, "T": dp / 2}
        tracer = jp.fourbar_tracer_fn(mech, th)
    else:
        lk = design.linkage
        g = design.table("gears")
        # carrier on its shaft (O), planet pin in carrier and planet (A), stylus in its bore (T),
        # the planet's free rotation within the gear backlash (phi, as an arc on its pitch circle)
        deltas = {"O": ds, "A": dp, "T": dp / 2, "phi": g["backlash"] / 2}
        tracer = jp.cardan_tracer_fn(th, planet_radius=lk.ring_radius / 2, tracer=complex(*lk.tracer))
    J = jp.jacobian(tracer, list(deltas))
    normal = jp.worst_case(J, deltas, n_vec)
    mag = jp.worst_case_magnitude(J, deltas)
    # sampled cross-check: random vectors on the clearance circles (the extreme set) and inside
    samp = jp.sampled_max(tracer, deltas, n_vec, samples=samples, rng=rng, shape=th.shape)
    # the linear maximiser itself, through the exact loop (the bound is attained to 2nd order)
    attained = jp.attained(tracer, J, deltas, n_vec)
    okp = np.isfinite(normal)
    i = int(np.nanargmax(np.where(okp, normal, -np.inf)))
    return {"zone_mm": zone.width, "normal_max_mm": float(np.nanmax(normal)),
            "magnitude_max_mm": float(np.nanmax(mag)), "worst_pose_deg": float(np.degrees(th[i])),
            "sampled_normal_max_mm": float(np.nanmax(samp)),
            "attained_normal_max_mm": float(np.nanmax(attained)),
            "budget_mm": zone.width + 2 * float(np.nanmax(normal)),
            "play_mm": {k: float(v) for k, v in deltas.items()},
            "interval_deg": [float(np.degrees(th[0])), float(np.degrees(th[-1]))],
            "normal": normal, "theta": th}


# ----------------------------------------------------------------------------- the driver
def check_design(design, out: str | Path = "out", *, poses: int | None = None, asm: Assembly | None = None,
                 cache: bool = True) -> CheckReport:
    """Every check of ``design`` over ``poses`` sampled crank angles (default checks.samples)."""
    from .meshes import watertight
    t0 = time.perf_counter()
    asm = assemble(design, out, cache=cache) if asm is None else asm
    chk = design.table("checks")
    theta = poses_of(design, poses)
    pdeg = np.degrees(theta)
    t1 = time.perf_counter()
    rep, T = run_motion(asm, theta)
    t2 = time.perf_counter()
    V: list[Verdict] = []
    u = rep.distance_uncertainty
    for pr in rep.pairs:
        subj = f"{pr.pair.a}|{pr.pair.b}"
        ic = pr.interference
        V.append(Verdict("interference", subj, ic.passed, ic.worst_value, ic.threshold, "mm^3",
                         ic.worst_pose_deg, list(ic.fail_bands),
                         "" if ic.passed else f"{ic.worst_value:.4g} mm^3 of overlap at "
                         f"{ic.worst_pose_deg:g} deg ({ic.n_fail} poses)",
                         {"kind": pr.pair.kind}))
        cc = pr.clearance
        if cc is not None and cc.threshold is not None:
            V.append(Verdict("clearance", subj, cc.passed, cc.worst_value, cc.threshold, "mm",
                             cc.worst_pose_deg, list(cc.fail_bands),
                             "" if cc.passed else f"{cc.worst_value:.4g} mm (+/- {u:g}) < "
                             f"{cc.threshold:g} mm at {cc.worst_pose_deg:g} deg",
                             {"kind": pr.pair.kind, "exact": cc.worst_exact}))
    # pins in bores: the fit's radial clearance (nominal) and the meshes' (measured)
    fits = _pin_bores(asm)
    for (pin, other), (dpin, dbore) in fits.items():
        nominal = (dbore - dpin) / 2
        pr = rep.pair(pin, other)
        measured = pr.min_distance
        ok = nominal > 0 and not bool(pr.contact.any())
        V.append(Verdict("radial_clearance", f"{pin}|{other}", ok, measured, 0.0, "mm",
                         float(pdeg[int(np.argmin(pr.distance))]), [],
                         "" if ok else f"hole {dbore:g} mm for a {dpin:g} mm pin: radial clearance "
                         f"{nominal:.4g} mm by the fit, {measured:.4g} mm on the meshes",
                         {"nominal_mm": nominal, "bore_mm": dbore, "pin_mm": dpin,
                          "mesh_resolved": bool(measured - u > 0)}))
    series = {"min_clearance_free": np.min([p.distance for p in rep.pairs if p.pair.kind == "free"]
                                           or [np.full(len(theta), np.inf)], axis=0)}
    info: dict = {"mesh_tolerance_mm": asm.mesh_tolerance, "distance_uncertainty_mm": u,
                  "volume_zero_mm3": rep.volume_zero,
                  "mesh_note": ("meshes are within checks.mesh_linear of the true surfaces; a "
                                "distance read on two meshes is good to +/- 2 x that. Clearance "
                                "passes only if distance - uncertainty >= min_clearance; volumes "
                                "below mesh_linear^3 are zero; backlash passes only if "
                                "backlash - 2 t / cos(alpha) >= min_backlash.")}
    # gear mesh
    bl = backlash_sweep(asm, theta)
    if bl is not None:
        tot = bl["total_mm"]
        i = int(np.argmin(tot))
        lo, hi = chk["min_backlash"], chk["max_backlash"]
        ub = bl["uncertainty_mm"]
        fail = (tot - ub < lo) | (tot + ub > hi) | ~np.isfinite(tot)
        from .reports import bands
        V.append(Verdict("backlash", "ring|planet", not fail.any(), float(tot[i]), [lo, hi], "mm",
                         float(pdeg[i]), list(bands(fail, pdeg)),
                         "" if not fail.any() else
                         f"{tot[i]:.4g} mm (+/- {ub:.3g}) outside [{lo:g}, {hi:g}] mm at {pdeg[i]:g} deg",
                         {"max_mm": _jf(np.max(tot)), "n_distinct_poses": bl["n_distinct"],
                          "uncertainty_mm": ub, "designed_mm": design.table("gears")["backlash"]}))
        series["backlash_mm"] = tot
        info["backlash"] = {k: v for k, v in bl.items() if not isinstance(v, np.ndarray)}
    # tracer pin centre vs kinematics
    mech = design.mechanism()
    mo = mech.motion(theta)
    kin = mo.tracer.position
    tp = [n for n, p in asm.lay.parts.items() if p.role == "tracer_pin"]
    if tp:
        Tt = T[tp[0]]
        placed = Tt[:, 0, 3] + 1j * Tt[:, 1, 3]
        # and the tracer hole of the part carrying it, placed by that part's transform
        carrier = next(n for n, p in asm.lay.parts.items()
                       if isinstance(p.spec, PlateSpec) and any(h.role == "tracer" for h in p.spec.holes))
        hole = next(h for h in asm.lay.parts[carrier].spec.holes if h.role == "tracer")
        Tc = T[carrier]
        hx = Tc[:, 0, 0] * hole.x + Tc[:, 0, 1] * hole.y + Tc[:, 0, 3]
        hy = Tc[:, 1, 0] * hole.x + Tc[:, 1, 1] * hole.y + Tc[:, 1, 3]
        err = np.maximum(np.abs(placed - kin), np.abs(hx + 1j * hy - kin))
        err = np.where(np.isfinite(err), err, np.inf)
        tol = 1e-6 * max(1.0, float(np.nanmax(np.abs(kin))))
        i = int(np.argmax(err))
        fail = err > tol
        from .reports import bands
        V.append(Verdict("tracer_path", tp[0], not fail.any(), float(err[i]), tol, "mm",
                         float(pdeg[i]), list(bands(fail, pdeg)),
                         "" if not fail.any() else f"the tracer pin is {err[i]:.3g} mm off the "
                         f"kinematic path at {pdeg[i]:g} deg"))
    # transmission angle
    if design.kind == "fourbar":
        mu = np.degrees(mo.transmission_angle)
        lo, hi = chk["transmission_angle"]
        bad = ~np.isfinite(mu) | (mu < lo) | (mu > hi)
        from .reports import bands
        i = int(np.nanargmin(np.minimum(mu - lo, hi - mu))) if np.isfinite(mu).any() else 0
        V.append(Verdict("transmission_angle", "linkage", not bad.any(), float(mu[i]), [lo, hi],
                         "deg", float(pdeg[i]), list(bands(bad, pdeg)),
                         "" if not bad.any() else f"transmission angle {mu[i]:.4g} deg outside "
                         f"[{lo:g}, {hi:g}] deg (or not assembled) at {pdeg[i]:g} deg",
                         {"min_deg": _jf(np.nanmin(mu)), "max_deg": _jf(np.nanmax(mu))}))
        series["transmission_angle_deg"] = mu
    # watertight meshes (one verdict per part)
    for name, ok in watertight([asm.bodies[n] for n in asm.lay.parts]).items():
        V.append(Verdict("watertight", name, ok, None, None, "", None, [],
                         "" if ok else "mesh is not a closed 2-manifold"))
    # tracer error budget
    tb = tracer_budget(design)
    tol = chk["tracer_tolerance"]
    info["tracer_budget"] = {k: v for k, v in tb.items() if not isinstance(v, np.ndarray)}
    consistent = tb["sampled_normal_max_mm"] <= tb["normal_max_mm"] * (1 + 1e-3) + 1e-9
    V.append(Verdict("tracer_budget_model", "tracer", consistent, tb["sampled_normal_max_mm"],
                     tb["normal_max_mm"], "mm", tb["worst_pose_deg"], [],
                     "" if consistent else "sampled clearance vectors exceed the linear bound"))
    if tol > 0:
        ok = tb["budget_mm"] <= tol
        V.append(Verdict("tracer_tolerance", "tracer", ok, tb["budget_mm"], tol, "mm",
                         tb["worst_pose_deg"], [],
                         "" if ok else f"straightness {tb['zone_mm']:.4g} + 2 x {tb['normal_max_mm']:.4g} "
                         f"mm of joint play = {tb['budget_mm']:.4g} mm > {tol:g} mm"))
    t3 = time.perf_counter()
    timings = {**asm.timings, "motion_s": t2 - t1, "checks_s": t3 - t2, "total_s": t3 - t0}
    info["stats"] = {k: float(v) for k, v in rep.stats.items()}
    return CheckReport(name=design.name, poses_deg=pdeg, verdicts=V, motion=rep, series=series,
                       info=info, timings=timings)


# ----------------------------------------------------------------------------- outputs
def write_json(report: CheckReport, path: Path) -> None:
    from ..fileio import atomic_write
    atomic_write(Path(path), json.dumps(report.to_dict(), indent=1, allow_nan=False))


def write_svg(report: CheckReport, path: Path) -> None:
    """Least free clearance (and backlash) against crank angle (matplotlib, Agg)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    s = report.series
    rows = 2 if "backlash_mm" in s or "transmission_angle_deg" in s else 1
    fig = Figure(figsize=(8, 3 * rows))
    ax = fig.add_subplot(rows, 1, 1)
    x = report.poses_deg
    ax.plot(x, s["min_clearance_free"], lw=1, label="least clearance, free pairs")
    thr = next((v.threshold for v in report.verdicts if v.check == "clearance"), None)
    if thr is not None:
        ax.axhline(thr, color="r", lw=0.8, ls="--", label="checks.min_clearance")
    ax.set_xlabel("crank angle (deg)")
    ax.set_ylabel("mm")
    ax.legend(fontsize=8)
    ax.set_title(f"{report.name}: {'PASS' if report.passed else 'FAIL'}")
    if rows == 2:
        ax2 = fig.add_subplot(2, 1, 2)
        if "backlash_mm" in s:
            ax2.plot(x, s["backlash_mm"], lw=1, label="circumferential backlash (mm)")
            v = report.verdict("backlash", "ring|planet")
            for lim in v.threshold:
                ax2.axhline(lim, color="r", lw=0.8, ls="--")
            ax2.set_ylabel("mm")
        else:
            ax2.plot(x, s["transmission_angle_deg"], lw=1, label="transmission angle (deg)")
            ax2.set_ylabel("deg")
        ax2.set_xlabel("crank angle (deg)")
        ax2.legend(fontsize=8)
    fig.tight_layout()
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    from ..fileio import atomic_write
    atomic_write(Path(path), buf.getvalue())


def write_junit(reports: list, path: Path) -> None:
    """JUnit XML: one testsuite per design, one testcase per check per pair."""
    from xml.sax.saxutils import escape, quoteattr
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<testsuites>"]
    for r in reports:
        nf = len(r.failures())
        lines.append(f'<testsuite name={quoteattr("cadgen check " + r.name)} '
                     f'tests="{len(r.verdicts)}" failures="{nf}" errors="0" '
                     f'time="{r.timings.get("total_s", 0.0):.3f}">')
        for v in r.verdicts:
            name = quoteattr(f"{v.check} {v.subject}")
            cls = quoteattr(f"{r.name}.{v.check}")
            if v.passed:
                lines.append(f"<testcase classname={cls} name={name}/>")
            else:
                msg = v.message or "failed"
                body = json.dumps(v.to_dict(), allow_nan=False)
                lines.append(f"<testcase classname={cls} name={name}><failure message={quoteattr(msg)}>"
                             f"{escape(body)}</failure></testcase>")
        lines.append("</testsuite>")
    lines.append("</testsuites>")
    from ..fileio import atomic_write
    atomic_write(Path(path), "\n".join(lines) + "\n")

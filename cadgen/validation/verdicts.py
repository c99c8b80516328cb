"""The verdicts of ``cadgen check``: :class:`Verdict` (one check of one pair, or of the design),
:class:`CheckReport` (all of them, with the motion report, the per-pose curves and notes), and
one small function per kind of verdict, each from numbers already measured:

interference and clearance of every pair (:func:`pair_verdicts`), pins in their bores
(:func:`pin_fit_verdicts`), the gear backlash (:func:`backlash_verdicts`), the tracer pin on the
kinematic path (:func:`tracer_path_verdicts`), the transmission angle
(:func:`transmission_verdicts`), watertight meshes (:func:`watertight_verdicts`) and the tracer's
error budget (:func:`budget_verdicts`). See docs/check.md.

Knows layouts and part specs (to find the tracer pin and its hole), the engine's reports and the
design tables' numbers handed to it. May import hardware, the ground floor and the modules of
:mod:`cadgen.validation`. Units: mm, mm^3, deg.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..hardware.layout import PlateSpec
from .assembly import Assembly, pin_bores
from .meshes import watertight
from .reports import MotionReport, bands, json_float

__all__ = ["Verdict", "CheckReport", "pair_verdicts", "pin_fit_verdicts", "backlash_verdicts",
           "tracer_path_verdicts", "transmission_verdicts", "watertight_verdicts", "budget_verdicts",
           "fit_verdicts",
           "least_free_clearance", "mesh_info", "scalars"]


# ----------------------------------------------------------------------------- report
@dataclass(frozen=True)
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
                "value": json_float(self.value), "threshold": self.threshold, "unit": self.unit,
                "worst_pose_deg": json_float(self.worst_pose_deg),
                "fail_bands": [[float(a), float(b)] for a, b in self.fail_bands],
                "message": self.message, **({"detail": self.detail} if self.detail else {})}


@dataclass(frozen=True)
class CheckReport:
    """Every verdict of one design over the sampled poses (deg), with the engine's
    :class:`~cadgen.validation.reports.MotionReport`, per-pose curves for the plot (``series``),
    notes (``info``) and timings (s)."""

    name: str
    poses_deg: np.ndarray
    verdicts: list
    motion: MotionReport
    series: dict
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


def scalars(d: dict) -> dict:
    """The entries of a result dict that are not arrays (for ``CheckReport.info``)."""
    return {k: v for k, v in d.items() if not isinstance(v, np.ndarray)}


def mesh_info(asm: Assembly, rep: MotionReport) -> dict:
    """The notes on mesh tolerance and uncertainty that open ``CheckReport.info``."""
    return {"mesh_tolerance_mm": asm.mesh_tolerance, "distance_uncertainty_mm": rep.distance_uncertainty,
            "volume_zero_mm3": rep.volume_zero,
            "mesh_note": ("meshes are within checks.mesh_linear of the true surfaces; a "
                          "distance read on two meshes is good to +/- 2 x that. Clearance "
                          "passes only if distance - uncertainty >= min_clearance; volumes "
                          "below mesh_linear^3 are zero; backlash passes only if "
                          "backlash - 2 t / cos(alpha) >= min_backlash.")}


def least_free_clearance(rep: MotionReport) -> np.ndarray:
    """Least measured distance (mm) over the free pairs at every pose (inf when there is none)."""
    if rep.least_free_distance is not None:
        return np.asarray(rep.least_free_distance)
    return np.min([p.distance for p in rep.pairs if p.pair.kind == "free"]
                  or [np.full(len(rep.poses_deg), np.inf)], axis=0)


# ----------------------------------------------------------------------------- the verdicts
def pair_verdicts(rep: MotionReport) -> list[Verdict]:
    """Interference of every pair, and clearance where a threshold applies."""
    V = []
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
                             {"kind": pr.pair.kind, "measured_min_mm": pr.min_distance,
                              "measured_min_pose_deg": pr.measured_min_deg}))
        bc = pr.between
        if bc is not None:
            cert = pr.certificate
            if bc.passed:
                msg = ""
            elif cert.found is not None:
                what = "contact" if bc.threshold <= 0 else "clearance"
                msg = (f"{what} between the sampled poses: {cert.found[1]:.4g} mm at "
                       f"{bc.worst_pose_deg:.6g} deg (threshold {bc.threshold:g} mm)")
            else:
                msg = (f"not certified between the poses in {len(cert.uncertified)} interval(s) "
                       f"(subdivision limit)")
            V.append(Verdict("between_poses", subj, bc.passed, bc.worst_value, bc.threshold, "mm",
                             bc.worst_pose_deg, [], msg,
                             {"kind": pr.pair.kind, **cert.to_dict()}))
    return V


def pin_fit_verdicts(asm: Assembly, rep: MotionReport, pdeg: np.ndarray) -> list[Verdict]:
    """Pins in bores: the fit's radial clearance (nominal) and the meshes' (measured)."""
    V = []
    u = rep.distance_uncertainty
    for (pin, other), (dpin, dbore) in pin_bores(asm).items():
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
    return V


def backlash_verdicts(inv: dict, bl: dict | None, limits: tuple[float, float], poses_deg: np.ndarray,
                      *, designed_mm: float) -> list[Verdict]:
    """The gear backlash from the involute geometry (``inv``:
    :func:`cadgen.analysis.gearing.backlash_range`): its least value over the carrier's
    centre-distance tolerance within ``limits`` = (min, max) mm, its largest below the max, both
    flanks clear (a phase error takes one flank's gap), the contact ratio at least 1. Then the
    mesh measurement (``bl``: :func:`cadgen.validation.motion.backlash_sweep`) as a cross-check:
    at every pose it must agree with the involute backlash at the nominal centre distance
    within its uncertainty (``2 t / cos(alpha)``, t = checks.mesh_linear), and the meshes must
    not touch where the involute says the flanks clear."""
    lo, hi = limits
    least, most = inv["min_mm"], inv["max_mm"]
    flank = inv["least_flank_mm"]
    cr = inv["contact_ratio_min"]
    ok = least >= lo and most <= hi and flank > 0 and cr >= 1.0
    why = []
    if flank <= 0:
        why.append(f"one flank's gap is {flank:.4g} mm (planet phase error "
                   f"{inv['phase_error_mm']:.4g} mm): the teeth interfere")
    if least < lo:
        why.append(f"{least:.4g} mm at the centre distance - {inv['center_distance_tol_mm']:g} mm "
                   f"< checks.min_backlash {lo:g} mm")
    if most > hi:
        why.append(f"{most:.4g} mm at the centre distance + {inv['center_distance_tol_mm']:g} mm "
                   f"> checks.max_backlash {hi:g} mm")
    if cr < 1.0:
        why.append(f"contact ratio {cr:.3g} < 1: the involute backlash is not constant")
    # the involute backlash is the same at every carrier angle: a failure holds over the motion
    band = [(float(poses_deg[0]), float(poses_deg[-1]))] if not ok else []
    V = [Verdict("backlash", "ring|planet", ok, float(least), [lo, hi], "mm", float(poses_deg[0]),
                 band, "; ".join(why),
                 {"method": "involute geometry", "nominal_mm": inv["nominal_mm"], "max_mm": most,
                  "least_flank_mm": flank, "phase_error_mm": inv["phase_error_mm"],
                  "contact_ratio_min": cr, "center_distance_tol_mm": inv["center_distance_tol_mm"],
                  "designed_mm": designed_mm})]
    if bl is None:
        return V
    tot = bl["total_mm"]
    ub = bl["uncertainty_mm"]
    nominal = inv["nominal_mm"]
    pdeg = np.degrees(bl["theta_rad"])       # the poses measured on the meshes
    if flank > 0:
        off = ~np.isfinite(tot) | (np.abs(tot - nominal) > ub + bl["tol_mm"])
    else:  # the involute says the teeth interfere: the meshes must not show a free mesh
        off = np.isfinite(tot) & (tot - ub > 0)
    i = int(np.argmax(np.where(np.isfinite(tot), np.abs(tot - nominal), np.inf)))
    V.append(Verdict("backlash_mesh", "ring|planet", not off.any(), json_float(tot[i]),
                     [nominal - ub, nominal + ub], "mm", float(pdeg[i]), list(bands(off, pdeg)),
                     "" if not off.any() else
                     f"measured on the meshes {_fmt(tot[i])} mm at {pdeg[i]:g} deg, the involute "
                     f"geometry gives {nominal:.4g} mm (+/- {ub:.3g} mm for the meshes)",
                     {"min_mm": json_float(np.min(tot)), "max_mm": json_float(np.max(tot)),
                      "n_distinct_poses": bl["n_distinct"], "uncertainty_mm": ub,
                      "involute_mm": nominal}))
    return V


def _fmt(x) -> str:
    return f"{x:.4g}" if np.isfinite(x) else "none (teeth touch)"


def tracer_path_verdicts(lay, T: dict, kin: np.ndarray, pdeg: np.ndarray) -> list[Verdict]:
    """The tracer pin's centre, and the tracer hole of the part carrying it (placed by that
    part's transform), on the kinematic tracer path ``kin`` (complex, mm) at every pose."""
    tp = [n for n, p in lay.parts.items() if p.role == "tracer_pin"]
    if not tp:
        return []
    Tt = T[tp[0]]
    placed = Tt[:, 0, 3] + 1j * Tt[:, 1, 3]
    carrier = next(n for n, p in lay.parts.items()
                   if isinstance(p.spec, PlateSpec) and any(h.role == "tracer" for h in p.spec.holes))
    hole = next(h for h in lay.parts[carrier].spec.holes if h.role == "tracer")
    Tc = T[carrier]
    hx = Tc[:, 0, 0] * hole.x + Tc[:, 0, 1] * hole.y + Tc[:, 0, 3]
    hy = Tc[:, 1, 0] * hole.x + Tc[:, 1, 1] * hole.y + Tc[:, 1, 3]
    err = np.maximum(np.abs(placed - kin), np.abs(hx + 1j * hy - kin))
    err = np.where(np.isfinite(err), err, np.inf)
    tol = 1e-6 * max(1.0, float(np.nanmax(np.abs(kin))))
    i = int(np.argmax(err))
    fail = err > tol
    return [Verdict("tracer_path", tp[0], not fail.any(), float(err[i]), tol, "mm",
                    float(pdeg[i]), list(bands(fail, pdeg)),
                    "" if not fail.any() else f"the tracer pin is {err[i]:.3g} mm off the "
                    f"kinematic path at {pdeg[i]:g} deg")]


def transmission_verdicts(mu: np.ndarray, limits: tuple[float, float], pdeg: np.ndarray) -> list[Verdict]:
    """The transmission angle ``mu`` (deg, nan where not assembled) within ``limits`` (deg)."""
    lo, hi = limits
    bad = ~np.isfinite(mu) | (mu < lo) | (mu > hi)
    i = int(np.nanargmin(np.minimum(mu - lo, hi - mu))) if np.isfinite(mu).any() else 0
    return [Verdict("transmission_angle", "linkage", not bad.any(), float(mu[i]), [lo, hi],
                    "deg", float(pdeg[i]), list(bands(bad, pdeg)),
                    "" if not bad.any() else f"transmission angle {mu[i]:.4g} deg outside "
                    f"[{lo:g}, {hi:g}] deg (or not assembled) at {pdeg[i]:g} deg",
                    {"min_deg": json_float(np.nanmin(mu)), "max_deg": json_float(np.nanmax(mu))})]


def watertight_verdicts(asm: Assembly) -> list[Verdict]:
    """One verdict per part: its mesh is a closed 2-manifold."""
    return [Verdict("watertight", name, ok, None, None, "", None, [],
                    "" if ok else "mesh is not a closed 2-manifold")
            for name, ok in watertight([asm.bodies[n] for n in asm.lay.parts]).items()]


def budget_verdicts(tb: dict, tolerance: float, basis: str = "worst_case") -> list[Verdict]:
    """The tracer error budget (:func:`cadgen.analysis.budget.tracer_budget`): the sampled
    cross-check within the linear bound, and (when ``tolerance`` > 0 mm) the budget at
    ``basis`` (checks.tolerance_basis) within it; the worst case is reported either way."""
    from ..analysis.budget import budget_value
    consistent = tb["sampled_normal_max_mm"] <= tb["normal_max_mm"] * (1 + 1e-3) + 1e-9
    V = [Verdict("tracer_budget_model", "tracer", consistent, tb["sampled_normal_max_mm"],
                 tb["normal_max_mm"], "mm", tb["worst_pose_deg"], [],
                 "" if consistent else "sampled clearance vectors exceed the linear bound")]
    if tolerance > 0:
        val = budget_value(tb, basis)
        ok = val <= tolerance
        st = tb["statistical"]
        detail = {"basis": basis, "worst_case_mm": tb["worst_case_mm"], "rss_mm": tb["rss_mm"],
                  "three_sigma_mm": st["three_sigma_mm"], "mean_mm": st["mean_mm"],
                  "mc_max_mm": st["max_mm"]}
        if basis == "worst_case":
            msg = (f"straightness {tb['zone_mm']:.4g} + 2 x {tb['normal_max_mm']:.4g} mm of joint "
                   f"play (least material) = {val:.4g} mm > {tolerance:g} mm")
        else:
            msg = (f"statistical tracer deviation (mean + 3 sigma of {st['samples']} Monte Carlo "
                   f"samples) {val:.4g} mm > {tolerance:g} mm (worst case {tb['worst_case_mm']:.4g} mm)")
        V.append(Verdict("tracer_tolerance", "tracer", ok, val, tolerance, "mm",
                         tb["worst_pose_deg"], [], "" if ok else msg, detail))
    return V


def fit_verdicts(itfs) -> list[Verdict]:
    """Every fitted interface (:func:`cadgen.design.joints.interfaces`) at maximum material: a
    member that turns on its pin must clear it with the largest pin in the smallest bore (a
    transition or press fit there fails, naming the joint and member); a fixed one may be
    pressed. The clearance at least material (what drives the play) is reported beside it."""
    V = []
    for itf in itfs:
        ok = itf.role != "turning" or itf.min_clearance >= 0
        V.append(Verdict("fit", f"{itf.joint}|{itf.member}", ok, itf.min_clearance, 0.0, "mm",
                         None, [],
                         "" if ok else f"joint {itf.joint}: the {itf.member} turns on a "
                         f"{itf.fit} fit that interferes by {-itf.min_clearance:.4g} mm at maximum "
                         f"material (largest pin in the smallest bore)",
                         {"role": itf.role, "fit": itf.fit, "nominal_mm": itf.nominal,
                          "max_material_clearance_mm": itf.min_clearance,
                          "least_material_clearance_mm": itf.max_clearance}))
    return V

"""The loads of a design over its cycle, its strength ratings and the verdicts against
``checks.min_safety``: :func:`analyze_loads` and :class:`LoadsResult` (what ``cadgen loads``
prints and ``cadgen check`` rates).

Knows which poses a design's loads are taken over (a full turn when the crank turns fully,
else the design interval), the summaries (joint force peaks, torque, power, shaking, flywheel,
Cardan tooth forces) and the verdict text (part, crank angle, value). Imports numpy and the
modules of this stage.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .inertia import body_masses, part_masses
from .kinetostatics import Kinetostatics, cycle_summary, kinetostatics
from .materials import material
from .strength import Rating, ratings

DEFAULT_POSES = 720


def poses(design, n: int | None = None) -> tuple[np.ndarray, bool]:
    """Crank angles (rad) the loads are taken over and whether they span a full turn."""
    n = n or DEFAULT_POSES
    full = design.kind == "cardan" or bool(
        design.mechanism().motion(np.linspace(0, 2 * math.pi, 721)).ok.all())
    if full:
        return np.linspace(0.0, 2 * math.pi, n, endpoint=False), True
    return np.linspace(design.motion.start, design.motion.end, n), False


def _f(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """A strength verdict: element and mode, its least safety (static or fatigue), where."""

    subject: str
    part: str
    kind: str            # "static" or "fatigue"
    safety: float
    required: float
    at_deg: float
    value: float
    unit: str
    passed: bool
    message: str

    def to_dict(self) -> dict:
        return {"subject": self.subject, "part": self.part, "kind": self.kind,
                "safety": _f(self.safety), "required": self.required, "at_deg": _f(self.at_deg),
                "value": _f(self.value), "unit": self.unit, "passed": self.passed,
                "message": self.message}


def verdicts(rs: list[Rating], required: float) -> list[Verdict]:
    """One verdict per rating and kind (static, fatigue) that is rated."""
    out = []
    for r in rs:
        for kind, s in (("static", r.static_safety), ("fatigue", r.fatigue_safety)):
            if s is None:
                continue
            ok = s >= required
            msg = (f"{r.element} {r.mode} ({r.part}): {kind} safety {s:.3g} "
                   f"{'>=' if ok else '<'} {required:g} at crank {r.at_deg:.1f} deg "
                   f"({r.value:.4g} {r.unit}" + (f", limit {r.limit:.4g}" if r.limit is not None else "") + ")"
                   + (f"; {r.note}" if r.note and not ok else ""))
            out.append(Verdict(subject=f"{r.element} {r.mode}", part=r.part, kind=kind, safety=s,
                               required=required, at_deg=r.at_deg, value=r.value, unit=r.unit,
                               passed=bool(ok), message=msg))
    return out


@dataclass(frozen=True, kw_only=True)
class LoadsResult:
    name: str
    kind: str
    speed_rpm: float
    full_turn: bool
    mass_source: dict
    bodies: dict
    ks: Kinetostatics
    cycle: dict
    ratings: list
    required: float
    notes: list = field(default_factory=list)

    @property
    def verdicts(self) -> list[Verdict]:
        return verdicts(self.ratings, self.required)

    def least(self, rated_drive_only: bool = False) -> tuple[float, Rating | None]:
        """(least safety over every rating, the rating that governs); ``rated_drive_only``
        leaves out a drive connection without a rated capacity (a plain shaft, rated 0)."""
        best, gov = math.inf, None
        for r in self.ratings:
            if rated_drive_only and r.element == "drive connection" and not r.limit:
                continue
            if r.least < best:
                best, gov = r.least, r
        return best, gov

    def joint_peaks(self) -> dict:
        th = np.degrees(self.ks.theta)
        out = {}
        for j, F in self.ks.joints.items():
            a = np.abs(F)
            k = int(np.nanargmax(a))
            out[j] = {"max_N": float(a[k]), "at_deg": float(th[k] % 360), "mean_N": float(np.nanmean(a))}
        return out

    def to_dict(self, series: bool = True) -> dict:
        ks = self.ks
        least, gov = self.least()
        d = {"name": self.name, "kind": self.kind, "crank_speed_rpm": self.speed_rpm,
             "full_turn": self.full_turn, "poses": int(ks.theta.shape[0]),
             "mass_source": self.mass_source,
             "bodies": {k: v.to_dict() for k, v in self.bodies.items()},
             "joints": self.joint_peaks(), "cycle": {k: _f(v) for k, v in self.cycle.items()},
             "shaking": {"force_max_N": _f(np.nanmax(np.abs(ks.shaking_force))),
                         "moment_max_Nm": _f(np.nanmax(np.abs(ks.shaking_moment)))},
             "ratings": [r.to_dict() for r in self.ratings],
             "least_safety": _f(least), "governs": None if gov is None else f"{gov.element} {gov.mode}",
             "min_safety": self.required,
             "verdicts": [v.to_dict() for v in self.verdicts] if self.required > 0 else [],
             "notes": list(self.notes)}
        if self.kind == "cardan":
            Ft = ks.extra["tooth_tangential"]
            d["tooth"] = {"tangential_max_N": _f(np.max(np.abs(Ft))),
                          "radial_max_N": _f(np.max(ks.extra["tooth_radial"])),
                          "flank_reversals_deg": [float(x) for x in np.degrees(ks.extra["flank_reversals"])]}
        if series:
            d["series"] = {"crank_deg": np.degrees(ks.theta).round(9).tolist(),
                           "torque_Nm": [_f(x) for x in ks.torque],
                           "joints_N": {j: [[_f(z.real), _f(z.imag)] for z in F] for j, F in ks.joints.items()}}
        return d


def analyze_loads(design, props: dict | None = None, *, samples: int | None = None,
                  min_safety: float | None = None) -> LoadsResult:
    """Loads, strength and verdicts of ``design`` over its cycle; ``props``: the built parts'
    recorded properties by part name (else the CAD-free estimate)."""
    material(design.hardware.material, "hardware.material")
    material(design.hardware.pin_material, "hardware.pin_material")
    th, full = poses(design, samples)
    missing: list = []
    pm = part_masses(design, props, missing)
    bodies = body_masses(design, props)
    ks = kinetostatics(design, th, bodies)
    src = {n: p.source for n, p in pm.items()}
    notes = []
    if missing:
        notes.append("left out of the masses (no CAD-free estimate; build the design to include "
                     "them): " + ", ".join(missing))
    if design.load.gravity != "off" and design.load.gravity[2] != 0:
        notes.append("gravity along z loads the pins axially only: not in the in-plane reactions")
    mat = material(design.hardware.material, "hardware.material")
    if mat.kind != "steel" and design.load.duty_cycles > mat.fatigue_cycles:
        notes.append(f"duty {design.load.duty_cycles:.3g} cycles exceeds the {mat.fatigue_cycles:.3g} "
                     f"cycles of {mat.name}'s fatigue strength (no endurance limit): fatigue safety "
                     "is optimistic")
    if design.kind == "cardan" and len(ks.extra["flank_reversals"]):
        notes.append("the tooth load reverses at crank " + ", ".join(
            f"{x:.1f}" for x in np.degrees(ks.extra["flank_reversals"])) + " deg: the backlash is crossed there")
    return LoadsResult(name=design.name, kind=design.kind, speed_rpm=design.load.crank_speed_rpm,
                       full_turn=full, mass_source=src, bodies=bodies, ks=ks,
                       cycle=cycle_summary(ks, design.load.flywheel_coefficient, full),
                       ratings=ratings(design, ks),
                       required=design.checks.min_safety if min_safety is None else min_safety,
                       notes=notes)

"""Assembled-motion validation of a design (``cadgen check``): :func:`check_design`, the driver.

It assembles the built parts (:mod:`cadgen.validation.assembly`), moves them through the
engine with the exact speed-ups of :mod:`cadgen.validation.motion`, and collects the verdicts of
:mod:`cadgen.validation.verdicts` into a :class:`~cadgen.validation.verdicts.CheckReport`:
interference and clearance of every pair at every pose, with measured least distances and a
certificate between the poses; the radial clearance of every pin in its bore (the fit, and the
meshes); every fitted interface at maximum material; the gear mesh of the Cardan pair
(interference, the involute backlash over the centre-distance tolerance, cross-checked on the
meshes); the tracer-pin centre against the kinematic path; the transmission angle; watertight
meshes; the tracer's error budget (:mod:`cadgen.analysis.budget`, worst case and statistical)
against ``checks.tracer_tolerance`` at ``checks.tolerance_basis``. See docs/check.md.

Knows designs (their [checks] and [gears] tables and mechanism). May import the modules of
:mod:`cadgen.validation` (and through them export, hardware, design, kinematics). Units: mm,
mm^3, degrees in files and reports, radians inside.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..analysis.budget import tracer_budget
from ..analysis.gearing import backlash_range
from ..design.joints import interfaces
from .assembly import Assembly, assemble, assembly_transforms, poses_of
from .elements import drive_verdicts
from .motion import backlash_sweep, run_motion
from .parallel import run_beside
from .strength import strength_verdicts
from .verdicts import (CheckReport, backlash_verdicts, budget_verdicts, fit_verdicts, least_free_clearance,
                       mesh_info, pair_verdicts, pin_fit_verdicts, scalars, tracer_path_verdicts,
                       transmission_verdicts, watertight_verdicts)

__all__ = ["check_design"]


def check_design(design, out: str | Path = "out", *, poses: int | None = None, asm: Assembly | None = None,
                 cache: bool = True, progress=None) -> CheckReport:
    """Every check of ``design`` over ``poses`` sampled crank angles (default checks.samples).
    ``progress(stage, done, total)``: told of the stages ("meshes", "motion" with its poses,
    "verdicts")."""
    report = progress or (lambda *a: None)
    t0 = time.perf_counter()
    report("meshes", 0, 0)
    asm = assemble(design, out, cache=cache) if asm is None else asm
    chk = design.checks
    theta = poses_of(design, poses)
    pdeg = np.degrees(theta)
    t1 = time.perf_counter()
    # the checks that do not need the motion sweep run beside it (a forked process: parallel.py)
    # while this process runs the sweep, whose pairs fork their own shares
    report("motion", 0, len(theta))
    results = run_beside(lambda: _side_checks(design, asm, theta, out), lambda: run_motion(asm, theta))
    side, (rep, T) = results
    report("motion", len(theta), len(theta))
    t2 = time.perf_counter()
    report("verdicts", 0, 0)
    V = pair_verdicts(rep) + pin_fit_verdicts(asm, rep, pdeg) + side["V"]
    series = {"min_clearance_free": least_free_clearance(rep), **side["series"]}
    info = mesh_info(asm, rep)
    info.update(side["info"])
    t3 = time.perf_counter()
    timings = {**asm.timings, "motion_s": t2 - t1, "checks_s": t3 - t2, "total_s": t3 - t0}
    info["stats"] = {k: float(v) for k, v in rep.stats.items()}
    return CheckReport(name=design.name, poses_deg=pdeg, verdicts=V, motion=rep, series=series,
                       info=info, timings=timings)


def _side_checks(design, asm: Assembly, theta: np.ndarray, out) -> dict:
    """Every check that needs no motion sweep: fits, backlash (involute and measured on the
    meshes), tracer path, transmission angle, watertight meshes, plate, drive, tracer budget,
    strength: their verdicts ``V`` (in the report's order, after the pair verdicts), ``info``
    and ``series``."""
    chk = design.checks
    pdeg = np.degrees(theta)
    info, series = {}, {}
    V = fit_verdicts(interfaces(design))
    if design.kind == "cardan":
        inv = backlash_range(design)
        bl = backlash_sweep(asm, theta)
        V += backlash_verdicts(inv, bl, (chk.min_backlash, chk.max_backlash), pdeg,
                               designed_mm=design.gears.backlash)
        info["backlash"] = {"involute": inv, **({"mesh": scalars(bl)} if bl is not None else {})}
        # the involute backlash is the same at every carrier angle (contact ratio >= 1)
        series["backlash_mm"] = np.full(len(pdeg), inv["nominal_mm"])
    mo = design.mechanism().motion(theta)
    V += tracer_path_verdicts(asm.lay, assembly_transforms(asm, theta), mo.tracer.position, pdeg)
    if design.kind == "fourbar":
        mu = np.degrees(mo.transmission_angle)
        V += transmission_verdicts(mu, chk.transmission_angle, pdeg)
        series["transmission_angle_deg"] = mu
    V += watertight_verdicts(asm)
    from .plate import PLATE_POSES, plate_verdicts
    th_p = theta if len(theta) >= PLATE_POSES else poses_of(design, PLATE_POSES)
    V += plate_verdicts(design, asm.meshes, assembly_transforms(asm, th_p), np.degrees(th_p))
    V += drive_verdicts(design, asm.lay)
    tb = tracer_budget(design)
    info["tracer_budget"] = scalars(tb)
    V += budget_verdicts(tb, chk.tracer_tolerance, chk.tolerance_basis)
    sv, sinfo = strength_verdicts(design, out)          # checks.min_safety > 0 only
    V += sv
    if sinfo:
        info["strength"] = sinfo
    return {"V": V, "info": info, "series": series}

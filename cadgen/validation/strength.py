"""The strength verdicts of ``cadgen check``: a small hook into :mod:`cadgen.loads`.

Knows how a loads verdict becomes a check verdict (check "strength", subject the element and
mode, value the least safety, threshold ``checks.min_safety``, the crank angle of the peak).
Masses come from the parts this check has built (their recorded OCCT properties). Imports
:mod:`cadgen.loads`, :mod:`cadgen.export.part_props` and :mod:`cadgen.validation.verdicts`.
"""
from __future__ import annotations

from pathlib import Path

from .verdicts import Verdict


def strength_verdicts(design, out: str | Path) -> tuple[list[Verdict], dict]:
    """(verdicts, info) for ``checks.min_safety`` > 0, else ([], {})."""
    req = design.checks.min_safety
    if req <= 0:
        return [], {}
    from ..export.part_props import cached_props
    from ..loads import analyze_loads
    res = analyze_loads(design, cached_props(design, out))
    V = [Verdict(check="strength", subject=f"{v.subject} ({v.part}, {v.kind})", passed=v.passed,
                 value=float(v.safety), threshold=req, unit="", worst_pose_deg=v.at_deg,
                 message=v.message) for v in res.verdicts]
    least, gov = res.least()
    info = {"least_safety": float(least), "governs": None if gov is None else f"{gov.element} {gov.mode}",
            "torque_peak_Nm": res.cycle["torque_peak_Nm"], "speed_rpm": res.speed_rpm}
    return V, info

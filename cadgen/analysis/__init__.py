"""The analysis stage: a design plus the kinematics give the typed kinematic report of
``cadgen analyze`` (pose geometry, straightness, classification, transmission angle, events,
turning-circle curve), the parts' swept envelope and the plate they need (:mod:`.envelope`),
warnings where a design is poor (:mod:`.warnings`), and the tracer's error budget and the
involute gear backlash (:mod:`.budget`, :mod:`.gearing`: pure numbers, shared by ``cadgen
check``, ``cadgen synth`` and the report). It knows designs (:mod:`cadgen.design`) and the
kinematics, imports
those, the standards and the ground floor only, and never a CAD or mesh library; results are
frozen dataclasses whose ``to_dict()`` is the command's JSON.
"""
from .design_analysis import analyze, longest_within, pose_records, sample_interval, search_domain
from .results import (AnalysisResult, Axis, CardanSummary, Circle, FourBarSummary, PoseRecord,
                      SampledPath, StraightnessSummary, TracerRecord, TurningCircle)

__all__ = ["analyze", "longest_within", "pose_records", "sample_interval", "search_domain",
           "AnalysisResult", "PoseRecord", "TracerRecord", "Circle", "Axis", "FourBarSummary",
           "CardanSummary", "SampledPath", "TurningCircle", "StraightnessSummary"]

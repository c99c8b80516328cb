"""Reports of the validation engine: :class:`Check` (one verdict of one pair over all poses),
:class:`PairReport` (per-pose results of one pair), :class:`MotionReport` (the result of
:func:`~cadgen.validation.engine.check_motion`), the verdict rules shared by the pruned and the
plain method (:func:`pair_report`), failing bands and JSON-able floats.

Part of the generic engine: it knows pairs, poses and per-pose numbers, never a linkage. It may
import numpy and :mod:`cadgen.validation.bodies`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .bodies import Pair

__all__ = ["Check", "PairReport", "MotionReport", "pair_report", "bands", "json_float"]


def json_float(x: float | None) -> float | None:
    """A JSON-able float: None, nan and infinities become None."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def bands(fail: np.ndarray, poses_deg: np.ndarray) -> tuple[tuple[float, float], ...]:
    """Contiguous runs of True in ``fail`` as (first, last) pose labels."""
    if not fail.any():
        return ()
    idx = np.flatnonzero(fail)
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.r_[idx[0], idx[breaks + 1]]
    ends = np.r_[idx[breaks], idx[-1]]
    return tuple((float(poses_deg[s]), float(poses_deg[e])) for s, e in zip(starts, ends))


@dataclass(frozen=True, kw_only=True)
class Check:
    """One verdict of one pair over all poses.

    ``name`` is ``"interference_volume"`` (value mm^3, passes if ``value <= threshold``),
    ``"clearance"`` or ``"radial_clearance"`` (value mm, passes if
    ``value - uncertainty >= threshold``). ``worst_*`` is the pose with the largest volume or
    the least distance; ``worst_exact`` is False when the worst distance is only a lower bound
    (all poses were farther than the query horizon). ``fail_bands`` lists (first, last) pose
    labels (deg) of the runs of failing poses.
    """

    name: str
    threshold: float | None
    uncertainty: float
    passed: bool
    worst_index: int
    worst_pose_deg: float
    worst_value: float
    worst_exact: bool
    n_fail: int
    fail_bands: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "threshold": None if self.threshold is None else float(self.threshold),
            "uncertainty": float(self.uncertainty),
            "passed": bool(self.passed),
            "worst_index": int(self.worst_index),
            "worst_pose_deg": float(self.worst_pose_deg),
            "worst_value": json_float(self.worst_value),
            "worst_exact": bool(self.worst_exact),
            "n_fail": int(self.n_fail),
            "fail_bands": [list(b) for b in self.fail_bands],
        }


@dataclass(frozen=True, kw_only=True)
class PairReport:
    """Per-pose results of one pair; arrays have shape (n_poses,).

    ``volume``: intersection volume (mm^3); 0 where the cheap bounds exclude contact, nan where
    it cannot be measured (a body's mesh is not watertight). ``distance``: least distance (mm),
    0 where the bodies touch or overlap; exact where ``distance_exact``, else a lower bound
    (bounding spheres / world boxes). ``contact``: fcl found touching or overlapping surfaces,
    or one body lies inside the other. ``checks``: the interference check, then the clearance
    check when one applies.
    """

    pair: Pair
    volume: np.ndarray
    distance: np.ndarray
    distance_exact: np.ndarray
    contact: np.ndarray
    checks: tuple[Check, ...]
    #: the least distance measured over the motion (mm; at a pose or between poses) and its pose
    #: label (deg), when the engine was given the motion between poses
    measured_min: float | None = None
    measured_min_deg: float | None = None
    #: the between-poses certificate (:class:`~cadgen.validation.continuity.Certificate`)
    certificate: object = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def interference(self) -> Check:
        return self.checks[0]

    @property
    def clearance(self) -> Check | None:
        c = [c for c in self.checks[1:] if c.name in ("clearance", "radial_clearance")]
        return c[0] if c else None

    @property
    def between(self) -> Check | None:
        c = [c for c in self.checks if c.name == "between_poses"]
        return c[0] if c else None

    @property
    def min_distance(self) -> float:
        """The least distance (mm): measured over the motion when the engine had it, else the
        least at the poses (measured at its pose: the engine's branch and bound)."""
        ex = self.distance_exact
        at_poses = float(np.min(self.distance[ex])) if ex.any() else float(np.min(self.distance))
        if self.measured_min is not None:
            return float(min(self.measured_min, at_poses))
        return at_poses

    @property
    def min_distance_exact(self) -> bool:
        return self.measured_min is not None or bool(self.distance_exact.any())

    def to_dict(self, *, per_pose: bool = True) -> dict:
        ex = self.distance_exact
        i = int(np.argmin(np.where(ex, self.distance, np.inf))) if ex.any() else int(np.argmin(self.distance))
        d = {
            "a": self.pair.a,
            "b": self.pair.b,
            "kind": self.pair.kind,
            "passed": self.passed,
            "max_volume": json_float(np.max(self.volume)) if not np.isnan(self.volume).any() else None,
            "min_distance": json_float(self.min_distance),
            "min_distance_exact": self.min_distance_exact,
            "min_distance_index": i,
            "min_distance_pose_deg": json_float(self.measured_min_deg),
            # a bound, not a measurement: no pose not measured is nearer than this
            "unmeasured_poses_lower_bound": json_float(np.min(self.distance[~self.distance_exact]))
            if (~self.distance_exact).any() else None,
            "checks": [c.to_dict() for c in self.checks],
        }
        if self.certificate is not None:
            d["between_poses"] = self.certificate.to_dict()
        if self.pair.kind == "joint":
            d["radial_clearance"] = d["min_distance"]
        if per_pose:
            d["volume"] = [json_float(v) for v in self.volume]
            # per-pose distances: measured ones only (the pruning's lower bounds stay internal)
            d["distance"] = [json_float(v) if e else None for v, e in zip(self.distance, self.distance_exact)]
        return d


@dataclass(frozen=True, kw_only=True)
class MotionReport:
    """Result of :func:`check_motion`: one :class:`PairReport` per pair, in input order.

    ``distance_uncertainty = 2 * mesh_tolerance`` (mm): a clearance read on meshes is good to
    about twice the mesh tolerance; the verdicts allow for it conservatively (module docstring).
    ``stats`` counts the mesh queries and the wall time (s).
    """

    poses_deg: np.ndarray
    pairs: tuple[PairReport, ...]
    mesh_tolerance: float
    distance_uncertainty: float
    volume_zero: float
    distance_margin: float
    method: str
    stats: Mapping[str, float]
    #: least measured distance over the free pairs at every pose (mm; None: not computed)
    least_free_distance: np.ndarray | None = None

    @property
    def passed(self) -> bool:
        return all(p.passed for p in self.pairs)

    def pair(self, a: str, b: str) -> PairReport:
        for p in self.pairs:
            if {p.pair.a, p.pair.b} == {a, b}:
                return p
        raise KeyError(f"no pair ({a}, {b}) in this report")

    def failures(self) -> list[tuple[str, str, Check]]:
        return [(p.pair.a, p.pair.b, c) for p in self.pairs for c in p.checks if not c.passed]

    def to_dict(self, *, per_pose: bool = True) -> dict:
        return {
            "passed": self.passed,
            "method": self.method,
            "n_poses": int(len(self.poses_deg)),
            "poses_deg": [float(x) for x in self.poses_deg] if per_pose else None,
            "mesh_tolerance": float(self.mesh_tolerance),
            "distance_uncertainty": float(self.distance_uncertainty),
            "volume_zero": float(self.volume_zero),
            "distance_margin": float(self.distance_margin),
            "note": (
                "A clearance read on meshes is good to about twice the mesh tolerance "
                f"(+/- {self.distance_uncertainty:g} mm here). Verdicts are conservative: "
                "clearance passes only if distance - uncertainty >= min_clearance; "
                "interference passes only if volume <= max_interference_volume + volume_zero. "
                "Every reported distance is measured (fcl); the pruning's lower bounds (bounding "
                "spheres and boxes, layer gaps, the motion bound between poses) are used only "
                "where they clear the threshold, and are not reported."
            ),
            "stats": {k: float(v) for k, v in self.stats.items()},
            "pairs": [p.to_dict(per_pose=per_pose) for p in self.pairs],
        }


# --------------------------------------------------------------------------------------------
# verdicts (shared by the pruned and the plain method)
# --------------------------------------------------------------------------------------------
def pair_report(
    pair: Pair,
    poses: np.ndarray,
    volume: np.ndarray,
    distance: np.ndarray,
    exact: np.ndarray,
    contact: np.ndarray,
    u: float,
    vol_zero: float,
) -> PairReport:
    """The verdicts of one pair from its per-pose measurements (shared by the pruned and the
    plain method): ``u`` is the distance uncertainty (mm), ``vol_zero`` the numerical zero of
    a volume (mm^3); the arrays are made read-only."""
    vol_for_worst = np.where(np.isnan(volume), np.inf, volume)
    iw = int(np.argmax(vol_for_worst))
    vfail = np.isnan(volume) | (volume > pair.max_interference_volume + vol_zero)
    checks = [
        Check(
            name="interference_volume",
            threshold=pair.max_interference_volume,
            uncertainty=vol_zero,
            passed=not vfail.any(),
            worst_index=iw,
            worst_pose_deg=float(poses[iw]),
            worst_value=float(volume[iw]),
            worst_exact=True,
            n_fail=int(vfail.sum()),
            fail_bands=bands(vfail, poses),
        )
    ]
    # the worst pose: the least measured distance (the engine measures the least one; the
    # lower bounds elsewhere are not reported)
    idist = int(np.argmin(np.where(exact, distance, np.inf))) if exact.any() else int(np.argmin(distance))
    if pair.min_clearance is not None or pair.kind == "joint":
        thr = pair.min_clearance
        dfail = (distance - u < thr) if thr is not None else np.zeros(len(poses), bool)
        checks.append(
            Check(
                name="radial_clearance" if pair.kind == "joint" else "clearance",
                threshold=thr,
                uncertainty=u,
                passed=not dfail.any(),
                worst_index=idist,
                worst_pose_deg=float(poses[idist]),
                worst_value=float(distance[idist]),
                worst_exact=bool(exact[idist]),
                n_fail=int(dfail.sum()),
                fail_bands=bands(dfail, poses),
            )
        )
    for arr in (volume, distance, exact, contact):
        arr.setflags(write=False)
    return PairReport(pair=pair, volume=volume, distance=distance, distance_exact=exact,
                      contact=contact, checks=tuple(checks))

"""The tracer's error budget (:func:`tracer_budget`): the kinematic straightness of the path
plus the play of every joint, linearised and cross-checked by sampling the exact loop.

Knows designs (the [hardware] fits, the [gears] backlash, the motion interval) and the
joint-play model of :mod:`cadgen.kinematics.joint_play`; no meshes. May import design,
kinematics and the ground floor. Units: mm; crank angles in rad, reported in deg.
"""
from __future__ import annotations

import numpy as np

from ..design.tables import fitted
from ..kinematics import joint_play as jp
from ..kinematics.straightness import minimum_zone
from ..planar import to_xy

__all__ = ["tracer_budget"]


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
    hw = design.hardware
    bore_d, pin_d = fitted(hw, hw.pin_diameter)
    sbore_d, shaft_d = fitted(hw, hw.shaft_diameter)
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
        g = design.gears
        # carrier on its shaft (O), planet pin in carrier and planet (A), stylus in its bore (T),
        # the planet's free rotation within the gear backlash (phi, as an arc on its pitch circle)
        deltas = {"O": ds, "A": dp, "T": dp / 2, "phi": g.backlash / 2}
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

"""The plate check: every part's swept plan stays on the base plate (``hardware.plate_size``,
placed by ``plate_origin`` / ``plate_angle_deg``) and out of its keep-outs
(``hardware.plate_keepout``), measured on the built meshes.

Independent of :mod:`cadgen.analysis.envelope` (which bounds the same from the joint paths and
boss radii): here each part's mesh vertices are projected onto the plane, their 2D convex hull
(a part's plan is inside it, so clearances from it are lower bounds) is moved by the layout's
transforms over the check's range of poses (at least :data:`PLATE_POSES` of them) and taken
into the plate frame. The largest step of any of a part's hull vertices between two
neighbouring poses is taken off that part's slacks and clearances (a between-poses bound; 0 for
a fixed part). Every part but the base is held to the keep-outs; the edges hold every part but
the base and its mounting screws (:data:`FIXING`: at the plate's corners, inset by the corner
radius, whatever the placement). Verdict ``plate``: the least of the edge slacks and keep-out
clearances >= 0.

May import :mod:`cadgen.analysis` (the box-distance kernel), :mod:`.verdicts`, numpy and the
ground floor; meshes arrive as objects with ``vertices``.
"""
from __future__ import annotations

import math

import numpy as np

from ..analysis.envelope import hull_box_distance
from .verdicts import Verdict

#: the parts of the base's own fixing (its mounting screws at the plate's corners): held to the
#: keep-outs, not to the edges (they sit inside the corner radius by construction)
FIXING = ("mount_screw_",)

#: poses the plate check samples at least (over the check's range): a cheap sweep of hulls,
#: dense so that the between-poses bound stays small whatever ``--poses`` is
PLATE_POSES = 1441


def _hull2d(xy: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (counter-clockwise, monotone chain), complex."""
    pts = sorted(set(map(tuple, np.round(xy, 9))))
    if len(pts) <= 2:
        return np.array([complex(*p) for p in pts])

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array([complex(*p) for p in lower[:-1] + upper[:-1]])


def plate_verdicts(design, meshes: dict, T: dict, poses_deg: np.ndarray) -> list[Verdict]:
    """[Verdict "plate"] when the design has a plate, else []."""
    hw = design.hardware
    if hw.plate_size[0] <= 0:
        return []
    W, H = hw.plate_size
    rot = complex(math.cos(math.radians(hw.plate_angle_deg)),
                  math.sin(math.radians(hw.plate_angle_deg)))
    o = complex(*hw.plate_origin)
    worst = {"left": math.inf, "bottom": math.inf, "right": math.inf, "top": math.inf}
    where = {}
    keep = [{"keepout": list(b), "clearance_mm": math.inf, "part": ""} for b in hw.plate_keepout]
    pad = 0.0
    for name, m in meshes.items():
        if name == "base" or name not in T:
            continue
        fixing = name.startswith(FIXING)
        hull = _hull2d(np.asarray(m.vertices)[:, :2])
        Tn = np.asarray(T[name])                           # (P, 4, 4)
        ok = np.all(np.isfinite(Tn.reshape(len(Tn), -1)), axis=1)
        Tn = Tn[ok]
        c = (Tn[:, 0, 0, None] * hull.real + Tn[:, 0, 1, None] * hull.imag + Tn[:, 0, 3, None]) + \
            1j * (Tn[:, 1, 0, None] * hull.real + Tn[:, 1, 1, None] * hull.imag + Tn[:, 1, 3, None])
        q = o + rot * c                                    # plate frame, (P, k)
        step = float(np.max(np.abs(np.diff(q, axis=0)))) if len(q) > 1 else 0.0
        pad = max(pad, step)
        if not fixing:
            for side, v in (("left", q.real.min()), ("bottom", q.imag.min()),
                            ("right", W - q.real.max()), ("top", H - q.imag.max())):
                if v - step < worst[side]:
                    worst[side], where[side] = float(v - step), name
        for k in keep:
            d = float(np.min(hull_box_distance(q, tuple(k["keepout"])))) - step
            if d < k["clearance_mm"]:
                k["clearance_mm"], k["part"] = d, name
    slack = dict(worst)
    least = min([*slack.values(), *(k["clearance_mm"] for k in keep)])
    ok = least >= 0
    side = min(slack, key=slack.get)
    msg = "" if ok else (
        f"{where.get(side, '?')} leaves the plate by {-slack[side]:.3g} mm at its {side} edge"
        if slack[side] <= min([k["clearance_mm"] for k in keep] or [math.inf])
        else "a part enters a keep-out: " + ", ".join(
            f"{k['part']} by {-k['clearance_mm']:.3g} mm into {k['keepout']}"
            for k in keep if k["clearance_mm"] < 0))
    return [Verdict("plate", "plate", ok, least, 0.0, "mm", None, [], msg,
                    {"edge_slack_mm": slack, "edge_part": where, "keepouts": keep,
                     "between_poses_mm": pad, "plate_mm": [W, H]})]

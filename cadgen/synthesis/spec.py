"""Synthesis specs (TOML, ``[synthesis]`` table) -> problems -> verified schema-1 design data.

Every error names its key (:class:`cadgen.errors.DesignError`, exit 2); an infeasible or
contradictory spec says why in one sentence. A search that finds nothing feasible raises
:class:`cadgen.errors.CheckFailed` (exit 1). Nothing is returned for writing unless the design,
re-loaded by :func:`cadgen.design.schema.from_dict` and re-analysed by :func:`cadgen.analysis.design_analysis.analyze`,
meets every constraint of the spec; the figures returned are those of that re-analysis.
Millimetres and degrees in the file; radians inside. Keys: docs/synthesis.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..design import SLUG, apply_overrides, read_toml, integer, nonneg, number, one_of, positive, string
from ..errors import CheckFailed, DesignError

METHODS = ("optimize", "rau", "ball", "positions")
LINKS = ("crank", "coupler", "walker", "ground")
RATIO_LINKS = ("coupler", "walker", "ground")


# ----------------------------------------------------------------------------- small checks
def _table(raw: Any, key: str, allowed: set[str]) -> dict:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise DesignError(key, f"must be a table, got {raw!r}")
    for k in raw:
        if k not in allowed:
            raise DesignError(f"{key}.{k}", "unknown key")
    return raw


def _range(key: str, v: Any, lo_min: float | None = None, positive_: bool = True) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise DesignError(key, f"must be a list [lo, hi], got {v!r}")
    lo, hi = number(f"{key}[0]", v[0]), number(f"{key}[1]", v[1])
    if positive_ and lo <= 0:
        raise DesignError(key, f"lower bound must be > 0, got {lo:g}")
    if hi < lo:
        raise DesignError(key, f"empty bounds: lower {lo:g} > upper {hi:g}")
    return lo, hi


def _bool(key: str, v: Any) -> bool:
    if not isinstance(v, bool):
        raise DesignError(key, f"must be true or false, got {v!r}")
    return v


# ----------------------------------------------------------------------------- the spec
@dataclass(frozen=True, kw_only=True)
class Spec:
    name: str
    description: str
    method: str
    seed: int
    family: str
    branch: str
    samples: int              # search samples over the window
    output_samples: int       # motion.samples written into the design (and used to verify)
    maxiter: int
    popsize: int
    line: dict | None
    points: dict | None
    constraints: dict
    rau: dict | None
    ball: dict | None
    positions: dict | None
    source: str | None = None
    data: dict = field(default_factory=dict, repr=False)


SYN_KEYS = {"method", "seed", "family", "branch", "samples", "output_samples", "maxiter",
            "popsize", "line", "points", "constraints", "rau", "ball", "positions"}
LINE_KEYS = {"stroke", "tolerance", "window_deg", "window_fraction", "start_deg"}
POINTS_KEYS = {"xy", "crank_deg"}
CONS_KEYS = {"crank_rotates", "transmission_deg", "transmission_over", "footprint",
             "max_velocity_variation", "length_step", "tracer_radius", "ratio_bounds", "bounds",
             "fixed"}
RAU_KEYS = {"ring_radius", "ring_teeth", "module", "e", "e_ratio", "vertex", "tolerance", "span_deg",
            "tracer_angle_deg", "clearance"}
BALL_KEYS = {"stroke", "pose_deg", "window_deg"}
POS_KEYS = {"point_a", "point_b", "finite", "third", "tracer", "window_deg"}
POS_POINT_KEYS = {"at", "tangent_deg", "path", "radius", "joint", "pivot"}


def load_spec(path: str | Path, overrides: dict | None = None,
              method: str | None = None, seed: int | None = None) -> Spec:
    p = Path(path)
    data = read_toml(p, "spec")
    data = apply_overrides(data, overrides)
    if method is not None:
        data.setdefault("synthesis", {})["method"] = method
    if seed is not None:
        data.setdefault("synthesis", {})["seed"] = seed
    return spec_from_dict(data, source=str(p))


def spec_from_dict(data: dict, source: str | None = None) -> Spec:
    for k in data:
        if k not in ("schema", "name", "description", "synthesis"):
            raise DesignError(k, "unknown key")
    if "schema" in data and integer("schema", data["schema"]) != 1:
        raise DesignError("schema", f"must be 1, got {data['schema']}")
    name = string("name", data.get("name", "synth"))
    if not SLUG.match(name):
        raise DesignError("name", f"must be a plain slug (letters, digits, - and _), got {name!r}")
    desc = string("description", data.get("description", ""))
    if "synthesis" not in data:
        raise DesignError("synthesis", "is required (the [synthesis] table)")
    syn = _table(data["synthesis"], "synthesis", SYN_KEYS)
    method = one_of(*METHODS)("synthesis.method", syn.get("method", "optimize"))
    seed = integer("synthesis.seed", syn.get("seed", 0))
    family = one_of("general", "hoeken")("synthesis.family", syn.get("family", "general"))
    branch = one_of("open", "crossed")("synthesis.branch", syn.get("branch", "open"))
    samples = integer("synthesis.samples", syn.get("samples", 121))
    if not 16 <= samples <= 5000:
        raise DesignError("synthesis.samples", f"must be in 16..5000, got {samples}")
    out_samples = integer("synthesis.output_samples", syn.get("output_samples", 1441))
    if not 16 <= out_samples <= 100000:
        raise DesignError("synthesis.output_samples", f"must be in 16..100000, got {out_samples}")
    maxiter = integer("synthesis.maxiter", syn.get("maxiter", 300))
    if not 1 <= maxiter <= 100000:
        raise DesignError("synthesis.maxiter", f"must be in 1..100000, got {maxiter}")
    popsize = integer("synthesis.popsize", syn.get("popsize", 20))
    if not 4 <= popsize <= 1000:
        raise DesignError("synthesis.popsize", f"must be in 4..1000, got {popsize}")

    cons = _parse_constraints(syn.get("constraints"))
    line = points = rau = ball = pos = None
    if method in ("optimize", "ball"):
        has_line, has_pts = "line" in syn, "points" in syn
        if method == "ball" and has_pts:
            raise DesignError("synthesis.points", "method 'ball' makes a straight line; give "
                                                  "[synthesis.line] or [synthesis.ball]")
        if method == "optimize" and has_line == has_pts:
            raise DesignError("synthesis", "give exactly one target: [synthesis.line] or "
                                           "[synthesis.points]")
        if has_line:
            line = _parse_line(syn["line"])
        if has_pts:
            points = _parse_points(syn["points"])
        if method == "ball":
            ball = _parse_ball(syn.get("ball"), line)
    if method == "rau":
        rau = _parse_rau(syn.get("rau"))
    if method == "positions":
        pos = _parse_positions(syn.get("positions"))
    _cross_checks(method, family, line, points, cons, ball)
    return Spec(name=name, description=desc, method=method, seed=seed, family=family,
                branch=branch, samples=samples, output_samples=out_samples, maxiter=maxiter,
                popsize=popsize, line=line, points=points, constraints=cons, rau=rau, ball=ball,
                positions=pos, source=source, data=data)


def _parse_line(raw) -> dict:
    t = _table(raw, "synthesis.line", LINE_KEYS)
    if "stroke" not in t:
        raise DesignError("synthesis.line.stroke", "is required (mm)")
    out = {"stroke": positive("synthesis.line.stroke", t["stroke"])}
    out["tolerance"] = (positive("synthesis.line.tolerance", t["tolerance"])
                        if "tolerance" in t else None)
    if "window_deg" in t and "window_fraction" in t:
        raise DesignError("synthesis.line.window_fraction",
                          "give window_deg or window_fraction, not both")
    if "window_deg" in t:
        w = positive("synthesis.line.window_deg", t["window_deg"])
        if w >= 360.0:
            raise DesignError("synthesis.line.window_deg",
                              f"a crank window must be shorter than one turn (360 deg), got {w:g}")
    elif "window_fraction" in t:
        f = positive("synthesis.line.window_fraction", t["window_fraction"])
        if f >= 1.0:
            raise DesignError("synthesis.line.window_fraction",
                              f"a crank window must be less than the whole cycle (< 1), got {f:g}")
        w = 360.0 * f
    else:
        raise DesignError("synthesis.line.window_deg", "is required (or window_fraction)")
    out["window_deg"] = w
    out["start_deg"] = number("synthesis.line.start_deg", t["start_deg"]) if "start_deg" in t else None
    if out["tolerance"] is not None and out["tolerance"] >= out["stroke"]:
        raise DesignError("synthesis.line.tolerance",
                          f"a straightness tolerance of {out['tolerance']:g} mm is not less than "
                          f"the stroke ({out['stroke']:g} mm): that is no straight line")
    return out


def _parse_points(raw) -> dict:
    t = _table(raw, "synthesis.points", POINTS_KEYS)
    xy = t.get("xy")
    if not isinstance(xy, list) or len(xy) < 2:
        raise DesignError("synthesis.points.xy", "must be a list of at least 2 [x, y] points (mm)")
    pts = []
    for i, v in enumerate(xy):
        if not isinstance(v, list) or len(v) != 2:
            raise DesignError(f"synthesis.points.xy[{i}]", f"must be [x, y], got {v!r}")
        pts.append(complex(number(f"synthesis.points.xy[{i}][0]", v[0]),
                           number(f"synthesis.points.xy[{i}][1]", v[1])))
    if len(set(pts)) < len(pts):
        raise DesignError("synthesis.points.xy", "has repeated points")
    crank = None
    if "crank_deg" in t:
        c = t["crank_deg"]
        if not isinstance(c, list) or len(c) != len(pts):
            raise DesignError("synthesis.points.crank_deg",
                              f"must list one crank angle per point ({len(pts)}), got {c!r}")
        crank = [number(f"synthesis.points.crank_deg[{i}]", v) for i, v in enumerate(c)]
        if max(crank) - min(crank) >= 360.0:
            raise DesignError("synthesis.points.crank_deg",
                              "the crank angles span 360 deg or more: one motion interval "
                              "cannot hold them")
        if len(set(crank)) < len(crank):
            raise DesignError("synthesis.points.crank_deg",
                              "two points at the same crank angle cannot be reached")
    return {"xy": pts, "crank_deg": crank}


def _parse_constraints(raw) -> dict:
    t = _table(raw, "synthesis.constraints", CONS_KEYS)
    k = "synthesis.constraints"
    out: dict = {"crank_rotates": None, "transmission": None, "transmission_over": "window",
                 "footprint": None, "max_velocity_variation": None, "length_step": None,
                 "tracer_radius": 10.0,
                 "ratio_bounds": {n: (0.3, 8.0) for n in RATIO_LINKS}, "bounds": {}, "fixed": {}}
    if "crank_rotates" in t:
        out["crank_rotates"] = _bool(f"{k}.crank_rotates", t["crank_rotates"])
    if "transmission_deg" in t:
        lo, hi = _range(f"{k}.transmission_deg", t["transmission_deg"], positive_=False)
        if lo < 0 or hi > 180:
            raise DesignError(f"{k}.transmission_deg",
                              f"transmission angles lie in 0..180 deg, got [{lo:g}, {hi:g}]")
        if lo >= 90 or hi <= 90:
            raise DesignError(f"{k}.transmission_deg",
                              f"the range [{lo:g}, {hi:g}] deg excludes 90 deg; a straight-line "
                              "four-bar cannot keep its transmission angle on one side of 90 deg "
                              "here (give lo < 90 < hi)")
        out["transmission"] = (lo, hi)
    if "transmission_over" in t:
        out["transmission_over"] = one_of("window", "turn")(f"{k}.transmission_over",
                                                            t["transmission_over"])
    if "footprint" in t:
        f = t["footprint"]
        if not isinstance(f, list) or len(f) != 4:
            raise DesignError(f"{k}.footprint", "must be [xmin, ymin, xmax, ymax] (mm)")
        box = [number(f"{k}.footprint[{i}]", v) for i, v in enumerate(f)]
        if box[2] <= box[0] or box[3] <= box[1]:
            raise DesignError(f"{k}.footprint", f"is an empty box: {box}")
        if not (box[0] <= 0 <= box[2] and box[1] <= 0 <= box[3]):
            raise DesignError(f"{k}.footprint", "must contain the crank pivot (0, 0)")
        out["footprint"] = tuple(box)
    if "max_velocity_variation" in t:
        out["max_velocity_variation"] = positive(f"{k}.max_velocity_variation",
                                                 t["max_velocity_variation"])
    if "length_step" in t:
        out["length_step"] = positive(f"{k}.length_step", t["length_step"])
    if "tracer_radius" in t:
        out["tracer_radius"] = positive(f"{k}.tracer_radius", t["tracer_radius"])
    rb = _table(t.get("ratio_bounds"), f"{k}.ratio_bounds", set(RATIO_LINKS))
    for n, v in rb.items():
        out["ratio_bounds"][n] = _range(f"{k}.ratio_bounds.{n}", v)
    bb = _table(t.get("bounds"), f"{k}.bounds", set(LINKS))
    for n, v in bb.items():
        out["bounds"][n] = _range(f"{k}.bounds.{n}", v)
    fx = _table(t.get("fixed"), f"{k}.fixed", set(LINKS))
    for n, v in fx.items():
        val = positive(f"{k}.fixed.{n}", v)
        if n in out["bounds"]:
            lo, hi = out["bounds"][n]
            if not lo <= val <= hi:
                raise DesignError(f"{k}.fixed.{n}",
                                  f"{val:g} mm lies outside its own bounds [{lo:g}, {hi:g}]")
        out["fixed"][n] = val
    return out


def _parse_rau(raw) -> dict:
    k = "synthesis.rau"
    t = _table(raw, k, RAU_KEYS)
    if "ring_radius" in t and ("ring_teeth" in t or "module" in t):
        raise DesignError(f"{k}.ring_radius", "give ring_radius or ring_teeth + module, not both")
    if "ring_radius" in t:
        R = positive(f"{k}.ring_radius", t["ring_radius"])
        teeth = module = None
    else:
        if "ring_teeth" not in t or "module" not in t:
            raise DesignError(f"{k}.ring_teeth", "is required with module (or give ring_radius)")
        teeth = integer(f"{k}.ring_teeth", t["ring_teeth"])
        if teeth < 8 or teeth % 2:
            raise DesignError(f"{k}.ring_teeth", f"must be even and >= 8, got {teeth}")
        module = positive(f"{k}.module", t["module"])
        R = module * teeth / 2
    if ("e" in t) == ("e_ratio" in t):
        raise DesignError(f"{k}.e", "give exactly one of e (mm) or e_ratio (e / r)")
    r = R / 2
    e = positive(f"{k}.e", t["e"]) if "e" in t else r * positive(f"{k}.e_ratio", t["e_ratio"])
    if abs(e - r) <= 1e-9 * R:
        raise DesignError(f"{k}.e", f"e = r = {r:g} mm puts E on the pitch circle: its path is "
                                    "an exact line with no vertex circle, so there is no Rau "
                                    "four-bar")
    vertex = one_of("major", "minor")(f"{k}.vertex", t.get("vertex", "major"))
    if "tolerance" in t and "span_deg" in t:
        raise DesignError(f"{k}.span_deg", "give tolerance (mm) or span_deg, not both")
    tol = positive(f"{k}.tolerance", t["tolerance"]) if "tolerance" in t else None
    span = positive(f"{k}.span_deg", t["span_deg"]) if "span_deg" in t else None
    if span is not None and span >= 360:
        raise DesignError(f"{k}.span_deg", f"must be < 360 deg, got {span:g}")
    ta = number(f"{k}.tracer_angle_deg", t["tracer_angle_deg"]) if "tracer_angle_deg" in t else None
    clr = None
    if "clearance" in t:
        clr = number(f"{k}.clearance", t["clearance"])
        if not (math.isfinite(clr) and clr >= 0):
            raise DesignError(f"{k}.clearance", f"must be finite and >= 0 mm, got {clr:g}")
        if tol is None:
            raise DesignError(f"{k}.clearance", "needs tolerance (mm): the interval is where line "
                                                "deviation + joint play <= tolerance")
    return {"ring_radius": R, "ring_teeth": teeth, "module": module, "e": e, "vertex": vertex,
            "tolerance": tol, "span_deg": span, "tracer_angle_deg": ta, "clearance": clr}


def _parse_ball(raw, line) -> dict:
    k = "synthesis.ball"
    t = _table(raw, k, BALL_KEYS)
    out = {"pose_deg": number(f"{k}.pose_deg", t["pose_deg"]) if "pose_deg" in t else None}
    if line is None and "stroke" not in t:
        raise DesignError(f"{k}.stroke", "is required (mm; or give [synthesis.line])")
    out["stroke"] = positive(f"{k}.stroke", t["stroke"]) if "stroke" in t else line["stroke"]
    w = t.get("window_deg", line["window_deg"] if line else None)
    if w is not None:
        w = positive(f"{k}.window_deg", w)
        if w >= 360:
            raise DesignError(f"{k}.window_deg", f"a crank window must be shorter than one turn "
                                                 f"(360 deg), got {w:g}")
    out["window_deg"] = w
    return out


def _xy(key: str, v: Any) -> complex:
    if not isinstance(v, list) or len(v) != 2:
        raise DesignError(key, f"must be [x, y] (mm), got {v!r}")
    return complex(number(f"{key}[0]", v[0]), number(f"{key}[1]", v[1]))


def _parse_positions(raw) -> dict:
    """[synthesis.positions]: two wanted coupler-point paths at the design pose (world frame)."""
    k = "synthesis.positions"
    t = _table(raw, k, POS_KEYS)
    third = one_of("finite", "infinitesimal")(f"{k}.third", t.get("third", "infinitesimal"))
    out: dict = {"third": third}
    for pk in ("point_a", "point_b"):
        if pk not in t:
            raise DesignError(f"{k}.{pk}", "is required (a table: at, tangent_deg, path, ...)")
        sub = _table(t.get(pk), f"{k}.{pk}", POS_POINT_KEYS)
        if "at" not in sub:
            raise DesignError(f"{k}.{pk}.at", "is required ([x, y] mm)")
        if "tangent_deg" not in sub:
            raise DesignError(f"{k}.{pk}.tangent_deg", "is required (path direction, deg)")
        path = one_of("line", "circle")(f"{k}.{pk}.path", sub.get("path", "line"))
        at = _xy(f"{k}.{pk}.at", sub["at"])
        tan = math.radians(number(f"{k}.{pk}.tangent_deg", sub["tangent_deg"]))
        rad = centre = None
        if path == "circle":
            if "radius" not in sub:
                raise DesignError(f"{k}.{pk}.radius", "is required for a circular path "
                                                      "(signed mm: + centre to the left of the tangent)")
            rad = number(f"{k}.{pk}.radius", sub["radius"])
            if rad == 0:
                raise DesignError(f"{k}.{pk}.radius", "must not be 0 (a straight path is "
                                                      "path = 'line')")
            centre = at + rad * 1j * complex(math.cos(tan), math.sin(tan))
        elif "radius" in sub:
            raise DesignError(f"{k}.{pk}.radius", "is only for path = 'circle'")
        if third == "finite" and path == "circle":
            raise DesignError(f"{k}.{pk}.path", "a circular path fixes the pivot at its centre "
                                                "(three infinitely close positions); with third = "
                                                "'finite' give only at and tangent_deg")
        for jk in ("joint", "pivot"):
            if jk in sub and (path == "circle" or third == "finite"):
                raise DesignError(f"{k}.{pk}.{jk}", "is only for a straight path with "
                                                    "third = 'infinitesimal'")
        out[pk] = {"at": at, "tangent": tan, "path": path, "radius": rad, "centre": centre,
                   "joint": _xy(f"{k}.{pk}.joint", sub["joint"]) if "joint" in sub else None,
                   "pivot": _xy(f"{k}.{pk}.pivot", sub["pivot"]) if "pivot" in sub else None}
    if out["point_a"]["at"] == out["point_b"]["at"]:
        raise DesignError(f"{k}.point_b.at", "coincides with point_a")
    out["finite"] = None
    if "finite" in t:
        if third != "finite":
            raise DesignError(f"{k}.finite", "is only for third = 'finite'")
        f = _table(t["finite"], f"{k}.finite", {"a", "b"})
        for pk in ("a", "b"):
            if pk not in f:
                raise DesignError(f"{k}.finite.{pk}", f"is required: [x, y] mm, position 3 of "
                                                      f"point {pk}")
        out["finite"] = (_xy(f"{k}.finite.a", f["a"]), _xy(f"{k}.finite.b", f["b"]))
    elif third == "finite":
        raise DesignError(f"{k}.finite", "is required when third = 'finite' (a = [x, y], "
                                         "b = [x, y]: position 3 of both points)")
    out["tracer"] = one_of("a", "b")(f"{k}.tracer", t["tracer"]) if "tracer" in t else None
    w = None
    if "window_deg" in t:
        if third == "finite":
            raise DesignError(f"{k}.window_deg", "with third = 'finite' the motion runs from the "
                                                 "design pose to position 3")
        w = positive(f"{k}.window_deg", t["window_deg"])
        if w >= 360:
            raise DesignError(f"{k}.window_deg", f"must be < 360 deg, got {w:g}")
    out["window_deg"] = w          # None: the largest symmetric window up to 20 deg on the branch
    return out


def _cross_checks(method, family, line, points, cons, ball=None):
    c = "synthesis.constraints"
    if family == "hoeken":
        if points is not None:
            raise DesignError("synthesis.family", "'hoeken' is a straight-line family; it needs "
                                                  "a [synthesis.line] target")
        if "walker" in cons["fixed"] and "coupler" in cons["fixed"] and \
                cons["fixed"]["walker"] != cons["fixed"]["coupler"]:
            raise DesignError(f"{c}.fixed.walker", "the Hoeken family has walker = coupler")
    if line is not None and cons["footprint"] is not None:
        x0, y0, x1, y1 = cons["footprint"]
        diag = math.hypot(x1 - x0, y1 - y0)
        if line["stroke"] > diag:
            raise DesignError(f"{c}.footprint",
                              f"a stroke of {line['stroke']:g} mm cannot fit a "
                              f"{x1 - x0:g} x {y1 - y0:g} mm footprint (diagonal {diag:.4g} mm)")
    if cons["length_step"] is not None:
        for n, v in cons["fixed"].items():
            q = v / cons["length_step"]
            if abs(q - round(q)) > 1e-9:
                raise DesignError(f"{c}.fixed.{n}", f"{v:g} mm is not a multiple of the length "
                                                    f"step {cons['length_step']:g} mm")
    # bounds in mm and ratio bounds must leave room for each other when the crank is fixed
    if "crank" in cons["fixed"]:
        a = cons["fixed"]["crank"]
        for n, (lo, hi) in cons["bounds"].items():
            if n == "crank" or n not in cons["ratio_bounds"]:
                continue
            rlo, rhi = cons["ratio_bounds"][n]
            if hi < rlo * a or lo > rhi * a:
                raise DesignError(f"{c}.bounds.{n}",
                                  f"[{lo:g}, {hi:g}] mm does not meet the ratio bounds "
                                  f"[{rlo:g}, {rhi:g}] x crank {a:g} mm")
    if method == "ball" and ball is not None and ball["window_deg"] is None \
            and "crank" not in cons["fixed"]:
        raise DesignError("synthesis.ball.window_deg",
                          "is required unless the crank is held (synthesis.constraints.fixed.crank): "
                          "either the window or the crank length sets the scale of the stroke")


# ============================================================================= running a spec
@dataclass(frozen=True, kw_only=True)
class Outcome:
    """A verified synthesis result: schema-1 design data and the figures re-measured on it."""

    data: dict
    figures: dict
    header: list[str]


def _r(x: float, nd: int = 9) -> float:
    return float(round(float(x), nd))


def _design_data(spec: Spec, *, ground, crank, coupler, walker, branch, tracer, start_deg,
                 end_deg, description) -> dict:
    return {"schema": 1, "name": spec.name, "description": description or spec.description,
            "linkage": {"kind": "fourbar", "ground": _r(ground), "crank": _r(crank),
                        "coupler": _r(coupler), "walker": _r(walker),
                        "branch": "open" if branch in (1, "open") else "crossed",
                        "tracer": [_r(tracer[0]), _r(tracer[1])]},
            "motion": {"start_deg": _r(start_deg), "end_deg": _r(end_deg),
                       "samples": spec.output_samples}}


def _verify(spec: Spec, data: dict, *, check_line: bool = True) -> dict:
    """Re-load and re-analyse design data; CheckFailed naming every violated constraint.
    Returns the re-measured figures."""
    import numpy as np

    from ..analysis.design_analysis import analyze
    from ..design.schema import from_dict
    try:
        design = from_dict(data)
    except DesignError as exc:
        raise CheckFailed(f"the synthesised design is not valid ({exc}); nothing written") from None
    res = analyze(design).to_dict()
    fb = design.mechanism()
    c = spec.constraints
    L = {"crank": fb.crank, "coupler": fb.coupler, "walker": fb.walker, "ground": fb.ground}
    st = res["straightness"]
    tr = res["transmission_angle_deg"]
    fig = {"method": spec.method, "lengths_mm": L, "branch": data["linkage"]["branch"],
           "tracer_mm": list(fb.tracer), "window_deg": [design.motion.start_deg, design.motion.end_deg],
           "zone_width_mm": st["zone_width"], "stroke_mm": st["stroke"],
           "straightness_per_stroke_percent": 100 * st["zone_width"] / st["stroke"] if st["stroke"] else None,
           "velocity_variation": st["velocity_variation"],
           "transmission_deg": [tr["min"], tr["max"]],
           "classification": res["classification"]["class"], "samples": st["samples"]}
    bad = []
    eps = 1e-9
    if check_line and spec.line is not None:
        ln = spec.line
        if abs(st["stroke"] - ln["stroke"]) > 0.01 * ln["stroke"]:
            bad.append(f"stroke {st['stroke']:.6g} mm is not within 1 % of {ln['stroke']:g} mm")
        if ln["tolerance"] is not None and st["zone_width"] > ln["tolerance"] * (1 + eps):
            bad.append(f"straightness {st['zone_width']:.6g} mm exceeds the tolerance "
                       f"{ln['tolerance']:g} mm")
    if c["transmission"] is not None:
        lo, hi = c["transmission"]
        if c["transmission_over"] == "turn":
            mu = np.degrees(fb.transmission_angle(np.linspace(0, 2 * math.pi, 3601)))
            tmin, tmax = float(np.nanmin(mu)), float(np.nanmax(mu))
            fig["transmission_turn_deg"] = [tmin, tmax]
        else:
            tmin, tmax = tr["min"], tr["max"]
        if tmin < lo - 1e-7 or tmax > hi + 1e-7:
            bad.append(f"transmission angle {tmin:.4f}..{tmax:.4f} deg leaves [{lo:g}, {hi:g}]")
    if c["crank_rotates"] and fb.crank_ranges() != [(0.0, 2 * math.pi)]:
        bad.append("the crank does not turn fully")
    for n, (lo, hi) in c["bounds"].items():
        if not lo * (1 - eps) <= L[n] <= hi * (1 + eps):
            bad.append(f"{n} {L[n]:.6g} mm leaves its bounds [{lo:g}, {hi:g}] mm")
    if spec.method == "optimize" and spec.line is not None:
        for n, (lo, hi) in c["ratio_bounds"].items():
            rr = L[n] / fb.crank
            if not lo * (1 - 1e-6) <= rr <= hi * (1 + 1e-6):
                bad.append(f"{n} / crank = {rr:.6g} leaves [{lo:g}, {hi:g}]")
        if math.hypot(*fb.tracer) > c["tracer_radius"] * fb.crank * (1 + 1e-6):
            bad.append(f"the tracer is more than {c['tracer_radius']:g} crank lengths from A")
    for n, v in c["fixed"].items():
        if abs(L[n] - v) > 1e-9 * v:
            bad.append(f"{n} {L[n]:.9g} mm is not the held {v:g} mm")
    if c["length_step"] is not None:
        for n in LINKS:
            q = L[n] / c["length_step"]
            if abs(q - round(q)) > 1e-6:
                bad.append(f"{n} {L[n]:.9g} mm is not a multiple of {c['length_step']:g} mm")
    if c["footprint"] is not None:
        x0, y0, x1, y1 = c["footprint"]
        th = np.linspace(design.motion.start, design.motion.end, design.motion.samples)
        m = fb.motion(th)
        pts = np.concatenate([m.A, m.B, m.tracer.position, [0j, complex(fb.ground, 0)]])
        if (pts.real.min() < x0 - 1e-9 or pts.real.max() > x1 + 1e-9 or
                pts.imag.min() < y0 - 1e-9 or pts.imag.max() > y1 + 1e-9):
            bad.append(f"joints or tracer leave the footprint {list(c['footprint'])}")
    if c["max_velocity_variation"] is not None and st["velocity_variation"] is not None:
        if st["velocity_variation"] > c["max_velocity_variation"] * (1 + 1e-6):
            bad.append(f"velocity variation {st['velocity_variation']:.4g} exceeds "
                       f"{c['max_velocity_variation']:g}")
    if bad:
        raise CheckFailed("the search ended without a feasible design (" + "; ".join(bad) +
                          "); nothing written")
    return fig


def _progress_factory(enabled: bool):
    if not enabled:
        return None, lambda: None
    import sys

    from tqdm import tqdm
    bar = {"b": None}

    def cb(k, total, best):
        if bar["b"] is None:
            bar["b"] = tqdm(total=total, file=sys.stderr, desc="synth", leave=False,
                            disable=None, unit="gen")
        bar["b"].n = k
        bar["b"].set_postfix_str(f"best {best:.4g}", refresh=False)
        bar["b"].refresh()

    def close():
        if bar["b"] is not None:
            bar["b"].close()
    return cb, close


def line_problem(spec: Spec):
    from .line import LineProblem
    ln, c = spec.line, spec.constraints
    w = math.radians(ln["window_deg"])
    start = ln["start_deg"]
    if start is None and spec.family == "hoeken":
        start = 180.0 - ln["window_deg"] / 2
    tr = c["transmission"]
    return LineProblem(window=w, start=None if start is None else math.radians(start),
                       family=spec.family, branch=1 if spec.branch == "open" else -1,
                       ratio_bounds=dict(c["ratio_bounds"]), tracer_radius=c["tracer_radius"],
                       stroke=ln["stroke"], mm_bounds=dict(c["bounds"]), fixed=dict(c["fixed"]),
                       min_transmission=None if tr is None else math.radians(tr[0]),
                       max_transmission=None if tr is None else math.radians(tr[1]),
                       transmission_full_turn=c["transmission_over"] == "turn",
                       crank_rotates=c["crank_rotates"], footprint=c["footprint"],
                       max_velocity_variation=c["max_velocity_variation"], samples=spec.samples)


def _finish_line(spec: Spec, prob, a, b, c_, d, tracer, t0, scale):
    """Scale to mm, hold fixed links, round to the length step, re-fit the tracer; design data."""
    import numpy as np

    from .line import batch_pose, best_tracer_lp
    cons = spec.constraints
    units = {"crank": a, "coupler": b, "walker": c_, "ground": d}
    if cons["fixed"]:                     # hold the first fixed link exactly by the scale
        n0, v0 = next(iter(cons["fixed"].items()))
        scale = v0 / units[n0]
    L = {k: v * scale for k, v in units.items()}
    changed = False
    for n, v in cons["fixed"].items():
        changed |= abs(L[n] - v) > 1e-12 * v
        L[n] = v
    if cons["length_step"] is not None:
        s = cons["length_step"]
        for n in LINKS:
            q = round(L[n] / s) * s
            changed |= abs(q - L[n]) > 0
            L[n] = q
    L = {k: _r(v) for k, v in L.items()}
    if spec.family == "hoeken":
        L["walker"] = L["coupler"]
        w = complex(2 * L["coupler"], 0.0)
    elif changed:
        th = t0 + prob.window * np.linspace(0, 1, prob.samples)
        A, e, ok = batch_pose(L["crank"], L["coupler"], L["walker"], L["ground"], th, prob.branch)
        w, _ = best_tracer_lp(A, e, radius=cons["tracer_radius"] * L["crank"]) if ok.all() else (None, 0)
        if w is None:
            w = tracer * scale
    else:
        w = tracer * scale
    desc = (f"{spec.family} four-bar synthesised by cadgen synth (optimize, seed {spec.seed}): "
            f"{spec.line['window_deg']:g} deg window, stroke {spec.line['stroke']:g} mm")
    return _design_data(spec, ground=L["ground"], crank=L["crank"], coupler=L["coupler"],
                        walker=L["walker"], branch=prob.branch, tracer=(w.real, w.imag),
                        start_deg=math.degrees(t0), end_deg=math.degrees(t0 + prob.window),
                        description=desc)


def synthesize(spec: Spec, *, progress: bool = False) -> Outcome:
    """Run the spec's method; verify; return the design data and its re-measured figures."""
    if spec.method == "rau":
        return _run_rau(spec)
    if spec.method == "ball":
        cb, close = _progress_factory(progress)
        try:
            return _run_ball(spec, cb)
        finally:
            close()
    if spec.method == "positions":
        return _run_positions(spec)
    cb, close = _progress_factory(progress)
    try:
        if spec.line is not None:
            return _run_line(spec, cb)
        return _run_points(spec, cb)
    finally:
        close()


def _run_line(spec: Spec, cb) -> Outcome:
    from .line import optimize_line
    prob = line_problem(spec)
    res = optimize_line(prob, seed=spec.seed, maxiter=spec.maxiter, popsize=spec.popsize,
                        progress=cb)
    if res is None:
        raise CheckFailed("the search ended without a feasible design; nothing written "
                          "(loosen the constraints or widen the bounds)")
    data = _finish_line(spec, prob, res.a, res.b, res.c, res.d, res.tracer, res.start, res.scale)
    fig = _verify(spec, data)
    fig.update(evaluations=res.evaluations, search_seconds=round(res.seconds, 3),
               search_ratio_percent=100 * res.ratio,
               bounds={"ratio_bounds": {k: list(v) for k, v in spec.constraints["ratio_bounds"].items()},
                       "tracer_radius_crank_lengths": spec.constraints["tracer_radius"],
                       "family": spec.family})
    return Outcome(data=data, figures=fig, header=_header(spec, fig))


def _run_points(spec: Spec, cb) -> Outcome:
    import numpy as np

    from .line import PointsProblem, optimize_points
    pts = np.array(spec.points["xy"])
    c = spec.constraints
    ext = float(np.max(np.abs(pts))) + float(np.ptp(pts.real) + np.ptp(pts.imag))
    bounds = {n: c["bounds"].get(n, (0.05 * ext, 2.0 * ext)) for n in LINKS}
    for n, v in c["fixed"].items():
        bounds[n] = (v, v)
    crank = None if spec.points["crank_deg"] is None else np.radians(spec.points["crank_deg"])
    tr = c["transmission"]
    prob = PointsProblem(targets=pts, crank=crank, bounds=bounds, tracer_box=(-2 * ext, 2 * ext),
                         branch=1 if spec.branch == "open" else -1,
                         min_transmission=None if tr is None else math.radians(tr[0]),
                         crank_rotates=c["crank_rotates"])
    res = optimize_points(prob, seed=spec.seed, maxiter=spec.maxiter, popsize=spec.popsize,
                          progress=cb)
    if res is None:
        raise CheckFailed("the search ended without a feasible design; nothing written")
    y, th = res["y"], res["crank"]
    if c["length_step"] is not None:
        s = c["length_step"]
        y = np.r_[np.round(y[:4] / s) * s, y[4:]]
    desc = f"four-bar through {len(pts)} points, synthesised by cadgen synth (seed {spec.seed})"
    data = _design_data(spec, crank=y[0], coupler=y[1], walker=y[2], ground=y[3],
                        branch=prob.branch, tracer=(y[4], y[5]),
                        start_deg=math.degrees(th.min()), end_deg=math.degrees(th.max()),
                        description=desc)
    fig = _verify(spec, data, check_line=False)
    from ..design.schema import from_dict
    fb = from_dict(data).mechanism()
    X = fb.tracer_path(th)
    fig["max_point_error_mm"] = float(np.max(np.abs(X - pts)))
    fig["point_crank_deg"] = [float(v) for v in np.degrees(th)]
    fig["evaluations"] = res["evaluations"]
    fig["search_seconds"] = round(res["seconds"], 3)
    return Outcome(data=data, figures=fig, header=_header(spec, fig))


def _run_rau(spec: Spec) -> Outcome:
    from ..kinematics.joint_play import fourbar_play
    from .line import rau
    p = spec.rau
    clr = p.get("clearance")
    try:
        r = rau(ring_radius=p["ring_radius"], e=p["e"], vertex=p["vertex"],
                tracer_angle=None if p["tracer_angle_deg"] is None else math.radians(p["tracer_angle_deg"]),
                tolerance=p["tolerance"],
                span=None if p["span_deg"] is None else math.radians(p["span_deg"]),
                play=None if clr is None else fourbar_play(clr))
    except ValueError as exc:
        raise DesignError("synthesis.rau", str(exc)) from None
    if r.span <= 0 or r.usable <= 0:
        raise CheckFailed(f"no crank range keeps the deviation{'' if clr is None else ' + joint play'} "
                          f"within {p['tolerance']:g} mm; nothing written")
    desc = (f"Rau's approximate-Cardan four-bar: ring R {r.ring_radius:g} mm, e {r.e:g} mm, "
            f"{r.vertex} vertex; change-point linkage, one branch from the design pose"
            + ("" if clr is None else f"; interval by line deviation + joint play of "
               f"{clr:g} mm radial clearance <= {p['tolerance']:g} mm"))
    data = _design_data(spec, ground=r.ground, crank=r.crank, coupler=r.coupler, walker=r.walker,
                        branch=r.branch, tracer=r.tracer, start_deg=math.degrees(r.start),
                        end_deg=math.degrees(r.end), description=desc)
    fig = _verify(spec, data, check_line=False)
    fig.update(rau={"ring_radius_mm": r.ring_radius, "planet_radius_mm": r.ring_radius / 2,
                    "e_mm": r.e, "vertex": r.vertex, "tracer_angle_deg": math.degrees(r.tracer_angle),
                    "design_crank_deg": math.degrees(r.design_crank),
                    "usable_span_deg": math.degrees(r.span if r.play is None else r.usable),
                    "branch_limit_deg": math.degrees(r.branch_limit),
                    "cardan_line_deviation_mm": r.line_deviation,
                    "cardan_position_deviation_mm": r.position_deviation,
                    "tolerance_mm": r.tolerance, "cardan_tracer_mm": list(r.cardan_tracer),
                    "rotation_deg": math.degrees(r.rotation)})
    if clr is not None:
        fig["rau"].update(clearance_mm=clr, joint_play_mm=r.play,
                          interval_from_design_pose_deg=[math.degrees(r.start_offset),
                                                         math.degrees(r.span)],
                          interval_deg=math.degrees(r.usable),
                          joint_play_deviation_mm=r.play_deviation,
                          deviation_plus_play_mm=r.budget)
    if p["ring_teeth"] is not None:
        fig["rau"].update(ring_teeth=p["ring_teeth"], module=p["module"])
    return Outcome(data=data, figures=fig, header=_header(spec, fig))


def _run_ball(spec: Spec, cb=None) -> Outcome:
    """Tracer at Ball's point of the pose; proportions and pose searched (kinematics.synthesis
    .ball_search); the design's motion interval is the window centred on the pose."""
    from .line import LineProblem, ball_search
    bl, c = spec.ball, spec.constraints
    crank_mm = c["fixed"].get("crank")
    win = bl["window_deg"]
    tr = c["transmission"]
    fixed = {n: v for n, v in c["fixed"].items() if n != "crank"}
    prob = LineProblem(window=math.radians(win) if win is not None else math.pi, start=None,
                       family="general", branch=1 if spec.branch == "open" else -1,
                       ratio_bounds=dict(c["ratio_bounds"]), tracer_radius=c["tracer_radius"],
                       stroke=bl["stroke"], mm_bounds=dict(c["bounds"]), fixed=fixed,
                       min_transmission=None if tr is None else math.radians(tr[0]),
                       max_transmission=None if tr is None else math.radians(tr[1]),
                       transmission_full_turn=c["transmission_over"] == "turn",
                       crank_rotates=c["crank_rotates"], footprint=c["footprint"],
                       max_velocity_variation=c["max_velocity_variation"], samples=spec.samples)
    pose = None if bl["pose_deg"] is None else math.radians(bl["pose_deg"])
    res = ball_search(prob, pose=pose, crank_mm=None if win is not None else crank_mm,
                      seed=spec.seed, maxiter=spec.maxiter, popsize=spec.popsize, progress=cb)
    if res is None:
        raise CheckFailed("the search ended without a feasible Ball's-point design; nothing "
                          "written (loosen the constraints, widen the bounds or the window)")
    s = res.scale
    w = res.tracer * s
    desc = (f"Ball's-point four-bar synthesised by cadgen synth (ball, seed {spec.seed}): tracer at "
            f"Ball's point of crank {math.degrees(res.pose):.4f} deg, stroke {bl['stroke']:g} mm")
    half = math.degrees(res.window) / 2
    data = _design_data(spec, ground=res.d * s, crank=res.a * s, coupler=res.b * s,
                        walker=res.c * s, branch=prob.branch, tracer=(w.real, w.imag),
                        start_deg=math.degrees(res.pose) - half,
                        end_deg=math.degrees(res.pose) + half, description=desc)
    fig = _verify(spec, data, check_line=False)
    bad = []
    if abs(fig["stroke_mm"] - bl["stroke"]) > 0.01 * bl["stroke"]:
        bad.append(f"stroke {fig['stroke_mm']:.6g} mm is not within 1 % of {bl['stroke']:g} mm")
    tol = spec.line["tolerance"] if spec.line else None
    if tol is not None and fig["zone_width_mm"] > tol:
        bad.append(f"straightness {fig['zone_width_mm']:.6g} mm exceeds the tolerance {tol:g} mm")
    if bad:
        raise CheckFailed("the search ended without a feasible design (" + "; ".join(bad) +
                          "); nothing written")
    fig["ball"] = {"pose_deg": math.degrees(res.pose), "window_deg": math.degrees(res.window),
                   "ratios": {"coupler": res.b, "walker": res.c, "ground": res.d},
                   "search_ratio_percent": 100 * res.ratio, "evaluations": res.evaluations,
                   "search_seconds": round(res.seconds, 3),
                   "bounds": {k: list(v) for k, v in c["ratio_bounds"].items()},
                   "tracer_radius_crank_lengths": c["tracer_radius"]}
    return Outcome(data=data, figures=fig, header=_header(spec, fig))


def _free_half_window(r, limit_deg: float) -> float:
    """Largest half window (deg, <= limit) around the design pose that stays assembled and
    crosses no toggle (bisection on FourBar.check_interval), less 5 %."""
    fb = r.fourbar()
    th = r.design_crank

    def ok(h):
        try:
            fb.check_interval(th - math.radians(h), th + math.radians(h))
            return True
        except ValueError:
            return False
    if ok(limit_deg):
        return limit_deg
    lo, hi = 0.0, limit_deg
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return 0.95 * lo


def _run_positions(spec: Spec) -> Outcome:
    """Synthesis from infinitely close positions; the result is verified on the FourBar solver:
    both wanted points pass through their points with their tangents (and, for three
    infinitely close positions, their curvature) at the design pose; position 3 is reached."""
    import numpy as np

    from .line import positions
    ps = spec.positions
    pa, pb = ps["point_a"], ps["point_b"]
    try:
        r = positions(at=(pa["at"], pb["at"]), tangent=(pa["tangent"], pb["tangent"]),
                      centre=(pa["centre"], pb["centre"]), joint=(pa["joint"], pb["joint"]),
                      pivot=(pa["pivot"], pb["pivot"]), third=ps["third"], finite=ps["finite"],
                      tracer=ps["tracer"])
    except ValueError as exc:
        key, _, msg = str(exc).partition(": ")
        raise DesignError(f"synthesis.positions.{key}", msg) from None
    th0 = math.degrees(r.design_crank)
    if ps["third"] == "finite":
        d3 = (math.degrees(r.crank3) - th0 + 180.0) % 360.0 - 180.0
        lo, hi = min(th0, th0 + d3), max(th0, th0 + d3)
    else:
        half = ps["window_deg"] / 2 if ps["window_deg"] is not None else _free_half_window(r, 10.0)
        if half <= 0:
            raise CheckFailed("the design pose is at a toggle or change point of the constructed "
                              "four-bar: no motion interval around it; nothing written")
        lo, hi = th0 - half, th0 + half
    desc = (f"four-bar from {'two infinitely close positions and a finite third' if ps['third'] == 'finite' else 'three infinitely close positions'}"
            f" (cadgen synth positions); design pose at crank {th0:.4f} deg")
    data = _design_data(spec, ground=r.ground, crank=r.crank, coupler=r.coupler, walker=r.walker,
                        branch=r.branch, tracer=r.tracer, start_deg=lo, end_deg=hi,
                        description=desc)
    fig = _verify(spec, data, check_line=False)
    # independent check on the FourBar solver (the design as written, rounded lengths)
    from ..design.schema import from_dict
    fb = from_dict(data).mechanism()
    m = fb.motion(np.array([r.design_crank]))
    if not m.regular[0]:
        raise CheckFailed("the design pose is a toggle or change point of the constructed "
                          "four-bar (its joints are collinear there): velocities are undefined; "
                          "move a pivot or joint; nothing written")
    bad, checks = [], {}
    scale = max(abs(pa["at"] - pb["at"]), 1.0)
    for key, p in (("a", pa), ("b", pb)):
        pm = m.point(r.uv(p["at"]))
        X = complex(r.to_world(pm.position)[0])
        v = complex(r.frame * pm.velocity[0])
        tan = complex(math.cos(p["tangent"]), math.sin(p["tangent"]))
        ang = math.degrees(math.asin(max(-1.0, min(1.0, (np.conj(tan) * v).imag / abs(v)))))
        kap = float(pm.curvature[0])
        ch = {"position_error_mm": abs(X - p["at"]), "tangent_error_deg": abs(ang),
              "curvature_per_mm": kap, "moves_along_tangent": bool((np.conj(tan) * v).real > 0)}
        if ch["position_error_mm"] > 1e-6 * scale:
            bad.append(f"point {key} is {ch['position_error_mm']:.3g} mm off its point")
        if ch["tangent_error_deg"] > 1e-6:
            bad.append(f"point {key}'s path leaves its tangent by {ch['tangent_error_deg']:.3g} deg")
        if ps["third"] == "infinitesimal":
            want = 0.0 if p["radius"] is None else 1.0 / p["radius"]
            # signed curvature is relative to the direction of travel
            got = kap if ch["moves_along_tangent"] else -kap
            ch["wanted_curvature_per_mm"] = want
            if abs(got - want) > 1e-6 / scale:
                bad.append(f"point {key}'s path curvature {got:.6g} /mm is not {want:.6g} /mm")
        checks[key] = ch
    if ps["third"] == "finite":
        A3, B3, ok = fb.positions(np.array([r.crank3]))
        A3w, B3w = complex(r.to_world(A3)[0]), complex(r.to_world(B3)[0])
        e3 = max(abs(A3w - ps["finite"][0]), abs(B3w - ps["finite"][1])) if ok[0] else math.inf
        checks["position3_error_mm"] = e3
        if not e3 <= 1e-6 * scale:
            bad.append("position 3 is not reached on the assembly branch of the design pose "
                       "(it lies on the other branch)")
    if bad:
        raise CheckFailed("the constructed four-bar fails its check (" + "; ".join(bad) +
                          "); nothing written")
    fig["positions"] = {
        "third": ps["third"], "design_crank_deg": th0,
        "pole_mm": [r.P.real, r.P.imag],
        "pivot_a_mm": [r.A0.real, r.A0.imag], "pivot_b_mm": [r.B0.real, r.B0.imag],
        "joint_a_mm": [r.JA.real, r.JA.imag], "joint_b_mm": [r.JB.real, r.JB.imag],
        "turning_circle_diameter_mm": r.d_w,
        "inflection_pole_mm": None if r.W is None else [r.W.real, r.W.imag],
        "frame_rotation_deg": math.degrees(math.atan2(r.frame.imag, r.frame.real)),
        "tracer_point": r.tracer_key, "checks": checks}
    return Outcome(data=data, figures=fig, header=_header(spec, fig))


def _header(spec: Spec, fig: dict) -> list[str]:
    lines = [f"Synthesised by `cadgen synth` (method {spec.method}, seed {spec.seed})"
             + (f" from {Path(spec.source).name}" if spec.source else "") + "."]
    if fig.get("zone_width_mm") is not None:
        lines.append(f"Re-analysed: zone {fig['zone_width_mm']:.6g} mm over a stroke of "
                     f"{fig['stroke_mm']:.6g} mm ({fig['straightness_per_stroke_percent']:.6g} %), "
                     f"transmission {fig['transmission_deg'][0]:.3f}..{fig['transmission_deg'][1]:.3f} deg, "
                     f"{fig['classification']}.")
    if "ball" in fig:
        lines.append(f"Ball's point of crank {fig['ball']['pose_deg']:.4f} deg; window "
                     f"{fig['ball']['window_deg']:.4f} deg centred on it.")
    if "rau" in fig:
        ra = fig["rau"]
        if "clearance_mm" in ra:
            i0, i1 = ra["interval_from_design_pose_deg"]
            lines.append(f"Rau: usable {ra['usable_span_deg']:.3f} deg of crank, {i0:.3f}..{i1:.3f} deg "
                         f"past the change point; line deviation {ra['cardan_line_deviation_mm']:.4g} mm, "
                         f"joint play ({ra['clearance_mm']:g} mm radial clearance) "
                         f"{ra['joint_play_deviation_mm']:.4g} mm, deviation + play <= "
                         f"{ra['deviation_plus_play_mm']:.4g} mm.")
        else:
            lines.append(f"Rau: usable span {ra['usable_span_deg']:.3f} deg of crank from the change "
                         f"point; deviation from the exact Cardan line {ra['cardan_line_deviation_mm']:.4g} mm.")
    if "positions" in fig:
        po = fig["positions"]
        lines.append(f"Positions ({po['third']}): design pose crank {po['design_crank_deg']:.4f} deg; "
                     f"world pivots A0 ({po['pivot_a_mm'][0]:.6g}, {po['pivot_a_mm'][1]:.6g}), "
                     f"B0 ({po['pivot_b_mm'][0]:.6g}, {po['pivot_b_mm'][1]:.6g}) mm; frame rotated "
                     f"{po['frame_rotation_deg']:.4f} deg.")
    if "max_point_error_mm" in fig:
        lines.append(f"Largest distance to the target points {fig['max_point_error_mm']:.6g} mm.")
    return lines


def dump_design(data: dict, header: list[str]) -> str:
    import tomli_w
    body = tomli_w.dumps(data)
    return "".join(f"# {h}\n" for h in header) + body

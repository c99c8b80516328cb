"""cadgen analyze DESIGN [--at DEG]... [--samples N] [--json]"""
from __future__ import annotations

import json

HELP = "kinematic analysis: poles, circles, curvature, straightness, transmission angle"


def add_arguments(p) -> None:
    p.add_argument("design", help="design TOML file")
    p.add_argument("--at", type=float, action="append", default=[], metavar="DEG",
                   help="crank angle (deg) for the full pole geometry; repeatable")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="path samples over the motion interval (also used for straightness)")
    p.add_argument("--within", type=float, default=None, metavar="MM",
                   help="also report the longest crank interval whose path stays within this "
                        "minimum-zone straightness (mm)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args) -> int:
    import math

    from ..api import analyze, design_warnings, envelope, load_design
    from ..errors import DesignError
    for a in args.at:
        if not math.isfinite(a):
            raise DesignError("--at", f"must be a finite crank angle in degrees, got {a}")
    design = load_design(args.design, args.overrides)
    res = analyze(design, at=args.at, samples=args.samples, within=args.within)
    d = res.to_dict()
    d["envelope"] = envelope(design)
    d["warnings"] = design_warnings(design)
    if args.json:
        print(json.dumps(d, indent=1, allow_nan=False))
    else:
        print(format_table(d))
    return 0


def _deg(a: float) -> float:
    """A crank angle in [0, 360) deg (an interval's end is its start + its span)."""
    r = a % 360.0
    return 0.0 if r >= 360.0 - 1e-9 else r


def _p(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_p(x, nd) for x in v) + ")"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def format_table(d: dict) -> str:
    lines = [f"{d['name']} ({d['kind']})"]
    if d["kind"] == "fourbar":
        c = d["classification"]
        L = d["lengths"]
        lines.append(f"  links   ground {L['ground']} crank {L['crank']} coupler {L['coupler']} "
                     f"walker {L['walker']} mm, branch {L['branch']}, tracer (u, v) {_p(L['tracer'])}")
        lines.append(f"  class   {c['class']} (Barker {c['barker']}), Grashof {c['grashof']}, "
                     f"change point {c['change_point']}")
        t = d["transmission_angle_deg"]
        lines.append(f"  transmission angle  min {t['min']:.2f} deg at crank {t['min_at_deg']:.2f}, "
                     f"max {t['max']:.2f} deg at crank {t['max_at_deg']:.2f}")
        lines.append("  crank range  " + ", ".join(f"{_deg(a):.2f}..{_deg(a) + b - a:.2f}"
                                                   for a, b in d["crank_ranges_deg"])
                     + " deg")
        if d["limit_positions"]:
            lp = d["limit_positions"]
            lines.append(f"  walker limits at crank {lp['extended_deg']:.2f} (extended), "
                         f"{lp['folded_deg']:.2f} (folded) deg; time ratio {lp['time_ratio']:.4f}")
        for e in d["events_in_interval"]:
            lines.append(f"  event   {e['kind']} at crank {e['crank_deg']:.3f} deg ({e['detail']})")
    else:
        g, e = d["gears"], d["ellipse"]
        lines.append(f"  gears   ring {g['ring_teeth']} / planet {g['planet_teeth']} teeth, module "
                     f"{g['module']}, pitch radii R {g['ring_pitch_radius']} r {g['planet_pitch_radius']} mm")
        lines.append("  tracer path  " + ("straight diameter" if e["straight"] else "ellipse") +
                     f", semi-axes {e['semi_major']:.4f} / {e['semi_minor']:.4f} mm, "
                     f"major axis at {e['major_angle_deg']:.2f} deg")
    s = d["straightness"]
    vv = s.get("velocity_variation")
    lines.append(f"  straightness over {s['interval_deg'][0]}..{s['interval_deg'][1]} deg "
                 f"({s['samples']} samples): zone {s['zone_width']:.6g} mm, stroke {s['stroke']:.4f} mm, "
                 f"velocity variation {_p(vv, 4)}")
    if "longest_within" in d:
        lw = d["longest_within"]
        a0 = _deg(lw["start_deg"])
        lines.append(f"  longest interval within {lw['tolerance']} mm: crank {a0:.3f}.."
                     f"{a0 + lw['span_deg']:.3f} deg ({lw['span_deg']:.3f} deg), zone {lw['width']:.6g} mm, "
                     f"stroke {lw['stroke']:.4f} mm")
    tc = d["turning_circle"]
    inf_at = tc.get("infinite_at_deg") or []
    top = (f"infinite at crank {', '.join(f'{_deg(a):.2f}' for a in inf_at)} deg (the coupler "
           "translates there)" if inf_at else f"{_p(tc['max'])} mm")
    lines.append(f"  turning circle d_w over the interval: min {_p(tc['min'])} mm, max {top}; "
                 + ", ".join(f"{x['kind']} {x['d_w']:.3f} at {_deg(x['crank_deg']):.2f} deg"
                             for x in tc["extrema"]))
    if "envelope" in d:
        lines += envelope_lines(d["envelope"])
    for w in d.get("warnings", []):
        lines.append(f"  warning: {w}")
    for pose in d["poses"]:
        lines.append(f"  at crank {pose['crank_deg']} deg  [{pose['state']}]")
        tr = pose["tracer"]
        rows = [("tracer", tr["position"]), ("velocity", tr["velocity"]),
                ("acceleration", tr["acceleration"]), ("radius of curvature", tr["radius_of_curvature"]),
                ("curvature centre", tr["curvature_center"]), ("velocity pole P", pose["velocity_pole"])]
        if "relative_pole" in pose:
            rows.append(("relative pole Q", pose["relative_pole"]))
        ic = pose["inflection_circle"]
        tc2 = pose["tangential_circle"]
        rows += [("pole tangent t", pose["pole_tangent"]), ("pole normal n", pose["pole_normal"]),
                 ("inflection circle", None if ic is None else f"centre {_p(ic['center'])} d_w {_p(ic['diameter'])}"),
                 ("inflection pole W", pose["inflection_pole"]),
                 ("tangential circle", None if tc2 is None else f"centre {_p(tc2['center'])} d_t {_p(tc2['diameter'])}"),
                 ("acceleration pole J", pose["acceleration_pole"]), ("Ball's point U", pose["ball_point"])]
        for k, v in rows:
            lines.append(f"    {k:<22} {_p(v) if not isinstance(v, str) else v}")
    return "\n".join(lines)


def envelope_lines(env: dict, indent: str = "  ") -> list[str]:
    """The swept envelope of every part, the plate it needs and, with a plate, how it sits."""
    out = []
    for name, p in env["parts"].items():
        b = p["box_mm"]
        out.append(f"{indent}envelope {name:<13} x {b[0]:.2f}..{b[2]:.2f}  y {b[1]:.2f}..{b[3]:.2f} mm"
                   + ("" if p["moving"] else " (fixed)"))
    n = env["plate_needed"]
    out.append(f"{indent}plate needed {n['width_mm']:.1f} x {n['height_mm']:.1f} mm (turned "
               f"{n['angle_deg']:g} deg, margin {n['margin_mm']:g} mm, + "
               f"{env['between_samples_mm']:.3f} mm between-samples bound over {env['poses']} poses)")
    pl = env.get("plate")
    if pl:
        s = pl["edge_slack_mm"]
        out.append(f"{indent}plate {pl['width_mm']:g} x {pl['height_mm']:g} mm: "
                   f"{'fits' if pl['fits'] else 'DOES NOT FIT'}; slack left {s['left']:.2f}, "
                   f"bottom {s['bottom']:.2f}, right {s['right']:.2f}, top {s['top']:.2f} mm")
        for k in pl["keepouts"]:
            out.append(f"{indent}  keep-out {k['keepout']}: clearance {k['clearance_mm']:.2f} mm "
                       f"({k['part']})")
    return out

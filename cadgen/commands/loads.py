"""cadgen loads DESIGN [--poses N] [--json] [-o out/] [--min-safety S]"""
from __future__ import annotations

import json

HELP = ("loads and strength at the [load] speed: joint forces, input torque and power, shaking, "
        "flywheel, tooth forces, safety of pins, links, teeth, shaft and drive (exit 1 if a "
        "safety is below --min-safety / checks.min_safety)")


def add_arguments(p) -> None:
    p.add_argument("design", help="design TOML file")
    p.add_argument("--poses", type=int, default=None, metavar="N",
                   help="crank angles over the cycle (default 720: a full turn, or the design "
                        "interval when the crank does not turn fully)")
    p.add_argument("-o", "--out", default="out", metavar="DIR",
                   help="output folder whose part cache gives the built parts' masses (default "
                        "out/; parts not built there are estimated without CAD)")
    p.add_argument("--min-safety", type=float, default=None, metavar="S",
                   help="required least safety (default checks.min_safety; 0 rates only)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (with the "
                                                       "per-pose torque and joint forces)")


def run(args) -> int:
    import math

    from ..api import analyze_loads, load_design
    from ..errors import CheckFailed, DesignError
    if args.poses is not None and not 2 <= args.poses <= 100000:
        raise DesignError("--poses", f"must be in 2..100000, got {args.poses}")
    if args.min_safety is not None and not (math.isfinite(args.min_safety) and args.min_safety >= 0):
        raise DesignError("--min-safety", f"must be a number >= 0, got {args.min_safety}")
    design = load_design(args.design, args.overrides)
    res = analyze_loads(design, args.out, samples=args.poses, min_safety=args.min_safety)
    d = res.to_dict(series=args.json)
    if args.json:
        print(json.dumps(d, indent=1, allow_nan=False))
    else:
        print(format_table(d))
    bad = [v for v in res.verdicts if not v.passed] if res.required > 0 else []
    if bad:
        raise CheckFailed(f"{len(bad)} strength verdict(s) below safety {res.required:g}; least "
                          f"{d['least_safety']:.3g} ({d['governs']})")
    return 0


def _g(x, nd=4):
    return "-" if x is None else f"{x:.{nd}g}"


def format_table(d: dict) -> str:
    c = d["cycle"]
    lines = [f"{d['name']} ({d['kind']}) at {d['crank_speed_rpm']:g} rpm over "
             f"{'a full turn' if d['full_turn'] else 'the design interval'} ({d['poses']} poses); "
             f"masses: {sum(v == 'solid' for v in d['mass_source'].values())} from built solids, "
             f"{sum(v == 'estimate' for v in d['mass_source'].values())} estimated"]
    lines.append(f"  input torque  peak {_g(c['torque_peak_Nm'])} N m, mean {_g(c['torque_mean_Nm'])} N m; "
                 f"power peak {_g(c['power_peak_W'])} W, mean {_g(c['power_mean_W'])} W")
    if c.get("energy_fluctuation_J") is not None:
        lines.append(f"  flywheel      energy fluctuation {_g(c['energy_fluctuation_J'])} J -> "
                     f"{_g(c['flywheel_kg_m2'])} kg m^2 for the design's coefficient; the linkage alone: "
                     f"speed fluctuation about {_g(c['own_speed_fluctuation'], 3)}")
    sh = d["shaking"]
    lines.append(f"  shaking       force {_g(sh['force_max_N'])} N, moment {_g(sh['moment_max_Nm'])} N m (peaks)")
    for j, v in d["joints"].items():
        lines.append(f"  joint {j:<6}  {v['max_N']:10.4g} N max at crank {v['at_deg']:6.1f} deg (mean {v['mean_N']:.4g} N)")
    if "tooth" in d:
        t = d["tooth"]
        lines.append(f"  teeth         tangential {_g(t['tangential_max_N'])} N, radial {_g(t['radial_max_N'])} N"
                     + (f"; load reverses at {', '.join(f'{x:.1f}' for x in t['flank_reversals_deg'])} deg"
                        if t["flank_reversals_deg"] else ""))
    lines.append(f"  {'element':<24} {'part':<14} {'mode':<18} {'peak':>10} {'unit':<8} {'at deg':>7} "
                 f"{'static':>8} {'fatigue':>8}")
    for r in d["ratings"]:
        lines.append(f"  {r['element']:<24} {r['part']:<14} {r['mode']:<18} {_g(r['value']):>10} {r['unit']:<8} "
                     f"{_g(r['at_deg'], 4):>7} {_g(r['static_safety'], 3):>8} {_g(r['fatigue_safety'], 3):>8}")
    lines.append(f"  least safety {_g(d['least_safety'], 3)} ({d['governs']})"
                 + (f"; required {d['min_safety']:g}" if d["min_safety"] else ""))
    for v in d["verdicts"]:
        if not v["passed"]:
            lines.append(f"  FAIL {v['message']}")
    for n in d["notes"]:
        lines.append(f"  note: {n}")
    return "\n".join(lines)

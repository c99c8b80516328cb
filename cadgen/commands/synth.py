"""cadgen synth SPEC.toml -o designs/NEW.toml [--method M] [--seed N] [--json]"""
from __future__ import annotations

import json

HELP = "synthesise a straight-line or path four-bar from a [synthesis] spec (optimize, rau, ball, positions)"


def add_arguments(p) -> None:
    p.add_argument("spec", nargs="?", help="synthesis spec TOML file ([synthesis] table)")
    p.add_argument("-o", "--output", help="design file to write (schema 1)")
    p.add_argument("--method", choices=["optimize", "rau", "ball", "positions"], default=None)
    p.add_argument("--seed", type=int, default=None, help="random seed (reproducible runs)")
    p.add_argument("--from-nomogram", nargs="+", default=None, metavar="CHART KEY=VALUE",
                   help="a point read off a nomogram (no spec file), e.g. "
                        "'rau e_over_r=0.25 span_deg=40 vertex=minor R=48' or "
                        "'hoeken ground_over_crank=2.5 coupler_over_crank=3.25 window_deg=140 crank=20'")
    p.add_argument("--json", action="store_true", help="figures as one JSON object on stdout")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(args) -> int:
    from ..api import load_spec, synthesize, synthesize_from_nomogram
    from ..errors import DesignError
    if args.from_nomogram:
        if args.spec:
            raise DesignError("spec", "--from-nomogram takes no spec file (the chart point is the "
                                      "whole input)")
        if args.method is not None or args.seed is not None:
            raise DesignError("--from-nomogram", "--method and --seed do not apply to a chart point")
        chart, *pairs = args.from_nomogram
        out = synthesize_from_nomogram(chart, pairs, output=args.output)
        return _report(args, out, out.data["name"])
    if not args.spec:
        raise DesignError("spec", "is required (a synthesis spec TOML file)")
    spec = load_spec(args.spec, args.overrides, method=args.method, seed=args.seed)
    out = synthesize(spec, progress=not args.no_progress, output=args.output)
    return _report(args, out, spec.name)


def _report(args, out, name) -> int:
    if args.json:
        print(json.dumps({"design": out.data, "figures": out.figures,
                          "output": args.output}, indent=1, allow_nan=False, default=str))
    else:
        f = out.figures
        L = f["lengths_mm"]
        print(f"{name}: {f['method']} -> {args.output or '(not written)'}")
        print(f"  links  crank {L['crank']:.6g} coupler {L['coupler']:.6g} walker {L['walker']:.6g} "
              f"ground {L['ground']:.6g} mm, branch {f['branch']}, tracer "
              f"({f['tracer_mm'][0]:.6g}, {f['tracer_mm'][1]:.6g}) mm")
        print(f"  window {f['window_deg'][0]:.4f}..{f['window_deg'][1]:.4f} deg; {f['classification']}")
        print(f"  straightness {f['zone_width_mm']:.6g} mm over stroke {f['stroke_mm']:.6g} mm "
              f"({f['straightness_per_stroke_percent']:.6g} %); transmission "
              f"{f['transmission_deg'][0]:.3f}..{f['transmission_deg'][1]:.3f} deg; velocity variation "
              f"{f['velocity_variation']:.4g}")
        for h in out.header[2:]:
            print("  " + h)
        if "nomogram" in f:
            print(f"  chart value at this point {f['nomogram']['chart_value_percent']:.6g} %")
        if "max_point_error_mm" in f:
            print(f"  largest distance to the target points {f['max_point_error_mm']:.6g} mm")
    return 0

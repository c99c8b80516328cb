"""cadgen synth SPEC.toml [-o designs/NEW.toml] [--method M] [--seed N] [--starts N] [--time-budget S] [--json]"""
from __future__ import annotations

import json

HELP = "synthesise a straight-line or path four-bar from a [synthesis] spec (optimize, rau, ball, positions)"


def add_arguments(p) -> None:
    p.add_argument("spec", nargs="?", help="synthesis spec TOML file ([synthesis] table)")
    p.add_argument("-o", "--out", "--output", dest="out", metavar="FILE",
                   help="design file to write (schema 1); without it the design is printed on "
                        "stdout (TOML, or inside the --json object)")
    p.add_argument("--method", choices=["optimize", "rau", "ball", "positions"], default=None)
    p.add_argument("--seed", type=int, default=None, help="random seed (reproducible runs)")
    p.add_argument("--from-nomogram", nargs="+", default=None, metavar="CHART KEY=VALUE",
                   help="a point read off a nomogram (no spec file), e.g. "
                        "'rau e_over_r=0.25 span_deg=40 vertex=minor R=48' or "
                        "'hoeken ground_over_crank=2.5 coupler_over_crank=3.25 window_deg=140 crank=20'")
    p.add_argument("--starts", type=int, default=None, metavar="N",
                   help="multi-start: run the search from N seeds (seed, seed+1, ...) and keep the "
                        "best (default synthesis.starts, 4)")
    p.add_argument("--time-budget", type=float, default=None, metavar="S",
                   help="seconds for the multi-start: no new start begins after S s (the first "
                        "always runs; default synthesis.time_budget_s, none)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (also on failure)")
    p.add_argument("--no-progress", action="store_true", help="no progress on stderr")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and no summary (the design or JSON only)")


def run(args) -> int:
    from ..errors import CadgenError, CheckFailed
    try:
        return _run(args)
    except (CheckFailed, CadgenError) as exc:
        _fail_json(args, exc)
        raise


def _run(args) -> int:
    from ..api import load_spec, synthesize, synthesize_from_nomogram
    from ..errors import DesignError
    if args.from_nomogram:
        if args.spec:
            raise DesignError("spec", "--from-nomogram takes no spec file (the chart point is the "
                                      "whole input)")
        for flag, v in (("--method", args.method), ("--seed", args.seed), ("--starts", args.starts),
                        ("--time-budget", args.time_budget)):
            if v is not None:
                raise DesignError(flag, "does not apply to a chart point (--from-nomogram)")
        if args.overrides:
            raise DesignError("--set", "a chart point has no spec keys to override (give the "
                                       "values as KEY=VALUE after the chart name)")
        chart, *pairs = args.from_nomogram
        out = synthesize_from_nomogram(chart, pairs, output=args.out)
        return _report(args, out, out.data["name"])
    if not args.spec:
        raise DesignError("spec", "is required (a synthesis spec TOML file)")
    import math
    if args.starts is not None and not 1 <= args.starts <= 64:
        raise DesignError("--starts", f"must be in 1..64, got {args.starts}")
    if args.time_budget is not None and not (math.isfinite(args.time_budget) and args.time_budget > 0):
        raise DesignError("--time-budget", f"must be > 0 s, got {args.time_budget}")
    spec = load_spec(args.spec, args.overrides, method=args.method, seed=args.seed,
                     starts=args.starts, time_budget=args.time_budget)
    out = synthesize(spec, progress=not (args.no_progress or args.quiet), output=args.out)
    return _report(args, out, spec.name)


def _fail_json(args, exc) -> None:
    """With --json a failure still prints one JSON object: the reason (and the key of a bad
    input, exit 2), the binding requirement and the best compromise (when the search found
    one)."""
    if args.json:
        extra = {"key": exc.key} if getattr(exc, "key", None) else {}
        print(json.dumps({"ok": False, "exit_code": exc.exit_code, "error": str(exc), **extra,
                          **getattr(exc, "details", {})}, indent=1, allow_nan=False, default=str))


def _report(args, out, name) -> int:
    import sys
    if args.json:
        print(json.dumps({"ok": True, "design": out.data, "figures": out.figures,
                          "output": args.out}, indent=1, allow_nan=False, default=str))
        return 0
    if args.out is None:         # the design itself on stdout, the summary on stderr
        from ..api import design_text
        sys.stdout.write(design_text(out))
        if args.quiet:
            return 0
        stream = sys.stderr
    else:
        stream = sys.stdout
    for line in summary_lines(out, name, args.out):
        print(line, file=stream)
    return 0


def summary_lines(out, name, path) -> list[str]:
    f = out.figures
    L = f["lengths_mm"]
    lines = [f"{name}: {f['method']} -> {path or '(stdout)'}",
             f"  links  crank {L['crank']:.6g} coupler {L['coupler']:.6g} walker {L['walker']:.6g} "
             f"ground {L['ground']:.6g} mm, branch {f['branch']}, tracer "
             f"({f['tracer_mm'][0]:.6g}, {f['tracer_mm'][1]:.6g}) mm",
             f"  window {f['window_deg'][0]:.4f}..{f['window_deg'][1]:.4f} deg; {f['classification']}",
             f"  straightness {f['zone_width_mm']:.6g} mm over stroke {f['stroke_mm']:.6g} mm "
             f"({f['straightness_per_stroke_percent']:.6g} %); transmission "
             f"{f['transmission_deg'][0]:.3f}..{f['transmission_deg'][1]:.3f} deg; velocity variation "
             f"{f['velocity_variation']:.4g}"]
    lines += ["  " + h for h in out.header[2:]]
    if "nomogram" in f:
        lines.append(f"  chart value at this point {f['nomogram']['chart_value_percent']:.6g} %")
    if "max_point_error_mm" in f:
        lines.append(f"  largest distance to the target points {f['max_point_error_mm']:.6g} mm")
    lines += [f"  warning: {w}" for w in f.get("warnings", [])]
    return lines

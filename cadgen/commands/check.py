"""cadgen check DESIGN... [--poses N] [--json] [--junit FILE] [-o out/] [--no-plot]"""
from __future__ import annotations

import json

HELP = ("assembled-motion validation: interference, clearance, pin fits, gear backlash, tracer "
        "path, transmission angle, watertight meshes, tracer error budget (exit 1 if any fails)")


def add_arguments(p) -> None:
    p.add_argument("design", nargs="+", help="design TOML file(s)")
    p.add_argument("--poses", type=int, default=None, metavar="N",
                   help="sampled poses (default checks.samples, 360: a full turn, or the design "
                        "interval when the crank does not turn fully)")
    p.add_argument("-o", "--out", "--output", dest="out", default="out", metavar="DIR",
                   help="output folder (default out/): parts from DIR/.cache/, the results into "
                        "DIR/<name>/check.json and check.svg")
    p.add_argument("--json", action="store_true", help="print the reports as JSON")
    p.add_argument("--junit", metavar="FILE", help="also write JUnit XML (one test case per check "
                                                   "per pair)")
    p.add_argument("--no-plot", action="store_true", help="do not write check.svg")
    p.add_argument("--no-cache", action="store_true", help="rebuild the parts' meshes")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress on stderr (a bar on a terminal, else one line per stage)")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and a one-line summary")


def run(args) -> int:
    """Check every design given. A design that cannot be read or laid out (bad key, missing
    file, layout rule) is reported on one line and becomes an error test case in the JUnit file;
    the other designs are still checked. Exit 2 if any input was bad, else 1 if any check
    failed, else 0."""
    import sys
    from pathlib import Path

    from ..api import check, check_inputs, check_poses, load_design, write_junit
    from ..errors import CadgenError, CheckFailed
    check_poses(args.poses)
    designs, errors = [], []
    for p in args.design:  # every input read first: the bad ones are named before any check
        try:
            d = load_design(p, args.overrides)
            check_inputs(d, poses=args.poses)  # layout errors (hardware.pin_protrusion, ...)
        except CadgenError as exc:
            if len(args.design) == 1:      # one input: its own one-line error, exit 2
                if args.junit:
                    write_junit([], Path(args.junit), errors=[(str(p), str(exc))])
                raise
            errors.append((str(p), str(exc)))
            print(f"cadgen: {p}: {exc}", file=sys.stderr)
            continue
        designs.append(d)
    reports = []
    from .progress import Stages
    for d in designs:
        stages = Stages(f"check {d.name}", quiet=args.quiet or args.no_progress or args.json)
        try:
            r = check(d, args.out, poses=args.poses, cache=not args.no_cache,
                      plot=not args.no_plot, progress=stages)
        finally:
            stages.close()
        folder = Path(args.out) / d.name
        reports.append(r)
        if not args.json:
            s = _summary(r, folder)
            print(s.splitlines()[0] if args.quiet else s)
    if args.junit:
        write_junit(reports, Path(args.junit), errors=errors)
    if args.json:
        out = [r.to_dict() for r in reports]
        print(json.dumps(out[0] if len(out) == 1 else out, indent=1, allow_nan=False))
    bad = [r.name for r in reports if not r.passed]
    if errors:
        raise CadgenError(f"{len(errors)} of {len(args.design)} design(s) could not be checked: "
                          + ", ".join(e[0] for e in errors)
                          + (f"; {len(bad)} checked design(s) fail: {', '.join(bad)}" if bad else ""))
    if bad:
        raise CheckFailed(f"{len(bad)} of {len(reports)} design(s) fail: {', '.join(bad)}")
    return 0


def _summary(r, folder) -> str:
    n = len(r.verdicts)
    f = r.failures()
    head = (f"{r.name}: {'PASS' if not f else 'FAIL'}  {n - len(f)}/{n} checks hold over "
            f"{len(r.poses_deg)} poses [{r.timings['total_s']:.2f} s] -> {folder}/check.json")
    lines = [head]
    tb = r.info.get("tracer_budget")
    if tb:
        st = tb["statistical"]
        lines.append(f"  tracer: straightness {tb['zone_mm']:.4g} mm + 2 x {tb['normal_max_mm']:.4g} mm "
                     f"joint play (least material) = {tb['clearance_worst_case_mm']:.4g} mm, with the "
                     f"centre-distance tolerance {tb['worst_case_mm']:.4g} mm worst case; "
                     f"statistical {st['three_sigma_mm']:.4g} mm (mean + 3 sigma), RSS "
                     f"{tb['rss_mm']:.4g} mm; over {tb['interval_deg'][0]:g}..{tb['interval_deg'][1]:g} deg")
    bl = r.info.get("backlash")
    if bl:
        v = r.verdict("backlash", "ring|planet")
        line = (f"  backlash (involute): {_g(v.value)}..{_g(v.detail['max_mm'])} mm over the centre "
                f"distance +/- {v.detail['center_distance_tol_mm']:g} mm (designed {v.detail['designed_mm']:g})")
        if "mesh" in bl:
            m = r.verdict("backlash_mesh", "ring|planet").detail
            line += (f"; on the meshes {_g(m['min_mm'])}..{_g(m['max_mm'])} mm "
                     f"(+/- {m['uncertainty_mm']:.3g})")
        lines.append(line)
    for v in f:
        bands = ", ".join(f"{a:g}..{b:g}" for a, b in v.fail_bands[:4])
        lines.append(f"  FAIL {v.check} {v.subject}: {v.message}" + (f"  [bands {bands} deg]" if bands else ""))
    return "\n".join(lines)


def _g(x) -> str:
    import math
    return "none (teeth touch)" if x is None or not math.isfinite(x) else f"{x:.4g}"

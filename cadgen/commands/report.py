"""cadgen report DESIGN [-o out/] [--at DEG] [--no-build] [--no-check] [--poses N] [--no-cache]"""
from __future__ import annotations

HELP = ("one self-contained HTML report (mechanism with its pole geometry over a crank slider, "
        "3D assembly, path, transmission angle, speed, clearance curves, BOM, verdicts) and an "
        "SVG animation into OUT/<name>/; runs build and check first (exit 1 if the check fails)")


def add_arguments(p) -> None:
    p.add_argument("design", help="design TOML file")
    p.add_argument("-o", "--out", "--output", dest="out", default="out", metavar="DIR",
                   help="output folder (default out/): DIR/<name>/report.html and animation.svg")
    p.add_argument("--at", type=float, default=None, metavar="DEG",
                   help="crank angle the page opens at (default the middle of the motion interval; "
                        "snapped to the nearest slider pose)")
    p.add_argument("--no-build", action="store_true",
                   help="do not run cadgen build: use the BOM and STL files already in DIR/<name>/ "
                        "(no 3D view and no BOM if there are none)")
    p.add_argument("--no-check", action="store_true",
                   help="do not run cadgen check: the report says so (with --no-build an existing "
                        "check.json is shown, marked as read from disk)")
    p.add_argument("--poses", type=int, default=None, metavar="N",
                   help="poses for the check (default checks.samples)")
    p.add_argument("--no-cache", action="store_true", help="rebuild the parts' meshes")
    p.add_argument("--no-animation", action="store_true", help="do not write animation.svg")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress on stderr (a bar on a terminal, else one line per stage)")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and no stage lines on stderr")


def run(args) -> int:
    import sys

    from ..api import check_poses, load_design, report
    from ..errors import CheckFailed, DesignError
    check_poses(args.poses)
    if args.no_check and args.poses is not None:
        raise DesignError("--poses", "applies to the check, and --no-check skips it")
    if args.no_build and args.no_check and args.no_cache:
        raise DesignError("--no-cache", "applies to the build and the check, and --no-build "
                                        "--no-check skip both")
    if args.at is not None and not (-1e6 < args.at < 1e6):
        raise DesignError("--at", f"must be a crank angle in degrees, got {args.at}")
    from .progress import Stages
    design = load_design(args.design, args.overrides)
    stages = Stages(f"report {design.name}", quiet=args.quiet or args.no_progress)
    try:
        res, crep = report(design, args.out, build=not args.no_build, check=not args.no_check,
                           cache=not args.no_cache, at_deg=args.at, poses=args.poses,
                           animation=not args.no_animation, progress=stages,
                           log=None if args.quiet else lambda s: print(s, file=sys.stderr,
                                                                       flush=True))
    finally:
        stages.close()
    print(f"{design.name}: report -> {res.path} ({res.bytes / 1e6:.2f} MB, {res.frames} poses, "
          f"opens at {res.start_deg:g} deg) [{res.timings['total_s']:.2f} s]"
          + (f"; animation -> {res.animation}" if res.animation else ""))
    if crep is not None and not crep.passed:
        raise CheckFailed(f"the report is written, but the check fails: "
                          f"{', '.join(f'{v.check} {v.subject}' for v in crep.failures()[:5])}")
    return 0

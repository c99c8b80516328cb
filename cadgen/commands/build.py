"""cadgen build DESIGN [-o out/] [--format step,stl,3mf,dxf,svg] [--no-cache] [--json]"""
from __future__ import annotations

import json

from ..api import FORMATS

HELP = "build the parts: STEP, STL, 3MF, DXF, SVG, BOM and manifest into OUT/<name>/"


def add_arguments(p) -> None:
    p.add_argument("design", help="design TOML file")
    p.add_argument("-o", "--out", "--output", dest="out", default="out", metavar="DIR",
                   help="output folder (default out/); the parts go to DIR/<name>/")
    p.add_argument("--format", default=",".join(FORMATS), metavar="LIST",
                   help="comma-separated formats from step,stl,3mf,dxf,svg (default all)")
    p.add_argument("--no-cache", action="store_true",
                   help="rebuild every part (ignore and do not fill DIR/.cache/)")
    p.add_argument("--json", action="store_true", help="print the build summary as JSON")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress on stderr (a bar on a terminal, else one line per stage)")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="no progress and a one-line summary")


def run(args) -> int:
    from ..api import build, load_design
    from .progress import Stages
    design = load_design(args.design, args.overrides)
    stages = Stages(f"build {design.name}", quiet=args.quiet or args.no_progress or args.json)
    try:
        res = build(design, args.out, args.format.split(","), cache=not args.no_cache,
                    progress=stages)
    finally:
        stages.close()
    if args.json:
        d = res.to_dict()
        d["items"] = [{"item": i.name, "quantity": i.quantity, "volume_mm3": i.props["volume"]}
                      for i in res.items]
        from ..api import envelope
        d["envelope"] = envelope(design)
        print(json.dumps(d, indent=1))
        return 0
    print(f"{design.name}: {sum(i.quantity for i in res.items)} parts ({len(res.items)} distinct) "
          f"-> {res.out_dir}/  [{res.timings['total']:.2f} s{', all cached' if res.cached else ''}]")
    if args.quiet:
        return 0
    for i in res.items:
        print(f"  {i.quantity:3d} x {i.name:18s} {i.props['volume']:12.2f} mm^3  {i.description}")
    from ..api import envelope
    from .analyze import envelope_lines
    for line in envelope_lines(envelope(design)):
        print(line)
    for w in res.warnings:
        print(f"  warning: {w}")
    return 0

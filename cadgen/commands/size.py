"""cadgen size DESIGN --safety S -o NEW.toml [--out DIR] [--no-check] [--json]"""
from __future__ import annotations

import json

HELP = ("the smallest standard pin diameter, link thickness and width, shaft and gear module that "
        "meet a least safety everywhere (CAD-free search), then the geometric check of the new "
        "design; writes it to -o (exit 1 if the check fails or an element cannot be sized)")


def add_arguments(p) -> None:
    p.add_argument("design", help="design TOML file")
    p.add_argument("--safety", type=float, required=True, metavar="S",
                   help="required least safety (static and fatigue) of every element")
    p.add_argument("-o", "--output", required=True, metavar="NEW.toml", help="the sized design file")
    p.add_argument("--out", default="out", metavar="DIR",
                   help="output folder of the geometric check's part cache (default out/)")
    p.add_argument("--no-check", action="store_true",
                   help="skip the geometric check of the sized design (no CAD)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args) -> int:
    from pathlib import Path

    from ..api import load_design, size
    from ..errors import CheckFailed, DesignError
    out = Path(args.output)
    if out.exists() and out.is_dir():
        raise DesignError("-o", f"is a directory: {str(out)!r}")
    if not out.parent.is_dir():
        raise DesignError("-o", f"no such folder: {str(out.parent)!r}")
    design = load_design(args.design, args.overrides)
    res = size(design, args.safety, None, out=args.out, check=not args.no_check)
    d = res.to_dict()
    if args.json:
        print(json.dumps(d, indent=1, allow_nan=False))
    else:
        print(f"{d['name']}: least safety {d['least_safety']:.3g} >= {d['required']:g} "
              f"(governs: {d['governs']}) after {d['steps']} steps")
        for k, v in d["sizes"].items():
            o = d["original"].get(k)
            print(f"  {k:<26} {v:g}" + ("" if o == v else f"   (was {o:g})"))
        for u in d["unsizable"]:
            print(f"  not sized here: {u}")
        if d["check"] is not None:
            print(f"  geometric check: {'PASS' if d['check']['passed'] else 'FAIL'}")
            for f in d["check"]["failures"]:
                print(f"    FAIL {f}")
    from ..api import write_text
    write_text(out, res.toml())
    if not res.passed:
        why = ("the geometric check fails" if res.check is not None and not res.check.passed
               else "an element cannot be sized here")
        raise CheckFailed(f"{out} written, but {why}")
    return 0

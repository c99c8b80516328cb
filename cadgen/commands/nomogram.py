"""cadgen nomogram rau|hoeken|euler-savary -o DIR [--window DEG]"""
from __future__ import annotations

#: a chart has no design: ``--set`` is refused, not ignored
TAKES_SET = False

HELP = "draw construction tables (nomograms): Rau, Hoeken family, Euler-Savary (SVG, PNG, CSV)"


def add_arguments(p) -> None:
    p.add_argument("chart", choices=["rau", "hoeken", "euler-savary"])
    p.add_argument("-o", "--out", "--output", dest="out", required=True, metavar="DIR",
                   help="directory for <chart>.csv/.svg/.png (written atomically)")
    p.add_argument("--window", type=float, default=None, metavar="DEG",
                   help="hoeken only: crank window centred on 180 deg (default 140)")


def run(args) -> int:
    import time

    from ..api import nomogram
    from ..errors import DesignError
    if args.window is not None and args.chart != "hoeken":
        raise DesignError("--window", f"applies to the hoeken chart only, not {args.chart}")
    t = time.perf_counter()
    res = nomogram(args.chart, args.out, window_deg=140.0 if args.window is None else args.window)
    print(f"nomogram {args.chart}: {len(res['rows'])} rows in {time.perf_counter() - t:.2f} s")
    for f in res["files"]:
        print(f"  {f}")
    return 0

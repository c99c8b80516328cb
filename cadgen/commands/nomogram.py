"""cadgen nomogram rau|hoeken|euler-savary -o DIR [--window DEG]"""
from __future__ import annotations

HELP = "draw construction tables (nomograms): Rau, Hoeken family, Euler-Savary (SVG, PNG, CSV)"


def add_arguments(p) -> None:
    p.add_argument("chart", choices=["rau", "hoeken", "euler-savary"])
    p.add_argument("-o", "--output", required=True, metavar="DIR",
                   help="directory for <chart>.csv/.svg/.png (written atomically)")
    p.add_argument("--window", type=float, default=140.0, metavar="DEG",
                   help="hoeken: crank window centred on 180 deg (default 140)")


def run(args) -> int:
    import time

    from ..api import nomogram
    t = time.perf_counter()
    res = nomogram(args.chart, args.output, window_deg=args.window)
    print(f"nomogram {args.chart}: {len(res['rows'])} rows in {time.perf_counter() - t:.2f} s")
    for f in res["files"]:
        print(f"  {f}")
    return 0

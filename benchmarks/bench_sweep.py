"""`cadgen sweep` speed (issue 6, part 3).

1. analyze only, 10,000 variants of designs/hoeken.toml (linkage.crank 18..22 x tracer u
   90..110, a 100 x 100 grid), target <= 30 s on this machine: the whole `cadgen sweep` process
   (imports, plan, the local pool over all cores, the CSV, Parquet and summary) from an empty
   output folder, then the same command again (everything reused). Beside it, the reference
   route: `cadgen.load_design` + `cadgen.analyze` per variant in one process (timed on a
   subset and scaled), and the check that the sweep's numbers equal it exactly.
2. build + check, 20 variants of designs/hoeken.toml (crank 19..21 x link width 7..8 mm: every
   variant has its own crank and links), each from an empty output folder (cold part cache):
   one after another (`--jobs 1`, in one process) and on the local pool (all cores), with the
   speed-up; the two tables must be equal.

    .venv/bin/python benchmarks/bench_sweep.py [--skip-build] [--variants-build 20]
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HOEKEN = ROOT / "designs" / "hoeken.toml"
sys.path.insert(0, str(ROOT))


def cli(args: list[str]) -> tuple[float, str]:
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "cadgen.cli", "sweep", *args], cwd=ROOT, check=True,
                       capture_output=True, text=True)
    return time.perf_counter() - t, r.stdout.strip().splitlines()[-1]


def rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def bench_analyze(tmp: Path) -> None:
    vary = ["--vary", "linkage.crank=18:22:100", "--vary", "linkage.tracer[0]=90:110:100"]
    out = tmp / "analyze"
    t_cold, line = cli([str(HOEKEN), *vary, "-o", str(out), "-q", "--no-progress"])
    t_warm, line2 = cli([str(HOEKEN), *vary, "-o", str(out), "-q", "--no-progress"])
    table = rows(out / "hoeken" / "sweep" / "sweep.csv")
    assert len(table) == 10_000 and all(r["status"] == "ok" for r in table)
    # reference: one variant at a time through the public API, on a subset, scaled
    import cadgen
    sub = table[:: 50]
    t = time.perf_counter()
    for r in sub:
        d = cadgen.load_design(HOEKEN, {"linkage.crank": float(r["linkage.crank"]),
                                        "linkage.tracer": [float(r["linkage.tracer[0]"]), 0.0]})
        a = cadgen.analyze(d).to_dict()
        assert repr(a["straightness"]["zone_width"]) == r["zone_width_mm"]
        assert repr(a["straightness"]["stroke"]) == r["stroke_mm"]
        assert repr(a["transmission_angle_deg"]["min"]) == r["transmission_min_deg"]
    t_ref = (time.perf_counter() - t) / len(sub) * len(table)
    print("analyze-only sweep, 10,000 variants of hoeken (100 x 100 grid), "
          f"{os.cpu_count()} cores")
    print(f"  cadgen sweep, empty output folder (whole process): {t_cold:7.2f} s   "
          f"target <= 30 s: {'PASS' if t_cold <= 30 else 'FAIL'}")
    print(f"  the same command again (all 10,000 reused):        {t_warm:7.2f} s")
    print(f"  reference: load_design + analyze per variant, one process (scaled from "
          f"{len(sub)}): {t_ref:7.2f} s   -> sweep {t_ref / t_cold:.1f}x faster; numbers equal")
    print(f"    {line}")


def bench_build(tmp: Path, n: int) -> None:
    from cadgen.sweeps import run_sweep
    nc = max(1, round(math.sqrt(n * 5 / 4)))
    nw = max(1, math.ceil(n / nc))
    vary = [f"linkage.crank=19:21:{nc}", f"hardware.link_width=7:8:{nw}"]
    kw = dict(steps="analyze,build,check", progress=True)
    seq = run_sweep(HOEKEN, vary, out=tmp / "seq", jobs=1, **kw)
    par = run_sweep(HOEKEN, vary, out=tmp / "par", jobs=os.cpu_count(), **kw)
    key = lambda t: sorted(tuple(sorted(r.items())) for r in t)   # noqa: E731
    same = key(rows(seq.files["csv"])) == key(rows(par.files["csv"]))
    print(f"build + check sweep, {len(seq.rows)} variants of hoeken ({' x '.join(vary)}), "
          f"cold part cache each run, check at checks.samples poses")
    print(f"  one after another (--jobs 1):   {seq.seconds:7.2f} s  ({seq.seconds / len(seq.rows):.2f} s per variant)")
    print(f"  local pool (--jobs {os.cpu_count()}):         {par.seconds:7.2f} s  "
          f"({par.seconds / len(par.rows):.2f} s per variant)")
    print(f"  speed-up: {seq.seconds / par.seconds:.2f}x   same table: {same}   "
          f"{par.counts['ok']} pass, {par.counts['fail']} fail, {par.counts['error']} error")
    # what one would do without a sweep: `cadgen build` then `cadgen check` per variant (two
    # processes each, cold cache folder), timed on the first k variants and scaled
    k = 4
    t = time.perf_counter()
    for r in seq.rows[:k]:
        sets = [f"--set=linkage.crank={r['linkage.crank']!r}",
                f"--set=hardware.link_width={r['hardware.link_width']!r}"]
        o = str(tmp / "cli")
        for cmd in (["build", str(HOEKEN), "-o", o, "--format", "stl"],
                    ["check", str(HOEKEN), "-o", o, "--no-plot"]):
            subprocess.run([sys.executable, "-m", "cadgen.cli", *cmd, *sets], cwd=ROOT, check=True,
                           stdout=subprocess.DEVNULL)
    t_cli = (time.perf_counter() - t) / k * len(seq.rows)
    print(f"  cadgen build + cadgen check per variant, one after another (scaled from {k}): "
          f"{t_cli:7.2f} s -> the pool sweep is {t_cli / par.seconds:.1f}x faster")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-build", action="store_true", help="only the analyze-only sweep")
    ap.add_argument("--variants-build", type=int, default=20)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as d:
        bench_analyze(Path(d))
        if not args.skip_build:
            print()
            bench_build(Path(d), args.variants_build)


if __name__ == "__main__":
    main()

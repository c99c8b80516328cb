"""What the shop outputs cost on a cold `cadgen build`: the formats that existed before them
(step, stl, 3mf, svg) against all formats (adding the cutting DXFs, the nested sheets, the gear
data, the drawings and the exploded view: formats dxf and pdf). Whole `cadgen build --json`
processes into fresh folders, so imports and a cold part cache are included; the build's own
stage timings are printed beside. Each build is timed as wall and CPU time (user + sys of the
process and of the children it waited for: the forked drawing and exploded-view stages), once
as it runs by default (those stages forked beside the rest) and once serial (``CADGEN_JOBS=1``,
where the stage timings show what the drawings and the exploded view cost).

Goal (issue 11): the drawings must not double the build time.

    .venv/bin/python benchmarks/bench_shop_outputs.py [DESIGN ...]
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(design: Path, formats: str | None, serial: bool = False) -> tuple[float, float, dict]:
    """(wall s, CPU s, the build's stage timings) of one cold build."""
    env = {k: v for k, v in os.environ.items() if k != "CADGEN_JOBS"}
    if serial:
        env["CADGEN_JOBS"] = "1"
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "cadgen.cli", "build", str(design), "-o", tmp, "--json"]
        if formats:
            cmd += ["--format", formats]
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        out = subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True, text=True, env=env).stdout
        wall = time.perf_counter() - t
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        return wall, cpu, json.loads(out)["timings"]


def main(argv: list[str]) -> None:
    designs = [Path(a) for a in argv] or [ROOT / "designs" / "hoeken.toml", ROOT / "designs" / "cardan.toml"]
    for d in designs:
        base, cb, tb = run(d, "step,stl,3mf,svg")
        full, cf, tf = run(d, None)
        ser, cs, ts = run(d, None, serial=True)
        print(f"{d.stem}: cold build step,stl,3mf,svg {base:.1f} s (CPU {cb:.1f} s); all formats "
              f"{full:.1f} s (CPU {cf:.1f} s, {full / base:.2f}x the wall time), serial "
              f"(CADGEN_JOBS=1) {ser:.1f} s (CPU {cs:.1f} s); serial stages: drawings "
              f"{ts.get('drawings', 0):.1f} s, exploded view {ts.get('exploded', 0):.1f} s, nest "
              f"{ts.get('nest', 0):.1f} s, assembly {ts.get('assembly', 0):.1f} s against "
              f"{tb.get('assembly', 0):.1f} s; "
              f"forked: waited {tf.get('wait', 0):.1f} s for the drawings and the exploded view")


if __name__ == "__main__":
    main(sys.argv[1:])

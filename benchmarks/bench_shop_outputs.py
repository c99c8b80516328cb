"""What the shop outputs cost on a cold `cadgen build`: the formats that existed before them
(step, stl, 3mf, svg) against all formats (adding the cutting DXFs, the nested sheets, the gear
data, the drawings and the exploded view: formats dxf and pdf). Whole `cadgen build --json`
processes into fresh folders, so imports and a cold part cache are included; the build's own
stage timings are printed beside.

Goal (issue 11): the drawings must not double the build time.

    .venv/bin/python benchmarks/bench_shop_outputs.py [DESIGN ...]
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run(design: Path, formats: str | None) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "cadgen.cli", "build", str(design), "-o", tmp, "--json"]
        if formats:
            cmd += ["--format", formats]
        t = time.perf_counter()
        out = subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True, text=True).stdout
        return time.perf_counter() - t, json.loads(out)["timings"]


def main(argv: list[str]) -> None:
    designs = [Path(a) for a in argv] or [ROOT / "designs" / "hoeken.toml", ROOT / "designs" / "cardan.toml"]
    for d in designs:
        base, tb = run(d, "step,stl,3mf,svg")
        full, tf = run(d, None)
        print(f"{d.stem}: cold build step,stl,3mf,svg {base:.1f} s; all formats {full:.1f} s "
              f"({full / base:.2f}x); of that drawings {tf.get('drawings', 0):.1f} s, "
              f"nest {tf.get('nest', 0):.1f} s, assembly (with the exploded view) "
              f"{tf.get('assembly', 0):.1f} s against {tb.get('assembly', 0):.1f} s")


if __name__ == "__main__":
    main(sys.argv[1:])

#!/usr/bin/env python3
"""Record or compare golden outputs of every shipped design and synthesis spec (a refactoring aid).

    .venv/bin/python tools/golden.py record DIR     run the CLI on designs/*.toml and
                                                    designs/specs/*.toml, write DIR/golden.json
    .venv/bin/python tools/golden.py compare A B    compare two records; exit 1 on any difference

What is recorded, per design: `cadgen analyze --json` at four poses with 73 path samples and
`--within 0.1`; `cadgen build` (all formats) into a scratch folder: bom.json, layout.json and
the SHA-256 of every STL and SVG it wrote, and each STL's volume re-read from the file; `cadgen
check --json` (verdicts, amounts and worst poses). Per spec: `cadgen synth --json` (design data
and figures, seeded). Files that are not byte-reproducible yet (STEP, 3MF, DXF: their headers
carry clocks) are compared through their STL twins and the BOM volumes instead.

A refactoring that promises "behaviour unchanged" records before and after and compares. Not a
test: the record is the code's own output, so it checks only that the code did not change.
"""
from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CADGEN = ROOT / ".venv" / "bin" / "cadgen"


def _cli(*args: str, cwd: Path) -> tuple[int, str]:
    p = subprocess.run([str(CADGEN), *args], cwd=cwd, capture_output=True, text=True)
    return p.returncode, p.stdout


def _stl_volume(path: Path) -> float:
    import trimesh
    m = trimesh.load(path, force="mesh")
    return round(float(m.volume), 6)


def record(dest: Path) -> None:
    out: dict = {"designs": {}, "specs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for design in sorted((ROOT / "designs").glob("*.toml")):
            rel = str(design.relative_to(ROOT))
            print("design", rel, file=sys.stderr, flush=True)
            entry: dict = {}
            rc, text = _cli("analyze", str(design), "--json", "--at", "0", "--at", "95",
                            "--at", "180", "--at", "271.5", "--samples", "73", "--within", "0.1",
                            cwd=work)
            entry["analyze"] = {"rc": rc, "json": json.loads(text) if rc == 0 else text}
            rc, _ = _cli("build", str(design), "--out", str(work / "out"), cwd=work)
            entry["build_rc"] = rc
            name = entry["analyze"]["json"]["name"]
            folder = work / "out" / name
            entry["bom"] = json.loads((folder / "bom.json").read_text())
            entry["layout"] = json.loads((folder / "layout.json").read_text())
            files = {}
            for f in sorted(folder.rglob("*")):
                if f.suffix in (".stl", ".svg") and f.is_file():
                    r = str(f.relative_to(folder))
                    files[r] = hashlib.sha256(f.read_bytes()).hexdigest()
                    if f.suffix == ".stl":
                        files[r + ":volume"] = _stl_volume(f)
            entry["files"] = files
            rc, text = _cli("check", str(design), "--out", str(work / "out"), "--json", cwd=work)
            entry["check"] = {"rc": rc, "json": json.loads(text) if text.strip() else None}
            out["designs"][rel] = entry
        for spec in sorted((ROOT / "designs" / "specs").glob("*.toml")):
            rel = str(spec.relative_to(ROOT))
            print("spec", rel, file=sys.stderr, flush=True)
            rc, text = _cli("synth", str(spec), "--json", "--no-progress",
                            "-o", str(work / "synth.toml"), cwd=work)
            data = json.loads(text) if rc == 0 else text
            if isinstance(data, dict):
                data.pop("output", None)
            out["specs"][rel] = {"rc": rc, "json": data}
    dest.mkdir(parents=True, exist_ok=True)
    (dest / "golden.json").write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {dest / 'golden.json'}", file=sys.stderr)


#: keys that carry wall-clock timings or the code hash (which a move changes on purpose)
NOISE = ("spec_hash", "code_hash", "timings", "stats", "search_seconds", "wall_s")


def _diff(a, b, path: str, found: list[str]) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in NOISE:
                continue
            if k not in a or k not in b:
                found.append(f"{path}/{k}: only in {'B' if k not in a else 'A'}")
            else:
                _diff(a[k], b[k], f"{path}/{k}", found)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            _diff(x, y, f"{path}[{i}]", found)
    elif a != b:
        found.append(f"{path}: {str(a)[:120]} != {str(b)[:120]}")


def compare(a: Path, b: Path) -> int:
    ga = json.loads((a / "golden.json").read_text())
    gb = json.loads((b / "golden.json").read_text())
    found: list[str] = []
    _diff(ga, gb, "", found)
    for line in found[:200]:
        print(line)
    print(f"{len(found)} differences")
    return 1 if found else 0


def main(argv: list[str]) -> int:
    if len(argv) == 2 and argv[0] == "record":
        record(Path(argv[1]))
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        return compare(Path(argv[1]), Path(argv[2]))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

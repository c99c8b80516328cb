#!/usr/bin/env python3
"""Vendor three.js into cadgen/reporting/assets/ from the npm registry (standard library + npm).

    python3 tools/vendor_js.py            fetch, verify, write the files and three.json
    python3 tools/vendor_js.py --check    fetch and verify, then compare with the vendored files
                                          (exit 1 if they differ; nothing is written)

What it does: ``npm pack three@VERSION`` in a temporary folder; the tarball's sha512 must equal
the registry's ``dist.integrity`` (``npm view three@VERSION dist.integrity``); then the one file
the report needs (``package/build/three.module.min.js``, a self-contained ES module in 0.170:
later releases split it into three.module.min.js + three.core.min.js) and ``package/LICENSE``
are copied into ``cadgen/reporting/assets/`` and their hashes recorded in ``three.json``.
``tests/test_report.py`` checks the vendored file against that record. Only this script needs
node/npm; making a report needs neither.
"""
from __future__ import annotations

import argparse
import base64
import hashlib
import json
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

PACKAGE = "three"
VERSION = "0.170.0"
MEMBER = "package/build/three.module.min.js"
LICENSE = "package/LICENSE"
ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "cadgen" / "reporting" / "assets"


def sri(data: bytes) -> str:
    return "sha512-" + base64.b64encode(hashlib.sha512(data).digest()).decode()


def npm(*args: str, cwd: Path) -> str:
    exe = shutil.which("npm")
    if exe is None:
        sys.exit("vendor_js: npm is not on PATH (needed only to re-vendor three.js)")
    res = subprocess.run([exe, *args], cwd=cwd, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"vendor_js: npm {' '.join(args)} failed:\n{res.stderr.strip()}")
    return res.stdout


def fetch(version: str) -> dict:
    """Download and verify; returns {name: bytes} plus the tarball's integrity and URL."""
    with tempfile.TemporaryDirectory(prefix="vendor-js-") as tmp:
        tmp = Path(tmp)
        spec = f"{PACKAGE}@{version}"
        meta = json.loads(npm("view", spec, "dist", "--json", cwd=tmp))
        expected = meta["integrity"]
        name = json.loads(npm("pack", spec, "--json", cwd=tmp))[0]["filename"]
        tgz = (tmp / name).read_bytes()
        got = sri(tgz)
        if got != expected:
            sys.exit(f"vendor_js: {name}: sha512 {got} != registry dist.integrity {expected}")
        with tarfile.open(tmp / name) as tf:
            files = {m: tf.extractfile(m).read() for m in (MEMBER, LICENSE)}
    return {"files": files, "integrity": expected, "tarball": meta.get("tarball")}


def record(version: str, fetched: dict) -> dict:
    js = fetched["files"][MEMBER]
    lic = fetched["files"][LICENSE]
    return {"package": PACKAGE, "version": version, "source": MEMBER,
            "tarball_integrity": fetched["integrity"],
            "file": "three.module.min.js", "bytes": len(js), "sha512": sri(js),
            "sha256": hashlib.sha256(js).hexdigest(),
            "license_file": "three.LICENSE", "license_sha256": hashlib.sha256(lic).hexdigest()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--version", default=VERSION, help=f"three.js version (default {VERSION})")
    ap.add_argument("--check", action="store_true", help="verify the vendored files, write nothing")
    a = ap.parse_args(argv)
    fetched = fetch(a.version)
    rec = record(a.version, fetched)
    js, lic = fetched["files"][MEMBER], fetched["files"][LICENSE]
    if a.check:
        cur = ASSETS / "three.module.min.js"
        ok = cur.is_file() and cur.read_bytes() == js and \
            (ASSETS / "three.LICENSE").read_bytes() == lic
        old = json.loads((ASSETS / "three.json").read_text()) if (ASSETS / "three.json").is_file() else {}
        ok = ok and old.get("sha512") == rec["sha512"]
        print(f"vendor_js: {PACKAGE}@{a.version} {'matches' if ok else 'DIFFERS FROM'} the vendored copy "
              f"({rec['sha512'][:30]}...)")
        return 0 if ok else 1
    ASSETS.mkdir(parents=True, exist_ok=True)
    for name, data in (("three.module.min.js", js), ("three.LICENSE", lic),
                       ("three.json", (json.dumps(rec, indent=1) + "\n").encode())):
        tmp = ASSETS / (name + ".tmp")
        tmp.write_bytes(data)
        tmp.replace(ASSETS / name)
    print(f"vendor_js: {PACKAGE}@{a.version}: {len(js)} bytes, tarball {fetched['integrity'][:30]}... "
          f"verified -> {ASSETS.relative_to(ROOT)}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())

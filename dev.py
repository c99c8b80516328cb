#!/usr/bin/env python3
"""The two entry points of a fresh clone (standard library only).

    python3 dev.py run    create/refresh .venv/, then the main job on the default design:
                          cadgen analyze, cadgen build, cadgen check
    python3 dev.py test   create/refresh .venv/, then run the import contracts and the test suite
                          on every core (pytest-xdist, each test in one process: CADGEN_JOBS=1
                          unless set); as root it apt-installs Debian's chromium for the browser
                          test

Both create the virtual environment at .venv/ in the repository root when it is missing
(python3 -m venv, then pip installs the pinned uv into it) and bring it to the lock file with
`uv sync --locked` (one OpenCascade binding: see pyproject.toml). Extra arguments after `run`
or `test` go to the command (`python3 dev.py test -k fourbar`).
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
UV_VERSION = "0.13.8"  # keep equal to the uv pin in pyproject.toml [dependency-groups] dev
DEFAULT_DESIGN = "designs/hoeken.toml"


def _run(cmd: list[str], **kw) -> int:
    print("+", " ".join(str(c) for c in cmd), file=sys.stderr, flush=True)
    return subprocess.call([str(c) for c in cmd], cwd=ROOT, **kw)


def ensure_env() -> None:
    env = dict(os.environ)
    env["UV_COMPILE_BYTECODE"] = "1"          # this machine sets PYTHONDONTWRITEBYTECODE=1
    env["UV_PROJECT_ENVIRONMENT"] = str(VENV)
    env.pop("VIRTUAL_ENV", None)
    if not (BIN / "python").exists():
        if _run([sys.executable, "-m", "venv", VENV]) != 0:
            sys.exit("dev.py: could not create .venv/ with python3 -m venv")
    if not (BIN / "uv").exists():
        if _run([BIN / "python", "-m", "pip", "install", "--quiet", f"uv=={UV_VERSION}"]) != 0:
            sys.exit("dev.py: could not install uv into .venv/")
    rc = _run([BIN / "uv", "sync", "--locked", "--python", BIN / "python"], env=env)
    if rc != 0:
        sys.exit(f"dev.py: uv sync failed (exit {rc})")


def ensure_browser() -> None:
    """The report's browser test drives Debian's headless Chromium (never a downloaded browser).

    Installed with apt-get when missing and this runs as root (as CI does); otherwise the test
    fails and says what to install.
    """
    if Path("/usr/bin/chromium").exists() or not Path("/usr/bin/apt-get").exists():
        return
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        print("dev.py: /usr/bin/chromium is missing (apt-get install chromium); the browser "
              "test will fail", file=sys.stderr)
        return
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    if _run(["apt-get", "update", "-qq"], env=env) != 0 or \
            _run(["apt-get", "install", "-y", "-qq", "chromium"], env=env) != 0:
        print("dev.py: could not install chromium with apt-get", file=sys.stderr)


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in ("run", "test"):
        print(__doc__, file=sys.stderr)
        return 2
    ensure_env()
    what, rest = argv[0], argv[1:]
    env = dict(os.environ)
    env.pop("VIRTUAL_ENV", None)
    if what == "run":
        design = rest[0] if rest else DEFAULT_DESIGN
        rc = 0
        for step in ("analyze", "build", "check"):
            rc = _run([BIN / "cadgen", step, design, *rest[1:]], env=env)
            if rc != 0:
                return rc
        return rc
    ensure_browser()
    rc = _run([BIN / "lint-imports", ROOT / ".importlinter"], env=env)
    if rc != 0:
        return rc
    # every core: one pytest-xdist worker per CPU; each test goes to the next free worker. The
    # workers already fill the cores, so a test's check or build stays in its process
    # (CADGEN_JOBS=1); the tests of the forked paths set CADGEN_JOBS themselves
    env.setdefault("CADGEN_JOBS", "1")
    return _run([BIN / "python", "-m", "pytest", "-n", "auto", "--dist", "worksteal", *rest],
                env=env)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

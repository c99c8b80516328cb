"""cadgen.sweeps.execute: the fork server's preload names real modules (a rename elsewhere fails
loudly instead of silently preloading nothing), and covers what the build/check steps import."""
from __future__ import annotations

import ast
import multiprocessing as mp
import subprocess
import sys

import pytest

from cadgen.sweeps import batch, execute
from cadgen.sweeps.execute import HEAVY_PRELOAD, LIGHT_PRELOAD, local_executor, missing_modules

from conftest import ROOT


def test_every_preload_name_is_a_module_that_imports():
    assert missing_modules(HEAVY_PRELOAD + LIGHT_PRELOAD) == []
    # the fork server swallows an ImportError: import each name here, in a fresh process
    code = "import importlib, sys\nfor m in sys.argv[1:]: importlib.import_module(m)\n"
    r = subprocess.run([sys.executable, "-c", code, *HEAVY_PRELOAD], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_missing_modules_names_the_missing_and_imports_nothing():
    names = ["cadgen.export.no_such_module", "no_such_package_xyz", "cadgen.sweeps.batch.sub",
             "cadgen.export.pipeline", "json"]
    code = ("import sys\nfrom cadgen.sweeps.execute import missing_modules\n"
            f"print(missing_modules({names!r}))\n"
            "print('cadgen.export' in sys.modules, 'cadgen.export.pipeline' in sys.modules)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    missing, imported = r.stdout.strip().splitlines()
    assert missing == repr(names[:3])
    assert imported == "False False"      # found without running cadgen/export/__init__.py


@pytest.mark.skipif("forkserver" not in mp.get_all_start_methods(), reason="no fork server")
def test_a_preload_name_without_a_module_is_refused(monkeypatch):
    monkeypatch.setattr(execute, "HEAVY_PRELOAD", HEAVY_PRELOAD + ["cadgen.validation.renamed"])
    with pytest.raises(ModuleNotFoundError, match="no module named cadgen.validation.renamed"):
        local_executor(2, heavy=True)


def test_the_heavy_preload_covers_what_the_steps_import():
    """Every cadgen module that cadgen/sweeps/batch.py imports inside a function (the build and
    check steps) is preloaded for build/check pools, under its current name."""
    tree = ast.parse((ROOT / "cadgen" / "sweeps" / "batch.py").read_text())
    lazy = set()
    for fn in ast.walk(tree):
        if isinstance(fn, ast.FunctionDef):
            for node in ast.walk(fn):
                if isinstance(node, ast.ImportFrom) and node.level:
                    pkg = "cadgen.sweeps".split(".")
                    base = pkg[:len(pkg) - node.level + 1]
                    lazy.add(".".join(base + ([node.module] if node.module else [])))
    assert {m.split(".")[1] for m in lazy} == {"export", "validation"}
    assert lazy <= set(HEAVY_PRELOAD)
    assert batch.run_batch.__module__ in HEAVY_PRELOAD and LIGHT_PRELOAD == ["cadgen.sweeps.batch"]

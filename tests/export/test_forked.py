"""Stages in forked children (cadgen/export/forked.py): a failed child is redone in the parent
(and its error raised there, with its type), so is a hung one (killed by the watchdog), OCCT works in a child once the pool is made
without threads, forking is refused where the pool already had threads, and a forked build
writes the same bytes as a serial one (CADGEN_JOBS=1)."""
import os
import subprocess
import sys

import pytest

from conftest import ROOT

two_cpus = pytest.mark.skipif(not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2,
                              reason="forks only on Linux with two CPUs or more")


@two_cpus
def test_a_failing_child_is_redone_in_the_parent(tmp_path, monkeypatch):
    from cadgen.errors import DesignError
    from cadgen.export import forked
    monkeypatch.delenv("CADGEN_JOBS", raising=False)
    parent = os.getpid()
    runs = tmp_path / "runs"

    def stage():
        with open(runs, "a") as fh:
            fh.write(f"{os.getpid()}\n")
        if os.getpid() != parent:
            raise RuntimeError("fails in the child only")

    job = forked.start(stage, True)
    assert job.pid is not None and job.pid != parent
    forked.finish(job)
    pids = [int(p) for p in runs.read_text().split()]
    assert len(pids) == 2 and pids[0] != parent and pids[1] == parent

    def bad():
        raise DesignError("hardware.x", "bad in every process")
    job = forked.start(bad, True)
    with pytest.raises(DesignError) as exc:
        forked.finish(job)
    assert exc.value.key == "hardware.x"


@two_cpus
def test_a_hung_child_is_killed_and_its_stage_run_in_the_parent(tmp_path, monkeypatch, capsys):
    import time

    from cadgen.export import forked
    monkeypatch.setattr(forked, "WATCHDOG_MIN_S", 1.0)
    monkeypatch.setattr(forked, "WATCHDOG_FACTOR", 1.0)
    parent = os.getpid()
    runs = tmp_path / "runs"

    def stage():
        if os.getpid() != parent:
            time.sleep(600)               # a child that never ends
        runs.write_text(f"{os.getpid()}\n")

    t0 = time.monotonic()
    job = forked.start(stage, True)
    pid = job.pid
    forked.finish(job)
    assert time.monotonic() - t0 < 30
    assert int(runs.read_text()) == parent
    with pytest.raises(ChildProcessError):            # the child was killed and reaped
        os.waitpid(pid, os.WNOHANG)
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "it ran here instead" in err


def test_cadgen_jobs_1_and_no_fork_run_in_this_process(monkeypatch):
    from cadgen.export import forked
    monkeypatch.setenv("CADGEN_JOBS", "1")
    assert forked.enabled() is False and forked.prepare() is False
    seen = []
    job = forked.start(lambda: seen.append(os.getpid()), False)
    assert job.pid is None and seen == []
    forked.finish(job)
    assert seen == [os.getpid()]


_OCCT_IN_CHILD = """
import os, sys
from cadgen.export import forked
if sys.argv[1] == "pool-first":
    from OCP.OSD import OSD_ThreadPool
    OSD_ThreadPool.DefaultPool_s()          # the default pool, with worker threads
ok = forked.prepare()
print("prepare", ok)
from build123d import Box, Cylinder
for _ in range(3):
    b = Box(10, 10, 10) - Cylinder(3, 20)   # parallel booleans (build123d: SetRunParallel)
out = sys.argv[2]
def stage():
    s = Box(10, 10, 10) - Cylinder(2, 20)
    open(out, "w").write(f"{os.getpid()} {len(s.faces())}")
job = forked.start(stage, ok)
forked.finish(job)
print("done", open(out).read().split()[0] != str(os.getpid()))
"""


@two_cpus
@pytest.mark.parametrize("mode", ["fresh", "pool-first"])
def test_occt_booleans_in_a_child(tmp_path, mode):
    """After prepare() the parent's booleans start no pool threads, so a child's boolean
    finishes (it would wait for ever on the parent's threads); a pool made with threads
    before prepare() means no fork."""
    pytest.importorskip("build123d")
    env = {k: v for k, v in os.environ.items() if k != "CADGEN_JOBS"}
    r = subprocess.run([sys.executable, "-c", _OCCT_IN_CHILD, mode, str(tmp_path / "o")],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    forked_ok = mode == "fresh"
    assert f"prepare {forked_ok}" in r.stdout
    assert f"done {forked_ok}" in r.stdout       # made by a child exactly when it may fork


@two_cpus
def test_forked_build_writes_the_serial_bytes(tmp_path):
    pytest.importorskip("build123d")
    files = {}
    for mode in ("forked", "serial"):
        env = {k: v for k, v in os.environ.items() if k != "CADGEN_JOBS"}
        if mode == "serial":
            env["CADGEN_JOBS"] = "1"
        out = tmp_path / mode
        subprocess.run([sys.executable, "-m", "cadgen.cli", "build", "designs/hoeken.toml", "-o",
                        str(out), "-q"], check=True, env=env, cwd=ROOT, capture_output=True)
        folder = out / "hoeken"
        files[mode] = {p.relative_to(folder).as_posix(): p.read_bytes()
                       for p in sorted(folder.rglob("*")) if p.is_file()}
    assert any(k.startswith("drawings/") for k in files["forked"]) and "exploded.png" in files["forked"]
    assert files["forked"].keys() == files["serial"].keys()
    assert [k for k in files["forked"] if files["forked"][k] != files["serial"][k]] == []

"""Sweep hardening (issue 14): pool workers, the fork server and the resource tracker end when
the sweep is killed; two plans of one design each keep their table; Dask addresses are
refused up front, at once."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cadgen.cli import main
from cadgen.errors import DesignError
from cadgen.sweeps import run_sweep

from conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"
PY = sys.executable


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# ----------------------------------------------------------------------------- orphans
def _children() -> dict[int, int]:
    """{pid: parent pid} of every process, from /proc."""
    got = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    rest = fh.read().rsplit(")", 1)[1].split()
                got[int(d)] = int(rest[1])
            except (OSError, IndexError, ValueError):
                pass
    return got


def _descendants(pid: int) -> set[int]:
    tree = _children()
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in tree.items() if pp == p}
        todo += list(kids - out)
        out |= kids
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_a_sweep_ends_its_workers_fork_server_and_resource_tracker(tmp_path):
    """Before: after kill -9 of `cadgen sweep -j 2`, the fork server, its two workers and the
    resource tracker stayed alive for good. The sweep is killed once its workers have written
    part files (they are running then); every process it started must be gone within 5 s."""
    argv = [PY, "-m", "cadgen.cli", "sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:200",
            "--vary", "linkage.walker=48:52:200", "-o", str(tmp_path), "-j", "2", "--no-progress", "-q"]
    parts = tmp_path / "hoeken" / "sweep" / "parts"
    p = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while time.time() - t0 < 120 and not (parts.is_dir() and any(parts.glob("*.jsonl"))):
            time.sleep(0.05)
        family = _descendants(p.pid)
        assert len(family) >= 4, family        # fork server, 2 workers, resource tracker
    finally:
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
    t0 = time.time()
    while time.time() - t0 < 5 and any(_alive(c) for c in family):
        time.sleep(0.05)
    left = [c for c in family if _alive(c)]
    for c in left:      # do not leave them to the rest of the suite
        os.kill(c, signal.SIGKILL)
    assert left == [], f"still alive 5 s after the sweep was killed: {left}"


def test_watch_parent_ends_a_worker_whose_parent_died(tmp_path):
    """The initializer itself, in a process whose 'parent' is a short-lived process."""
    code = ("import subprocess, sys, time\n"
            "from cadgen.sweeps.execute import watch_parent\n"
            "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(0.5)'])\n"
            "watch_parent(p.pid)\n"
            "p.wait(); time.sleep(10); print('survived')\n")
    t0 = time.time()
    r = subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 70 and "survived" not in r.stdout, (r.returncode, r.stderr)
    assert time.time() - t0 < 8


# ----------------------------------------------------------------------------- plans
def test_two_plans_of_one_design_each_keep_their_table(tmp_path, capsys):
    """Before: the second sweep (another plan) overwrote the first one's sweep.csv."""
    a = run_sweep(HOEKEN, ["linkage.crank=18:22:3"], out=tmp_path, jobs=1, progress=False)
    b = run_sweep(HOEKEN, ["linkage.walker=48:52:4"], out=tmp_path, jobs=1, progress=False)
    assert a.files["plan"] != b.files["plan"]
    ta, tb = _rows(a.files["plan_csv"]), _rows(b.files["plan_csv"])
    assert [r["linkage.crank"] for r in ta] == ["18.0", "20.0", "22.0"] and len(tb) == 4
    assert _rows(tmp_path / "hoeken" / "sweep" / "sweep.csv") == tb      # the latest at the top
    # the top summary lists both plans, with their --vary and counts
    top = (tmp_path / "hoeken" / "sweep" / "summary.md").read_text()
    for res, vary in ((a, "linkage.crank=18.0:22.0:3"), (b, "linkage.walker=48.0:52.0:4")):
        pid = res.files["plan"].name
        line = next(x for x in top.splitlines() if x.startswith(f"| {pid}"))
        assert vary in line and f"| {len(_rows(res.files['plan_csv']))} |" in line
        info = json.loads((res.files["plan"] / "plan.json").read_text())
        assert info["id"] == pid and info["vary"] == [vary]
    # the same plan again (even with more steps to come) is the same folder, not a third one
    c = run_sweep(HOEKEN, ["linkage.crank=18:22:3"], out=tmp_path, jobs=1, progress=False)
    assert c.files["plan"] == a.files["plan"] and c.reused == 3
    assert len(list((tmp_path / "hoeken" / "sweep" / "plans").iterdir())) == 2


def test_plan_id_depends_on_the_variants_only():
    from cadgen.sweeps.plan import parse_vary
    from cadgen.sweeps.runner import plan_id
    v1 = [parse_vary("linkage.crank=18:22:3")]
    v2 = [parse_vary("linkage.crank=18:22:4")]
    assert plan_id("d", v1, "grid", None, 0) == plan_id("d", v1, "grid", 99, 7)   # unused by grid
    assert len({plan_id("d", v1, "grid", None, 0), plan_id("d", v2, "grid", None, 0),
                plan_id("e", v1, "grid", None, 0), plan_id("d", v1, "lhs", 5, 0),
                plan_id("d", v1, "lhs", 5, 1)}) == 5


# ----------------------------------------------------------------------------- Dask addresses
@pytest.mark.parametrize("address, msg", [
    ("tcp://127.0.0.1:99999", "the port must be in 1..65535, got 99999"),
    ("tcp://127.0.0.1:0", "the port must be in 1..65535, got 0"),
    ("gopher://127.0.0.1:8786", "unknown scheme 'gopher'"),
    ("tcp://:8786", "no host"),
    ("tcp://127.0.0.1", "missing port"),
    ("tcp://127.0.0.1:8786 x", "without spaces"),
])
def test_a_bad_scheduler_address_is_refused_at_once(address, msg, tmp_path, capsys):
    """Before: a bad port or scheme waited 20-40 s for distributed's connect timeout."""
    t0 = time.perf_counter()
    rc = main(["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:2", "-o", str(tmp_path),
               "--scheduler", address, "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 5
    assert not (tmp_path / "hoeken" / "sweep").exists()


def test_a_refused_port_fails_at_once_not_after_the_timeout(tmp_path):
    import socket
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()                         # nobody listens there now
    t0 = time.perf_counter()
    with pytest.raises(DesignError, match=f"--scheduler: cannot connect to 'tcp://127.0.0.1:{port}'"):
        run_sweep(HOEKEN, ["linkage.crank=18:22:2"], out=tmp_path, scheduler=f"tcp://127.0.0.1:{port}",
                  progress=False, connect_timeout=30)
    assert time.perf_counter() - t0 < 5
    assert not (tmp_path / "hoeken" / "sweep").exists()

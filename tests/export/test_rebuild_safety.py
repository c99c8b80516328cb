"""Rebuilds that cannot lose what they keep, never write through a link, clean up after killed
runs, and give outputs the umask's modes (issue 14).

Each test states the defect it guards against; every one of them failed on the code before
(the sweep moved into the temporary folder and deleted with it, sweep/ moved out of a link's
target, 0700 / 0600 modes, leftovers never cleaned)."""
import errno
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("build123d")

from cadgen.cli import main
from cadgen.design.schema import load_design
from cadgen.export import folder as folder_mod
from cadgen.export.pipeline import build

from _builds import built
from conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"
PY = sys.executable


def _out_with_cache(tmp_path) -> Path:
    """A fresh output folder whose .cache links to the session's built cache (no part is built
    again: these tests are about the output folder, not the parts)."""
    d, res, shared = built("hoeken")
    out = tmp_path / "out"
    out.mkdir()
    os.symlink(shared / ".cache", out / ".cache")
    return out


def _with_sweep(out: Path) -> tuple[Path, dict]:
    """out/hoeken built once, with a sweep's results in it (part files, a table, a variant
    folder with its .cache link); returns the folder and {relative path: bytes} of the sweep."""
    d = load_design(HOEKEN)
    build(d, out, ["stl"])
    sw = out / d.name / "sweep"
    (sw / "parts").mkdir(parents=True)
    (sw / "parts" / "0001.jsonl").write_text('{"key": "a"}\n')
    (sw / "sweep.csv").write_text("variant,index\na,0\n")
    (sw / "variants" / "a").mkdir(parents=True)
    os.symlink(out / ".cache", sw / "variants" / "a" / ".cache")
    return out / d.name, _tree(sw)


def _tree(folder: Path) -> dict:
    got = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        if p.is_symlink():
            got[rel] = ("link", os.readlink(p))
        elif p.is_file():
            got[rel] = p.read_bytes()
    return got


def _leftovers(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith((".build-", ".old-")))


# ----------------------------------------------------------------------------- data loss
@pytest.mark.parametrize("where", ["carried-over", "between-renames", "written"])
def test_a_rebuild_failing_at_any_stage_keeps_the_old_folder_and_its_sweep(where, tmp_path, monkeypatch):
    """Before: the sweep was moved into the temporary folder first; any error after that (a full
    disk, Ctrl-C, a stray link) deleted the temporary folder and the sweep with it."""
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    before = _tree(folder)
    monkeypatch.setenv("CADGEN_TEST_HOOK", f"{where}:raise")
    with pytest.raises(OSError) as exc:
        build(load_design(HOEKEN), out, ["stl"])
    assert exc.value.errno == errno.ENOSPC
    assert _tree(folder) == before                 # the old folder is whole, sweep included
    assert _leftovers(out) == []


def test_a_failing_final_rename_is_undone(tmp_path, monkeypatch):
    """The swap's second rename fails (as on a full or read-only file system): the first is
    undone and the old folder, sweep and all, is back in place (hook-free: os.rename fails)."""
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    before = _tree(folder)
    real_rename, real_replace = os.rename, os.replace

    def failing(src, dst, *a, **k):
        if Path(src).name.startswith(".build-") and Path(dst) == folder:
            raise OSError(errno.EIO, "Input/output error", str(dst))
        return real_rename(src, dst, *a, **k)
    monkeypatch.setattr(folder_mod.os, "rename", failing)
    monkeypatch.setattr(folder_mod.os, "replace", lambda s, d, *a, **k: failing(s, d) if Path(d) == folder
                        else real_replace(s, d, *a, **k))
    with pytest.raises(OSError):
        build(load_design(HOEKEN), out, ["stl"])
    assert _tree(folder) == before
    assert _leftovers(out) == []


def test_a_rebuild_keeps_the_sweep_and_replaces_the_rest(tmp_path):
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    (folder / "check.json").write_text("{}")
    build(load_design(HOEKEN), out, ["stl", "step"])
    assert _tree(folder / "sweep") == sweep
    assert not (folder / "check.json").exists()     # describes the previous parts
    assert any((folder / "step").iterdir())
    assert _leftovers(out) == []


@pytest.mark.parametrize("where", ["carried-over", "between-renames", "written"])
def test_kill_9_at_any_stage_then_the_next_run_restores_and_cleans(where, tmp_path):
    """kill -9 inside the build (a hook sends SIGKILL at a named stage): the old folder stays
    whole, or, killed between the two renames, under its .old- name, which the next run renames
    back; every leftover of the dead process is cleaned by the next build."""
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    before = _tree(folder)
    env = dict(os.environ, CADGEN_TEST_HOOK=f"{where}:kill")
    r = subprocess.run([PY, "-m", "cadgen.cli", "build", str(HOEKEN), "-o", str(out), "--format", "stl"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == -signal.SIGKILL, r.stderr
    left = _leftovers(out)
    assert any(n.startswith(".build-hoeken.") for n in left)     # the dead build's temp folder
    if where == "between-renames":
        assert not folder.exists() and any(n.startswith(".old-hoeken.") for n in left)
        assert _tree(out / next(n for n in left if n.startswith(".old-"))) == before
    else:
        assert _tree(folder) == before
    r = subprocess.run([PY, "-m", "cadgen.cli", "build", str(HOEKEN), "-o", str(out), "--format", "stl"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert _tree(folder / "sweep") == sweep
    assert _leftovers(out) == []


def test_a_live_builds_temporaries_are_not_cleaned(tmp_path):
    """Only dead owners' leftovers go: a concurrent build's temp folder (a live pid) stays."""
    from cadgen.fileio import owner_tag
    out = _out_with_cache(tmp_path)
    with subprocess.Popen([PY, "-c", "import time; time.sleep(60)"]) as live:
        try:
            host = owner_tag().split("@", 1)[1]
            mine = out / f".build-hoeken.{live.pid}@{host}.abc"
            mine.mkdir()
            dead = subprocess.run([PY, "-c", "import os; print(os.getpid())"], capture_output=True,
                                  text=True).stdout.strip()
            gone = out / f".build-hoeken.{dead}@{host}.def"
            gone.mkdir()
            other_host = out / f".build-hoeken.{dead}@elsewhere-x.ghi"
            other_host.mkdir()
            stale = [out / f".layout.json.{dead}@{host}.1234.tmp",
                     out / ".cache" / "parts" / built("hoeken")[1].items[0].hash
                     / f".part-x.stl.{dead}@{host}.5678.tmp"]
            live_tmp = out / f".bom.json.{live.pid}@{host}.9999.tmp"
            for p in stale + [live_tmp]:
                p.write_text("torn")
            build(load_design(HOEKEN), out, ["stl"])
            assert mine.is_dir() and other_host.is_dir() and not gone.exists()
            assert not any(p.exists() for p in stale) and live_tmp.exists()
        finally:
            live.kill()


def test_concurrent_rebuilds_stay_consistent_and_keep_the_sweep(tmp_path):
    """Four builds of one design at once into one folder: each exits 0, the folder is one
    complete build (every file of its manifest there with its hash), the sweep is kept, and
    nothing is left over."""
    import hashlib
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    argv = [PY, "-m", "cadgen.cli", "build", str(HOEKEN), "-o", str(out), "--format", "stl,dxf"]
    procs = [subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(4)]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    man = json.loads((folder / "manifest.json").read_text())
    for rel, info in man["files"].items():
        assert hashlib.sha256((folder / rel).read_bytes()).hexdigest() == info["sha256"], rel
    assert _tree(folder / "sweep") == sweep
    assert _leftovers(out) == []


# ----------------------------------------------------------------------------- links
def test_a_symlinked_output_folder_is_refused_and_its_target_untouched(tmp_path, capsys):
    """Before: the rebuild moved sweep/ out of the link's target and left a stray .old- link."""
    out = _out_with_cache(tmp_path)
    folder, sweep = _with_sweep(out)
    target = tmp_path / "elsewhere"
    shutil.move(str(folder), target)
    os.symlink(target, folder)
    before = _tree(target)
    for argv in (["build", str(HOEKEN), "-o", str(out), "--format", "stl"],
                 ["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:2", "-o", str(out), "-j", "1",
                  "--no-progress"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"{folder}: is a symbolic link" in err, err
    assert _tree(target) == before and folder.is_symlink()
    assert _leftovers(out) == []


def test_a_file_at_the_design_folder_is_refused(tmp_path, capsys):
    """A file where out/<name>/ goes: refused naming it (the swap would have renamed the file
    aside and left it behind as an .old- leftover that no run could remove)."""
    out = _out_with_cache(tmp_path)
    (out / "hoeken").write_text("not a folder")
    for argv in (["build", str(HOEKEN), "-o", str(out), "--format", "stl"],
                 ["check", str(HOEKEN), "-o", str(out), "--poses", "2"],
                 ["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:2", "-o", str(out), "-j", "1",
                  "--no-progress"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"{out / 'hoeken'}: exists and is not a folder" in err, err
    assert (out / "hoeken").read_text() == "not a folder" and _leftovers(out) == []


def test_a_symlinked_sweep_folder_is_not_written_through(tmp_path, capsys):
    out = _out_with_cache(tmp_path)
    (out / "hoeken").mkdir()
    (tmp_path / "elsewhere").mkdir()
    os.symlink(tmp_path / "elsewhere", out / "hoeken" / "sweep")
    assert main(["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:2", "-o", str(out), "-j", "1",
                 "--no-progress"]) == 2
    assert "sweep: is a symbolic link" in capsys.readouterr().err
    assert list((tmp_path / "elsewhere").iterdir()) == []


@pytest.mark.parametrize("kind", ["file", "dangling link"])
def test_output_option_not_a_folder_is_one_line(kind, tmp_path, capsys):
    o = tmp_path / "o"
    if kind == "file":
        o.write_text("x")
    else:
        os.symlink(tmp_path / "missing", o)
    for cmd in (["build", str(HOEKEN), "--format", "stl"], ["check", str(HOEKEN), "--poses", "2"]):
        assert main(cmd + ["-o", str(o)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith(f"cadgen {cmd[0]}: -o: '{o}'"), err


def test_a_read_only_file_system_is_one_line(tmp_path, capsys):
    """A read-only output disk (a tmpfs remounted read-only: root ignores a folder's modes, not
    a read-only mount): exit 2, one line naming the path, the earlier build untouched."""
    disk = tmp_path / "ro"
    if os.geteuid() != 0 or not _tmpfs(disk, "1m"):
        pytest.skip("needs root and tmpfs mounts")
    try:
        d, res, shared = built("hoeken")
        out = disk / "out"
        out.mkdir()
        os.symlink(shared / ".cache", out / ".cache")
        (out / "hoeken").mkdir()
        (out / "hoeken" / "keep.txt").write_text("old")
        assert subprocess.run(["mount", "-o", "remount,ro", str(disk)]).returncode == 0
        for argv in (["build", str(HOEKEN), "-o", str(out), "--format", "stl"],
                     ["build", str(HOEKEN), "-o", str(disk / "new"), "--format", "stl"]):
            assert main(argv) == 2
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and str(disk) in err and "Read-only file system" in err, err
        assert (out / "hoeken" / "keep.txt").read_text() == "old"
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


@pytest.mark.parametrize("torn", ["bom.json", "check.json"])
def test_a_torn_earlier_output_read_back_is_one_line(torn, tmp_path, capsys):
    """`cadgen report --no-build` reads bom.json / check.json of earlier runs: a torn one was
    a JSONDecodeError traceback."""
    folder = tmp_path / "hoeken"
    folder.mkdir()
    (folder / torn).write_text('{"items": [')
    assert main(["report", str(HOEKEN), "-o", str(tmp_path), "--no-build", "--no-check"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{folder / torn}: is not valid JSON" in err, err


# ----------------------------------------------------------------------------- modes
def _modes(folder: Path) -> set:
    return {(p.is_dir(), stat.S_IMODE(p.lstat().st_mode)) for p in [folder, *folder.rglob("*")]
            if not p.is_symlink()}


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_outputs_follow_the_umask(umask, tmp_path):
    """Before: out/<name>/ was 0700 (mkdtemp) and atomically written files 0600 (mkstemp)."""
    from cadgen.fileio import atomic_write
    out = _out_with_cache(tmp_path)
    old = os.umask(umask)
    try:
        build(load_design(HOEKEN), out, ["stl", "dxf", "svg"])
        atomic_write(out / "hoeken" / "extra" / "check.json", "{}")
        from cadgen.sweeps import run_sweep
        run_sweep(HOEKEN, ["linkage.crank=18:22:2"], out=out, jobs=1, progress=False)
    finally:
        os.umask(old)
    assert _modes(out / "hoeken") == {(True, 0o777 & ~umask), (False, 0o666 & ~umask)}


def test_the_mode_survives_a_cached_rebuild_and_an_atomic_replace(tmp_path):
    from cadgen.fileio import atomic_write
    p = tmp_path / "f.txt"
    old = os.umask(0o002)
    try:
        atomic_write(p, "a")
        atomic_write(p, "b")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o664 and p.read_text() == "b"
    assert [q.name for q in tmp_path.iterdir()] == ["f.txt"]


# ----------------------------------------------------------------------------- full disk
def _tmpfs(path: Path, size: str) -> bool:
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                       capture_output=True)
    return r.returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    disk = tmp_path / "disk"
    if os.geteuid() != 0 or not _tmpfs(disk, "256k"):
        pytest.skip("needs root and tmpfs mounts for a real full disk")
    yield disk
    subprocess.run(["umount", "-l", str(disk)], capture_output=True)


def test_a_full_disk_is_one_line_and_leaves_no_temporaries(small_disk, capsys):
    """A real full disk (a 256 kB tmpfs): while building the cache (no room for the parts), and
    while assembling the output (the cache elsewhere): exit 2, one line naming a path under
    the disk, no *.tmp nor .build- folder left, an earlier out/<name>/ untouched."""
    out = small_disk / "out"
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "stl,step"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(small_disk) in err and "No space left" in err, err
    junk = [p for p in small_disk.rglob("*") if p.name.endswith(".tmp") or p.name.startswith(".build-")]
    assert junk == []
    shutil.rmtree(out)
    # the cache on a roomy disk: the output folder itself does not fit
    d, res, shared = built("hoeken")
    out.mkdir()
    os.symlink(shared / ".cache", out / ".cache")
    (out / "hoeken").mkdir()
    (out / "hoeken" / "keep.txt").write_text("old build")
    assert main(["build", str(HOEKEN), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left" in err, err
    assert (out / "hoeken" / "keep.txt").read_text() == "old build"
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [".cache"]

"""File-system errors of every command are one line naming the path, exit 2 (issue 14): an
output that is a folder where a file goes, a file where a folder goes; nothing half-written
(no temporary left beside the target). A bad CADGEN_JOBS is one line naming it, exit 2."""

import pytest

from cadgen.cli import main
from cadgen.errors import os_error_text

from conftest import ROOT

D = ROOT / "designs"


@pytest.mark.parametrize("argv, target, what", [
    (["synth", str(D / "specs" / "rau.toml"), "--no-progress", "-o", "{dir}"], "{dir}", "Is a directory"),
    (["nomogram", "rau", "-o", "{file}"], "{file}/rau.csv", "Not a directory"),
])
def test_an_output_of_the_wrong_kind_is_one_line(argv, target, what, tmp_path, capsys):
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("x")
    fill = {"dir": str(tmp_path / "d"), "file": str(tmp_path / "f")}
    argv = [a.format(**fill) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err == f"cadgen {argv[0]}: {target.format(**fill)!r}: {what}\n", err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f"]      # no temporary left
    assert list((tmp_path / "d").iterdir()) == []


def test_os_error_text_names_the_destination_of_a_rename():
    exc = OSError(21, "Is a directory")
    exc.filename, exc.filename2 = "/tmp/.x.tmp", "out/x"
    assert os_error_text(exc) == "'out/x': Is a directory"
    e2 = OSError(28, "No space left on device")
    assert os_error_text(e2) == "No space left on device"
    e2.filename = "p" * 5000
    assert len(os_error_text(e2)) == 1000 and "\n" not in os_error_text(e2)


@pytest.mark.parametrize("value", ["abc", "0", "-2", "1.5", "99999"])
def test_a_bad_cadgen_jobs_is_one_line_naming_it(value, tmp_path, capsys, monkeypatch):
    """CADGEN_JOBS is read in one place (cadgen.limits): a value that is not a whole number of
    processes is refused before any work, one line naming it, exit 2, nothing written."""
    monkeypatch.setenv("CADGEN_JOBS", value)
    out = tmp_path / "o"
    assert main(["check", str(ROOT / "designs" / "hoeken.toml"), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("cadgen check: CADGEN_JOBS: must be a whole number")
    assert repr(value) in err and not out.exists()


def test_cadgen_jobs_sets_the_processes_of_the_check_and_the_build(monkeypatch):
    import os

    from cadgen.export import forked
    from cadgen.limits import jobs
    from cadgen.validation import parallel
    monkeypatch.setenv("CADGEN_JOBS", " 3 ")
    assert jobs() == parallel.jobs() == 3
    monkeypatch.setenv("CADGEN_JOBS", "1")
    assert jobs() == 1 and not forked.enabled()
    monkeypatch.delenv("CADGEN_JOBS")
    assert jobs() == len(os.sched_getaffinity(0))
    assert forked.enabled() == (jobs() >= 2)

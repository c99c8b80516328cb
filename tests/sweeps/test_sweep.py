"""cadgen sweep: input errors exit 2 naming the key, grid and Latin-hypercube plans, the
vectorised analyze equals cadgen.analyze exactly, failing variants are recorded, resuming
(--limit, a killed run, a torn part file), CSV = Parquet, a Dask LocalCluster gives the same
table as the local pool, and a small build+check sweep."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import cadgen
from cadgen.cli import main
from cadgen.design import apply_overrides, from_dict
from cadgen.errors import DesignError
from cadgen.sweeps import (COLUMNS, analysis_row, analyze_batch, make_plan, parse_vary, read_records,
                          resolve_vary, run_sweep, variant_key)

from conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"
PY = sys.executable


def raw_of(path: Path) -> dict:
    return tomllib.loads(path.read_text())


def csv_rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def norm(rows: list[dict]) -> list[tuple]:
    """Rows as sorted tuples (floats exact), for comparing two runs."""
    return sorted(tuple(sorted((k, v) for k, v in r.items())) for r in rows)


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("vary, where", [
    ("linkage.nope=1:2:3", "linkage.nope: unknown key"),
    ("frame.crank=1:2:3", "frame.crank: unknown key"),
    ("linkage.crank=22:18:5", "linkage.crank: LO must be <= HI"),
    ("linkage.crank=18:22:0", "linkage.crank: N must be >= 1"),
    ("linkage.crank=18:22:x", "linkage.crank: N must be a whole number"),
    ("linkage.crank=a:22:3", "linkage.crank: LO must be a number"),
    ("linkage.branch=0:1:2", "linkage.branch: is not a numeric key (it is 'open')"),
    ("hardware.material=0:1:2", "hardware.material: is not a numeric key"),
    ("linkage.tracer=0:1:2", "linkage.tracer: is a pair"),
    ("linkage.tracer[2]=0:1:2", "linkage.tracer[2]: a pair has elements"),
    ("linkage.crank[0]=0:1:2", "linkage.crank[0]: linkage.crank is not a pair"),
    ("linkage.crank", "--vary: must be KEY=LO:HI:N"),
    ("linkage.crank=18", "linkage.crank: the range must be LO:HI:N"),
])
def test_bad_vary_exits_2_naming_the_key(vary, where, tmp_path, capsys):
    rc = main(["sweep", str(HOEKEN), "--vary", vary, "-o", str(tmp_path), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2
    assert where in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "hoeken" / "sweep").exists()


@pytest.mark.parametrize("argv, where", [
    (["--steps", "analyze,mill"], "--steps: unknown step 'mill'"),
    (["--sample", "lhs"], "--variants: --sample lhs needs --variants M"),
    (["--vary", "linkage.crank=18:22:3"], "--vary linkage.crank: is given twice"),
    (["--format", "obj"], "--format: unknown format 'obj'"),
    (["--limit", "-1"], "--limit: must be >= 0"),
])
def test_bad_options_exit_2(argv, where, tmp_path, capsys):
    rc = main(["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:3", "-o", str(tmp_path),
               "--no-progress", *argv])
    assert rc == 2
    assert where in capsys.readouterr().err


def test_missing_design_exits_2(tmp_path, capsys):
    rc = main(["sweep", str(tmp_path / "none.toml"), "--vary", "linkage.crank=1:2:2"])
    assert rc == 2 and "no such file" in capsys.readouterr().err


# ----------------------------------------------------------------------------- plans
def test_grid_is_the_full_factorial_last_key_fastest():
    raw = raw_of(HOEKEN)
    vs = resolve_vary([parse_vary("linkage.crank=18:22:3"), parse_vary("linkage.tracer[0]=90:110:2")], raw)
    plan = make_plan(vs, "grid")
    assert plan == [{"linkage.crank": c, "linkage.tracer[0]": u}
                    for c in (18.0, 20.0, 22.0) for u in (90.0, 110.0)]
    assert make_plan([resolve_vary([parse_vary("linkage.crank=18:22:1")], raw)[0]]) == [{"linkage.crank": 18.0}]


def test_integer_keys_get_integer_values():
    raw = raw_of(HOEKEN)
    (v,) = resolve_vary([parse_vary("motion.samples=101:201:4")], raw)
    assert v.integer
    assert [p["motion.samples"] for p in make_plan([v])] == [101, 134, 168, 201]
    (v,) = resolve_vary([parse_vary("motion.samples=100:102:5")], raw)
    assert [p["motion.samples"] for p in make_plan([v])] == [100, 101, 102]   # made unique


def test_lhs_is_seeded_and_stratified():
    raw = raw_of(HOEKEN)
    vs = resolve_vary([parse_vary("linkage.crank=18:22"), parse_vary("linkage.coupler=45:55:9")], raw)
    m = 40
    a = make_plan(vs, "lhs", m, seed=3)
    assert a == make_plan(vs, "lhs", m, seed=3)
    assert a != make_plan(vs, "lhs", m, seed=4)
    for v in vs:
        x = np.array([p[v.key] for p in a])
        assert np.all((x >= v.lo) & (x <= v.hi))
        bins = np.floor((x - v.lo) / (v.hi - v.lo) * m).astype(int)
        assert sorted(bins) == list(range(m))     # one point in each of the m strata


def test_variant_key_depends_on_design_and_overrides_only():
    k = variant_key("d1", {"linkage.crank": 20.0, "linkage.tracer": [100.0, 0.0]})
    assert k == variant_key("d1", {"linkage.tracer": [100.0, 0.0], "linkage.crank": 20.0})
    assert k != variant_key("d2", {"linkage.crank": 20.0, "linkage.tracer": [100.0, 0.0]})
    assert k != variant_key("d1", {"linkage.crank": 20.000000001, "linkage.tracer": [100.0, 0.0]})


# ----------------------------------------------------------------------------- exactness
@pytest.mark.parametrize("design", ["hoeken", "chebyshev", "rau"])
def test_vectorised_analyze_equals_cadgen_analyze_exactly(design):
    raw = raw_of(ROOT / "designs" / f"{design}.toml")
    if raw["linkage"]["kind"] != "fourbar":
        pytest.skip("not a four-bar")
    rng = np.random.default_rng(7)
    L = raw["linkage"]
    designs = []
    while len(designs) < 40:
        s = rng.uniform(0.97, 1.03, 4)
        ov = {"linkage.crank": L["crank"] * s[0], "linkage.coupler": L["coupler"] * s[1],
              "linkage.walker": L["walker"] * s[2],
              "linkage.tracer": [L["tracer"][0] * s[3], L["tracer"][1] + rng.uniform(-1, 1)],
              "motion.start_deg": raw["motion"]["start_deg"] + rng.uniform(-2, 2),
              "motion.samples": int(rng.choice([101, 361]))}
        try:
            designs.append(from_dict(apply_overrides(raw, ov)))
        except DesignError:
            continue
    got = analyze_batch(designs)
    for d, g in zip(designs, got):
        a = cadgen.analyze(d).to_dict()
        assert g["zone_width_mm"] == a["straightness"]["zone_width"]
        assert g["stroke_mm"] == a["straightness"]["stroke"]
        assert g["velocity_variation"] == a["straightness"]["velocity_variation"]
        assert g["transmission_min_deg"] == a["transmission_angle_deg"]["min"]
        assert g["transmission_max_deg"] == a["transmission_angle_deg"]["max"]


def test_cardan_variants_go_through_analyze(tmp_path):
    res = run_sweep(ROOT / "designs" / "cardan.toml", ["linkage.module=1.0:1.4:3"], out=tmp_path,
                    jobs=1, progress=False)
    assert res.counts["ok"] == 3
    raw = raw_of(ROOT / "designs" / "cardan.toml")
    for r in res.rows:
        d = from_dict(apply_overrides(raw, {"linkage.module": r["linkage.module"]}))
        ref = analysis_row(d)
        assert r["zone_width_mm"] == ref["zone_width_mm"] and r["stroke_mm"] == ref["stroke_mm"]


# ----------------------------------------------------------------------------- the table
VARY_FAILING = ["linkage.crank=5:60:6", "linkage.tracer[0]=-20:100:3"]


def test_failing_variants_are_recorded_and_the_sweep_goes_on(tmp_path, capsys):
    rc = main(["sweep", str(HOEKEN), *sum((["--vary", v] for v in VARY_FAILING), []),
               "-o", str(tmp_path)])
    cap = capsys.readouterr()
    assert rc == 0
    assert "sweep hoeken: 18/18 variants run" in cap.err      # progress: one line per tenth (no tty)
    sweep = tmp_path / "hoeken" / "sweep"
    rows = csv_rows(sweep / "sweep.csv")
    assert len(rows) == 18
    assert list(rows[0]) == (["variant", "index", "linkage.crank", "linkage.tracer[0]"] + list(COLUMNS))
    bad = [r for r in rows if r["status"] == "error"]
    good = [r for r in rows if r["status"] == "ok"]
    assert bad and good
    for r in bad:
        assert r["passed"] == "False" and r["error"] and r["zone_width_mm"] == ""
        assert r["error"].startswith(("motion: ", "linkage.crank: ")), r["error"]
    assert {r["error"].split(":")[0] for r in bad} == {"motion", "linkage.crank"}
    # the error text is what loading that variant by hand says
    raw = raw_of(HOEKEN)
    r = bad[0]
    with pytest.raises(DesignError) as ei:
        from_dict(apply_overrides(raw, {"linkage.crank": float(r["linkage.crank"]),
                                        "linkage.tracer": [float(r["linkage.tracer[0]"]), 0.0]}))
    assert str(ei.value) == r["error"]
    # Parquet holds the same table as the CSV, with types
    t = pq.read_table(sweep / "sweep.parquet").to_pylist()
    assert len(t) == 18
    for a, b in zip(t, rows):
        for k, v in a.items():
            if isinstance(v, float):
                assert v == float(b[k])
            elif v is None:
                assert b[k] == ""
            else:
                assert str(v) == b[k]
    summary = (sweep / "summary.md").read_text()
    assert "Straightest" in summary and "Longest stroke" in summary
    assert "motion: the motion interval crosses a change point" in summary
    # the ranking holds passing rows only, best first
    best = min(good, key=lambda r: float(r["zone_width_mm"]))
    assert best["variant"] in summary.split("## Longest")[0].split("| 1 |")[1].split("\n")[0]


def test_resume_with_limit_and_a_torn_part_file(tmp_path):
    vary = ["linkage.crank=18:22:5", "linkage.walker=48:52:4"]
    a = run_sweep(HOEKEN, vary, out=tmp_path / "a", limit=7, jobs=2, progress=False)
    assert a.ran == 7 and a.counts["pending"] == 13
    parts = tmp_path / "a" / "hoeken" / "sweep" / "parts"
    assert len(read_records(parts)) == 7
    # a torn last line (a write cut short) is ignored, not fatal
    with open(next(parts.glob("*.jsonl")), "a") as fh:
        fh.write('{"key": "abc", "v": 1, "zone_wid')
    b = run_sweep(HOEKEN, vary, out=tmp_path / "a", jobs=2, progress=False)
    assert (b.ran, b.reused, b.counts["pending"]) == (13, 7, 0)
    c = run_sweep(HOEKEN, vary, out=tmp_path / "a", jobs=2, progress=False)
    assert (c.ran, c.reused) == (0, 20)
    fresh = run_sweep(HOEKEN, vary, out=tmp_path / "b", jobs=1, progress=False)
    assert norm(csv_rows(tmp_path / "a" / "hoeken" / "sweep" / "sweep.csv")) == \
        norm(csv_rows(tmp_path / "b" / "hoeken" / "sweep" / "sweep.csv"))
    # another plan reuses the variants it shares; --set changes the base digest: all new
    d = run_sweep(HOEKEN, ["linkage.crank=18:22:9", "linkage.walker=48:52:4"], out=tmp_path / "a",
                  jobs=1, progress=False)
    assert (d.ran, d.reused) == (16, 20)    # crank 18, 19, ... 22 were done; 18.5, 19.5, ... not
    e = run_sweep(HOEKEN, ["linkage.crank=18:22:3"], out=tmp_path / "a", jobs=1, progress=False,
                  overrides={"linkage.walker": 50.5})
    assert e.ran == 3 and e.reused == 0


def test_a_killed_sweep_resumes(tmp_path):
    """SIGKILL mid-run (no clean-up at all): finished batches are kept, the rest is redone."""
    argv = [PY, "-m", "cadgen.cli", "sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:100",
            "--vary", "linkage.walker=48:52:60", "-o", str(tmp_path), "-j", "1", "--no-progress", "-q"]
    parts = tmp_path / "hoeken" / "sweep" / "parts"
    p = subprocess.Popen(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    t0 = time.time()
    while time.time() - t0 < 60 and not (parts.is_dir() and any(parts.glob("*.jsonl"))):
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    done = len(read_records(parts))
    assert 0 < done < 6000
    assert not list(parts.glob("*.tmp"))      # a part file is there whole or not at all
    r = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f"({6000 - done} run, {done} reused)" in r.stdout
    rows = csv_rows(tmp_path / "hoeken" / "sweep" / "sweep.csv")
    assert len(rows) == 6000 and all(x["status"] == "ok" for x in rows)


# ----------------------------------------------------------------------------- Dask
def test_dask_local_cluster_gives_the_same_table_as_the_local_pool(tmp_path):
    distributed = pytest.importorskip("distributed")
    vary = ["linkage.crank=5:40:7", "linkage.tracer[0]=80:120:5"]
    local = run_sweep(HOEKEN, vary, out=tmp_path / "local", jobs=2, progress=False)
    with distributed.LocalCluster(n_workers=3, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        dask = run_sweep(HOEKEN, vary, out=tmp_path / "dask", scheduler=cluster.scheduler_address,
                         progress=False, batch_size=4)
        with distributed.Client(cluster.scheduler_address) as client:
            ran_on = client.run(lambda: os.getpid())
    assert len(ran_on) == 3 and os.getpid() not in ran_on.values()
    assert dask.ran == 35 and dask.counts["error"] > 0 and dask.counts["ok"] > 0
    a = csv_rows(local.files["csv"])
    b = csv_rows(dask.files["csv"])
    assert norm(a) == norm(b)
    assert pq.read_table(local.files["parquet"]).equals(pq.read_table(dask.files["parquet"]))


@pytest.mark.parametrize("address, msg", [
    ("nonsense://x:1", "--scheduler: not a scheduler address 'nonsense://x:1'"),
    ("127.0.0.1:notaport", "--scheduler: not a scheduler address"),
])
def test_bad_scheduler_address_exits_2(address, msg, tmp_path, capsys):
    rc = main(["sweep", str(HOEKEN), "--vary", "linkage.crank=18:22:2", "-o", str(tmp_path),
               "--scheduler", address, "--no-progress"])
    assert rc == 2 and msg in capsys.readouterr().err
    assert not (tmp_path / "hoeken" / "sweep").exists()     # refused before any work


def test_unreachable_scheduler_is_an_input_error(tmp_path):
    with pytest.raises(DesignError, match="--scheduler: cannot connect to 'tcp://127.0.0.1:1'"):
        run_sweep(HOEKEN, ["linkage.crank=18:22:2"], out=tmp_path, scheduler="tcp://127.0.0.1:1",
                  progress=False, connect_timeout=1)
    assert not (tmp_path / "hoeken" / "sweep").exists()     # nothing half-written


# ----------------------------------------------------------------------------- build + check
def test_build_and_check_sweep(tmp_path):
    vary = ["linkage.crank=19:21:2", "checks.transmission_angle[0]=0:30:2"]
    # OpenCascade first runs in this process (as after any build here): the pool's workers must
    # not inherit its thread pool by fork (they used to hang in OSD_ThreadPool)
    one = run_sweep(HOEKEN, ["linkage.crank=19:19:1", "checks.transmission_angle[0]=0:0:1"],
                    steps="build", out=tmp_path, jobs=1, progress=False)
    assert one.counts["ok"] == 1
    res = run_sweep(HOEKEN, vary, steps="analyze,build,check", out=tmp_path, jobs=2,
                    progress=False, poses=90)
    rows = {(r["linkage.crank"], r["checks.transmission_angle[0]"]): r for r in res.rows}
    assert len(rows) == 4
    sweep = tmp_path / "hoeken" / "sweep"
    for (crank, tmin), r in rows.items():
        vdir = sweep / "variants" / r["variant"]
        assert (vdir / ".cache").resolve() == (tmp_path / ".cache").resolve()   # shared part cache
        bom = json.loads((vdir / "hoeken" / "bom.json").read_text())
        assert r["mass_g"] == bom["total_mass_g"] > 0
        chk = json.loads((vdir / "hoeken" / "check.json").read_text())
        cl = [v["value"] for v in chk["verdicts"] if v["check"] == "clearance"]
        assert r["min_clearance_mm"] == min(cl) > 0
        assert r["check_passed"] is chk["passed"]
        if tmin == 0:
            assert r["status"] == "ok" and r["passed"] and r["error"] is None
        else:   # the transmission angle leaves [30, 180] deg over the full turn
            assert r["status"] == "fail" and not r["passed"] and r["checks_failed"] == 1
            assert r["error"].startswith("check: transmission_angle linkage:")
    # mass follows the crank length; the check threshold does not change the parts
    assert rows[(19.0, 0.0)]["mass_g"] == rows[(19.0, 30.0)]["mass_g"] < rows[(21.0, 0.0)]["mass_g"]
    # a build + check record stands in for analyze only; an analyze-only one not for build
    from cadgen.sweeps import covers
    assert covers({"steps": ["analyze", "build", "check"]}, ("analyze",))
    assert not covers({"steps": ["analyze"]}, ("analyze", "build"))
    again = run_sweep(HOEKEN, vary, steps="analyze", out=tmp_path, progress=False)
    assert again.ran == 0 and again.reused == 4


def test_later_part_file_wins_within_one_second(tmp_path):
    from cadgen.sweeps import RECORD_VERSION, read_records, write_records
    parts = tmp_path / "parts"
    for i in range(20):    # many writes inside one second: the last record of a key must win
        write_records(parts, [{"v": RECORD_VERSION, "key": "k", "i": i,
                               "steps": ["build"] if i < 19 else ["analyze", "build"]}])
    assert read_records(parts)["k"]["i"] == 19


def test_a_toml_date_in_the_base_design_is_recorded_not_a_traceback(tmp_path, capsys):
    """The base digest was a plain JSON dump, which a TOML date broke with a TypeError."""
    f = tmp_path / "d.toml"
    f.write_text(HOEKEN.read_text() + "\n[hardware]\nmaterial = 1979-05-27\n")
    rc = main(["sweep", str(f), "--vary", "linkage.crank=19:21:2", "-o", str(tmp_path / "out"),
               "--no-progress", "-q"])
    err = capsys.readouterr().err
    assert rc == 1 and "no variant passes" in err and "Traceback" not in err
    with open(tmp_path / "out" / "hoeken" / "sweep" / "sweep.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["error", "error"]
    assert all("hardware.material: must be a string" in r["error"] for r in rows)

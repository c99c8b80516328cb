"""Fuzz at the TOML-document level (issue 14): random valid TOML documents, made from the
shipped designs and specs by random edits (any key, known or not, set to dates, datetimes,
times, huge integers, NaN and infinities, unicode and long strings, deep tables and arrays,
or removed), go through analyze, synth, build and sweep: each run either exits 2 with one line
naming what is wrong, or gives a valid result; never a traceback (an exception out of
``cadgen.cli.main`` fails the test with it).

The budget is kept small for CI. Build is fuzzed through the loader and the hardware layout
(what decides whether a build starts: ``api.check_inputs``), and only a few examples are
really built (~5 s each); synth uses the fast methods' specs (rau, points, positions) with the
optimiser's iterations forced low.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

tomli_w = pytest.importorskip("tomli_w")

from cadgen.cli import main
from cadgen.design import schema as D
from cadgen.design.tables import TABLE_KEYS

from conftest import ROOT

DESIGNS = {p.stem: tomllib.loads(p.read_text()) for p in sorted((ROOT / "designs").glob("*.toml"))}
SPECS = {p.stem: tomllib.loads(p.read_text()) for p in sorted((ROOT / "designs" / "specs").glob("*.toml"))
         if p.stem in ("rau", "points", "positions", "positions_finite")}

#: every key a design may have, as (table, key), plus top-level keys: the edits hit real keys
DESIGN_KEYS = sorted({("linkage", k) for k in {**D.LINKAGE_COMMON, **D.FOURBAR_KEYS, **D.CARDAN_KEYS}}
                     | {("motion", k) for k in D.MOTION_KEYS}
                     | {(t, k) for t, keys in TABLE_KEYS.items() for k in keys}
                     | {(None, k) for k in ("schema", "name", "description")}, key=str)

#: CADGEN_FUZZ_SCALE=N runs N times the examples with fresh random draws (a local, longer
#: hunt); by default the draws are derandomized, so that CI runs the same examples every time
SCALE = int(os.environ.get("CADGEN_FUZZ_SCALE", "0") or 0)
SETTINGS = dict(deadline=None, derandomize=not SCALE, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.function_scoped_fixture])  # capsys: read each run

# ----------------------------------------------------------------------------- strategies
plausible = st.one_of(st.floats(0.1, 200.0), st.integers(1, 200), st.sampled_from([0.5, 2.0, 3.0]))
scalars = st.one_of(
    plausible,
    st.integers(min_value=-(2**64), max_value=2**64),
    st.sampled_from([0, 1, -1, 2, 8, 2**31, 2**63, 2**63 - 1, -(2**63), 10**400, 7, 1000, 2001]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-300, 5e-324, 1e12, 1e13, 90.0, 270.0, 360.0]),
    st.booleans(),
    st.text(max_size=20),
    st.text(alphabet=st.characters(codec="utf-8"), min_size=1, max_size=8).map(lambda s: s * 2000),
    st.dates(), st.datetimes(), st.times(),
    st.sampled_from(["open", "crossed", "fourbar", "cardan", "hoeken", "hoeken\n", "../x", "a" * 300]),
)
values = st.recursive(scalars, lambda ch: st.lists(ch, max_size=3)
                      | st.dictionaries(st.text(min_size=1, max_size=6), ch, max_size=3), max_leaves=6)


def _deep(n: int, kind: str) -> str:
    if kind == "array":
        return "[" * n + "1" + "]" * n
    return "{a = " * n + "1" + "}" * n


edit = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(DESIGN_KEYS), values),
    st.tuples(st.just("set"), st.tuples(st.sampled_from(["linkage", "motion", "hardware", "gears",
                                                          "checks", "load", None]),
                                        st.text(min_size=1, max_size=10)), values),
    st.tuples(st.just("drop"), st.sampled_from(DESIGN_KEYS), st.none()),
    st.tuples(st.just("drop-table"), st.sampled_from(["linkage", "motion", "hardware", "gears",
                                                      "checks"]), st.none()),
)
deep_tail = st.one_of(st.just(""), st.tuples(st.integers(20, 1200), st.sampled_from(["array", "table"]))
                      .map(lambda t: f"\n[zz]\nx = {_deep(*t)}\n"),
                      st.integers(4000, 6000).map(lambda n: f"\n[zz]\nbig = {'9' * n}\n"))


def _apply(base: dict, edits) -> dict:
    import copy
    d = copy.deepcopy(base)
    for op, where, val in edits:
        if op == "drop-table":
            d.pop(where, None)
            continue
        *tables, key = [w for w in where if w is not None]
        node = d
        for t in tables:        # (table, ..., key): a missing or non-table step is made a table
            if not isinstance(node.get(t), dict):
                if op == "drop":
                    break
                node[t] = {}
            node = node[t]
        else:
            if op == "set":
                node[key] = val
            else:
                node.pop(key, None)
    return d


def _paths(doc: dict, prefix=()) -> set:
    """Every key path of a parsed document (tables followed to their keys)."""
    got = set()
    for k, v in doc.items():
        got.add(prefix + (k,))
        if isinstance(v, dict):
            got |= _paths(v, prefix + (k,))
    return got


def _document(base: dict, edits, tail: str) -> str:
    try:
        text = tomli_w.dumps(_apply(base, edits))
    except (TypeError, ValueError, RecursionError):
        assume(False)       # not a TOML document (tomli_w refuses it): not this test's input
    text += tail
    try:
        tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        assume(False)       # valid TOML only (invalid TOML has its own tests)
    except (RecursionError, ValueError):
        pass                # valid, only too deep or too long a number for tomllib: exit 2
    return text


designs = st.tuples(st.sampled_from(sorted(DESIGNS)), st.lists(edit, min_size=1, max_size=4), deep_tail)


#: exit codes seen per command (printed at the end with -s; a fuzz that never reaches a valid
#: result would test the refusals only)
SEEN: dict = {}


def _run(argv, capsys) -> tuple[int, str, str]:
    rc = main(argv)
    cap = capsys.readouterr()
    SEEN.setdefault(argv[0], {}).setdefault(rc, 0)
    SEEN[argv[0]][rc] += 1
    return rc, cap.out, cap.err


def _one_line_or_result(rc, out, err, command, ok=(0,)):
    if rc == 2:
        assert err.startswith(f"cadgen {command}: ") and err.count("\n") == 1, err
        assert len(err) < 2100, len(err)          # key and message are cut to 1000 characters
    else:
        assert rc in ok, (rc, err)


def _write(text: str) -> Path:
    d = Path(tempfile.mkdtemp(prefix="cadgen-fuzz-"))
    p = d / "design.toml"
    p.write_text(text, encoding="utf-8")
    return p


# ----------------------------------------------------------------------------- analyze
@settings(max_examples=150 * max(1, SCALE), **SETTINGS)
@given(case=designs)
def test_fuzz_analyze(case, capsys):
    stem, edits, tail = case
    p = _write(_document(DESIGNS[stem], edits, tail))
    rc, out, err = _run(["analyze", str(p), "--json"], capsys)
    _one_line_or_result(rc, out, err, "analyze")
    if rc == 0:
        d = json.loads(out)
        s = d["straightness"]
        assert math.isfinite(s["zone_width"]) and s["zone_width"] >= 0


# ----------------------------------------------------------------------------- build
@settings(max_examples=150 * max(1, SCALE), **SETTINGS)
@given(case=designs)
def test_fuzz_build_inputs(case, capsys):
    """What decides whether a build starts: the loader and the hardware layout (every layout
    error is a DesignError naming its key)."""
    from cadgen.api import check_inputs, load_design
    from cadgen.errors import DesignError
    stem, edits, tail = case
    p = _write(_document(DESIGNS[stem], edits, tail))
    try:
        d = load_design(p)
        check_inputs(d)
    except DesignError as exc:
        assert "\n" not in str(exc) and len(str(exc)) <= 2001


@settings(max_examples=4 * max(1, SCALE), **SETTINGS)
@given(case=st.tuples(st.sampled_from(["hoeken", "chebyshev"]),
                      st.lists(st.tuples(st.just("set"), st.sampled_from(
                          [k for k in DESIGN_KEYS if k[0] == "hardware"]), st.one_of(plausible, scalars)),
                          min_size=0, max_size=2), st.just("")))
def test_fuzz_build_for_real(case, capsys, tmp_path_factory):
    stem, edits, tail = case
    p = _write(_document(DESIGNS[stem], edits, tail))
    out = tmp_path_factory.mktemp("fuzzbuild")
    from _builds import built
    os.symlink(built("hoeken")[2] / ".cache", out / ".cache")     # unchanged parts are reused
    rc, so, err = _run(["build", str(p), "-o", str(out), "--format", "stl"], capsys)
    _one_line_or_result(rc, so, err, "build")
    if rc == 0:
        name = tomllib.loads(p.read_text())["name"]
        man = json.loads((out / name / "manifest.json").read_text())
        assert all((out / name / f).is_file() for f in man["files"])


# ----------------------------------------------------------------------------- sweep
@settings(max_examples=25 * max(1, SCALE), **SETTINGS)
@given(case=designs, vary=st.sampled_from(["linkage.crank=18:22:2", "motion.end_deg=200:260:2",
                                 "hardware.link_width=6:12:2"]))
def test_fuzz_sweep(case, vary, capsys, tmp_path_factory):
    stem, edits, tail = case
    p = _write(_document(DESIGNS[stem], edits, tail))
    out = tmp_path_factory.mktemp("fuzzsweep")
    rc, so, err = _run(["sweep", str(p), "--vary", vary, "-o", str(out), "-j", "1", "--no-progress",
                        "-q"], capsys)
    _one_line_or_result(rc, so, err, "sweep", ok=(0, 1))     # 1: no variant passes (a verdict)
    if rc in (0, 1):
        assert "variants" in so


# ----------------------------------------------------------------------------- hostile --set
set_values = st.one_of(
    values.map(lambda v: _toml_value(v)),
    st.text(max_size=40),
    st.sampled_from(["[" * 2000 + "]" * 2000, "{a=" * 500 + "1" + "}" * 500, "1979-05-27",
                     "1979-05-27T07:32:00Z", "07:32:00", "9" * 5000, "nan", "-inf", "1e308",
                     "'x'" + " " * 10, '"\u0000"', "x" * 1_000_000]),
)


def _toml_value(v) -> str:
    try:
        return tomli_w.dumps({"v": v})[4:].strip()
    except (TypeError, ValueError, RecursionError):
        return "1"


@settings(max_examples=120 * max(1, SCALE), **SETTINGS)
@given(sets=st.lists(st.tuples(st.one_of(st.sampled_from(DESIGN_KEYS).map(
    lambda k: f"{k[0]}.{k[1]}" if k[0] else k[1]), st.text(max_size=12)), set_values),
    min_size=1, max_size=3), stem=st.sampled_from(sorted(DESIGNS)))
def test_fuzz_hostile_set(sets, stem, capsys):
    argv = ["analyze", str(ROOT / "designs" / f"{stem}.toml"), "--json"]
    for k, v in sets:
        argv += ["--set", f"{k}={v}"]
    rc, out, err = _run(argv, capsys)
    _one_line_or_result(rc, out, err, "analyze")
    if rc == 0:
        json.loads(out)


# ----------------------------------------------------------------------------- synth
#: every key path of every shipped spec (sub-tables such as synthesis.line or
#: synthesis.constraints.ratio_bounds included), plus the top-level keys
SPEC_KEYS = sorted(set().union(*(_paths(d) for d in SPECS.values()))
                   | {(k,) for k in ("schema", "name", "description")}
                   | {("synthesis", k) for k in ("method", "seed", "family", "branch", "samples",
                                                 "output_samples")})
spec_edit = st.one_of(
    st.tuples(st.just("set"), st.sampled_from(SPEC_KEYS), values),
    st.tuples(st.just("set"), st.tuples(st.just("synthesis"), st.text(min_size=1, max_size=8)), values),
    st.tuples(st.just("drop"), st.sampled_from(SPEC_KEYS), st.none()),
)


@settings(max_examples=40 * max(1, SCALE), **SETTINGS)
@given(stem=st.sampled_from(sorted(SPECS)), edits=st.lists(spec_edit, min_size=1, max_size=3),
       tail=deep_tail)
def test_fuzz_synth(stem, edits, tail, capsys, tmp_path_factory):
    base = SPECS[stem]
    text = _document(base, edits, tail)
    p = _write(text)
    out = tmp_path_factory.mktemp("fuzzsynth") / "new.toml"
    rc, so, err = _run(["synth", str(p), "-o", str(out), "--no-progress", "--json",
                        "--set", "synthesis.maxiter=2", "--set", "synthesis.popsize=4"], capsys)
    _one_line_or_result(rc, so, err, "synth", ok=(0, 1))
    if rc == 0:
        assert json.loads(so)["design"]["schema"] == 1
        rc2, _, err2 = _run(["analyze", str(out)], capsys)     # what synth wrote is a design
        assert rc2 == 0, err2


def test_fuzz_reached_valid_results_too():
    """The fuzz above is not all refusals: some documents were valid and gave a result."""
    if not SEEN:
        pytest.skip("run with the fuzz tests")
    print({k: dict(sorted(v.items())) for k, v in SEEN.items()})
    assert SEEN.get("analyze", {}).get(0, 0) > 0, SEEN


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_an_endless_design_file_is_refused():
    """/dev/zero used to be read whole (memory without end): the read is bounded. Run in a
    child with its address space capped at 4 GiB, so that a regression fails this test
    instead of exhausting the machine."""
    import resource
    import subprocess
    import sys

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (4 * 2**30, 4 * 2**30))
    r = subprocess.run([sys.executable, "-m", "cadgen.cli", "analyze", "/dev/zero"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120, preexec_fn=cap)
    assert r.returncode == 2 and "larger than 16 MiB" in r.stderr and r.stderr.count("\n") == 1, r.stderr


# ----------------------------------------------------------------------------- the issue's cases
@pytest.mark.parametrize("sets, where", [
    (["linkage.tracer=[1e308, 0]"], "linkage.tracer[0]: must be at most 1e+12 in magnitude"),
    (["linkage.crank=1e308"], "linkage.crank: must be at most 1e+12 in magnitude"),
    ([f"linkage.crank={10**400}"], "linkage.crank: must be at most 1e+12 in magnitude, got an integer of 401 digits"),
    (["motion.start_deg=0", "motion.end_deg=1e-300"], "motion.end_deg: the interval 0..1e-300 deg is shorter than 1e-06 deg"),
    (["linkage.crank=" + "[" * 1000 + "]" * 1000], "linkage.crank: the value is nested too deeply"),
    (["linkage.crank=" + "9" * 5000], "linkage.crank: the value cannot be read"),
    (["hardware.link_width=1979-05-27T07:32:00Z"], "hardware.link_width: must be a number, got datetime.datetime"),
])
def test_the_hostile_values_of_the_issue_are_one_line(sets, where, capsys):
    """Each was a traceback (OverflowError, NaN into JSON, 'all points coincide',
    RecursionError, ValueError of the int digit limit)."""
    argv = ["analyze", str(ROOT / "designs" / "hoeken.toml"), "--json"]
    for x in sets:
        argv += ["--set", x]
    rc, out, err = _run(argv, capsys)
    assert rc == 2 and err.startswith(f"cadgen analyze: {where}") and err.count("\n") == 1, err[:300]


@pytest.mark.parametrize("body, where", [
    ("x = " + "[" * 1000 + "]" * 1000, "design: d.toml: tables or arrays nested too deeply"),
    ("[a]\nb = " + "{c = " * 999 + "1" + "}" * 999, "design: d.toml: tables or arrays nested too deeply"),
    ("[" + ".".join(["t"] * 40) + "]\nx = 1", "t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t.t: tables or arrays nested too deeply"),
    ("x = " + "9" * 5000, "design: d.toml: cannot be read: a number has more than 4300 digits"),
])
def test_deep_or_unreadable_documents_are_one_line(body, where, tmp_path, capsys):
    p = tmp_path / "d.toml"
    p.write_text(f'schema = 1\nname = "hoeken"\n{body}\n')
    rc, out, err = _run(["analyze", str(p)], capsys)
    assert rc == 2 and err.startswith(f"cadgen analyze: {where}") and err.count("\n") == 1, err[:300]

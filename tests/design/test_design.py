"""Design loading: every bad input gives exit 2 and one line naming the key; junk never crashes."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from cadgen.cli import main
from cadgen.design.schema import load_design
from cadgen.errors import DesignError

HOEKEN = Path(__file__).resolve().parents[2] / "designs" / "hoeken.toml"
CARDAN = Path(__file__).resolve().parents[2] / "designs" / "cardan.toml"


def run_cli(capsys, *argv):
    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


BAD_SETS = [
    (HOEKEN, "linkage.crank=-3", "linkage.crank: must be > 0, got -3"),
    (HOEKEN, "linkage.crank=0", "linkage.crank: must be > 0, got 0"),
    (HOEKEN, 'linkage.crank="twenty"', "linkage.crank: must be a number, got 'twenty'"),
    (HOEKEN, "linkage.crank=true", "linkage.crank: must be a number, got True"),
    (HOEKEN, "linkage.colour=3", "linkage.colour: unknown key"),
    (HOEKEN, "extra=1", "extra: unknown key"),
    (HOEKEN, "linkage.tracer=[1.0, 2.0, 3.0]", r"linkage.tracer: must be a list of 2 numbers \[x, y\], got 3 values"),
    (HOEKEN, 'linkage.branch="left"', "linkage.branch: must be one of 'open', 'crossed', got 'left'"),
    (HOEKEN, "linkage.ground=200", r"motion: the linkage cannot be assembled for crank 90.000..270.000 deg"),
    # L^2 = 20^2 + 85^2 - 2*20*85 cos(theta) > (50 + 50)^2 for theta in 134.309..225.691 deg
    (HOEKEN, "linkage.ground=85", r"motion: the linkage cannot be assembled for crank 134\.309\.\.225\.691 deg"),
    (HOEKEN, 'name="../x"', r"name: must be a plain slug .* got '../x'"),
    (HOEKEN, 'name="/tmp/x"', r"name: must be a plain slug .* got '/tmp/x'"),
    (HOEKEN, "motion.end_deg=80", r"motion.end_deg: must be > motion.start_deg \(90\), got 80"),
    (HOEKEN, "motion.end_deg=500", r"motion.end_deg: the interval spans more than 360 deg"),
    (HOEKEN, "schema=2", "schema: must be 1, got 2"),
    (CARDAN, "linkage.ring_teeth=47", r"linkage.ring_teeth: must be even .* got 47"),
    (CARDAN, "linkage.ring_teeth=48.0", "linkage.ring_teeth: must be an integer, got 48.0"),
    (CARDAN, "linkage.module=-2", "linkage.module: must be > 0, got -2"),
    (CARDAN, "linkage.tracer=[1.0]", r"linkage.tracer: must be a list of 2 numbers"),
]


@pytest.mark.parametrize("path,override,message", BAD_SETS)
def test_bad_values_exit_2_and_name_the_key(capsys, path, override, message):
    rc, out, err = run_cli(capsys, "analyze", str(path), "--set", override)
    assert rc == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    import re
    assert re.search(message, lines[0]), lines[0]


def test_python_api_raises_design_error_with_key():
    with pytest.raises(DesignError, match=r"^linkage\.walker: must be > 0, got -1$") as ei:
        load_design(HOEKEN, {"linkage.walker": -1})
    assert ei.value.key == "linkage.walker"


def test_non_grashof_interval_across_a_toggle_names_where(tmp_path, capsys):
    # a triple rocker: its crank rocks between toggles, so a full-turn interval fails there
    rc, _, err = run_cli(capsys, "analyze", str(HOEKEN), "--set", "linkage.ground=80",
                         "--set", "linkage.crank=30", "--set", "motion.start_deg=0",
                         "--set", "motion.end_deg=360")
    assert rc == 2 and "cannot be assembled for crank" in err


def test_missing_file_and_bad_toml(tmp_path, capsys):
    rc, _, err = run_cli(capsys, "analyze", str(tmp_path / "nope.toml"))
    assert rc == 2 and "design: no such file" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 1\nname = [\n")
    rc, _, err = run_cli(capsys, "analyze", str(bad))
    assert rc == 2 and "invalid TOML" in err and len(err.strip().splitlines()) == 1
    bad.write_bytes(b"\xff\xfe\x00")
    rc, _, err = run_cli(capsys, "analyze", str(bad))
    assert rc == 2 and "not UTF-8" in err


def test_missing_required_key(tmp_path, capsys):
    text = HOEKEN.read_text().replace("walker = 50.0\n", "")
    p = tmp_path / "d.toml"
    p.write_text(text)
    rc, _, err = run_cli(capsys, "analyze", str(p))
    assert rc == 2 and "linkage.walker: is required" in err


@pytest.mark.parametrize("n", ["0", "1", "10000001", "-5"])
def test_samples_bound(capsys, n):
    rc, _, err = run_cli(capsys, "analyze", str(HOEKEN), "--samples", n)
    assert rc == 2 and f"--samples: must be in 2..1000000, got {n}" in err


@pytest.mark.parametrize("argv,message", [
    (["analyze", str(HOEKEN), "--at", "nan"], "--at: must be a finite crank angle in degrees, got nan"),
    (["check", str(HOEKEN), "--poses", "99999999"], "--poses: must be in 1..36000, got 99999999"),
    (["check", str(HOEKEN), "--poses", "0"], "--poses: must be in 1..36000, got 0"),
    (["check", str(HOEKEN), "--set", "checks.samples=100000"], "checks.samples: must be in 1..36000, got 100000"),
    (["report", str(HOEKEN), "--poses", "40000"], "--poses: must be in 1..36000, got 40000"),
])
def test_sane_bounds_on_sample_counts(capsys, argv, message):
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1


def test_set_must_be_key_value(capsys):
    rc, _, err = run_cli(capsys, "analyze", str(HOEKEN), "--set", "linkage.crank")
    assert rc == 2 and "--set: must be KEY=VALUE" in err


def test_overrides_apply(capsys):
    d = load_design(HOEKEN, {"linkage.crank": "21"})
    assert d.linkage.crank == 21.0
    rc, out, _ = run_cli(capsys, "analyze", str(HOEKEN), "--set", "linkage.crank=21", "--json")
    assert rc == 0 and json.loads(out)["lengths"]["crank"] == 21.0


toml_scalars = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
                         st.text(max_size=12), st.booleans())
toml_values = st.recursive(toml_scalars, lambda c: st.lists(c, max_size=4), max_leaves=8)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.dictionaries(st.sampled_from(["schema", "name", "linkage", "motion", "x", "description"]),
                            st.one_of(toml_values, st.dictionaries(
                                st.sampled_from(["kind", "ground", "crank", "coupler", "walker", "branch",
                                                 "tracer", "ring_teeth", "module", "start_deg", "end_deg",
                                                 "samples", "zz"]),
                                st.one_of(toml_values, st.sampled_from(["fourbar", "cardan", "open"])),
                                max_size=8)), max_size=6))
def test_junk_never_crashes_the_loader(data):
    from cadgen.design.schema import from_dict
    try:
        from_dict(data)
    except DesignError as exc:
        assert str(exc) and "\n" not in str(exc)


@settings(max_examples=100, deadline=None)
@given(text=st.text(max_size=200))
def test_junk_text_never_crashes(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("j") / "d.toml"
    p.write_text(text, encoding="utf-8")
    try:
        load_design(p)
    except DesignError:
        pass


def test_no_traceback_from_the_console_script(tmp_path):
    exe = Path(sys.executable).parent / "cadgen"
    r = subprocess.run([str(exe), "analyze", str(HOEKEN), "--set", "linkage.crank=-3"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == "cadgen analyze: linkage.crank: must be > 0, got -3"
    assert "Traceback" not in r.stderr


def _extra_table_junk():
    from cadgen.design.schema import EXTRA_TABLES
    return st.fixed_dictionaries({}, optional={
        t: st.dictionaries(st.sampled_from(sorted(keys) + ["zz"]),
                           st.one_of(toml_values, st.floats(-1e3, 1e3), st.integers(-5, 100),
                                     st.sampled_from(["H7/g6", "clearance", "steel", "H7/q6", ""])),
                           max_size=6)
        for t, keys in EXTRA_TABLES.items()})


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(extra=_extra_table_junk(), which=st.sampled_from([HOEKEN, CARDAN]))
def test_junk_in_hardware_gears_checks_never_crashes(extra, which):
    import tomllib
    from cadgen.design.schema import from_dict
    data = tomllib.loads(which.read_text())
    for t, vals in extra.items():
        data.setdefault(t, {}).update(vals)
    try:
        from_dict(data)
    except DesignError as exc:
        assert str(exc) and "\n" not in str(exc)


# ----------------------------------------------------------------------------- typed tables
def test_tables_are_typed_frozen_with_their_declared_defaults():
    import dataclasses
    from cadgen.design import TABLE_KEYS, Checks, Gears, Hardware, Load
    d = load_design(HOEKEN, {"hardware.pin_diameter": 5, "checks.samples": 12})
    assert isinstance(d.hardware, Hardware) and isinstance(d.gears, Gears) and isinstance(d.checks, Checks)
    assert d.hardware.pin_diameter == 5.0 and d.checks.samples == 12
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.hardware.pin_diameter = 3.0
    for name, cls in (("hardware", Hardware), ("gears", Gears), ("checks", Checks), ("load", Load)):
        plain = cls()
        assert list(TABLE_KEYS[name]) == [f.name for f in dataclasses.fields(cls)]
        for key, (check, default) in TABLE_KEYS[name].items():
            assert getattr(plain, key) == default, (name, key)
            # a default passes its own check (as given in a file: lists for tuples)
            given = list(default) if isinstance(default, tuple) and key != "layer_order" else default
            assert check(f"{name}.{key}", given) == default, (name, key)
    # every key is documented
    doc = (Path(__file__).resolve().parents[2] / "docs" / "hardware.md").read_text()
    for name, keys in TABLE_KEYS.items():
        for key in keys:
            assert f"| `{key}` |" in doc, (name, key)


def test_unknown_table_key_names_it():
    with pytest.raises(DesignError, match=r"^hardware\.pin_diam: unknown key; did you mean 'pin_diameter'"):
        load_design(HOEKEN, {"hardware.pin_diam": 4})
    with pytest.raises(DesignError, match=r"^gears\.face_width: must be > 0, got -1$"):
        load_design(CARDAN, {"gears.face_width": -1})


def _word_key(msg: str) -> str:
    """The key the loader chose before calculators named their parameter: from the message."""
    if "shift" in msg or "pointed" in msg:
        return "gears.profile_shift"
    if "addendum" in msg or "tip" in msg:
        return "gears.addendum_coef"
    return "linkage.ring_teeth"


@settings(max_examples=150, deadline=None)
@given(z=st.integers(4, 40).map(lambda k: 2 * k), x=st.floats(-1.5, 1.5), ha=st.floats(0.2, 2.0),
       hf=st.floats(0.3, 3.0), undercut=st.booleans())
def test_gear_pair_errors_name_the_same_key_as_the_message_did(z, x, ha, hf, undercut):
    """A gear-pair failure names the design key of the calculator's parameter (ParameterError),
    and that is the key the message's words pointed to (behaviour unchanged)."""
    from cadgen.standards.gear_pair import GearPairSpec
    try:
        GearPairSpec(module=2.0, z_ring=z, profile_shift=x, addendum_coef=ha, dedendum_coef=hf,
                     allow_undercut=undercut)
    except ValueError as exc:   # a ParameterError, or a math domain error deep in a formula
        perr = exc
    else:
        perr = None
    ov = {"linkage.ring_teeth": z, "gears.profile_shift": x, "gears.addendum_coef": ha,
          "gears.dedendum_coef": hf, "gears.allow_undercut": undercut}
    try:
        load_design(CARDAN, ov)
    except DesignError as exc:
        if perr is not None and exc.message == str(perr):
            assert exc.key == _word_key(str(perr)), (exc, getattr(perr, "param", None))
        return
    assert perr is None


def test_name_with_trailing_newline_is_no_slug(tmp_path, capsys):
    """'$' matched before a trailing newline, so "hoeken\\n" passed and made out/hoeken\\n/."""
    text = HOEKEN.read_text().replace('name = "hoeken"', 'name = "hoeken\\n"')
    assert 'name = "hoeken\\n"' in text
    f = tmp_path / "d.toml"
    f.write_text(text)
    rc = main(["build", str(f), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and "name: must be a plain slug" in err
    assert not (tmp_path / "out").exists()


def test_huge_value_gives_one_short_line(capsys):
    """A 1 MB value with a line break: the error is still one line of about 1000 characters."""
    big = "x" * 1_000_000 + "\nsecond line"
    rc = main(["analyze", str(HOEKEN), "--set", f"linkage.branch={big}"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and len(err) < 1100, len(err)
    assert err.startswith("cadgen analyze: linkage.branch: must be one of 'open', 'crossed'")


@pytest.mark.parametrize("z", [6, 2001, 2**63])
def test_ring_teeth_out_of_range_names_ring_teeth(z, capsys):
    """2**63 teeth used to be blamed on gears.profile_shift (a pointed tooth)."""
    rc = main(["analyze", str(CARDAN), "--set", f"linkage.ring_teeth={z}"])
    err = capsys.readouterr().err
    assert rc == 2 and err.startswith(f"cadgen analyze: linkage.ring_teeth: must be in 8..2000, got {z}")


@pytest.mark.parametrize("where, key", [
    ('description = 1979-05-27', "description: must be a string, got datetime.date(1979, 5, 27)"),
    ('\n[hardware]\nmaterial = 1979-05-27T07:32:00Z', "hardware.material: must be a string, got datetime"),
    ('\n[extra]\nwhen = 07:32:00', "extra: unknown key"),
])
def test_toml_dates_and_times_are_named_not_a_traceback(tmp_path, capsys, where, key):
    """Overrides were applied through a JSON round trip, which TOML dates and times do not survive."""
    text = HOEKEN.read_text()
    text = (text.replace('description = "Hoeken straight-line linkage, crank 20 mm"', where)
            if where.startswith("description") else text + where + "\n")
    f = tmp_path / "d.toml"
    f.write_text(text)
    for cmd in ("analyze", "build"):
        rc = main([cmd, str(f), "-o", str(tmp_path / "out")] if cmd == "build" else [cmd, str(f)])
        err = capsys.readouterr().err
        assert rc == 2 and err.startswith(f"cadgen {cmd}: {key}"), err

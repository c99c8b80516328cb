"""Where the loads show: the strength verdicts of cadgen check, the report's loads section, the
sweep's loads columns."""
from __future__ import annotations

import math

import pytest

from _builds import built
from cadgen.design import load_design
from cadgen.export.part_props import cached_props
from cadgen.loads import analyze_loads
from tests.conftest import ROOT
from _builds import shared_cache


def test_check_carries_strength_verdicts_only_when_asked():
    from cadgen.validation import check_design
    d0, _, out = built("hoeken")
    rep0 = check_design(load_design(d0.source), out, poses=12)
    assert not [v for v in rep0.verdicts if v.check == "strength"]
    d = load_design(d0.source, {"checks.min_safety": 1.5, "load.work_force": 40.0})
    rep = check_design(d, out, poses=12)
    sv = [v for v in rep.verdicts if v.check == "strength"]
    res = analyze_loads(d, cached_props(d, out))
    assert len(sv) == len(res.verdicts) > 10
    bad = [v for v in sv if not v.passed]
    # the key's torque capacity (0.96 N m) is short of 1.5 x the 40 N work's torque: it fails,
    # naming part, angle and value
    assert any(v.subject.startswith("drive connection torque capacity (shaft") for v in bad)
    assert all("at crank" in v.message and v.worst_pose_deg is not None for v in sv)
    assert not rep.passed
    least = min(res.ratings, key=lambda r: r.least)
    assert rep.info["strength"]["governs"] == f"{least.element} {least.mode}"
    # the masses came from the built solids
    assert set(res.mass_source.values()) == {"solid"}


def test_report_section_markup():
    from cadgen.reporting.loads_section import loads_html
    d, _, out = built("cardan")
    html = loads_html(d, out)
    for j in ("O", "A", "mesh"):
        assert f'id="polar-{j}"' in html
    assert 'id="ch-torque"' in html and 'id="safety-table"' in html
    res = analyze_loads(d, cached_props(d, out))
    assert html.count("<tr") == len(res.ratings) + 1


def test_sweep_loads_columns():
    from cadgen.sweeps.batch import analyze_batch
    plain = load_design(ROOT / "designs" / "hoeken.toml")
    loaded = load_design(ROOT / "designs" / "hoeken.toml", {"load.work_force": 40.0})
    rows = analyze_batch([plain, loaded])
    assert "peak_torque_Nm" not in rows[0]
    res = analyze_loads(loaded, None, samples=360)
    assert rows[1]["peak_torque_Nm"] == pytest.approx(res.cycle["torque_peak_Nm"], rel=1e-12)
    least = min(r.least for r in res.ratings if not (r.element == "drive connection" and not r.limit))
    assert rows[1]["least_safety"] == pytest.approx(least, rel=1e-12) and math.isfinite(least)


def test_size_reruns_the_geometric_check(tmp_path):
    import cadgen
    d = load_design(ROOT / "designs" / "hoeken.toml", {"load.work_force": 40.0})
    res = cadgen.size(d, 2.0, tmp_path / "sized.toml", out=shared_cache(tmp_path / "out"))
    assert res.check is not None and res.check.name == "hoeken"
    assert res.check.passed, [f.message for f in res.check.failures()]
    again = load_design(tmp_path / "sized.toml")
    assert again.hardware.pin_diameter == res.sizes["hardware.pin_diameter"]
    # the keyed drive is sized too (by the hub length): nothing is left unsized
    assert res.passed and not res.unsizable
    assert again.hardware.hub_length == res.sizes["hardware.hub_length"]


def test_loads_json_is_byte_identical(capsys, tmp_path):
    from cadgen.cli import main
    outs = []
    for _ in range(2):
        assert main(["loads", str(ROOT / "designs" / "cardan.toml"), "--json", "--poses", "60",
                     "-o", str(tmp_path)]) == 0
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1] and '"tooth"' in outs[0]

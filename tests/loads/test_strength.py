"""Strength ratings against hand calculations, the tooth root section against the planet's
CAD profile, the sizing search, and bad input on the command line."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from cadgen.cli import main
from cadgen.design import load_design
from cadgen.design.tables import gear_pair
from cadgen.loads import analyze_loads
from cadgen.loads.kinetostatics import LoadCase, kinetostatics
from cadgen.loads.materials import material
from cadgen.loads.sizing import SERIES, candidate, key_of, size_design
from cadgen.loads.strength import ratings
from cadgen.loads.teeth import elasticity_factor, fillet_radius, root_section, zone_factor
from cadgen.standards.involute import ToothGeometry
from tests.conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"
CARDAN = ROOT / "designs" / "cardan.toml"


def _rating(rs, element, mode, part=None):
    hits = [r for r in rs if r.element == element and r.mode == mode and (part is None or r.part == part)]
    assert len(hits) == 1, [(r.element, r.mode, r.part) for r in rs]
    return hits[0]


def test_pin_and_lug_stresses_by_hand():
    """Hoeken at rest, 30 N on the tracer at crank 180 deg: |F_B| = 50 N (see the static-limit
    test). Pin B shear 50 / (pi 4^2 / 4); bearing 50 / (4 x 4); the walker's net section at B
    50 / ((12 - bore) 4); the walker web carries 50 N straight along its axis (a two-force
    member): no bending, tension 50 / (8 x 4) or compression, buckling load pi^2 E I / L^2."""
    d = load_design(HOEKEN)
    ks = kinetostatics(d, [math.pi], load=LoadCase(speed=0.0, force=complex(30, 0)))
    rs = ratings(d, ks)
    assert _rating(rs, "pin B", "shear").value == pytest.approx(50 / (math.pi * 4), rel=1e-12)
    assert _rating(rs, "pin B", "bearing", "walker").value == pytest.approx(50 / 16, rel=1e-12)
    from cadgen.design.tables import bore
    b = bore(d.hardware)
    assert _rating(rs, "walker at B", "net section").value == pytest.approx(50 / ((12 - b) * 4), rel=1e-12)
    web = _rating(rs, "walker web", "bending + axial")
    assert web.value == pytest.approx(50 / (8 * 4), rel=1e-9)
    al = material("aluminium 6082", "k")
    buck = _rating(rs, "walker web", "buckling")
    # F on the walker at B from the coupler is -F_B = (30, -40): along B0 -> B = (-30, 40)/50 it
    # pushes towards B0: compression 50 N
    assert buck.value == pytest.approx(50, rel=1e-12)
    assert buck.limit == pytest.approx(math.pi ** 2 * al.E_MPa * (8 * 4 ** 3 / 12) / 50 ** 2, rel=1e-12)
    assert buck.static_safety == pytest.approx(buck.limit / 50, rel=1e-12)


def test_shaft_torsion_by_hand():
    """Hoeken at rest, 30 N on the tracer at 180 deg: T = 0.8 N m, |F_A0| = 40 N at the crank's
    mid-plane, which the 8 mm hub collar lifts to z = layer_gap + collar + t / 2 = 12 mm over
    the 626 bearing's top face (z = 0, flush with the base's top face: the support)."""
    d = load_design(HOEKEN)
    hw = d.hardware
    ks = kinetostatics(d, [math.pi], load=LoadCase(speed=0.0, force=complex(30, 0)))
    rs = ratings(d, ks)
    tau = 16 * 800 / (math.pi * 6 ** 3)
    z = hw.layer_gap + (hw.hub_length - hw.link_thickness) + hw.link_thickness / 2
    assert z == 12.0
    sig = 32 * 40 * z / (math.pi * 6 ** 3)
    sh = _rating(rs, "input shaft", "torsion + bending")
    assert sh.value == pytest.approx(math.hypot(sig, math.sqrt(3) * tau), rel=1e-12)
    # the keyseat: DIN 6885 2x2x10 centred in the 12 mm hub, its lower end 1 mm above the hub's
    # bottom face (z = 2 + 1 = 3): arm 9 mm; fatigue with K_t 2.14 / K_ts 3.0 (Shigley table 7-1)
    ks_ = _rating(rs, "input shaft", "keyseat")
    sig_k = 32 * 40 * 9 / (math.pi * 6 ** 3)
    assert ks_.value == pytest.approx(math.hypot(sig_k, math.sqrt(3) * tau), rel=1e-12)
    pm = material(hw.pin_material, "k")
    from cadgen.loads.strength import marin
    Se = pm.fatigue_MPa * marin(pm, 6.0)
    # one pose: tau has no amplitude, its mean is tau; the bending is fully reversed
    inv = 2.14 * sig_k / Se + math.sqrt(3) * 3.0 * tau / pm.tensile_MPa
    assert ks_.fatigue_safety == pytest.approx(1 / inv, rel=1e-12)
    # the DIN 471 6x0.7 groove under the base, beyond the support: torsion only, at the least
    # groove diameter d2 + d2_lo = 5.7 - 0.048 (DIN 471 table)
    gr = _rating(rs, "input shaft", "ring groove")
    dg = 5.7 - 0.048
    assert gr.value == pytest.approx(math.sqrt(3) * 16 * 800 / (math.pi * dg ** 3), rel=1e-12)
    # the key in shear: F = 2 T / d on b (l - b) = 2 x 8 mm^2
    key = _rating(rs, "drive key", "shear")
    assert key.value == pytest.approx(2 * 800 / 6 / (2 * 8), rel=1e-12)
    # the key's flank: T_cap = p (h - t1) (l - b) d / 2 = 50 x (2 - 1.2) x 8 x 3 N mm
    cap = _rating(rs, "drive connection", "torque capacity")
    assert cap.limit == pytest.approx(50 * 0.8 * 8 * 3 / 1000, rel=1e-9)
    assert cap.static_safety == pytest.approx(cap.limit / 0.8, rel=1e-12)
    # 626 bearing: C 2.34 kN, C0 0.95 kN (SKF); P = 40 N at one pose
    b0 = _rating(rs, "bearing A0", "static load")
    assert b0.static_safety == pytest.approx(950 / 40, rel=1e-12)
    life = _rating(rs, "bearing A0", "L10 life")
    rev = (2340 / 40) ** 3 * 1e6
    assert life.value == pytest.approx(rev / (60 * d.load.crank_speed_rpm), rel=1e-12)
    assert life.fatigue_safety == pytest.approx((rev / d.load.duty_cycles) ** (1 / 3), rel=1e-12)
    # pin A's grooves sit outside crank and coupler: no notch at its bending section
    assert "outside the bending span" in _rating(rs, "pin A", "bending").note


def test_fillet_radius_equals_the_builder():
    from cadgen.hardware.parts.gears import _fillet_radius
    for z, c, x in ((24, 0.2, 0.0), (17, 0.38, 0.0), (30, 0.3, 0.2), (60, 0.25, 0.0)):
        g = ToothGeometry(module=2.0, teeth=z, pressure_angle=math.radians(20), root_fillet_coef=c,
                          profile_shift=x)
        assert fillet_radius(g) == _fillet_radius(g)


def test_root_section_on_the_cad_profile():
    """The 30-degree tangent point found on the planet builder's own fillet edge (an OCC circle,
    searched with its tangent) gives the same chord s_Fn."""
    from scipy.optimize import brentq

    from cadgen.hardware.parts.gears import planet_profile_edges
    d = load_design(CARDAN)
    g = gear_pair(d.linkage, d.gears).planet
    rs = root_section(g)
    rho = fillet_radius(g)
    arcs = [e for e in planet_profile_edges(g)[:8]
            if e.geom_type.name == "CIRCLE" and abs(e.radius - rho) < 1e-9]
    found = []
    for e in arcs:
        def f(u):
            t = e.tangent_at(u)
            return abs(math.degrees(math.atan2(abs(t.Y), abs(t.X)))) - 30.0
        us = np.linspace(0, 1, 41)
        vals = [f(u) for u in us]
        for a, b, fa, fb in zip(us, us[1:], vals, vals[1:]):
            if fa * fb < 0:
                u = brentq(f, a, b, xtol=1e-14)
                found.append(e.position_at(u))
    # tooth 0 is centred on +x: its two fillets give +-y of the critical points
    ys = sorted(abs(p.Y) for p in found if abs(p.Y) < g.pitch_radius * 0.3 and p.X > 0)
    assert ys, found
    assert 2 * ys[0] == pytest.approx(rs.s_Fn, abs=2e-4)
    assert rs.tangent_deg == pytest.approx(30.0, abs=0.05)


def test_iso_factors_textbook_values():
    """Z_H = 2.495 for a spur pair at 20 deg; Z_E = 189.8 sqrt(MPa) for steel on steel
    (E = 206 000 MPa, nu = 0.3), the values ISO 6336-2 tabulates."""
    assert zone_factor(math.radians(20)) == pytest.approx(2.4946, abs=1e-4)
    assert elasticity_factor(206000, 0.3, 206000, 0.3) == pytest.approx(189.8, abs=0.05)


def test_sizing_meets_the_safety_and_is_least_on_the_governing_key():
    d = load_design(HOEKEN, {"load.work_force": 40.0})
    S = 2.0
    res = size_design(d, S)
    new = analyze_loads(res.design)
    for r in new.ratings:
        if key_of(r, res.design) is not None:
            assert r.least >= S, (r.element, r.mode, r.least)
    # one step down on the governing element's key falls short of S (or breaks a design rule)
    gov = [r for r in new.ratings if f"{r.element} {r.mode}" == res.governs][0]
    k = key_of(gov, res.design)
    ser = SERIES[k]
    i = ser.index(res.sizes[k])
    if i > 0:
        smaller = {**res.sizes, k: ser[i - 1]}
        from cadgen.errors import DesignError
        try:
            cand = candidate(d.data, smaller)
        except DesignError:
            return
        low = analyze_loads(cand)
        assert min(r.least for r in low.ratings if key_of(r, cand) is not None) < S


@pytest.mark.parametrize("over,key", [
    ("load.crank_speed_rpm=-540", "load.crank_speed_rpm"),
    ("load.crank_speed_rpm=nan", "load.crank_speed_rpm"),
    ("load.work_force=-3", "load.work_force"),
    ("load.force=[1, nan]", "load.force[1]"),
    ("load.gravity=[0, -9.81]", "load.gravity"),
    ("load.friction=1.5", "load.friction"),
    ('hardware.material="unobtainium"', "hardware.material"),
    ('hardware.pin_material="cheese"', "hardware.pin_material"),
    ("load.work_window_deg=[200, 100]", "load.work_window_deg"),
])
def test_bad_input_exits_2_naming_the_key(over, key, capsys, tmp_path):
    rc = main(["loads", str(HOEKEN), "--set", over, "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and f"cadgen loads: {key}:" in err
    assert "Traceback" not in err


def test_loads_json_and_no_cad_import():
    code = ("import sys; from cadgen.cli import main; rc = main(['loads', 'designs/cardan.toml', '--json', "
            "'--poses', '90']); heavy = [m for m in ('build123d', 'OCP', 'cadquery', 'trimesh', 'manifold3d', "
            "'fcl') if m in sys.modules]; print('HEAVY', heavy, file=sys.stderr); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "HEAVY []" in r.stderr
    import json
    d = json.loads(r.stdout)
    assert len(d["series"]["torque_Nm"]) == 90
    assert d["tooth"]["tangential_max_N"] > 0


def test_min_safety_fails_naming_part_angle_and_value(capsys, tmp_path):
    # the keyed drive (DIN 6885 2x2x10, p = 50 N/mm^2 on the hub flank) holds
    # T = 50 (2 - 1.2) (10 - 2) 6 / 2 = 960 N mm; a 40 N work force asks more than 0.96 / 1.5
    rc = main(["loads", str(HOEKEN), "--min-safety", "1.5", "--set", "load.work_force=40",
               "-o", str(tmp_path)])
    out, err = capsys.readouterr()
    assert rc == 1
    line = [x for x in out.splitlines() if "FAIL drive connection torque capacity (shaft): static safety" in x]
    assert line and "< 1.5 at crank" in line[0] and "limit 0.96)" in line[0]


def test_size_command_writes_a_loadable_design(tmp_path, capsys):
    new = tmp_path / "h.toml"
    rc = main(["size", str(HOEKEN), "--safety", "2", "-o", str(new), "--no-check",
               "--set", "load.work_force=40"])
    out = capsys.readouterr().out
    assert rc == 0, out                    # the keyed drive is sized by the hub (key) length
    assert "not sized here" not in out and "governs:" in out
    d = load_design(new)
    assert d.hardware.hub_length in SERIES["hardware.hub_length"]
    assert d.hardware.pin_diameter in SERIES["hardware.pin_diameter"]
    assert d.load.work_force == 40.0
    assert new.read_text().startswith("# sized by cadgen size for a least safety 2")
    res = analyze_loads(d)
    assert min(r.least for r in res.ratings if key_of(r, d) is not None) >= 2


def test_size_bad_output_folder_exits_2(tmp_path, capsys):
    rc = main(["size", str(HOEKEN), "--safety", "2", "-o", str(tmp_path / "no" / "x.toml"), "--no-check"])
    assert rc == 2 and "cadgen size: -o: no such folder" in capsys.readouterr().err
    rc = main(["size", str(HOEKEN), "--safety", "-1", "-o", str(tmp_path / "x.toml"), "--no-check"])
    assert rc == 2 and "cadgen size: --safety:" in capsys.readouterr().err
    assert not (tmp_path / "x.toml").exists()


def test_base_pitch_point_on_the_next_flank():
    """The line of action through tooth 0's tip meets the next tooth's flank one base pitch
    away: found by intersecting that line with the next tooth's exact involute points."""
    from cadgen.loads.teeth import base_pitch_below_tip
    from cadgen.standards.involute import involute_flank_points
    g = ToothGeometry(module=2.0, teeth=24, pressure_angle=math.radians(20))
    ra, rb = g.tip_radius, g.base_radius
    bt = g.tip_half_angle
    tip = ra * np.exp(-1j * bt)                              # right flank of tooth 0
    normal = np.exp(1j * (math.pi / 2 + math.acos(rb / ra) - bt))
    best = None
    for k in (1, -1):
        pts = involute_flank_points(g, side=-1, n=20001, lobe_index=k)
        z = pts[:, 0] + 1j * pts[:, 1]
        s = ((z - tip) * np.conj(normal)).imag               # side of the line
        idx = np.nonzero(np.sign(s[1:]) != np.sign(s[:-1]))[0]
        for i in idx:
            t = s[i] / (s[i] - s[i + 1])
            p = z[i] + t * (z[i + 1] - z[i])
            best = p if best is None or abs(p - tip) < abs(best - tip) else best
    assert abs(best - tip) == pytest.approx(math.pi * 2.0 * math.cos(math.radians(20)), rel=1e-6)
    assert abs(best) == pytest.approx(base_pitch_below_tip(g), rel=1e-6)


@pytest.mark.parametrize("shaft", [7.0, 8.0, 9.0, 10.0])
def test_sizing_a_bigger_shaft_keeps_the_set_screw_wall(shaft):
    """The sized hub keeps the given design's wall over the set screw: R - (bore / 2 + t2 + 0.05)
    with DIN 6885-1's hub keyway depth t2 of the new shaft, so the same ISO 4026 M3 length fits
    and the layout builds (before, the wall fell to 2.95 mm at 8 mm: no M3 length fitted)."""
    from cadgen.design.tables import fitted
    from cadgen.hardware.layout import layout
    d = load_design(HOEKEN)
    t2 = {6.0: 1.0, 7.0: 1.0, 8.0: 1.0, 9.0: 1.4, 10.0: 1.4}      # DIN 6885-1: 2x2 to d 8, 3x3 to 10

    def wall(hw, sd):
        return hw.hub_diameter / 2 - (fitted(hw, sd)[0] / 2 + t2[sd] + 0.05)
    w0 = wall(d.hardware, 6.0)
    cand = candidate(d.data, {"hardware.shaft_diameter": shaft})
    assert wall(cand.hardware, shaft) >= w0 - 1e-9
    assert wall(cand.hardware, shaft) < w0 + 0.5              # raised by the least half mm
    lay = layout(cand)
    assert lay.parts["set_screw_A0"].spec.length == lay0_screw_length()


def lay0_screw_length():
    from cadgen.hardware.layout import layout
    return layout(load_design(HOEKEN)).parts["set_screw_A0"].spec.length


def test_pin_groove_inside_the_bending_span_is_the_section():
    """A DIN 471 groove moved between crank and coupler (mid-planes 12 and 24 mm) becomes pin A's
    bending section: sigma = 32 F e / (pi d_g^3) at the least groove diameter 3.8 - 0.048 mm
    (DIN 471, d1 = 4), fatigue with K_t 5; the pin's own grooves (outside) leave it at d."""
    import dataclasses

    from cadgen.loads.strength import Context, marin, pin_ratings
    d = load_design(HOEKEN)
    ks = kinetostatics(d, [math.pi], load=LoadCase(speed=0.0, force=complex(30, 0)))
    cx = Context(d, ks)
    F = abs(ks.joints["A"][0])
    plain = [r for r in pin_ratings(cx, "A", "pin_A", ks.joints["A"], ("crank", "coupler"), 4.0)
             if r.mode == "bending"][0]
    assert plain.value == pytest.approx(32 * F * 12 / (math.pi * 4 ** 3), rel=1e-12)
    p = cx.lay.parts["pin_A"]
    z_local = 18.0 - p.z                                  # a groove centred at z = 18 (world)
    spec = dataclasses.replace(p.spec, grooves=((z_local - 0.25, 0.5, 3.776),))
    # a copy: the cached layout of the design stays as it is
    cx.lay = dataclasses.replace(cx.lay, parts={**cx.lay.parts, "pin_A": dataclasses.replace(p, spec=spec)})
    r = [r for r in pin_ratings(cx, "A", "pin_A", ks.joints["A"], ("crank", "coupler"), 4.0)
         if r.mode == "bending"][0]
    dg = 3.8 - 0.048
    sig = 32 * F * 12 / (math.pi * dg ** 3)
    assert r.value == pytest.approx(sig, rel=1e-12)
    pm = cx.pin
    assert r.fatigue_safety == pytest.approx(pm.fatigue_MPa * marin(pm, 4.0) / (5 * sig), rel=1e-12)

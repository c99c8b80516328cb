"""The tracer's error budget against an independent worst case, the fits at both extremes, the
involute backlash against textbook formulas and the statistical figures' consistency. Pure
numbers: nothing is built."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from cadgen.analysis.budget import tracer_budget
from cadgen.analysis.gearing import backlash_range, involute_backlash
from cadgen.design.joints import interfaces
from cadgen.design.schema import load_design
from cadgen.validation.verdicts import backlash_verdicts, budget_verdicts, fit_verdicts

from conftest import ROOT


def _circle_meet(c1, r1, c2, r2, near):
    """The intersection of circle (c1, r1) and circle (c2, r2) nearest ``near`` (complex)."""
    g = c2 - c1
    L = np.abs(g)
    x = (r1 * r1 - r2 * r2 + L * L) / (2 * L)
    h = np.sqrt(np.maximum(r1 * r1 - x * x, 0.0))
    u = g / L
    p1, p2 = c1 + x * u + 1j * h * u, c1 + x * u - 1j * h * u
    return np.where(np.abs(p1 - near) <= np.abs(p2 - near), p1, p2)


def _displaced_tracer(fb, theta, phis, deltas):
    """Tracer of the four-bar with every joint's second member displaced by deltas[j] along the
    angle phis[..., j] (order A0, B0, A, B, T), closing the loop by circle intersection: the
    coupler's A bore on the displaced crank end, its B bore on the circle the walker's end
    (displaced pivot and pin) sweeps, on the branch nearest the nominal one."""
    e = {k: deltas[k] * np.exp(1j * phis[..., i]) for i, k in enumerate(("A0", "B0", "A", "B", "T"))}
    a, b, c, d = fb.crank, fb.coupler, fb.walker, fb.ground
    A_nom = a * np.exp(1j * theta)
    B_nom = fb.motion(np.array([theta])).B[0]
    Ac = e["A0"] + A_nom + e["A"]
    centre = d + e["B0"] + e["B"]
    Bc = _circle_meet(Ac, b, centre, c, B_nom)
    u, v = fb.tracer
    return Ac + complex(u, v) * (Bc - Ac) / b + e["T"]


@pytest.mark.parametrize("stem", ["hoeken", "chebyshev"])
def test_worst_case_budget_equals_brute_force_displaced_loop(stem):
    """At the budget's worst pose and two others, the largest tracer displacement along the zone
    normal over every direction of every joint's offset (a grid of 12 directions per joint, then
    Nelder-Mead through the exact loop) equals the budget's worst case at least material."""
    d = load_design(ROOT / "designs" / f"{stem}.toml")
    tb = tracer_budget(d, samples=200, mc_samples=50)
    fb = d.mechanism()
    n = complex(*tb["direction"])
    deltas = tb["play_mm"]
    # least material, from the ISO 286 textbook values: H7 on 4 mm is 0..+12 um, g6 is -4..-12 um
    assert deltas["A"] == pytest.approx(2 * (0.012 + 0.012) / 2)
    th_all = tb["theta"]
    k_worst = int(np.nanargmax(tb["normal"]))
    picks = sorted({k_worst, len(th_all) // 3, (2 * len(th_all)) // 3})
    grid = np.linspace(0, 2 * math.pi, 12, endpoint=False)
    mesh = np.stack(np.meshgrid(*[grid] * 5, indexing="ij"), -1).reshape(-1, 5)
    for k in picks:
        th = float(th_all[k])
        p0 = _displaced_tracer(fb, th, np.zeros(5), {j: 0.0 for j in deltas})
        vals = np.real((_displaced_tracer(fb, th, mesh, deltas) - p0) * np.conj(n))
        best = mesh[int(np.argmax(vals))]

        def neg(x):
            return -float(np.real((_displaced_tracer(fb, th, x, deltas) - p0) * np.conj(n)))
        res = minimize(neg, best, method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-12,
                                                                 "maxiter": 4000})
        brute = max(-res.fun, float(vals.max()))
        assert brute == pytest.approx(tb["normal"][k], rel=1e-5), (stem, math.degrees(th))
    assert tb["worst_case_mm"] >= tb["clearance_worst_case_mm"] == pytest.approx(
        tb["zone_mm"] + 2 * tb["normal_max_mm"])


def test_mean_play_is_not_the_worst_case():
    """The issue's numbers: the Hoeken budget at mid-zone fits was 2 x 0.091 mm; at least
    material it is 2 x 0.156 mm (ISO 286 H7/g6 on 4 and 6 mm). That was the model of the issue:
    every bore on hardware.fit (hardware.joint = "plain", the shaft in a plain bore); the machine
    elements press the ground pin into the base and run the shaft in a ball bearing."""
    d = load_design(ROOT / "designs" / "hoeken.toml",
                    {"hardware.joint": "plain", "hardware.shaft_support": "plain"})
    tb = tracer_budget(d, samples=100, mc_samples=50)
    assert tb["normal_max_mm"] == pytest.approx(0.156, abs=5e-4)
    v = budget_verdicts(tb, 0.4)
    assert not v[-1].passed and v[-1].value > 0.5


def test_statistical_figures_stand_beside_the_worst_case():
    """RSS and the Monte Carlo lie below the worst case (every sample's clearances are within
    their zones and its dimensions within the tolerance box, whose corners the worst case
    takes); a seeded Monte Carlo repeats; the basis picks the figure the tolerance is held to."""
    d = load_design(ROOT / "designs" / "hoeken.toml")
    tb = tracer_budget(d, samples=100, mc_samples=400, seed=3)
    st = tb["statistical"]
    assert tb["zone_mm"] < tb["rss_mm"] < tb["clearance_worst_case_mm"]
    assert st["mean_mm"] < st["three_sigma_mm"]
    assert st["max_mm"] <= tb["worst_case_mm"] * (1 + 1e-6)
    assert tracer_budget(d, samples=100, mc_samples=400, seed=3)["statistical"] == st
    tol = 0.5 * (st["three_sigma_mm"] + tb["worst_case_mm"])
    assert not budget_verdicts(tb, tol, "worst_case")[-1].passed
    assert budget_verdicts(tb, tol, "statistical")[-1].passed


def test_transition_fit_on_turning_joints_fails_at_maximum_material():
    """H7/k6 on a 4 mm pin: H7 is 0..+12 um, k6 +1..+9 um (ISO 286-2), so a pin within tolerance
    can be 9 um larger than its bore: every turning interface fails, naming joint and member; the
    fixed stylus may be pressed. H7/g6 clears by 4 um at maximum material."""
    d = load_design(ROOT / "designs" / "hoeken.toml", {"hardware.fit": "H7/k6"})
    V = {v.subject: v for v in fit_verdicts(interfaces(d))}
    assert not V["A|crank"].passed and V["A|crank"].value == pytest.approx(-0.009, abs=1e-9)
    assert "joint A" in V["A|crank"].message and "crank" in V["A|crank"].message
    assert not V["B0|walker"].passed
    # held, not turning: the ground pin pressed into the base (hardware.fixed_fit) and the keyed
    # hub (hardware.hub_fit) keep their own fits; the shaft runs in the bearing
    assert V["B0|base"].passed and V["A0|crank"].passed and V["A0|base"].passed
    assert V["T|coupler"].passed                    # the stylus is held, not turning
    ok = {v.subject: v for v in fit_verdicts(interfaces(load_design(ROOT / "designs" / "hoeken.toml")))}
    assert all(v.passed for v in ok.values())
    assert ok["A|crank"].value == pytest.approx(0.004, abs=1e-9)
    assert ok["A|crank"].detail["least_material_clearance_mm"] == pytest.approx(0.024, abs=1e-9)


def test_involute_backlash_against_the_textbook():
    """At the nominal centre distance the backlash is the designed one (tooth thinning plus space
    widening); the centre distance +- tol changes it by 2 tol tan(alpha) each way to first order
    (the internal pair: a larger centre distance closes the gap; the operating pressure angle and
    pitch circle move with it, a 1 % second-order effect at 0.02 mm); a phase error of a fraction f of a tooth
    takes f p (p = pi m) from one flank's gap."""
    for bl in (0.1, 0.03):
        d = load_design(ROOT / "designs" / "cardan.toml", {"gears.backlash": bl})
        r = backlash_range(d)
        tol = d.hardware.center_distance_tol
        alpha = math.radians(d.gears.pressure_angle_deg)
        assert r["nominal_mm"] == pytest.approx(bl, abs=1e-9)
        assert r["max_mm"] - bl == pytest.approx(2 * tol * math.tan(alpha), rel=0.02)
        assert bl - r["min_mm"] == pytest.approx(2 * tol * math.tan(alpha), rel=0.02)
        a = d.linkage.ring_radius / 2
        assert involute_backlash(d, a + tol)["total_mm"] < bl < involute_backlash(d, a - tol)["total_mm"]
    # 0.03 mm designed: 0.03 - 2 x 0.02 tan 20 = 0.0154 mm >= min_backlash 0.01 mm, passes
    d = load_design(ROOT / "designs" / "cardan.toml", {"gears.backlash": 0.03})
    poses = np.arange(0.0, 360.0, 1.0)
    v = backlash_verdicts(backlash_range(d), None, (0.01, 0.5), poses, designed_mm=0.03)[0]
    assert v.passed and v.value == pytest.approx(0.03 - 0.04 * math.tan(math.radians(20)), rel=0.02)
    m = d.linkage.module
    for frac in (0.25, 0.5):
        dq = load_design(ROOT / "designs" / "cardan.toml", {"gears.planet_phase_teeth": frac})
        r = backlash_range(dq)
        assert r["least_flank_mm"] == pytest.approx(0.1 / 2 - frac * math.pi * m - 0.02 * math.tan(
            math.radians(20)), abs=5e-3)   # the pitch on the operating circle: 0.1 % larger
        vq = backlash_verdicts(r, None, (0.01, 0.5), poses, designed_mm=0.1)[0]
        assert not vq.passed and "interfere" in vq.message


def test_synthesised_design_carries_its_tolerance_and_is_held_to_line_plus_play():
    """With ``basis = "path+play"`` the spec's tolerance goes into the design's [checks]; the
    synthesis's requirement uses the check's own budget (one function), so a design whose
    straightness alone is within the tolerance but not with its play is refused by synthesis and
    failed by the check at the tolerance it carries, by the same figure."""
    from cadgen.analysis.budget import tracer_budget as tb_of
    from cadgen.design import from_dict
    from cadgen.synthesis import spec_from_dict
    from cadgen.synthesis.output import Outcome, design_data
    from cadgen.synthesis.requirements import _assess, play_budget

    hk = load_design(ROOT / "designs" / "hoeken.toml")
    fb = hk.mechanism()

    def spec(tol):
        return spec_from_dict({"schema": 1, "name": "hk", "synthesis": {
            "method": "optimize", "family": "hoeken",
            "line": {"stroke": 80.0, "window_deg": 180.0, "tolerance": tol, "basis": "path+play"}}})

    def outcome(sp):
        data = design_data(sp, ground=fb.ground, crank=fb.crank, coupler=fb.coupler,
                           walker=fb.walker, branch=fb.branch, tracer=fb.tracer,
                           start_deg=90.0, end_deg=270.0, description="")
        return Outcome(data=data, figures={}, header=[])

    tight = spec(0.4)                       # straightness 0.195 mm < 0.4 mm, with play 0.59 mm
    data, unmet, _ = _assess(tight, outcome(tight))
    assert data["checks"]["tracer_tolerance"] == 0.4
    assert data["checks"]["tolerance_basis"] == "worst_case"
    assert unmet and "path+play" in unmet[0]["requirement"]
    d = from_dict(data)
    tb = tb_of(d, samples=100, mc_samples=100)
    v = budget_verdicts(tb, d.checks.tracer_tolerance, d.checks.tolerance_basis)[-1]
    assert not v.passed and v.value > 0.4 > tb["zone_mm"]
    assert unmet[0]["got_mm"] == pytest.approx(v.value, rel=1e-9)
    assert play_budget(d)["budget_mm"] == pytest.approx(v.value, rel=1e-9)
    loose = spec(0.7)
    _, unmet, _ = _assess(loose, outcome(loose))
    assert not unmet

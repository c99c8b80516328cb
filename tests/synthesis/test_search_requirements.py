"""Requirements held inside the straight-line search (issues 12 and 15): the error budget
(line deviation + joint play at least material + the centre-distance tolerance) as the
objective with basis "path+play", and the plate's envelope as a constraint. Each result is
re-measured by the models ``cadgen check`` uses (analysis.budget, analysis.envelope) and by the
check itself."""
import math
from pathlib import Path

import numpy as np
import pytest

from cadgen import load_design
from cadgen.analysis.budget import tracer_budget
from cadgen.analysis.envelope import envelope
from cadgen.design import from_dict
from cadgen.design.joints import joint_play
from cadgen.kinematics import joint_play as jp
from cadgen.kinematics.straightness import minimum_zone
from cadgen.synthesis import synthesize
from cadgen.synthesis.kernels import play_batch
from cadgen.synthesis.requirements import place_on_plate, search_terms
from cadgen.synthesis.spec import spec_from_dict
from _builds import shared_cache

ROOT = Path(__file__).resolve().parents[2]
HOEKEN = ROOT / "designs" / "hoeken.toml"
CHEBYSHEV = ROOT / "designs" / "chebyshev.toml"

# laser-cut parts: every bore 0.3 mm over its pin, so joint play dominates the budget
LOOSE = {"fit": "clearance", "hole_clearance": 0.3}


def _spec(*, family="general", basis="path", tol=None, plate=None, maxiter=40, popsize=15):
    line = {"stroke": 72.0, "window_deg": 140}
    if tol is not None:
        line.update(tolerance=tol, basis=basis)
    syn = {"method": "optimize", "family": family, "seed": 1, "starts": 1, "maxiter": maxiter,
           "popsize": popsize, "line": line}
    if plate is not None:
        syn["plate"] = plate
    return spec_from_dict({"schema": 1, "name": "req", "synthesis": syn, "hardware": dict(LOOSE)})


# ----------------------------------------------------------------------------- the cheap budget
@pytest.mark.parametrize("path", [HOEKEN, CHEBYSHEV])
def test_search_play_equals_the_budget_of_all_five_joints(path):
    """play_batch (two Jacobians, the A0/A and B0/B offsets combined) against the linear worst
    case of all five joints by central differences of the budget's own tracer function, on a
    design's interval; its centre-distance term bounds the budget's corner widening."""
    d = load_design(path, {"hardware.fit": "clearance", "hardware.hole_clearance": 0.3})
    fb = d.mechanism()
    th = np.linspace(d.motion.start, d.motion.end, 361)
    zone = minimum_zone(np.stack([fb.tracer_path(th).real, fb.tracer_path(th).imag], axis=1))
    n = complex(*zone.normal)
    deltas = joint_play(d, "least_material")
    fn = jp.fourbar_tracer_fn(fb, th)
    full = jp.worst_case(jp.jacobian(fn, list(deltas)), deltas, n)
    one = lambda v: np.array([[v]], float)                                 # noqa: E731
    angle = np.angle(n / 1j)
    pl, dm = play_batch(one(fb.crank), one(fb.coupler), one(fb.walker), one(fb.ground), th[None, :],
                        np.array([complex(*fb.tracer)]), 1 if fb.branch in (1, "open") else -1,
                        np.array([angle]),
                        np.array([1.0]), deltas, d.hardware.center_distance_tol)
    assert pl[0] == pytest.approx(np.max(full), rel=1e-6)
    tb = tracer_budget(d, th, samples=200, mc_samples=50)
    assert pl[0] == pytest.approx(tb["linear_normal_max_mm"], rel=1e-6)
    assert pl[0] == pytest.approx(tb["normal_max_mm"], rel=0.02)      # the exact loop's
    widening = tb["dimensions_zone_mm"] - tb["zone_mm"]
    assert widening - 1e-9 <= dm[0] <= 2 * widening + 1e-3


def test_search_terms_are_the_designs_fits_and_radii():
    """The probe's play and radii are those of the design the search writes."""
    sp = _spec(tol=1.1, basis="path+play", plate={"width": 400.0, "height": 400.0})
    t = search_terms(sp)
    d = load_design(HOEKEN, {"hardware.fit": "clearance", "hardware.hole_clearance": 0.3})
    assert t["play"] == pytest.approx(joint_play(d, "least_material"))
    assert t["center_tol"] == d.hardware.center_distance_tol
    hw = d.hardware
    assert t["plate"]["radii"]["T"] == hw.boss_diameter / 2
    assert t["plate"]["radii"]["A0"] >= hw.hub_diameter / 2


# ----------------------------------------------------------------------------- play in the objective
def test_play_in_the_objective_meets_what_the_path_optimum_misses(tmp_path):
    """The path-only optimum's straightness with play exceeds 1.1 mm (the play of its long
    links and far tracer); with basis path+play the search minimises the budget and the
    design meets it, carries it into [checks] and passes cadgen check."""
    from cadgen import check
    path_only = synthesize(_spec(tol=1.1, basis="path"))
    tb0 = tracer_budget(from_dict(path_only.data), samples=200, mc_samples=50)
    assert tb0["worst_case_mm"] > 1.1
    out = synthesize(_spec(tol=1.1, basis="path+play"))
    d = from_dict(out.data)
    assert d.checks.tracer_tolerance == 1.1 and d.checks.tolerance_basis == "worst_case"
    tb = tracer_budget(d, samples=200, mc_samples=50)
    assert tb["worst_case_mm"] <= 1.1 < tb0["worst_case_mm"]
    sb = out.figures["search_budget"]            # the search's own figure: the same model
    assert sb["play_normal_max_mm"] == pytest.approx(tb["normal_max_mm"], rel=0.02)
    assert sb["zone_mm"] == pytest.approx(tb["zone_mm"], rel=0.02, abs=1e-4)
    assert sb["budget_mm"] >= tb["worst_case_mm"] - 0.02 * tb["normal_max_mm"]
    rep = check(d, shared_cache(tmp_path / "out"), poses=24, plot=False)
    v = [x for x in rep.verdicts if x.check == "tracer_tolerance"]
    assert v and v[0].passed, v


def test_play_objective_reports_the_binding_tolerance_and_its_margin():
    """Below what the search can reach, the message names the tolerance and the shortfall."""
    from cadgen.errors import RequirementFailed
    with pytest.raises(RequirementFailed) as ei:
        synthesize(_spec(family="hoeken", tol=1.0, basis="path+play"))
    b = ei.value.details["binding"]
    assert b["requirement"] == "synthesis.line.tolerance (basis path+play)"
    assert b["by_mm"] == pytest.approx(b["got_mm"] - 1.0, rel=1e-12) and b["by_mm"] > 0


# ----------------------------------------------------------------------------- plate in the search
PLATE = {"width": 170.0, "height": 170.0, "orientation": "x"}


def test_plate_in_the_search_fits_where_placement_after_the_fact_fails(tmp_path):
    """The unconstrained Hoeken optimum needs a plate 182 mm high: no placement on 170 x 170
    fits it. With the plate in the search the parts' envelope fits, measured by
    analysis.envelope and by cadgen check's plate verdict."""
    from cadgen import check
    free = synthesize(_spec(family="hoeken", maxiter=60, popsize=20))
    after = place_on_plate(_spec(family="hoeken", plate=PLATE), from_dict(free.data))
    assert not after["fits"] and after["short_mm"][1] > 5.0
    out = synthesize(_spec(family="hoeken", plate=PLATE, maxiter=60, popsize=20))
    d = from_dict(out.data)
    assert d.hardware.plate_size == (170.0, 170.0)
    e = envelope(d)
    assert e["plate"]["fits"] and min(e["plate"]["edge_slack_mm"].values()) >= 0, e["plate"]
    # the search's bound is a bound: its least slack is not more than the envelope's
    assert out.figures["search_placement"]["least_mm"] <= min(e["plate"]["edge_slack_mm"].values()) + 1e-6
    # the stroke along the plate's x axis
    th = np.linspace(d.motion.start, d.motion.end, 201)
    T = d.mechanism().tracer_path(th) * np.exp(1j * math.radians(d.hardware.plate_angle_deg))
    assert np.ptp(T.imag) < 0.02 * np.ptp(T.real)
    rep = check(d, shared_cache(tmp_path / "out"), poses=24, plot=False)
    pv = [x for x in rep.verdicts if x.check == "plate"]
    assert pv and pv[0].passed, pv


def test_plate_too_small_for_any_design_names_the_plate():
    """A plate no Hoeken of this stroke fits: the search's diagnosis names the plate, and the
    search without it gives the compromise and the plate it needs, by the envelope."""
    from cadgen.errors import RequirementFailed
    with pytest.raises(RequirementFailed) as ei:
        synthesize(_spec(family="hoeken", plate={"width": 90.0, "height": 90.0}, maxiter=20))
    msg, det = str(ei.value), ei.value.details
    assert msg.startswith("no start found a design within the plate's bound in the search "
                          "(synthesis.plate binds)")
    assert det["in_search_diagnosis"]["binding"]["constraint"] == "synthesis.plate"
    b = det["binding"]
    assert b["requirement"] == "synthesis.plate" and b["by_mm"] > 0
    # independently: the compromise's parts at the placement's orientation need that plate
    from cadgen.analysis.envelope import bodies, box_of, union_box
    pl = det["requirements"]["plate"]
    bs, pad = bodies(from_dict(det["compromise"]["design"]))
    x0, y0, x1, y1 = union_box(box_of(b_, math.radians(pl["angle_deg"])) for b_ in bs
                               if not b_.fixing)
    m = pl["margin_mm"] + pad
    assert b["needed_mm"][0] == pytest.approx(x1 - x0 + 2 * m, abs=0.5)
    assert b["needed_mm"][1] == pytest.approx(y1 - y0 + 2 * m, abs=0.5)


def test_keepout_in_the_search_fits_where_placement_after_the_fact_fails():
    """A 140 mm strip along the bottom of a 200 x 200 mm plate (a motor flange, a duct): the
    unconstrained optimum enters it wherever it is placed; the search, placing the design as it
    goes (orientation and origin as variables), keeps every part out, by the envelope."""
    keep = [[30.0, 0.0, 170.0, 30.0]]
    plate = {"width": 200.0, "height": 200.0, "orientation": "x", "keepout": keep}
    free = synthesize(_spec(family="hoeken", maxiter=60, popsize=20))
    after = place_on_plate(_spec(family="hoeken", plate=plate), from_dict(free.data))
    assert not after["fits"] and after["score_mm"] < 0
    out = synthesize(_spec(family="hoeken", plate=plate, maxiter=60, popsize=20))
    d = from_dict(out.data)
    assert [list(b) for b in d.hardware.plate_keepout] == keep
    e = envelope(d)
    assert e["plate"]["fits"], e["plate"]
    assert e["plate"]["keepouts"][0]["clearance_mm"] >= 0
    # independently: the tracer's boss, swept over the whole turn, stays out of the strip
    fb = d.mechanism()
    rot = np.exp(1j * math.radians(d.hardware.plate_angle_deg))
    T = complex(*d.hardware.plate_origin) + rot * fb.tracer_path(np.linspace(0, 2 * math.pi, 3601))
    x0, y0, x1, y1 = keep[0]
    dx = np.maximum(np.maximum(x0 - T.real, 0), T.real - x1)
    dy = np.maximum(np.maximum(y0 - T.imag, 0), T.imag - y1)
    assert np.min(np.hypot(dx, dy)) >= d.hardware.boss_diameter / 2

"""The tracer's error budget (:func:`tracer_budget`): the kinematic straightness of the path plus
the play of every joint, at the worst case (every clearance at its largest, least material, in
its worst direction) and statistically (root sum of squares, and a seeded Monte Carlo over the
clearances within their ISO 286 zones and the link centre distances within
``hardware.center_distance_tol``).

Worst case. Every joint j may sit anywhere within its play ``delta_j`` at least material
(:func:`cadgen.design.joints.joint_play`, the sum of its interfaces' largest radial clearances);
the Cardan planet may also turn within half the largest gear backlash (designed backlash at the
largest centre distance the carrier's ``center_distance_tol`` allows, by the involute geometry:
:func:`cadgen.analysis.gearing.backlash_range`). Linearised (central differences of the exact
loop), the tracer moves by ``sum_j J_j e_j``; its worst case along the normal n of the
minimum-zone line is ``sum_j delta_j |J_j^T n|`` (``linear_normal_max_mm``), attained through the
exact loop by the linear maximiser to second order (``attained_normal_max_mm``). The reported
worst case (``normal_max_mm``) is the exact loop's: the offsets re-aimed along the exact loop's
gradient at the current offsets until they settle
(:func:`cadgen.kinematics.joint_play.exact_worst_case`); where that differs from the linear
figure by more than 5 % (the loop is not near linear over the play, next to a change point) the
larger of the two. Random clearance vectors through the exact loop never exceed it
(``sampled_normal_max_mm``). The budget is ``zone + 2 * max``
over the working interval (the tracer can be off the line on either side): the paper's
criterion, line deviation + total joint play <= tolerance.

Statistical. RSS: ``zone + 2 * max_theta sqrt(sum_j (delta_j |J_j^T n|)^2)`` (the joints'
worst contributions combined as independent). Monte Carlo (``samples``, seeded): every bore and
every pin drawn uniformly within its tolerance zone (a negative clearance, a press fit, gives no
play), the four-bar's crank, coupler, walker, ground and tracer offsets (the Cardan carrier arm
and the tracer's distance from the planet pin) drawn uniformly within +- center_distance_tol;
per sample the path through the exact loop, its deviation across the nominal zone direction
(an upper bound of that path's own minimum zone) and the play at that sample's clearances in
their worst direction (with the nominal sensitivities J, which the dimensional tolerances change
by a relative O(tol / link)). Reported: mean, standard deviation, mean + 3 sigma and the largest
sample.

The worst case includes the dimensions too: ``worst_case_mm`` (``budget_mm``) is the largest
path width across the zone direction over the corners of the centre-distance box plus twice
the play; ``clearance_worst_case_mm`` is the nominal zone plus twice the play (clearances only). The statistical figure stands beside the worst case; ``checks.tolerance_basis`` says
which one ``checks.tracer_tolerance`` is held to (default ``"worst_case"``).

It is the one model of the tracer's tolerance: ``cadgen check`` holds ``checks.tracer_tolerance``
to it, and ``cadgen synth`` holds a synthesised four-bar's straightness tolerance to it (line
deviation + play <= tolerance) before writing the design. Knows designs (the fitted interfaces of
:mod:`cadgen.design.joints`, the [gears] backlash, the motion interval) and the joint-play model
of :mod:`cadgen.kinematics.joint_play`; no meshes. May import design, kinematics, standards and
the ground floor (it is part of the analysis stage so that synthesis may use it). Units: mm; crank angles in rad,
reported in deg.
"""
from __future__ import annotations

import numpy as np

from ..design.joints import interfaces, joint_play
from ..kinematics import joint_play as jp
from ..kinematics.straightness import minimum_zone
from ..planar import to_xy
from ..standards import fits
from .gearing import backlash_range

__all__ = ["tracer_budget", "budget_tracer_fn", "budget_value", "worst_case_play", "BASES"]

BASES = ("worst_case", "statistical")


def budget_tracer_fn(design, theta: np.ndarray, *, dims: dict | None = None):
    """The tracer function (:mod:`cadgen.kinematics.joint_play`) of the design at crank angles
    theta (rad), optionally with perturbed dimensions ``dims`` (mm; arrays broadcast against
    theta): four-bar ``crank, coupler, walker, ground, tu, tv``; Cardan ``arm, tracer_scale``."""
    th = np.asarray(theta, float)
    dims = dims or {}
    if design.kind == "fourbar":
        fb = design.mechanism()
        u, v = fb.tracer
        tr = (u + dims.get("tu", 0.0)) + 1j * (v + dims.get("tv", 0.0))

        def fn(e):
            return jp.fourbar_tracer(th, e, crank=fb.crank + dims.get("crank", 0.0),
                                     coupler=fb.coupler + dims.get("coupler", 0.0),
                                     walker=fb.walker + dims.get("walker", 0.0),
                                     ground=fb.ground + dims.get("ground", 0.0),
                                     sigma=fb.sigma, tracer=tr)
        return fn
    lk = design.linkage
    r = lk.ring_radius / 2
    local = complex(*lk.tracer)
    arm = r + dims.get("arm", 0.0)
    loc = local * (1 + dims.get("tracer_scale", 0.0))

    def fn(e):
        A = e["O"] + arm * np.exp(1j * th) + e["A"]
        phi = np.real(e["phi"]) / r
        return A + loc * np.exp(-1j * th) * np.exp(1j * phi) + e["T"]
    return fn


def worst_case_play(design) -> dict[str, float]:
    """{joint: largest offset (mm)}: every clearance at least material; the Cardan planet's
    free turn ``phi`` (mm on its pitch circle) at half the largest gear backlash."""
    deltas = dict(joint_play(design, "least_material"))
    if design.kind == "cardan":
        deltas["phi"] = backlash_range(design)["max_mm"] / 2
    return deltas


def _sample_play(design, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """{joint: (n,) offsets (mm)}: each interface's hole and pin uniform within their zones (an
    interface without an ISO 286 pair, e.g. a ball bearing: its clearance uniform between its
    least and largest value)."""
    out: dict[str, np.ndarray] = {}
    for itf in interfaces(design):
        if itf.fit == "clearance":
            c = np.full(n, itf.max_clearance)
        elif "/" not in itf.fit or itf.fit.startswith("ball bearing"):   # no ISO 286 pair ("ball bearing 618/6")
            c = rng.uniform(itf.min_clearance, itf.max_clearance, n)
        else:
            f = fits.fit(itf.fit, itf.nominal)
            hole = rng.uniform(f.hole.min, f.hole.max, n)
            pin = rng.uniform(f.shaft.min, f.shaft.max, n)
            c = hole - pin
        out[itf.joint] = out.get(itf.joint, 0.0) + np.maximum(c, 0.0) / 2
    if design.kind == "cardan":
        lo, hi = backlash_range(design)["min_mm"], backlash_range(design)["max_mm"]
        out["phi"] = rng.uniform(lo, hi, n) / 2
    return out


def _sample_dims(design, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    tol = design.hardware.center_distance_tol
    names = ("crank", "coupler", "walker", "ground", "tu", "tv") if design.kind == "fourbar" \
        else ("arm", "tracer_len")
    d = {k: rng.uniform(-tol, tol, (n, 1)) for k in names}
    if design.kind == "cardan":
        local = abs(complex(*design.linkage.tracer))
        d["tracer_scale"] = d.pop("tracer_len") / local if local > 0 else np.zeros((n, 1))
    return d


def tracer_budget(design, theta: np.ndarray | None = None, *, samples: int = 2000, seed: int = 0,
                  mc_samples: int = 500) -> dict:
    """The tracer's error budget over the design interval (mm), worst case and statistical
    (module docstring). ``samples`` random clearance vectors per pose cross-check the linear
    worst case; ``mc_samples`` Monte Carlo designs give the statistical figures."""
    if theta is None:
        theta = np.linspace(design.motion.start, design.motion.end, 361)
    th = np.asarray(theta, float)
    mech = design.mechanism()
    path = mech.motion(th).tracer.position
    ok = np.isfinite(path)
    zone = minimum_zone(to_xy(path[ok]))
    n_vec = complex(*zone.normal)
    rng = np.random.default_rng(seed)
    deltas = worst_case_play(design)
    tracer = budget_tracer_fn(design, th)
    J = jp.jacobian(tracer, list(deltas))
    linear = jp.worst_case(J, deltas, n_vec)
    exact = jp.exact_worst_case(tracer, deltas, n_vec)
    # the exact loop's maximum where the loop is near linear over the play; the larger of the
    # two where it is not (near a change point), so the worst case is never under-reported
    near = np.isfinite(exact) & (np.abs(exact - linear) <= 0.05 * np.abs(linear) + 1e-12)
    normal = np.where(near, exact, np.fmax(linear, exact))
    mag = jp.worst_case_magnitude(J, deltas)
    samp = jp.sampled_max(tracer, deltas, n_vec, samples=samples, rng=rng, shape=th.shape)
    attained = jp.attained(tracer, J, deltas, n_vec)
    okp = np.isfinite(normal)
    i = int(np.nanargmax(np.where(okp, normal, -np.inf)))
    normal_max = float(np.nanmax(normal))
    # --- statistical: RSS of the joints' worst contributions, and the Monte Carlo
    contrib = {k: deltas[k] * jp.worst_case(J, {k: 1.0}, n_vec) for k in deltas}
    rss = np.sqrt(sum(c * c for c in contrib.values()))
    rss_max = float(np.nanmax(rss))
    mc = _monte_carlo(design, th, zone, J, n_vec, np.random.default_rng(seed + 1), mc_samples)
    dims_w = _corner_width(design, th, n_vec)
    return {"zone_mm": zone.width, "normal_max_mm": normal_max,
            "magnitude_max_mm": float(np.nanmax(mag)), "worst_pose_deg": float(np.degrees(th[i])),
            "sampled_normal_max_mm": float(np.nanmax(samp)),
            "linear_normal_max_mm": float(np.nanmax(linear)),
            "attained_normal_max_mm": float(np.nanmax(attained)),
            "budget_mm": dims_w + 2 * normal_max, "worst_case_mm": dims_w + 2 * normal_max,
            "clearance_worst_case_mm": zone.width + 2 * normal_max, "dimensions_zone_mm": dims_w,
            "basis_of_play": "least_material",
            "play_mm": {k: float(v) for k, v in deltas.items()},
            "contribution_max_mm": {k: float(np.nanmax(c)) for k, c in contrib.items()},
            "rss_mm": zone.width + 2 * rss_max, "statistical": mc,
            "interval_deg": [float(np.degrees(th[0])), float(np.degrees(th[-1]))],
            "normal": normal, "theta": th, "direction": [n_vec.real, n_vec.imag]}


def _corner_width(design, th, n_vec) -> float:
    """Largest path width (mm) across the nominal zone direction over the corners of the
    centre-distance tolerance box (every dimension at +- center_distance_tol): the width is a
    maximum minus a minimum of nearly linear functions of the dimensions, so its maximum over
    the box is at a corner. At least the nominal zone."""
    tol = design.hardware.center_distance_tol
    names = ("crank", "coupler", "walker", "ground", "tu", "tv") if design.kind == "fourbar" \
        else ("arm", "tracer_scale")
    k = len(names)
    signs = ((np.arange(2 ** k)[:, None] >> np.arange(k)) & 1) * 2.0 - 1.0   # (2^k, k)
    dims = {nm: (signs[:, j:j + 1] * tol) for j, nm in enumerate(names)}
    if design.kind == "cardan":
        local = abs(complex(*design.linkage.tracer))
        dims["tracer_scale"] = dims["tracer_scale"] / local if local > 0 else 0.0 * dims["tracer_scale"]
    p = budget_tracer_fn(design, th, dims=dims)({k_: 0j for k_ in ("A0", "B0", "A", "B", "T", "O", "phi")})
    across = np.real(p * np.conj(n_vec))
    w = np.nanmax(across, axis=1) - np.nanmin(across, axis=1)
    zone0 = minimum_zone(to_xy(budget_tracer_fn(design, th)({k_: 0j for k_ in ("A0", "B0", "A", "B", "T", "O", "phi")})[np.isfinite(p[0])])).width
    return float(max(np.nanmax(w), zone0))


def _monte_carlo(design, th, zone, J, n_vec, rng, n: int) -> dict:
    """Monte Carlo tracer deviation (mm): zone across the nominal direction + 2 x play."""
    play = _sample_play(design, rng, n)
    dims = _sample_dims(design, rng, n)
    fn = budget_tracer_fn(design, th, dims=dims)
    zero = {k: 0j for k in play}
    p = fn(zero)                                      # (n, poses)
    across = np.real(p * np.conj(n_vec))
    width = np.nanmax(across, axis=1) - np.nanmin(across, axis=1)
    unit = {k: jp.worst_case(J, {k: 1.0}, n_vec) for k in play}   # |J_k^T n| (poses,)
    pl = sum(play[k][:, None] * unit[k][None, :] for k in play)
    dev = width + 2 * np.nanmax(pl, axis=1)
    dev = dev[np.isfinite(dev)]
    mean, sd = float(np.mean(dev)), float(np.std(dev))
    return {"samples": int(n), "assembled": int(len(dev)), "mean_mm": mean, "sigma_mm": sd,
            "three_sigma_mm": mean + 3 * sd, "max_mm": float(np.max(dev)),
            "center_distance_tol_mm": design.hardware.center_distance_tol,
            "nominal_zone_mm": zone.width}


def budget_value(tb: dict, basis: str) -> float:
    """The figure ``checks.tracer_tolerance`` is held to at ``basis`` (:data:`BASES`)."""
    if basis not in BASES:
        raise ValueError(f"basis must be one of {BASES}, got {basis!r}")
    return tb["worst_case_mm"] if basis == "worst_case" else tb["statistical"]["three_sigma_mm"]

"""Synthesis output: the design data a method's result becomes, its verification by re-analysis,
the header comment lines, :func:`dump_design` and the :class:`Outcome` result object.

Nothing is returned for writing unless the design, re-loaded by
:func:`cadgen.design.schema.from_dict` and re-analysed by
:func:`cadgen.analysis.design_analysis.analyze`, meets every constraint of the spec
(:func:`verify_design`; :class:`cadgen.errors.CheckFailed`, exit 1, naming every violated
constraint); the figures returned are those of that re-analysis. Knows specs and schema-1
design data, no method: may import :mod:`.spec`, :mod:`.kernels` (the link names),
:mod:`cadgen.design`, :mod:`cadgen.analysis` and the ground floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.design_analysis import analyze
from ..design import from_dict
from ..errors import CheckFailed, DesignError
from .kernels import LINKS
from .spec import Spec


@dataclass(frozen=True, kw_only=True)
class Outcome:
    """A verified synthesis result: schema-1 design data and the figures re-measured on it."""

    data: dict
    figures: dict
    header: list[str]


def rounded(x: float, nd: int = 9) -> float:
    """x rounded to ``nd`` decimals, as a plain float (the precision design files carry)."""
    return float(round(float(x), nd))


def design_data(spec: Spec, *, ground, crank, coupler, walker, branch, tracer, start_deg,
                end_deg, description) -> dict:
    """Schema-1 design data (mm, deg) of a four-bar found for ``spec``, lengths rounded."""
    return {"schema": 1, "name": spec.name, "description": description or spec.description,
            "linkage": {"kind": "fourbar", "ground": rounded(ground), "crank": rounded(crank),
                        "coupler": rounded(coupler), "walker": rounded(walker),
                        "branch": "open" if branch in (1, "open") else "crossed",
                        "tracer": [rounded(tracer[0]), rounded(tracer[1])]},
            "motion": {"start_deg": rounded(start_deg), "end_deg": rounded(end_deg),
                       "samples": spec.output_samples}}


def verify_design(spec: Spec, data: dict, *, check_line: bool = True) -> dict:
    """Re-load and re-analyse design data; CheckFailed naming every violated constraint.
    Returns the re-measured figures (``check_line``: also the [synthesis.line] stroke and
    tolerance)."""
    try:
        design = from_dict(data)
    except DesignError as exc:
        raise CheckFailed(f"the synthesised design is not valid ({exc}); nothing written") from None
    res = analyze(design).to_dict()
    fb = design.mechanism()
    c = spec.constraints
    L = {"crank": fb.crank, "coupler": fb.coupler, "walker": fb.walker, "ground": fb.ground}
    st = res["straightness"]
    tr = res["transmission_angle_deg"]
    fig = {"method": spec.method, "lengths_mm": L, "branch": data["linkage"]["branch"],
           "tracer_mm": list(fb.tracer), "window_deg": [design.motion.start_deg, design.motion.end_deg],
           "zone_width_mm": st["zone_width"], "stroke_mm": st["stroke"],
           "straightness_per_stroke_percent": 100 * st["zone_width"] / st["stroke"] if st["stroke"] else None,
           "velocity_variation": st["velocity_variation"],
           "transmission_deg": [tr["min"], tr["max"]],
           "classification": res["classification"]["class"], "samples": st["samples"]}
    from ..analysis.warnings import design_warnings
    fig["warnings"] = design_warnings(design)
    bad = []
    eps = 1e-9
    if check_line and spec.line is not None:
        ln = spec.line
        if abs(st["stroke"] - ln["stroke"]) > 0.01 * ln["stroke"]:
            bad.append(f"stroke {st['stroke']:.6g} mm is not within 1 % of {ln['stroke']:g} mm")
        if ln["tolerance"] is not None and st["zone_width"] > ln["tolerance"] * (1 + eps):
            bad.append(f"straightness {st['zone_width']:.6g} mm exceeds the tolerance "
                       f"{ln['tolerance']:g} mm")
    if c["transmission"] is not None:
        lo, hi = c["transmission"]
        if c["transmission_over"] == "turn":
            mu = np.degrees(fb.transmission_angle(np.linspace(0, 2 * math.pi, 3601)))
            tmin, tmax = float(np.nanmin(mu)), float(np.nanmax(mu))
            fig["transmission_turn_deg"] = [tmin, tmax]
        else:
            tmin, tmax = tr["min"], tr["max"]
        if tmin < lo - 1e-7 or tmax > hi + 1e-7:
            bad.append(f"transmission angle {tmin:.4f}..{tmax:.4f} deg leaves [{lo:g}, {hi:g}]")
    if c["crank_rotates"] and fb.crank_ranges() != [(0.0, 2 * math.pi)]:
        bad.append("the crank does not turn fully")
    for n, (lo, hi) in c["bounds"].items():
        if not lo * (1 - eps) <= L[n] <= hi * (1 + eps):
            bad.append(f"{n} {L[n]:.6g} mm leaves its bounds [{lo:g}, {hi:g}] mm")
    if spec.method == "optimize" and spec.line is not None:
        for n, (lo, hi) in c["ratio_bounds"].items():
            rr = L[n] / fb.crank
            if not lo * (1 - 1e-6) <= rr <= hi * (1 + 1e-6):
                bad.append(f"{n} / crank = {rr:.6g} leaves [{lo:g}, {hi:g}]")
        if math.hypot(*fb.tracer) > c["tracer_radius"] * fb.crank * (1 + 1e-6):
            bad.append(f"the tracer is more than {c['tracer_radius']:g} crank lengths from A")
    for n, v in c["fixed"].items():
        if abs(L[n] - v) > 1e-9 * v:
            bad.append(f"{n} {L[n]:.9g} mm is not the held {v:g} mm")
    if c["length_step"] is not None:
        for n in LINKS:
            q = L[n] / c["length_step"]
            if abs(q - round(q)) > 1e-6:
                bad.append(f"{n} {L[n]:.9g} mm is not a multiple of {c['length_step']:g} mm")
    if c["footprint"] is not None:
        x0, y0, x1, y1 = c["footprint"]
        th = np.linspace(design.motion.start, design.motion.end, design.motion.samples)
        m = fb.motion(th)
        pts = np.concatenate([m.A, m.B, m.tracer.position, [0j, complex(fb.ground, 0)]])
        if (pts.real.min() < x0 - 1e-9 or pts.real.max() > x1 + 1e-9 or
                pts.imag.min() < y0 - 1e-9 or pts.imag.max() > y1 + 1e-9):
            bad.append(f"joints or tracer leave the footprint {list(c['footprint'])}")
    if c["max_velocity_variation"] is not None and st["velocity_variation"] is not None:
        if st["velocity_variation"] > c["max_velocity_variation"] * (1 + 1e-6):
            bad.append(f"velocity variation {st['velocity_variation']:.4g} exceeds "
                       f"{c['max_velocity_variation']:g}")
    if bad:
        raise CheckFailed("the search ended without a feasible design (" + "; ".join(bad) +
                          "); nothing written")
    return fig



def header_lines(spec: Spec, fig: dict) -> list[str]:
    """The comment lines written above a synthesised design: method, seed, source and the
    re-measured figures."""
    lines = [f"Synthesised by `cadgen synth` (method {spec.method}, seed {spec.seed})"
             + (f" from {Path(spec.source).name}" if spec.source else "") + "."]
    if fig.get("zone_width_mm") is not None:
        lines.append(f"Re-analysed: zone {fig['zone_width_mm']:.6g} mm over a stroke of "
                     f"{fig['stroke_mm']:.6g} mm ({fig['straightness_per_stroke_percent']:.6g} %), "
                     f"transmission {fig['transmission_deg'][0]:.3f}..{fig['transmission_deg'][1]:.3f} deg, "
                     f"{fig['classification']}.")
    if "ball" in fig:
        lines.append(f"Ball's point of crank {fig['ball']['pose_deg']:.4f} deg; window "
                     f"{fig['ball']['window_deg']:.4f} deg centred on it.")
    if "rau" in fig:
        ra = fig["rau"]
        if "clearance_mm" in ra:
            i0, i1 = ra["interval_from_design_pose_deg"]
            lines.append(f"Rau: usable {ra['usable_span_deg']:.3f} deg of crank, {i0:.3f}..{i1:.3f} deg "
                         f"past the change point; line deviation {ra['cardan_line_deviation_mm']:.4g} mm, "
                         f"joint play ({ra['clearance_mm']:g} mm radial clearance) "
                         f"{ra['joint_play_deviation_mm']:.4g} mm, deviation + play <= "
                         f"{ra['deviation_plus_play_mm']:.4g} mm.")
        else:
            lines.append(f"Rau: usable span {ra['usable_span_deg']:.3f} deg of crank from the change "
                         f"point; deviation from the exact Cardan line {ra['cardan_line_deviation_mm']:.4g} mm.")
    if "positions" in fig:
        po = fig["positions"]
        lines.append(f"Positions ({po['third']}): design pose crank {po['design_crank_deg']:.4f} deg; "
                     f"world pivots A0 ({po['pivot_a_mm'][0]:.6g}, {po['pivot_a_mm'][1]:.6g}), "
                     f"B0 ({po['pivot_b_mm'][0]:.6g}, {po['pivot_b_mm'][1]:.6g}) mm; frame rotated "
                     f"{po['frame_rotation_deg']:.4f} deg.")
    if "max_point_error_mm" in fig:
        lines.append(f"Largest distance to the target points {fig['max_point_error_mm']:.6g} mm.")
    return lines


def dump_design(data: dict, header: list[str]) -> str:
    """Design data as TOML text under its header lines (``# ...``)."""
    import tomli_w
    body = tomli_w.dumps(data)
    return "".join(f"# {h}\n" for h in header) + body

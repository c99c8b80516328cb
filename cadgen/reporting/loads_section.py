"""The report's loads section: input torque against crank angle, a polar plot of every joint's
force, and the safety table (``cadgen loads`` in the page).

Knows the markup of those three (static SVG and an HTML table); the numbers come from
:func:`cadgen.loads.analyze_loads` with the masses of the parts built under the output folder.
Imports numpy, :mod:`cadgen.loads`, the part-cache reader of the export stage, :mod:`.charts`
and :mod:`.escape`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .charts import Chart, nice_ticks
from .escape import esc


def polar_svg(name: str, F: np.ndarray, size: int = 200) -> str:
    """The force's tip (Fx, Fy) over the cycle, about the origin: direction and magnitude."""
    F = np.asarray(F, complex)
    F = F[np.isfinite(F)]
    R = float(np.max(np.abs(F))) if F.size else 1.0
    R = R if R > 0 else 1.0
    c, r = size / 2, size / 2 - 18
    rings = [t for t in nice_ticks(0.0, R, 3) if t > 0]
    top = max(rings + [R])

    def P(z):
        return f"{c + r * z.real / top:.2f},{c - r * z.imag / top:.2f}"
    o = [f'<svg class="polar" viewBox="0 0 {size} {size}" role="img" id="polar-{esc(name)}">',
         f'<text class="ct" x="4" y="12">joint {esc(name)}</text>']
    for t in rings:
        o.append(f'<circle class="grid" cx="{c}" cy="{c}" r="{r * t / top:.2f}" fill="none"/>'
                 f'<text class="tick" x="{c + 2}" y="{c - r * t / top - 2:.2f}">{t:g} N</text>')
    o.append(f'<line class="grid" x1="{c - r}" x2="{c + r}" y1="{c}" y2="{c}"/>'
             f'<line class="grid" x1="{c}" x2="{c}" y1="{c - r}" y2="{c + r}"/>')
    if F.size:
        o.append(f'<polyline class="s1" fill="none" points="{" ".join(P(z) for z in F)}">'
                 f'<title>force on the joint over the cycle</title></polyline>')
    o.append("</svg>")
    return "".join(o)


def loads_html(design, out: str | Path) -> str:
    """The section's markup; a one-line note instead when the loads cannot be computed."""
    from ..errors import DesignError
    from ..export.part_props import cached_props
    from ..loads import analyze_loads
    try:
        res = analyze_loads(design, cached_props(design, out))
    except DesignError as exc:
        return f'<div class="missing" id="loads-missing">loads not computed: {esc(str(exc))}</div>'
    ks = res.ks
    deg = np.degrees(ks.theta)
    x1 = float(deg[0] + 360.0) if res.full_turn else float(deg[-1])
    c = res.cycle
    torque = Chart("ch-torque", f"Input torque at {res.speed_rpm:g} rpm", "crank angle (deg)", "N m",
                   (float(deg[0]), x1), series=[(deg, ks.torque, "s1", "input torque")],
                   hlines=[(c["torque_mean_Nm"], "zl", "mean")], cursor="angle",
                   caption=f"peak {c['torque_peak_Nm']:.4g} N m, power peak {c['power_peak_W']:.4g} W").svg()
    polars = "".join(polar_svg(j, F) for j, F in ks.joints.items())
    req = res.required
    rows = []
    for r in sorted(res.ratings, key=lambda r: r.least):
        bad = req > 0 and r.least < req

        def s(x):
            return "-" if x is None else ("inf" if not math.isfinite(x) else f"{x:.3g}")
        rows.append(f'<tr class="{"fail" if bad else ""}"><td>{esc(r.element)}</td><td>{esc(r.part)}</td>'
                    f'<td>{esc(r.mode)}</td><td>{r.value:.4g} {esc(r.unit)}</td><td>{r.at_deg:.1f}</td>'
                    f'<td>{s(r.static_safety)}</td><td>{s(r.fatigue_safety)}</td><td>{esc(r.note)}</td></tr>')
    least, gov = res.least()
    head = (f'<p id="loads-summary">least safety {least:.3g} ({esc(gov.element + " " + gov.mode) if gov else "-"})'
            + (f", required {req:g}" if req > 0 else "") + "; masses: "
            + f'{sum(v == "solid" for v in res.mass_source.values())} from built solids, '
            + f'{sum(v == "estimate" for v in res.mass_source.values())} estimated</p>')
    table = ('<div class="tw"><table class="safety" id="safety-table"><thead><tr><th>element</th><th>part</th><th>mode</th>'
             '<th>peak</th><th>at deg</th><th>static</th><th>fatigue</th><th>note</th></tr></thead><tbody>'
             + "".join(rows) + "</tbody></table></div>")
    return (head + torque + f'<div class="polars">{polars}</div>' + table
            + "".join(f'<p class="note">{esc(n)}</p>' for n in res.notes))

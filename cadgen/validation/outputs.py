"""The files of ``cadgen check``: ``check.json`` (:func:`write_json`), ``check.svg`` (least
clearance, and backlash or transmission angle, against crank angle: :func:`write_svg`) and JUnit
XML (:func:`write_junit`).

Knows :class:`~cadgen.validation.verdicts.CheckReport`. May import the ground floor
(:mod:`cadgen.fileio`), :mod:`cadgen.validation.verdicts` and :mod:`cadgen.validation.svgplot`
(the chart as plain SVG text: no plotting library).
"""
from __future__ import annotations

import json
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from ..fileio import atomic_write
from .svgplot import Panel, chart_svg
from .verdicts import CheckReport

__all__ = ["write_json", "write_svg", "write_junit"]


def write_json(report: CheckReport, path: Path) -> None:
    """``report.to_dict()`` as JSON (atomically: a reader never sees half a file), without the
    clock: the timings and the seconds among the query statistics change from run to run, and
    the file is the same bytes for the same design and versions (the times are printed, and are
    in ``report.timings`` and the JUnit file)."""
    d = report.to_dict()
    d.pop("timings", None)
    for holder in (d.get("info") or {}, d.get("motion") or {}):
        if isinstance(holder.get("stats"), dict):
            holder["stats"] = {k: v for k, v in holder["stats"].items() if not k.endswith("_s")}
    atomic_write(Path(path), json.dumps(d, indent=1, allow_nan=False))


def write_svg(report: CheckReport, path: Path) -> None:
    """Least free clearance (and backlash, or the transmission angle) against crank angle, as
    plain SVG text (:func:`cadgen.validation.svgplot.chart_svg`)."""
    s = report.series
    thr = next((v.threshold for v in report.verdicts if v.check == "clearance"), None)
    panels = [Panel(curves=[("least clearance, free pairs", s["min_clearance_free"])],
                    limits=[] if thr is None else [("checks.min_clearance", float(thr))],
                    xlabel="crank angle (deg)", ylabel="mm",
                    title=f"{report.name}: {'PASS' if report.passed else 'FAIL'}")]
    if "backlash_mm" in s:
        lims = report.verdict("backlash", "ring|planet").threshold
        panels.append(Panel(curves=[("circumferential backlash (mm)", s["backlash_mm"])],
                            limits=[("", float(v)) for v in lims],
                            xlabel="crank angle (deg)", ylabel="mm"))
    elif "transmission_angle_deg" in s:
        panels.append(Panel(curves=[("transmission angle (deg)", s["transmission_angle_deg"])],
                            xlabel="crank angle (deg)", ylabel="deg"))
    atomic_write(Path(path), chart_svg(report.poses_deg, panels))


def write_junit(reports: list[CheckReport], path: Path, *, errors=()) -> None:
    """JUnit XML: one testsuite per design, one testcase per check per pair; every
    (input, message) of ``errors`` (a design that could not be read or laid out) is a testsuite
    with one testcase in error."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<testsuites>"]
    for src, msg in errors:
        lines.append(f'<testsuite name={quoteattr("cadgen check " + src)} tests="1" failures="0" '
                     f'errors="1" time="0.000">')
        lines.append(f'<testcase classname={quoteattr(src + ".input")} name="input">'
                     f'<error message={quoteattr(msg)} type="DesignError">{escape(msg)}</error>'
                     f'</testcase>')
        lines.append("</testsuite>")
    for r in reports:
        nf = len(r.failures())
        lines.append(f'<testsuite name={quoteattr("cadgen check " + r.name)} '
                     f'tests="{len(r.verdicts)}" failures="{nf}" errors="0" '
                     f'time="{r.timings.get("total_s", 0.0):.3f}">')
        for v in r.verdicts:
            name = quoteattr(f"{v.check} {v.subject}")
            cls = quoteattr(f"{r.name}.{v.check}")
            if v.passed:
                lines.append(f"<testcase classname={cls} name={name}/>")
            else:
                msg = v.message or "failed"
                body = json.dumps(v.to_dict(), allow_nan=False)
                lines.append(f"<testcase classname={cls} name={name}><failure message={quoteattr(msg)}>"
                             f"{escape(body)}</failure></testcase>")
        lines.append("</testsuite>")
    lines.append("</testsuites>")
    atomic_write(Path(path), "\n".join(lines) + "\n")

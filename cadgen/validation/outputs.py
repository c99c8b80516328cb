"""The files of ``cadgen check``: ``check.json`` (:func:`write_json`), ``check.svg`` (least
clearance, and backlash or transmission angle, against crank angle: :func:`write_svg`) and JUnit
XML (:func:`write_junit`).

Knows :class:`~cadgen.validation.verdicts.CheckReport`. May import the ground floor
(:mod:`cadgen.fileio`), :mod:`cadgen.validation.verdicts` and matplotlib (only when an SVG is
written).
"""
from __future__ import annotations

import io
import json
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from ..fileio import atomic_write
from .verdicts import CheckReport

__all__ = ["write_json", "write_svg", "write_junit"]


def write_json(report: CheckReport, path: Path) -> None:
    """``report.to_dict()`` as JSON (atomically: a reader never sees half a file)."""
    atomic_write(Path(path), json.dumps(report.to_dict(), indent=1, allow_nan=False))


def write_svg(report: CheckReport, path: Path) -> None:
    """Least free clearance (and backlash) against crank angle (matplotlib, Agg)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure
    s = report.series
    rows = 2 if "backlash_mm" in s or "transmission_angle_deg" in s else 1
    fig = Figure(figsize=(8, 3 * rows))
    ax = fig.add_subplot(rows, 1, 1)
    x = report.poses_deg
    ax.plot(x, s["min_clearance_free"], lw=1, label="least clearance, free pairs")
    thr = next((v.threshold for v in report.verdicts if v.check == "clearance"), None)
    if thr is not None:
        ax.axhline(thr, color="r", lw=0.8, ls="--", label="checks.min_clearance")
    ax.set_xlabel("crank angle (deg)")
    ax.set_ylabel("mm")
    ax.legend(fontsize=8)
    ax.set_title(f"{report.name}: {'PASS' if report.passed else 'FAIL'}")
    if rows == 2:
        ax2 = fig.add_subplot(2, 1, 2)
        if "backlash_mm" in s:
            ax2.plot(x, s["backlash_mm"], lw=1, label="circumferential backlash (mm)")
            v = report.verdict("backlash", "ring|planet")
            for lim in v.threshold:
                ax2.axhline(lim, color="r", lw=0.8, ls="--")
            ax2.set_ylabel("mm")
        else:
            ax2.plot(x, s["transmission_angle_deg"], lw=1, label="transmission angle (deg)")
            ax2.set_ylabel("deg")
        ax2.set_xlabel("crank angle (deg)")
        ax2.legend(fontsize=8)
    fig.tight_layout()
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    atomic_write(Path(path), buf.getvalue())


def write_junit(reports: list[CheckReport], path: Path) -> None:
    """JUnit XML: one testsuite per design, one testcase per check per pair."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', "<testsuites>"]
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

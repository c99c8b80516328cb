"""``cadgen report``'s core: build, check, then write the page and the animation (:func:`write_report`).

Knows the order of the steps and where their results go; imports the export pipeline (build),
the validation stage (check), :mod:`.data`, :mod:`.html`, :mod:`.animation` and the ground floor.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .animation import animation_svg
from .data import collect, jnum, mesh_data
from .html import render_html


def least_free_exact(motion) -> list[bool]:
    """Per pose: whether the least distance over the free pairs (check's
    ``min_clearance_free``) is an exact mesh distance. It is when a pair attaining it was
    measured exactly (every other pair is at least its own lower bound away, hence farther);
    it is only a lower bound when every pair at the minimum was farther than the query
    horizon and only its bounding-sphere / box bound is known. All True where no free pair
    exists (inf: nothing to bound), and all True when the check measured the least free
    distance at every pose (``motion.least_free_distance``, when the validation stage
    provides it)."""
    n = len(motion.poses_deg)
    if getattr(motion, "least_free_distance", None) is not None:
        # the check measured the least free distance at every pose (pairs taken in order of
        # their lower bounds until none can be nearer): every value is a measurement
        return [True] * n
    free = [p for p in motion.pairs if p.pair.kind == "free"]
    if not free:
        return [True] * n
    D = np.array([p.distance for p in free])
    E = np.array([p.distance_exact for p in free], bool)
    # exact when any pair at the minimum is exact (a tie with a bound changes nothing)
    return [bool(v) for v in ((D == D.min(axis=0)) & E).any(axis=0)]


@dataclass(frozen=True)
class ReportResult:
    """What :func:`write_report` wrote: the page, the animation (or None), the page's size in
    bytes, its number of slider poses, the crank angle it opens at (deg), and the seconds
    spent (``build_s``, ``check_s`` when run, ``report_s``, ``total_s``)."""

    path: Path
    animation: Path | None
    bytes: int
    frames: int
    start_deg: float
    timings: dict


def write_report(design, out: str | Path = "out", *, run_build: bool = True, run_check: bool = True,
                 cache: bool = True, at_deg: float | None = None, poses: int | None = None,
                 animation: bool = True, log=None, progress=None) -> tuple[ReportResult, object]:
    """Build (unless ``run_build`` is False), check (unless ``run_check`` is False), then write
    ``out/<name>/report.html`` and ``animation.svg`` atomically. Returns (result, check report
    or None). ``progress(stage, done, total)``: told of the build's and the check's stages."""
    import time
    from ..fileio import atomic_write, read_json
    t0 = time.perf_counter()
    out = Path(out)
    folder = out / design.name
    timings = {}
    build = None
    if run_build:
        from ..export.pipeline import build as do_build
        t = time.perf_counter()
        res = (do_build(design, out, cache=cache) if progress is None
               else do_build(design, out, cache=cache, progress=progress))
        timings["build_s"] = time.perf_counter() - t
        build = {"status": "run by cadgen report" + (" (all parts cached)" if res.cached else "")}
        if log:
            log(f"{design.name}: built {sum(i.quantity for i in res.items)} parts "
                f"[{timings['build_s']:.2f} s]")
    elif (folder / "bom.json").is_file():
        build = {"status": "read from an earlier cadgen build (--no-build)"}
    if build is not None:
        build["bom"] = read_json(folder / "bom.json")
        mf = folder / "manifest.json"
        build["manifest"] = read_json(mf) if mf.is_file() else {}
    check = None
    crep = None
    status = "not run"
    if run_check:
        from ..validation import check_design, write_json, write_svg
        t = time.perf_counter()
        crep = (check_design(design, out, poses=poses, cache=cache) if progress is None
                else check_design(design, out, poses=poses, cache=cache, progress=progress))
        folder.mkdir(parents=True, exist_ok=True)
        write_json(crep, folder / "check.json")
        write_svg(crep, folder / "check.svg")
        timings["check_s"] = time.perf_counter() - t
        status = "run by cadgen report"
        check = {"report": read_json(folder / "check.json"),
                 "series": {k: [jnum(v) for v in np.asarray(a, float)] for k, a in crep.series.items()},
                 "poses_deg": [float(x) for x in crep.poses_deg]}
        check["series"].setdefault("min_clearance_free_exact", least_free_exact(crep.motion))
        if log:
            log(f"{design.name}: check {'PASS' if crep.passed else 'FAIL'} [{timings['check_s']:.2f} s]")
    else:
        cj = folder / "check.json"
        if cj.is_file() and not run_build:
            status = "read from an earlier check.json (--no-check)"
            rep = read_json(cj)
            check = {"report": rep, "series": rep.get("series"), "poses_deg": rep.get("poses_deg")}
            if not (isinstance(check["series"], dict) and isinstance(check["poses_deg"], list)
                    and check["series"] and all(len(v) == len(check["poses_deg"]) for v in check["series"].values())):
                check["series"] = None
        else:
            status = "not run (--no-check)"
    t = time.perf_counter()
    ctx = collect(design, at_deg=at_deg, check=check, check_status=status, build=build)
    ctx["mu_limits"] = list(design.checks.transmission_angle) or None
    ctx["mesh"] = mesh_data(ctx["lay"], folder, (build or {}).get("bom"), ctx["where"])
    from .loads_section import loads_html
    ctx["loads_html"] = loads_html(design, out)
    doc = render_html(ctx, design)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / "report.html", doc)
    anim = None
    if animation:
        anim = folder / "animation.svg"
        atomic_write(anim, animation_svg(design))
    timings["report_s"] = time.perf_counter() - t
    timings["total_s"] = time.perf_counter() - t0
    d = ctx["data"]
    return ReportResult(path=folder / "report.html", animation=anim, bytes=len(doc.encode()),
                        frames=d["frames"], start_deg=d["crank_deg"][d["start_index"]],
                        timings=timings), crep

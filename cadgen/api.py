"""The public Python API: one function per pipeline step, each returning a result object.

The command line calls exactly these (``cadgen/commands/``), so a script that generates,
builds and checks variants gets what ``cadgen build`` or ``cadgen check`` would give, files
included. Lengths in mm, angles in degrees at this boundary (radians inside the stages).

May import every stage; nothing but ``cadgen.commands`` and the package root imports it. Each
function imports its stage when called, so ``import cadgen`` stays light and ``cadgen.analyze``
loads no CAD library.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

#: the file formats ``build`` writes by default
FORMATS = ("step", "stl", "3mf", "dxf", "svg")


def load_design(path: str | Path, overrides: dict[str, Any] | None = None):
    """Read and validate a design TOML file; ``overrides`` maps dotted keys to values
    (``{"linkage.crank": 21}``). Returns a frozen :class:`cadgen.design.Design`."""
    from .design import load_design as _load
    return _load(path, overrides)


def analyze(design, at: Iterable[float] = (), samples: int | None = None,
            within: float | None = None):
    """Kinematic analysis: classification, transmission, events, the pole geometry at the crank
    angles ``at`` (deg), straightness over the interval, and with ``within`` (mm) the longest
    crank interval inside that straightness. Returns :class:`cadgen.analysis.Analysis`."""
    from .analysis import analyze as _analyze
    return _analyze(design, at=at, samples=samples, within=within)


def load_spec(path: str | Path, overrides: dict[str, Any] | None = None, *,
              method: str | None = None, seed: int | None = None):
    """Read and validate a synthesis spec (a TOML file with a ``[synthesis]`` table)."""
    from .synthesis import load_spec as _load_spec
    return _load_spec(path, overrides, method=method, seed=seed)


def synthesize(spec, *, overrides: dict[str, Any] | None = None, method: str | None = None,
               seed: int | None = None, progress: bool = False, output: str | Path | None = None):
    """Synthesise a linkage from a spec (a path or a loaded spec). Returns the outcome (design
    data, header, re-measured figures); with ``output`` the design file is written atomically."""
    from .synthesis import dump_design, synthesize as _synthesize
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec, overrides, method=method, seed=seed)
    elif overrides or method is not None or seed is not None:
        raise TypeError("overrides, method and seed apply to a spec path, not a loaded spec")
    outcome = _synthesize(spec, progress=progress)
    if output is not None:
        from .fileio import atomic_write
        atomic_write(output, dump_design(outcome.data, outcome.header))
    return outcome


def build(design, out: str | Path = "out", formats: Iterable[str] = FORMATS, *,
          cache: bool = True):
    """Build every part and write ``formats`` into ``out/<name>/`` atomically (parts cached in
    ``out/.cache``). Returns :class:`cadgen.export.BuildResult`."""
    from .errors import DesignError
    from .export import build as _build
    formats = [f.strip().lower() for f in formats if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise DesignError("--format", f"unknown format {bad[0] if bad else ''!r} (use a "
                                      f"comma-separated list of {', '.join(FORMATS)})")
    return _build(design, out, formats, cache=cache)


def check(design, out: str | Path = "out", *, poses: int | None = None, cache: bool = True,
          plot: bool = True):
    """Validate the assembled motion (interference, clearances, fits, backlash, tracer path,
    transmission angle, error budget) over ``poses`` poses and write ``out/<name>/check.json``
    (and ``check.svg`` unless ``plot`` is False). Returns :class:`cadgen.validation.CheckReport`;
    ``report.passed`` is the verdict (the CLI exits 1 when it is False)."""
    from .errors import DesignError
    from .hardware import layout
    from .limits import MAX_POSES
    from .validation import check_design, write_json, write_svg
    if poses is not None and not 1 <= poses <= MAX_POSES:
        raise DesignError("--poses", f"must be in 1..{MAX_POSES}, got {poses}")
    layout(design)              # layout errors are input errors: raised before any work
    report = check_design(design, out, poses=poses, cache=cache)
    folder = Path(out) / design.name
    folder.mkdir(parents=True, exist_ok=True)
    write_json(report, folder / "check.json")
    if plot:
        write_svg(report, folder / "check.svg")
    return report


def report(design, out: str | Path = "out", *, at_deg: float | None = None,
           poses: int | None = None, build: bool = True, check: bool = True, cache: bool = True,
           animation: bool = True, log=None):
    """Build and check (unless told not to), then write ``out/<name>/report.html`` and
    ``animation.svg``. Returns ``(ReportResult, CheckReport or None)``."""
    from .report import write_report
    return write_report(design, out, run_build=build, run_check=check, cache=cache,
                        at_deg=at_deg, poses=poses, animation=animation, log=log)


def sweep(design_path: str | Path, vary: Iterable[str], **options):
    """Run (or resume) a sweep of design variants (``vary``: ``"KEY=LO:HI:N"`` strings) through
    analyze, build and check; options as :func:`cadgen.sweep.run_sweep`. Returns
    :class:`cadgen.sweep.SweepResult`."""
    from .sweep import run_sweep
    return run_sweep(design_path, vary, **options)


def to_cadquery(design):
    """The design's parts as a ``cadquery.Assembly`` on the same OpenCascade binding."""
    from .export import to_cadquery as _to_cq
    return _to_cq(design)


__all__ = ["load_design", "analyze", "load_spec", "synthesize", "build", "check", "report",
           "sweep", "to_cadquery", "FORMATS"]

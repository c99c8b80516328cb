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

#: the file formats ``build`` writes by default; the same tuple as ``cadgen.export.FORMATS``
#: (kept here so the command line's help needs no export import; a test keeps them equal)
FORMATS = ("step", "stl", "3mf", "dxf", "svg", "pdf")


def parse_set_args(items: Iterable[str] | None) -> dict[str, Any]:
    """``["linkage.crank=21", ...]`` (the command line's ``--set``) -> ``{"linkage.crank": 21}``;
    each value is read as TOML (21, 2.5, "open", [1, 2], true), else kept as text."""
    from .design import parse_set_args as _parse
    return _parse(list(items or []))


def load_design(path: str | Path, overrides: dict[str, Any] | None = None):
    """Read and validate a design TOML file; ``overrides`` maps dotted keys to values
    (``{"linkage.crank": 21}``). Returns a frozen :class:`cadgen.design.Design`."""
    from .design import load_design as _load
    return _load(path, overrides)


def envelope(design, samples: int | None = None) -> dict:
    """The swept envelope of every part over the motion interval (linkage frame), the least
    plate that holds them, and with ``hardware.plate_size`` how they sit on it (edge slack,
    keep-out clearance; mm, bounds). See :func:`cadgen.analysis.envelope.envelope`."""
    from .analysis.envelope import envelope as _envelope
    return _envelope(design, samples)


def design_warnings(design) -> list[str]:
    """Sentences where a valid design is poor: transmission angle below 40 deg (or the design's
    checks.transmission_angle minimum), a toggle or change point within 5 deg of the interval.
    See :mod:`cadgen.analysis.warnings`."""
    from .analysis.warnings import design_warnings as _w
    return _w(design)


def analyze(design, at: Iterable[float] = (), samples: int | None = None,
            within: float | None = None):
    """Kinematic analysis: classification, transmission, events, the pole geometry at the crank
    angles ``at`` (deg), straightness over the interval, and with ``within`` (mm) the longest
    crank interval inside that straightness. Returns :class:`cadgen.analysis.AnalysisResult`."""
    from .analysis import analyze as _analyze
    return _analyze(design, at=at, samples=samples, within=within)


def load_spec(path: str | Path, overrides: dict[str, Any] | None = None, *,
              method: str | None = None, seed: int | None = None, starts: int | None = None,
              time_budget: float | None = None):
    """Read and validate a synthesis spec (a TOML file with a ``[synthesis]`` table);
    ``starts`` and ``time_budget`` (s) override ``synthesis.starts`` / ``time_budget_s``."""
    from .synthesis import load_spec as _load_spec
    return _load_spec(path, overrides, method=method, seed=seed, starts=starts,
                      time_budget=time_budget)


def synthesize(spec, *, overrides: dict[str, Any] | None = None, method: str | None = None,
               seed: int | None = None, progress: bool = False, output: str | Path | None = None):
    """Synthesise a linkage from a spec (a path or a loaded spec): multi-start over its seed
    list, the best verified design that meets its requirements (straightness basis, plate).
    Returns the outcome (design data, header, re-measured figures); with ``output`` the design
    file is written atomically. :class:`cadgen.errors.RequirementFailed` (``.details``) names
    the binding requirement or constraint when none meets them."""
    from .synthesis import synthesize as _synthesize
    if isinstance(spec, (str, Path)):
        spec = load_spec(spec, overrides, method=method, seed=seed)
    elif overrides or method is not None or seed is not None:
        raise TypeError("overrides, method and seed apply to a spec path, not a loaded spec")
    return _written(_synthesize(spec, progress=progress), output)


def synthesize_from_nomogram(chart: str, pairs: Iterable[str], *,
                             output: str | Path | None = None):
    """A design from a point read off a nomogram (``chart`` "rau" or "hoeken", ``pairs`` like
    ``"e_over_r=0.25"``), verified like any synthesis; with ``output`` it is written."""
    from .synthesis import synth_from_nomogram
    return _written(synth_from_nomogram(chart, list(pairs)), output)


def nomogram(chart: str, out_dir: str | Path, *, window_deg: float = 140.0) -> dict:
    """Write the nomogram ``chart`` ("rau", "hoeken", "euler-savary") as CSV, SVG and PNG into
    ``out_dir`` atomically; returns {"rows": [...], "files": [...]}."""
    from .synthesis import make_chart
    return make_chart(chart, out_dir, window_deg=window_deg)


def design_text(outcome) -> str:
    """A synthesis outcome's design as the TOML text ``synth`` writes (header comments)."""
    from .synthesis import dump_design
    return dump_design(outcome.data, outcome.header)


def _written(outcome, output):
    if output is not None:
        from .fileio import atomic_write
        from .synthesis import dump_design
        atomic_write(output, dump_design(outcome.data, outcome.header))
    return outcome


def build(design, out: str | Path = "out", formats: Iterable[str] = FORMATS, *,
          cache: bool = True, kerf: float = 0.0, progress=None):
    """Build every part and write ``formats`` into ``out/<name>/`` atomically (parts cached in
    ``out/.cache``); ``progress(stage, done, total)`` is told of the stages. ``kerf`` (mm, the
    width of the cut): the cutting files are compensated by half of it (outlines outward, holes
    inward). Returns :class:`cadgen.export.BuildResult`."""
    from .export import build as _build
    if progress is None:
        return _build(design, out, parse_formats(formats), cache=cache, kerf=kerf)
    return _build(design, out, parse_formats(formats), cache=cache, kerf=kerf, progress=progress)


def parse_formats(formats: Iterable[str]) -> list[str]:
    """Validated, lower-cased format names (blank entries dropped); a DesignError naming
    ``--format`` for an unknown one or for none."""
    from .errors import DesignError
    formats = [f.strip().lower() for f in formats if f.strip()]
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise DesignError("--format", f"unknown format {bad[0] if bad else ''!r} (use a "
                                      f"comma-separated list of {', '.join(FORMATS)})")
    return formats


def check(design, out: str | Path = "out", *, poses: int | None = None, cache: bool = True,
          plot: bool = True, progress=None):
    """Validate the assembled motion (interference, clearances, fits, backlash, tracer path,
    transmission angle, error budget) over ``poses`` poses and write ``out/<name>/check.json``
    (and ``check.svg`` unless ``plot`` is False). Returns :class:`cadgen.validation.CheckReport`;
    ``report.passed`` is the verdict (the CLI exits 1 when it is False)."""
    from .validation import check_design, write_json, write_svg
    check_inputs(design, poses=poses)
    _output_folder(out, design.name)
    report = (check_design(design, out, poses=poses, cache=cache) if progress is None else
              check_design(design, out, poses=poses, cache=cache, progress=progress))
    folder = Path(out) / design.name
    folder.mkdir(parents=True, exist_ok=True)
    write_json(report, folder / "check.json")
    if plot:
        write_svg(report, folder / "check.svg")
    return report


def _output_folder(out: str | Path, name: str) -> Path:
    """``out/<name>``, refused (DesignError naming the path) when ``out`` is not a folder or
    ``out/<name>`` is a symbolic link: outputs are never written through a link."""
    from .fileio import design_folder, remove_stale
    folder = design_folder(out, name)
    remove_stale(folder, prefixes=())     # temporaries of a killed check or report
    return folder


def check_poses(poses: int | None) -> None:
    """A DesignError naming ``--poses`` unless it is None (the design's checks.samples) or in
    1..MAX_POSES."""
    from .errors import DesignError
    from .limits import MAX_POSES
    if poses is not None and not 1 <= poses <= MAX_POSES:
        raise DesignError("--poses", f"must be in 1..{MAX_POSES}, got {poses}")


def check_inputs(design, *, poses: int | None = None) -> None:
    """Raise the input errors a check of ``design`` would meet (the pose count, the layout's
    stacking rules) before any part is built, so a multi-design run fails before it starts."""
    from .hardware import layout
    check_poses(poses)
    layout(design)


def write_junit(reports, path: str | Path, *, errors=()) -> None:
    """JUnit XML of check reports (one test case per check per pair), for CI; ``errors``
    (input, message) pairs become error test cases (a design that could not be read)."""
    from .validation import write_junit as _write_junit
    _write_junit(list(reports), Path(path), errors=list(errors))


def tracer_budget(design, *, samples: int = 2000, seed: int = 0, mc_samples: int = 500) -> dict:
    """The tracer's error budget (mm): worst case (clearances at least material, dimensions at
    their tolerance corners) and statistical (RSS, seeded Monte Carlo); no meshes. See
    docs/check.md."""
    from .analysis.budget import tracer_budget as _tb
    return _tb(design, samples=samples, seed=seed, mc_samples=mc_samples)


def report(design, out: str | Path = "out", *, at_deg: float | None = None,
           poses: int | None = None, build: bool = True, check: bool = True, cache: bool = True,
           animation: bool = True, log=None, progress=None):
    """Build and check (unless told not to), then write ``out/<name>/report.html`` and
    ``animation.svg``. Returns ``(ReportResult, CheckReport or None)``."""
    from .reporting import write_report
    _output_folder(out, design.name)
    return write_report(design, out, run_build=build, run_check=check, cache=cache,
                        at_deg=at_deg, poses=poses, animation=animation, log=log,
                        **({} if progress is None else {"progress": progress}))


def sweep(design_path: str | Path, vary: Iterable[str], **options):
    """Run (or resume) a sweep of design variants (``vary``: ``"KEY=LO:HI:N"`` strings) through
    analyze, build and check; options as :func:`cadgen.sweeps.run_sweep`. Returns
    :class:`cadgen.sweeps.SweepResult`."""
    from .sweeps import run_sweep
    return run_sweep(design_path, vary, **options)


def analyze_loads(design, out: str | Path | None = "out", *, samples: int | None = None,
                  min_safety: float | None = None):
    """Loads and strength over the cycle at the design's [load] table: joint reactions, input
    torque and power, shaking force and moment, flywheel, Cardan tooth forces, the strength of
    pins, links, teeth, shaft and drive, and verdicts against ``min_safety`` (default
    ``checks.min_safety``). Masses from the parts already built under ``out`` (their recorded
    OCCT properties), else a CAD-free estimate. Returns :class:`cadgen.loads.LoadsResult`;
    loads no CAD library. (Named so, not ``loads``: the stage :mod:`cadgen.loads` would replace a
    function of that name on the package once imported.)"""
    from .loads import analyze_loads as _analyze_loads
    props = None
    if out is not None:
        from .export.part_props import cached_props
        props = cached_props(design, out)
    return _analyze_loads(design, props, samples=samples, min_safety=min_safety)


def size(design, safety: float, output: str | Path | None = None, *, out: str | Path = "out",
         check: bool = True):
    """The smallest standard pin diameter, link thickness and width, shaft and gear module that
    meet ``safety`` everywhere (CAD-free search), then, with ``check``, the geometric check of
    the new design (builds its parts). Returns :class:`cadgen.loads.sizing.SizingResult`; with
    ``output`` the new design file is written atomically."""
    from .loads.sizing import size_design
    res = size_design(design, safety)
    if check:
        res = res.with_check(check_design_report(res.design, out))
    if output is not None:
        from .fileio import atomic_write
        atomic_write(output, res.toml())
    return res


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (the user's umask; nothing half-written)."""
    from .fileio import atomic_write
    atomic_write(path, text)


def check_design_report(design, out):
    """The geometric check (``cadgen check``) of a design, not written to disk."""
    from .validation import check_design
    check_inputs(design)
    return check_design(design, out)


def parse_steps(steps):
    """A sweep's steps (comma-separated text or a list) in analyze, build, check order; a
    DesignError naming ``--steps`` for an unknown one."""
    from .sweeps import parse_steps as _parse
    return _parse(steps)
def gear_data(design) -> dict:
    """The Cardan pair's gear data tables (module, teeth, pressure angle, profile shift,
    diameters) and inspection dimensions: the planet's span W_k and the ring's dimension
    between pins M_i, each with its limits from the backlash band (what ``gear_data.json``
    holds). A DesignError naming ``linkage.kind`` for a design without gears."""
    from .errors import DesignError
    if design.kind != "cardan":
        raise DesignError("linkage.kind", f"{design.kind!r} has no gears (gear data needs a "
                                          "Cardan pair)")
    from .design.tables import gear_pair
    from .standards.gear_inspection import gear_data as _gear_data
    chk = design.checks
    return _gear_data(gear_pair(design.linkage, design.gears), chk.min_backlash, chk.max_backlash)


def to_cadquery(design):
    """The design's parts as a ``cadquery.Assembly`` on the same OpenCascade binding."""
    from .export import to_cadquery as _to_cq
    return _to_cq(design)


__all__ = ["parse_set_args", "load_design", "analyze", "envelope", "design_warnings", "load_spec",
           "synthesize", "synthesize_from_nomogram", "design_text", "build", "check", "check_poses",
           "check_inputs", "write_junit", "tracer_budget", "parse_formats", "parse_steps", "nomogram",
           "report", "sweep", "to_cadquery", "FORMATS", "analyze_loads", "size", "gear_data"]

"""cadgen: parametric CAD generator for straight-line linkage hardware.

The public API (:mod:`cadgen.api`): ``load_design``, ``analyze``, ``load_spec``, ``synthesize``,
``build``, ``check``, ``report``, ``sweep``, ``to_cadquery``, ``analyze_loads``, ``size``,
``envelope`` (the parts' swept envelope and the plate), ``design_warnings``; each returns a result object and
is what the command line calls. Light at import: the CAD stack (build123d, OCP, trimesh,
manifold3d) loads only when parts are built or checked.
"""
from __future__ import annotations

from .api import (FORMATS, analyze, analyze_loads, build, check, design_warnings, envelope,
                  load_design, load_spec, report, size, sweep, synthesize, to_cadquery)
from .version import __version__

__all__ = ["__version__", "load_design", "analyze", "load_spec", "synthesize", "build", "check",
           "report", "sweep", "to_cadquery", "FORMATS", "analyze_loads", "size", "envelope",
           "design_warnings"]

"""cadgen: parametric CAD generator for straight-line linkage hardware.

The public API (:mod:`cadgen.api`): ``load_design``, ``analyze``, ``load_spec``, ``synthesize``,
``build``, ``check``, ``report``, ``sweep``, ``to_cadquery``, ``gear_data``; each returns a result object and
is what the command line calls. Light at import: the CAD stack (build123d, OCP, trimesh,
manifold3d) loads only when parts are built or checked.
"""
from __future__ import annotations

from .api import (FORMATS, analyze, build, check, gear_data, load_design, load_spec, report,
                  sweep, synthesize, to_cadquery)
from .version import __version__

__all__ = ["__version__", "load_design", "analyze", "load_spec", "synthesize", "build", "check",
           "report", "sweep", "to_cadquery", "gear_data", "FORMATS"]

"""cadgen: parametric CAD generator for straight-line linkage hardware.

Light at import: the CAD stack (build123d, OCP, trimesh, manifold3d) loads only when parts
are built or checked.
"""
from __future__ import annotations

from .version import __version__


def load_design(path, overrides=None):
    """Read and validate a design TOML file (see :func:`cadgen.design.schema.load_design`)."""
    from .design.schema import load_design as _load
    return _load(path, overrides)


def analyze(design, at=(), samples=None, within=None):
    """Kinematic analysis of a design (see :func:`cadgen.analysis.design_analysis.analyze`)."""
    from .analysis.design_analysis import analyze as _analyze
    return _analyze(design, at=at, samples=samples, within=within)


def to_cadquery(design):
    """The design's parts as a ``cadquery.Assembly`` on the same OCP (see :mod:`cadgen.export.cq_bridge`)."""
    from .export.cq_bridge import to_cadquery as _to_cq
    return _to_cq(design)


__all__ = ["__version__", "load_design", "analyze", "to_cadquery"]

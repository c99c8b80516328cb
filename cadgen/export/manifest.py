"""``manifest.json`` of a build: design digest, library versions, tolerances, parts and the
SHA-256 and size of every file written.

Knows: which library versions describe a build. May import :mod:`cadgen.export.cache` and the
ground floor (:mod:`cadgen.version`).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..version import __version__
from .cache import file_sha256

__all__ = ["VERSIONED_PACKAGES", "build_manifest", "versions", "write_manifest"]

VERSIONED_PACKAGES = ("build123d", "cadquery", "cadquery-ocp", "numpy", "trimesh", "ezdxf", "shapely",
                      "svglib", "reportlab", "matplotlib")


def versions() -> dict:
    """cadgen's version and those of the CAD/mesh packages (None when not installed)."""
    from importlib.metadata import PackageNotFoundError, version
    out = {"cadgen": __version__}
    for pkg in VERSIONED_PACKAGES:
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def build_manifest(design, lay, folder: Path, files, formats, items, code: str) -> dict:
    """The manifest of a build whose files (relative names) lie in ``folder``."""
    chk = design.checks
    return {
        "name": design.name, "design_digest": design.digest, "source": design.source,
        "versions": versions(), "formats": list(formats),
        "tolerances": {"mesh_linear_mm": chk.mesh_linear, "mesh_angular_deg": chk.mesh_angular_deg,
                       "fits": lay.extra.get("fits")},
        "start_deg": math.degrees(lay.start), "code_hash": code,
        "parts": {it.name: {"hash": it.hash, "quantity": it.quantity} for it in items},
        "warnings": list(lay.warnings),
        "files": {rel: {"sha256": file_sha256(folder / rel), "bytes": (folder / rel).stat().st_size}
                  for rel in sorted(files)},
    }


def write_manifest(folder: Path, manifest: dict) -> None:
    with open(folder / "manifest.json", "w") as fh:
        json.dump(manifest, fh, indent=1)

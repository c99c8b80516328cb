"""The recorded properties of a design's built parts, read from the part cache without CAD.

Knows where a part's ``props.json`` lives (``<out>/.cache/parts/<spec hash>/``, keyed as
:mod:`cadgen.export.cache` keys it) and returns what exists: part name -> props, only for the
parts whose current spec has been built. Imports the layout (plain specs) and the cache's key;
no CAD library.
"""
from __future__ import annotations

import json
from pathlib import Path

from .cache import spec_hash


def cached_props(design, out: str | Path) -> dict[str, dict]:
    """{part name: props} of every part of ``design`` already built under ``out``."""
    from ..hardware.layout import layout
    root = Path(out) / ".cache" / "parts"
    if not root.is_dir():
        return {}
    found = {}
    for name, p in layout(design).parts.items():
        f = root / spec_hash(p.spec) / "props.json"
        try:
            found[name] = json.loads(f.read_text())
        except (OSError, ValueError):
            continue
    return found

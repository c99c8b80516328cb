"""Drawing sheets: ISO 2768-1 general tolerances, ISO 5455 scales, ISO 216 sheet sizes, and the
title block (pure numbers and text; no CAD).

Knows: the ISO 2768-1 table of permissible deviations for linear sizes (Table 1: classes f, m,
c, v over the ranges 0.5-3-6-30-120-400-1000-2000-4000 mm), the preferred drawing scales of
ISO 5455 (1:1, 2:1, 5:1, 10:1, 1:2, 1:5, 1:10, 1:20) and the A sheets of ISO 216 in landscape.
Imports the standard library only.
"""
from __future__ import annotations

import bisect

__all__ = ["ISO2768_RANGES", "SCALES", "SHEETS", "general_tolerance", "scale_text",
           "title_rows"]

#: ISO 2768-1 Table 1, linear sizes: upper bounds of the nominal ranges (mm) ...
ISO2768_RANGES = (3.0, 6.0, 30.0, 120.0, 400.0, 1000.0, 2000.0, 4000.0)
#: ... and the permissible deviations (+- mm) per class (None: not specified by the standard)
ISO2768_LINEAR = {
    "f": (0.05, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, None),
    "m": (0.1, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2, 2.0),
    "c": (0.2, 0.3, 0.5, 0.8, 1.2, 2.0, 3.0, 4.0),
    "v": (None, 0.5, 1.0, 1.5, 2.5, 4.0, 6.0, 8.0),
}

#: ISO 216 A sheets, landscape (width, height) mm, smallest first
SHEETS = (("A4", 297.0, 210.0), ("A3", 420.0, 297.0), ("A2", 594.0, 420.0),
          ("A1", 841.0, 594.0), ("A0", 1189.0, 841.0))
#: ISO 5455 preferred scales (paper : model), largest first
SCALES = (10.0, 5.0, 2.0, 1.0, 0.5, 0.2, 0.1, 0.05)


def general_tolerance(cls: str, size: float) -> float:
    """The ISO 2768-1 permissible deviation (+- mm) of a linear size (mm) in class ``cls``.

    Sizes below 0.5 mm have no general tolerance in the standard: they get the first range's
    value of class f (the tightest the standard gives), said in the docs."""
    row = ISO2768_LINEAR[cls]
    i = min(bisect.bisect_left(ISO2768_RANGES, size), len(ISO2768_RANGES) - 1)
    v = row[i]
    if v is None:   # class v below 3 mm, class f above 2000 mm: the next class that gives one
        v = ISO2768_LINEAR["m" if cls == "f" else "c"][i]
    return v


def scale_text(s: float) -> str:
    return f"{s:g}:1" if s >= 1 else f"1:{1 / s:g}"


def title_rows(*, part: str, design: str, material: str, stock: str, quantity: int,
               mass_g: float, scale: float, general: str, digest: str, sheet: str,
               version: str) -> list[tuple[str, str]]:
    """The title block's rows (label, value); no clock time, so drawings repeat."""
    return [("part", part), ("design", design), ("material", material), ("stock", stock),
            ("quantity", str(quantity)), ("mass", f"{mass_g:.2f} g"),
            ("scale", scale_text(scale)), ("general tolerance", f"ISO 2768-{general}"),
            ("units", "mm, third-angle projection"), ("sheet", sheet),
            ("design digest", digest[:16]), ("made by", f"cadgen {version}")]

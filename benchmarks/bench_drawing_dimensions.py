"""What build123d's own dimension objects would cost on the drawings, against the composed
dimension lines the drawings use (issue 11: "use build123d's drawing support ... dimension and
extension lines").

Every dimension the drawings of DESIGN place (captured from the real sheets: end points,
offset, label, scale) is built three ways and timed:

- ``drawings``: the drawings' path (`_View.dim`: build123d ``ExtensionLine`` with one reused
  ``Draft`` per scale, straight arrowheads and a blank build123d label; the label an SVG text);
- ``b3d full``: build123d ``ExtensionLine`` with one reused ``Draft`` (font 3 mm on paper,
  ``display_units=False``, the label as build123d glyph faces), plus ``ExportSVG`` of the result;
- ``b3d placeholder``: ``ExtensionLine`` with a placeholder label (a "." at 0.05 mm), the label
  left to an SVG text.

The composed path the drawings used before (edges and polygons, no build123d dimension object)
measured 1.4-1.5 ms per dimension (docs/shop-outputs.md).

Reads a built design's part cache (builds it first into a temporary folder).

    .venv/bin/python benchmarks/bench_drawing_dimensions.py [DESIGN ...]
"""
from __future__ import annotations

import io
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def capture(design_path: Path, out: Path):
    from cadgen.design.schema import load_design
    from cadgen.export import pipeline as P
    from cadgen.export.drawings import part_sheet, views
    d = load_design(design_path)
    t = time.perf_counter()
    res = P.build(d, out, cache=False)
    build_s = time.perf_counter() - t
    pc = P.PartCache(out / ".cache")
    rows = {r["item"]: r for r in P.bom_rows(d, res.items)["items"]}
    dims = []
    orig = views._View.dim

    def rec(self, p0, p1, off, label):
        dims.append((p0, p1, off, label, self.s))
        return orig(self, p0, p1, off, label)
    views._View.dim = rec
    try:
        for it in res.items:
            if not isinstance(it.spec, P.BOUGHT):
                part_sheet(it, pc.shape(it), d, rows[it.name], "bench")
    finally:
        views._View.dim = orig
    return d.name, dims, build_s, res.timings


def main(argv):
    from build123d import Draft, ExportSVG, ExtensionLine, Unit

    from cadgen.export.drawings.views import Sheet, _View
    names = argv or ["hoeken", "cardan"]
    for name in names:
        with tempfile.TemporaryDirectory() as tmp:
            dname, dims, build_s, tim = capture(ROOT / "designs" / f"{name}.toml", Path(tmp))
        drafts: dict = {}

        def draft(s, tiny=False):
            k = (s, tiny)
            if k not in drafts:
                f = 0.05 if tiny else 3.0
                drafts[k] = Draft(font_size=f / s, arrow_length=2.5 / s, line_width=0.18 / s,
                                  extension_gap=1.0 / s, pad_around_text=(0 if tiny else 1.0) / s,
                                  display_units=False, decimal_precision=2)
            return drafts[k]
        times = {"drawings": 0.0, "b3d full": 0.0, "b3d full + ExportSVG": 0.0, "b3d placeholder": 0.0}
        for p0, p1, off, label, s in dims:
            t = time.perf_counter()
            v = _View(s)
            v.dim(p0, p1, off, label)
            v.place(Sheet("bench", 1.0, 1.0, s), 0.0, 0.0)    # the ExtensionLine is made here
            times["drawings"] += time.perf_counter() - t
            t = time.perf_counter()
            e = ExtensionLine([p0, p1], off / s, draft(s), label=label)
            times["b3d full"] += time.perf_counter() - t
            exp = ExportSVG(unit=Unit.MM)
            exp.add_shape(e)
            exp.write(io.BytesIO())
            times["b3d full + ExportSVG"] += time.perf_counter() - t
            t = time.perf_counter()
            ExtensionLine([p0, p1], off / s, draft(s, True), label=".")
            times["b3d placeholder"] += time.perf_counter() - t
        n = len(dims)
        print(f"{dname}: {n} dimensions; cold build {build_s:.1f} s, of it drawings "
              f"{tim['drawings']:.1f} s")
        for k, v in times.items():
            extra = v - times["drawings"]
            share = (tim["drawings"] + extra) / (build_s + extra)
            print(f"  {k:22s} {v:6.2f} s  ({1000 * v / n:6.1f} ms per dimension; drawings would "
                  f"be {100 * share:4.1f} % of the build)")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Drawings of the made parts: one sheet per BOM item (``drawings/<item>.svg`` and ``.pdf``)
and one combined ``drawings/drawings.pdf``.

Views, sections, dimensions, hole tables and title block (:mod:`.views`, :mod:`.canvas`,
:mod:`.holes`, :mod:`.features`, :mod:`.sheet`), laid out by :mod:`.placement`,
are composed with build123d's drawing support (``project_to_viewport``, ``intersect`` / ``split``
for sections, ``ExtensionLine`` with a ``Draft``) and written by its ``ExportSVG``; :mod:`.pdf`
turns the SVGs into PDF with svglib and ReportLab. May import the export stage's cutting
module, the specs, the fit and element tables and the ground floor; build123d, svglib and
reportlab lazily.
"""
from .pdf import svg_drawing, write_pdf
from .holes import hole_text
from .placement import layout, scale_order
from .sheet import general_tolerance
from .views import part_sheet, sheet_svg

__all__ = ["general_tolerance", "hole_text", "layout", "part_sheet", "scale_order", "sheet_svg",
           "svg_drawing", "write_pdf"]

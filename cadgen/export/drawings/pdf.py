"""SVG drawings to PDF: svglib reads the SVG into a ReportLab drawing, ReportLab writes the PDF
(both install from wheels, no system library). ``invariant`` output: ReportLab's fixed
creation date and document id, so the PDF bytes repeat.

Knows: one PDF page per SVG sheet, and the combined PDF. Imports svglib and reportlab lazily.
"""
from __future__ import annotations

import io
from pathlib import Path

from ...fileio import atomic_write

__all__ = ["write_pdf"]


def write_pdf(path: Path, svg_texts: list[str], title: str) -> None:
    """One PDF with a page per SVG sheet (each page the size of its sheet)."""
    from reportlab.graphics import renderPDF
    from reportlab.pdfgen import canvas
    from svglib.svglib import svg2rlg
    buf = io.BytesIO()
    c = canvas.Canvas(buf, invariant=1, pageCompression=1)
    c.setTitle(title)
    c.setCreator("cadgen")
    c.setProducer("cadgen (svglib + reportlab)")
    for text in svg_texts:
        drawing = svg2rlg(io.BytesIO(text.encode("utf-8")))
        c.setPageSize((drawing.width, drawing.height))
        renderPDF.draw(drawing, c, 0, 0)
        c.showPage()
    c.save()
    atomic_write(path, buf.getvalue())

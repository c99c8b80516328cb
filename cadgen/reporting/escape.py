"""Text from a design made safe for the page: HTML content and attributes, JSON in a script.

Knows nothing of designs or reports; imports only the standard library.
"""
from __future__ import annotations

import html
import json


def esc(s) -> str:
    """Text for HTML content or a quoted attribute."""
    return html.escape("" if s is None else str(s), quote=True)


def json_for_script(obj) -> str:
    """JSON safe inside ``<script type="application/json">``: no ``</``, ``<!--``, ``]]>``.

    ``<``, ``>`` and ``&`` become \\u escapes (still the same JSON value), and so do U+2028/9.
    """
    s = json.dumps(obj, separators=(",", ":"), allow_nan=False)
    return (s.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
            .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029"))

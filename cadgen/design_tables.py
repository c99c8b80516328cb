"""Optional design tables beyond [linkage] and [motion]: [hardware], [gears], [checks].

Each table maps key -> (check, default); registered into cadgen.design.EXTRA_TABLES at import.
Cross-table rules go into cadgen.design.VALIDATORS. Keep this module pure (no CAD imports).
"""
from __future__ import annotations

TABLES: dict = {}
VALIDATORS: list = []

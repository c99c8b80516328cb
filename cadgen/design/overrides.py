"""Command-line overrides of design data: ``--set table.key=VALUE``.

Knows: how a dotted key and a TOML value text rewrite the raw (unvalidated) design data.
Imports the ground floor only (:mod:`cadgen.errors`); validation is :mod:`cadgen.design.schema`'s.
"""
from __future__ import annotations

import copy
import tomllib
from typing import Any

from ..errors import DesignError


def parse_value(text: str) -> Any:
    """A --set value: a TOML value (21, 2.5, "open", [1, 2], true), else the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict, overrides: dict[str, Any] | None) -> dict:
    """Apply {"linkage.crank": 21, ...} to the raw data (a deep copy is returned)."""
    data = copy.deepcopy(data)   # not a JSON round trip: TOML dates and times are no JSON
    for dotted, value in (overrides or {}).items():
        parts = dotted.split(".")
        if not all(parts):
            raise DesignError(dotted, "is not a valid key (use table.key, e.g. linkage.crank)")
        node = data
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise DesignError(dotted, f"{p} is not a table")
            node = nxt
        node[parts[-1]] = parse_value(value) if isinstance(value, str) else value
    return data


def parse_set_args(items: list[str] | None) -> dict[str, Any]:
    """['linkage.crank=21', ...] -> {'linkage.crank': 21, ...}."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise DesignError("--set", f"must be KEY=VALUE (e.g. linkage.crank=21), got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = parse_value(v.strip())
    return out

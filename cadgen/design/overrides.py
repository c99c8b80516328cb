"""Command-line overrides of design data: ``--set table.key=VALUE``.

Knows: how a dotted key and a TOML value text rewrite the raw (unvalidated) design data.
Imports the ground floor only (:mod:`cadgen.errors`, :mod:`cadgen.limits`); validation is :mod:`cadgen.design.schema`'s.
"""
from __future__ import annotations

import copy
import tomllib
from typing import Any

from ..errors import DesignError
from ..limits import MAX_NESTING


def parse_value(text: str, key: str = "--set") -> Any:
    """A --set value: a TOML value (21, 2.5, "open", [1, 2], true), else the plain string.
    A value nested deeper than :data:`cadgen.limits.MAX_NESTING` is a DesignError naming ``key``."""
    try:
        v = tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text
    except ValueError as exc:     # an integer of more than sys.get_int_max_str_digits() digits
        raise DesignError(key, f"the value cannot be read (an integer of more than "
                               f"{_max_digits()} digits?): {text[:40]}...") from None
    except RecursionError:
        v = None
    if v is None or _depth_over(v):
        raise DesignError(key, f"the value is nested too deeply (more than {MAX_NESTING} levels)")
    return v


def _max_digits() -> int:
    import sys
    return sys.get_int_max_str_digits()


def _depth_over(v) -> bool:
    todo = [(v, 0)]
    while todo:
        node, d = todo.pop()
        if d > MAX_NESTING:
            return True
        if isinstance(node, dict):
            todo += [(x, d + 1) for x in node.values()]
        elif isinstance(node, list):
            todo += [(x, d + 1) for x in node]
    return False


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
        node[parts[-1]] = parse_value(value, dotted) if isinstance(value, str) else value
    return data


def parse_set_args(items: list[str] | None) -> dict[str, Any]:
    """['linkage.crank=21', ...] -> {'linkage.crank': 21, ...}."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise DesignError("--set", f"must be KEY=VALUE (e.g. linkage.crank=21), got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = parse_value(v.strip(), k.strip() or "--set")
    return out

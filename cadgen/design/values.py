"""The shared value checks of design and spec files: each ``check(key, value)`` returns the
value in its type or raises :class:`cadgen.errors.DesignError` naming ``key``.

Knows: numbers, integers and their ranges, strings, choices, pairs, booleans, and how a table
of ``key -> (check, default)`` is read (:func:`read_table`). Imports only the ground floor
(:mod:`cadgen.errors`, :mod:`cadgen.limits`).
"""
from __future__ import annotations

import difflib
import math
from typing import Any, Callable, Iterable

from ..errors import DesignError
from ..limits import MAX_MAGNITUDE, MAX_POSES

#: the default of a key that must be given
REQUIRED = object()


def fmt(v: Any) -> str:
    """A value as the error messages quote it (3.0 -> '3')."""
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return repr(v) if isinstance(v, str) else str(v)


def _magnitude(key: str, v: int | float) -> None:
    """A number beyond :data:`cadgen.limits.MAX_MAGNITUDE` (a huge TOML integer cannot even
    become a float) is refused naming the key."""
    if abs(v) > MAX_MAGNITUDE:
        shown = f"{v:.3g}" if isinstance(v, float) else (str(v) if len(str(v)) <= 30 else
                                                        f"an integer of {len(str(abs(v)))} digits")
        raise DesignError(key, f"must be at most {MAX_MAGNITUDE:g} in magnitude, got {shown}")


def number(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise DesignError(key, f"must be a number, got {v!r}")
    if isinstance(v, float) and not math.isfinite(v):
        raise DesignError(key, f"must be finite, got {v!r}")
    _magnitude(key, v)
    return float(v)


def positive(key: str, v: Any) -> float:
    x = number(key, v)
    if x <= 0:
        raise DesignError(key, f"must be > 0, got {fmt(v)}")
    return x


def nonneg(key: str, v: Any) -> float:
    x = number(key, v)
    if x < 0:
        raise DesignError(key, f"must be >= 0, got {fmt(v)}")
    return x


def integer(key: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise DesignError(key, f"must be an integer, got {v!r}")
    return v


def string(key: str, v: Any) -> str:
    if not isinstance(v, str):
        raise DesignError(key, f"must be a string, got {v!r}")
    return v


def boolean(key: str, v: Any) -> bool:
    if not isinstance(v, bool):
        raise DesignError(key, f"must be true or false, got {v!r}")
    return v


def one_of(*choices: str) -> Callable[[str, Any], str]:
    def check(key: str, v: Any) -> str:
        if v not in choices:
            raise DesignError(key, f"must be one of {', '.join(repr(c) for c in choices)}, got {v!r}")
        return v
    return check


def pair(key: str, v: Any) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        n = len(v) if isinstance(v, list) else None
        got = f"{n} values" if n is not None else repr(v)
        raise DesignError(key, f"must be a list of 2 numbers [x, y], got {got}")
    return (number(f"{key}[0]", v[0]), number(f"{key}[1]", v[1]))


def int_range(lo: int, hi: int | None = None) -> Callable[[str, Any], int]:
    """An integer check: lo <= n (<= hi)."""
    def check(key: str, v: Any) -> int:
        n = integer(key, v)
        if hi is None:
            _magnitude(key, n)
        if n < lo or (hi is not None and n > hi):
            raise DesignError(key, f"must be >= {lo}, got {n}" if hi is None
                              else f"must be in {lo}..{hi}, got {n}")
        return n
    return check


count = int_range(0)
pos_int = int_range(1)
poses_count = int_range(1, MAX_POSES)


def unknown_key(key: str, known: Iterable[str]) -> str:
    """The message for an unknown key: "unknown key" and, when a known key is close to its last
    part (difflib's ratio >= 0.6), "; did you mean 'crank'?" (up to three, closest first)."""
    known = sorted({str(k) for k in known})
    last = key.rsplit(".", 1)[-1]
    close = difflib.get_close_matches(last, known, n=3, cutoff=0.6)
    if not close:     # a differently cased key is still a near miss
        close = [k for k in known if k.lower() == last.lower()]
    if not close:
        return "unknown key"
    return "unknown key; did you mean " + " or ".join(repr(c) for c in close) + "?"


def read_table(data: dict, name: str, keys: dict, *, allowed_extra: set[str] = frozenset()) -> dict:
    """The checked values of table ``name`` of ``data`` for ``keys`` (key -> (check, default)):
    unknown keys and missing required keys are errors; an absent key takes its default."""
    raw = data.get(name, {})
    if not isinstance(raw, dict):
        raise DesignError(name, f"must be a table, got {raw!r}")
    for k in raw:
        if k not in keys and k not in allowed_extra:
            raise DesignError(f"{name}.{k}", unknown_key(k, set(keys) | set(allowed_extra)))
    out = {}
    for k, (check, default) in keys.items():
        if k in raw:
            out[k] = check(f"{name}.{k}", raw[k])
        elif default is REQUIRED:
            raise DesignError(f"{name}.{k}", "is required")
        else:
            out[k] = default
    return out

"""The sweep input: swept keys (``--vary``), the plan of variants, the steps, variant keys.

Knows the design's schema (which keys exist, which are numeric, integer or pairs) and how a
variant's values become design overrides; runs nothing. A variant is identified by
:func:`variant_key`, the hash of the base design's digest and the variant's override set, so a
sweep run again (or extended, or sampled another way that hits the same points) redoes nothing.

Imports: cadgen.design (schema, tables), the ground floor (errors, limits), numpy; scipy's
``qmc`` when a Latin hypercube is asked for.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..design import schema as D
from ..design import values as V
from ..errors import DesignError
from ..limits import MAX_VARIANTS

__all__ = ["Vary", "STEPS", "parse_vary", "parse_steps", "schema_of", "resolve_vary",
           "make_plan", "variant_overrides", "base_digest", "variant_key"]

STEPS = ("analyze", "build", "check")
_VARY = re.compile(r"^\s*(?P<key>[^=\s]+)\s*=\s*(?P<range>.+?)\s*$")
_ELEM = re.compile(r"^(?P<base>[A-Za-z0-9_.]+)\[(?P<i>\d+)\]$")
# the design's value checks (cadgen.design.values, shared by the schema and the tables) by the
# kind of value they take; any other check is not sweepable
_FLOAT_CHECKS = (V.positive, V.nonneg, V.number)
_INT_CHECKS = (V.integer, V.count, V.pos_int, V.poses_count)
_PAIR_CHECKS = (V.pair,)


@dataclass(frozen=True, kw_only=True)
class Vary:
    """One swept key: ``key`` as given (``linkage.crank`` or ``linkage.tracer[0]``), the design
    key it sets (``base``) and the element (``index``, for a pair), range and count."""

    key: str
    base: str
    index: int | None
    lo: float
    hi: float
    n: int | None
    integer: bool = False

    def grid(self) -> list:
        vals = np.linspace(self.lo, self.hi, self.n).tolist() if self.n > 1 else [self.lo]
        return self.cast(vals)

    def cast(self, vals) -> list:
        if not self.integer:
            return [float(v) for v in vals]
        return list(dict.fromkeys(int(round(v)) for v in vals))   # unique, in order


def parse_vary(text: str) -> Vary:
    """``KEY=LO:HI:N`` (N values from LO to HI inclusive; N may be left out for --sample lhs).
    Raises DesignError naming the key."""
    m = _VARY.match(text or "")
    if not m:
        raise DesignError("--vary", f"must be KEY=LO:HI:N (e.g. linkage.crank=18:22:5), got {text!r}")
    key, rng = m.group("key"), m.group("range")
    where = f"--vary {key}"
    parts = [p.strip() for p in rng.split(":")]
    if len(parts) not in (2, 3):
        raise DesignError(where, f"the range must be LO:HI:N (e.g. 18:22:5), got {rng!r}")
    lo, hi = (_number(where, name, p) for name, p in (("LO", parts[0]), ("HI", parts[1])))
    n = None
    if len(parts) == 3:
        try:
            n = int(parts[2])
        except ValueError:
            raise DesignError(where, f"N must be a whole number >= 1, got {parts[2]!r}") from None
        if n < 1:
            raise DesignError(where, f"N must be >= 1, got {n}")
    if lo > hi:
        raise DesignError(where, f"LO must be <= HI, got {lo:g} > {hi:g}")
    em = _ELEM.match(key)
    base, index = (em.group("base"), int(em.group("i"))) if em else (key, None)
    return Vary(key=key, base=base, index=index, lo=lo, hi=hi, n=n)


def _number(where: str, name: str, s: str) -> float:
    try:
        x = float(s)
    except ValueError:
        raise DesignError(where, f"{name} must be a number, got {s!r}") from None
    if not math.isfinite(x):
        raise DesignError(where, f"{name} must be finite, got {s!r}")
    return x


def parse_steps(steps) -> tuple[str, ...]:
    """The steps (a comma-separated string or a list) as a tuple in :data:`STEPS` order."""
    if isinstance(steps, str):
        steps = [s.strip() for s in steps.split(",")]
    steps = [s for s in steps if s]
    if not steps:
        raise DesignError("--steps", f"give a comma-separated list of {', '.join(STEPS)}")
    for s in steps:
        if s not in STEPS:
            raise DesignError("--steps", f"unknown step {s!r} (use a comma-separated list of "
                                         f"{', '.join(STEPS)})")
    return tuple(s for s in STEPS if s in steps)


def _check_kind(check) -> str:
    """'float', 'int', 'pair' or 'other' for a schema check function."""
    if check in _FLOAT_CHECKS:
        return "float"
    if check in _INT_CHECKS:
        return "int"
    if check in _PAIR_CHECKS:
        return "pair"
    return "other"


def schema_of(raw: dict, dotted: str):
    """(check, default) of a design key for the design data ``raw`` (the kind of linkage
    decides which linkage keys exist); None if the key is unknown."""
    parts = dotted.split(".")
    if len(parts) != 2 or not all(parts):
        return None
    section, key = parts
    if section == "linkage":
        kind = (raw.get("linkage") or {}).get("kind") if isinstance(raw.get("linkage"), dict) else None
        keys = dict(D.LINKAGE_COMMON, **(D.CARDAN_KEYS if kind == "cardan" else D.FOURBAR_KEYS))
    elif section == "motion":
        keys = D.MOTION_KEYS
    elif section in D.EXTRA_TABLES:
        keys = D.EXTRA_TABLES[section]
    else:
        return None
    return keys.get(key)


def _did_you_mean(raw: dict, dotted: str) -> str:
    """"; did you mean 'linkage.crank'?" for a near miss of a design key (difflib), else ""."""
    kind = (raw.get("linkage") or {}).get("kind") if isinstance(raw.get("linkage"), dict) else None
    known = [f"linkage.{k}" for k in dict(D.LINKAGE_COMMON, **(D.CARDAN_KEYS if kind == "cardan"
                                                              else D.FOURBAR_KEYS))]
    known += [f"motion.{k}" for k in D.MOTION_KEYS]
    known += [f"{t}.{k}" for t, keys in D.EXTRA_TABLES.items() for k in keys]
    msg = V.unknown_key(dotted.replace(".", "/"), [k.replace(".", "/") for k in known])
    return msg[len("unknown key"):].replace("/", ".")


def resolve_vary(varies: list[Vary], raw: dict) -> list[Vary]:
    """Check every swept key against the design's schema (known, numeric, an element of a pair
    given as ``key[0]`` / ``key[1]``); integer keys get integer values. DesignError names the key."""
    seen = set()
    out = []
    for v in varies:
        where = f"--vary {v.key}"
        if v.key in seen:
            raise DesignError(where, "is given twice")
        seen.add(v.key)
        sch = schema_of(raw, v.base)
        if sch is None:
            hint = _did_you_mean(raw, v.base)
            raise DesignError(where, "unknown key" + hint + " (use table.key of the design, e.g. linkage.crank; "
                                     "see `cadgen analyze` and docs/hardware.md)")
        kind = _check_kind(sch[0])
        if kind == "pair":
            if v.index is None:
                raise DesignError(where, f"is a pair [x, y]: vary one element, e.g. {v.base}[0]")
            if v.index not in (0, 1):
                raise DesignError(where, f"a pair has elements [0] and [1], got [{v.index}]")
        elif v.index is not None:
            raise DesignError(where, f"{v.base} is not a pair: drop [{v.index}]")
        elif kind == "other":
            cur = _current(raw, v.base, sch[1])
            raise DesignError(where, "is not a numeric key" + (f" (it is {cur!r})" if cur is not None else ""))
        integer = kind == "int"
        if (v.base, v.index) in {(o.base, o.index) for o in out}:
            raise DesignError(where, "is given twice")
        out.append(Vary(key=v.key, base=v.base, index=v.index, lo=v.lo, hi=v.hi, n=v.n,
                        integer=integer))
    return out


def _current(raw: dict, dotted: str, default):
    section, key = dotted.split(".")
    tab = raw.get(section)
    if isinstance(tab, dict) and key in tab:
        return tab[key]
    return None if default is D.REQUIRED else default


def make_plan(varies: list[Vary], sample: str = "grid", samples: int | None = None,
              seed: int = 0) -> list[dict]:
    """The variants to run: a list of {key: value} (keys as given to --vary), in a fixed order.

    grid: the full factorial of every key's N values (last key fastest). lhs: a Latin hypercube
    of ``samples`` points over [LO, HI] per key (scipy.stats.qmc, seeded: the same seed gives the
    same plan). Integer keys are rounded (grid values made unique).
    """
    if not varies:
        raise DesignError("--vary", "give at least one KEY=LO:HI:N")
    if sample == "grid":
        for v in varies:
            if v.n is None:
                raise DesignError(f"--vary {v.key}", "--sample grid needs N (KEY=LO:HI:N)")
        axes = [v.grid() for v in varies]
        total = math.prod(len(a) for a in axes)
        if total > MAX_VARIANTS:
            raise DesignError("--vary", f"the grid has {total} variants (more than {MAX_VARIANTS}); "
                                        f"use fewer values or --sample lhs")
        return [dict(zip((v.key for v in varies), combo)) for combo in itertools.product(*axes)]
    if sample == "lhs":
        if samples is None or samples < 1:
            raise DesignError("--variants", f"--sample lhs needs --variants M >= 1, got {samples}")
        if samples > MAX_VARIANTS:
            raise DesignError("--variants", f"must be <= {MAX_VARIANTS}, got {samples}")
        from scipy.stats import qmc   # only for lhs
        u = qmc.LatinHypercube(d=len(varies), rng=np.random.default_rng(seed)).random(samples)
        plan = []
        for row in u:
            plan.append({v.key: (v.cast([v.lo + x * (v.hi - v.lo)])[0]) for v, x in zip(varies, row)})
        return plan
    raise DesignError("--sample", f"must be 'grid' or 'lhs', got {sample!r}")


def variant_overrides(values: dict, varies: list[Vary], raw: dict) -> dict:
    """{design key: value} for apply_overrides (a pair element rewrites the whole pair)."""
    ov: dict[str, Any] = {}
    by_key = {v.key: v for v in varies}
    for k, x in values.items():
        v = by_key[k]
        if v.index is None:
            ov[v.base] = x
            continue
        if v.base not in ov:
            cur = _current(raw, v.base, None)
            if cur is None:
                sch = schema_of(raw, v.base)
                cur = None if sch is None or sch[1] is D.REQUIRED else sch[1]
            ov[v.base] = list(cur) if isinstance(cur, (list, tuple)) and len(cur) == 2 else [0.0, 0.0]
        ov[v.base][v.index] = x
    return ov


def base_digest(raw: dict) -> str:
    """SHA-256 of the base design data (--set overrides applied), as :attr:`Design.digest`.

    A value JSON cannot hold (a TOML date) is hashed as its text: such a design fails its own
    validation in every variant, which the table records; it must not stop the sweep here."""
    blob = json.dumps(raw, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def variant_key(digest: str, overrides: dict) -> str:
    """16 hex digits naming a variant: the base design digest and the override set."""
    blob = json.dumps({"design": digest, "overrides": overrides}, sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]

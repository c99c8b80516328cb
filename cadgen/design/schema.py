"""TOML design files (schema 1) -> frozen dataclasses. Every error names its key.

Lengths in mm and angles in degrees in the file; the dataclasses keep the file's units (mm,
deg) and offer radians through properties. See README "Design files" for every key.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable

from ..errors import DesignError
from ..limits import MAX_SAMPLES

SCHEMA = 1
SLUG = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")


# ----------------------------------------------------------------------------- value checks
def _num(key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise DesignError(key, f"must be a number, got {v!r}")
    if not math.isfinite(v):
        raise DesignError(key, f"must be finite, got {v!r}")
    return float(v)


def positive(key: str, v: Any) -> float:
    x = _num(key, v)
    if x <= 0:
        raise DesignError(key, f"must be > 0, got {_fmt(v)}")
    return x


def nonneg(key: str, v: Any) -> float:
    x = _num(key, v)
    if x < 0:
        raise DesignError(key, f"must be >= 0, got {_fmt(v)}")
    return x


def number(key: str, v: Any) -> float:
    return _num(key, v)


def integer(key: str, v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise DesignError(key, f"must be an integer, got {v!r}")
    return v


def string(key: str, v: Any) -> str:
    if not isinstance(v, str):
        raise DesignError(key, f"must be a string, got {v!r}")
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
    return (_num(f"{key}[0]", v[0]), _num(f"{key}[1]", v[1]))


def _fmt(v: Any) -> str:
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return repr(v) if isinstance(v, str) else str(v)


# ----------------------------------------------------------------------------- the schema
# section -> key -> (check, default); a default of REQUIRED means the key must be given.
REQUIRED = object()

LINKAGE_COMMON = {"kind": (one_of("fourbar", "cardan"), REQUIRED)}
FOURBAR_KEYS = {
    "ground": (positive, REQUIRED),
    "crank": (positive, REQUIRED),
    "coupler": (positive, REQUIRED),
    "walker": (positive, REQUIRED),
    "branch": (one_of("open", "crossed"), REQUIRED),
    "tracer": (pair, REQUIRED),
}
CARDAN_KEYS = {
    "ring_teeth": (integer, REQUIRED),
    "module": (positive, REQUIRED),
    "tracer": (pair, REQUIRED),
}
MOTION_KEYS = {
    "start_deg": (number, REQUIRED),
    "end_deg": (number, REQUIRED),
    "samples": (integer, 361),
}
TOP_KEYS = {"schema", "name", "description", "linkage", "motion"}

#: further tables, registered by the modules that own them (hardware, gears, checks):
#: name -> {key: (check, default)}; each is optional in the file.
EXTRA_TABLES: dict[str, dict[str, tuple[Callable, Any]]] = {}


# ----------------------------------------------------------------------------- dataclasses
@dataclass(frozen=True, kw_only=True)
class FourBarSpec:
    kind: str
    ground: float
    crank: float
    coupler: float
    walker: float
    branch: str
    tracer: tuple[float, float]

    def mechanism(self):
        from ..kinematics import FourBar
        return FourBar(ground=self.ground, crank=self.crank, coupler=self.coupler,
                       walker=self.walker, branch=self.branch, tracer=self.tracer)


@dataclass(frozen=True, kw_only=True)
class CardanSpec:
    kind: str
    ring_teeth: int
    module: float
    tracer: tuple[float, float]

    @property
    def planet_teeth(self) -> int:
        return self.ring_teeth // 2

    @property
    def ring_radius(self) -> float:
        return self.module * self.ring_teeth / 2.0

    @property
    def planet_radius(self) -> float:
        return self.ring_radius / 2.0

    def mechanism(self):
        from ..kinematics import CardanPair
        return CardanPair(ring_radius=self.ring_radius, tracer=self.tracer)


@dataclass(frozen=True, kw_only=True)
class Motion:
    start_deg: float
    end_deg: float
    samples: int

    @property
    def start(self) -> float:
        return math.radians(self.start_deg)

    @property
    def end(self) -> float:
        return math.radians(self.end_deg)

    @property
    def full_turn(self) -> bool:
        return math.isclose(self.end_deg - self.start_deg, 360.0, abs_tol=1e-9)


@dataclass(frozen=True, kw_only=True)
class Design:
    schema: int
    name: str
    description: str
    linkage: FourBarSpec | CardanSpec
    motion: Motion
    tables: dict = field(default_factory=dict)   # validated extra tables (hardware, gears, ...)
    source: str | None = None
    data: dict = field(default_factory=dict, repr=False)   # the merged raw TOML data

    @property
    def kind(self) -> str:
        return self.linkage.kind

    @property
    def digest(self) -> str:
        """SHA-256 of the canonical JSON of the design's data (overrides included)."""
        blob = json.dumps(self.data, sort_keys=True, separators=(",", ":")).encode()
        return hashlib.sha256(blob).hexdigest()

    def mechanism(self):
        return self.linkage.mechanism()

    def table(self, name: str) -> dict:
        return self.tables.get(name, {})


# ----------------------------------------------------------------------------- loading
def parse_value(text: str) -> Any:
    """A --set value: a TOML value (21, 2.5, "open", [1, 2], true), else the plain string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict, overrides: dict[str, Any] | None) -> dict:
    """Apply {"linkage.crank": 21, ...} to the raw data (a deep copy is returned)."""
    data = json.loads(json.dumps(data))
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


def _table(data: dict, name: str, keys: dict, *, allowed_extra: set[str] = frozenset()) -> dict:
    raw = data.get(name, {})
    if not isinstance(raw, dict):
        raise DesignError(name, f"must be a table, got {raw!r}")
    for k in raw:
        if k not in keys and k not in allowed_extra:
            raise DesignError(f"{name}.{k}", "unknown key")
    out = {}
    for k, (check, default) in keys.items():
        if k in raw:
            out[k] = check(f"{name}.{k}", raw[k])
        elif default is REQUIRED:
            raise DesignError(f"{name}.{k}", "is required")
        else:
            out[k] = default
    return out


def from_dict(data: dict, *, source: str | None = None) -> Design:
    """Validate raw design data (as parsed from TOML) into a :class:`Design`."""
    if not isinstance(data, dict):
        raise DesignError("", "a design must be a TOML table")
    for k in data:
        if k not in TOP_KEYS and k not in EXTRA_TABLES:
            raise DesignError(k, "unknown key")
    if "schema" not in data:
        raise DesignError("schema", "is required (schema = 1)")
    schema = integer("schema", data["schema"])
    if schema != SCHEMA:
        raise DesignError("schema", f"must be {SCHEMA}, got {schema}")
    if "name" not in data:
        raise DesignError("name", "is required")
    name = string("name", data["name"])
    if not SLUG.match(name):
        raise DesignError("name", f"must be a plain slug (letters, digits, - and _; it names the "
                                  f"folder out/<name>/), got {name!r}")
    description = string("description", data.get("description", ""))

    raw_l = data.get("linkage")
    if raw_l is None:
        raise DesignError("linkage", "is required")
    if not isinstance(raw_l, dict):
        raise DesignError("linkage", f"must be a table, got {raw_l!r}")
    if "kind" not in raw_l:
        raise DesignError("linkage.kind", "is required ('fourbar' or 'cardan')")
    kind = one_of("fourbar", "cardan")("linkage.kind", raw_l["kind"])
    keys = dict(LINKAGE_COMMON, **(FOURBAR_KEYS if kind == "fourbar" else CARDAN_KEYS))
    lk = _table(data, "linkage", keys)
    if kind == "cardan":
        z = lk["ring_teeth"]
        if z < 8:
            raise DesignError("linkage.ring_teeth", f"must be >= 8, got {z}")
        if z % 2:
            raise DesignError("linkage.ring_teeth", f"must be even (planet teeth = ring_teeth / 2), got {z}")
        linkage: FourBarSpec | CardanSpec = CardanSpec(**lk)
    else:
        linkage = FourBarSpec(**lk)

    if "motion" not in data:
        raise DesignError("motion", "is required (start_deg, end_deg)")
    mo = _table(data, "motion", MOTION_KEYS)
    if mo["end_deg"] <= mo["start_deg"]:
        raise DesignError("motion.end_deg", f"must be > motion.start_deg ({_fmt(mo['start_deg'])}), "
                                            f"got {_fmt(mo['end_deg'])}")
    if mo["end_deg"] - mo["start_deg"] > 360.0 + 1e-9:
        raise DesignError("motion.end_deg", f"the interval spans more than 360 deg "
                                            f"({_fmt(mo['start_deg'])}..{_fmt(mo['end_deg'])})")
    if not (2 <= mo["samples"] <= MAX_SAMPLES):
        raise DesignError("motion.samples", f"must be in 2..{MAX_SAMPLES}, got {mo['samples']}")
    motion = Motion(**mo)

    tables = {}
    for tname, tkeys in EXTRA_TABLES.items():
        tables[tname] = _table(data, tname, tkeys)

    design = Design(schema=schema, name=name, description=description, linkage=linkage,
                    motion=motion, tables=tables, source=source, data=data)
    _check_motion(design)
    for hook in VALIDATORS:
        hook(design)
    return design


#: cross-table validators registered by other modules: f(design) raises DesignError
VALIDATORS: list[Callable[[Design], None]] = []


def _check_motion(design: Design) -> None:
    if design.kind != "fourbar":
        return
    try:
        fb = design.mechanism()
    except ValueError as exc:   # pragma: no cover - lengths were validated above
        raise DesignError("linkage", str(exc)) from None
    try:
        fb.check_interval(design.motion.start, design.motion.end)
    except ValueError as exc:
        raise DesignError("motion", f"{exc} (interval {_fmt(design.motion.start_deg)}.."
                                    f"{_fmt(design.motion.end_deg)} deg)") from None


def read_toml(path: str | Path, key: str = "design") -> dict:
    """Read a TOML file; every failure is a :class:`DesignError` naming ``key`` (the file's role)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise DesignError(key, f"no such file: {str(path)!r}") from None
    except IsADirectoryError:
        raise DesignError(key, f"is a directory, not a TOML file: {str(path)!r}") from None
    except OSError as exc:
        raise DesignError(key, f"cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise DesignError(key, f"{p.name}: not UTF-8 text") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(key, f"{p.name}: invalid TOML: {exc}") from None


def load_design(path: str | Path, overrides: dict[str, Any] | None = None) -> Design:
    """Read and validate a design file; ``overrides`` maps dotted keys to values (or TOML text)."""
    data = apply_overrides(read_toml(path, "design"), overrides)
    return from_dict(data, source=str(Path(path)))


def parse_set_args(items: list[str] | None) -> dict[str, Any]:
    """['linkage.crank=21', ...] -> {'linkage.crank': 21, ...}."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise DesignError("--set", f"must be KEY=VALUE (e.g. linkage.crank=21), got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = parse_value(v.strip())
    return out


def design_fields(obj) -> dict:
    return {f.name: getattr(obj, f.name) for f in fields(obj)}


def _register_tables() -> None:
    from . import tables as design_tables
    EXTRA_TABLES.update(design_tables.TABLES)
    VALIDATORS.extend(design_tables.VALIDATORS)


_register_tables()

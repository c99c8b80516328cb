"""TOML design files (schema 1) -> frozen dataclasses. Every error names its key.

Lengths in mm and angles in degrees in the file; the dataclasses keep the file's units (mm,
deg) and offer radians through properties. See README "Design files" for every key.

Knows: the top-level keys, [linkage] and [motion], and how a design is assembled from them and
the optional tables of :mod:`cadgen.design.tables`. Imports :mod:`cadgen.design.values`,
:mod:`cadgen.design.tables`, :mod:`cadgen.design.overrides`, the kinematics (a spec's
mechanism) and the ground floor; nothing in cadgen.design imports this module.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import DesignError
from ..kinematics import CardanPair, FourBar
from ..limits import MAX_INPUT_BYTES, MAX_NESTING, MAX_RING_TEETH, MAX_SAMPLES, MIN_INTERVAL_DEG
from .overrides import apply_overrides
from .rules import check_tables
from .tables import TABLE_KEYS, Checks, Gears, Hardware, Load
from .values import (REQUIRED, fmt, integer, number, one_of, pair, positive, read_table, string,
                     unknown_key)

SCHEMA = 1
#: \A and \Z: "$" would also match before a trailing newline ("hoeken\n" is no slug)
SLUG = re.compile(r"\A[A-Za-z0-9][A-Za-z0-9_-]{0,63}\Z")


# ----------------------------------------------------------------------------- the schema
# section -> key -> (check, default); a default of REQUIRED means the key must be given.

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

#: the optional tables (:mod:`cadgen.design.tables`): name -> {key: (check, default)}
EXTRA_TABLES = TABLE_KEYS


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
    hardware: Hardware = field(default_factory=Hardware)
    gears: Gears = field(default_factory=Gears)
    checks: Checks = field(default_factory=Checks)
    load: Load = field(default_factory=Load)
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


# ----------------------------------------------------------------------------- loading
def from_dict(data: dict, *, source: str | None = None) -> Design:
    """Validate raw design data (as parsed from TOML) into a :class:`Design`."""
    if not isinstance(data, dict):
        raise DesignError("", "a design must be a TOML table")
    for k in data:
        if k not in TOP_KEYS and k not in EXTRA_TABLES:
            raise DesignError(k, unknown_key(k, TOP_KEYS | set(EXTRA_TABLES)))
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
    lk = read_table(data, "linkage", keys)
    if kind == "cardan":
        z = lk["ring_teeth"]
        if not 8 <= z <= MAX_RING_TEETH:
            raise DesignError("linkage.ring_teeth", f"must be in 8..{MAX_RING_TEETH}, got {z}")
        if z % 2:
            raise DesignError("linkage.ring_teeth", f"must be even (planet teeth = ring_teeth / 2), got {z}")
        linkage: FourBarSpec | CardanSpec = CardanSpec(**lk)
    else:
        linkage = FourBarSpec(**lk)

    if "motion" not in data:
        raise DesignError("motion", "is required (start_deg, end_deg)")
    mo = read_table(data, "motion", MOTION_KEYS)
    if mo["end_deg"] <= mo["start_deg"]:
        raise DesignError("motion.end_deg", f"must be > motion.start_deg ({fmt(mo['start_deg'])}), "
                                            f"got {fmt(mo['end_deg'])}")
    if mo["end_deg"] - mo["start_deg"] < MIN_INTERVAL_DEG:
        raise DesignError("motion.end_deg", f"the interval {fmt(mo['start_deg'])}..{fmt(mo['end_deg'])} "
                                            f"deg is shorter than {MIN_INTERVAL_DEG:g} deg")
    if mo["end_deg"] - mo["start_deg"] > 360.0 + 1e-9:
        raise DesignError("motion.end_deg", f"the interval spans more than 360 deg "
                                            f"({fmt(mo['start_deg'])}..{fmt(mo['end_deg'])})")
    if not (2 <= mo["samples"] <= MAX_SAMPLES):
        raise DesignError("motion.samples", f"must be in 2..{MAX_SAMPLES}, got {mo['samples']}")
    motion = Motion(**mo)

    hw, gears, checks = (Hardware(**read_table(data, "hardware", TABLE_KEYS["hardware"])),
                         Gears(**read_table(data, "gears", TABLE_KEYS["gears"])),
                         Checks(**read_table(data, "checks", TABLE_KEYS["checks"])))
    load = Load(**read_table(data, "load", TABLE_KEYS["load"]))
    design = Design(schema=schema, name=name, description=description, linkage=linkage,
                    motion=motion, hardware=hw, gears=gears, checks=checks, load=load,
                    source=source, data=data)
    _check_motion(design)
    check_tables(kind, linkage, hw, gears, checks)
    return design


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
        raise DesignError("motion", f"{exc} (interval {fmt(design.motion.start_deg)}.."
                                    f"{fmt(design.motion.end_deg)} deg)") from None


def read_toml(path: str | Path, key: str = "design") -> dict:
    """Read a TOML file; every failure is a :class:`DesignError` naming ``key`` (the file's role)."""
    p = Path(path)
    try:
        with open(p, "rb") as fh:       # bounded: /dev/zero or a huge file is no design
            raw = fh.read(MAX_INPUT_BYTES + 1)
    except FileNotFoundError:
        raise DesignError(key, f"no such file: {str(path)!r}") from None
    except IsADirectoryError:
        raise DesignError(key, f"is a directory, not a TOML file: {str(path)!r}") from None
    except OSError as exc:
        raise DesignError(key, f"cannot read {str(path)!r}: {exc.strerror}") from None
    if len(raw) > MAX_INPUT_BYTES:
        raise DesignError(key, f"{p.name}: larger than {MAX_INPUT_BYTES // 2**20} MiB: not a "
                               f"{key} file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise DesignError(key, f"{p.name}: not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError(key, f"{p.name}: invalid TOML: {exc}") from None
    except ValueError as exc:     # an integer of more than sys.get_int_max_str_digits() digits
        import sys
        raise DesignError(key, f"{p.name}: cannot be read: a number has more than "
                               f"{sys.get_int_max_str_digits()} digits ({type(exc).__name__})") from None
    except RecursionError:
        raise DesignError(key, f"{p.name}: tables or arrays nested too deeply "
                               f"(more than {MAX_NESTING} levels)") from None
    check_nesting(data, key)
    return data


def check_nesting(data, key: str = "design") -> None:
    """A DesignError naming the first key path nested deeper than :data:`MAX_NESTING` (checked
    without recursion, so that the checks after it, which recurse, are safe)."""
    todo = [(data, "", 0)]
    while todo:
        node, where, depth = todo.pop()
        if depth > MAX_NESTING:
            raise DesignError(where or key, f"tables or arrays nested too deeply (more than "
                                            f"{MAX_NESTING} levels)")
        if isinstance(node, dict):
            todo += [(v, f"{where}.{k}" if where else str(k), depth + 1) for k, v in node.items()]
        elif isinstance(node, list):
            todo += [(v, f"{where}[{i}]", depth + 1) for i, v in enumerate(node)]


def load_design(path: str | Path, overrides: dict[str, Any] | None = None) -> Design:
    """Read and validate a design file; ``overrides`` maps dotted keys to values (or TOML text)."""
    data = apply_overrides(read_toml(path, "design"), overrides)
    return from_dict(data, source=str(Path(path)))

"""cadgen.design: a TOML design file -> a validated, frozen :class:`Design` (every error names its key).

Knows the design file's keys and rules: the value checks (:mod:`.values`), the optional
[hardware], [gears], [checks] and [load] tables as typed dataclasses (:mod:`.tables`) and their cross-table rules (:mod:`.rules`), the linkage and
motion specs and the loader (:mod:`.schema`), and ``--set`` overrides (:mod:`.overrides`). May
import the kinematics (a spec's mechanism), the standards (fits, gear pair) and the ground
floor; no CAD, and nothing above it.
"""
from .overrides import apply_overrides, parse_set_args, parse_value
from .schema import (CARDAN_KEYS, EXTRA_TABLES, FOURBAR_KEYS, LINKAGE_COMMON, MOTION_KEYS, SCHEMA,
                     SLUG, CardanSpec, Design, FourBarSpec, Motion, from_dict, load_design,
                     read_toml)
from .tables import (TABLE_KEYS, Checks, Gears, Hardware, Load, bore, fitted, gear_pair, shaft_bore)
from .values import (REQUIRED, boolean, count, integer, nonneg, number, one_of, pair, pos_int,
                     positive, read_table, string)

__all__ = ["apply_overrides", "parse_set_args", "parse_value", "CARDAN_KEYS", "EXTRA_TABLES",
           "FOURBAR_KEYS", "LINKAGE_COMMON", "MOTION_KEYS", "SCHEMA", "SLUG", "CardanSpec",
           "Design", "FourBarSpec", "Motion", "from_dict", "load_design", "read_toml",
           "TABLE_KEYS", "Checks", "Gears", "Hardware", "Load", "bore", "fitted", "gear_pair",
           "shaft_bore", "REQUIRED", "boolean", "count", "integer", "nonneg", "number", "one_of",
           "pair", "pos_int", "positive", "read_table", "string"]

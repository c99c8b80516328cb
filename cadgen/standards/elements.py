"""Machine-element tables: screws, nuts, washers, set screws, retaining rings, parallel keys.

The dimensions are the data tables bd_warehouse 0.4 ships (CSV files in its ``data`` folder),
read here without importing bd_warehouse (so this stage stays free of CAD): ISO 4762 socket
head cap screws, ISO 4032 hex nuts, ISO 7089 plain washers, ISO 4026-4029 socket set screws,
ISO 7379 shoulder screws, DIN 471 retaining rings and grooves, DIN 6885-1 parallel keys and
keyways, ISO 273 clearance holes, tap drills, and the nominal length series of each screw.
What bd_warehouse lacks is tabulated here by hand, with its source:

- DIN 6885-1 preferred key lengths per key width (DIN 6885-1:1968, table 1, length column l);
- the ISO 898-5 (property class 45H) test torque of hexagon socket set screws M3..M10, as the
  manufacturers' ISO 4029 data sheets list it (M3 0.9, M4 2.5, M5 5, M6 8.5, M8 20, M10 40 N m),
  the basis of the set screw's clamp force;
- the allowable flank pressure of a parallel key on its weakest member: a design value, not a
  standard (the usual static values of machine-element textbooks: steel hub 90 N/mm^2, cast
  iron or aluminium alloy hub 50 N/mm^2; 10 N/mm^2 for a printed polymer hub is our own
  conservative choice), see :func:`key_torque_capacity`;
- ISO 10511:2012 (prevailing torque type hexagon thin nuts with non-metallic insert), table 1:
  width across flats s, least width across corners e_min, greatest overall height h_max and
  least height of the metal (wrenching) part m_min, sizes M5..M12 (the threads of the ISO 7379
  shoulder screws of 6.5..16 mm shoulders), see :data:`LOCKNUT_ISO10511`; s, h_max and m_min
  cross-checked on 2026-12-23 against a published reproduction of DIN EN ISO 10511:2013
  (fasten.it's table, as an open CAD library carries it), e_min being ISO 4032's for those s;
- ISO 5753-1 table 1 (radial internal clearance of deep groove ball bearings, group N), bores
  up to 30 mm, see :data:`RADIAL_CLEARANCE_CN`; checked on 2026-12-23 against two bearing
  makers' reproductions of the table (the same figures).

Every lookup raises :class:`cadgen.errors.ParameterError` naming the parameter and listing the
nearest valid values. Imports the standard library and the ground floor only.
"""
from __future__ import annotations

import csv
import functools
import importlib.util
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError

__all__ = ["data_dir", "table", "thread_of", "screw_head", "nut", "washer", "set_screw",
           "ring_groove", "parallel_key", "key_lengths", "tap_drill", "clearance_hole",
           "screw_lengths", "standard_length", "shoulder_screw", "nearest", "Key", "RingGroove",
           "key_torque_capacity", "set_screw_torque_capacity", "SET_SCREW_TEST_TORQUE",
           "KEY_PRESSURE", "thread_major", "thread_minor", "Bearing", "ball_bearing",
           "RADIAL_CLEARANCE_CN",
           "LOCKNUT_ISO10511", "Locknut", "locknut", "ShoulderScrew", "shoulder_length"]


@functools.cache
def data_dir() -> Path:
    """The folder of bd_warehouse's data tables (found without importing bd_warehouse)."""
    spec = importlib.util.find_spec("bd_warehouse")
    if spec is None or not spec.submodule_search_locations:   # pragma: no cover
        raise RuntimeError("bd_warehouse is not installed (it is a runtime dependency)")
    return Path(list(spec.submodule_search_locations)[0]) / "data"


@functools.cache
def table(name: str) -> dict[str, dict[str, str]]:
    """{first column: {column: text}} of one bd_warehouse CSV (column names stripped)."""
    with open(data_dir() / name, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    head = [h.strip() for h in rows[0]]
    return {r[0].strip(): {h: c.strip() for h, c in zip(head, r)} for r in rows[1:] if r and r[0].strip()}


def _num(s: str) -> float | None:
    try:
        return float(s)
    except ValueError:
        return None


def nearest(value, valid) -> str:
    """The valid values nearest ``value`` (up to three, ascending), as text."""
    try:
        v = float(str(value).lstrip("M").split("-")[0])
        key = lambda x: abs(float(str(x).lstrip("M").split("-")[0]) - v)   # noqa: E731
        near = sorted(sorted(valid, key=key)[:3], key=lambda x: float(str(x).lstrip("M").split("-")[0]))
    except ValueError:
        near = list(valid)[:3]
    return ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in near)


def thread_of(size: str, param: str = "size") -> str:
    """The coarse-thread key of a metric size: "M4" -> "M4-0.7" (ISO 261 coarse pitch, as
    bd_warehouse's screw tables list it)."""
    coarse = {"M1.6": "0.35", "M2": "0.4", "M2.5": "0.45", "M3": "0.5", "M4": "0.7", "M5": "0.8",
              "M6": "1", "M8": "1.25", "M10": "1.5", "M12": "1.75", "M16": "2", "M20": "2.5"}
    s = str(size).strip()
    if s in coarse:
        return f"{s}-{coarse[s]}"
    raise ParameterError(param, f"{s!r} is not a metric coarse thread size (use one of "
                                f"{', '.join(coarse)}; nearest: {nearest(s, coarse) if s[:1] == 'M' else 'M3, M4, M5'})")


def _row(name: str, size: str, column: str, param: str, what: str) -> dict[str, str]:
    t = table(name)
    ok = [k for k, r in t.items() if _num(r.get(column, "")) is not None]
    if size not in ok:
        raise ParameterError(param, f"{size} has no {what} in bd_warehouse's table "
                                    f"(nearest: {nearest(size, ok)})")
    return t[size]


@dataclass(frozen=True)
class Head:
    """A screw head: diameter dk, height k (mm), ISO 4762 (bd_warehouse's data: dk is the
    largest, knurled, head diameter)."""

    dk: float
    k: float


def screw_head(size: str, param: str = "size") -> Head:
    """ISO 4762 head of a metric size ("M4")."""
    r = _row("socket_head_cap_parameters.csv", thread_of(size, param), "iso4762:dk", param,
             "ISO 4762 socket head cap screw")
    return Head(float(r["iso4762:dk"]), float(r["iso4762:k"]))


def nut(size: str, param: str = "size") -> tuple[float, float]:
    """ISO 4032 hex nut: (height m, width across flats s) in mm."""
    r = _row("hex_nut_parameters.csv", thread_of(size, param), "iso4032:m", param, "ISO 4032 hex nut")
    return float(r["iso4032:m"]), float(r["iso4032:s"])


def washer(size: str, param: str = "size") -> tuple[float, float, float]:
    """ISO 7089 plain washer: (inner d1, outer d2, thickness h) in mm."""
    r = _row("plain_washer_parameters.csv", str(size), "iso7089:d1", param, "ISO 7089 washer")
    return float(r["iso7089:d1"]), float(r["iso7089:d2"]), float(r["iso7089:h"])


def set_screw(size: str, param: str = "size") -> tuple[float, float]:
    """ISO 4026-4029 socket set screw: (socket size s, socket depth t) in mm."""
    r = _row("setscrew_parameters.csv", thread_of(size, param), "iso4026:s", param, "ISO 4026 set screw")
    return float(r["iso4026:s"]), float(r["iso4026:t"])


def tap_drill(size: str, param: str = "size") -> float:
    """Tap drill (mm) of a metric coarse thread: bd_warehouse's "Soft" column (ISO 2306 drill
    for soft material such as aluminium: M2.5 2.05, M3 2.5, M4 3.3)."""
    return float(_row("tap_hole_sizes.csv", thread_of(size, param), "Soft", param, "tap drill")["Soft"])


def clearance_hole(size: str, fit: str = "Normal", param: str = "size") -> float:
    """ISO 273 clearance hole (mm): "Close", "Normal" or "Loose" (bd_warehouse's table)."""
    return float(_row("clearance_hole_sizes.csv", str(size), fit, param, "ISO 273 clearance hole")[fit])


@functools.cache
def screw_lengths(screw_type: str) -> tuple[float, ...]:
    """The nominal length series (mm) bd_warehouse lists for a screw standard ("iso4762")."""
    t = table("nominal_screw_lengths.csv")
    return tuple(float(x) for x in t[screw_type]["Nominal_Sizes"].split(","))


def standard_length(screw_type: str, size: str, need: float, most: float, param: str) -> float:
    """The shortest nominal length of ``screw_type`` in [need, most] (mm) within the screw's
    own length range; ParameterError naming ``param`` and the nearest valid lengths."""
    lo = hi = None
    if screw_type == "iso4762":
        r = _row("socket_head_cap_parameters.csv", thread_of(size, param), "iso4762:short", param,
                 "ISO 4762 socket head cap screw")
        lo, hi = float(r["iso4762:short"]), float(r["iso4762:long"])
    elif screw_type == "iso4026":
        r = _row("setscrew_parameters.csv", thread_of(size, param), "iso4026:short", param, "set screw")
        lo, hi = float(r["iso4026:short"]), float(r["iso4026:long"])
    series = [x for x in screw_lengths(screw_type) if (lo is None or lo <= x <= hi)]
    fits_ = [x for x in series if need - 1e-9 <= x <= most + 1e-9]
    if not fits_:
        label = {"iso4762": "ISO 4762", "iso4026": "ISO 4026"}.get(screw_type, screw_type)
        raise ParameterError(param, f"no {label} {size} length between "
                                    f"{need:.3g} and {most:.3g} mm (standard lengths near it: "
                                    f"{nearest(need, series)} mm)")
    return fits_[0]


@dataclass(frozen=True)
class ShoulderScrew:
    """An ISO 7379 hexagon socket head shoulder screw (bd_warehouse's table): shoulder diameter
    ds (zone f9), head diameter dk and height k, thread length b, thread key ("M6-1"), the range
    of shoulder lengths and the greatest transition diameter under the head da (da1), mm."""

    ds: float
    dk: float
    k: float
    b: float
    thread: str
    short: float
    long: float
    da: float

    @property
    def size(self) -> str:
        """The metric size of the thread ("M6")."""
        return self.thread.split("-")[0]

    def designation(self, length: float) -> str:
        return f"ISO 7379 {self.ds:g}x{length:g} {self.size}"


def shoulder_screw(shoulder_d: float, param: str = "size") -> ShoulderScrew:
    """ISO 7379 shoulder screw of shoulder diameter ``shoulder_d`` (mm)."""
    t = table("shoulder_screw.csv")
    by_ds = {float(r["iso7379:ds"]): (k, r) for k, r in t.items()}
    if shoulder_d not in by_ds:
        raise ParameterError(param, f"{shoulder_d:g} mm is not an ISO 7379 shoulder diameter "
                                    f"(nearest: {nearest(shoulder_d, sorted(by_ds))} mm)")
    k, r = by_ds[shoulder_d]
    return ShoulderScrew(ds=shoulder_d, dk=float(r["iso7379:dk"]), k=float(r["iso7379:k"]),
                         b=float(r["iso7379:b"]), thread=k, short=float(r["iso7379:short"]),
                         long=float(r["iso7379:long"]), da=float(r["iso7379:da1"]))


def shoulder_length(screw: ShoulderScrew, need: float, param: str) -> float:
    """The shortest standard ISO 7379 shoulder length (bd_warehouse's series within the
    screw's range) of at least ``need`` mm; ParameterError naming ``param`` and the nearest."""
    series = [x for x in screw_lengths("iso7379") if screw.short <= x <= screw.long]
    ok = [x for x in series if x >= need - 1e-9]
    if not ok:
        raise ParameterError(param, f"no ISO 7379 {screw.ds:g} mm shoulder is {need:.4g} mm long or "
                                    f"longer (standard lengths near it: {nearest(need, series)} mm)")
    return ok[0]


#: ISO 10511:2012 table 1: size -> (s, e_min, h_max, m_min) in mm
LOCKNUT_ISO10511 = {"M5": (8.0, 8.79, 5.0, 2.45), "M6": (10.0, 11.05, 6.0, 2.9),
                    "M8": (13.0, 14.38, 6.76, 3.7), "M10": (16.0, 17.77, 8.56, 4.7),
                    "M12": (18.0, 20.03, 10.23, 5.7)}


@dataclass(frozen=True)
class Locknut:
    """An ISO 10511 nylon-insert thin locknut: width across flats s, least width across
    corners e_min, overall height h (greatest), metal part height m (least), in mm."""

    size: str
    s: float
    e: float
    h: float
    m: float

    @property
    def designation(self) -> str:
        return f"ISO 10511 {self.size}"


def locknut(size: str, param: str = "size") -> Locknut:
    """The ISO 10511 locknut of a metric size ("M6"), from :data:`LOCKNUT_ISO10511`."""
    if size not in LOCKNUT_ISO10511:
        raise ParameterError(param, f"{size} has no ISO 10511 locknut tabulated "
                                    f"(nearest: {nearest(size, LOCKNUT_ISO10511)})")
    s, e, h, m = LOCKNUT_ISO10511[size]
    return Locknut(size=size, s=s, e=e, h=h, m=m)


# ----------------------------------------------------------------------------- retaining rings
@dataclass(frozen=True)
class RingGroove:
    """A DIN 471 ring on a shaft of nominal ``d1`` and its groove (mm): ring thickness s,
    groove diameter d2 (tolerance d2_lo..0), groove width m, least land n beyond the groove,
    the clearance diameter d4 the fitted ring sweeps, the ring's free bore d3."""

    d1: float
    s: float
    d2: float
    d2_lo: float
    m: float
    n: float
    d4: float
    d3: float

    @property
    def designation(self) -> str:
        return f"DIN 471 {self.d1:g}x{self.s:g}"

    @property
    def groove_mean(self) -> float:
        """The groove diameter at the middle of its zone (d2 + d2_lo / 2)."""
        return self.d2 + self.d2_lo / 2

    @property
    def end_length(self) -> float:
        """Pin length beyond the face the ring bears on: groove width plus land (m + n)."""
        return self.m + self.n


def ring_groove(d1: float, param: str = "size") -> RingGroove:
    """DIN 471 external retaining ring and groove for shaft diameter ``d1`` (mm)."""
    t = table("din471.csv")
    key = f"{d1:g}"
    if key not in t:
        raise ParameterError(param, f"{d1:g} mm is not a DIN 471 shaft diameter "
                                    f"(nearest: {nearest(d1, t)} mm)")
    r = t[key]
    return RingGroove(d1=float(d1), s=float(r["s"]), d2=float(r["d2"]), d2_lo=float(r["d2_tol-"]),
                      m=float(r["m"]), n=float(r["n"]), d4=float(r["d4"]), d3=float(r["d3"]))


# ----------------------------------------------------------------------------- ball bearings
#: ISO 5753-1 table 1, radial internal clearance group N of deep groove ball bearings (mm):
#: bore over / up to and including -> (min, max)
RADIAL_CLEARANCE_CN = ((2.5, 6, 0.002, 0.013), (6, 10, 0.002, 0.013), (10, 18, 0.003, 0.018),
                       (18, 24, 0.005, 0.020), (24, 30, 0.005, 0.020))


@dataclass(frozen=True)
class Bearing:
    """A single-row deep groove ball bearing (bd_warehouse's table, ISO 15 boundary dimensions):
    bore d, outside D, width B (mm), dynamic load rating C (kN), inner ring shoulder d1,
    designation ("626"), bd_warehouse's size key ("M6-19-6")."""

    d: float
    D: float
    B: float
    C: float
    d1: float
    designation: str
    size: str

    @property
    def radial_clearance(self) -> tuple[float, float]:
        """(min, max) radial internal clearance, group N (ISO 5753-1)."""
        for lo, hi, cmin, cmax in RADIAL_CLEARANCE_CN:
            if lo < self.d <= hi:
                return cmin, cmax
        raise ParameterError("size", f"no ISO 5753 group N clearance tabulated for bore {self.d:g} mm")


def ball_bearing(d: float, width_most: float, param: str = "size") -> Bearing:
    """The deep groove ball bearing of bore ``d`` no wider than ``width_most`` with the largest
    dynamic load rating (bd_warehouse's table)."""
    t = table("single_row_deep_groove_ball_bearing_parameters.csv")
    rows = [r for r in t.values() if _num(r["SKT:d"]) == d]
    if not rows:
        bores = sorted({float(r["SKT:d"]) for r in t.values()})
        raise ParameterError(param, f"no deep groove ball bearing of bore {d:g} mm in bd_warehouse's "
                                    f"table (nearest: {nearest(d, bores)} mm)")
    fit_ = [r for r in rows if float(r["SKT:B"]) <= width_most + 1e-9]
    if not fit_:
        raise ParameterError("hardware.base_thickness",
                             f"{width_most:g} mm is thinner than every {d:g} mm bore ball bearing "
                             f"(narrowest {min(float(r['SKT:B']) for r in rows):g} mm)")
    r = max(fit_, key=lambda r: (float(r["SKT:C"]), float(r["SKT:B"])))
    return Bearing(d=d, D=float(r["SKT:D"]), B=float(r["SKT:B"]), C=float(r["SKT:C"]),
                   d1=float(r["SKT:d1"]), designation=r["SKT:Designation"].lstrip("* ").strip(),
                   size=r["Size"])


# ----------------------------------------------------------------------------- parallel keys
#: DIN 6885-1 table 1: the preferred lengths l (mm) and the range per key width b
KEY_LENGTH_SERIES = (6, 8, 10, 12, 14, 16, 18, 20, 22, 25, 28, 32, 36, 40, 45, 50, 56, 63, 70)
KEY_LENGTH_RANGE = {2: (6, 20), 3: (6, 36), 4: (8, 45), 5: (10, 56), 6: (14, 70)}

#: allowable static flank pressure (N/mm^2) on the weakest of key, shaft and hub (textbook
#: design values; see the module docstring)
KEY_PRESSURE = {"steel": 90.0, "cast iron": 50.0, "aluminium": 50.0, "polymer": 10.0}

#: ISO 898-5 test torque (N m) of 45H hexagon socket set screws (manufacturers' ISO 4029 sheets)
SET_SCREW_TEST_TORQUE = {"M3": 0.9, "M4": 2.5, "M5": 5.0, "M6": 8.5,
                         "M8": 20.0, "M10": 40.0}


@dataclass(frozen=True)
class Key:
    """A DIN 6885-1 parallel key for a shaft of nominal ``d`` (mm): width b, height h, shaft
    keyseat depth t1, hub keyway depth t2 (both +0.1)."""

    d: float
    b: float
    h: float
    t1: float
    t2: float

    def designation(self, length: float) -> str:
        return f"DIN 6885 A {self.b:g}x{self.h:g}x{length:g}"


def parallel_key(d: float, param: str = "size") -> Key:
    """The DIN 6885-1 key of a whole-mm shaft diameter (bd_warehouse's table, 6..50 mm)."""
    t = table("shaft_key_parameters.csv")
    key = f"{d:g}"
    if key not in t:
        raise ParameterError(param, f"{d:g} mm has no DIN 6885 parallel key in bd_warehouse's "
                                    f"table (whole-mm shafts 6..50; nearest: {nearest(d, t)} mm)")
    r = t[key]
    return Key(d=float(d), b=float(r["din6885:b"]), h=float(r["din6885:h"]),
               t1=float(r["din6885:t4"]), t2=float(r["din6885:t2"]))


def key_lengths(b: float) -> tuple[int, ...]:
    """The DIN 6885-1 preferred lengths (mm) of a key of width ``b``."""
    lo, hi = KEY_LENGTH_RANGE.get(int(b), (KEY_LENGTH_SERIES[0], KEY_LENGTH_SERIES[-1]))
    return tuple(x for x in KEY_LENGTH_SERIES if lo <= x <= hi)


def key_torque_capacity(key: Key, length: float, p_allow: float) -> float:
    """Torque (N m) a parallel key carries at flank pressure ``p_allow`` (N/mm^2): the hub
    flank (height h - t1) over the bearing length l - b (form A: rounded ends do not bear) at
    the shaft radius, T = p (h - t1) (l - b) d / 2 (DIN 6892 method C)."""
    l_eff = max(length - key.b, 0.0)
    return p_allow * (key.h - key.t1) * l_eff * key.d / 2 / 1000.0


def set_screw_torque_capacity(size: str, d: float, mu: float = 0.15, share: float = 0.5,
                              k_nut: float = 0.2) -> tuple[float, float]:
    """(torque N m, clamp force N) a set screw holds by friction alone on a shaft of ``d`` mm:
    tightened to ``share`` of its ISO 898-5 test torque T_t, its clamp force is
    F = share T_t / (k_nut d_screw) (the nut-factor relation, k = 0.2 dry steel), and the
    friction at the shaft surface holds T = mu F d / 2 (mu = 0.15 steel on steel). A flat or a
    cup point's bite adds to it; this is a lower bound."""
    if size not in SET_SCREW_TEST_TORQUE:
        raise ParameterError("size", f"{size} has no tabulated set screw test torque "
                                     f"(nearest: {nearest(size, SET_SCREW_TEST_TORQUE)})")
    ds = float(size.lstrip("M"))
    F = share * SET_SCREW_TEST_TORQUE[size] * 1000.0 / (k_nut * ds)
    return mu * F * d / 2 / 1000.0, F


def thread_major(size: str) -> float:
    """Nominal (major) diameter d (mm) of a metric size."""
    return float(str(size).lstrip("M"))


def thread_minor(size: str) -> float:
    """Basic minor diameter D1 = d - 1.082532 P (ISO 724) of a metric coarse thread (mm): the
    diameter bd_warehouse's simple (thread-less) screws are modelled at."""
    pitch = float(thread_of(size).split("-")[1])
    return thread_major(size) - 1.082532 * pitch


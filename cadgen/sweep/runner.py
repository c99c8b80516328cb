"""Design sweeps: many variants of one design, each run through analyze / build / check.

A variant is the design file with ``--set`` overrides and then the swept values applied
(:func:`cadgen.design.schema.apply_overrides`); it is identified by :func:`variant_key`, the hash of
the base design's digest and the variant's override set, so a sweep that is run again (or
extended, or run with another sampling that hits the same points) redoes nothing already done.

Layout of ``OUT/<name>/sweep/``::

    parts/*.jsonl        one JSON record per finished variant, in part files written atomically
                         (one per batch); reloaded on start: this is what makes a sweep resumable
    sweep.csv            the table of the current plan, one row per variant, plan order
    sweep.parquet        the same table (pyarrow)
    summary.md           counts and the best passing variants by straightness and by stroke
    variants/<key>/      build and check outputs of a variant (only with those steps); its
                         .cache is a link to OUT/.cache, so parts are shared across variants and
                         with ``cadgen build``

Speed: the analyze step of four-bar variants is evaluated in batches: every variant's tracer
path and velocity in one set of numpy array operations (the same operations, element by element,
as :meth:`cadgen.kinematics.fourbar.FourBar.motion`, so the numbers equal
:func:`cadgen.analysis.design_analysis.analyze` bit for bit), then one minimum zone per variant. Batches run on a
local process pool (all cores) or on a Dask distributed cluster.

Units: mm and degrees in the table (column names say so), radians inside.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import contextlib
import math
import os
import re
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from ..fileio import atomic_write
from ..limits import MAX_VARIANTS
from ..errors import CadgenError, DesignError

__all__ = ["Vary", "parse_vary", "resolve_vary", "make_plan", "variant_key", "base_digest",
           "run_batch", "analyze_batch", "run_sweep", "SweepResult", "COLUMNS", "STEPS",
           "read_records", "rank"]

STEPS = ("analyze", "build", "check")
#: result columns after the varied keys (the table's schema; see docs/sweep.md)
COLUMNS = {
    "zone_width_mm": "float", "stroke_mm": "float", "velocity_variation": "float",
    "transmission_min_deg": "float", "transmission_max_deg": "float",
    "mass_g": "float", "min_clearance_mm": "float",
    "check_passed": "bool", "checks_failed": "int",
    "passed": "bool", "status": "str", "error": "str",
}
_VARY = re.compile(r"^\s*(?P<key>[^=\s]+)\s*=\s*(?P<range>.+?)\s*$")
_ELEM = re.compile(r"^(?P<base>[A-Za-z0-9_.]+)\[(?P<i>\d+)\]$")
RECORD_VERSION = 1


# ----------------------------------------------------------------------------- the sweep input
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
        raise DesignError(where, f"LO must be <= HI, got {_g(lo)} > {_g(hi)}")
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


def _g(x: float) -> str:
    return f"{x:g}"


def _check_kind(check) -> str:
    """'float', 'int', 'pair' or 'other' for a schema check function."""
    from ..design import values as V
    if check in (V.positive, V.nonneg, V.number):
        return "float"
    if check in (V.integer, V.count, V.pos_int):
        return "int"
    if check is V.pair:
        return "pair"
    return "other"


def schema_of(raw: dict, dotted: str):
    """(check, default) of a design key for the design data ``raw`` (the kind of linkage
    decides which linkage keys exist); None if the key is unknown."""
    from ..design import schema as D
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
            raise DesignError(where, "unknown key (use table.key of the design, e.g. linkage.crank; "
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
    from ..design.schema import REQUIRED
    section, key = dotted.split(".")
    tab = raw.get(section)
    if isinstance(tab, dict) and key in tab:
        return tab[key]
    return None if default is REQUIRED else default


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
            raise DesignError("--samples", f"--sample lhs needs --samples M >= 1, got {samples}")
        if samples > MAX_VARIANTS:
            raise DesignError("--samples", f"must be <= {MAX_VARIANTS}, got {samples}")
        from scipy.stats import qmc
        u = qmc.LatinHypercube(d=len(varies), rng=np.random.default_rng(seed)).random(samples)
        plan = []
        for row in u:
            plan.append({v.key: (v.cast([v.lo + x * (v.hi - v.lo)])[0]) for v, x in zip(varies, row)})
        return plan
    raise DesignError("--sample", f"must be 'grid' or 'lhs', got {sample!r}")


def variant_overrides(values: dict, varies: list[Vary], raw: dict) -> dict:
    """{design key: value} for apply_overrides (a pair element rewrites the whole pair)."""
    from ..design.schema import REQUIRED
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
                cur = None if sch is None or sch[1] is REQUIRED else sch[1]
            ov[v.base] = list(cur) if isinstance(cur, (list, tuple)) and len(cur) == 2 else [0.0, 0.0]
        ov[v.base][v.index] = x
    return ov


def base_digest(raw: dict) -> str:
    """SHA-256 of the base design data (--set overrides applied), as :attr:`Design.digest`."""
    return hashlib.sha256(json.dumps(raw, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def variant_key(digest: str, overrides: dict) -> str:
    """16 hex digits naming a variant: the base design digest and the override set."""
    blob = json.dumps({"design": digest, "overrides": overrides}, sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


# ----------------------------------------------------------------------------- the steps
def _empty() -> dict:
    return {k: None for k in COLUMNS}


def _fourbar_motion_batch(designs: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta (V, n), tracer position and velocity (V, n) complex for V four-bar designs with the
    same path sample count n, by the loop solution FourBar.motion uses (kinematics.loop) and
    BodyMotion.point applied to (V, n) arrays (so each row equals the single-design result)."""
    from ..kinematics.loop import solve_loop
    col = lambda xs, dt=float: np.array(xs, dtype=dt)[:, None]   # noqa: E731
    mechs = [d.mechanism() for d in designs]
    a = col([m.crank for m in mechs])
    b = col([m.coupler for m in mechs])
    c = col([m.walker for m in mechs])
    d = col([m.ground for m in mechs])
    sigma = col([m.sigma for m in mechs], np.int64)
    n = designs[0].motion.samples
    th = np.stack([np.linspace(x.motion.start, x.motion.end, n) for x in designs])
    body = solve_loop(a, b, c, d, th, sigma, order=1).coupler()
    uv = np.array([complex(m.tracer[0], m.tracer[1]) for m in mechs])[:, None]
    with np.errstate(invalid="ignore"):
        tr = body.point(uv)
    return th, tr.position, tr.velocity


def _straightness_row(th: np.ndarray, pos: np.ndarray, vel: np.ndarray) -> dict:
    """zone width, stroke, velocity variation of one variant, as cadgen.analysis.design_analysis.analyze."""
    from ..kinematics.straightness import straightness, velocity_variation
    from ..planar import to_xy
    speed = np.abs(vel)
    finite = np.isfinite(speed)
    st = straightness(th, to_xy(pos), None)
    vv = None
    if finite.sum() >= 2 and np.nanmean(speed) > 0:
        vv = velocity_variation(speed[finite])
    return {"zone_width_mm": st.zone_width, "stroke_mm": st.stroke, "velocity_variation": vv}


def _analysis_row(design) -> dict:
    """The table's analyze columns from cadgen.analysis.design_analysis.analyze (the reference path)."""
    from ..analysis.design_analysis import analyze
    d = analyze(design).to_dict()
    s = d["straightness"]
    row = {"zone_width_mm": s["zone_width"], "stroke_mm": s["stroke"],
           "velocity_variation": s["velocity_variation"]}
    t = d.get("transmission_angle_deg")
    if t:
        row.update(transmission_min_deg=t["min"], transmission_max_deg=t["max"])
    return row


def analyze_batch(designs: list) -> list[dict | Exception]:
    """Analyze columns of many designs; four-bars in vectorised groups (same sample count),
    others through :func:`cadgen.analysis.design_analysis.analyze`. An item is an Exception where it failed."""
    out: list[dict | Exception | None] = [None] * len(designs)
    groups: dict[int, list[int]] = {}
    for i, d in enumerate(designs):
        if d.kind == "fourbar":
            groups.setdefault(d.motion.samples, []).append(i)
        else:
            try:
                out[i] = _analysis_row(d)
            except Exception as exc:   # noqa: BLE001 - recorded per variant
                out[i] = exc
    for n, idx in groups.items():
        # bound the arrays (V * n complex numbers) to a few MB per chunk
        step = max(1, 200_000 // n)
        for j in range(0, len(idx), step):
            chunk = idx[j:j + step]
            ds = [designs[i] for i in chunk]
            th, pos, vel = _fourbar_motion_batch(ds)
            for r, i in enumerate(chunk):
                try:
                    row = _straightness_row(th[r], pos[r], vel[r])
                    te = ds[r].mechanism().transmission_extrema(ds[r].motion.start, ds[r].motion.end)
                    row["transmission_min_deg"] = math.degrees(te["min"])
                    row["transmission_max_deg"] = math.degrees(te["max"])
                    out[i] = row
                except Exception as exc:   # noqa: BLE001
                    out[i] = exc
    return out


def _link_cache(vdir: Path, out: Path) -> None:
    """vdir/.cache -> out/.cache (the shared part cache), if the platform allows links."""
    link = vdir / ".cache"
    target = (out / ".cache").resolve()
    target.mkdir(parents=True, exist_ok=True)
    vdir.mkdir(parents=True, exist_ok=True)
    if link.is_symlink() or link.exists():
        return
    try:
        os.symlink(target, link, target_is_directory=True)
    except FileExistsError:
        pass
    except OSError:   # pragma: no cover - no symlinks: the variant keeps its own cache
        pass


def _retry(fn, tries: int = 2):
    """Run fn(); an OSError (two workers finishing the same cached part at once) is retried."""
    for k in range(tries):
        try:
            return fn()
        except OSError:
            if k == tries - 1:
                raise
            time.sleep(0.2)


def _build_step(design, vdir: Path, out: Path, formats) -> dict:
    from ..export.pipeline import bom_rows, build
    _link_cache(vdir, out)
    res = _retry(lambda: build(design, vdir, formats, cache=True))
    return {"mass_g": float(bom_rows(design, res.items)["total_mass_g"])}


def _check_step(design, vdir: Path, out: Path, poses) -> tuple[dict, str | None]:
    from ..validation import check_design, write_json
    _link_cache(vdir, out)
    r = _retry(lambda: check_design(design, vdir, poses=poses, cache=True))
    folder = vdir / design.name
    folder.mkdir(parents=True, exist_ok=True)
    write_json(r, folder / "check.json")
    cl = [float(v.value) for v in r.verdicts if v.check == "clearance" and v.value is not None
          and math.isfinite(float(v.value))]
    fails = r.failures()
    row = {"min_clearance_mm": min(cl) if cl else None, "check_passed": bool(r.passed),
           "checks_failed": len(fails)}
    err = None
    if fails:
        err = "; ".join(f"{v.check} {v.subject}: {v.message}".rstrip(": ") for v in fails[:5])
        if len(fails) > 5:
            err += f"; ... ({len(fails)} checks fail)"
    return row, err


def _error_text(exc: BaseException) -> str:
    if isinstance(exc, DesignError):
        return str(exc)
    msg = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {msg[0] if msg else ''}".rstrip(": ")


def run_batch(task: dict) -> list[dict]:
    """Run the steps for a batch of variants (in a pool worker, a Dask worker or in-process).

    task: raw (base design data, --set applied), source, variants [(key, overrides)], steps,
    out (the OUT folder), sweep_dir, formats, poses. Returns one record per variant; every
    error is caught and recorded, so a batch never fails for a bad variant.
    """
    from ..design import apply_overrides, from_dict
    raw, steps = task["raw"], task["steps"]
    out = Path(task["out"])
    sweep_dir = Path(task["sweep_dir"])
    recs, designs = [], []
    for key, ov in task["variants"]:
        rec = {"key": key, "overrides": ov, "steps": list(steps), "v": RECORD_VERSION, **_empty()}
        t0 = time.perf_counter()
        try:
            d = from_dict(apply_overrides(raw, ov), source=task.get("source"))
            rec["digest"] = d.digest
        except Exception as exc:   # noqa: BLE001 - DesignError above all
            d = None
            rec.update(status="error", passed=False, error=_error_text(exc))
        rec["seconds"] = time.perf_counter() - t0
        recs.append(rec)
        designs.append(d)
    if "analyze" in steps:
        live = [i for i, d in enumerate(designs) if d is not None]
        t0 = time.perf_counter()
        res = analyze_batch([designs[i] for i in live])
        dt = (time.perf_counter() - t0) / max(1, len(live))
        for i, r in zip(live, res):
            recs[i]["seconds"] += dt
            if isinstance(r, Exception):
                recs[i].update(status="error", passed=False, error=f"analyze: {_error_text(r)}")
                designs[i] = None
            else:
                recs[i].update(r)
    for rec, d in zip(recs, designs):
        if d is None:
            continue
        t0 = time.perf_counter()
        vdir = sweep_dir / "variants" / rec["key"]
        err = None
        try:
            if "build" in steps:
                step = "build"
                rec.update(_build_step(d, vdir, out, task.get("formats") or ("stl",)))
            if "check" in steps:
                step = "check"
                row, err = _check_step(d, vdir, out, task.get("poses"))
                rec.update(row)
        except Exception as exc:   # noqa: BLE001
            rec.update(status="error", passed=False, error=f"{step}: {_error_text(exc)}")
            rec["seconds"] += time.perf_counter() - t0
            continue
        rec["seconds"] += time.perf_counter() - t0
        if err is not None:
            rec.update(status="fail", passed=False, error=f"check: {err}")
        else:
            rec.update(status="ok", passed=True, error=None)
    return recs


# ----------------------------------------------------------------------------- storage


def _json_safe(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    if isinstance(x, np.generic):
        return _json_safe(x.item())
    return x


def write_records(parts_dir: Path, recs: list[dict]) -> None:
    """One part file per batch, written atomically (a killed sweep loses at most its batch)."""
    if not recs:
        return
    # nanosecond stamp first: part files read in name order, and later files win (two sweeps
    # within one second used to tie on a second-resolution stamp and order at random)
    name = f"{time.time_ns():020d}-{uuid.uuid4().hex[:12]}.jsonl"
    text = "".join(json.dumps(_json_safe(r), sort_keys=True, allow_nan=False) + "\n" for r in recs)
    atomic_write(parts_dir / name, text)


def read_records(parts_dir: Path) -> dict[str, dict]:
    """key -> record from every part file (later-written files win; unreadable lines are skipped)."""
    done: dict[str, dict] = {}
    if not parts_dir.is_dir():
        return done
    for p in sorted(parts_dir.glob("*.jsonl"), key=lambda q: (q.stat().st_mtime_ns, q.name)):
        try:
            lines = p.read_text().splitlines()
        except OSError:   # pragma: no cover
            continue
        for line in lines:
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(r, dict) and r.get("v") == RECORD_VERSION and "key" in r:
                done[r["key"]] = r
    return done


def _covers(rec: dict, steps) -> bool:
    return set(steps) <= set(rec.get("steps") or ())


# ----------------------------------------------------------------------------- the table
def table_rows(plan: list[dict], keys: list[str], records: dict[str, dict], varies: list[Vary]) -> list[dict]:
    rows = []
    for i, (values, key) in enumerate(zip(plan, keys)):
        r = records.get(key, {})
        row = {"variant": key, "index": i}
        for v in varies:
            row[v.key] = values[v.key]
        for c in COLUMNS:
            row[c] = r.get(c)
        if not r:
            row.update(status="pending", passed=False)
        rows.append(row)
    return rows


def _arrow_table(rows: list[dict], varies: list[Vary]):
    import pyarrow as pa
    types = {"float": pa.float64(), "int": pa.int64(), "bool": pa.bool_(), "str": pa.string()}
    fields = [pa.field("variant", pa.string()), pa.field("index", pa.int64())]
    fields += [pa.field(v.key, pa.int64() if v.integer else pa.float64()) for v in varies]
    fields += [pa.field(c, types[t]) for c, t in COLUMNS.items()]
    schema = pa.schema(fields)
    cols = {f.name: [r.get(f.name) for r in rows] for f in fields}
    return pa.table(cols, schema=schema)


def write_table(sweep_dir: Path, rows: list[dict], varies: list[Vary]) -> dict[str, Path]:
    """sweep.csv and sweep.parquet, each written atomically."""
    import csv
    import io

    import pyarrow.parquet as pq
    cols = ["variant", "index"] + [v.key for v in varies] + list(COLUMNS)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow(["" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c])
                    for c in cols])
    csv_path, pq_path = sweep_dir / "sweep.csv", sweep_dir / "sweep.parquet"
    atomic_write(csv_path, buf.getvalue())
    sink = io.BytesIO()
    pq.write_table(_arrow_table(rows, varies), sink)
    atomic_write(pq_path, sink.getvalue())
    return {"csv": csv_path, "parquet": pq_path}


def rank(rows: list[dict], by: str = "zone_width_mm", top: int = 10) -> list[dict]:
    """Passing rows with a value in ``by``, best first: smallest zone width (ties: longer
    stroke), or largest stroke (ties: smaller zone) for ``by="stroke_mm"``."""
    col = "zone_width_mm" if by == "zone_per_stroke" else by
    ok = [r for r in rows if r.get("passed") and r.get(col) is not None]
    if by == "stroke_mm":
        key = lambda r: (-r["stroke_mm"], r.get("zone_width_mm") or math.inf, r["index"])  # noqa: E731
    elif by == "zone_per_stroke":
        ok = [r for r in ok if r.get("stroke_mm")]
        key = lambda r: (r["zone_width_mm"] / r["stroke_mm"], r["index"])  # noqa: E731
    else:
        key = lambda r: (r[by], -(r.get("stroke_mm") or 0.0), r["index"])  # noqa: E731
    return sorted(ok, key=key)[:top]


def _fmt(x, nd=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return str(x)


def summary_text(name: str, rows: list[dict], varies: list[Vary], steps, top: int = 10) -> str:
    n = len(rows)
    by = {s: sum(1 for r in rows if r["status"] == s) for s in ("ok", "fail", "error", "pending")}
    lines = [f"# Sweep of {name}", "",
             f"{n} variants ({', '.join(f'{v.key} {_g(v.lo)}..{_g(v.hi)}' for v in varies)}); "
             f"steps {','.join(steps)}: {by['ok']} pass, {by['fail']} fail a check, "
             f"{by['error']} error" + (f", {by['pending']} not run yet" if by["pending"] else "") + "."]
    cols = ["variant"] + [v.key for v in varies] + ["zone_width_mm", "stroke_mm",
                                                     "transmission_min_deg", "transmission_max_deg"]
    if "build" in steps:
        cols.append("mass_g")
    if "check" in steps:
        cols.append("min_clearance_mm")

    def table(title, rr):
        out = ["", f"## {title}", ""]
        if not rr:
            return out + ["(no passing variant with a value)"]
        out.append("| rank | " + " | ".join(cols) + " |")
        out.append("|---:|" + "|".join("---:" if c != "variant" else "---" for c in cols) + "|")
        for k, r in enumerate(rr, 1):
            out.append(f"| {k} | " + " | ".join(_fmt(r.get(c), 6 if c.endswith("_mm") else 5)
                                                for c in cols) + " |")
        return out

    if any(r.get("zone_width_mm") is not None for r in rows):
        lines += table(f"Straightest (smallest minimum-zone width), top {top}", rank(rows, "zone_width_mm", top))
        lines += table(f"Longest stroke, top {top}", rank(rows, "stroke_mm", top))
        lines += table(f"Smallest zone width per mm of stroke, top {top}", rank(rows, "zone_per_stroke", top))
    errs: dict[str, int] = {}
    for r in rows:
        if r["status"] in ("fail", "error") and r.get("error"):
            e = re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", r["error"])[:160]
            errs[e] = errs.get(e, 0) + 1
    if errs:
        lines += ["", "## Failures (most common first; numbers replaced by #)", ""]
        for e, k in sorted(errs.items(), key=lambda kv: -kv[1])[:10]:
            lines.append(f"- {k} x {e}")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- running
@dataclass
class SweepResult:
    name: str
    sweep_dir: Path
    rows: list
    files: dict
    counts: dict
    ran: int
    reused: int
    seconds: float
    summary: str
    varies: list = field(default_factory=list)

    @property
    def n_passed(self) -> int:
        return self.counts.get("ok", 0)


def _batches(todo: list, size: int) -> list[list]:
    return [todo[i:i + size] for i in range(0, len(todo), size)]


#: what the fork server imports before it forks workers for build/check variants: importing
#: the CAD stack starts no OpenCascade threads, so forking after it is safe, and each worker then
#: starts in milliseconds instead of seconds (no bytecode is cached on this machine)
HEAVY_PRELOAD = ["cadgen.sweep.runner", "cadgen.export.pipeline", "cadgen.validation.design_check", "build123d", "trimesh",
                 "manifold3d", "fcl"]


#: thread-count variables set to 1 for pool workers
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
                "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


@contextlib.contextmanager
def _worker_env():
    """Temporarily set the thread-count variables to 1 (a user's own settings are kept)."""
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    for k in _THREAD_VARS:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _local_executor(jobs: int, heavy: bool = False):
    """A process pool whose workers are not forked from this process: once OpenCascade has run
    here (a build or check in-process), its thread pool's locks would be copied into a forked
    child without the threads behind them, and the child's first build hangs. A fork server is a
    fresh single-threaded process (preloading only this module's light imports) that forks the
    workers; spawn where there is no fork server."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(HEAVY_PRELOAD if heavy else ["cadgen.sweep.runner"])
    else:   # pragma: no cover - Windows, macOS without fork server
        ctx = mp.get_context("spawn")
    return ProcessPoolExecutor(max_workers=jobs, mp_context=ctx)


def _check_address(address: str) -> None:
    """A Dask scheduler address that distributed can parse (else it fails slowly on exit)."""
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, loc = parse_address(address)
        if scheme not in ("tcp", "tls", "ws", "wss", "ucx", "inproc"):
            raise ValueError(f"unknown scheme {scheme!r} (use e.g. tcp://HOST:8786)")
        if scheme != "inproc":
            host, port = parse_host_port(loc)
            if not host:
                raise ValueError("no host")
    except (ValueError, TypeError) as exc:
        raise DesignError("--scheduler", f"not a scheduler address {address!r}: {exc}") from None


def _execute(tasks: list[dict], *, jobs: int, scheduler: str | None, connect_timeout: float = 20.0,
             on_done: Callable[[dict, list[dict] | BaseException], None]) -> None:
    """Run tasks in-process (jobs 1), on a local process pool, or on a Dask cluster; on_done(task,
    records or the exception that lost the whole task) for each as it finishes."""
    if scheduler:
        try:
            from distributed import Client, as_completed
        except ImportError:   # pragma: no cover
            raise DesignError("--scheduler", "needs the 'distributed' package (pip install distributed)") from None
        _check_address(scheduler)
        try:
            client = Client(scheduler, timeout=f"{connect_timeout}s", set_as_default=False)
        except Exception as exc:   # noqa: BLE001 - OSError, TimeoutError, ValueError for bad addresses
            raise DesignError("--scheduler", f"cannot connect to {scheduler!r}: {_error_text(exc)}") from None
        try:
            futs = {client.submit(run_batch, t, pure=False, key=f"cadgen-sweep-{uuid.uuid4().hex}"): t
                    for t in tasks}
            for fut in as_completed(list(futs), loop=client.loop):
                try:
                    res: Any = fut.result()
                except Exception as exc:   # noqa: BLE001 - a lost worker, not a bad variant
                    res = exc
                on_done(futs[fut], res)
        finally:
            client.close()
        return
    if jobs <= 1 or len(tasks) <= 1:
        for t in tasks:
            on_done(t, run_batch(t))
        return
    from concurrent.futures import as_completed as cf_completed
    heavy = any({"build", "check"} & set(t["steps"]) for t in tasks)
    with _local_executor(min(jobs, len(tasks)), heavy=heavy) as ex:
        # one process per core: the workers' numeric libraries must not each start a thread per
        # core as well (measured: 2 workers with threaded BLAS/numba/OpenMP ran 0.63x of one
        # process; single-threaded, 1.6x). The fork server and its workers inherit this
        # environment when they start on the first submit; this process's own libraries are
        # already loaded and keep their threads.
        with _worker_env():
            futs = {ex.submit(run_batch, t): t for t in tasks}
        try:
            for fut in cf_completed(futs):
                try:
                    res = fut.result()
                except Exception as exc:   # noqa: BLE001 - a worker died (BrokenProcessPool)
                    res = exc
                on_done(futs[fut], res)
        except BaseException:
            for f in futs:
                f.cancel()
            raise


def load_raw(path: str | Path, overrides: dict | None) -> dict:
    """The design file's data with --set overrides applied (not yet validated: a variant may
    repair what the base lacks, and every variant is validated on its own)."""
    import tomllib

    from ..design import apply_overrides
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise DesignError("design", f"no such file: {str(path)!r}") from None
    except IsADirectoryError:
        raise DesignError("design", f"is a directory, not a design file: {str(path)!r}") from None
    except OSError as exc:
        raise DesignError("design", f"cannot read {str(path)!r}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise DesignError("design", f"{p.name}: not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError("design", f"{p.name}: invalid TOML: {exc}") from None
    return apply_overrides(data, overrides)


def run_sweep(design_path: str | Path, vary: Iterable[str | Vary], *, sample: str = "grid",
              samples: int | None = None, seed: int = 0, steps=("analyze",), out: str | Path = "out",
              overrides: dict | None = None, scheduler: str | None = None, jobs: int | None = None,
              limit: int | None = None, batch_size: int | None = None, formats=("stl",),
              poses: int | None = None, progress: bool = True, top: int = 10,
              connect_timeout: float = 20.0) -> SweepResult:
    """Run (or resume) a sweep; see the module docstring and docs/sweep.md.

    vary: "KEY=LO:HI:N" strings or :class:`Vary`; steps: a subset of analyze, build, check;
    jobs: local worker processes (default all cores; 1 runs in this process); scheduler: a Dask
    scheduler address (then jobs is ignored); limit: run at most this many not-yet-done
    variants (the rest stay pending: run again to continue); connect_timeout: seconds to reach
    the scheduler. Input errors raise DesignError.
    """
    from ..design.schema import SLUG
    t_start = time.perf_counter()
    steps = _steps(steps)
    raw = load_raw(design_path, overrides)
    name = raw.get("name")
    if not isinstance(name, str) or not SLUG.match(name):
        from ..design.schema import from_dict
        from_dict(raw)   # raises the design's own error for the name
        raise DesignError("name", f"must be a plain slug, got {name!r}")   # pragma: no cover
    varies = resolve_vary([v if isinstance(v, Vary) else parse_vary(v) for v in vary], raw)
    plan = make_plan(varies, sample, samples, seed)
    if limit is not None and limit < 0:
        raise DesignError("--limit", f"must be >= 0, got {limit}")
    if poses is not None and poses < 1:
        raise DesignError("--poses", f"must be >= 1, got {poses}")
    jobs = int(jobs or os.cpu_count() or 1)
    if jobs < 1:
        raise DesignError("--jobs", f"must be >= 1, got {jobs}")
    out = Path(out).resolve()
    sweep_dir = out / name / "sweep"
    parts_dir = sweep_dir / "parts"
    digest = base_digest(raw)
    ovs = [variant_overrides(values, varies, raw) for values in plan]
    keys = [variant_key(digest, ov) for ov in ovs]
    records = read_records(parts_dir)
    todo, seen = [], set()
    for key, ov in zip(keys, ovs):
        if key in seen:
            continue
        seen.add(key)
        r = records.get(key)
        if r is None or not _covers(r, steps):
            todo.append((key, ov))
    reused = len(seen) - len(todo)
    if limit is not None:
        todo = todo[:limit]
    if batch_size is None:
        workers = 1 if scheduler is None and jobs == 1 else (jobs if scheduler is None else 8)
        if set(steps) & {"build", "check"}:
            batch_size = 1
        else:
            batch_size = max(1, min(500, math.ceil(len(todo) / (4 * workers))))
    base = {"raw": raw, "source": str(design_path), "steps": list(steps), "out": str(out),
            "sweep_dir": str(sweep_dir), "formats": list(formats), "poses": poses}
    tasks = [dict(base, variants=b) for b in _batches(todo, batch_size)]
    if scheduler:
        _check_address(scheduler)      # bad input: refused before anything is written

    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(seen), initial=reused, unit="variant", file=sys.stderr,
                   desc=f"sweep {name}", dynamic_ncols=True, smoothing=0.1)
    ran = 0

    def on_done(task, res):
        nonlocal ran
        if isinstance(res, BaseException):
            # the whole task was lost (a worker process died): shown, not stored, so that a
            # later run tries these variants again
            msg = f"worker lost: {_error_text(res)}"
            for key, ov in task["variants"]:
                records[key] = {"key": key, "overrides": ov, "steps": list(steps), **_empty(),
                                "status": "error", "passed": False, "error": msg}
        else:
            write_records(parts_dir, res)
            for r in res:
                records[r["key"]] = r
        ran += len(task["variants"])
        if bar is not None:
            bar.update(len(task["variants"]))

    refused = False
    try:
        _execute(tasks, jobs=jobs, scheduler=scheduler, connect_timeout=connect_timeout,
                 on_done=on_done)
    except CadgenError:
        refused = ran == 0     # e.g. an unreachable scheduler: no variant ran, nothing is written
        raise
    finally:
        if bar is not None:
            bar.close()
        if not refused:        # after any run, even an interrupted one, the table is written
            sweep_dir.mkdir(parents=True, exist_ok=True)
            rows = table_rows(plan, keys, records, varies)
            files = write_table(sweep_dir, rows, varies)
            summary = summary_text(name, rows, varies, steps, top)
            atomic_write(sweep_dir / "summary.md", summary)
            files["summary"] = sweep_dir / "summary.md"
    counts = {s: sum(1 for r in rows if r["status"] == s) for s in ("ok", "fail", "error", "pending")}
    return SweepResult(name=name, sweep_dir=sweep_dir, rows=rows, files=files, counts=counts,
                       ran=ran, reused=reused, seconds=time.perf_counter() - t_start,
                       summary=summary, varies=varies)


def _steps(steps) -> tuple[str, ...]:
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

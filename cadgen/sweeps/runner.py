"""The sweep driver: :func:`run_sweep` (plan, resume, run, write the table) and :class:`SweepResult`.

Design sweeps: many variants of one design, each run through analyze / build / check.

A variant is the design file with ``--set`` overrides and then the swept values applied
(:func:`cadgen.design.apply_overrides`); it is identified by its variant key
(:func:`cadgen.sweeps.plan.variant_key`), the hash of the base design's digest and the variant's
override set, so a sweep that is run again (or extended, or run with another sampling that hits
the same points) redoes nothing already done.

Layout of ``OUT/<name>/sweep/``::

    parts/*.jsonl        one JSON record per finished variant, in part files written atomically
                         (one per batch); reloaded on start: this is what makes a sweep resumable
    sweep.csv            the table of the current plan, one row per variant, plan order
    sweep.parquet        the same table (pyarrow)
    summary.md           counts and the best passing variants by straightness and by stroke
    variants/<key>/      build and check outputs of a variant (only with those steps); its
                         .cache is a link to OUT/.cache, so parts are shared across variants and
                         with ``cadgen build``

The stage's modules: :mod:`.plan` (the input), :mod:`.batch` (the work of a batch, vectorised
analyze), :mod:`.records` (part files), :mod:`.table` (CSV, Parquet, summary), :mod:`.execute`
(in-process, local pool, Dask). Units: mm and degrees in the table (column names say so),
radians inside.

Imports: the sweep's modules, cadgen.design (schema), the ground floor (errors, fileio); tqdm
for the progress bar.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from ..design import SLUG, apply_overrides, from_dict
from ..errors import CadgenError, DesignError
from ..fileio import atomic_write
from .execute import check_address, run_tasks
from .plan import (Vary, base_digest, make_plan, parse_steps, parse_vary, resolve_vary,
                   variant_key, variant_overrides)
from .records import covers, empty_result, error_text, read_records, write_records
from .table import summary_text, table_rows, write_table

__all__ = ["run_sweep", "SweepResult", "load_raw"]


@dataclass
class SweepResult:
    """What :func:`run_sweep` did: the table's rows (plan order), the files written (csv,
    parquet, summary), counts by status (ok, fail, error, pending), variants run and reused,
    wall time, the summary's text and the resolved swept keys."""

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


def load_raw(path: str | Path, overrides: dict | None) -> dict:
    """The design file's data with --set overrides applied (not yet validated: a variant may
    repair what the base lacks, and every variant is validated on its own)."""
    import tomllib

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
    t_start = time.perf_counter()
    steps = parse_steps(steps)
    raw = load_raw(design_path, overrides)
    name = raw.get("name")
    if not isinstance(name, str) or not SLUG.match(name):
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
        if r is None or not covers(r, steps):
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
        check_address(scheduler)      # bad input: refused before anything is written

    bar = None
    lines = progress and not sys.stderr.isatty()   # a log: one line per tenth, not a bar
    if lines:
        print(f"sweep {name}: {len(seen) - reused} variants to run ({reused} reused)",
              file=sys.stderr, flush=True)
    elif progress:
        import shutil

        from tqdm import tqdm
        size = shutil.get_terminal_size((80, 24))   # a pty of unknown size (0 x 0) hid the bar
        bar = tqdm(total=len(seen), initial=reused, unit="variant", file=sys.stderr,
                   desc=f"sweep {name}", ncols=size.columns or 80, nrows=size.lines or 24,
                   smoothing=0.1)
    ran = 0

    def on_done(task, res):
        nonlocal ran
        if isinstance(res, BaseException):
            # the whole task was lost (a worker process died): shown, not stored, so that a
            # later run tries these variants again
            msg = f"worker lost: {error_text(res)}"
            for key, ov in task["variants"]:
                records[key] = {"key": key, "overrides": ov, "steps": list(steps), **empty_result(),
                                "status": "error", "passed": False, "error": msg}
        else:
            write_records(parts_dir, res)
            for r in res:
                records[r["key"]] = r
        before = ran
        ran += len(task["variants"])
        if bar is not None:
            bar.update(len(task["variants"]))
        todo = max(len(seen) - reused, 1)
        if lines and (10 * ran) // todo > (10 * before) // todo:
            print(f"sweep {name}: {ran}/{todo} variants run", file=sys.stderr, flush=True)

    refused = False
    try:
        run_tasks(tasks, jobs=jobs, scheduler=scheduler, connect_timeout=connect_timeout,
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

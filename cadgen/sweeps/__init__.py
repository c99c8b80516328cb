"""The sweep stage: many variants of one design (``--vary`` grids or Latin hypercubes), each
run through analyze / build / check, resumable from part files, on a local process pool or a
Dask cluster, into one table (``sweep.csv``, ``sweep.parquet``), a ranked ``summary.md``, plots
of the figures of merit and a Pareto view (``plots/``) and ``summary.html``.
It knows plans, variant keys, records and the table, not how a linkage moves or a part is made:
:mod:`.plan` (the input), :mod:`.batch` (the work of a batch; four-bar analysis vectorised),
:mod:`.records`, :mod:`.table`, :mod:`.execute` (where batches run), :mod:`.runner`
(:func:`run_sweep`). The sweep may import validation, export, hardware, analysis, design,
kinematics and the ground floor; only commands import the sweep.
"""
from .batch import analysis_row, analyze_batch, build_step, check_step, run_batch
from .execute import missing_modules, run_tasks
from .plan import (STEPS, Vary, base_digest, make_plan, parse_steps, parse_vary, resolve_vary,
                   schema_of, variant_key, variant_overrides)
from .records import COLUMNS, RECORD_VERSION, covers, read_records, write_records
from .runner import SweepResult, load_raw, run_sweep
from .plots import pareto_front, summary_html, write_plots
from .table import rank, summary_text, table_rows, write_table

__all__ = ["run_sweep", "SweepResult", "load_raw",
           "Vary", "STEPS", "parse_vary", "parse_steps", "schema_of", "resolve_vary", "make_plan",
           "variant_overrides", "base_digest", "variant_key",
           "analysis_row", "analyze_batch", "build_step", "check_step", "run_batch",
           "COLUMNS", "RECORD_VERSION", "covers", "read_records", "write_records",
           "table_rows", "write_table", "rank", "summary_text",
           "pareto_front", "write_plots", "summary_html",
           "missing_modules", "run_tasks"]

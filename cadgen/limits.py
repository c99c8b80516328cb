"""Bounds on counts the user may ask for (ground floor: imports only the standard library).

One place for every limit that input validation enforces, so the design loader, the CLI and
the stages agree and the error messages quote the same numbers; and the one reading of
``CADGEN_JOBS``, the processes the check and the build may use (:func:`jobs`).
"""
from __future__ import annotations

import os

#: path samples over the motion interval (motion.samples, analyze --samples): 2..MAX_SAMPLES
MAX_SAMPLES = 1_000_000
#: poses of the motion check (checks.samples, check/report --poses): 1..MAX_POSES
MAX_POSES = 36_000
#: poses on the report's crank slider (a page, not a proof: the check keeps its own count)
MAX_REPORT_POSES = 361
#: teeth of a Cardan ring gear (linkage.ring_teeth): 8..MAX_RING_TEETH; beyond it the tooth
#: geometry is lost in floating point long before any real gear (module 0.5: a 1 m ring)
MAX_RING_TEETH = 2000
#: variants of one sweep plan (grid size or --samples of a Latin hypercube)
MAX_VARIANTS = 10_000_000
#: largest magnitude of any number in a design or spec file (mm, degrees, N, rpm alike): a
#: floating-point guard, not a design rule; squares and products of such values stay far from
#: overflow (1e308), where a 1e308 length would turn the path into NaN
MAX_MAGNITUDE = 1e12
#: shortest motion interval (motion.end_deg - motion.start_deg), degrees: below it every path
#: sample is the same point in floating point and no straightness can be measured
MIN_INTERVAL_DEG = 1e-6
#: deepest nesting of tables and arrays in a design or spec file (a design has 3 levels)
MAX_NESTING = 32
#: largest design or spec file read (bytes): a design is a few hundred bytes; /dev/zero is none
MAX_INPUT_BYTES = 16 * 2**20
#: most processes ``CADGEN_JOBS`` may ask for
MAX_JOBS = 1024


def jobs_error() -> str | None:
    """What is wrong with ``CADGEN_JOBS`` (a message naming it), or None: unset, blank, or a
    whole number 1..MAX_JOBS. The CLI refuses a bad value (one line, exit 2)."""
    env = os.environ.get("CADGEN_JOBS", "").strip()
    if not env:
        return None
    try:
        n = int(env)
    except ValueError:
        n = 0
    if 1 <= n <= MAX_JOBS:
        return None
    return f"CADGEN_JOBS: must be a whole number 1..{MAX_JOBS}, got {env[:40]!r}"


def jobs() -> int:
    """Processes the check and the build may use (>= 1): ``CADGEN_JOBS`` when set (1: one
    process, no forks), else the CPUs this process may run on. A bad value (refused by the CLI
    first) counts as 1 here, for a script that sets it wrong: one process, the same results."""
    env = os.environ.get("CADGEN_JOBS", "").strip()
    if env:
        return int(env) if jobs_error() is None else 1
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)

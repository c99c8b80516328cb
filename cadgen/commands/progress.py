"""Progress of the long commands (build, check, report) on stderr: a tqdm bar on a terminal,
one line per stage otherwise (a log, CI), nothing with ``--quiet``.

A stage reporter is the callable ``progress(stage, done, total)`` the API's long functions
take (``cadgen.build(..., progress=)``, ``cadgen.check(..., progress=)``): ``stage`` names the
step ("parts", "assembly", "files", "meshes", "motion", "verdicts"), ``done`` of ``total``
its units (parts, poses; total 0 for a step without units). Light at import time (tqdm is
imported when a bar is first drawn).
"""
from __future__ import annotations

import sys
import time

#: units shown for the stages
UNITS = {"parts": "file", "motion": "pose", "files": "file"}


class Stages:
    """The reporter for one command; ``close()`` ends its bar."""

    def __init__(self, name: str, *, quiet: bool = False, stream=None):
        self.name = name
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.bar = None
        self.stage = None
        self.t0 = time.perf_counter()
        self.t_stage = self.t0

    def __call__(self, stage: str, done: int = 0, total: int = 0) -> None:
        if self.quiet:
            return
        if stage != self.stage:
            self._end_stage()
            self.stage, self.t_stage = stage, time.perf_counter()
            if not self.tty:
                what = f" ({total} {UNITS.get(stage, 'step')}{'s' if total != 1 else ''})" if total else ""
                print(f"{self.name}: {stage}{what} ...", file=self.stream, flush=True)
        if self.tty:
            if self.bar is None:   # a bar for a stage with units, else a status line
                from tqdm import tqdm
                import shutil   # a pty of unknown width (0 columns) would hide the bar: 80 then
                self.bar = tqdm(total=total or None, desc=f"{self.name}: {stage}",
                                file=self.stream, unit=UNITS.get(stage, "step"), leave=False,
                                ncols=shutil.get_terminal_size((80, 24)).columns or 80,
                                nrows=shutil.get_terminal_size((80, 24)).lines or 24,
                                bar_format=None if total else "{desc} ... [{elapsed}]")
            self.bar.n = done
            self.bar.refresh()

    def _end_stage(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def close(self) -> None:
        self._end_stage()

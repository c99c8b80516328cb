"""Independent output stages of a build run beside the rest in forked child processes.

Once the solids exist, the drawings and the exploded view need nothing from the rest of the
build but those solids, the layout and the BOM. A forked child inherits them all (no pickling,
no second import of the CAD stack), writes its files into the part cache (atomically, as the
serial build does) and leaves with its exit status only; the parent meanwhile meshes and writes
the STEP, STL, cutting and nest files, then waits for the children. A child that fails in any
way (an exception, a signal, a crash) is known by its exit status alone: the parent then runs
the same stage itself, so an error surfaces exactly as in a serial build, and the files are the
same bytes either way (the same code writes them).

Forked only on Linux with more than one CPU, outside multiprocessing workers (a sweep's pool
already fills the cores), and unless ``CADGEN_JOBS=1``; else every stage runs in this process.
A child asks for SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``).

OCCT's default thread pool does not survive a fork: its worker threads stay in the parent, and
a child that hands them work waits for ever (build123d runs every boolean with
``SetRunParallel(True)``; a section's ``BOPAlgo_PaveFiller`` then waits on the pool). So a build
that forks first makes that pool with no worker threads (:func:`prepare`:
``OSD_ThreadPool.DefaultPool(1)``, before its first OCCT operation; OCCT then runs on the
calling thread, in the parent and in the children, the two cores being used by the processes
instead). Where the pool already existed (a process that used OCCT before its first build, or
a second build in one process after a serial one), it may have threads, and the build runs
serially.

Knows: processes, and OCCT's default thread pool. May import the standard library,
:mod:`cadgen.limits` (``CADGEN_JOBS``) and, in :func:`prepare`, OCP.
"""
from __future__ import annotations

import os
import sys
import time

from ..limits import jobs

__all__ = ["Job", "cancel", "enabled", "finish", "prepare", "start"]


def enabled() -> bool:
    """Whether :func:`start` forks (see the module's docstring)."""
    if not (sys.platform.startswith("linux") and hasattr(os, "fork")):
        return False
    if jobs() < 2:                       # CADGEN_JOBS=1, or one usable CPU
        return False
    import multiprocessing
    return multiprocessing.parent_process() is None


#: a child still running this long after :func:`finish` began to wait (at least WATCHDOG_MIN_S
#: seconds, or WATCHDOG_FACTOR times the parent's own work since the child started) is killed
#: and its stage run in the parent: the same bytes, later, and one warning line on stderr
WATCHDOG_MIN_S = 120.0
WATCHDOG_FACTOR = 20.0


class Job:
    """A stage started by :func:`start`: ``fn``, the child's pid (None: not forked) and when it
    started."""

    def __init__(self, fn):
        self.fn = fn
        self.pid: int | None = None
        self.t0 = time.monotonic()


def _die_with_parent() -> None:
    try:
        import ctypes
        import signal
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):     # pragma: no cover - no prctl
        pass


def prepare() -> bool:
    """Whether this build may fork: :func:`enabled`, and OCCT's default thread pool has no
    worker threads (made so here when it does not exist yet). Call it before the build's first
    OCCT operation; it imports OCP."""
    if not enabled():
        return False
    from OCP.OSD import OSD_ThreadPool
    return OSD_ThreadPool.DefaultPool_s(1).NbThreads() <= 1


def start(fn, fork: bool) -> Job:
    """Start ``fn()`` (no arguments, result unused) in a forked child when ``fork`` (the
    answer of :func:`prepare`); else :func:`finish` runs it."""
    job = Job(fn)
    if not fork:
        return job
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:                          # the child: run, report by the exit status only
        code = 1
        try:
            _die_with_parent()
            fn()
            code = 0
        except BaseException:             # noqa: BLE001 - the parent runs fn again and raises
            pass
        finally:
            os._exit(code)
    job.pid = pid
    return job


def finish(job: Job) -> None:
    """Wait for the job's child; when it was not forked, did not exit 0, or hung (the
    watchdog: :data:`WATCHDOG_MIN_S`, :data:`WATCHDOG_FACTOR`), run ``fn()`` here."""
    if job.pid is not None:
        pid, job.pid = job.pid, None
        wait = max(WATCHDOG_MIN_S, WATCHDOG_FACTOR * (time.monotonic() - job.t0))
        try:
            status = _wait(pid, wait)
        except BaseException:             # interrupted: the child goes too
            _kill(pid)
            raise
        if status is None:
            _kill(pid)
            print(f"cadgen: a forked build stage was still running {wait:.0f} s later; it ran "
                  "here instead", file=sys.stderr)
        elif os.waitstatus_to_exitcode(status) == 0:
            return
    job.fn()


def _wait(pid: int, timeout: float) -> int | None:
    """The child's wait status, or None when it is still running after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    nap = 0.002
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return status
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        time.sleep(min(nap, left))
        nap = min(nap * 2, 0.05)


def cancel(job: Job) -> None:
    """End the job's child, if any, and reap it (the build failed meanwhile)."""
    if job.pid is not None:
        pid, job.pid = job.pid, None
        _kill(pid)


def _kill(pid: int) -> None:
    import signal
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except OSError:
        pass

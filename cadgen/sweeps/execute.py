"""Where a sweep's batches run: in this process, on a local process pool (workers forked from a
fork server, single-threaded numeric libraries) or on a Dask distributed cluster.

Knows the pool, the fork server's preload, the workers' environment, how workers end with the
sweep that started them (:func:`watch_parent`) and Dask addresses; not
what a batch does (:func:`cadgen.sweeps.batch.run_batch`) nor what is done with its records.

Imports: the sweep's batch and records, the ground floor (errors); ``distributed`` only with a
scheduler.
"""
from __future__ import annotations

import contextlib
import importlib.util
import os
import uuid
from importlib.machinery import PathFinder
from typing import Any, Callable

from ..errors import DesignError
from .batch import run_batch
from .records import error_text

__all__ = ["HEAVY_PRELOAD", "LIGHT_PRELOAD", "THREAD_VARS", "missing_modules", "worker_env",
           "local_executor", "check_address", "probe_address", "watch_parent", "run_tasks"]

#: what the fork server imports before it forks workers for analyze-only batches: the module of
#: the function they run (and, by import, the sweep package and what it imports)
LIGHT_PRELOAD = [run_batch.__module__]
#: what the fork server imports before it forks workers for build/check variants: importing
#: the CAD stack starts no OpenCascade threads, so forking after it is safe, and each worker then
#: starts in milliseconds instead of seconds (no bytecode is cached on this machine). The fork
#: server skips a name it cannot import without a word, so :func:`local_executor` refuses a name
#: that names no module (a module renamed by a refactoring)
HEAVY_PRELOAD = [run_batch.__module__, "cadgen.export.pipeline", "cadgen.validation",
                 "build123d", "trimesh", "manifold3d", "fcl"]

#: thread-count variables set to 1 for pool workers
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
               "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


def missing_modules(names) -> list[str]:
    """The names among ``names`` that no module has, found without importing any of them (no
    package's ``__init__`` runs: a top-level name is looked up by the import system's finders,
    then each submodule in its parent's folders)."""
    missing = []
    for name in names:
        parts = name.split(".")
        spec = importlib.util.find_spec(parts[0])
        for i in range(1, len(parts)):
            if spec is None or spec.submodule_search_locations is None:
                spec = None
                break
            spec = PathFinder.find_spec(".".join(parts[:i + 1]), spec.submodule_search_locations)
        if spec is None:
            missing.append(name)
    return missing


@contextlib.contextmanager
def worker_env():
    """Temporarily set the thread-count variables to 1 (a user's own settings are kept)."""
    saved = {k: os.environ.get(k) for k in THREAD_VARS}
    for k in THREAD_VARS:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def local_executor(jobs: int, heavy: bool = False):
    """A process pool whose workers are not forked from this process: once OpenCascade has run
    here (a build or check in-process), its thread pool's locks would be copied into a forked
    child without the threads behind them, and the child's first build hangs. A fork server is a
    fresh single-threaded process (preloading :data:`LIGHT_PRELOAD`, or :data:`HEAVY_PRELOAD`
    for build/check) that forks the workers; spawn where there is no fork server.
    ModuleNotFoundError if a preload name names no module."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    if "forkserver" in mp.get_all_start_methods():
        preload = HEAVY_PRELOAD if heavy else LIGHT_PRELOAD
        missing = missing_modules(preload)
        if missing:
            raise ModuleNotFoundError(f"fork-server preload: no module named {', '.join(missing)} "
                                      f"(update cadgen.sweeps.execute.HEAVY_PRELOAD)")
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(preload)
    else:   # pragma: no cover - Windows, macOS without fork server
        ctx = mp.get_context("spawn")
    return ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=watch_parent,
                               initargs=(os.getpid(),))


def watch_parent(pid: int) -> None:
    """A pool worker's initializer: exit when the process ``pid`` (the sweep that started the
    pool) is gone, however it died (kill -9 included).

    A worker's parent is the fork server, not the sweep, and every worker holds the write ends
    of its queues, of the fork server's alive pipe and of the resource tracker's pipe; so after
    a kill -9 of the sweep nothing would ever tell them, and the fork server and the tracker
    wait for the workers. A daemon thread waits on a pidfd of the sweep (Linux; a poll of the
    pid every 0.2 s elsewhere) and ends the worker with ``os._exit``; then the fork server and
    the resource tracker see their pipes close and exit too. On Linux the worker also asks for
    SIGKILL should its own parent (the fork server) die (``prctl(PR_SET_PDEATHSIG)``)."""
    import threading
    _pdeathsig()

    def wait() -> None:
        try:
            fd = os.pidfd_open(pid)
        except (AttributeError, OSError):
            fd = None
        if fd is not None:
            import select
            select.select([fd], [], [])
        else:   # pragma: no cover - no pidfd (not Linux >= 5.3)
            import time
            while True:
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                except OSError:
                    pass
                time.sleep(0.2)
        os._exit(70)

    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        os._exit(70)
    threading.Thread(target=wait, name="cadgen-parent-watch", daemon=True).start()


def _pdeathsig() -> None:
    """prctl(PR_SET_PDEATHSIG, SIGKILL) on Linux (nothing elsewhere)."""
    import sys
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)    # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):   # pragma: no cover
        pass


def check_address(address: str) -> tuple[str, str, int | None]:
    """A Dask scheduler address checked up front, without connecting: a scheme distributed has
    a backend for (tcp, tls, ws, wss, ucx, inproc), a host, and a port in 1..65535 (distributed
    itself would wait out its connect timeout on a bad port). Returns (scheme, host, port);
    DesignError naming ``--scheduler``."""
    from distributed.comm.addressing import parse_address, parse_host_port
    from distributed.comm.registry import backends
    try:
        if not isinstance(address, str) or not address.strip() or any(c.isspace() for c in address):
            raise ValueError("an address is SCHEME://HOST:PORT without spaces")
        scheme, loc = parse_address(address)
        if scheme not in backends:
            raise ValueError(f"unknown scheme {scheme!r} (use {', '.join(sorted(backends))}, "
                             f"e.g. tcp://HOST:8786)")
        if scheme == "inproc":
            return scheme, loc, None
        host, port = parse_host_port(loc)
        if not host:
            raise ValueError("no host")
        if port is None:
            raise ValueError("no port (e.g. tcp://HOST:8786)")
        port = int(port)
        if not 1 <= port <= 65535:
            raise ValueError(f"the port must be in 1..65535, got {port}")
    except (ValueError, TypeError) as exc:
        raise DesignError("--scheduler", f"not a scheduler address {address!r}: {exc}") from None
    return scheme, host, port


def probe_address(address: str, timeout: float) -> None:
    """Fail fast on a TCP or TLS scheduler nobody listens at: one plain connection attempt (a
    refused port answers at once, where distributed would retry until its timeout)."""
    import socket
    scheme, host, port = check_address(address)
    if scheme not in ("tcp", "tls") or port is None:
        return
    try:
        with socket.create_connection((host.strip("[]"), port), timeout=timeout):
            pass
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise DesignError("--scheduler", f"cannot connect to {address!r}: {why}") from None


def run_tasks(tasks: list[dict], *, jobs: int, scheduler: str | None, connect_timeout: float = 20.0,
              on_done: Callable[[dict, list[dict] | BaseException], None]) -> None:
    """Run tasks in-process (jobs 1), on a local process pool, or on a Dask cluster; on_done(task,
    records or the exception that lost the whole task) for each as it finishes."""
    if scheduler:
        try:
            from distributed import Client, as_completed
        except ImportError:   # pragma: no cover
            raise DesignError("--scheduler", "needs the 'distributed' package (pip install distributed)") from None
        probe_address(scheduler, connect_timeout)
        try:
            client = Client(scheduler, timeout=f"{connect_timeout}s", set_as_default=False)
        except Exception as exc:   # noqa: BLE001 - OSError, TimeoutError, ValueError for bad addresses
            raise DesignError("--scheduler", f"cannot connect to {scheduler!r}: {error_text(exc)}") from None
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
    with local_executor(min(jobs, len(tasks)), heavy=heavy) as ex:
        # one process per core: the workers' numeric libraries must not each start a thread per
        # core as well (measured: 2 workers with threaded BLAS/numba/OpenMP ran 0.63x of one
        # process; single-threaded, 1.6x). The fork server and its workers inherit this
        # environment when they start on the first submit; this process's own libraries are
        # already loaded and keep their threads.
        with worker_env():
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

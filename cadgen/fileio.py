"""Files and folders as cadgen writes them: whole or not at all, with the modes the umask gives,
and temporaries that name their owner so that a later run can clean up after a killed one.

Knows: atomic writes (:func:`atomic_write`: a unique temporary sibling, then one rename), the
modes of new files and folders (``0o666 & ~umask``, ``0o777 & ~umask``: ``mkstemp`` and
``mkdtemp`` make 0600 / 0700, which a rename would carry into the outputs), owner tags of
temporaries (``<pid>@<host>``) and whether their owner is dead, the removal of such leftovers,
and the rules for an output folder (:func:`ensure_dir`, :func:`refuse_symlink`). Imports the
ground floor (:mod:`cadgen.errors`) only.
"""
from __future__ import annotations

import os
import re
import shutil
import socket
import tempfile
import uuid
from pathlib import Path

__all__ = ["atomic_write", "current_umask", "file_mode", "dir_mode", "owner_tag", "owner_dead",
           "temp_sibling", "make_temp_dir", "named", "remove_stale", "ensure_dir", "refuse_symlink", "design_folder", "read_json",
           "TAG_RE"]

#: ``.<pid>@<host>.`` inside a temporary's name (host: letters, digits and '-')
TAG_RE = re.compile(r"\.(?P<pid>\d+)@(?P<host>[A-Za-z0-9-]+)\.")


def current_umask() -> int:
    """The process's umask, read without changing it where the system tells it (Linux's
    /proc/self/status: no window in which another thread would create files with umask 0)."""
    try:
        with open("/proc/self/status", "rb") as fh:
            for line in fh:
                if line.startswith(b"Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)          # elsewhere: set and restore
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode a plain ``open(path, "w")`` gives a new file: ``0o666 & ~umask``."""
    return 0o666 & ~current_umask()


def dir_mode() -> int:
    """The mode ``mkdir`` gives a new folder: ``0o777 & ~umask``."""
    return 0o777 & ~current_umask()


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname() or "host")[:60] or "host"


def owner_tag() -> str:
    """``<pid>@<host>``: who owns a temporary (see :func:`owner_dead`)."""
    return f"{os.getpid()}@{_host()}"


def owner_dead(name: str) -> bool:
    """Whether the temporary ``name`` (with an owner tag) belongs to a process of this host that
    no longer runs. Unknown owners (no tag, another host, a live or foreign pid) are not dead:
    a concurrent build's temporaries are never taken for leftovers."""
    m = TAG_RE.search(name)
    if m is None or m.group("host") != _host():
        return False
    pid = int(m.group("pid"))
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except (PermissionError, OverflowError, OSError):
        return False
    return False


def temp_sibling(path: str | Path) -> Path:
    """A unique temporary sibling of ``path`` naming its owner (``.<name>.<pid>@<host>.<rand>.tmp``)."""
    path = Path(path)
    return path.with_name(f".{path.name}.{owner_tag()}.{uuid.uuid4().hex[:8]}.tmp")


def atomic_write(path: str | Path, data: bytes | str) -> None:
    """Write ``data`` (str as UTF-8) to ``path`` through a unique temporary file in the same
    folder, then rename it into place. The file gets the mode ``open`` would give it (the
    umask's), not mkstemp's 0600; the temporary file is removed if anything fails (a full
    disk included)."""
    path = Path(path)
    if not path.parent.is_dir():
        path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{owner_tag()}.", suffix=".tmp")
    try:
        if hasattr(os, "fchmod"):
            os.fchmod(fd, file_mode())
        else:   # pragma: no cover - Windows before Python 3.13
            os.chmod(tmp, file_mode())
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            named(exc, path)
        raise


def named(exc: OSError, path: str | Path) -> OSError:
    """``exc`` with ``path`` as its file name when it names none (a failed write, ENOSPC, says
    no path by itself); the error messages name the path from it."""
    if getattr(exc, "filename", None) is None:
        try:
            exc.filename = str(path)
        except AttributeError:   # pragma: no cover
            pass
    return exc


def make_temp_dir(parent: str | Path, prefix: str) -> Path:
    """A new unique folder ``<parent>/<prefix>.<pid>@<host>.<rand>`` with the umask's mode
    (mkdtemp makes 0700, which the rename into place would keep)."""
    d = Path(tempfile.mkdtemp(dir=parent, prefix=f"{prefix}.{owner_tag()}."))
    os.chmod(d, dir_mode())
    return d


def remove_stale(folder: str | Path, *, prefixes: tuple[str, ...] = (".build-",),
                 tmp_files: bool = True) -> list[Path]:
    """Remove the leftovers of killed runs in ``folder`` (not below it): folders whose name
    starts with one of ``prefixes`` and ``*.tmp`` files, each only when its owner tag names a
    dead process of this host. Returns what was removed; errors are ignored (a leftover that
    cannot be removed now is tried again next time)."""
    gone = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return gone
    for e in entries:
        n = e.name
        is_tmp = tmp_files and n.endswith(".tmp") and n.startswith(".")
        if not (is_tmp or n.startswith(prefixes)) or not owner_dead(n):
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path)
            else:
                os.unlink(e.path)
            gone.append(Path(e.path))
        except OSError:
            pass
    return gone


def ensure_dir(path: str | Path, key: str = "-o") -> Path:
    """``path`` as an existing folder (made if missing, with its parents); a DesignError naming
    ``key`` and the path when it is a file, a dangling link or cannot be made."""
    from .errors import DesignError
    p = Path(path)
    if p.is_dir():
        return p
    if p.is_symlink():
        raise DesignError(key, f"{str(p)!r} is a symbolic link to a missing folder")
    if p.exists():
        raise DesignError(key, f"{str(p)!r} exists and is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise DesignError(key, f"{str(p)!r}: a parent of it is not a folder") from None
    except NotADirectoryError:
        raise DesignError(key, f"{str(p)!r}: a parent of it is not a folder") from None
    except OSError as exc:
        raise DesignError(key, f"cannot make the folder {str(p)!r}: {exc.strerror}") from None
    return p


def refuse_symlink(path: str | Path) -> Path:
    """``path`` unless it is a symbolic link: cadgen replaces a design's output folder whole and
    must not write through a link into its target (DesignError naming the path)."""
    from .errors import DesignError
    p = Path(path)
    if p.is_symlink():
        raise DesignError(str(p), "is a symbolic link: cadgen replaces this folder whole and does "
                                  "not write through links (remove the link, or give -o a real folder)")
    return p


def design_folder(out: str | Path, name: str) -> Path:
    """``out/<name>`` for a design's outputs: ``out`` made a folder if missing
    (:func:`ensure_dir`), ``out/<name>`` refused when it is a symbolic link
    (:func:`refuse_symlink`) or exists and is not a folder (DesignError naming the path)."""
    from .errors import DesignError
    folder = refuse_symlink(ensure_dir(out) / name)
    if folder.exists() and not folder.is_dir():
        raise DesignError(str(folder), "exists and is not a folder (cadgen writes a design's "
                                       "outputs into the folder <out>/<name>/)")
    return folder


def read_json(path: str | Path):
    """The JSON value in the file ``path`` (an earlier command's output read back); a file that
    is not JSON (torn, edited) is a DesignError naming the path, not a traceback."""
    import json

    from .errors import DesignError
    p = Path(path)
    try:
        return json.loads(p.read_bytes())
    except (ValueError, UnicodeDecodeError) as exc:
        raise DesignError(str(p), f"is not valid JSON ({exc}); run the command that writes it "
                                  f"again") from None

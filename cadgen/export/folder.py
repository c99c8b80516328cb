"""A design's output folder ``out/<name>/`` replaced whole by a build: what a rebuild keeps of
other commands' results, the swap in two renames, and the leftovers of killed builds.

The rules (docs/outputs.md): what :data:`KEEP_ON_REBUILD` names is hard-linked into the new,
complete folder, so the old one is never changed before the swap; the swap is two renames, the
first undone should the second fail; ``.build-*`` and ``.old-*`` folders and ``*.tmp`` files
carry their owner (``<pid>@<host>``) and are cleaned, once that owner is dead, by the next run
(an ``.old-`` folder renamed back when its place is empty).

Knows: folders, renames and links only; not what a build writes. May import the ground floor
(:mod:`cadgen.fileio`).
"""
from __future__ import annotations

import errno
import os
import re
import shutil
import stat
import uuid
from pathlib import Path

from ..fileio import owner_dead, owner_tag, refuse_symlink, remove_stale

__all__ = ["KEEP_ON_REBUILD", "swap_in", "clean_leftovers", "hook"]

#: entries of out/<name>/ that a rebuild keeps (a sweep's variants live in their own folders);
#: check and report outputs describe the previous parts and are replaced by the rebuild
KEEP_ON_REBUILD = ("sweep",)


def hook(stage: str) -> None:
    """Tests only: ``CADGEN_TEST_HOOK=<stage>:<action>`` stops a build at a named stage
    (action ``kill``: SIGKILL this process; ``raise``: an OSError, as a full disk would)."""
    want = os.environ.get("CADGEN_TEST_HOOK")
    if not want or not want.startswith(stage + ":"):
        return
    action = want.split(":", 1)[1]
    if action == "kill":
        import signal
        os.kill(os.getpid(), signal.SIGKILL)
    if action == "raise":
        raise OSError(errno.ENOSPC, "No space left on device (CADGEN_TEST_HOOK)", stage)


_OLD_RE = re.compile(r"^\.old-(?P<name>[A-Za-z0-9_-]+)\.\d+@[A-Za-z0-9-]+\.[0-9a-f]+$")


def _link_tree(src: Path, dst: Path) -> None:
    """Make ``dst`` a copy of the tree ``src`` by hard links (files), new links (symbolic links,
    not followed) and folders of the same mode; a file that cannot be hard-linked (another file
    system, no hard links) is copied. Entries already in ``dst`` are kept."""
    if src.is_symlink():
        if not dst.is_symlink() and not dst.exists():
            os.symlink(os.readlink(src), dst)
        return
    if not dst.exists():
        os.mkdir(dst)
        os.chmod(dst, stat.S_IMODE(src.stat().st_mode))
    for e in os.scandir(src):
        s, d = Path(e.path), dst / e.name
        if e.is_symlink():
            if not d.is_symlink() and not d.exists():
                os.symlink(os.readlink(s), d)
        elif e.is_dir(follow_symlinks=False):
            _link_tree(s, d)
        elif not d.exists():
            try:
                os.link(s, d, follow_symlinks=False)
            except FileExistsError:
                pass
            except OSError:
                shutil.copy2(s, d)


def _carry_over(src: Path, dst: Path) -> None:
    """Link what :data:`KEEP_ON_REBUILD` names from the folder ``src`` into ``dst`` (the
    results of other commands survive a rebuild; ``src`` is not changed)."""
    for keep in KEEP_ON_REBUILD:
        s = src / keep
        if s.is_symlink() or s.exists():
            _link_tree(s, dst / keep)


def swap_in(tmpdir: Path, final: Path, out: Path, name: str) -> None:
    """Put the finished ``tmpdir`` in the place of ``final``.

    What :data:`KEEP_ON_REBUILD` names (a sweep's results) is hard-linked into ``tmpdir`` first:
    the old folder is never changed before the swap, so a failure or a kill at any point leaves
    it whole. The swap is two renames (``final`` -> ``.old-<name>.<owner>.<rand>``, ``tmpdir`` ->
    ``final``); should the second fail, the first is undone. Files that another process added
    to the kept entries between the linking and the swap are linked over from the old folder
    before it is removed; so is what a concurrent build of the same design put in place
    meanwhile (its folder is moved aside like the old one, and the rename tried again). A kill between the two renames leaves the old folder under its
    ``.old-`` name, which the next run renames back (:func:`clean_leftovers`)."""
    refuse_symlink(final)
    if final.exists():
        _carry_over(final, tmpdir)
    hook("carried-over")
    olds: list[Path] = []        # what stood at ``final`` (ours, or a concurrent build's)
    for _attempt in range(20):
        if final.exists() or final.is_symlink():
            refuse_symlink(final)
            old = out / f".old-{name}.{owner_tag()}.{uuid.uuid4().hex[:8]}"
            try:
                os.rename(final, old)
                olds.append(old)
            except FileNotFoundError:     # a concurrent build moved it away first
                pass
        try:
            hook("between-renames")
            os.rename(tmpdir, final)
        except BaseException as exc:
            if (isinstance(exc, OSError) and exc.errno in (errno.ENOTEMPTY, errno.EEXIST)
                    and (final.exists() or final.is_symlink())):
                continue                   # a concurrent build swapped its folder in: again
            if olds and not (final.exists() or final.is_symlink()):
                os.rename(olds.pop(), final)   # undo: the old folder is back, whole
            raise                          # (any other .old- is merged by the next run)
        break
    else:   # pragma: no cover - twenty concurrent builds of one design won each round
        raise OSError(errno.EBUSY, "concurrent builds kept replacing the folder", str(final))
    for old in olds:
        try:
            _carry_over(old, final)        # what was added meanwhile, or missed by a race
        except OSError:
            continue                       # kept: the next run merges it (clean_leftovers)
        shutil.rmtree(old, ignore_errors=True)


def clean_leftovers(out: Path) -> list[Path]:
    """Leftovers of killed builds in ``out``: ``.build-*`` folders and ``*.tmp`` files whose
    owner process (of this host) is dead are removed; an ``.old-<name>`` folder of a dead
    owner is renamed back to ``<name>`` when that is missing (a kill between the two renames
    of the swap), else what it keeps is linked into ``<name>`` and it is removed. Temporaries
    of a live process (a concurrent build) are never touched. Returns what was removed."""
    gone = remove_stale(out, prefixes=(".build-",))
    try:
        entries = [e.name for e in os.scandir(out) if e.name.startswith(".old-")]
    except OSError:
        return gone
    for n in entries:
        m = _OLD_RE.match(n)
        if m is None or not owner_dead(n):
            continue
        old, final = out / n, out / m.group("name")
        try:
            if not (final.exists() or final.is_symlink()):
                os.rename(old, final)
                continue
            if final.is_dir() and not final.is_symlink():
                _carry_over(old, final)
            shutil.rmtree(old)
            gone.append(old)
        except OSError:
            pass
    return gone

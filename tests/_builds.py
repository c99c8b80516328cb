"""One build per design per test session, shared by test_parts.py and test_build.py, and one
part cache per test process that other output folders may link to (:func:`shared_cache`)."""
import functools
import os
import tempfile
from pathlib import Path

from cadgen.design.schema import load_design

from conftest import DESIGNS

_ROOT = Path(tempfile.mkdtemp(prefix="cadgen-build-"))
BY_NAME = {p.stem: p for p in DESIGNS}


@functools.lru_cache(maxsize=None)
def built(stem: str):
    """(design, BuildResult, out folder) of designs/<stem>.toml, all formats."""
    from cadgen.export.pipeline import build
    d = load_design(BY_NAME[stem])
    out = _ROOT / "out"
    res = build(d, out)
    return d, res, out


@functools.lru_cache(maxsize=None)
def shapes(stem: str):
    """{item name: (Item, build123d Part)} from the build's cache."""
    from cadgen.export.pipeline import PartCache
    d, res, out = built(stem)
    pc = PartCache(out / ".cache")
    return {it.name: (it, pc.shape(it)) for it in res.items}


def shared_cache(out: Path) -> Path:
    """``out`` with ``out/.cache`` a link to this test process's part cache (the one
    :func:`built` fills), as a sweep links its variants' folders: a test whose subject is not
    the cache itself reuses the parts other tests built (the cache is keyed by spec and code,
    so a changed part is still built). Returns ``out``."""
    target = _ROOT / "out" / ".cache"
    target.mkdir(parents=True, exist_ok=True)
    out.mkdir(parents=True, exist_ok=True)
    link = out / ".cache"
    if not (link.is_symlink() or link.exists()):
        os.symlink(target, link, target_is_directory=True)
    return out

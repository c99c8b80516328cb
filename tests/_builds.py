"""One build per design per test session, shared by test_parts.py and test_build.py."""
import functools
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

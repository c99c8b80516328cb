"""A part cache that verifies what it reads (issue 14): a truncated STL or STEP, a wrong or
truncated props.json, a truncated BREP in ``out/.cache`` is rebuilt with a warning naming the
file, never copied into the output nor hashed into the manifest, and never a traceback.

The truth each test compares with is computed another way: a fresh build into an empty cache
(the same bytes; STEP timestamps are fixed), trimesh's own reading of the shipped STL, and the
volumes measured from the solid."""
import hashlib
import json
import os
import shutil

import pytest

pytest.importorskip("build123d")

from cadgen.cli import main
from cadgen.export.cache import SEAL_SUFFIX, seal, verify
from cadgen.export.pipeline import build

from _builds import built
from conftest import ROOT

HOEKEN = ROOT / "designs" / "hoeken.toml"


@pytest.fixture
def out(tmp_path):
    """An output folder with a private copy of hoeken's cache entries (tests corrupt them)."""
    d, res, shared = built("hoeken")
    o = tmp_path / "out"
    for it in res.items:
        shutil.copytree(shared / ".cache" / "parts" / it.hash, o / ".cache" / "parts" / it.hash)
    return o


def _entry(out, name="crank"):
    d, res, _ = built("hoeken")
    it = next(i for i in res.items if i.name == name)
    return it, out / ".cache" / "parts" / it.hash


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_verify_tells_missing_unsealed_corrupt_and_good(tmp_path):
    f = tmp_path / "part.stl"
    assert verify(f) == "missing"
    f.write_bytes(b"solid x\nendsolid x\n")
    assert verify(f) == "unsealed"
    h = seal(f)
    assert h == hashlib.sha256(f.read_bytes()).hexdigest() and verify(f) is None
    f.write_bytes(b"solid y\nendsolid y\n")            # same size, other bytes
    assert verify(f) == "corrupt"
    f.write_bytes(b"solid x\n")                        # truncated
    assert verify(f) == "corrupt"
    (tmp_path / ("part.stl" + SEAL_SUFFIX)).write_text("garbage")
    assert verify(f) == "corrupt"


@pytest.mark.parametrize("fname, fmt", [("part-{mk}.stl", "stl"), ("part.step", "step")])
def test_a_truncated_cached_file_is_rebuilt_not_shipped(fname, fmt, out, capsys):
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    mk = f"{d.checks.mesh_linear:g}-{d.checks.mesh_angular_deg:g}"
    f = entry / fname.format(mk=mk)
    good = f.read_bytes()
    f.write_bytes(good[: len(good) // 3])              # a torn CI cache restore
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", fmt]) == 0
    printed = capsys.readouterr().out
    assert f"warning: {f}: corrupt cache entry" in printed
    shipped = out / d.name / fmt / f"{it.name}.{fmt}"
    assert len(shipped.read_bytes()) > len(good) // 2   # rebuilt, not the torn file
    man = json.loads((out / d.name / "manifest.json").read_text())
    assert man["files"][f"{fmt}/{it.name}.{fmt}"]["sha256"] == _sha(shipped)
    assert f.read_bytes() == shipped.read_bytes() and verify(f) is None  # the entry is whole again
    # (made from the BREP read back, the file need not be byte-equal to the first build's)
    if fmt == "stl":
        import trimesh
        m = trimesh.load(shipped)
        assert m.is_watertight and m.volume == pytest.approx(it.props["volume"], rel=2e-3)
    else:
        from build123d import import_step
        assert import_step(str(shipped)).volume == pytest.approx(it.props["volume"], rel=1e-6)


def test_wrong_props_give_no_negative_mass(out, capsys):
    """Before: a props.json with a negative volume went into the BOM as a negative mass."""
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    pf = entry / "props.json"
    props = json.loads(pf.read_text())
    props["volume"] = -props["volume"]
    pf.write_text(json.dumps(props))
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "stl"]) == 0
    assert f"{pf}: corrupt cache entry" in capsys.readouterr().out
    bom = json.loads((out / d.name / "bom.json").read_text())
    assert all(r["mass_g"] > 0 for r in bom["items"])
    assert json.loads(pf.read_text())["volume"] == pytest.approx(it.props["volume"], rel=1e-9)
    # even with a matching seal (the file and its seal both rewritten), a negative volume is no
    # solid's and is measured again
    props["volume"] = -abs(props["volume"])
    pf.write_text(json.dumps(props))
    seal(pf)
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "stl"]) == 0
    assert "not the properties of a sound solid" in capsys.readouterr().out
    assert json.loads(pf.read_text())["volume"] > 0


@pytest.mark.parametrize("victim", ["props.json", "part.brep"])
def test_a_truncated_props_or_brep_is_no_traceback(victim, out, capsys):
    """Before: json.loads / import_brep of a truncated file raised out of cadgen build."""
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    f = entry / victim
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    if victim == "part.brep":
        seal(f)                                # a torn write sealed: caught by the reader too
        (entry / "part.step").unlink()         # so that the solid is needed
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "step"]) == 0
    assert f"{f}: corrupt cache entry" in capsys.readouterr().out
    from build123d import import_step
    back = import_step(str(out / d.name / "step" / f"{it.name}.step"))
    assert back.volume == pytest.approx(it.props["volume"], rel=1e-6)


def test_check_reads_a_corrupt_mesh_by_rebuilding_it(out, caplog):
    """The check's meshes come from the same cache (part-<key>.npz): a torn one is rebuilt
    with a warning on the cadgen.cache logger, not loaded."""
    from cadgen.export.pipeline import part_meshes
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    npz = next(entry.glob("part-*.npz"))
    npz.write_bytes(npz.read_bytes()[:100])
    with caplog.at_level("WARNING", logger="cadgen.cache"):
        meshes = part_meshes(d, out=out)
    assert f"{npz}: corrupt cache entry" in caplog.text
    v, f = meshes[it.name]
    import trimesh
    assert trimesh.Trimesh(v, f).volume == pytest.approx(it.props["volume"], rel=2e-3)


def test_an_unsealed_entry_is_rebuilt_silently(out, capsys):
    """A file without its seal (its writer was killed between the two writes) is not trusted,
    but it is no corruption either: rebuilt without a warning."""
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    stl = next(entry.glob("part-*.stl"))
    os.unlink(stl.with_name(stl.name + SEAL_SUFFIX))
    stl.write_bytes(b"torn")
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "stl"]) == 0
    assert "corrupt" not in capsys.readouterr().out
    assert verify(stl) is None and stl.stat().st_size > 1000


def test_a_full_disk_while_caching_leaves_no_temporary(out, monkeypatch, capsys):
    """Every cache writer (atomic_write, the STEP and BREP exporters' temporaries) removes its
    temporary when the rename into place fails, and the error is one line naming the path."""
    import errno

    import cadgen.fileio as fileio
    d, res, shared = built("hoeken")
    it, entry = _entry(out)
    (entry / "part.step").unlink()

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device", str(dst))
    monkeypatch.setattr(fileio.os, "replace", full)     # the STEP writer renames through atomic_write
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "step", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "part.step" in err and "No space left" in err, err
    os.unlink(entry / "props.json")
    assert main(["build", str(HOEKEN), "-o", str(out), "--format", "stl", "-q"]) == 2
    assert "props.json" in capsys.readouterr().err
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")]

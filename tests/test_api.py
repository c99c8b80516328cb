"""The public API: the script in docs/api.md runs as written, and the API equals the CLI."""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import cadgen
from cadgen.cli import main
from cadgen.errors import DesignError

ROOT = Path(__file__).resolve().parents[1]


def _doc_script() -> str:
    text = (ROOT / "docs" / "api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "docs/api.md should hold exactly one python example"
    return blocks[0]


def test_api_doc_script_runs(tmp_path):
    """The documented variant script, run in a copy of the repository's designs."""
    (tmp_path / "designs").mkdir()
    (tmp_path / "designs" / "hoeken.toml").write_text((ROOT / "designs" / "hoeken.toml").read_text())
    p = subprocess.run([sys.executable, "-c", _doc_script()], cwd=tmp_path, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert [ln.split(":")[0] for ln in lines] == ["hoeken-c19", "hoeken-c20", "hoeken-c21"]
    for crank, line in zip((19, 20, 21), lines):
        folder = tmp_path / "out" / "variants" / f"hoeken-c{crank}"
        check = json.loads((folder / "check.json").read_text())
        assert line.endswith("PASS" if check["passed"] else "FAIL")
        assert (folder / "bom.json").is_file() and any(folder.glob("stl/*.stl"))
        # the printed figures are the analysis the CLI gives for the same overrides
        st = json.loads(subprocess.run(
            [sys.executable, "-m", "cadgen.cli", "analyze", str(ROOT / "designs" / "hoeken.toml"),
             "--json", "--set", f"linkage.crank={crank}"], capture_output=True, text=True,
            check=True).stdout)["straightness"]
        assert f"straightness {st['zone_width']:.4f} mm over {st['stroke']:.2f} mm" in line


def test_analyze_api_equals_cli(capsys):
    rc = main(["analyze", str(ROOT / "designs" / "hoeken.toml"), "--json", "--at", "120"])
    assert rc == 0
    cli = json.loads(capsys.readouterr().out)
    d = cadgen.load_design(ROOT / "designs" / "hoeken.toml")
    api = cadgen.analyze(d, at=[120]).to_dict()
    api["envelope"] = cadgen.envelope(d)          # the CLI adds the envelope and the warnings
    api["warnings"] = cadgen.design_warnings(d)
    assert json.loads(json.dumps(api)) == cli


def test_build_rejects_unknown_format(tmp_path):
    d = cadgen.load_design(ROOT / "designs" / "hoeken.toml")
    with pytest.raises(DesignError, match="unknown format 'obj'"):
        cadgen.build(d, tmp_path, formats=["stl", "obj"])
    assert not any(tmp_path.iterdir())


def test_public_names():
    for name in ("load_design", "analyze", "load_spec", "synthesize", "build", "check", "report",
                 "sweep", "to_cadquery"):
        assert callable(getattr(cadgen, name)), name


def test_api_formats_are_the_export_formats():
    from cadgen.export import FORMATS
    assert cadgen.FORMATS == FORMATS

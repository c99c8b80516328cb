"""The environment has exactly one OpenCascade binding, and both CAD libraries import on it;
`cadgen analyze` loads no CAD or mesh library."""
import importlib.metadata as md
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_exactly_one_ocp_distribution():
    names = sorted({(d.metadata["Name"] or "").lower() for d in md.distributions()})
    ocp = [n for n in names if n in ("cadquery-ocp", "cadquery-ocp-novtk", "ocp")
           or (n.startswith("cadquery-ocp") and n not in ("cadquery-ocp-proxy", "cadquery-ocp-stubs"))]
    assert ocp == ["cadquery-ocp"], ocp
    # and one OCP package folder owner
    owners = [d.metadata["Name"] for d in md.distributions()
              if any(str(f).startswith("OCP/") for f in (d.files or []))]
    assert len(owners) == 1, owners


def test_build123d_and_cadquery_share_the_ocp():
    code = ("import build123d, cadquery, OCP; from OCP.IVtkOCC import IVtkOCC_Shape; "
            "b = build123d.Box(1, 2, 3); c = cadquery.Workplane().box(1, 2, 3).val(); "
            "print(round(b.volume, 9), round(c.Volume(), 9))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["6.0", "6.0"]


def test_analyze_imports_no_cad_library():
    code = ("import sys; from cadgen.cli import main; rc = main(['analyze', 'designs/hoeken.toml', '--json', "
            "'--at', '180']); heavy = [m for m in ('build123d', 'OCP', 'cadquery', 'trimesh', 'manifold3d', "
            "'fcl', 'matplotlib') if m in sys.modules]; print('HEAVY', heavy, file=sys.stderr); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "HEAVY []" in r.stderr


def test_py_gearworks_is_a_dev_dependency_of_the_benchmarks_only():
    import re
    import tomllib
    py = tomllib.loads((ROOT / "pyproject.toml").read_text())

    def names(reqs):
        return {re.split(r"[=<>!~\[ ;]", r, maxsplit=1)[0].lower().replace("_", "-") for r in reqs}
    assert "py-gearworks" not in names(py["project"]["dependencies"])
    assert "py-gearworks" in names(py["dependency-groups"]["dev"])
    assert not [p for p in (ROOT / "cadgen").rglob("*.py") if "import py_gearworks" in p.read_text()]

"""analyze runs the minimum zone of a dense sample in a second thread: same result as serial."""
import json
from pathlib import Path

import cadgen
import cadgen.analysis.design_analysis as da

ROOT = Path(__file__).resolve().parents[2]


def test_threaded_zone_equals_serial(monkeypatch):
    d = cadgen.load_design(ROOT / "designs" / "hoeken.toml")
    n = da.PARALLEL_SAMPLES + 1
    threaded = json.dumps(cadgen.analyze(d, samples=n).to_dict())
    monkeypatch.setattr(da, "PARALLEL_SAMPLES", 10**9)
    serial = json.dumps(cadgen.analyze(d, samples=n).to_dict())
    assert threaded == serial
    assert json.loads(serial)["straightness"]["zone_width"] > 0

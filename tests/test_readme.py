"""The README's library example runs as written (at a test resolution) and says what it shows."""

import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_example_runs_and_its_comments_hold(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    code = re.search(r"## Using the library.*?```python\n(.*?)```", text, re.S).group(1)
    assert "scenarios.handshake(seed=0)" in code
    code = code.replace("scenarios.handshake(seed=0)", "scenarios.handshake(seed=0, resolution=45)")
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert (len(ns["sc"].a), len(ns["sc"].b)) == (22, 27)
    r = ns["result"]
    assert (len(r.a), len(r.b)) == (23, 23) and r.videos == (r.a, r.b)
    assert r.contact_gap.max() < 0.005 and len(r.segment_edits[0].posture.history) > 1
    assert r.segment_edits[0].ends[1].sources.shape == (13,)
    assert ns["report"]["total_frames"] == 23
    assert (tmp_path / "edited_a" / "video.json").exists()
    assert np.isfinite(ns["report"]["after"]["max_penetration_mm"])

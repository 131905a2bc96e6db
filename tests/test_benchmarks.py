"""A smoke run of the benchmarks, so that they do not rot (the timings are not checked)."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_benchmarks_quick_run_prints_writes_and_compares_a_table(tmp_path):
    out, old = tmp_path / "bench.json", tmp_path / "old.json"
    old.write_text(json.dumps({"rows": [{"name": "IK, 3-joint arm (per solve)", "seconds": 1.0}]}))
    proc = subprocess.run([sys.executable, "-m", "benchmarks", "--quick", "--json", str(out),
                           "--compare", str(old)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    names = " ".join(r["name"] for r in rows)
    for part in ("skinning", "position ICP", "IK", "edit_pair handshake", "widget update",
                 "scaling"):
        assert part in names
    assert all(r["seconds"] > 0 for r in rows if r["seconds"] == r["seconds"])
    assert "peak memory" in proc.stdout and "x the time" in proc.stdout


def test_the_film_take_runs_small_in_its_own_process():
    """``benchmarks.film`` (the 100k x 300 row of ``--film``), at a low resolution and its
    shortest segments: it edits, closes the gap and reports its own memory."""
    proc = subprocess.run([sys.executable, "-m", "benchmarks.film", "40", "1"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["frames_in"] == [22, 27] and out["frames_out"] == 23
    assert out["max_gap_mm"] < 5.0
    assert out["peak_mb"] >= out["peak_after_capture_mb"] > 0
    assert out["input_positions_mb"] > 0
    assert out["lazy_output"] == 1.0  # the rigged take's frames, and the edit's, are recipes

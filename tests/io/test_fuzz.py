"""Fuzzing of the loaders (issue 8): damaged files end in an MHVError or a load, nothing else.

A seeded run of a few thousand cases is part of the suite; ``MHV_FUZZ_CASES=50000 pytest
tests/test_fuzz.py`` runs a longer one by hand.
"""

import json
import os
import shutil
import zipfile

import numpy as np
import pytest

from mhvlib.errors import MHVError
from mhvlib.io import load_video, save_video
from mhvlib.io.ply import ply_bytes, read_ply

CASES = int(os.environ.get("MHV_FUZZ_CASES", "1500"))


def _mutations(data: bytes, rng: np.random.Generator, n: int):
    """Truncations, bit flips, byte runs overwritten, random bytes, duplicated chunks."""
    for _ in range(n):
        kind = rng.integers(5)
        b = bytearray(data)
        if kind == 0 and len(b) > 1:  # truncated
            yield "truncated", bytes(b[: rng.integers(0, len(b))])
        elif kind == 1:  # a few bits flipped
            for _ in range(rng.integers(1, 8)):
                i = rng.integers(len(b))
                b[i] ^= 1 << int(rng.integers(8))
            yield "bit-flipped", bytes(b)
        elif kind == 2:  # a run overwritten with noise
            i = rng.integers(len(b))
            k = int(rng.integers(1, 64))
            b[i:i + k] = rng.integers(0, 256, size=min(k, len(b) - i), dtype=np.uint8).tobytes()
            yield "overwritten", bytes(b)
        elif kind == 3:  # random bytes of a random length
            yield "random", rng.integers(0, 256, size=int(rng.integers(0, 2000)),
                                         dtype=np.uint8).tobytes()
        else:  # a chunk repeated (duplicated elements, shifted header counts)
            i, k = rng.integers(len(b)), int(rng.integers(1, 200))
            yield "duplicated", bytes(b[:i] + b[i:i + k] + b[i:])


@pytest.fixture(scope="module")
def ply_sample():
    rng = np.random.default_rng(0)
    V = rng.normal(size=(30, 3))
    F = rng.integers(0, 30, size=(40, 3))
    return ply_bytes(V, F)


def test_fuzzed_ply_frames_raise_only_format_errors(tmp_path, ply_sample):
    rng = np.random.default_rng(1)
    counts: dict = {}
    path = tmp_path / "frame.ply"
    for kind, data in _mutations(ply_sample, rng, CASES):
        path.write_bytes(data)
        try:
            V, F = read_ply(path)
            assert V.ndim == 2 and V.shape[1] == 3 and F.ndim == 2
            outcome = "loaded"
        except MHVError:
            outcome = "MHVError"
        counts[(kind, outcome)] = counts.get((kind, outcome), 0) + 1
    assert sum(counts.values()) == CASES
    assert any(o == "MHVError" for _, o in counts)


def test_fuzzed_saved_videos_raise_only_mhv_errors(tmp_path, high_five_low):
    src = tmp_path / "video"
    save_video(high_five_low.a[:3], src)
    files = sorted(p.relative_to(src) for p in src.rglob("*") if p.is_file())
    assert {str(f) for f in files} >= {"video.json", "arrays.npz", "weights.npz"}
    rng = np.random.default_rng(2)
    work = tmp_path / "work"
    n = max(CASES // 5, 50)
    outcomes = {"loaded": 0, "MHVError": 0}
    for case in range(n):
        target = files[case % len(files)]
        original = (src / target).read_bytes()
        _kind, data = next(_mutations(original, rng, 1))
        if work.exists():
            shutil.rmtree(work)
        shutil.copytree(src, work)
        (work / target).write_bytes(data)
        try:
            v = load_video(work)
            assert len(v) == 3
            outcomes["loaded"] += 1
        except MHVError:
            outcomes["MHVError"] += 1
    assert sum(outcomes.values()) == n and outcomes["MHVError"] > n // 4


def test_damaged_metadata_fields(tmp_path, high_five_low):
    src = tmp_path / "video"
    save_video(high_five_low.a[:2], src)
    meta = json.loads((src / "video.json").read_text())
    variants = [
        {**meta, "n_frames": -1}, {**meta, "n_frames": "two"}, {**meta, "fps": 0},
        {**meta, "fps": "fast"}, {**meta, "frames": ["../../etc/passwd"] * 2},
        {**meta, "frames": None}, {**meta, "skeleton": {"names": [], "parents": []}},
        {**meta, "skeleton": {**meta["skeleton"],
                              "parents": [0] * len(meta["skeleton"]["parents"])}},
        {**meta, "units": "mm"}, {**meta, "format_version": 99}, [], "video", None,
    ]
    for m in variants:
        (src / "video.json").write_text(json.dumps(m))
        with pytest.raises(MHVError):
            load_video(src)


def test_npz_with_wrong_arrays(tmp_path, high_five_low):
    src = tmp_path / "video"
    save_video(high_five_low.a[:2], src)
    with np.load(src / "arrays.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for key in list(arrays):
        bad = dict(arrays)
        bad[key] = np.full((2, 2), np.nan)
        np.savez(src / "arrays.npz", **bad)
        with pytest.raises(MHVError):
            load_video(src)
    with zipfile.ZipFile(src / "arrays.npz", "w") as z:
        z.writestr("nothing.txt", "x")
    with pytest.raises(MHVError):
        load_video(src)

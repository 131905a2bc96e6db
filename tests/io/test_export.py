"""Exports that open elsewhere: the animated glTF binary and the MP4, read back."""

import json
import struct

import numpy as np
import pytest
import trimesh

from mhvlib.io import glb_bytes, write_glb
from mhvlib.io.gltf import to_gltf_axes


def _chunks(data: bytes) -> tuple[dict, bytes]:
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and total == len(data)
    n, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON" and n % 4 == 0
    doc = json.loads(data[20:20 + n])
    m, kind = struct.unpack_from("<I4s", data, 20 + n)
    assert kind == b"BIN\x00" and m % 4 == 0
    return doc, data[28 + n:28 + n + m]


def test_glb_holds_every_frame_of_both_videos_and_plays_them_in_turn(tmp_path, high_five_low):
    a, b = high_five_low.a, high_five_low.b  # 8 and 13 frames: A holds its last frame
    path = tmp_path / "pair.glb"
    write_glb(path, [a, b])
    doc, binary = _chunks(path.read_bytes())
    frames = [n for n in doc["nodes"] if "mesh" in n]
    assert len(frames) == len(a) + len(b) and doc["extras"]["frames"] == 13
    assert doc["extras"]["fps"] == a.fps
    # the animation: one STEP scale channel per frame node, shown from f/fps
    anim = doc["animations"][0]
    assert len(anim["channels"]) == len(frames)
    assert {s["interpolation"] for s in anim["samplers"]} == {"STEP"}
    acc = doc["accessors"]
    times = [acc[s["input"]]["max"][0] for s in anim["samplers"]]
    assert max(times) == pytest.approx(12 / a.fps)
    # read back by an independent loader: trimesh's glTF importer
    scene = trimesh.load(path)
    assert len(scene.geometry) == len(a) + len(b)
    g = scene.geometry[f"{a.name} 5"]
    np.testing.assert_allclose(g.vertices, to_gltf_axes(a.frames[5].vertices), atol=1e-6)
    assert len(g.faces) == len(a.frames[5].faces)
    # y up: the head is high along y
    assert g.vertices[:, 1].max() > 1.5
    assert glb_bytes([a]) [:4] == b"glTF" and len(binary) > 0


def test_mp4_has_one_picture_per_frame(tmp_path):
    import imageio.v2 as imageio

    from mhvlib.viz import save_mp4

    rng = np.random.default_rng(0)
    images = [rng.integers(0, 255, size=(91, 121, 3), dtype=np.uint8) for _ in range(7)]
    save_mp4(images, tmp_path / "clip.mp4", 10.0)
    reader = imageio.get_reader(tmp_path / "clip.mp4")
    assert reader.count_frames() == 7
    assert reader.get_meta_data()["fps"] == pytest.approx(10.0)
    assert reader.get_data(0).shape[:2] == (92, 122)  # padded to even sizes for H.264
    reader.close()

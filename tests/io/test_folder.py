import json
import shutil

import numpy as np
import pytest

from mhvlib.errors import FormatError
from mhvlib.io import load_video, read_ply, save_video
from mhvlib.io.atomic import atomic_folder
from mhvlib.io.ply import ply_bytes


def _assert_same_video(a, b):
    assert len(a) == len(b) and a.fps == b.fps and a.name == b.name
    assert a.skeleton == b.skeleton
    for fa, fb in zip(a.frames, b.frames):
        np.testing.assert_array_equal(fa.vertices, fb.vertices)
        np.testing.assert_array_equal(fa.faces, fb.faces)
        np.testing.assert_array_equal(fa.weights.toarray(), fb.weights.toarray())
        assert fa.pose == fb.pose


def test_round_trip_is_exact(high_five_low, tmp_path):
    v = high_five_low.a
    save_video(v, tmp_path / "v")
    assert sorted(p.name for p in (tmp_path / "v").iterdir()) == [
        "arrays.npz", "frames", "video.json", "weights.npz"]
    _assert_same_video(v, load_video(tmp_path / "v"))


def test_a_take_of_one_topology_is_read_back_with_one_copy_of_it(tmp_path):
    from data_synth import motions
    from data_synth.capture import record
    from data_synth.performer import make_performer

    p = make_performer(1.7)
    v = record(p, motions.punch(p.skeleton), mode="template", resolution=30.0)
    save_video(v, tmp_path / "t")
    back = load_video(tmp_path / "t")
    _assert_same_video(v, back)
    first = back.frames[0]
    assert all(f.faces is first.faces and f.weights is first.weights for f in back.frames)


def test_weights_are_stored_sparse_and_version_1_folders_still_read(high_five_low, tmp_path):
    """Version 2 stores each frame's CSR arrays; version 1's dense arrays are still read."""
    v = high_five_low.a
    save_video(v, tmp_path / "v2")
    with np.load(tmp_path / "v2" / "weights.npz") as z:
        f0 = v.frames[0]
        assert z["w000000_data"].shape == (f0.weights.nnz,)
        assert z["w000000_indptr"].shape == (f0.n_vertices + 1,)
        assert f0.weights.nnz < 0.5 * f0.n_vertices * f0.weights.shape[1]
    old = tmp_path / "v1"
    shutil.copytree(tmp_path / "v2", old)
    meta = json.loads((old / "video.json").read_text())
    meta["format_version"] = 1
    (old / "video.json").write_text(json.dumps(meta))
    np.savez_compressed(old / "weights.npz", **{f"w{i:06d}": f.weights.toarray()
                                                for i, f in enumerate(v.frames)})
    _assert_same_video(v, load_video(old))


def test_garbled_sparse_weights_are_refused(high_five_low, tmp_path):
    save_video(high_five_low.a, tmp_path / "v")
    with np.load(tmp_path / "v" / "weights.npz") as z:
        w = {k: z[k] for k in z.files}
    w["w000000_indptr"] = w["w000000_indptr"][:-1]
    np.savez(tmp_path / "v" / "weights.npz", **w)
    with pytest.raises(FormatError, match="frame 0 .*sparse weights w000000 do not describe"):
        load_video(tmp_path / "v")


def test_ply_frames_open_in_trimesh(high_five_low, tmp_path):
    import trimesh

    save_video(high_five_low.a, tmp_path / "v")
    m = trimesh.load(tmp_path / "v" / "frames" / "000003.ply", process=False)
    np.testing.assert_array_equal(m.vertices, high_five_low.a.frames[3].vertices)
    np.testing.assert_array_equal(m.faces, high_five_low.a.frames[3].faces)


def test_ascii_ply_with_quads_is_read(tmp_path):
    p = tmp_path / "q.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar red\nelement face 1\n"
                 "property list uchar int vertex_indices\nend_header\n"
                 "0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n4 0 1 2 3\n")
    V, F = read_ply(p)
    assert V.shape == (4, 3) and F.tolist() == [[0, 1, 2], [0, 2, 3]]


def test_existing_destination_is_kept_unless_overwrite(high_five_low, tmp_path):
    v = high_five_low.a
    save_video(v, tmp_path / "v")
    with pytest.raises(FormatError, match="overwrite"):
        save_video(v, tmp_path / "v")
    save_video(v[0:2], tmp_path / "v", overwrite=True)
    assert len(load_video(tmp_path / "v")) == 2


def test_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError), atomic_folder(tmp_path / "out") as tmp:
        (tmp / "half.txt").write_text("x")
        raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == []


def test_not_a_saved_video(tmp_path):
    with pytest.raises(FormatError, match="not a folder"):
        load_video(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FormatError, match="no video.json"):
        load_video(tmp_path / "empty")


@pytest.fixture
def saved(high_five_low, tmp_path):
    save_video(high_five_low.a[0:3], tmp_path / "v")
    return tmp_path / "v"


def test_missing_frame_file(saved):
    (saved / "frames" / "000001.ply").unlink()
    with pytest.raises(FormatError, match="000001.ply"):
        load_video(saved)


def test_corrupt_frame_file(saved):
    p = saved / "frames" / "000002.ply"
    p.write_bytes(p.read_bytes()[:300])
    with pytest.raises(FormatError, match="truncated"):
        load_video(saved)


def test_corrupt_npz(saved):
    (saved / "weights.npz").write_bytes(b"not a zip")
    with pytest.raises(FormatError, match="weights.npz"):
        load_video(saved)


def test_unknown_format_version(saved):
    meta = json.loads((saved / "video.json").read_text())
    meta["format_version"] = 99
    (saved / "video.json").write_text(json.dumps(meta))
    with pytest.raises(FormatError, match="version 99"):
        load_video(saved)


def test_frame_path_escaping_the_folder_is_rejected(saved, tmp_path):
    meta = json.loads((saved / "video.json").read_text())
    shutil.copy(saved / "frames" / "000000.ply", tmp_path / "outside.ply")
    meta["frames"][0] = "../outside.ply"
    (saved / "video.json").write_text(json.dumps(meta))
    with pytest.raises(FormatError, match="not inside"):
        load_video(saved)


def test_ply_bytes_are_little_endian_doubles():
    data = ply_bytes(np.eye(3), np.array([[0, 1, 2]]))
    assert b"binary_little_endian" in data and b"property double x" in data


def test_a_lazy_take_and_its_edit_are_stored_as_recipes_and_load_lazy(tmp_path):
    """Version 3: a rigged take's lazy frames (and an edit's, made from them by rigid moves
    and skinning) are saved as their base mesh, once, and their steps' transforms; they load
    lazy, the same to the bit, and a version-2 folder (every frame held) still reads."""
    from conftest import LOW_RES

    from data_synth import scenarios
    from mhvlib.editing import edit_pair

    s = scenarios.handshake(mode="template", resolution=LOW_RES)
    r = edit_pair(*s.videos, s.commands, s.disc_counts, *s.interests)
    for k, v in enumerate((s.a, r.edited[1])):
        assert all(f.lazy for f in v.frames)
        save_video(v, tmp_path / f"lazy{k}")
        meta = json.loads((tmp_path / f"lazy{k}" / "video.json").read_text())
        assert meta["format_version"] == 3 and len(meta["bases"]) == 1
        assert not list((tmp_path / f"lazy{k}" / "frames").iterdir())  # no positions held
        back = load_video(tmp_path / f"lazy{k}")
        _assert_same_video(v, back)
        assert all(f.lazy and f.faces is back.frames[0].faces for f in back.frames)
        assert [len(f.recipe()[1]) for f in back.frames] == [len(f.recipe()[1])
                                                             for f in v.frames]
    assert max(len(f.recipe()[1]) for f in r.edited[1].frames) >= 2  # moved, then skinned
    held = tmp_path / "held"
    save_video(s.a.with_frames([f.moved(f.vertices, f.pose) for f in s.a.frames]), held)
    meta = json.loads((held / "video.json").read_text())
    assert meta["bases"] == [] and all(isinstance(e, str) for e in meta["frames"])
    meta["format_version"] = 2
    (held / "video.json").write_text(json.dumps(meta))
    _assert_same_video(s.a, load_video(held))


def test_a_damaged_recipe_is_refused_naming_the_frame(tmp_path):
    from conftest import LOW_RES

    from data_synth import scenarios

    v = scenarios.high_five(mode="template", resolution=LOW_RES).a
    save_video(v, tmp_path / "v")
    meta = json.loads((tmp_path / "v" / "video.json").read_text())
    for change, message in ((lambda m: m["frames"][2].update(base=5), "frame 2 names base 5"),
                            (lambda m: m["frames"][3].update(steps=["skin", "twist"]),
                             "lacks the steps of frame 3"),
                            (lambda m: m.update(bases="bases/x.ply"), "'bases' must be a list")):
        bad = json.loads(json.dumps(meta))
        change(bad)
        (tmp_path / "v" / "video.json").write_text(json.dumps(bad))
        with pytest.raises(FormatError, match=message):
            load_video(tmp_path / "v")
    with np.load(tmp_path / "v" / "arrays.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays["s000001_0"] = np.eye(3)
    np.savez(tmp_path / "v" / "arrays.npz", **arrays)
    (tmp_path / "v" / "video.json").write_text(json.dumps(meta))
    with pytest.raises(FormatError, match="frame 1"):
        load_video(tmp_path / "v")

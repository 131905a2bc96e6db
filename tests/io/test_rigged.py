"""A rigged mesh and its poses read as a lazy take (``read_rigged_mesh``): the same frames as
the mesh skinned in memory, weights beside the file or computed, units that do not match
the skeleton refused."""

import numpy as np
import pytest

from data_synth import motions
from data_synth.body import mesh_body, skin_weights
from data_synth.performer import make_performer
from mhvlib.errors import FormatError, ParameterError
from mhvlib.io import read_rigged_mesh, write_ply
from mhvlib.skinning import skin_between
from mhvlib.video import Frame, skinned_video


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    p = make_performer(1.7)
    sk = p.skeleton
    rest = sk.rest_pose()
    V, F = mesh_body(p.body, sk, rest, p.height / 40)
    W = skin_weights(p.body, sk, rest, V)
    m = motions.high_five(sk, (6,))
    d = tmp_path_factory.mktemp("rig")
    write_ply(d / "body.ply", V, F)
    np.savez(d / "poses.npz", root_translations=m.root_translations, rotations=m.rotations)
    return sk, V, F, W, m, d


def test_a_rigged_mesh_reads_as_lazy_frames_of_its_skinning(rig):
    sk, V, F, W, m, d = rig
    np.save(d / "body.weights.npy", W)
    try:
        v = read_rigged_mesh(d / "body.ply", d / "poses.npz", skeleton=sk, fps=12)
    finally:
        (d / "body.weights.npy").unlink()
    assert len(v) == m.n_frames and v.fps == 12 and v.name == "body"
    assert all(f.lazy and f.faces is v.frames[0].faces for f in v.frames)
    for k in (0, m.n_frames - 1):
        f = v.frames[k]
        np.testing.assert_array_equal(f.vertices,
                                      skin_between(sk, V, W, sk.rest_pose(), f.pose))
        np.testing.assert_array_equal(f.pose.rotations, m.rotations[k])
    # without weights beside it: distance weights in the rest pose, still one topology
    w = read_rigged_mesh(d / "body.ply", d / "poses.npz", skeleton=sk)
    assert w.fps == 30.0 and w.frames[0].weights.shape == (len(V), sk.n_joints)
    off = np.linalg.norm(w.frames[3].vertices - v.frames[3].vertices, axis=1)
    assert np.percentile(off, 90) < 0.01  # the same body, other weights near the joints
    held = skinned_video(Frame(V, F, W, sk.rest_pose()), v.poses, sk, lazy=False)
    assert not any(f.lazy for f in held.frames)
    np.testing.assert_array_equal(held.frames[2].vertices, v.frames[2].vertices)


def test_a_mesh_in_other_units_or_axes_is_refused(rig, tmp_path):
    sk, V, F, W, _m, d = rig
    write_ply(tmp_path / "cm.ply", V * 100, F)  # centimetres against a skeleton in metres
    with pytest.raises(FormatError, match="other units or axes"):
        read_rigged_mesh(tmp_path / "cm.ply", d / "poses.npz", skeleton=sk)
    write_ply(tmp_path / "yup.ply", V[:, [0, 2, 1]] * [1, 1, -1], F)  # y up
    with pytest.raises(FormatError, match="scale= and up="):
        read_rigged_mesh(tmp_path / "yup.ply", d / "poses.npz", skeleton=sk)
    with pytest.raises(ParameterError, match="need the skeleton"):
        read_rigged_mesh(d / "body.ply", d / "poses.npz")
    with pytest.raises(FormatError, match="sum to"):
        read_rigged_mesh(d / "body.ply", d / "poses.npz", skeleton=sk, weights=W * 2)
    np.save(tmp_path / "short.npy", W[:-1])
    with pytest.raises(FormatError, match="shape"):
        read_rigged_mesh(d / "body.ply", d / "poses.npz", skeleton=sk,
                         weights=tmp_path / "short.npy")
    with pytest.raises(FormatError, match="does not exist"):
        read_rigged_mesh(d / "body.ply", tmp_path / "none.npz", skeleton=sk)


def test_a_mesh_exported_with_its_bvh_takes_the_bvhs_unit_and_up_axis(rig, tmp_path):
    """A BVH and its mesh written in centimetres, y up (as many exporters do): read with
    ``mesh_units="bvh"`` the mesh gets read_bvh's conversion and lands on its skeleton."""
    from mhvlib.io import read_bvh, write_bvh
    from mhvlib.io.bvh import _Y_TO_Z

    sk, V, F, W, m, d = rig
    write_bvh(tmp_path / "take.bvh", sk, m.root_translations, m.rotations, 30.0, scale=0.01,
              up="y")
    write_ply(tmp_path / "body.ply", (V @ _Y_TO_Z) / 0.01, F)  # the file's frame: cm, y up
    np.save(tmp_path / "body.weights.npy", W)
    motion = read_bvh(tmp_path / "take.bvh", scale=0.01, up="y", floor="file")
    with pytest.raises(FormatError, match="rest_pose='first'"):  # the hips at z = 0
        read_rigged_mesh(tmp_path / "body.ply", motion, mesh_units="bvh")
    v = read_rigged_mesh(tmp_path / "body.ply", motion, mesh_units="bvh", rest_pose="first")
    from mhvlib.skeleton import Pose

    for k in (0, m.n_frames - 1):  # the take as skinned in the original frame: the same body
        want = skin_between(sk, V, W, sk.rest_pose(), Pose(m.root_translations[k],
                                                           m.rotations[k]))
        np.testing.assert_allclose(v.frames[k].submesh(np.ones(len(V), bool))[0], want,
                                   atol=1e-6)
    with pytest.raises(FormatError, match="mesh_units='bvh'"):  # read as if in metres
        read_rigged_mesh(tmp_path / "body.ply", motion, rest_pose="first")
    with pytest.raises(ParameterError, match="rest_pose must be"):
        read_rigged_mesh(tmp_path / "body.ply", motion, rest_pose="tpose")
    with pytest.raises(ParameterError, match="needs the poses as a BVHMotion"):
        read_rigged_mesh(tmp_path / "body.ply", d / "poses.npz", skeleton=sk,
                         mesh_units="bvh")
    with pytest.raises(ParameterError, match="mesh_units must be"):
        read_rigged_mesh(tmp_path / "body.ply", motion, mesh_units="cm")

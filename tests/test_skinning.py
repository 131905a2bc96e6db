import numpy as np
import pytest

from mhvlib.errors import GeometryError
from mhvlib.skeleton import Pose
from mhvlib.skinning import (
    edge_distortion,
    edge_length_change,
    relative_edge_distortion,
    skin,
    skin_between,
)


def _tube(chain):
    """Points around the chain's bones, with soft weights between neighbouring bones."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 3, size=200)
    V = np.stack([x, rng.normal(scale=0.1, size=200), rng.normal(scale=0.1, size=200)], 1)
    W = np.zeros((200, 4))
    for j in range(3):
        W[:, j] = np.exp(-((x - (j + 0.5)) ** 2) / 0.2)
    return V, W / W.sum(1, keepdims=True)


def test_same_pose_gives_same_vertices(chain, random_pose):
    V, W = _tube(chain)
    out = skin_between(chain, V, W, random_pose, random_pose)
    np.testing.assert_allclose(out, V, atol=1e-12)


def test_rigid_bones_move_rigidly(chain, random_pose):
    V, _ = _tube(chain)
    W = np.zeros((len(V), 4))
    W[:, 1] = 1.0  # every vertex on bone j1
    target = Pose(random_pose.root_translation + 0.3, random_pose.rotations * 0.5)
    out = skin_between(chain, V, W, random_pose, target)
    d0 = np.linalg.norm(V[:, None] - V[None], axis=-1)
    d1 = np.linalg.norm(out[:, None] - out[None], axis=-1)
    np.testing.assert_allclose(d1, d0, atol=1e-12)
    # and exactly by the bone's relative transform
    G0 = chain.fk_pose(random_pose)[1]
    G1 = chain.fk_pose(target)[1]
    M = G1 @ np.linalg.inv(G0)
    np.testing.assert_allclose(out, V @ M[:3, :3].T + M[:3, 3], atol=1e-12)


def test_skin_accepts_sparse_weights(chain, random_pose):
    import scipy.sparse as sp

    V, W = _tube(chain)
    M = np.tile(np.eye(4), (4, 1, 1))
    M[:, :3, 3] = [1.0, 2.0, 3.0]
    np.testing.assert_allclose(skin(V, sp.csr_matrix(W), M), V + [1, 2, 3], atol=1e-12)


def test_weight_shape_is_checked(chain, random_pose):
    V, W = _tube(chain)
    with pytest.raises(GeometryError, match="weights must have shape"):
        skin_between(chain, V, W[:, :3], random_pose, random_pose)


def test_edge_distortion_zero_for_rigid_and_measures_stretch():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    R = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    assert edge_distortion(V, V @ R.T + 5.0, F) == pytest.approx(0.0, abs=1e-12)
    stretched = V * [2.0, 1, 1]
    # edges 0-1 (1 -> 2), 1-2 and 1-3 (sqrt2 -> sqrt5); others unchanged
    expected = 1.0 + 2 * (np.sqrt(5) - np.sqrt(2))
    assert edge_distortion(V, stretched, F) == pytest.approx(expected, rel=1e-12)
    assert len(edge_length_change(V, stretched, F)) == 6
    total = 3 * 1.0 + 3 * np.sqrt(2)
    assert relative_edge_distortion(V, stretched, F) == pytest.approx(expected / total)

"""Fused bridges: found by the skeleton's tree, cut where skinning pulls them apart
(docs/method.md §5.4, mhvlib.bridges)."""

import numpy as np
import scipy.sparse as sp

from mhvlib.bridges import bridge_faces, cut_bridges, tree_hops
from mhvlib.editing.surface import SurfaceSources
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame

# hips(0) - spine(1) - chest(2) - shoulder(3) - arm(4) - hand(5): the hand is 5 bones from the hips
SK = Skeleton(("hips", "spine", "chest", "shoulder", "arm", "hand"),
              np.array([-1, 0, 1, 2, 3, 4]), np.zeros((6, 3)))


def _bar() -> tuple[np.ndarray, np.ndarray]:
    """A closed box 3 long in x, 1 x 1 across, cut into three unit cubes by rings at x = 1, 2.

    Vertices ``4k .. 4k+3`` are the ring at ``x = k``; faces point outwards.
    """
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)  # (y, z), counter-clockwise
    V = np.array([[x, y, z] for x in range(4) for y, z in square], float)
    F = []
    for k in range(3):  # the sides of band k, between rings k and k + 1
        for i in range(4):
            a, b = 4 * k + i, 4 * k + (i + 1) % 4
            F += [[a, b, b + 4], [a, b + 4, a + 4]]
    F += [[0, 3, 2], [0, 2, 1], [12, 13, 14], [12, 14, 15]]  # the end caps
    return V, np.array(F)


def _volume(V: np.ndarray, F: np.ndarray) -> float:
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def _closed(F: np.ndarray) -> bool:
    """Every directed edge has its twin: closed and consistently oriented."""
    e = {(int(a), int(b)) for f in F for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
    return all((b, a) in e for a, b in e) and len(e) == 3 * len(F)


def _weights(hand_joint: int, body_joint: int) -> sp.csr_array:
    """Rings 0 and 1 skinned by ``hand_joint``, rings 2 and 3 by ``body_joint``."""
    j = np.repeat([hand_joint, hand_joint, body_joint, body_joint], 4)
    return sp.csr_array((np.ones(16), (np.arange(16), j)), shape=(16, 6))


def test_tree_hops_count_bones_along_the_tree():
    H = tree_hops(SK)
    assert H[5, 0] == 5 and H[4, 3] == 1 and H[2, 2] == 0
    np.testing.assert_array_equal(H, H.T)
    # two branches: a left arm off the chest is 2 + 2 bones from the right arm's tip
    sk = Skeleton(("hips", "chest", "r_arm", "r_hand", "l_arm", "l_hand"),
                  np.array([-1, 0, 1, 2, 1, 4]), np.zeros((6, 3)))
    assert tree_hops(sk)[3, 5] == 4


def test_the_band_joining_a_hand_to_the_hips_is_a_bridge():
    _, F = _bar()
    found = bridge_faces(F, _weights(5, 0), SK, region=[4, 5])
    np.testing.assert_array_equal(found, np.arange(8, 16))  # band 1, between rings 1 and 2
    # a hand against its own arm's shoulder (one bone away) is the body, not a bridge
    assert len(bridge_faces(F, _weights(4, 3), SK, region=[4, 5])) == 0
    assert len(bridge_faces(F, _weights(5, 2), SK, region=[4, 5])) == 8  # hand on chest: 3 bones
    # but where the arm's root skins it too, some pair is close (an armpit): not a bridge
    W = _weights(5, 2).toarray()
    W[4:8, 5], W[4:8, 4] = 0.5, 0.5
    assert len(bridge_faces(F, sp.csr_array(W), SK, region=[4, 5])) == 0
    # a weight below the significant one does not make a bridge
    W = _weights(5, 5).toarray()
    W[8:, 5], W[8:, 0] = 0.95, 0.05
    assert len(bridge_faces(F, sp.csr_array(W), SK, region=[4, 5])) == 0
    W[8:, 5], W[8:, 0] = 0.6, 0.4  # mixed vertices span hand and hips: their faces are cut
    assert set(bridge_faces(F, sp.csr_array(W), SK, region=[4, 5])) >= set(range(8, 16))


def test_cutting_the_bridge_leaves_two_closed_cubes():
    V, F = _bar()
    assert abs(_volume(V, F) - 3.0) < 1e-12
    V2, F2, W2 = cut_bridges(V, F, _weights(5, 0), np.arange(8, 16))
    assert _closed(F2)
    assert len(V2) == 16 + 2 and len(F2) == 28 - 8 + 2 * 4  # two fans of four triangles
    assert abs(_volume(V2, F2) - 2.0) < 1e-12  # two unit cubes, still facing out
    fans = 16 + np.argsort(V2[16:, 0])  # the new vertices, the hand's opening first
    np.testing.assert_allclose(V2[fans], [[1, 0.5, 0.5], [2, 0.5, 0.5]])
    W2 = W2.toarray()
    np.testing.assert_allclose(W2.sum(axis=1), 1.0)
    assert W2[fans[0], 5] == 1.0 and W2[fans[1], 0] == 1.0  # skinned as the boundary
    # vertices no face uses any more are dropped: cube 0 whole (sides and end cap)
    V3, F3, _ = cut_bridges(V, F, _weights(5, 0), np.r_[0:8, 24, 25])
    assert _closed(F3) and abs(_volume(V3, F3) - 2.0) < 1e-12 and len(V3) == 12 + 1


def test_a_source_whose_hand_leaves_the_hip_is_cut_and_measured_on_its_skin():
    V, F = _bar()
    rest = Pose(np.zeros(3), np.zeros((6, 3)))
    source = Frame(V, F, _weights(5, 0), rest)
    gen = SurfaceSources(SK, [source], point=5, main=np.array([4, 5]))
    same = gen.deform(rest)
    assert same.cut_faces == 0 and same.bridge_stretch == 0 and same.frame.n_faces == 28
    rot = np.zeros((6, 3))
    rot[4] = (0.0, 0.0, np.pi / 2)  # the arm swings the hand a quarter turn away
    sf = gen.deform(Pose(np.zeros(3), rot))
    assert sf.distortion < 1e-12 and not sf.over_threshold  # the hand moved rigidly
    assert sf.bridge_stretch > 0.1 and sf.cut_faces == 8
    assert _closed(sf.frame.faces) and abs(_volume(sf.frame.vertices, sf.frame.faces) - 2) < 1e-9
    # a slight move that stretches the web less than the threshold keeps the captured mesh
    rot[4] = (0.0, 0.0, 0.002)
    small = gen.deform(Pose(np.zeros(3), rot))
    assert small.cut_faces == 0 and 0 < small.bridge_stretch < 0.02

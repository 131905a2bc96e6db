import numpy as np
import pytest

from mhvlib.errors import MHVError, SkeletonError
from mhvlib.skeleton import Pose, Skeleton


def test_fk_of_known_chain_matches_hand_computation(chain):
    # j1 turns 90 degrees about z, j2 another 90: the chain folds back on itself
    rot = np.zeros((4, 3))
    rot[1] = [0, 0, np.pi / 2]
    rot[2] = [0, 0, np.pi / 2]
    P = chain.joint_positions(np.array([0.5, 0, 0]), rot)
    expected = np.array([[0.5, 0, 0], [1.5, 0, 0], [1.5, 1, 0], [0.5, 1, 0]])
    np.testing.assert_allclose(P, expected, atol=1e-12)


def test_fk_is_batched_over_frames(chain, random_pose):
    F = 5
    rng = np.random.default_rng(3)
    t = rng.normal(size=(F, 3))
    r = rng.normal(size=(F, 4, 3))
    T = chain.fk(t, r)
    assert T.shape == (F, 4, 4, 4) and T.dtype == np.float64
    for f in range(F):
        np.testing.assert_allclose(T[f], chain.fk(t[f], r[f]), atol=1e-14)


@pytest.mark.parametrize("joint", ["j1", "j2", "tip"])
def test_jacobian_matches_finite_differences(chain, random_pose, joint):
    wrt = ["root", "j1", "j2"]
    J = chain.jacobian(random_pose, joint, wrt, with_root_translation=True)
    assert J.shape == (3, 12)
    eps = 1e-6
    target = chain.index(joint)
    num = np.zeros_like(J)
    for k, name in enumerate(wrt):
        for c in range(3):
            for sign in (1, -1):
                r = np.array(random_pose.rotations)
                r[chain.index(name), c] += sign * eps
                p = chain.joint_positions(random_pose.root_translation, r)[target]
                num[:, 3 * k + c] += sign * p / (2 * eps)
    for c in range(3):
        t = np.array(random_pose.root_translation)
        t[c] += eps
        num[:, 9 + c] = (chain.joint_positions(t, random_pose.rotations)[target]
                         - chain.joint_positions(random_pose.root_translation,
                                                 random_pose.rotations)[target]) / eps
    np.testing.assert_allclose(J, num, atol=1e-6)


def test_jacobian_of_non_ancestor_is_zero(chain, random_pose):
    J = chain.jacobian(random_pose, "j1", ["j2"])
    assert np.all(J == 0)


def test_parents_must_be_topological():
    with pytest.raises(SkeletonError, match="topological"):
        Skeleton(("a", "b", "c"), [-1, 2, 0], np.zeros((3, 3)))
    with pytest.raises(SkeletonError, match="root"):
        Skeleton(("a", "b"), [1, -1], np.zeros((2, 3)))


def test_limits_min_greater_than_max_is_an_error():
    lower = np.zeros((2, 3))
    upper = np.zeros((2, 3))
    lower[1, 2] = 1.0
    with pytest.raises(SkeletonError, match="min"):
        Skeleton(("a", "b"), [-1, 0], np.zeros((2, 3)), lower, upper)


def test_unknown_joint_and_duplicates():
    sk = Skeleton(("a", "b"), [-1, 0], np.zeros((2, 3)))
    with pytest.raises(MHVError, match="no joint named 'zz'"):
        sk.index("zz")
    with pytest.raises(SkeletonError, match="unique"):
        Skeleton(("a", "a"), [-1, 0], np.zeros((2, 3)))


def test_pose_arrays_are_copied_and_read_only():
    r = np.zeros((2, 3))
    p = Pose(np.zeros(3), r)
    r[0, 0] = 5.0
    assert p.rotations[0, 0] == 0.0
    with pytest.raises(ValueError):
        p.rotations[0, 0] = 1.0


def test_non_finite_pose_is_rejected():
    with pytest.raises(SkeletonError, match="non-finite"):
        Pose(np.array([0, np.nan, 0]), np.zeros((2, 3)))


def test_point_jacobian_matches_the_full_jacobian(chain, random_pose):
    from mhvlib.skeleton import Pose

    local = np.array([0.1, -0.2, 0.3])
    T = chain.fk_pose(random_pose)
    world = T[2, :3, :3] @ local + T[2, :3, 3]
    wrt = np.array([0, 1, 2, 3])
    p, J = chain.point_jacobian(random_pose.root_translation, random_pose.rotations, 2, local,
                                wrt)
    np.testing.assert_allclose(p, world, atol=1e-12)
    full = chain.jacobian(Pose(random_pose.root_translation, random_pose.rotations), 2, wrt,
                          with_root_translation=True, point=world)
    np.testing.assert_allclose(J, full, atol=1e-12)

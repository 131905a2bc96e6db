import numpy as np
import pytest

from mhvlib.ik import solve_ik
from mhvlib.skeleton import Pose, Skeleton


@pytest.fixture
def arm():
    lower = np.full((4, 3), -np.pi)
    upper = np.full((4, 3), np.pi)
    lower[2] = [-0.05, -2.6, -0.05]  # elbow: a hinge about y
    upper[2] = [0.05, 0.0, 0.05]
    return Skeleton(("root", "shoulder", "elbow", "hand"), [-1, 0, 1, 2],
                    np.array([[0, 0, 1.4], [0, -0.2, 0], [0, 0, -0.3], [0, 0, -0.3]]),
                    lower, upper)


def test_reachable_target_is_reached_to_a_micrometre(arm):
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    target = np.array([0.35, -0.1, 1.5])
    res = solve_ik(arm, start, "hand", target, ["shoulder", "elbow"])
    p = arm.joint_positions(res.pose.root_translation, res.pose.rotations)[3]
    assert res.converged and np.linalg.norm(p - target) < 1e-6
    assert np.all(res.pose.rotations <= arm.upper + 1e-12)
    assert np.all(res.pose.rotations >= arm.lower - 1e-12)
    np.testing.assert_array_equal(res.pose.rotations[[0, 3]], 0.0)  # other joints untouched


def test_unreachable_target_ends_at_the_closest_pose(arm):
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    target = np.array([2.0, -0.2, 1.4])  # 2 m away, the arm is 0.6 m
    res = solve_ik(arm, start, "hand", target, ["shoulder", "elbow"])
    assert not res.converged
    assert res.residual == pytest.approx(np.linalg.norm(target - [0, -0.2, 1.4]) - 0.6, abs=1e-3)


def test_limits_hold_when_the_target_asks_for_more(arm):
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    # folding the elbow backwards would be needed: the limit must hold
    res = solve_ik(arm, start, "hand", np.array([-0.2, -0.2, 1.25]), ["elbow"])
    assert np.all(res.pose.rotations[2] >= arm.lower[2] - 1e-12)
    assert np.all(res.pose.rotations[2] <= arm.upper[2] + 1e-12)

import numpy as np
import pytest

from mhvlib.errors import ParameterError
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


def _hand_axis(arm, pose, local):
    G = arm.fk_pose(pose)[3]
    return G[:3, :3] @ local


def test_aligned_ik_lands_the_point_and_turns_the_hand(arm):
    """With the wrist free, a point 5 cm past the hand lands exactly and the hand's x axis
    points straight up (it points along +x at the start: a 90 degree turn)."""
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    local, up = np.array([0.0, 0.0, -0.05]), np.array([0.0, 0.0, 1.0])
    target = np.array([0.3, -0.1, 1.35])
    res = solve_ik(arm, start, "hand", target, ["shoulder", "elbow", "hand"], local_point=local,
                   align=(np.array([2.0, 0.0, 0.0]), 3 * up))  # lengths do not matter
    G = arm.fk_pose(res.pose)[3]
    assert res.converged and np.linalg.norm(G[:3, :3] @ local + G[:3, 3] - target) <= 1e-7
    assert np.degrees(np.arccos(np.clip(G[:3, 0] @ up, -1, 1))) < 0.01
    plain = solve_ik(arm, start, "hand", target, ["shoulder", "elbow", "hand"],
                     local_point=local)
    assert np.degrees(np.arccos(arm.fk_pose(plain.pose)[3, :3, 0] @ up)) > 30


def test_aligned_ik_keeps_the_point_when_the_direction_cannot_be_met(arm):
    """Without a wrist the hand cannot turn its x axis to -x while reaching: the point still
    lands to 1e-7 m (the position is polished last) and the axis turns only part of the way."""
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    target = np.array([0.3, -0.1, 1.35])
    want = np.array([-1.0, 0.0, 0.0])
    res = solve_ik(arm, start, "hand", target, ["shoulder", "elbow"],
                   align=(np.array([1.0, 0.0, 0.0]), want))
    assert res.converged and res.residual <= 1e-7
    p = arm.joint_positions(res.pose.root_translation, res.pose.rotations)[3]
    assert np.linalg.norm(p - target) <= 1e-7
    plain = solve_ik(arm, start, "hand", target, ["shoulder", "elbow"])
    assert arm.fk_pose(res.pose)[3, :3, 0] @ want > arm.fk_pose(plain.pose)[3, :3, 0] @ want + 0.1


@pytest.mark.parametrize("bad", [np.zeros(3), np.array([np.nan, 0, 1])])
def test_aligned_ik_refuses_a_direction_that_is_not_one(arm, bad):
    start = Pose(np.zeros(3), np.zeros((4, 3)))
    with pytest.raises(ParameterError, match="align"):
        solve_ik(arm, start, "hand", np.array([0.3, -0.1, 1.35]), ["shoulder", "elbow"],
                 align=(bad, np.array([0.0, 0, 1])))

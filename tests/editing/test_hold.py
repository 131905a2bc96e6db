"""Holds: a performer's earlier contacts kept while a later one leans its torso (§5.7)."""

from dataclasses import replace

import numpy as np
import pytest

from data_synth.performer import make_performer as synth_performer
from mhvlib.contact import Command
from mhvlib.editing import PostureWeights
from mhvlib.editing.hold import held_frames, hold_pose, holds_for
from mhvlib.editing.posture import edit_posture, make_side, posture_energy
from mhvlib.editing.track import contact_track
from mhvlib.errors import ParameterError
from mhvlib.ik import FRAME_LEVER, frame_points, solve_ik_frame
from mhvlib.interest import Interest
from mhvlib.skeleton import Pose


@pytest.fixture(scope="module")
def body():
    return synth_performer(1.80)


def _standing(sk):
    return Pose(np.array([0.0, 0.0, 0.95]), np.zeros((sk.n_joints, 3)))


def test_frame_points_are_the_origin_and_a_lever_along_x_and_y():
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # 90° about z
    T[:3, 3] = [1, 2, 3]
    np.testing.assert_allclose(frame_points(T), [[1, 2, 3], [1, 2 + FRAME_LEVER, 3],
                                                 [1 - FRAME_LEVER, 2, 3]])


def test_solve_ik_frame_gives_a_bone_back_its_whole_frame(body):
    """The spine and chest lean; the right arm puts the wrist back where it was, turned as
    it was (to IK's tolerance), and the hand's end it carries with it."""
    sk = body.skeleton
    pose = _standing(sk)
    G = sk.fk_pose(pose)
    rot = pose.rotations.copy()
    rot[sk.index("spine")] = [0.10, 0.15, 0.05]
    rot[sk.index("chest")] = [0.0, 0.10, -0.05]
    leant = pose.replace(rotations=rot)
    w, end = sk.index("r_wrist"), sk.index("r_hand_end")
    assert np.linalg.norm(sk.fk_pose(leant)[w][:3, 3] - G[w][:3, 3]) > 0.05
    res = solve_ik_frame(sk, leant, w, G[w], ["r_shoulder", "r_elbow", "r_wrist"])
    G2 = sk.fk_pose(res.pose)
    assert res.converged and res.residual <= 1e-7
    np.testing.assert_allclose(G2[w], G[w], atol=1e-6)
    np.testing.assert_allclose(G2[end][:3, 3], G[end][:3, 3], atol=1e-6)
    np.testing.assert_array_equal(res.pose.rotations[sk.index("spine")], rot[sk.index("spine")])
    with pytest.raises(ParameterError, match="moves joint"):
        solve_ik_frame(sk, leant, w, G[w], ["l_shoulder"])


def test_holds_are_the_other_arms_and_none_when_one_chain_carries_the_other(body):
    sk = body.skeleton
    left = body.hand("l").main_indices(sk)
    right = body.hand("r")
    (h,) = holds_for(sk, left, [(right, right.main_indices(sk))])
    assert sk.names[h.bone] == "r_wrist"
    assert [sk.names[j] for j in h.chain] == ["r_shoulder", "r_elbow", "r_wrist"]
    # the same arm's forearm after its hand: the forearm's chain carries the hand
    forearm = Interest(("r_elbow",), main=("r_shoulder", "r_elbow"))
    assert holds_for(sk, right.main_indices(sk), [(forearm, forearm.main_indices(sk))]) is None
    assert holds_for(sk, left, []) == ()


def test_hold_pose_puts_every_held_bone_back(body):
    sk = body.skeleton
    pose = _standing(sk)
    right, left = body.hand("r"), body.hand("l")
    holds = holds_for(sk, left.main_indices(sk), [(right, right.main_indices(sk))])
    frames = held_frames(sk, pose, holds)
    rot = pose.rotations.copy()
    rot[sk.index("spine")] = [0.0, 0.2, 0.1]
    held, worst = hold_pose(sk, pose.replace(rotations=rot), holds, frames)
    assert worst <= 1e-7
    np.testing.assert_allclose(frame_points(held_frames(sk, held, holds)[0]),
                               frame_points(frames[0]), atol=1e-6)


def _held_sides(handshake_parts, holds_on=True):
    """A's side of the low-resolution handshake with its left hand held (the torso free,
    the root not), and B's; the left hand's targets are where it is."""
    cmd = Command.parse("C0,0")
    sides = []
    for k, (v, it, segs, mhvs) in enumerate(handshake_parts):
        sk = v.skeleton
        poses = [v.frames[f].pose for f in segs[0].frames]
        tr = contact_track(sk, poses, mhvs[0], cmd.a, "palm")
        w = PostureWeights(root_axes="") if k == 0 else PostureWeights()
        side = make_side(sk, poses[0], poses[-1], tr, it.main_indices(sk), w, True, True, True)
        if k == 0 and holds_on:
            other = Interest(("l_wrist",), palm_bone="l_wrist")
            holds = holds_for(sk, it.main_indices(sk), [(other, other.main_indices(sk))])
            ends = zip(held_frames(sk, poses[0], holds), held_frames(sk, poses[-1], holds))
            targets = tuple((frame_points(a), frame_points(b)) for a, b in ends)
            side = replace(side, holds=holds, hold_targets=targets)
        sides.append(side)
    return sides


def test_the_hold_terms_gradient_matches_finite_differences(handshake_parts):
    sides = _held_sides(handshake_parts)
    assert sides[0].n_vars == 3 * len(sides[0].sub) + 2 * 9 + 2 * 9  # torso, arm, held arm
    w = PostureWeights()
    rng = np.random.default_rng(3)
    x = np.concatenate([s.x0() for s in sides])
    x = x + rng.normal(scale=0.05, size=len(x))
    terms: dict = {}
    _E, g = posture_energy(x, sides, "C0,0", w, 1e-2, terms)
    assert terms["hold start"] > 0 and terms["hold end"] > 0
    h = 1e-6
    num = np.array([(posture_energy(x + h * u, sides, "C0,0", w, 1e-2)[0]
                     - posture_energy(x - h * u, sides, "C0,0", w, 1e-2)[0]) / (2 * h)
                    for u in np.eye(len(x))])
    np.testing.assert_allclose(g, num, rtol=1e-5, atol=1e-5)
    # at the unchanged pose the held bone is where it is: the hold costs nothing
    t0: dict = {}
    posture_energy(np.concatenate([s.x0() for s in sides]), sides, "C0,0", w, 1e-3, t0)
    assert t0["hold start"] == pytest.approx(0.0, abs=1e-12)


def test_posture_editing_leans_the_torso_and_keeps_the_held_hand(handshake_parts):
    """With the root fixed, A closes the handshake with its arm and torso together; its left
    hand, held, ends where it started to well under a millimetre at both ends."""
    sides = _held_sides(handshake_parts)
    res = edit_posture(sides, "C0,0")
    assert res.gap_start < 0.002 and res.gap_end < 0.002
    torso = np.degrees(np.linalg.norm(res.sub_deltas[0][1], axis=1).max())
    assert torso > 1.0
    np.testing.assert_array_equal(res.sub_deltas[0][0], 0.0)  # the feet stay: no root shift
    a = sides[0]
    sk = a.skeleton
    for pose, targets in ((res.starts[0], a.hold_targets[0][0]),
                          (res.ends[0], a.hold_targets[0][1])):
        got = frame_points(held_frames(sk, pose, a.holds)[0])
        assert np.abs(got - targets).max() < 5e-4

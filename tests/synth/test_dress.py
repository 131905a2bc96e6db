"""data_synth.dress on real rigs' shapes: one head, hands not fingers, stature not arm span."""

import numpy as np
import pytest

from data_synth.body import ELLIPSOID
from data_synth.dress import dress, dress_body, head_joint, stature
from mhvlib.skeleton import Skeleton


def _tpose(head_axis=(0.0, 0.0, 1.0), prefix="mixamorig:"):
    """A T-pose: hips at 1.0 m, head tip at 1.75 m, a 1.93 m arm span, fingers on the hands."""
    up = np.asarray(head_axis, float)
    joints = [  # name, parent, offset
        ("Hips", -1, (0, 0, 1.0)), ("Spine", 0, (0, 0, 0.3)), ("Neck", 1, (0, 0, 0.2)),
        ("Head", 2, 0.1 * up), ("HeadTop_End", 3, 0.15 * up),
        ("RightArm", 1, (-0.25, 0, 0.15)), ("RightForeArm", 5, (-0.35, 0, 0)),
        ("RightHand", 6, (-0.3, 0, 0)), ("RightHandIndex1", 7, (-0.05, 0, 0)),
        ("RightHandIndex2", 8, (-0.03, 0, 0)), ("RightHandThumb1", 7, (-0.02, 0.03, 0)),
        ("LeftArm", 1, (0.25, 0, 0.15)), ("LeftForeArm", 11, (0.35, 0, 0)),
        ("LeftHand", 12, (0.3, 0, 0)), ("LeftHandIndex1", 13, (0.05, 0, 0)),
        ("RightUpLeg", 0, (-0.1, 0, 0)), ("RightLeg", 15, (0, 0, -0.45)),
        ("RightFoot", 16, (0, 0, -0.5)), ("LeftUpLeg", 0, (0.1, 0, 0)),
        ("LeftLeg", 18, (0, 0, -0.45)), ("LeftFoot", 19, (0, 0, -0.5)),
    ]
    names = tuple(prefix + n for n, _, _ in joints)
    return Skeleton(names, np.array([p for _, p, _ in joints]),
                    np.array([o for _, _, o in joints], float))


def test_one_head_and_two_hands_whatever_the_finger_names():
    sk = _tpose()
    assert sk.names[head_joint(sk)] == "mixamorig:Head"  # not HeadTop_End
    body = dress_body(sk)
    blobs = [sk.names[p.joint] for p in body.primitives if p.kind == ELLIPSOID]
    assert sorted(blobs) == ["mixamorig:Head", "mixamorig:LeftHand", "mixamorig:RightHand"]


def test_stature_is_floor_to_head_not_the_arm_span():
    sk = _tpose()
    P = sk.joint_positions(np.zeros(3), np.zeros((sk.n_joints, 3)))
    span = float(np.ptp(P[:, 0]))  # what the rest pose's largest extent measured
    assert span == pytest.approx(1.93)
    # head tip at 1.75 m, feet (the lowest joints) at 1.0 - 0.45 - 0.5 = 0.05 m
    assert stature(sk) == pytest.approx(1.75 - 0.05, abs=1e-12)
    assert stature(sk) < span


def test_the_head_sits_along_the_head_bone_on_rigs_whose_bones_run_along_x():
    sk = _tpose(head_axis=(1.0, 0.0, 0.0))
    (head,) = [p for p in dress_body(sk, 1.75).primitives
               if p.kind == ELLIPSOID and sk.names[p.joint].endswith("Head")]
    assert head.a[0] > 0.05 and abs(head.a[2]) < 1e-12  # along +x, where the head bone goes


def test_a_dressed_rig_stands_its_stature_tall():
    sk = _tpose()
    rot = np.zeros((2, sk.n_joints, 3))
    v = dress(sk, np.zeros((2, 3)), rot, 10.0, resolution=40)
    z = v.frames[0].vertices[:, 2]
    assert 1.7 < np.ptp(z) < 1.95 and z.min() > -0.1

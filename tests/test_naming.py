"""Joints found by name in the naming conventions of common rigs (mhvlib.naming, find_hand).

Each convention's arm chain is written as its rig names it (taken from files and
rig documentation of that tool); the left arm is there too, so a match on the
wrong side would show.
"""

import numpy as np
import pytest

from mhvlib.errors import SkeletonError
from mhvlib.interest import find_hand
from mhvlib.naming import find_joint, joint_role, normalise
from mhvlib.skeleton import Skeleton

# convention: (root, chest, [right arm from the shoulder], [left arm], forearm, hand)
CONVENTIONS = {
    "cmu": ("Hips", "Spine1", ["RightShoulder", "RightArm", "RightForeArm", "RightHand",
                               "RightFingerBase", "RightHandIndex1", "RThumb"],
            ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"], "RightForeArm", "RightHand"),
    "mixamo": ("mixamorig:Hips", "mixamorig:Spine2",
               ["mixamorig:RightShoulder", "mixamorig:RightArm", "mixamorig:RightForeArm",
                "mixamorig:RightHand", "mixamorig:RightHandIndex1", "mixamorig:RightHandThumb1"],
               ["mixamorig:LeftShoulder", "mixamorig:LeftArm", "mixamorig:LeftForeArm",
                "mixamorig:LeftHand"], "mixamorig:RightForeArm", "mixamorig:RightHand"),
    "mhvlib": ("root", "chest", ["r_shoulder", "r_elbow", "r_wrist", "r_thumb"],
               ["l_shoulder", "l_elbow", "l_wrist"], "r_elbow", "r_wrist"),
    "lafan1": ("Hips", "Spine2", ["RightShoulder", "RightArm", "RightForeArm", "RightHand"],
               ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"], "RightForeArm",
               "RightHand"),
    "bandai": ("joint_Root", "Chest", ["Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"],
               ["Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L"], "LowerArm_R", "Hand_R"),
    "axis_neuron": ("Hips", "Spine3", ["RightShoulder", "RightArm", "RightForeArm", "RightHand",
                                        "RightHandThumb1", "RightInHandIndex", "RightHandIndex1"],
                    ["LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand"], "RightForeArm",
                    "RightHand"),
    "biped": ("Bip01", "Bip01 Spine1", ["Bip01 R Clavicle", "Bip01 R UpperArm",
                                        "Bip01 R Forearm", "Bip01 R Hand", "Bip01 R Finger0",
                                        "Bip01 R Finger1"],
              ["Bip01 L Clavicle", "Bip01 L UpperArm", "Bip01 L Forearm", "Bip01 L Hand"],
              "Bip01 R Forearm", "Bip01 R Hand"),
    "biped_max2012": ("Bip001", "Bip001_Spine1", ["Bip001_R_Clavicle", "Bip001_R_UpperArm",
                                                  "Bip001_R_Forearm", "Bip001_R_Hand",
                                                  "Bip001_R_Finger0"],
                      ["Bip001_L_Clavicle", "Bip001_L_UpperArm", "Bip001_L_Forearm",
                       "Bip001_L_Hand"], "Bip001_R_Forearm", "Bip001_R_Hand"),
    "kinect": ("SpineBase", "SpineShoulder", ["ShoulderRight", "ElbowRight", "WristRight",
                                              "HandRight", "HandTipRight", "ThumbRight"],
               ["ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft"], "ElbowRight",
               "WristRight"),
    "daz": ("hip", "chestUpper", ["rCollar", "rShldrBend", "rShldrTwist", "rForearmBend",
                                  "rForearmTwist", "rHand", "rIndex1", "rThumb1"],
            ["lCollar", "lShldrBend", "lShldrTwist", "lForearmBend", "lForearmTwist", "lHand"],
            "rForearmBend", "rHand"),
    "poser": ("hip", "chest", ["rCollar", "rShldr", "rForeArm", "rHand", "rIndex1"],
              ["lCollar", "lShldr", "lForeArm", "lHand"], "rForeArm", "rHand"),
    "optitrack": ("Hip", "Chest", ["RShoulder", "RUArm", "RFArm", "RHand"],
                  ["LShoulder", "LUArm", "LFArm", "LHand"], "RFArm", "RHand"),
    "biovision": ("Hips", "Chest", ["RightCollar", "RightUpArm", "RightLowArm", "RightHand"],
                  ["LeftCollar", "LeftUpArm", "LeftLowArm", "LeftHand"], "RightLowArm",
                  "RightHand"),
    "asf_amc": ("root", "thorax", ["rclavicle", "rhumerus", "rradius", "rwrist", "rhand",
                                   "rfingers", "rthumb"],
                ["lclavicle", "lhumerus", "lradius", "lwrist", "lhand"], "rradius", "rwrist"),
    "smpl": ("pelvis", "spine3", ["right_collar", "right_shoulder", "right_elbow", "right_wrist",
                                  "right_hand"],
             ["left_collar", "left_shoulder", "left_elbow", "left_wrist", "left_hand"],
             "right_elbow", "right_wrist"),
    "mocapbank": ("Hips", "Chest2", ["RightCollar", "RightShoulder", "RightElbow", "RightWrist"],
                  ["LeftCollar", "LeftShoulder", "LeftElbow", "LeftWrist"], "RightElbow",
                  "RightWrist"),
    "unreal": ("pelvis", "spine_03", ["clavicle_r", "upperarm_r", "lowerarm_r", "hand_r",
                                      "index_01_r", "thumb_01_r"],
               ["clavicle_l", "upperarm_l", "lowerarm_l", "hand_l"], "lowerarm_r", "hand_r"),
}


def _skeleton(root, chest, right, left):
    names = [root, chest]
    parents = [-1, 0]
    for arm in (right, left):
        parent = 1
        for k, n in enumerate(arm):
            names.append(n)
            parents.append(parent)
            # fingers hang off the hand; the chain runs down to the hand
            if k + 1 < len(arm) and not any(w in n.lower() for w in ("finger", "index",
                                                                     "thumb", "tip")):
                parent = len(names) - 1
    offsets = np.tile([0.0, 0.0, 0.1], (len(names), 1))
    return Skeleton(tuple(names), np.array(parents), offsets)


@pytest.mark.parametrize("convention", sorted(CONVENTIONS))
def test_the_hand_is_found_in_every_convention(convention):
    root, chest, right, left, fore, hand = CONVENTIONS[convention]
    sk = _skeleton(root, chest, right, left)
    it = find_hand(sk)
    assert it.bones[0] == fore and it.palm_bone == hand
    assert set(it.bones) <= set(right)  # never a left joint, never the torso
    main = [sk.names[j] for j in it.main_indices(sk)]
    assert main[-1] == hand and fore in main
    left_hand = find_hand(sk, "left")
    assert left_hand.bones[0] in left and left_hand.palm_bone in left


def test_fingers_twists_and_other_sides_are_not_hands():
    assert joint_role("RightHand", "hand", "right")
    for name in ("RightHandIndex1", "RightHandThumb1", "mixamorig:RightHandIndex1", "LeftHand",
                 "rForearmTwist", "HandTipRight", "Bip01 L Hand", "hand_l", "handle"):
        assert not joint_role(name, "hand", "right"), name
    assert normalise("mixamorig:Right_Hand") == "righthand"
    assert normalise("Bip01 R Hand") == "bip01rhand"
    assert find_joint(["a", "b"], "hand", "right") is None


def test_an_unknown_skeleton_is_refused_with_its_names():
    sk = Skeleton(("root", "thing", "other"), np.array([-1, 0, 1]), np.zeros((3, 3)))
    with pytest.raises(SkeletonError, match="root, thing, other"):
        find_hand(sk)

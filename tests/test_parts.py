"""Body parts found by name (mhvlib.parts): the project's rig, real files' rigs, bad names."""

from pathlib import Path

import numpy as np
import pytest

from data_synth.anthropometry import humanoid_skeleton
from mhvlib.errors import ParameterError, SkeletonError
from mhvlib.io import read_bvh
from mhvlib.parts import find_part
from mhvlib.plan import part_interest
from mhvlib.templates import TEMPLATES

DATA = Path(__file__).resolve().parent / "data" / "bvh"
CMU = Path(__file__).resolve().parents[1] / "data" / "cmu"
WITH_ARMS = sorted([*CMU.glob("*.bvh"), *DATA.glob("*.bvh")])
NO_ARMS = ("pybvh_full_precision_frame_time", "pybvh_rotation_first_root")


def _names(sk, joints):
    return [sk.names[j] for j in joints]


def test_the_projects_rig_has_every_part_where_it_is():
    sk = humanoid_skeleton(1.75)
    # no clavicle: the shoulder is the upper arm's volume, pointed at the shoulder joint
    sh = find_part(sk, "right shoulder")
    assert (sh.bones, sh.point) == (("r_shoulder",), "r_shoulder")
    up = find_part(sk, "left upper arm")
    assert (up.bones, up.point) == (("l_shoulder",), "l_elbow")
    assert find_part(sk, "chest") == find_part(sk, "upper back")
    chest = find_part(sk, "Chest")
    assert (chest.bones, chest.point) == (("chest",), "chest")
    assert _names(sk, chest.main_indices(sk)) == ["spine", "chest"]  # IK bends the spine
    head = find_part(sk, "head")
    assert (head.bones, head.point) == (("head", "head_top"), "head")
    assert _names(sk, head.main_indices(sk)) == ["neck", "head"]
    assert find_part(sk, "right_hand").bones == ("r_elbow", "r_wrist", "r_hand_end")


# the shoulder's bone and point, the chest: what each convention calls them
RIGS = {
    "22_09": ("RightShoulder", "RightArm", "Spine1", "Head"),  # CMU: the shoulder is the clavicle
    "assimp_boxing_toes": ("RightCollar", "RightShoulder", "Chest", "Head"),
    "biovision_example1": ("RightCollar", "RightUpArm", "Chest", "Head"),
    "makehuman_walk1": ("Clavicle_R", "UpArm_R", "Spine3", "Head"),  # after __Clavicle_R
    "makehuman_daz_02_02": ("rCollar", "rShldr", "chest", "head"),
    "mixamo_bvhpython_freebvh": ("mixamorig:RightShoulder", "mixamorig:RightArm",
                                 "mixamorig:Spine2", "mixamorig:Head"),
    "axisneuron_goldnotch": ("RightShoulder", "RightArm", "Spine3", "Head"),
    "makehuman_cs_10_01": ("RightCollar", "RightShoulder", "CS_BVH", "Head"),
}


@pytest.mark.parametrize("stem", sorted(RIGS))
def test_real_rigs_name_their_parts_their_own_way(stem):
    path = (CMU if stem[0].isdigit() else DATA) / f"{stem}.bvh"
    sk = read_bvh(path).skeleton
    clavicle, shoulder_joint, chest, head = RIGS[stem]
    sh = find_part(sk, "right shoulder")
    assert (sh.bones, sh.point) == ((clavicle,), shoulder_joint)
    assert _names(sk, sh.main_indices(sk))[-1] == clavicle  # with a helper above it, if any
    up = find_part(sk, "right upper arm")
    assert up.bones[0] == shoulder_joint and up.point == find_part(sk, "right hand").bones[0]
    assert find_part(sk, "chest").bones == (chest,)
    assert find_part(sk, "head").point == head


@pytest.mark.parametrize("path", [p for p in WITH_ARMS if p.stem not in NO_ARMS],
                         ids=lambda p: p.stem)
def test_parts_of_real_takes_stand_where_a_body_has_them(path):
    m = read_bvh(path)
    sk, P = m.skeleton, m.joint_positions()
    r, lt, c = (sk.index(find_part(sk, p).point) for p in ("right shoulder", "left shoulder",
                                                           "chest"))
    width = np.median(np.linalg.norm(P[:, r] - P[:, lt], axis=1))
    assert 0.2 < width < 0.45  # shoulder joints of an adult
    shoulders = 0.5 * (P[:, r, 2] + P[:, lt, 2])
    assert -0.40 < np.median(P[:, c, 2] - shoulders) < -0.03  # the chest below them
    if path.stem != "threejs_pirouette":  # Poser's take has no head joint
        h = sk.index(find_part(sk, "head").point)
        assert 0.05 < np.median(P[:, h, 2] - shoulders) < 0.25
    right = set(find_part(sk, "right shoulder").bones) | set(find_part(sk, "right upper arm").bones)
    left = set(find_part(sk, "left shoulder").bones) | set(find_part(sk, "left upper arm").bones)
    assert not right & left


def test_parts_have_vertices_on_a_performers_mesh(handshake_low):
    video = handshake_low.a
    frame, sk = video.frames[0], video.skeleton
    masks = {p: find_part(sk, p).vertex_mask(frame, sk)
             for p in ("right shoulder", "left shoulder", "chest", "head", "right hand")}
    assert all(m.sum() > 10 for m in masks.values())
    assert not (masks["right shoulder"] & masks["left shoulder"]).any()
    V = frame.vertices
    # the right shoulder's volume is on the right of the chest's: the body's own left-right
    side = V[masks["right shoulder"]].mean(0) - V[masks["left shoulder"]].mean(0)
    assert np.linalg.norm(side) > 0.2
    assert V[masks["head"]][:, 2].mean() > V[masks["chest"]][:, 2].mean() + 0.2


def test_every_templates_parts_are_found_on_a_performer(handshake_low):
    for tmpl in TEMPLATES.values():
        for part in tmpl.parts:
            assert part_interest(handshake_low.a, part).bones


def test_bad_part_names_say_what_is_known():
    sk = humanoid_skeleton(1.75)
    with pytest.raises(ParameterError, match="no body part 'right knee'.*left shoulder"):
        find_part(sk, "right knee")
    with pytest.raises(ParameterError, match="'right shoulder' or 'left shoulder'"):
        find_part(sk, "shoulder")
    with pytest.raises(ParameterError, match="the head has no side"):
        find_part(sk, "left head")
    stick = read_bvh(DATA / "pybvh_rotation_first_root.bvh", scale=1.0, up="y").skeleton
    with pytest.raises(SkeletonError, match="no right forearm"):
        find_part(stick, "chest")


def test_a_still_shoulder_points_outwards_and_its_top_is_the_side_face_up(handshake_low):
    from mhvlib.mhv import build_mhv, contact_points

    still = handshake_low.b.with_frames([handshake_low.b.frames[0]] * 5)  # B standing still
    sk = still.skeleton
    X = sk.fk_pose(still.frames[0].pose)[:, :3, 3]
    for part, joint, parent in (("left shoulder", "l_shoulder", "chest"),
                                ("chest", "chest", "spine")):
        mhv = build_mhv(still, find_part(sk, part))
        out = X[sk.index(joint)] - X[sk.index(parent)]
        assert mhv.still  # no clavicle in this rig: from the parent joint outwards / upwards
        np.testing.assert_allclose(mhv.direction, out / np.linalg.norm(out), atol=1e-9)
    top = contact_points(build_mhv(still, find_part(sk, "left shoulder")), "0",
                         np.array([0.0, 0.0, 1.0])).points
    assert np.all(top[:, 2] > X[sk.index("l_shoulder"), 2])  # on the shoulder, above its joint
    assert np.all(np.linalg.norm(top - X[sk.index("l_shoulder")], axis=1) < 0.08)

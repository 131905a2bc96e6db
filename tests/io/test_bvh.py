"""BVH import and export (issue 6, first part), checked against facts measured on CMU data."""

from pathlib import Path

import numpy as np
import pytest

from mhvlib.errors import FormatError, MHVError, MHVWarning, ParameterError
from mhvlib.io import read_bvh, write_bvh

CMU = Path(__file__).resolve().parents[2] / "data" / "cmu"

SMALL = """HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Xrotation Zrotation Yrotation
  JOINT arm
  {
    OFFSET 0 10 0
    CHANNELS 3 Yrotation Xrotation Zrotation
    End Site
    {
      OFFSET 5 0 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
1 2 3 0 0 0 0 0 0
1 2 3 90 0 0 0 0 30
"""


def test_cmu_handshake_facts():
    a, b = read_bvh(CMU / "18_01.bvh"), read_bvh(CMU / "19_01.bvh")
    assert a.n_frames == 304 and a.fps == pytest.approx(120, abs=0.01)
    assert a.scale == 0.056444  # inferred from the legs
    rest = a.skeleton.joint_positions(np.zeros(3), np.zeros((a.skeleton.n_joints, 3)))
    leg = np.linalg.norm(rest[a.skeleton.index("RightUpLeg")] - rest[a.skeleton.index("RightFoot")])
    assert 0.8 <= leg <= 0.95
    assert a.skeleton.n_joints == 31 + 7  # joints and end sites
    pa, pb = a.joint_positions(), b.joint_positions()
    tip_a, tip_b = a.skeleton.index("RightHandIndex1_end"), b.skeleton.index("RightHandIndex1_end")
    d = np.linalg.norm(pa[:, tip_a] - pb[:, tip_b], axis=1)
    assert int(np.argmin(d)) == 124 and d.min() == pytest.approx(0.227, abs=0.001)
    assert np.linalg.norm((pa[124, 0] - pb[124, 0])[:2]) == pytest.approx(0.74, abs=0.01)
    # z is up: the head is high, the toes low, and the wrist bone has zero length
    head = a.skeleton.index("Head_end")
    assert 1.4 < pa[1, head, 2] < 1.7 and pa[1, :, 2].min() < 0.15
    hand, base = a.skeleton.index("RightHand"), a.skeleton.index("RightFingerBase")
    assert np.allclose(a.skeleton.offsets[base], 0)
    assert np.allclose(pa[:, hand], pa[:, base])


def test_cmu_high_five_facts():
    a, b = read_bvh(CMU / "20_11.bvh"), read_bvh(CMU / "21_11.bvh")
    pa, pb = a.joint_positions(), b.joint_positions()
    d = np.linalg.norm(pa[:, a.skeleton.index("RightHandIndex1_end")]
                       - pb[:, b.skeleton.index("RightHand")], axis=1)
    assert int(np.argmin(d)) == 132 and d.min() == pytest.approx(0.106, abs=0.001)
    t = read_bvh(CMU / "20_11.bvh", drop_tpose=True)
    assert t.n_frames == a.n_frames - 1
    np.testing.assert_allclose(t.rotations[0], a.rotations[1])


def test_channel_orders_and_units(tmp_path):
    from scipy.spatial.transform import Rotation

    path = tmp_path / "small.bvh"
    path.write_text(SMALL)
    m = read_bvh(path, scale="cm", up="z")
    assert m.names == ("hips", "arm", "arm_end") and m.fps == pytest.approx(25)
    np.testing.assert_allclose(m.root_positions[0], [0.01, 0.02, 0.03])
    R_root = Rotation.from_euler("XZY", [90, 0, 0], degrees=True)
    R_arm = Rotation.from_euler("YXZ", [0, 0, 30], degrees=True)
    expect = (np.array([0.01, 0.02, 0.03]) + R_root.apply([0, 0.1, 0])
              + (R_root * R_arm).apply([0.05, 0, 0]))
    np.testing.assert_allclose(m.joint_positions()[1, 2], expect, atol=1e-12)
    # y up -> z up: the arm offset (0, 10, 0) points up
    up = read_bvh(path, scale=0.01, up="y")
    np.testing.assert_allclose(up.joint_positions()[0, 1] - up.joint_positions()[0, 0],
                               [0, 0, 0.1], atol=1e-12)


@pytest.mark.parametrize("up", ["y", "z"])
def test_write_then_read_gives_the_same_motion(tmp_path, up):
    m = read_bvh(CMU / "18_01.bvh")
    rng = np.random.default_rng(0)
    rot = m.rotations[100:104] + rng.normal(scale=0.05, size=m.rotations[100:104].shape)
    end = [j for j, n in enumerate(m.names) if n.endswith("_end")]
    rot[:, end] = 0
    write_bvh(tmp_path / "out.bvh", m.skeleton, m.root_positions[100:104], rot, m.fps,
              scale=m.scale, up=up)
    back = read_bvh(tmp_path / "out.bvh", scale=m.scale, up=up)
    assert back.names == m.names
    np.testing.assert_allclose(back.joint_positions(),
                               m.skeleton.joint_positions(m.root_positions[100:104], rot),
                               atol=1e-6)


@pytest.mark.parametrize(("text", "words"), [
    (SMALL.replace("HIERARCHY", "HIERARCH"), "line 1"),
    (SMALL.replace("Yrotation Xrotation Zrotation", "Yrotation Xrotation Qrotation"),
     "unknown channel"),
    (SMALL.replace("CHANNELS 3 Yrotation", "CHANNELS 4 Xposition Yrotation"),
     "line 19: a frame has 9 values; the channels need 10"),
    (SMALL.replace("1 2 3 0 0 0 0 0 0", "1 2 3 0 0 0 0 0"), "line 19: a frame has 8 values"),
    (SMALL.replace("1 2 3 90", "1 2 nan 90"), "line 20: frame 1 has a value that is not"),
    (SMALL.replace("1 2 3 90", "1 2 x 90"), "line 20: MOTION value 'x'"),
    (SMALL[:SMALL.index("MOTION")], "ends where 'MOTION'"),
    (SMALL.replace("CHANNELS 3 Yrotation", "CHANNELS 4 Yrotation"),
     "line 10: unknown channel 'End'"),
    (SMALL.replace("Frame Time: 0.04", "Frame Time: 0"), "frame time"),
    (SMALL[:120], "ends"),
    (SMALL.replace("JOINT arm", "JOINT hips"), "repeat"),
    ("", "HIERARCHY"),
])
def test_malformed_files_name_the_problem(tmp_path, text, words):
    path = tmp_path / "bad.bvh"
    path.write_text(text)
    with pytest.raises(FormatError, match=words):
        read_bvh(path, scale=1.0)


def test_what_common_exporters_write_is_read(tmp_path):
    """BOM, Latin-1 names, "Frames:75", "End Site" with a name, 0 frames, miscounted frames."""
    ref = _write(tmp_path, "ref.bvh", SMALL)
    rows = ref.joint_positions()
    cases = {
        "bom": ("\ufeff" + SMALL, None),
        "nospace": (SMALL.replace("Frames: 2", "Frames:2").replace("Time: 0.04", "Time:0.04"),
                    None),
        "endsite4": (SMALL.replace("End Site", "End Site4"), None),
        "named": (SMALL.replace("End Site", "End Site arm_tip"), None),
        "more": (SMALL.replace("Frames: 2", "Frames: 3"), "holds 2: read 2"),
        "cut": (SMALL.rstrip("\n") + "\n1 2 3 90\n", "a cut frame, dropped"),
    }
    for name, (text, said) in cases.items():
        if said is None:
            m = _write(tmp_path, f"{name}.bvh", text)
        else:
            with pytest.warns(MHVWarning, match=said):
                m = _write(tmp_path, f"{name}.bvh", text)
        np.testing.assert_allclose(m.joint_positions(), rows, atol=1e-12, err_msg=name)
    latin = tmp_path / "latin.bvh"
    latin.write_bytes(SMALL.replace("JOINT arm", "JOINT bra\xe7o").encode("latin-1"))
    assert read_bvh(latin, scale=1.0, up="y").names[1] == "bra\xe7o"
    empty = _write(tmp_path, "empty.bvh", SMALL[:SMALL.index("MOTION")]
                   + "MOTION\nFrames: 0\nFrame Time: 0.04\n")
    assert empty.n_frames == 0 and empty.rotations.shape == (0, 3, 3)


def _write(tmp_path, name, text, **kw):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return read_bvh(path, **({"scale": 1.0, "up": "y"} | kw))


def test_a_root_with_rotation_channels_only_stands_at_its_offset(tmp_path):
    """Silent error (a): the root's OFFSET was dropped when it had no position channels."""
    text = SMALL.replace("OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Xrotation",
                         "OFFSET 5 90 -2\n  CHANNELS 3 Xrotation")
    text = text.replace("1 2 3 0 0 0", "0 0 0").replace("1 2 3 90 0 0", "90 0 0")
    m = _write(tmp_path, "rot_root.bvh", text, up="y")
    np.testing.assert_allclose(m.joint_positions()[:, 0], [[5, 2, 90]] * 2, atol=1e-12)  # z up


def test_position_channels_on_every_joint_fold_into_the_offsets(tmp_path):
    """Bandai Namco, Axis Neuron: six channels on each joint, the positions equal to the OFFSET."""
    six = SMALL.replace("CHANNELS 3 Yrotation Xrotation Zrotation",
                        "CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation")
    six = six.replace("1 2 3 0 0 0 0 0 0", "1 2 3 0 0 0 0 10 0 0 0 0")
    six = six.replace("1 2 3 90 0 0 0 0 30", "1 2 3 90 0 0 0 10 0 0 0 30")
    ref = _write(tmp_path, "ref.bvh", SMALL)
    m = _write(tmp_path, "six.bvh", six)
    np.testing.assert_allclose(m.joint_positions(), ref.joint_positions(), atol=1e-12)
    moved = six.replace("0 10 0 0 0 30", "0 12 0 0 0 30")  # the arm slides: refused, named
    with pytest.raises(FormatError, match="joint 'arm' translates"):
        _write(tmp_path, "slide.bvh", moved)


def test_a_moving_hips_below_a_still_ground_root_becomes_the_root(tmp_path):
    """Bandai Namco: a ground joint_Root that never moves, a Hips that does (6 channels each)."""
    from test_bvh_corpus import reference_fk

    text = """HIERARCHY
ROOT joint_Root
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Hips
  {
    OFFSET 0.8 94.0 -452.2
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    JOINT Spine
    {
      OFFSET 15.7 0 0
      CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      End Site { OFFSET 20 0 0 }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 0 0 0 0 -0 -0.53 93.5 -9.0 88.9 -5.1 4.5 15.7 5.1e-06 -5.5e-07 90.4 85.4 -90.5
0 0 0 0 0 -0 -0.71 93.4 -8.3 89.0 -4.9 5.4 15.7 5.1e-06 -5.5e-07 90.5 85.3 -90.6
0 0 0 0 0 -0 -0.90 93.2 -7.6 89.1 -4.8 6.3 15.7 5.1e-06 -5.5e-07 90.6 85.2 -90.7
"""
    path = tmp_path / "bandai.bvh"
    path.write_text(text)
    with pytest.warns(MHVWarning, match="joint_Root stand.s. still and only carry 'Hips'"):
        m = read_bvh(path, scale=0.01)
    assert m.names == ("Hips", "Spine", "Spine_end")
    _, ref = reference_fk(path)
    world = ref[:, 1:] * 0.01
    np.testing.assert_allclose(m.joint_positions(),
                               np.stack([world[..., 0], -world[..., 2], world[..., 1]], -1),
                               atol=1e-12)
    slid = text.replace("0 0 0 0 0 -0 -0.90", "0 0 0 0 5 -0 -0.90")  # the ground root turns
    path.write_text(slid)
    with pytest.raises(FormatError, match="joint 'Hips' translates"):
        read_bvh(path, scale=0.01, up="y")


def test_the_up_axis_is_found_from_the_feet_to_the_head(tmp_path):
    """Silent error (c): z-up files were read lying down."""
    body = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 95
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine { OFFSET 0 0 20 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head { OFFSET 0 0 45 CHANNELS 3 Zrotation Xrotation Yrotation
      End Site { OFFSET 0 0 15 } } }
  JOINT LeftUpLeg { OFFSET 10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg { OFFSET 0 0 -45 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot { OFFSET 0 0 -42 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 10 -5 } } } }
}
MOTION
Frames: 1
Frame Time: 0.033333
0 0 95 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
"""
    path = tmp_path / "zup.bvh"
    path.write_text(body)
    with pytest.warns(MHVWarning, match=r"up: z \(the head is above the feet along \+z in"):
        m = read_bvh(path)
    assert m.up == "z" and m.scale == 0.01 and "scale" in m.assumed
    p = m.joint_positions()[0]
    height = p[m.skeleton.index("Head_end"), 2] - p[m.skeleton.index("LeftFoot_end"), 2]
    assert height == pytest.approx(1.72, abs=1e-9)  # standing: 175 cm to the head tip, 3 cm toes
    assert read_bvh(path, scale="cm", up="z").assumed == {}  # stated: nothing assumed


def test_bad_arguments(tmp_path):
    with pytest.raises(FormatError, match="does not exist"):
        read_bvh(tmp_path / "none.bvh")
    (tmp_path / "s.bvh").write_text(SMALL)
    with pytest.raises(ParameterError):
        read_bvh(tmp_path / "s.bvh", up="x")
    with pytest.raises(ParameterError):
        read_bvh(tmp_path / "s.bvh", scale="furlong")
    (tmp_path / "bin.bvh").write_bytes(b"\xff\xfe\x00" * 10)
    with pytest.raises(FormatError):
        read_bvh(tmp_path / "bin.bvh")


def test_fuzzed_bvh_raises_only_mhv_errors(tmp_path):
    from test_fuzz import CASES, _mutations

    path = tmp_path / "f.bvh"
    rng = np.random.default_rng(5)
    seen = {"loaded": 0, "MHVError": 0}
    for _, data in _mutations(SMALL.encode(), rng, CASES):
        path.write_bytes(data)
        try:
            read_bvh(path, scale=1.0)
            seen["loaded"] += 1
        except MHVError:
            seen["MHVError"] += 1
    assert sum(seen.values()) == CASES and seen["MHVError"] > 0


def test_a_bvh_dressed_as_a_3d_video():
    from data_synth.dress import dress
    from mhvlib.interest import Interest

    m = read_bvh(CMU / "18_01.bvh", drop_tpose=True)
    frames = slice(100, 104)
    v = dress(m.skeleton, m.root_positions[frames], m.rotations[frames], m.fps,
              resolution=45, name="18")
    assert len(v) == 4 and v.fps == pytest.approx(120, abs=0.01)
    counts = v.vertex_counts()
    assert counts.min() > 500 and len(set(counts.tolist())) > 1  # own topology per frame
    # the body follows the skeleton: the right hand's vertices sit around the hand joint
    hand = Interest(("RightForeArm", "RightHand", "RightFingerBase", "RightHandIndex1"))
    mask = hand.vertex_mask(v.frames[0], v.skeleton)
    P = v.joint_positions()[0]
    near = np.linalg.norm(v.frames[0].vertices[mask] - P[v.skeleton.index("RightHand")],
                          axis=1)
    assert np.median(near) < 0.2
    # template mode: one mesh skinned to every pose (one topology)
    t = dress(m.skeleton, m.root_positions[frames], m.rotations[frames], m.fps, mode="template",
              resolution=40)
    assert len(set(t.vertex_counts().tolist())) == 1
    assert np.array_equal(t.frames[0].faces, t.frames[3].faces)


def test_the_hand_is_found_by_name_in_common_skeletons():
    from data_synth.performer import make_performer
    from mhvlib.errors import SkeletonError
    from mhvlib.interest import find_hand
    from mhvlib.skeleton import Skeleton

    cmu = read_bvh(CMU / "18_01.bvh").skeleton
    right = find_hand(cmu, "right")
    assert right.bones[:2] == ("RightForeArm", "RightHand")
    assert {"RightFingerBase", "RightHandIndex1", "RThumb"} <= set(right.bones)
    assert cmu.names[right.point_index(cmu)] in ("RightHandIndex1_end", "RThumb_end")
    assert find_hand(cmu, "left").bones[:2] == ("LeftForeArm", "LeftHand")
    own = make_performer(1.7).skeleton
    assert find_hand(own, "right").bones[:2] == ("r_elbow", "r_wrist")
    assert find_hand(own, "left").bones[:2] == ("l_elbow", "l_wrist")
    mixamo = Skeleton(("mixamorig:Hips", "mixamorig:RightArm", "mixamorig:RightForeArm",
                       "mixamorig:RightHand", "mixamorig:RightHandIndex1"),
                      np.array([-1, 0, 1, 2, 3]), np.tile([0.0, 0.0, 0.1], (5, 1)))
    assert find_hand(mixamo).bones == ("mixamorig:RightForeArm", "mixamorig:RightHand",
                                       "mixamorig:RightHandIndex1")
    with pytest.raises(SkeletonError, match="no right forearm"):
        find_hand(Skeleton(("a", "b"), np.array([-1, 0]), np.zeros((2, 3))))


@pytest.mark.parametrize("separately", [False, True])
@pytest.mark.parametrize(("name", "contact_s"), [("cmu_handshake", 1.03), ("cmu_high_five", 1.10)])
def test_real_takes_edited_into_contact(name, contact_s, separately):
    """Issue 6: experiment 1 (as captured) and 2 (B moved, turned, time-warped first):
    gap <= 1 cm on every contact frame, contact at the capture's time."""
    from data_synth import scenarios
    from mhvlib.editing import EditParams, edit_pair
    from mhvlib.metrics import contact_gaps

    sep = scenarios.Separately(seed=1) if separately else None
    sc = scenarios.SCENARIOS[name](resolution=45, separately=sep)
    r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                  sc.lateral, sc.segments[0], sc.segments[1],
                  params=EditParams(skip_posture=sc.skip_posture))
    gaps = contact_gaps(r, sc.lateral)
    assert gaps["after"].max() <= 0.01
    assert gaps["simultaneous"].min() >= 0.05  # as captured, the hands never touch
    # the closest approach of the capture is a contact frame (within 2 frames)
    frame = contact_s * sc.a.fps - sc.segments[0][0].start
    assert np.min(np.abs(r.contact_frames - frame)) <= 2


def test_a_captured_mesh_sequence_with_bvh_poses(tmp_path):
    import trimesh

    from data_synth.dress import dress
    from mhvlib.interest import find_hand
    from mhvlib.io import read_mesh_sequence, write_ply

    m = read_bvh(CMU / "18_01.bvh", drop_tpose=True)
    frames = slice(60, 63)
    v = dress(m.skeleton, m.root_positions[frames], m.rotations[frames], m.fps, resolution=40)
    folder = tmp_path / "capture"
    folder.mkdir()
    for i, f in enumerate(v.frames):  # a mixed folder: PLY and OBJ, weights for one only
        if i == 1:
            trimesh.Trimesh(f.vertices, f.faces, process=False).export(folder / "f1.obj")
        else:
            write_ply(folder / f"f{i}.ply", f.vertices, f.faces)
    np.save(folder / "f0.weights.npy", v.frames[0].weights.toarray())
    sub = m.__class__(m.skeleton, m.root_positions[frames], m.rotations[frames], m.fps, m.scale,
                      m.channels)
    seq = read_mesh_sequence(folder, sub)
    assert len(seq) == 3 and seq.fps == pytest.approx(120, abs=0.01)
    np.testing.assert_array_equal(seq.frames[0].weights.toarray(), v.frames[0].weights.toarray())
    np.testing.assert_allclose(seq.frames[1].vertices, v.frames[1].vertices, atol=1e-6)
    hand = find_hand(seq.skeleton)
    for k, f in enumerate(seq.frames):  # computed weights find the same hand
        ours = hand.vertex_mask(f, seq.skeleton)
        theirs = hand.vertex_mask(v.frames[k], v.skeleton)
        assert (ours == theirs).mean() > 0.97
    np.savez(tmp_path / "poses.npz", root_translations=sub.root_positions[:2],
             rotations=sub.rotations[:2])
    with pytest.raises(FormatError, match="3 frames but the poses 2"):
        read_mesh_sequence(folder, tmp_path / "poses.npz", skeleton=m.skeleton)
    with pytest.raises(ParameterError, match="skeleton"):
        read_mesh_sequence(folder, tmp_path / "poses.npz")
    (folder / "f2.ply").write_bytes(b"ply\nformat garbage\n")
    with pytest.raises(FormatError):
        read_mesh_sequence(folder, sub)


def test_fuzzed_obj_frames_raise_only_format_errors(tmp_path):
    import trimesh
    from test_fuzz import _mutations

    from mhvlib.io import read_mesh

    box = trimesh.creation.box()
    data = trimesh.exchange.obj.export_obj(box).encode()
    path = tmp_path / "f.obj"
    rng = np.random.default_rng(9)
    for _, blob in _mutations(data, rng, 300):
        path.write_bytes(blob)
        try:
            V, F = read_mesh(path)
            assert V.shape[1] == 3 and F.shape[1] == 3
        except MHVError:
            pass


def test_cmu_shoulder_rub_facts():
    """CMU 22/23 take 09 (data/cmu/README.md): A's hands never come within 15 cm of B's
    shoulder joints (no wrist bone, no flesh); closest 0.162 m (right) and 0.173 m (left)."""
    a = read_bvh(CMU / "22_09.bvh", scale="cmu", up="y")
    b = read_bvh(CMU / "23_09.bvh", scale="cmu", up="y")
    assert a.n_frames == b.n_frames == 539 and a.fps == pytest.approx(120, abs=0.01)
    pa, pb = a.joint_positions(), b.joint_positions()
    shoulders = b.skeleton.indices(["LeftShoulder", "RightShoulder", "LeftArm", "RightArm",
                                    "Neck", "Spine1"])
    for side, closest, frame in (("Right", 0.162, 38), ("Left", 0.173, 25)):
        hand = a.skeleton.indices([f"{side}Hand", f"{side}HandIndex1_end", f"{side[0]}Thumb_end"])
        d = np.linalg.norm(pa[1:, hand][:, :, None] - pb[1:, shoulders][:, None], axis=3)
        per_frame = d.min(axis=(1, 2))
        assert per_frame.min() == pytest.approx(closest, abs=0.001)
        assert int(np.argmin(per_frame)) + 1 == frame
    # B sits: its root stays 0.75-0.77 m above the floor, A's about 1.05 m
    assert 0.74 < pb[1:, 0, 2].min() and pb[1:, 0, 2].max() < 0.78


def test_a_calibration_first_frame_is_found_and_said(tmp_path):
    """CMU's frame 0 is a T-pose; drop_tpose=None finds it by the jump to frame 1."""
    from mhvlib.io.bvh import calibration_jump

    with pytest.warns(MHVWarning, match="first frame: a calibration pose, dropped"):
        m = read_bvh(CMU / "18_01.bvh", scale="cmu", up="y", drop_tpose=None)
    full = read_bvh(CMU / "18_01.bvh", scale="cmu", up="y")
    assert m.n_frames == full.n_frames - 1 == 303
    np.testing.assert_array_equal(m.rotations, full.rotations[1:])
    jump, median = calibration_jump(full.rotations)
    assert jump > 150 and median < 3
    # a take that starts moving: nothing dropped, nothing said
    moving = full.rotations[1:]
    path = tmp_path / "moving.bvh"
    write_bvh(path, full.skeleton, full.root_positions[1:], moving, full.fps)
    kept = read_bvh(path, scale="m", up="y", drop_tpose=None)
    assert kept.n_frames == 303 and "first frame" not in kept.assumed
    assert calibration_jump(moving[:3]) == (0.0, 0.0)


LEGS = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine { OFFSET 0 20 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Neck { OFFSET 0 45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      End Site { OFFSET 0 15 0 } } }
  JOINT LeftUpLeg { OFFSET 10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg { OFFSET 0 -45 0 CHANNELS 3 Zrotation Xrotation Yrotation
      JOINT LeftFoot { OFFSET 0 -42 0 CHANNELS 3 Zrotation Xrotation Yrotation
        End Site { OFFSET 0 -5 10 } } } }
}
MOTION
Frames: 3
Frame Time: 0.033333
"""


def test_a_take_hanging_from_the_origin_is_stood_on_the_floor_and_said(tmp_path):
    """three.js's pirouette, MakeHuman's walks: the hips at the origin, the feet 0.92 m below."""
    path = tmp_path / "hang.bvh"
    path.write_text(LEGS + "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" * 3)
    with pytest.warns(MHVWarning, match=r"floor: the take's lowest joint is 0.92 m below z = 0"):
        m = read_bvh(path, scale="cm", up="y")
    np.testing.assert_allclose(m.joint_positions()[..., 2].min(axis=1), 0.0, atol=1e-12)
    kept = read_bvh(path, scale="cm", up="y", floor="file")
    assert kept.assumed == {}
    np.testing.assert_allclose(kept.joint_positions()[..., 2].min(), -0.92, atol=1e-12)
    # a take already on the floor (within 5 cm below, 20 cm above: an ankle without toes)
    path.write_text(LEGS + "0 90 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" * 3)
    on = read_bvh(path, scale="cm", up="y")
    assert "floor" not in on.assumed
    assert on.joint_positions()[..., 2].min() == pytest.approx(-0.02)
    lowest = read_bvh(path, scale="cm", up="y", floor="lowest")
    assert lowest.joint_positions()[..., 2].min() == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ParameterError, match="floor must be"):
        read_bvh(path, floor="ground")


def test_a_calibration_frame_does_not_move_the_floor(tmp_path):
    """The median over frames of the lowest joint: CMU's first frame stands elsewhere."""
    path = tmp_path / "calib.bvh"
    frames = ["0 -40 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"] + \
        ["0 92 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"] * 2
    path.write_text(LEGS + "\n".join(frames) + "\n")
    m = read_bvh(path, scale="cm", up="y")
    assert "floor" not in m.assumed
    np.testing.assert_allclose(m.joint_positions()[1:, :, 2].min(axis=1), 0.0, atol=1e-12)


def test_up_from_the_neck_and_units_in_decimetres(tmp_path):
    """No head joint (Poser ends the spine at the neck); MakeHuman writes decimetres."""
    path = tmp_path / "neck.bvh"
    path.write_text(LEGS + "0 92 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n" * 3)
    with pytest.warns(MHVWarning, match=r"up: y \(the neck is above the feet along \+y"):
        m = read_bvh(path, scale="cm")
    assert m.up == "y"
    dm = LEGS.replace("-45", "-4.5").replace("-42", "-4.2").replace("OFFSET 10 0", "OFFSET 1 0")
    path.write_text(dm + ("0 9.2 0" + " 0" * 18 + "\n") * 3)
    with pytest.warns(MHVWarning, match=r"scale: dm \(hips to feet 0.97 m\)"):
        d = read_bvh(path, up="y")
    assert d.scale == 0.1

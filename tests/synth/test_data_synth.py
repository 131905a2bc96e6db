import numpy as np
import pytest
from conftest import LOW_RES

from data_synth import make_performer, motions, record, scenarios
from data_synth.body import mesh_body
from mhvlib.errors import ParameterError


@pytest.mark.parametrize(("height", "scale"), [(1.80, 1.0), (1.55, 0.7), (1.68, 1.0), (1.70, 1.0)])
def test_height_within_1cm_of_request(height, scale):
    p = make_performer(height, scale=scale)
    V, _ = mesh_body(p.body, p.skeleton, p.skeleton.rest_pose(), p.height / 150)
    assert abs(np.ptp(V[:, 2]) - height * scale) < 0.01
    assert abs(V[:, 2].min()) < 0.01  # standing on the floor


def test_scaled_performer_equals_performer_of_scaled_height():
    a = make_performer(1.55, scale=0.7)
    b = make_performer(1.085)
    assert a.skeleton == b.skeleton


def test_meshes_are_closed_and_outward():
    import trimesh

    p = make_performer(1.7)
    V, F = mesh_body(p.body, p.skeleton, p.skeleton.rest_pose(), p.height / 80)
    m = trimesh.Trimesh(V, F, process=False)
    assert m.is_watertight and m.volume > 0
    assert 0.04 < m.volume < 0.09  # a 1.7 m adult displaces roughly 0.06 m^3


def test_handshake_frame_counts(handshake_low):
    s = handshake_low
    assert (len(s.a), len(s.b)) == (12 + 11 - 1, 16 + 12 - 1)
    assert s.segment_frames[0] == (12, 11) and s.segment_frames[1] == (16, 12)
    assert s.commands == ("C0,0", "C0,0") and s.disc_counts == (13, 11)


def test_high_five_frame_counts(high_five_low):
    s = high_five_low
    assert (len(s.a), len(s.b)) == (8, 13)
    assert s.commands == ("C+,+",) and s.disc_counts == (8,)


def test_captured_like_frames_have_their_own_topology(high_five_low):
    counts = high_five_low.a.vertex_counts()
    assert len(np.unique(counts)) > len(counts) // 2


def test_template_mode_has_one_topology():
    p = make_performer(1.7)
    v = record(p, motions.punch(p.skeleton), mode="template", resolution=LOW_RES)
    assert len(np.unique(v.vertex_counts())) == 1
    assert all(np.array_equal(f.faces, v.frames[0].faces) for f in v)
    # one copy of the faces and weights for the whole take, not one per frame
    assert all(f.faces is v.frames[0].faces and f.weights is v.frames[0].weights for f in v)


def test_same_seed_same_data_other_seed_other_data():
    a = scenarios.high_five(seed=3, resolution=LOW_RES)
    b = scenarios.high_five(seed=3, resolution=LOW_RES)
    c = scenarios.high_five(seed=4, resolution=LOW_RES)
    for fa, fb in zip(a.b.frames, b.b.frames):
        np.testing.assert_array_equal(fa.vertices, fb.vertices)
        np.testing.assert_array_equal(fa.weights.toarray(), fb.weights.toarray())
    assert not np.array_equal(a.b.frames[0].vertices, c.b.frames[0].vertices)


def test_weights_follow_bones(high_five_low):
    v = high_five_low.a
    f = v.frames[-1]
    hand = v.skeleton.index("r_wrist")
    labels = f.bone_labels()
    tip = v.joint_positions()[-1, v.skeleton.index("r_hand_end")]
    near_tip = np.linalg.norm(f.vertices - tip, axis=1) < 0.03
    assert near_tip.any() and np.all(labels[near_tip] == hand)


def test_palm_faces_the_midline_in_the_handshake(handshake_low):
    v, it = handshake_low.a, handshake_low.interests[0]
    palm = it.palm_direction(v.skeleton, v.transforms())
    assert np.all(palm[:, 1] > 0.8)  # A faces +x; its right palm faces +y (towards B's hand)


def test_the_two_performers_stand_apart_and_out_of_step(handshake_low):
    s = handshake_low
    pa = s.a.joint_positions()[:, s.a.skeleton.index("r_hand_end")]
    pb = s.b.joint_positions()[:, s.b.skeleton.index("r_hand_end")]
    n = min(len(pa), len(pb))
    assert np.linalg.norm(pa[:n] - pb[:n], axis=1).min() > 0.05
    # the peak (shared boundary frame) falls on different frames
    assert np.argmax(pa[:, 2]) == 11 and np.argmax(pb[:, 2]) == 15


@pytest.mark.parametrize("name", ["push", "punch", "dap"])
def test_other_scenarios_build(name):
    s = scenarios.SCENARIOS[name](resolution=30)
    assert len(s.a) == sum(s.segment_frames[0]) - len(s.segment_frames[0]) + 1
    assert len(s.segment_frames[0]) == len(s.segment_frames[1]) == len(s.commands)


def test_bad_parameters():
    with pytest.raises(ParameterError):
        make_performer(-1.0)
    p = make_performer(1.7)
    with pytest.raises(ParameterError, match="mode"):
        record(p, motions.punch(p.skeleton), mode="cg")
    with pytest.raises(ParameterError, match="at least 2 frames"):
        motions.handshake(p.skeleton, (1, 5))

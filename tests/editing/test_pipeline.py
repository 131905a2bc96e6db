"""The whole edit and the Editor cache (docs/method.md §5)."""

import numpy as np
import pytest
from conftest import LOW_RES

from data_synth import scenarios
from mhvlib.editing import EditParams, PostureWeights, edit_pair, output_segments
from mhvlib.errors import GeometryError, ParameterError
from mhvlib.transforms import Rt_to_T, rotation_z


# --------------------------------------------------------------------------- pipeline
def test_output_segments_share_boundaries():
    segs = output_segments([13, 11])
    assert [(s.start, s.stop) for s in segs] == [(0, 12), (12, 22)]


def test_handshake_edit_touches_on_every_frame(handshake_edit, handshake_low):
    r = handshake_edit
    assert len(r.a) == len(r.b) == 13 + 11 - 1
    assert r.contact_frames.tolist() == list(range(23))
    assert r.contact_gap.max() < 0.005
    for v in (r.a, r.b):
        sk = v.skeleton
        assert np.all(v.rotations >= sk.lower - 1e-9) and np.all(v.rotations <= sk.upper + 1e-9)
    for e in r.segment_edits:
        assert e.ends[0].ik_residual.max() < 1e-5 and e.ends[1].ik_residual.max() < 1e-5
        assert not e.ends[0].over_threshold.any() and not e.ends[1].over_threshold.any()
        assert e.posture.gap_end < 0.005
    # consecutive segments meet: the shared boundary frame is one pose and one mesh
    e1, e2 = r.segment_edits
    assert e1.ends[0].sources.shape == (13,) and e2.ends[0].sources.shape == (11,)
    for k, video in enumerate(r.videos):  # segment 2 starts on segment 1's last output frame
        assert e1.ends[k].sources[-1] == e2.ends[k].sources[0]
        np.testing.assert_array_equal(e1.ends[k].points[-1], e2.ends[k].points[0])
        np.testing.assert_array_equal(r.points[k][12], e2.ends[k].points[0])
        assert len(video) == 23
    # B is never moved, A only in the floor plane (heights kept)
    assert np.allclose(r.position.transform[2], [0, 0, 1, 0])
    # inputs are unchanged
    assert r.originals[0] is handshake_low.a


def test_edit_is_equivariant_under_a_planar_motion_of_b(handshake_low, handshake_edit):
    sc = handshake_low
    T = Rt_to_T(rotation_z(0.4), np.array([0.3, -0.2, 0.0]))
    moved = edit_pair(sc.a, sc.b.transformed(T), sc.commands, sc.disc_counts, sc.interests[0],
                      sc.interests[1], sc.lateral)
    ref = handshake_edit
    for k in (0, 11, 22):
        np.testing.assert_allclose(moved.b.frames[k].vertices,
                                   ref.b.frames[k].vertices @ T[:3, :3].T + T[:3, 3], atol=5e-3)
        np.testing.assert_allclose(moved.a.frames[k].vertices,
                                   ref.a.frames[k].vertices @ T[:3, :3].T + T[:3, 3], atol=5e-3)
    assert moved.contact_gap.max() < 0.005


def test_pipeline_rejects_bad_requests(handshake_low):
    sc = handshake_low
    args = (sc.a, sc.b)
    with pytest.raises(ParameterError, match="2 motion segments"):
        edit_pair(*args, ["C0,0"], [13], sc.interests[0], sc.interests[1])
    with pytest.raises(ParameterError, match=r"\[12, 16\]"):
        edit_pair(*args, sc.commands, [20, 11], sc.interests[0], sc.interests[1])
    with pytest.raises(ParameterError, match="disc counts"):
        edit_pair(*args, sc.commands, [13], sc.interests[0], sc.interests[1])
    with pytest.raises(ParameterError, match="unknown"):
        edit_pair(*args, ["C0,0", "Cx,0"], [13, 11], sc.interests[0], sc.interests[1])


@pytest.mark.parametrize("name", ["push", "punch", "dap"])
def test_every_command_kind_runs_end_to_end(name):
    """C+,− (push), C+,0 and C0,− (punch), C+,+ and C−,− (dap) on data_synth motions."""
    sc = scenarios.SCENARIOS[name](resolution=LOW_RES)
    r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                  sc.lateral)
    assert len(r.a) == sum(sc.disc_counts) - (len(sc.disc_counts) - 1)
    assert r.contact_gap.max() < 0.005, r.contact_gap
    for v in (r.a, r.b):
        sk = v.skeleton
        assert np.all(v.rotations >= sk.lower - 1e-9) and np.all(v.rotations <= sk.upper + 1e-9)


def test_faces_that_cannot_touch_are_refused(high_five_low):
    sc = high_five_low
    with pytest.raises(GeometryError, match="same way"):
        from mhvlib.editing.track import pair_normal
        from mhvlib.mhv import build_mhvs
        from mhvlib.segmentation import segment_video

        mhv = build_mhvs(sc.a, sc.interests[0], segment_video(sc.a, sc.interests[0]))[0]
        pair_normal(mhv, mhv, "+", "+")


def test_skipping_posture_keeps_the_postures(high_five_low):
    sc = high_five_low
    r = edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                  params=EditParams(skip_posture=True))
    post = r.segment_edits[0].posture
    assert post.skipped and post.iterations == 0
    assert len(r.a) == 8 and r.contact_gap.max() < 0.005


def test_editor_reruns_only_what_a_change_invalidates(handshake_low, handshake_edit):
    from mhvlib.editing import Editor

    sc = handshake_low
    ed = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    assert ed.disc_ranges() == [(12, 16), (11, 12)]
    first = ed.edit(sc.commands, (13, 11))
    assert ed.ran == ["position", "posture 1", "motion 1", "surface 1", "posture 2", "motion 2",
                      "surface 2"]
    np.testing.assert_allclose(first.a.frames[5].vertices, handshake_edit.a.frames[5].vertices)
    second = ed.edit(sc.commands, (13, 12))  # N_2 changed
    assert ed.ran == ["motion 2", "surface 2"]
    assert len(second.a) == 13 + 12 - 1 and second.contact_gap.max() < 0.005
    # segment 1 is untouched, the shared boundary frame too
    for k in range(13):
        assert second.a.frames[k] is first.a.frames[k]
    ed.edit(sc.commands, (14, 12))  # N_1 changed: segment 2 starts from the same last disc
    assert ed.ran == ["motion 1", "surface 1"]
    ed.edit(sc.commands, (14, 12), EditParams(motion_lambda=0.1))
    assert ed.ran == ["motion 1", "surface 1", "motion 2", "surface 2"]
    ed.edit(sc.commands, (14, 12), EditParams(posture=PostureWeights(w_sub=2.0)))
    assert "posture 1" in ed.ran and "posture 2" in ed.ran and "position" not in ed.ran


def test_the_stages_one_at_a_time_are_the_edit_s(handshake_low, handshake_edit):
    """What a notebook does: run position, then per segment posture, motion and surface by
    their own methods; the whole edit afterwards reuses every one of them and runs nothing."""
    from mhvlib.editing import Editor

    sc = handshake_low
    ed = Editor.from_videos(sc.videos, sc.interests, sc.lateral)
    place = ed.position(sc.commands)
    stages = [(ed.posture(i, sc.commands), ed.motion(i, sc.commands, n),
               ed.surface(i, sc.commands, n)) for i, n in enumerate(sc.disc_counts)]
    assert ed.ran == ["position", "posture 1", "motion 1", "surface 1", "posture 2", "motion 2",
                      "surface 2"]
    result = ed.edit(sc.commands, sc.disc_counts)
    assert ed.ran == []  # all reused
    assert result.position is place.result and result.segment_edits[0].posture is \
        stages[0][0].posture
    np.testing.assert_array_equal(result.segment_edits[1].ends[0].discs.s,
                                  stages[1][1].discs[0].s)
    assert result.a.frames[0] is stages[0][2].frames[0][0].frame
    np.testing.assert_allclose(result.a.frames[5].vertices, handshake_edit.a.frames[5].vertices)
    with pytest.raises(ParameterError, match="segment index 2"):
        ed.posture(2, sc.commands)
    with pytest.raises(ParameterError, match="12, 16"):
        ed.motion(0, sc.commands, 20)
    with pytest.raises(ParameterError, match="3 commands"):
        ed.position(["C0,0"] * 3)


def test_non_integer_disc_counts_are_refused_not_rounded(handshake_low, handshake_edit):
    sc = handshake_low
    with pytest.raises(ParameterError, match=r"integers.*13\.7"):
        edit_pair(sc.a, sc.b, sc.commands, [13.7, 11.2], sc.interests[0], sc.interests[1],
                  sc.lateral)
    assert handshake_edit.disc_counts == (13, 11)
    assert all(isinstance(n, int) for n in handshake_edit.disc_counts)


def test_results_are_lists_per_performer_and_end(handshake_edit):
    r = handshake_edit
    assert len(r.videos) == len(r.performers) == len(r.placed) == 2
    assert r.a is r.videos[0] and r.b is r.videos[1]
    assert len(r.points) == len(r.contact.ends) == 2
    for e in r.segment_edits:
        assert len(e.ends) == 2 and e.ends[0].discs is e.ends[1].discs  # C0,0: one set of discs
        assert e.original_disc_counts in ((12, 16), (11, 12))
    assert r.placed[1] is r.performers[1].video  # B stays where it was captured

import numpy as np
import pytest
from helpers import INTEREST, line, moving_hand

from mhvlib.errors import MHVError, ParameterError, VideoError
from mhvlib.segmentation import (
    Segment,
    line_fit,
    segment_trajectory,
    segment_video,
    segments_from_boundaries,
)


def test_straight_line_is_one_segment():
    segs = segment_trajectory(line([0, 0, 1], [0.4, 0, 1.3], 10))
    assert segs == (Segment(0, 9),)


def test_up_and_down_is_two_segments_sharing_the_boundary():
    P = np.concatenate([line([0, 0, 1], [0, 0, 1.2], 12), line([0, 0, 1.2], [0, 0, 0.95], 11)[1:]])
    segs = segment_trajectory(P)
    assert [(s.start, s.stop) for s in segs] == [(0, 11), (11, 21)]
    assert [s.n_frames for s in segs] == [12, 11]


def test_a_quarter_circle_is_cut_into_straighter_pieces():
    a = np.linspace(0, np.pi, 30)
    P = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], 1) * 0.5
    segs = segment_trajectory(P)
    assert len(segs) >= 2
    for s in segs:
        _, _, dev = line_fit(P[s.start:s.stop + 1])
        ext = np.linalg.norm(P[s.stop] - P[s.start])
        assert dev.max() <= max(0.02, 0.15 * ext) + 1e-12


def test_tiny_wiggles_are_merged():
    P = line([0, 0, 1], [0, 0, 1.3], 15)
    P[7] += [0, 0, -0.005]  # a 5 mm back-step in the middle
    segs = segment_trajectory(P)
    assert len(segs) == 1


def test_scenarios_come_out_as_the_paper_segments(handshake_low, high_five_low):
    for sc in (handshake_low, high_five_low):
        for v, it, want in ((sc.a, sc.interests[0], sc.segment_frames[0]),
                            (sc.b, sc.interests[1], sc.segment_frames[1])):
            assert tuple(s.n_frames for s in segment_video(v, it)) == want


def test_manual_boundaries():
    assert [s.n_frames for s in segments_from_boundaries([11], 22)] == [12, 11]
    v = moving_hand(line([0, 0, 1], [0.3, 0, 1], 8), body=False)
    assert [s.n_frames for s in segment_video(v, INTEREST, boundaries=[3])] == [4, 5]
    with pytest.raises(ParameterError):
        segments_from_boundaries([30], 22)


def test_degenerate_input():
    with pytest.raises(VideoError, match="at least 2"):
        segment_trajectory(np.zeros((1, 3)))
    v = moving_hand(line([0, 0, 1], [0.3, 0, 1], 5), body=False)
    with pytest.raises(VideoError, match="segmentation needs 2"):
        segment_video(v[0:1], INTEREST)
    with pytest.raises(MHVError):
        Segment(3, 3)

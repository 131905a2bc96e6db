"""Bad input at the public boundary of the editor gets a typed MHVError that says what to do."""

import numpy as np
import pytest

from mhvlib.editing import Editor, EditParams, PostureWeights, edit_pair
from mhvlib.errors import (
    GeometryError,
    MHVError,
    ParameterError,
    SkeletonError,
    VideoError,
)
from mhvlib.interest import Interest
from mhvlib.video import Frame, Video3D


def test_bad_requests_to_the_editor(handshake_low):
    sc = handshake_low
    a, b, ia, ib = sc.a, sc.b, sc.interests[0], sc.interests[1]
    cases = [
        (ParameterError, "unknown", lambda: edit_pair(a, b, ["C0,0", "Cq,0"], [13, 11], ia, ib)),
        (ParameterError, "disc counts", lambda: edit_pair(a, b, sc.commands, [13], ia, ib)),
        (ParameterError, r"\[11, 12\]", lambda: edit_pair(a, b, sc.commands, [13, 30], ia, ib)),
        (ParameterError, "integers", lambda: edit_pair(a, b, sc.commands, ["x", 11], ia, ib)),
        (ParameterError, "motion segments",
         lambda: edit_pair(a, b, ["C0,0"] * 3, [13, 11, 5], ia, ib)),
        (ParameterError, "segments",
         lambda: edit_pair(a, b, sc.commands, sc.disc_counts, ia, ib, segments_a=[5, 11])),
        (SkeletonError, "no joint named",
         lambda: edit_pair(a, b, sc.commands, sc.disc_counts, Interest(("r_paw",)), ib)),
        (VideoError, "fps",
         lambda: Editor.from_videos([a, Video3D(b.frames, b.skeleton, 25.0)], [ia, ib])),
        (ParameterError, "lambdas", lambda: EditParams(posture=PostureWeights(lambdas=(1, 1)))),
        (ParameterError, "rotate", lambda: EditParams(rotate="spin")),
        (ParameterError, "distortion_threshold", lambda: EditParams(distortion_threshold=-1)),
        (ParameterError, "motion_weights", lambda: EditParams(motion_weights=(1.0,))),
        (ParameterError, "ik_iter", lambda: EditParams(ik_iter=0)),
        (GeometryError, "same way", lambda: edit_pair(a, b, ["C0,0", "C-,-"], [13, 11], ia, ib)),
    ]
    for error, words, call in cases:
        with pytest.raises(error, match=words):
            call()


def test_videos_the_editor_cannot_use(handshake_low):
    sc = handshake_low
    one = sc.a[:1]
    with pytest.raises(VideoError, match="1 frame"):
        edit_pair(one, sc.b, ["C0,0"], [2], sc.interests[0], sc.interests[1])
    # a performer who stays where it is (a part being touched) has a still MHV: B meets it
    still = sc.a.with_frames([sc.a.frames[0]] * 6)
    met = edit_pair(still, sc.b, ["C0,0"], [6], sc.interests[0], sc.interests[1], segments_b=[])
    assert max(met.contact_gap) < 1e-3 and met.performers[0].parts[0].mhvs[0].still
    # an interest volume that is empty in a frame
    f = sc.a.frames[3]
    W = np.zeros(f.weights.shape)
    W[:, 0] = 1.0  # every vertex on the root: no hand
    broken = sc.a.with_frames([*sc.a.frames[:3], Frame(f.vertices, f.faces, W, f.pose),
                               *sc.a.frames[4:]])
    with pytest.raises(GeometryError, match="empty in frame 3"):
        edit_pair(broken, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                  segments_a=[11])


def test_every_error_is_an_mhv_error():
    for e in (GeometryError, ParameterError, SkeletonError, VideoError):
        assert issubclass(e, MHVError)

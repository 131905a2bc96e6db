"""Poses and videos at other frame rates (mhvlib.resample)."""

import numpy as np
import pytest

from mhvlib.errors import ParameterError
from mhvlib.resample import resample_poses, resample_times, resample_video
from mhvlib.transforms import R_to_r, r_to_R


def test_slerp_takes_the_short_way_and_keeps_the_ends():
    root = np.array([[0.0, 0, 0], [2.0, 0, 0]])
    a, b = np.array([0.0, 0, 3.0]), np.array([0.0, 0, -3.0])  # 172° apart the long way round
    rot = np.stack([a, b])[:, None]
    r, q = resample_poses(root, rot, 1.0, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(r[:, 0], [0.0, 1.0, 2.0])
    np.testing.assert_allclose(q[[0, 2], 0], rot[:, 0], atol=1e-12)
    half = r_to_R(q[1, 0])
    # half-way between +3 and -3 rad about z the short way is pi, not 0
    assert abs(R_to_r(half)[2]) == pytest.approx(np.pi, abs=1e-9)
    with pytest.raises(ParameterError):
        resample_poses(root, rot, 0.0, np.array([0.0]))


def test_a_video_at_another_rate_keeps_its_meshes_and_duration(high_five_low):
    v = high_five_low.b  # 13 frames at 10 fps: 1.2 s
    fast = resample_video(v, 30.0)
    assert fast.fps == 30.0 and len(fast) == 37 == len(resample_times(13, 10.0, 30.0))
    for k in (0, 3, 36):  # frames on the original's times are the original frames
        np.testing.assert_allclose(fast.frames[k].vertices, v.frames[k // 3].vertices, atol=1e-9)
        assert fast.frames[k].n_vertices == v.frames[k // 3].n_vertices
    slow = resample_video(v, 5.0)
    assert len(slow) == 7
    np.testing.assert_allclose(slow.rotations, v.rotations[::2], atol=1e-12)

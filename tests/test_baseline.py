"""The DTW-and-rigid-fit baseline (mhvlib.baseline)."""

import numpy as np
import pytest

from data_synth.toy import ARM, arm_swing
from mhvlib.baseline import body_frame_trajectory, dtw_baseline, dtw_path
from mhvlib.errors import ParameterError
from mhvlib.transforms import Rt_to_T, rotation_z


def test_dtw_of_a_sequence_with_itself_is_the_diagonal():
    x = np.sin(np.linspace(0, 3, 20))[:, None]
    np.testing.assert_array_equal(dtw_path(x, x), np.c_[np.arange(20), np.arange(20)])


def test_dtw_finds_a_slowed_copy():
    t = np.linspace(0, 1, 30)
    a = np.c_[np.sin(4 * t), np.cos(3 * t)]
    slow = np.c_[np.sin(4 * t ** 1.5), np.cos(3 * t ** 1.5)]  # the same path, another tempo
    path = dtw_path(a, slow)
    assert path[0].tolist() == [0, 0] and path[-1].tolist() == [29, 29]
    assert np.all(np.diff(path, axis=0) >= 0)
    # frame i of a matches the frame of slow at the same point of the path: t_j^1.5 = t_i
    for i, j in path[::5]:
        assert abs(t[j] ** 1.5 - t[i]) < 0.08
    with pytest.raises(ParameterError):
        dtw_path(np.zeros((0, 2)), a)


def _angles(delay, n=60):
    t = np.arange(n) / 30.0
    return 5 + 60 * np.exp(-((t - 1.0 - delay) / 0.3) ** 2)


def test_the_hand_in_its_own_body_frame_ignores_where_the_body_stands():
    v = arm_swing(_angles(0.0), 30.0)
    moved = v.transformed(Rt_to_T(rotation_z(2.0), np.array([3.0, -1.0, 0.0])))
    np.testing.assert_allclose(body_frame_trajectory(moved, ARM), body_frame_trajectory(v, ARM),
                               atol=1e-12)


def test_the_baseline_realigns_a_delayed_moved_copy():
    a = arm_swing(_angles(0.0), 30.0, name="A")
    b = arm_swing(_angles(0.2), 30.0, name="B")  # 6 frames late
    b = b.transformed(Rt_to_T(rotation_z(np.pi), np.array([1.5, 0.0, 0.0])))
    base = dtw_baseline([a, b], [ARM, ARM], [30])
    # where A's arm rises and falls, B's matching frame is 6 later
    busy = np.flatnonzero(np.abs(np.gradient(_angles(0.0))) > 1.0)
    assert np.all(np.abs(base.b_frames[busy] - busy - 6) <= 1)
    # the rigid fit lays B's hand path onto A's: the fingertips meet
    assert base.metrics.contact_gap.max() < 0.02
    with pytest.raises(ParameterError, match="outside"):
        dtw_baseline([a, b], [ARM, ARM], [70])

"""A rigged take's lazy frames (``Frame.skinned(..., lazy=True)``) edit exactly as the same
frames held in memory, and the edit's frames stay lazy (issue 16: a film-resolution take
in 2 GB)."""

import numpy as np
import pytest
from conftest import LOW_RES

from data_synth import scenarios
from mhvlib.editing import EditParams, edit_pair


def _eager(video):
    """The same video with every frame's vertices computed and held."""
    return video.with_frames([f.moved(f.vertices, f.pose) for f in video.frames])


@pytest.mark.parametrize("clearance_iter", [0, 2])
def test_a_lazy_take_edits_bit_for_bit_as_the_held_one(clearance_iter):
    s = scenarios.handshake(mode="template", resolution=LOW_RES)
    assert all(f.lazy for v in s.videos for f in v.frames)
    held = [_eager(v) for v in s.videos]
    assert not any(f.lazy for v in held for f in v.frames)
    p = EditParams(clearance_iter=clearance_iter)
    r_lazy = edit_pair(*s.videos, s.commands, s.disc_counts, *s.interests, params=p)
    r_held = edit_pair(*held, s.commands, s.disc_counts, *s.interests, params=p)
    np.testing.assert_array_equal(r_lazy.contact_gap, r_held.contact_gap)
    assert r_lazy.contact_gap.max() < 5e-3  # the hands meet
    for vl, vh in zip(r_lazy.videos, r_held.videos):
        assert len(vl) == len(vh)
        assert all(f.lazy for f in vl)  # no bridge is cut here: every frame a recipe
        for fl, fh in zip(vl.frames, vh.frames):
            np.testing.assert_array_equal(fl.vertices, fh.vertices)
            np.testing.assert_array_equal(fl.faces, fh.faces)
            np.testing.assert_array_equal(fl.pose.rotations, fh.pose.rotations)

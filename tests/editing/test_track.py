"""Contact points tied to the skeleton (docs/method.md §5.2)."""

import numpy as np

from mhvlib.editing.track import attached_point, contact_track


def test_contact_track_points_move_with_the_bone(handshake_parts):
    v, _it, segs, mhvs = handshake_parts[0]
    poses = [v.frames[f].pose for f in segs[0].frames]
    tr = contact_track(v.skeleton, poses, mhvs[0], "0", "palm")
    assert tr.n_discs == segs[0].n_frames and tr.s[0] == 0 and tr.s[-1] == 1
    assert set(tr.bones.tolist()) == {v.skeleton.index("r_wrist")}  # the palm
    for k in (0, 5, len(poses) - 1):
        np.testing.assert_allclose(
            attached_point(v.skeleton, poses[k], tr.bones[k], tr.local[k]), tr.points[k],
            atol=1e-12)
    # each point lies on that frame's interest surface (snapped)
    d = np.min(np.linalg.norm(mhvs[0].volumes[3] - tr.points[3], axis=1))
    assert d < 0.03

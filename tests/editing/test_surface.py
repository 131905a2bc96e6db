"""Surface generation: source frames, skinning, distortion (docs/method.md §5.4)."""

import numpy as np
import pytest

from mhvlib.editing.surface import SurfaceSources
from mhvlib.errors import ParameterError


# --------------------------------------------------------------------------- surface
def test_surface_of_a_source_pose_is_that_source(handshake_low):
    v, it = handshake_low.a, handshake_low.interests[0]
    sk = v.skeleton
    gen = SurfaceSources(sk, list(v.frames[:5]), it.point_index(sk), it.main_indices(sk))
    sf = gen.deform(v.frames[3].pose)
    assert sf.source == 3 and sf.distortion < 1e-12 and not sf.over_threshold
    np.testing.assert_allclose(sf.frame.vertices, v.frames[3].vertices, atol=1e-12)


def test_a_distorted_source_is_rejected_for_the_next(handshake_low):
    v, it = handshake_low.a, handshake_low.interests[0]
    sk = v.skeleton
    main = it.main_indices(sk)
    pose = v.frames[2].pose
    rot = np.array(pose.rotations)
    rot[sk.index("r_elbow")] += (0.0, -0.9, 0.0)  # far from every captured frame
    strict = SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=1e-9)
    sf = strict.deform(pose.replace(rotations=rot))
    assert sf.over_threshold and len(sf.rejected) == 5  # all tried, least distorted used
    loose = SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=1.0)
    assert not loose.deform(pose.replace(rotations=rot)).over_threshold
    with pytest.raises(ParameterError):
        SurfaceSources(sk, list(v.frames[:6]), it.point_index(sk), main, threshold=0)

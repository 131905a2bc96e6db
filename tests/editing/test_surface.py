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


def test_region_edges_are_shared_by_sources_of_one_topology(handshake_low):
    """A second source set over the same frames moved rigidly (another position edit) reuses
    the region edges measured on the first, and deforms to the same surfaces."""
    from mhvlib.transforms import Rt_to_T, rotation_z

    v, it = handshake_low.a, handshake_low.interests[0]
    sk, shared = v.skeleton, {}
    first = SurfaceSources(sk, list(v.frames[:4]), it.point_index(sk), it.main_indices(sk),
                           shared=shared)
    a = first.deform(v.frames[2].pose)
    moved = v.transformed(Rt_to_T(rotation_z(0.4), np.array([0.3, -0.2, 0.0])))
    second = SurfaceSources(sk, list(moved.frames[:4]), it.point_index(sk),
                            it.main_indices(sk), shared=shared)
    b = second.deform(moved.frames[2].pose)
    assert second._region_edges(2) is first._region_edges(2)
    assert b.source == a.source == 2 and b.distortion == pytest.approx(a.distortion, abs=1e-12)
    np.testing.assert_allclose(b.frame.vertices, moved.frames[2].vertices, atol=1e-12)
    assert b.frame.faces is moved.frames[2].faces  # a deformed frame keeps its source's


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

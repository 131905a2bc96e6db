"""Shared small fixtures: a 3-bone chain, tiny meshes, low-resolution scenarios."""

from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

from mhvlib.skeleton import Pose, Skeleton

LOW_RES = 45.0  # cells per stature: coarse but fast meshes for tests


@pytest.fixture
def chain() -> Skeleton:
    """A root and three unit bones along +x: root -> j1 -> j2 -> tip."""
    return Skeleton(("root", "j1", "j2", "tip"), np.array([-1, 0, 1, 2]),
                    np.array([[0.0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0]]))


@pytest.fixture
def random_pose(chain):
    rng = np.random.default_rng(7)
    return Pose(rng.normal(size=3), rng.normal(scale=0.8, size=(chain.n_joints, 3)))


@pytest.fixture(scope="session")
def handshake_low():
    from data_synth import scenarios

    return scenarios.handshake(seed=0, resolution=LOW_RES)


@pytest.fixture(scope="session")
def high_five_low():
    from data_synth import scenarios

    return scenarios.high_five(seed=0, resolution=LOW_RES)


@pytest.fixture(scope="session")
def handshake_edit(handshake_low):
    """The handshake edit (C0,0 twice, N = 13, 11) on the low-resolution scenario."""
    from mhvlib.editing import edit_pair

    sc = handshake_low
    return edit_pair(sc.a, sc.b, sc.commands, sc.disc_counts, sc.interests[0], sc.interests[1],
                     sc.lateral)


@pytest.fixture(scope="session")
def handshake_parts(handshake_low):
    """Per performer of the low-resolution handshake: (video, interest, segments, MHVs)."""
    from mhvlib.mhv import build_mhvs
    from mhvlib.segmentation import segment_video

    sc = handshake_low
    out = []
    for v, it in ((sc.a, sc.interests[0]), (sc.b, sc.interests[1])):
        segs = segment_video(v, it)
        out.append((v, it, segs, build_mhvs(v, it, segs)))
    return out

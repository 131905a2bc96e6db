"""Tiny analytic videos for MHV tests: a box "hand" on a two-joint skeleton moving on a path."""

from __future__ import annotations

import numpy as np

from mhvlib.interest import Interest
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame, Video3D

SKELETON = Skeleton(("root", "hand", "tip"), np.array([-1, 0, 1]),
                    np.array([[0.0, 0, 0], [0, 0, 0], [0.1, 0, 0]]))
INTEREST = Interest(("hand",), palm_bone="hand", palm_normal=(0.0, 1.0, 0.0))


def box(centre, size=(0.1, 0.04, 0.02), n=4):
    """A closed box mesh (subdivided faces) of the given size, ``(V, F)``."""
    import trimesh

    m = trimesh.creation.box(extents=size)
    for _ in range(n // 2):
        m = m.subdivide()
    return np.asarray(m.vertices) + centre, np.asarray(m.faces, dtype=np.int64)


def moving_hand(path, root=(0.0, 0.0, 0.0), body=True) -> Video3D:
    """A video whose hand box follows ``path (F, 3)`` (box from the hand joint towards +x).

    With ``body`` a second box (the "body", weight on the root) stands at ``root``.
    """
    frames = []
    for p in np.asarray(path, dtype=np.float64):
        V, F = box(p + [0.05, 0, 0])
        W = np.zeros((len(V), 3))
        W[:, 1] = 1.0
        if body:
            Vb, Fb = box(np.asarray(root) + [0, 0, 1.0], size=(0.2, 0.3, 0.5))
            Wb = np.zeros((len(Vb), 3))
            Wb[:, 0] = 1.0
            F = np.concatenate([F, Fb + len(V)])
            V = np.concatenate([V, Vb])
            W = np.concatenate([W, Wb])
        rot = np.zeros((3, 3))
        pose = Pose(np.zeros(3), rot)
        # the root stays at the origin; the hand joint is placed by the root translation
        pose = Pose(p, rot)
        frames.append(Frame(V, F, W, pose))
    return Video3D(tuple(frames), SKELETON, fps=10.0, name="hand")


def line(a, b, n, bias=1.0):
    from data_synth.motions import ease

    s = ease(np.linspace(0, 1, n), bias)[:, None]
    return (1 - s) * np.asarray(a, float) + s * np.asarray(b, float)

"""Toy videos for teaching and tests: a box "hand" moving on a straight path.

The skeleton is ``root -> hand -> tip``: the root carries a body box (where
the performer stands), the hand joint is placed on the path by the pose's
root translation, and the 0.1 x 0.04 x 0.02 m hand box extends from it
along +x with its palm facing +y.  Small enough that an MHV, its envelope
and a command can be computed in milliseconds, and analytic enough that
the expected contact points are known exactly.
"""

from __future__ import annotations

import numpy as np

from data_synth.motions import ease
from mhvlib.interest import Interest
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame, Video3D

__all__ = ["ARM", "ARM_SKELETON", "HAND", "SKELETON", "arm_swing", "box", "hand_on_path", "line"]

SKELETON = Skeleton(("root", "hand", "tip"), np.array([-1, 0, 1]),
                    np.array([[0.0, 0, 0], [0, 0, 0], [0.1, 0, 0]]))
HAND = Interest(("hand",), palm_bone="hand", palm_normal=(0.0, 1.0, 0.0))
"""The toy hand as interest volume; interest point: the tip."""


def box(centre, size=(0.1, 0.04, 0.02), subdivisions: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """A closed box mesh around ``centre``, faces subdivided ``subdivisions`` times."""
    import trimesh

    m = trimesh.creation.box(extents=size)
    for _ in range(subdivisions):
        m = m.subdivide()
    return np.asarray(m.vertices) + np.asarray(centre, float), np.asarray(m.faces, np.int64)


def line(start, end, n: int, bias: float = 1.0) -> np.ndarray:
    """``n`` points from ``start`` to ``end``, timed by :func:`~data_synth.motions.ease`."""
    s = ease(np.linspace(0.0, 1.0, int(n)), bias)[:, None]
    return (1 - s) * np.asarray(start, float) + s * np.asarray(end, float)


def hand_on_path(path, root=(0.0, 0.0, 0.0), body: bool = True, fps: float = 10.0,
                 subdivisions: int = 2) -> Video3D:
    """A video whose hand joint follows ``path (F, 3)``; ``body`` adds a box at ``root``;
    the hand's box has its faces subdivided ``subdivisions`` times (0: 12 triangles)."""
    frames = []
    for p in np.asarray(path, dtype=np.float64):
        V, F = box(p + [0.05, 0, 0], subdivisions=subdivisions)
        W = np.zeros((len(V), 3))
        W[:, 1] = 1.0
        if body:
            Vb, Fb = box(np.asarray(root, float) + [0, 0, 1.0], size=(0.2, 0.3, 0.5))
            Wb = np.zeros((len(Vb), 3))
            Wb[:, 0] = 1.0
            F = np.concatenate([F, Fb + len(V)])
            V = np.concatenate([V, Vb])
            W = np.concatenate([W, Wb])
        frames.append(Frame(V, F, W, Pose(p, np.zeros((3, 3)))))
    return Video3D(tuple(frames), SKELETON, fps=fps, name="toy hand")


ARM_SKELETON = Skeleton(("pelvis", "shoulder", "elbow", "wrist", "tip"), np.array([-1, 0, 1, 2, 3]),
                        np.array([[0.0, 0, 0], [0, -0.2, 0.5], [0, 0, -0.3], [0, 0, -0.25],
                                  [0, 0, -0.1]]))
"""A pelvis and one straight arm hanging from the shoulder: 0.65 m, shoulder to fingertip."""
ARM = Interest(("elbow", "wrist", "tip"))
"""The forearm and hand of :data:`ARM_SKELETON`; interest point: the fingertip."""


def arm_swing(angles_deg, fps: float = 30.0, scale: float = 1.0, name: str = "toy arm"
              ) -> Video3D:
    """A video of :data:`ARM_SKELETON` whose straight arm is raised ``angles_deg`` (F,)
    forward from hanging: the fingertip's arm raise is exactly ``1 − cos(angle)``.

    The mesh is a box on the pelvis and a box around the hand (wrist to fingertip),
    rigid on their joints.
    """
    a = np.deg2rad(np.asarray(angles_deg, dtype=np.float64))
    sk = ARM_SKELETON if scale == 1.0 else ARM_SKELETON.scaled(scale)
    Vb, Fb = box((0.0, 0.0, 0.0), size=(0.2, 0.3, 0.4), subdivisions=0)
    Vh, Fh = box((0.0, 0.0, 0.0), size=(0.04, 0.08, 0.14 * scale), subdivisions=1)
    F = np.concatenate([Fb, Fh + len(Vb)])
    W = np.zeros((len(Vb) + len(Vh), sk.n_joints))
    W[:len(Vb), 0] = 1.0
    W[len(Vb):, 3] = 1.0
    frames = []
    for x in a:
        rot = np.zeros((sk.n_joints, 3))
        rot[1] = (0.0, -x, 0.0)  # about -y: the hand goes to +x (forward) and up
        pose = Pose(np.array([0.0, 0.0, 1.0 * scale]), rot)
        G = sk.fk_pose(pose)
        hand = Vh @ G[3, :3, :3].T + 0.5 * (G[3, :3, 3] + G[4, :3, 3])
        frames.append(Frame(np.concatenate([Vb + G[0, :3, 3], hand]), F, W, pose))
    return Video3D(tuple(frames), sk, fps=fps, name=name)

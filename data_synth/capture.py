"""Turn a performer and a motion into a 3D video, the way a studio would capture it.

Two modes:

``"captured-like"`` (default)
    Mimics real 3D video: every frame is re-meshed independently from the
    posed implicit body by marching cubes on a grid whose origin is shifted
    by a seeded random fraction of a cell, so vertex counts and faces differ
    frame to frame; skinning weights are recomputed per frame from the
    distance to the bones; an optional smooth random displacement along the
    normals (``noise`` metres) stands for cloth wrinkles.
``"template"``
    One mesh of the rest pose, skinned to every frame by linear blend
    skinning: one topology for the whole video (like CG animation).  Its frames are lazy
    (:meth:`mhvlib.video.Frame.skinned`): each holds its pose and skins the rest mesh
    when its vertices are read, so a long take at film resolution costs its poses.
"""

from __future__ import annotations

import igl
import numpy as np

from data_synth.body import mesh_body, skin_weights
from data_synth.motions import Motion
from data_synth.performer import Performer
from mhvlib.errors import ParameterError
from mhvlib.skeleton import Pose
from mhvlib.transforms import Rt_to_T, rotation_z
from mhvlib.video import Frame, Video3D, skinned_video, transform_pose

__all__ = ["MODES", "placement", "record"]

MODES = ("captured-like", "template")


def placement(x: float = 0.0, y: float = 0.0, yaw_deg: float = 0.0) -> np.ndarray:
    """A floor placement: rotation by ``yaw_deg`` about z, then translation ``(x, y, 0)``.

    Returns
    -------
    T : (4, 4) float64
    """
    return Rt_to_T(rotation_z(np.deg2rad(yaw_deg)), np.array([x, y, 0.0]))


def _wrinkles(V: np.ndarray, F: np.ndarray, amplitude: float, rng: np.random.Generator,
              wavelength: float) -> np.ndarray:
    N = igl.per_vertex_normals(V, F)
    waves = rng.normal(size=(4, 3))
    waves *= (2 * np.pi / wavelength) / np.linalg.norm(waves, axis=1, keepdims=True)
    phase = rng.uniform(0, 2 * np.pi, size=4)
    h = np.sin(V @ waves.T + phase).mean(axis=1)
    return V + amplitude * h[:, None] * N


def record(
    performer: Performer,
    motion: Motion,
    fps: float = 10.0,
    mode: str = "captured-like",
    place: np.ndarray | None = None,
    seed: int = 0,
    resolution: float = 150.0,
    noise: float = 0.001,
    time_offset: int = 0,
    name: str | None = None,
) -> Video3D:
    """Capture ``motion`` performed by ``performer`` as a :class:`~mhvlib.video.Video3D`.

    Parameters
    ----------
    performer : Performer
    motion : Motion
    fps : float, default: 10
    mode : {"captured-like", "template"}, default: "captured-like"
    place : (4, 4) float, optional
        Rigid placement of the performer in the studio (see :func:`placement`).
    seed : int, default: 0
        Seeds the grid shifts and the wrinkles: same seed, same video, bit for bit.
    resolution : float, default: 150
        Grid cells per stature: cell size ``height / resolution``
        (150 gives about 15k vertices per frame).
    noise : float, default: 0.001
        Wrinkle amplitude in metres (captured-like mode only); 0 for none.
    time_offset : int, default: 0
        Frames of stillness (the first pose held) prepended: the performer
        starts late, so simultaneous playback is out of step.
    name : str, optional
        default: the performer's name.

    Returns
    -------
    Video3D
        ``motion.n_frames + time_offset`` frames.
    """
    if mode not in MODES:
        raise ParameterError(f"mode must be one of {MODES}, got {mode!r}")
    if resolution < 20:
        raise ParameterError(f"resolution must be at least 20 cells per stature, got {resolution}")
    if noise < 0 or int(time_offset) < 0:
        raise ParameterError("noise and time_offset must be non-negative")
    sk = performer.skeleton
    T = np.eye(4) if place is None else np.asarray(place, dtype=np.float64)
    rot = np.concatenate([np.repeat(motion.rotations[:1], int(time_offset), 0), motion.rotations])
    tr = np.concatenate([np.repeat(motion.root_translations[:1], int(time_offset), 0),
                         motion.root_translations])
    poses = [transform_pose(sk, Pose(t, r), T) for t, r in zip(tr, rot)]
    spacing = performer.height / float(resolution)
    rng = np.random.default_rng(seed)
    name = performer.name if name is None else name
    if mode == "template":
        rest = transform_pose(sk, sk.rest_pose(), T)
        V0, F0 = mesh_body(performer.body, sk, rest, spacing)
        W0 = skin_weights(performer.body, sk, rest, V0)
        template = Frame(V0, F0, W0, rest)  # every frame shares its faces and weights
        return skinned_video(template, poses, sk, fps, name)
    frames = []
    for p in poses:
        V, F = mesh_body(performer.body, sk, p, spacing, offset=rng.random(3))
        W = skin_weights(performer.body, sk, p, V)
        if noise > 0:
            V = _wrinkles(V, F, noise, rng, wavelength=0.08 * performer.height)
        frames.append(Frame(V, F, W, p))
    return Video3D(tuple(frames), sk, fps, name)

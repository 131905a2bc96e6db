"""3D video: a sequence of captured meshes with a fitted skeleton (docs/method.md §2).

In real 3D video every frame is reconstructed on its own, so every
:class:`Frame` carries its own vertices, faces and skinning weights; nothing
here assumes one topology across frames.  A rigged mesh's take may instead be *lazy*
(:meth:`Frame.skinned` with ``lazy=True``): each frame keeps its pose and skins its
source mesh whenever its vertices are read, so a long take at film resolution costs its
poses rather than frames x vertices x 24 bytes (docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mhvlib._checks import float_array, frozen, int_array, positive
from mhvlib._kernels import kept_faces, row_argmax
from mhvlib.errors import GeometryError, VideoError
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.skinning import relative_transforms, skin
from mhvlib.transforms import R_to_r, r_to_R

__all__ = ["Frame", "Video3D", "concatenate", "from_recipe", "skinned_video",
           "skinning_weights", "transform_pose"]

WEIGHT_TOLERANCE = 1e-6


def skinning_weights(weights: object, n: int, n_joints: int) -> sp.csr_array:
    """Validated, read-only sparse skinning weights ``(n, J)`` from dense or sparse input.

    Raises :class:`GeometryError` for a wrong shape, non-finite or negative
    weights, or rows that do not sum to 1 (naming the first vertex).  The input
    is never modified: a weight matrix that is not already this function's
    read-only result is copied (its own results pass through unchecked: their
    arrays are read-only, so a frame made from another's weights costs nothing).
    """
    if getattr(weights, "_mhv_checked", False) and weights.shape == (n, n_joints):
        return weights  # this function's own read-only result: checked once, unchangeable
    if sp.issparse(weights):
        W = sp.csr_array(weights, dtype=np.float64)
        if W.shape != (n, n_joints):
            raise GeometryError(f"weights must have shape ({n}, {n_joints}), got {W.shape}")
        W = W.copy()  # the caller's arrays are not frozen under them
        W.sum_duplicates()
    else:
        W = sp.csr_array(float_array(weights, (n, n_joints), "weights", GeometryError))
    if not np.all(np.isfinite(W.data)):
        raise GeometryError("weights must be finite")
    if W.data.size and W.data.min() < 0:
        v = int(np.searchsorted(W.indptr, int(np.argmin(W.data)), side="right") - 1)
        raise GeometryError(f"weights of vertex {v} are negative; weights must be >= 0")
    sums = np.asarray(W.sum(axis=1)).ravel()
    off = np.flatnonzero(np.abs(sums - 1.0) > WEIGHT_TOLERANCE)
    if len(off):
        raise GeometryError(
            f"weights of vertex {off[0]} sum to {sums[off[0]]:.6g}, not 1 "
            f"({len(off)} vertices); normalise the rows (W / W.sum(1, keepdims=True))")
    for a in (W.data, W.indices, W.indptr):
        a.flags.writeable = False
    W._mhv_checked = True
    return W


@dataclass(frozen=True, eq=False)
class Frame:
    """One captured frame ``M_n = {V_n, E_n}`` with its skinning and pose.

    Attributes
    ----------
    vertices : (n, 3) float64
        Positions in metres, z up.
    faces : (m, 3) int64
        Triangles, indices into ``vertices``.
    weights : (n, J) scipy.sparse.csr_array of float64
        Skinning weights, non-negative, rows summing to 1, kept sparse (a vertex has
        a few influences: memory grows with vertices x influences, not x joints).
        Given dense or sparse; ``weights.toarray()`` is the dense ``(n, J)`` array.
    pose : Pose
        The skeleton pose fitted to this frame.

    A frame made by :meth:`skinned` with ``lazy=True`` (and any frame made from it) holds
    no vertices: ``vertices`` skins them when read, the same bits each time; ``lazy`` says
    which kind a frame is.
    """

    vertices: np.ndarray
    faces: np.ndarray
    weights: sp.csr_array
    pose: Pose

    def __post_init__(self) -> None:
        V = float_array(self.vertices, (None, 3), "vertices", GeometryError, finite=False,
                        copy=True)
        bad = np.flatnonzero(~np.all(np.isfinite(V), axis=1))
        if len(bad):
            raise GeometryError(
                f"vertex {bad[0]} has non-finite coordinates {V[bad[0]].tolist()} "
                f"({len(bad)} such vertices); repair or drop them before building a Frame")
        F = int_array(self.faces, (None, 3), "faces", GeometryError, copy=True)
        n = V.shape[0]
        if n == 0:
            raise GeometryError("a frame needs at least one vertex")
        if F.size and (F.min() < 0 or F.max() >= n):
            f = int(np.flatnonzero((F < 0).any(1) | (F >= n).any(1))[0])
            raise GeometryError(
                f"face {f} = {F[f].tolist()} indexes a vertex outside [0, {n})")
        degenerate = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 0] == F[:, 2])
        if degenerate.any():
            f = int(np.flatnonzero(degenerate)[0])
            raise GeometryError(
                f"face {f} = {F[f].tolist()} repeats a vertex ({int(degenerate.sum())} "
                "degenerate faces); remove them first")
        if not isinstance(self.pose, Pose):
            raise VideoError(f"pose must be a Pose, got {type(self.pose).__name__}")
        W = skinning_weights(self.weights, n, self.pose.n_joints)
        object.__setattr__(self, "vertices", frozen(V))
        object.__setattr__(self, "faces", frozen(F))
        object.__setattr__(self, "weights", W)

    def moved(self, vertices: np.ndarray, pose: Pose) -> Frame:
        """This frame's mesh with new ``vertices (n, 3)`` and ``pose``: its faces and weights
        shared, not copied and checked again (a rigid motion of the frame, or the frame
        skinned to another pose, keeps its topology).  The vertices are checked finite."""
        V = float_array(vertices, (self.n_vertices, 3), "vertices", GeometryError, finite=False,
                        copy=True)
        if not np.isfinite(V).all():
            raise GeometryError("moved vertices must be finite; the transform or the skinning "
                                "gave NaN or infinity")
        self._check_pose(pose, "a moved frame")
        out = object.__new__(Frame)
        object.__setattr__(out, "vertices", frozen(V))
        object.__setattr__(out, "faces", self.faces)
        object.__setattr__(out, "weights", self.weights)
        object.__setattr__(out, "pose", pose)
        return out

    def skinned(self, transforms: np.ndarray, pose: Pose, lazy: bool | None = None) -> Frame:
        """This frame's mesh deformed by linear blend skinning to ``pose``, its faces and
        weights shared (docs/method.md §5.4).

        Parameters
        ----------
        transforms : (J, 4, 4) float
            Per-joint transforms from this frame's pose to ``pose``
            (:func:`mhvlib.skinning.relative_transforms`).
        pose : Pose
            The new frame's pose.
        lazy : bool, optional
            Keep only the recipe (this frame and the transforms, a few hundred bytes) and
            skin the vertices each time they are read, instead of holding them: a long take
            of a rigged mesh then costs its poses, not frames x vertices x 24 bytes.  Default:
            lazy when this frame is (frames derived from a lazy frame stay lazy).
        """
        M = float_array(transforms, (self.pose.n_joints, 4, 4), "transforms", copy=True)
        self._check_pose(pose, "a skinned frame")
        if lazy or (lazy is None and self.lazy):
            return _derived(self, _Skinned(self, frozen(M)), pose)
        return self.moved(skin(self.vertices, self.weights, M), pose)

    def rigidly_moved(self, T: np.ndarray, pose: Pose, lazy: bool | None = None) -> Frame:
        """This frame moved by the rigid transform ``T (4, 4)`` with the new ``pose``: its
        faces and weights shared; ``lazy`` as for :meth:`skinned`."""
        return self._moved_by(frozen(_rigid(T)), pose, lazy)

    def _moved_by(self, T: np.ndarray, pose: Pose, lazy: bool | None) -> Frame:
        """:meth:`rigidly_moved` by a ``T`` already checked rigid (a video's, once)."""
        if lazy or (lazy is None and self.lazy):
            self._check_pose(pose, "a moved frame")
            return _derived(self, _Rigid(self, T), pose)
        return self.moved(_Rigid(self, T)(), pose)

    def _check_pose(self, pose: Pose, what: str) -> None:
        if not isinstance(pose, Pose) or pose.n_joints != self.pose.n_joints:
            raise VideoError(f"{what} needs a Pose of the same skeleton")

    def vertices_at(self, index: np.ndarray) -> np.ndarray:
        """The vertices ``index`` (int array or ``(n,)`` bool mask) selects, ``(k, 3)``: a lazy
        frame (:meth:`skinned`) computes those alone (an interest volume of a 100k-vertex
        body: 2k skinned instead of 100k)."""
        return self.vertices[self._rows(index)]

    def submesh(self, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`mhvlib.meshing.submesh` of this frame: the vertices ``mask (n,) bool`` selects
        and the faces among them, re-indexed (a lazy frame computes only those vertices)."""
        mask = np.asarray(mask)
        if mask.dtype != bool or mask.shape != (self.n_vertices,):
            raise GeometryError(f"a frame's submesh needs an ({self.n_vertices},) bool mask, "
                                f"got {mask.dtype} {mask.shape}")
        return self.vertices_at(mask), kept_faces(self.faces, np.ascontiguousarray(mask))

    def _rows(self, index: np.ndarray) -> np.ndarray:
        """``index`` as checked row numbers, ``(k,) int64``."""
        index = np.asarray(index)
        n = self.n_vertices
        if index.dtype == bool:
            if index.shape != (n,):
                raise GeometryError(f"a vertex mask must have shape ({n},), got {index.shape}")
            return np.flatnonzero(index)
        index = int_array(index, (None,), "vertex index", GeometryError)
        if index.size and (index.min() < 0 or index.max() >= n):
            raise GeometryError(f"vertex index outside [0, {n}): {index.min()}..{index.max()}")
        return index

    @property
    def lazy(self) -> bool:
        """Whether the vertices are computed from another frame each time they are read
        (:meth:`skinned` with ``lazy=True``, and the frames made from such a frame)."""
        return False

    def recipe(self) -> tuple[Frame, tuple[tuple[str, np.ndarray], ...]] | None:
        """How a lazy frame's vertices are made: the held frame they start from and the steps
        applied to it in order, ``("skin", (J, 4, 4) transforms)`` or ``("rigid", (4, 4) T)``
        (:func:`from_recipe` makes the frame again, to the bit).  None for a held frame."""
        return None

    def like(self, vertices: np.ndarray, faces: np.ndarray, weights: object, pose: Pose
             ) -> Frame:
        """A frame of ``(vertices, faces, weights, pose)`` that shares this frame's faces and
        weights when they are equal to them (a rigged mesh's take read frame by frame: one
        copy of its topology, not one per frame), else a new :class:`Frame`, checked."""
        F = np.asarray(faces)
        if (len(vertices) == self.n_vertices and F.shape == self.faces.shape
                and np.array_equal(F, self.faces) and _same_weights(weights, self.weights)):
            return self.moved(vertices, pose)
        return Frame(vertices, faces, weights, pose)

    @property
    def n_vertices(self) -> int:
        return self.weights.shape[0]  # one weight row a vertex: no lazy vertices computed

    @property
    def n_faces(self) -> int:
        return self.faces.shape[0]

    def bone_labels(self) -> np.ndarray:
        """The dominant bone of every vertex, ``(n,) int64`` (figure 3 of the paper)."""
        W = self.weights  # read-only (skinning_weights): the labels are computed once and
        labels = getattr(W, "_mhv_labels", None)  # kept with them, shared by every frame of
        if labels is None:  # one rig (at 100k vertices, 0.8 MB a frame saved)
            labels = frozen(row_argmax(W.indptr, W.indices, W.data))
            W._mhv_labels = labels
        return labels

    def weight_on(self, joints: np.ndarray) -> np.ndarray:
        """Each vertex's total weight on ``joints``, ``(n,) float64``."""
        sel = np.zeros(self.weights.shape[1])
        sel[np.asarray(joints, dtype=np.int64)] = 1.0
        return self.weights @ sel


class _LazyFrame(Frame):
    """A :class:`Frame` whose vertices are its recipe's result, made each time they are read
    (read-only, like every frame's): its faces, weights and pose are held as any frame's."""

    def __new__(cls, *args: object, **kwargs: object) -> Frame:
        """Called with a frame's fields (``dataclasses.replace``): a held frame of them."""
        if args or kwargs:
            return Frame(*args, **kwargs)
        return object.__new__(cls)

    @property
    def vertices(self) -> np.ndarray:  # type: ignore[override]
        return frozen(self.__dict__["_recipe"]())

    def vertices_at(self, index: np.ndarray) -> np.ndarray:
        return frozen(self.__dict__["_recipe"].rows(self._rows(index)))

    @property
    def lazy(self) -> bool:
        return True

    def __reduce__(self) -> tuple:  # pickled as its recipe, not its vertices
        return (_derived, (self.__dict__["_source"], self.__dict__["_recipe"], self.pose))

    def recipe(self) -> tuple[Frame, tuple[tuple[str, np.ndarray], ...]]:
        steps: list[tuple[str, np.ndarray]] = []
        f: Frame = self
        while f.lazy:
            r = f.__dict__["_recipe"]
            steps.append(("skin", r.transforms) if isinstance(r, _Skinned) else ("rigid", r.T))
            f = f.__dict__["_source"]
        return f, tuple(reversed(steps))


def from_recipe(base: Frame, steps: Sequence[tuple[str, np.ndarray]], pose: Pose) -> Frame:
    """The lazy frame of :meth:`Frame.recipe`: ``base`` (a frame) with the ``steps`` applied
    in order, and ``pose``; its vertices are the same bits as those of the frame the recipe
    was read from.  No steps: ``base`` with ``pose``, held."""
    if not isinstance(base, Frame):
        raise VideoError(f"a recipe starts from a Frame, got {type(base).__name__}")
    base._check_pose(pose, "a recipe's frame")
    f = base
    for k, (kind, A) in enumerate(steps):
        if kind == "skin":
            f = f.skinned(A, pose, lazy=True)
        elif kind == "rigid":
            f = f.rigidly_moved(A, pose, lazy=True)
        else:
            raise VideoError(f"recipe step {k} is {kind!r}; steps are 'skin' or 'rigid'")
    return f if steps else base.moved(base.vertices, pose)


def _derived(source: Frame, recipe: object, pose: Pose) -> Frame:
    """A lazy frame of ``source``'s faces and weights whose vertices are ``recipe()``."""
    out = object.__new__(_LazyFrame)
    object.__setattr__(out, "faces", source.faces)
    object.__setattr__(out, "weights", source.weights)
    object.__setattr__(out, "pose", pose)
    object.__setattr__(out, "_source", source)
    object.__setattr__(out, "_recipe", recipe)
    return out


@dataclass(frozen=True, eq=False)
class _Skinned:
    """Recipe: ``source``'s vertices skinned by per-joint ``transforms (J, 4, 4)``."""

    source: Frame
    transforms: np.ndarray

    def __call__(self) -> np.ndarray:
        f = self.source
        return skin(f.vertices, f.weights, self.transforms)

    def rows(self, index: np.ndarray) -> np.ndarray:
        """The vertices ``index`` only: the same rows of the skinning, bit for bit."""
        f = self.source
        return skin(f.vertices_at(index), f.weights[index], self.transforms)


@dataclass(frozen=True, eq=False)
class _Rigid:
    """Recipe: ``source``'s vertices moved by the rigid transform ``T (4, 4)``."""

    source: Frame
    T: np.ndarray

    def __call__(self) -> np.ndarray:
        return self._move(self.source.vertices)

    def rows(self, index: np.ndarray) -> np.ndarray:
        """The vertices ``index`` only."""
        return self._move(self.source.vertices_at(index))

    def _move(self, V: np.ndarray) -> np.ndarray:
        return V @ self.T[:3, :3].T + self.T[:3, 3]


def _rigid(T: np.ndarray) -> np.ndarray:
    """``T`` as a checked ``(4, 4)`` float64 copy; :class:`VideoError` unless it is rigid."""
    T = float_array(T, (4, 4), "T", copy=True)
    R = T[:3, :3]
    if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise VideoError("T must be a rigid transform (orthonormal rotation, det +1)")
    return T


def _same_weights(weights: object, W: sp.csr_array) -> bool:
    """Whether ``weights`` (dense or sparse) hold exactly the stored weights ``W``."""
    if sp.issparse(weights):
        other = sp.csr_array(weights)
        if not other.has_canonical_format:  # summed on a copy: the input is not touched
            other = other.copy()
            other.sum_duplicates()
        return (other.shape == W.shape and np.array_equal(other.indptr, W.indptr)
                and np.array_equal(other.indices, W.indices)
                and np.array_equal(other.data, W.data))
    dense = np.asarray(weights)
    return dense.shape == W.shape and np.array_equal(dense, W.toarray())


def transform_pose(skeleton: Skeleton, pose: Pose, T: np.ndarray) -> Pose:
    """The pose whose skeleton is the given one moved rigidly by ``T``.

    Parameters
    ----------
    skeleton : Skeleton
    pose : Pose
    T : (4, 4) float
        Rigid transform applied in world coordinates.

    Returns
    -------
    Pose
        Root rotation ``R_T R_root``; root translation such that the root
        joint lands at ``T`` applied to its old position.
    """
    T = float_array(T, (4, 4), "T")
    R, t = T[:3, :3], T[:3, 3]
    root_world = skeleton.offsets[0] + pose.root_translation
    rotations = np.array(pose.rotations)
    rotations[0] = R_to_r(R @ r_to_R(pose.rotations[0]))
    return Pose(R @ root_world + t - skeleton.offsets[0], rotations)


@dataclass(frozen=True, eq=False)
class Video3D:
    """A 3D video: frames, the skeleton fitted to them, and the frame rate.

    Attributes
    ----------
    frames : tuple of Frame, length F >= 1
    skeleton : Skeleton
    fps : float
        Frames per second.
    name : str
    """

    frames: tuple[Frame, ...]
    skeleton: Skeleton
    fps: float = 30.0
    name: str = "video"

    def __post_init__(self) -> None:
        frames = tuple(self.frames)
        if not frames:
            raise VideoError(f"video {self.name!r} has no frames; a 3D video needs at least one")
        if not isinstance(self.skeleton, Skeleton):
            raise VideoError(f"skeleton must be a Skeleton, got {type(self.skeleton).__name__}")
        J = self.skeleton.n_joints
        for i, f in enumerate(frames):
            if not isinstance(f, Frame):
                raise VideoError(f"frame {i} is a {type(f).__name__}, not a Frame")
            if f.pose.n_joints != J:
                raise VideoError(
                    f"frame {i} has a pose of {f.pose.n_joints} joints, the skeleton {J}")
        object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "fps", positive(self.fps, "fps"))
        object.__setattr__(self, "name", str(self.name))

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self) -> Iterator[Frame]:
        return iter(self.frames)

    def __getitem__(self, key: int | slice) -> Frame | Video3D:
        """An int gives a :class:`Frame`; a slice gives a :class:`Video3D`."""
        if isinstance(key, slice):
            frames = self.frames[key]
            if not frames:
                raise VideoError(f"slice {key} of a {len(self)}-frame video is empty")
            return self.with_frames(frames)
        try:
            return self.frames[key]
        except IndexError:
            raise VideoError(f"frame {key} out of range for {len(self)} frames") from None

    def with_frames(self, frames: Sequence[Frame], name: str | None = None) -> Video3D:
        """The same skeleton and fps with other frames."""
        return Video3D(tuple(frames), self.skeleton, self.fps, self.name if name is None else name)

    # ------------------------------------------------------------------ poses
    @property
    def poses(self) -> tuple[Pose, ...]:
        return tuple(f.pose for f in self.frames)

    @property
    def root_translations(self) -> np.ndarray:
        """``(F, 3)`` root translation per frame."""
        return np.stack([f.pose.root_translation for f in self.frames])

    @property
    def rotations(self) -> np.ndarray:
        """``(F, J, 3)`` joint rotation vectors per frame."""
        return np.stack([f.pose.rotations for f in self.frames])

    def transforms(self) -> np.ndarray:
        """``(F, J, 4, 4)`` world transforms of every joint in every frame."""
        return self.skeleton.fk(self.root_translations, self.rotations)

    def joint_positions(self) -> np.ndarray:
        """``(F, J, 3)`` world joint positions."""
        return self.transforms()[..., :3, 3]

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return (len(self) - 1) / self.fps

    def vertex_counts(self) -> np.ndarray:
        """``(F,) int64`` vertex count per frame (differs frame to frame in captured video)."""
        return np.array([f.n_vertices for f in self.frames], dtype=np.int64)

    def transformed(self, T: np.ndarray) -> Video3D:
        """The whole video moved by one rigid transform ``T (4, 4)``: meshes and poses."""
        T = frozen(_rigid(T))  # checked once for every frame
        frames = [f._moved_by(T, transform_pose(self.skeleton, f.pose, T), None)
                  for f in self.frames]
        return self.with_frames(frames)


def concatenate(videos: Iterable[Video3D], shared_boundary: bool = False,
                name: str | None = None) -> Video3D:
    """Join videos of one skeleton and frame rate end to end.

    Parameters
    ----------
    videos : iterable of Video3D
    shared_boundary : bool, default: False
        Consecutive pieces share their boundary frame (motion segments do,
        docs/method.md §3): drop the first frame of every piece after the first.
    name : str, optional
        default: the first video's name.
    """
    videos = list(videos)
    if not videos:
        raise VideoError("nothing to concatenate")
    first = videos[0]
    frames: list[Frame] = list(first.frames)
    for k, v in enumerate(videos[1:], start=1):
        if v.skeleton != first.skeleton:
            raise VideoError(f"video {k} ({v.name!r}) has another skeleton than video 0")
        if v.fps != first.fps:
            raise VideoError(f"video {k} runs at {v.fps} fps, video 0 at {first.fps} fps")
        frames.extend(v.frames[1:] if shared_boundary else v.frames)
    return first.with_frames(frames, name)


def skinned_video(rest: Frame, poses: Sequence[Pose], skeleton: Skeleton, fps: float = 30.0,
                  name: str = "video", lazy: bool = True) -> Video3D:
    """A rigged mesh's take: the mesh ``rest`` (in its own ``rest.pose``, with its weights)
    skinned to every pose (docs/method.md §5.4).

    Parameters
    ----------
    rest : Frame
        The mesh in the pose it was modelled (bound) in, e.g. the skeleton's rest pose.
    poses : sequence of Pose, length F >= 1
    skeleton : Skeleton
    fps : float, default: 30
    name : str, default: "video"
    lazy : bool, default: True
        Lazy frames (:meth:`Frame.skinned`): each holds its pose and skins the mesh when
        its vertices are read, so memory grows with frames x joints, not frames x
        vertices (a 100k-vertex, 300-frame take: a few MB instead of 0.7 GB).

    Returns
    -------
    Video3D
        F frames sharing ``rest``'s faces and weights.
    """
    if not isinstance(rest, Frame):
        raise VideoError(f"rest must be a Frame, got {type(rest).__name__}")
    if not isinstance(skeleton, Skeleton) or skeleton.n_joints != rest.pose.n_joints:
        raise VideoError("skeleton must be the Skeleton of the rest frame's pose "
                         f"({rest.pose.n_joints} joints)")
    frames = tuple(rest.skinned(relative_transforms(skeleton, rest.pose, p), p, lazy=lazy)
                   for p in poses)
    return Video3D(frames, skeleton, fps, name)

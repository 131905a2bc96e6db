"""The one exception hierarchy of mhvlib.

Every error the library raises on purpose is an :class:`MHVError`; its
subclasses say which kind of input was wrong.  Messages name what was wrong,
where (frame, vertex, joint, line) and what to do about it.
"""

from __future__ import annotations

__all__ = [
    "FormatError",
    "GeometryError",
    "MHVError",
    "MHVWarning",
    "ParameterError",
    "SkeletonError",
    "VideoError",
]


class MHVError(Exception):
    """Base class of every error mhvlib raises on purpose."""


class ParameterError(MHVError, ValueError):
    """A parameter is outside its documented range or of the wrong shape."""


class GeometryError(MHVError, ValueError):
    """A mesh is unusable: non-finite vertices, bad faces, bad weights."""


class SkeletonError(MHVError, ValueError):
    """A skeleton or pose is inconsistent: parents, offsets, limits, joints."""


class VideoError(MHVError, ValueError):
    """A 3D video is inconsistent: no frames, frames of another skeleton."""


class FormatError(MHVError, ValueError):
    """A file or folder is not in the expected format, or is damaged."""


class MHVWarning(UserWarning):
    """Something was assumed or repaired that the caller should know about.

    A reader that must guess (a BVH file's unit or up axis) or that read past
    a defect (a frame count that disagrees with the data) says so with this
    warning, naming what it assumed and how to state it instead.
    """

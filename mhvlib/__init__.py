"""mhvlib: editing two separately captured 3D videos into contact with Motion History Volumes.

The specification is docs/method.md (shared with the project); section numbers in
docstrings refer to it.  ``import mhvlib`` needs only numpy and scipy (and
libigl where a function says so); views live in :mod:`mhvlib.viz`.
"""

from mhvlib.errors import (
    FormatError,
    GeometryError,
    MHVError,
    ParameterError,
    SkeletonError,
    VideoError,
)
from mhvlib.skeleton import Pose, Skeleton
from mhvlib.video import Frame, Video3D, concatenate

__version__ = "0.1.0"

__all__ = [
    "FormatError",
    "Frame",
    "GeometryError",
    "MHVError",
    "ParameterError",
    "Pose",
    "Skeleton",
    "SkeletonError",
    "Video3D",
    "VideoError",
    "__version__",
    "concatenate",
]

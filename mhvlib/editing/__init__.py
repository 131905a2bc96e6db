"""The editors of METHOD.md §5 and the pipeline that chains them.

``position`` (planar ICP, §5.1) → ``posture`` (conjugate gradients, §5.2) →
``motion`` (discs and IK, §5.3) → ``surface`` (skinning a captured frame,
§5.4); :func:`edit_pair` runs them all.
"""

from mhvlib.editing.pipeline import (
    Editor,
    EditParams,
    EditResult,
    SegmentEdit,
    edit_pair,
    output_segments,
)
from mhvlib.editing.position import (
    PlanarICPResult,
    PositionResult,
    edit_position,
    planar_icp,
    planar_procrustes,
)
from mhvlib.editing.posture import PostureResult, PostureWeights, edit_posture

__all__ = [
    "EditParams",
    "EditResult",
    "Editor",
    "PlanarICPResult",
    "PositionResult",
    "PostureResult",
    "PostureWeights",
    "SegmentEdit",
    "edit_pair",
    "edit_position",
    "edit_posture",
    "output_segments",
    "planar_icp",
    "planar_procrustes",
]

"""The editors of docs/method.md §5 and the pipeline that chains them.

``position`` (planar ICP, §5.1) → ``posture`` (BFGS, or the paper's conjugate gradients, §5.2) →
``motion`` (discs and IK, §5.3) → ``surface`` (skinning a captured frame,
§5.4); ``scene`` says who takes part (performers, their parts, the contact),
``stages`` runs one segment's stages, ``pipeline`` chains and caches them
(:class:`Editor`, :func:`edit_pair`), ``result`` holds what they did.
"""

from mhvlib.editing.motion import disc_energy, optimise_discs
from mhvlib.editing.pipeline import Editor, edit_pair
from mhvlib.editing.position import (
    PlanarICPResult,
    PositionResult,
    edit_position,
    planar_icp,
    planar_procrustes,
)
from mhvlib.editing.posture import PostureResult, PostureWeights, edit_posture, posture_energy
from mhvlib.editing.result import EditParams, EditResult, EndEdit, SegmentEdit, output_segments
from mhvlib.editing.scene import Contact, ContactEnd, Part, Performer, make_performer

__all__ = [
    "Contact",
    "ContactEnd",
    "EditParams",
    "EditResult",
    "Editor",
    "EndEdit",
    "Part",
    "Performer",
    "PlanarICPResult",
    "PositionResult",
    "PostureResult",
    "PostureWeights",
    "SegmentEdit",
    "disc_energy",
    "edit_pair",
    "edit_position",
    "edit_posture",
    "make_performer",
    "optimise_discs",
    "output_segments",
    "planar_icp",
    "planar_procrustes",
    "posture_energy",
]

"""Views: pyvista scenes and matplotlib plots (imported lazily; needs the ``viz`` extra).

``import mhvlib`` never imports pyvista or matplotlib; ``mhvlib.viz`` imports
them only when a function that needs them runs.
"""

from mhvlib.viz.body_view import plot_boundary_jerk, plot_contact_normals, plot_feet
from mhvlib.viz.edit_view import (
    comparison_strip,
    contact_closeups,
    interest_masks,
    plot_contact_gap,
    plot_disc_positions,
    plot_ik_disc,
    render_animation,
    save_gif,
    save_mp4,
    surface_source_view,
)
from mhvlib.viz.group_view import group_masks, group_strip, plot_group_contacts, plot_lean
from mhvlib.viz.mhv_view import FACE_COLOURS, plot_disc_spacing, plot_mhv, render_mhv
from mhvlib.viz.plan_view import PHASE_COLOURS, plot_plan
from mhvlib.viz.render import (
    FrameRenderer,
    bone_colours,
    bone_palette,
    frame_strip,
    render_frames,
    save_image,
    show,
    side_view,
    skeleton_lines,
)

__all__ = [
    "FACE_COLOURS",
    "PHASE_COLOURS",
    "FrameRenderer",
    "bone_colours",
    "bone_palette",
    "comparison_strip",
    "contact_closeups",
    "frame_strip",
    "group_masks",
    "group_strip",
    "interest_masks",
    "plot_boundary_jerk",
    "plot_contact_gap",
    "plot_contact_normals",
    "plot_disc_positions",
    "plot_disc_spacing",
    "plot_feet",
    "plot_group_contacts",
    "plot_ik_disc",
    "plot_lean",
    "plot_mhv",
    "plot_plan",
    "render_animation",
    "render_frames",
    "render_mhv",
    "save_gif",
    "save_image",
    "save_mp4",
    "show",
    "side_view",
    "skeleton_lines",
    "surface_source_view",
]

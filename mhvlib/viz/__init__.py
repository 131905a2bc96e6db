"""Views: pyvista scenes and matplotlib plots (imported lazily; needs the ``viz`` extra).

``import mhvlib`` never imports pyvista or matplotlib; ``mhvlib.viz`` imports
them only when a function that needs them runs.
"""

from mhvlib.viz.render import (
    bone_colours,
    frame_strip,
    render_frames,
    save_image,
    skeleton_lines,
)

__all__ = ["bone_colours", "frame_strip", "render_frames", "save_image", "skeleton_lines"]

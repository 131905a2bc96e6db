"""Reading and writing 3D videos: the folder format (docs/format.md), PLY, OBJ, BVH, sequences."""

from mhvlib.io.atomic import atomic_folder, write_bytes_atomic, write_text_atomic
from mhvlib.io.bvh import BVHMotion, read_bvh, write_bvh
from mhvlib.io.folder import FORMAT_VERSION, load_video, save_video
from mhvlib.io.gltf import glb_bytes, write_glb
from mhvlib.io.obj import read_obj
from mhvlib.io.ply import read_ply, write_ply
from mhvlib.io.sequence import bone_weights, read_mesh, read_mesh_sequence, read_rigged_mesh

__all__ = [
    "FORMAT_VERSION",
    "BVHMotion",
    "atomic_folder",
    "bone_weights",
    "glb_bytes",
    "load_video",
    "read_bvh",
    "read_mesh",
    "read_mesh_sequence",
    "read_obj",
    "read_ply",
    "read_rigged_mesh",
    "save_video",
    "write_bvh",
    "write_bytes_atomic",
    "write_glb",
    "write_ply",
    "write_text_atomic",
]

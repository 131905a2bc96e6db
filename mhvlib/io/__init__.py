"""Reading and writing 3D videos (the folder format of docs/format.md, PLY meshes)."""

from mhvlib.io.atomic import atomic_folder, write_bytes_atomic, write_text_atomic
from mhvlib.io.folder import FORMAT_VERSION, load_video, save_video
from mhvlib.io.ply import read_ply, write_ply

__all__ = [
    "FORMAT_VERSION",
    "atomic_folder",
    "load_video",
    "read_ply",
    "save_video",
    "write_bytes_atomic",
    "write_ply",
    "write_text_atomic",
]

"""The editors of METHOD.md §5: position (this module's ``position``); posture,
motion and surface editing follow (issue 4)."""

from mhvlib.editing.position import PlanarICPResult, planar_icp, planar_procrustes

__all__ = ["PlanarICPResult", "planar_icp", "planar_procrustes"]

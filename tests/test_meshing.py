"""Marching cubes of a sampled field (mhvlib.meshing.contour) against libigl's dense call
and against the analytic sphere."""

import numpy as np
import pytest

from mhvlib.meshing import Grid, contour, is_closed


def _dense(grid: Grid, level: float) -> tuple[np.ndarray, np.ndarray]:
    """libigl's dense marching cubes over every grid point (what contour replaced)."""
    import igl

    n = [int(x) for x in grid.shape]
    axes = [grid.origin[d] + grid.spacing * np.arange(n[d]) for d in range(3)]
    X, Y, Z = np.meshgrid(*axes, indexing="ij")
    GV = np.stack([X.ravel(order="F"), Y.ravel(order="F"), Z.ravel(order="F")], axis=1)
    V, F, _ = igl.marching_cubes(grid.S.ravel(order="F") - level, GV, *n, 0.0)
    return V, F


def _sphere_grid(radius: float, spacing: float, centre=(0.1, -0.2, 0.3), shift=None) -> Grid:
    c = np.asarray(centre)
    grid = Grid(c - radius - 0.05, c + radius + 0.05, spacing, 1.0, shift)
    sl, P = grid.block(c - 2 * radius, c + 2 * radius)
    grid.combine(sl, np.linalg.norm(P - c, axis=1) - radius, np.minimum)
    return grid


@pytest.mark.parametrize("level", [0.0, 0.013])
def test_contour_is_libigls_dense_marching_cubes_vertex_for_vertex(level):
    """The sparse call sees the crossed cells in the dense call's order: the same raw mesh
    to the bit, also with field values exactly at the level on grid points."""
    from mhvlib.meshing import weld

    rng = np.random.default_rng(0)
    for spacing, shift in ((0.02, None), (0.013, rng.random(3)), (0.025, rng.random(3))):
        grid = _sphere_grid(0.2, spacing, shift=shift)
        grid.S[::3, ::2, :] = np.round(grid.S[::3, ::2, :], 2)  # many values equal to 0.0
        V0, F0 = _dense(grid, level)
        V, F = contour(grid, level)
        W0, G0 = weld(np.asarray(V0), np.asarray(F0, dtype=np.int64))
        np.testing.assert_array_equal(V, W0)
        np.testing.assert_array_equal(F, G0)
        assert len(F) > 1000


def test_a_sphere_is_closed_with_the_analytic_volume_and_area():
    r = 0.25
    V, F = contour(_sphere_grid(r, 0.01))
    assert is_closed(F)
    volume = np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() / 6
    area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                                axis=1).sum()
    assert volume == pytest.approx(4 / 3 * np.pi * r**3, rel=2e-3)  # positive: outward
    assert area == pytest.approx(4 * np.pi * r**2, rel=5e-3)
    assert np.abs(np.linalg.norm(V - (0.1, -0.2, 0.3), axis=1) - r).max() < 0.01 * 0.1


def test_a_field_that_never_crosses_the_level_has_no_surface():
    grid = Grid(np.zeros(3), np.ones(3), 0.25, 1.0)
    V, F = contour(grid)
    assert V.shape == (0, 3) and F.shape == (0, 3) and F.dtype == np.int64
    flat = Grid(np.zeros(3), np.ones(3), 0.25, -1.0)
    flat.S = flat.S[:1]  # one layer of points: no cells
    assert contour(flat)[1].shape == (0, 3)


def test_surface_samples_are_within_step_over_root_3_of_every_surface_point():
    from scipy.spatial import cKDTree

    from mhvlib.errors import GeometryError
    from mhvlib.meshing import surface_samples

    rng = np.random.default_rng(1)
    V = rng.normal(scale=0.1, size=(40, 3))
    F = rng.integers(0, 40, size=(60, 3))
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    for step in (0.5, 0.05, 0.013):
        S = surface_samples(V, F, step)
        np.testing.assert_array_equal(S[:len(V)], V)  # the vertices first, as they are
        b = rng.dirichlet(np.ones(3), size=(len(F), 200))  # points all over every face
        P = np.einsum("fsc,fcd->fsd", b, V[F]).reshape(-1, 3)
        d = cKDTree(S).query(P)[0]
        assert d.max() <= step / np.sqrt(3) * (1 + 1e-12)
        assert d.max() > step / 4  # as sparse as the bound allows, not far denser
    assert len(surface_samples(V, F[:0], 0.1)) == len(V)
    with pytest.raises(GeometryError, match="step"):
        surface_samples(V, F, 0.0)
    with pytest.raises(GeometryError, match="index"):
        surface_samples(V, F + 40, 0.1)

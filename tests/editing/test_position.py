import numpy as np
import pytest

from mhvlib.editing import planar_icp, planar_procrustes
from mhvlib.errors import ParameterError
from mhvlib.transforms import Rt_to_T, rotation_z


def _cloud(n=400, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(scale=[0.3, 0.2, 0.4], size=(n, 3))


@pytest.mark.parametrize(("angle", "t"), [(0.0, (0.2, -0.1)), (0.35, (0.3, 0.1)),
                                          (-0.2, (-0.05, 0.25))])
def test_procrustes_recovers_a_known_planar_motion(angle, t):
    P = _cloud()
    T = Rt_to_T(rotation_z(angle), np.array([t[0], t[1], 0.0]))
    a, tt = planar_procrustes(P, P @ T[:3, :3].T + T[:3, 3])
    assert a == pytest.approx(angle, abs=1e-12)
    np.testing.assert_allclose(tt, t, atol=1e-12)


def test_icp_recovers_a_known_planar_motion_without_correspondences():
    P = _cloud()
    T = Rt_to_T(rotation_z(0.3), np.array([0.12, -0.08, 0.0]))
    Q = (P @ T[:3, :3].T + T[:3, 3])[np.random.default_rng(1).permutation(len(P))]
    res = planar_icp(P, Q)
    assert res.converged and res.rms < 1e-9
    assert res.angle == pytest.approx(0.3, abs=1e-9)
    np.testing.assert_allclose(res.translation, [0.12, -0.08], atol=1e-9)
    assert np.all(np.diff(res.history) <= 1e-15)  # never worse
    np.testing.assert_allclose(res.transform[2], [0, 0, 1, 0])  # heights never change


def test_icp_never_moves_heights_and_never_gets_worse():
    P = _cloud()
    Q = _cloud(seed=5) + [0.4, -0.2, 0.3]
    res = planar_icp(P, Q)
    assert res.transform[2, 3] == 0.0 and res.transform[2, 2] == 1.0
    assert res.rms <= res.history[0]
    assert np.all(np.diff(res.history) <= 1e-12)


def test_bad_input():
    with pytest.raises(ParameterError):
        planar_icp(np.zeros((0, 3)), _cloud())
    with pytest.raises(ParameterError, match="shape"):
        planar_icp(np.zeros((5, 2)), _cloud())
    with pytest.raises(ParameterError, match="non-finite"):
        planar_icp(np.full((3, 3), np.nan), _cloud())

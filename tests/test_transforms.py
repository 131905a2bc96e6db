import numpy as np
import pytest

from mhvlib.transforms import (
    R_to_r,
    Rt_to_T,
    T_apply,
    T_inv,
    left_jacobian,
    r_to_R,
    rotation_z,
    skew,
)


def test_rotvec_matrix_round_trip_batched():
    r = np.random.default_rng(0).normal(size=(4, 5, 3))
    r = r / np.linalg.norm(r, axis=-1, keepdims=True) * 2.0  # angles below pi
    R = r_to_R(r)
    assert R.shape == (4, 5, 3, 3) and R.dtype == np.float64
    np.testing.assert_allclose(R_to_r(R), r, atol=1e-12)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)


def test_read_only_input_is_accepted():
    r = np.zeros((2, 3))
    r.flags.writeable = False
    assert r_to_R(r).shape == (2, 3, 3)


def test_T_inverse_and_apply():
    rng = np.random.default_rng(1)
    T = Rt_to_T(r_to_R(rng.normal(size=3)), rng.normal(size=3))
    np.testing.assert_allclose(T @ T_inv(T), np.eye(4), atol=1e-12)
    p = rng.normal(size=(6, 3))
    np.testing.assert_allclose(T_apply(T_inv(T), T_apply(T, p)), p, atol=1e-12)


def test_rotation_z_quarter_turn():
    np.testing.assert_allclose(rotation_z(np.pi / 2) @ [1.0, 0, 0], [0, 1.0, 0], atol=1e-15)


def test_skew_is_cross_product():
    a, b = np.random.default_rng(2).normal(size=(2, 3))
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-14)


@pytest.mark.parametrize("r", [np.array([0.3, -1.2, 0.8]), np.array([1e-9, 0, 2e-9]),
                               np.array([0.0, 0.0, 3.0])])
def test_left_jacobian_matches_finite_differences(r):
    J = left_jacobian(r)
    eps = 1e-7
    R = r_to_R(r)
    for i in range(3):
        dr = np.zeros(3)
        dr[i] = eps
        dR = (r_to_R(r + dr) - r_to_R(r - dr)) / (2 * eps)
        W = dR @ R.T  # skew of the spatial angular velocity
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(J[:, i], omega, atol=1e-6)

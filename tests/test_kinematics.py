"""Kinematics of the CasADi model against hand-derived cases and finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_states

import msrm_sym as ms

L = 0.15


def ry(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize("n", [1, 2, 3])
def test_straight_pose_is_a_line_of_length_n_l(n):
    model = ms.SymbolicModel(ms.RobotParams(n_modules=n))
    pose = model.tip_pose(np.zeros(2 * n))
    np.testing.assert_allclose(pose[:3, :3], np.eye(3), atol=1e-15)
    np.testing.assert_allclose(pose[:3, 3], [0, 0, n * L], atol=1e-15)
    tips = model.module_tip_positions(np.zeros(2 * n))
    np.testing.assert_allclose(tips, [[0, 0, (i + 1) * L] for i in range(n)], atol=1e-15)


@pytest.mark.parametrize("kappa", [1e-9, 0.3, 2.0, 10.0, -4.0])
def test_one_module_in_xz_plane_is_a_circular_arc(model1, kappa):
    theta = kappa * L
    pose = model1.tip_pose([kappa, 0.0])
    # 2 sin^2(theta/2) = 1 - cos(theta) without the cancellation at tiny kappa
    expected = [2 * np.sin(theta / 2) ** 2 / kappa, 0.0, np.sin(theta) / kappa]
    np.testing.assert_allclose(pose[:3, 3], expected, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(pose[:3, :3], ry(theta), atol=1e-14)


def test_module_transform_is_rz_ry_rz_and_chain_composes(model2):
    """Webster & Jones no-twist form R = Rz(phi) Ry(theta) Rz(-phi), chained T1 T2."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        k1, k2 = rng.uniform(-8, 8, 2)
        p1, p2 = rng.uniform(-np.pi, np.pi, 2)

        def h(k, p):
            t = k * L
            rot = rz(p) @ ry(t) @ rz(-p)
            pos = np.array([np.cos(p) * (1 - np.cos(t)) / k, np.sin(p) * (1 - np.cos(t)) / k,
                            np.sin(t) / k])
            out = np.eye(4)
            out[:3, :3], out[:3, 3] = rot, pos
            return out

        expected = h(k1, p1) @ h(k2, p2)
        np.testing.assert_allclose(model2.tip_pose([k1, p1, k2, p2]), expected, atol=1e-13)


def test_cable_round_trip_all_quadrants(model2):
    rng = np.random.default_rng(7)
    q = np.empty((200, 4))
    q[:, 0::2] = rng.uniform(0.01, 15.0, (200, 2))
    q[:, 1::2] = rng.uniform(-np.pi + 1e-3, np.pi, (200, 2))
    assert {int(np.floor(a / (np.pi / 2))) for a in q[:, 1]} == {-2, -1, 0, 1}
    cables = model2.cable_lengths(q)
    back = model2.configuration_from_cables(cables)
    np.testing.assert_allclose(back, q, rtol=1e-12, atol=0)


def test_cables_are_equal_when_straight(model2):
    np.testing.assert_allclose(model2.cable_lengths(np.zeros(4)), np.full((2, 3), L), rtol=1e-15)


def test_cable_lengths_match_eq3(model2):
    """l_j = l (1 - kappa r cos(sigma_j - phi)), sigma_j = pi/2 + (j-1) 2pi/3."""
    q = np.array([2.0, 0.7, -1.5, 2.9])
    sigma = np.pi / 2 + np.arange(3) * 2 * np.pi / 3
    expected = [L * (1 - q[2 * i] * 0.03 * np.cos(sigma - q[2 * i + 1])) for i in range(2)]
    np.testing.assert_allclose(model2.cable_lengths(q), expected, rtol=1e-15)


def _fd_twist(model, q, k, h=1e-6):
    """Central difference of the tip pose along q_k -> (linear velocity, angular velocity)."""
    dq = np.zeros_like(q)
    dq[k] = h
    tp, tm = model.tip_pose(q + dq), model.tip_pose(q - dq)
    d_pose = (tp - tm) / (2 * h)
    omega = d_pose[:3, :3] @ model.tip_pose(q)[:3, :3].T
    return np.concatenate([d_pose[:3, 3], [omega[2, 1], omega[0, 2], omega[1, 0]]])


@pytest.mark.parametrize("seed", [0, 1])
def test_tip_jacobian_against_finite_differences(model2, seed):
    qs, _, _ = random_states(4, 10, seed, kappa_max=8.0)
    for q in qs:
        jac = model2.tip_jacobian(q)
        fd = np.column_stack([_fd_twist(model2, q, k) for k in range(4)])
        np.testing.assert_allclose(jac, fd, atol=1e-8)


def test_tip_jacobian_at_straight_pose_has_zero_phi_columns(model2):
    jac = model2.tip_jacobian(np.zeros(4))
    np.testing.assert_allclose(jac[:, [1, 3]], 0.0, atol=1e-16)
    assert np.linalg.matrix_rank(jac[:3, [0, 2]]) == 1  # both bend the tip along x


def test_jdot_qd_against_finite_differences(model2):
    qs, qds, _ = random_states(4, 5, 4, kappa_max=6.0)
    h = 1e-6
    for q, qd in zip(qs, qds):
        fd = (model2.tip_jacobian(q + h * qd) - model2.tip_jacobian(q - h * qd)) / (2 * h) @ qd
        np.testing.assert_allclose(model2.tip_jacobian_dot_qd(q, qd), fd, atol=1e-7)


def test_actuator_jacobians_invert_the_cable_map(model2):
    q = np.array([3.0, 0.4, 1.2, -2.0])
    cables = model2.cable_lengths(q)
    jac_ac = model2.actuator_jacobian(cables)
    h = 1e-7
    fd = np.empty((4, 6))
    for j in range(6):
        dl = np.zeros(6)
        dl[j] = h
        plus = model2.configuration_from_cables(cables + dl.reshape(2, 3))
        minus = model2.configuration_from_cables(cables - dl.reshape(2, 3))
        fd[:, j] = (plus - minus) / (2 * h)
    np.testing.assert_allclose(jac_ac, fd, rtol=1e-6, atol=1e-3)
    # J = J_CT J_AC maps cable rates to the tip twist.
    np.testing.assert_allclose(
        model2.actuator_tip_jacobian(cables), model2.tip_jacobian(q) @ jac_ac, rtol=1e-10
    )

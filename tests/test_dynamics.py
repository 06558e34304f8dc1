"""Dynamics of the CasADi model: structure (SPD, skew symmetry) and a conservation law."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from conftest import random_states

import msrm_sym as ms


@pytest.mark.parametrize("n", [1, 2, 3])
def test_mass_matrix_symmetric_positive_definite(n):
    model = ms.SymbolicModel(ms.RobotParams(n_modules=n))
    qs, _, _ = random_states(2 * n, 40, seed=n)
    qs[:5] = 0.0  # the straight pose, where phi is a coordinate singularity
    qs[5:10, 0::2] = 0.0
    for q in qs:
        mass = model.mass_matrix(q)
        np.testing.assert_array_equal(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0.0


def test_mass_matrix_at_straight_pose_by_hand(model2):
    """At q = 0 the tip masses move as points on a line: M is computable by hand.

    Tip of module 1 at s = l moves with d/dkappa_1 = l^2/2 along the bending direction;
    tip 2 with kappa_1 contributes (l^2/2 + l * l) and with kappa_2 l^2/2 (straight chain)."""
    l, m, jpsi, jphi = 0.15, 0.25, 4.5e-3, 9e-4
    a1, a2, b2 = l**2 / 2, l**2 / 2 + l**2, l**2 / 2
    expected = np.zeros((4, 4))
    expected[0, 0] = m * a1**2 + m * a2**2 + jpsi * l**2
    expected[0, 2] = expected[2, 0] = m * a2 * b2
    expected[2, 2] = m * b2**2 + jpsi * l**2
    expected[1, 1] = expected[3, 3] = jphi
    np.testing.assert_allclose(model2.mass_matrix(np.zeros(4)), expected, rtol=1e-14)


def test_potential_forces_at_straight_pose_vanish_and_springs_by_hand(model2):
    np.testing.assert_allclose(model2.potential_forces(np.zeros(4)), 0.0, atol=1e-16)
    # Pure twist of the straight robot: gravity does no work, only k_phi phi remains.
    np.testing.assert_allclose(
        model2.potential_forces([0.0, 0.4, 0.0, -0.7]), [0, 0.4, 0, -0.7], atol=1e-15
    )


@pytest.mark.parametrize("n", [1, 2])
def test_mdot_minus_two_c_is_skew_symmetric(n):
    model = ms.SymbolicModel(ms.RobotParams(n_modules=n))
    q, qd, p = ca.SX.sym("q", 2 * n), ca.SX.sym("qd", 2 * n), ca.DM(model.param_vector)
    mass = model.functions["mass_matrix"](q, p)
    mass_dot = ca.Function("mdot", [q, qd], [ca.jtimes(mass, q, qd)])
    qs, qds, _ = random_states(2 * n, 30, seed=10 + n)
    qs[:3] = 0.0
    for qv, qdv in zip(qs, qds):
        skew = np.asarray(mass_dot(qv, qdv)) - 2 * model.coriolis_matrix(qv, qdv)
        scale = np.abs(model.coriolis_matrix(qv, qdv)).max() + np.abs(skew).max()
        np.testing.assert_allclose(skew + skew.T, 0.0, atol=1e-12 * scale)


def test_bias_forces_equal_c_qd_plus_n(model2):
    qs, qds, _ = random_states(4, 20, seed=5)
    for q, qd in zip(qs, qds):
        expected = model2.coriolis_matrix(q, qd) @ qd + model2.potential_forces(q)
        np.testing.assert_allclose(model2.bias_forces(q, qd), expected, rtol=1e-11, atol=1e-15)


def test_forward_dynamics_inverts_the_equation_of_motion(model2):
    qs, qds, taus = random_states(4, 20, seed=6)
    for q, qd, tau in zip(qs, qds, taus):
        qdd = model2.forward_dynamics(q, qd, tau)
        residual = model2.mass_matrix(q) @ qdd + model2.bias_forces(q, qd) - tau
        np.testing.assert_allclose(residual, 0.0, atol=1e-13 * (1 + np.abs(tau).max()))


def test_kinetic_energy_is_half_qd_m_qd(model2):
    qs, qds, _ = random_states(4, 20, seed=8)
    for q, qd in zip(qs, qds):
        np.testing.assert_allclose(
            model2.kinetic_energy(q, qd), 0.5 * qd @ model2.mass_matrix(q) @ qd, rtol=1e-13
        )


def _passive_rk4(model, x0: np.ndarray, dt: float, steps: int) -> np.ndarray:
    """Fixed-step RK4 of the passive (tau = 0) robot, all steps in one CasADi call."""
    nq = model.n_dof
    x = ca.SX.sym("x", 2 * nq)
    fd = model.functions["forward_dynamics"]
    p = ca.DM(model.param_vector)

    def f(s):
        return ca.vertcat(s[nq:], fd(s[:nq], s[nq:], ca.DM.zeros(nq), p))

    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    step = ca.Function("step", [x], [x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)])
    return np.asarray(step.mapaccum(steps)(x0)).T


def test_passive_motion_conserves_energy_through_zero_curvature(model2):
    x0 = np.array([0.5, 0.3, -0.2, 1.1, 0.0, 0.0, 0.0, 0.0])
    traj = _passive_rk4(model2, x0, 1e-4, 20000)
    kappa1 = traj[:, 0]
    assert kappa1.min() < 0.0 < kappa1.max(), "the run must cross kappa = 0"
    q, qd = traj[:, :4], traj[:, 4:]
    energy = model2.kinetic_energy(q, qd) + model2.potential_energy(q)
    e0 = model2.potential_energy(x0[:4])
    assert np.all(np.isfinite(energy))
    np.testing.assert_allclose(energy, e0, rtol=1e-8)


def test_damping_dissipates_energy():
    model = ms.SymbolicModel(ms.RobotParams(damping_psi=0.01, damping_phi=0.01))
    x0 = np.array([0.5, 0.3, -0.2, 1.1, 0.0, 0.0, 0.0, 0.0])
    traj = _passive_rk4(model, x0, 1e-3, 2000)
    q, qd = traj[:, :4], traj[:, 4:]
    energy = model.kinetic_energy(q, qd) + model.potential_energy(q)
    assert np.all(np.diff(energy) <= 1e-12)
    e_rest = model.potential_energy(np.zeros(4))  # the straight pose is the minimum of U
    assert energy[-1] - e_rest < 0.5 * (energy[0] - e_rest)

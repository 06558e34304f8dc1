"""The parametrisation interface: the curvature-vector model (docs/design.md §5b) is a small
addition that the kinematics, dynamics and controllers take as they are."""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.control.step import control_functions
from msrm_sym.symbolic.model_functions import Structure


@pytest.fixture(scope="module")
def models():
    params = ms.RobotParams()
    return ms.SymbolicModel(params), ms.SymbolicModel(params, "curvature_vector")


def test_same_robot_in_both_coordinates(models):
    kappa_phi, vector = models
    rng = np.random.default_rng(5)
    for _ in range(20):
        k = rng.uniform(0.1, 8.0, 2)
        phi = rng.uniform(-np.pi, np.pi, 2)
        q = np.array([k[0], phi[0], k[1], phi[1]])
        v = np.array([k[0] * np.cos(phi[0]), k[0] * np.sin(phi[0]),
                      k[1] * np.cos(phi[1]), k[1] * np.sin(phi[1])])
        np.testing.assert_allclose(vector.tip_pose(v), kappa_phi.tip_pose(q), atol=1e-14)
        np.testing.assert_allclose(vector.cable_lengths(v), kappa_phi.cable_lengths(q),
                                   rtol=1e-14)
        np.testing.assert_allclose(vector.configuration_from_cables(vector.cable_lengths(v)),
                                   v, rtol=1e-11)


def test_tip_jacobian_is_regular_at_the_straight_pose(models):
    kappa_phi, vector = models
    lin_vector = vector.tip_jacobian(np.zeros(4))[:3]
    lin_kappa_phi = kappa_phi.tip_jacobian(np.zeros(4))[:3]
    assert np.linalg.matrix_rank(lin_vector) == 2  # bends in x and in y
    assert np.linalg.matrix_rank(lin_kappa_phi) == 1  # phi columns vanish
    mass = vector.mass_matrix(np.zeros(4))
    assert np.linalg.cond(mass) < 1e3 and np.linalg.eigvalsh(mass).min() > 0


def test_a_pure_y_force_is_felt_in_curvature_vector_coordinates(models):
    _, vector = models
    jac = vector.tip_jacobian(np.zeros(4))[:3]
    load = jac.T @ np.array([0.0, 3.5, 0.0])
    assert abs(load[1]) > 0.1  # kappa_y of module 1 feels it, unlike phi at kappa = 0


def test_controller_step_builds_for_the_second_parametrisation():
    specs = control_functions(Structure(2, "tip", "curvature_vector"))
    assert specs["step"].function.n_instructions() > 0


def test_compiled_curvature_vector_model_matches_the_interpreter(models):
    _, vector = models
    compiled = ms.load(parametrisation="curvature_vector")
    rng = np.random.default_rng(11)
    for q in rng.normal(0.0, 3.0, (10, 4)):
        np.testing.assert_allclose(compiled.mass_matrix(q), vector.mass_matrix(q), rtol=1e-14)
        np.testing.assert_allclose(compiled.forward_dynamics(q, q, q), vector.forward_dynamics(
            q, q, q), rtol=1e-12, atol=1e-12)

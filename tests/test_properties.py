"""Property-based checks (hypothesis) of the model over the whole configuration space."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import msrm_sym as ms

MODEL = ms.SymbolicModel()
curvature = st.one_of(st.just(0.0), st.floats(-20.0, 20.0), st.floats(-1e-6, 1e-6))
angle = st.floats(-np.pi, np.pi)
configuration = st.tuples(curvature, angle, curvature, angle).map(np.array)
velocity = st.tuples(*[st.floats(-5.0, 5.0)] * 4).map(np.array)


@settings(max_examples=60, deadline=None)
@given(q=configuration, qd=velocity)
def test_mass_matrix_spd_and_energy_consistent(q, qd):
    mass = MODEL.mass_matrix(q)
    assert np.linalg.eigvalsh(mass).min() > 0
    assert np.isclose(MODEL.kinetic_energy(q, qd), 0.5 * qd @ mass @ qd, rtol=1e-12,
                      atol=1e-300)


@settings(max_examples=60, deadline=None)
@given(q=configuration)
def test_rotation_is_orthonormal_and_tip_stays_within_reach(q):
    pose = MODEL.tip_pose(q)
    rot = pose[:3, :3]
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-13)
    assert np.isclose(np.linalg.det(rot), 1.0, atol=1e-13)
    assert np.linalg.norm(pose[:3, 3]) <= 2 * 0.15 + 1e-12  # arcs never exceed their length


@settings(max_examples=40, deadline=None)
@given(kappa=st.floats(0.01, 20.0), phi=st.floats(-np.pi + 1e-6, np.pi))
def test_cable_round_trip(kappa, phi):
    q = np.array([kappa, phi, kappa / 2, -phi])
    back = MODEL.configuration_from_cables(MODEL.cable_lengths(q))
    np.testing.assert_allclose(back[0::2], q[0::2], rtol=1e-11)
    wrapped = np.angle(np.exp(1j * (back[1::2] - q[1::2])))  # phi is defined modulo 2 pi
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-11)

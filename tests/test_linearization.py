"""Linearised dynamics (A, B) and output matrices against central finite
differences of forward_dynamics / tip position / cable lengths, in both charts, at random
states and at zero curvature, for the interpreted and the compiled model."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_states

import msrm_sym as ms

CHARTS = ("kappa_phi", "curvature_vector")


@pytest.fixture(scope="module", params=[(c, k) for c in CHARTS for k in ("interpreted",
                                                                            "compiled")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def model(request):
    chart, kind = request.param
    if kind == "interpreted":
        return ms.SymbolicModel(ms.RobotParams(), chart), chart
    return ms.load(parametrisation=chart), chart


def _states(chart: str):
    """Random states plus the straight pose and one straight module (kappa = 0)."""
    q, qd, tau = random_states(4, 6, seed=15, kappa_max=6.0)
    if chart == "curvature_vector":  # random_states draws (kappa, phi): map to (kx, ky)
        kappa, phi = q[:, 0::2].copy(), q[:, 1::2].copy()
        q[:, 0::2], q[:, 1::2] = kappa * np.cos(phi), kappa * np.sin(phi)
        q[0] = 0.0
        q[1, :2] = 0.0
    else:
        q[0, 0::2] = 0.0
        q[1, 0] = 0.0
    return q, qd, tau


def _central_jacobian(f, x: np.ndarray, h: np.ndarray) -> np.ndarray:
    """(df/dx) by central differences; f maps a stack (N, dim x) to (N, dim f)."""
    plus = x + np.diag(h)
    minus = x - np.diag(h)
    vals = f(np.vstack([plus, minus]))
    k = x.size
    return ((vals[:k] - vals[k:]) / (2.0 * h[:, None])).T


def _assert_close(got: np.ndarray, want: np.ndarray, what: str, rtol: float = 1e-6):
    err = np.abs(got - want).max()
    scale = np.abs(want).max()
    assert err <= rtol * scale, f"{what}: max error {err:.3e} against scale {scale:.3e}"


def test_linearize_matches_central_differences_of_forward_dynamics(model):
    """A, B = d(qd, qdd)/d(x, tau) within 1e-6 relative of central differences, kappa = 0
    included (the curvature-vector chart is regular there)."""
    model, chart = model
    qs, qds, taus = _states(chart)
    nq = 4
    for q, qd, tau in zip(qs, qds, taus):
        a, b = model.linearize(q, qd, tau)
        z = np.concatenate([q, qd, tau])

        def f(zs):
            return np.hstack([zs[:, nq:2 * nq],
                              model.forward_dynamics(zs[:, :nq], zs[:, nq:2 * nq],
                                                     zs[:, 2 * nq:])])

        h = 1e-5 * np.maximum(1.0, np.abs(z))
        h[2 * nq:] = 1e-4  # tau enters linearly: a larger step only lowers the round-off
        jac = _central_jacobian(f, z, h)
        # per block, so that the small dqdd/dqd block is not judged on dqdd/dq's scale
        _assert_close(a[nq:, :nq], jac[nq:, :nq], f"dqdd/dq at q={q}")
        _assert_close(a[nq:, nq:], jac[nq:, nq:2 * nq], f"dqdd/dqd at q={q}")
        _assert_close(b, jac[:, 2 * nq:], f"B at q={q}")
        # Structure known by hand: dq/dt = qd, and dqdd/dtau = M^-1.
        np.testing.assert_array_equal(a[:nq, :nq], 0.0)
        np.testing.assert_array_equal(a[:nq, nq:], np.eye(nq))
        np.testing.assert_allclose(b[nq:], np.linalg.inv(model.mass_matrix(q)), rtol=1e-10,
                                   atol=1e-10 * np.abs(b).max())


def test_output_matrices_match_central_differences(model):
    """C_tip = d p_tip/dx and C_cables = d l/dx (row-major cables), zero in the qd columns."""
    model, chart = model
    qs, _, _ = _states(chart)
    for q in qs:
        c_tip, c_cab = model.output_matrices(q)
        h = 1e-5 * np.maximum(1.0, np.abs(q))
        tip = _central_jacobian(lambda zs: model.tip_pose(zs)[:, :3, 3], q, h)
        cab = _central_jacobian(lambda zs: model.cable_lengths(zs).reshape(len(zs), -1), q, h)
        _assert_close(c_tip[:, :4], tip, "C_tip")
        _assert_close(c_cab[:, :4], cab, "C_cables")
        np.testing.assert_array_equal(c_tip[:, 4:], 0.0)
        np.testing.assert_array_equal(c_cab[:, 4:], 0.0)


def test_kappa_phi_chart_loses_the_phi_columns_at_the_straight_pose():
    """The documented singularity: in (kappa, phi) d p_tip/d phi = 0 at kappa = 0, while the
    curvature-vector chart sees both bending directions of each module (rank 2 per module
    in the lateral plane)."""
    kp = ms.SymbolicModel(ms.RobotParams(), "kappa_phi")
    cv = ms.SymbolicModel(ms.RobotParams(), "curvature_vector")
    c_kp, _ = kp.output_matrices(np.array([0.0, 0.4, 0.0, -1.1]))
    np.testing.assert_array_equal(c_kp[:, [1, 3]], 0.0)
    c_cv, _ = cv.output_matrices(np.zeros(4))
    # Straight: bending module 1 by kx moves the tip along x by l^2/2 + l * l (lever arm
    # of module 2), module 2 by l^2/2 (hand-derived from p = (kx l^2 / 2, ., l) + O(k^2)).
    l = ms.RobotParams().length
    np.testing.assert_allclose(c_cv[0, :4], [1.5 * l**2, 0, 0.5 * l**2, 0], atol=1e-15)
    np.testing.assert_allclose(c_cv[1, :4], [0, 1.5 * l**2, 0, 0.5 * l**2], atol=1e-15)


def test_equilibrium_holds_the_pose():
    """ms.equilibrium: tau = N(q) (minus J^T F for a tip force) gives qdd = 0 at qd = 0."""
    model = ms.SymbolicModel()
    q = np.array([2.0, 0.5, -1.5, 2.0])
    tau = ms.equilibrium(q, model=model)
    np.testing.assert_allclose(model.forward_dynamics(q, np.zeros(4), tau), 0.0, atol=1e-9)
    force = np.array([0.3, -0.2, 0.5])
    tau_f = ms.equilibrium(q, model=model, tip_force=force)
    # with the load, M qdd = tau - N + J^T F: zero by construction of tau_f
    jac = model.tip_jacobian(q)[:3]
    np.testing.assert_allclose(tau_f + jac.T @ force, tau, atol=1e-12)
    with pytest.raises(ValueError, match="tip_force"):
        ms.equilibrium(q, model=model, tip_force=[1.0, 2.0])


def test_to_statespace_names_the_extra_when_python_control_is_missing(monkeypatch):
    """A missing optional extra is a one-line ImportError that says how to install it."""
    import sys

    monkeypatch.setitem(sys.modules, "control", None)  # makes `import control` fail
    with pytest.raises(ImportError, match=r"pip install msrm_sym\[control\]"):
        ms.to_statespace(np.array([1.0, 0.2, 1.0, 0.2]), model=ms.SymbolicModel())


def test_to_statespace_rejects_an_unknown_output_group():
    pytest.importorskip("control")
    with pytest.raises(ValueError, match="outputs must be a non-empty sequence"):
        ms.to_statespace(np.array([1.0, 0.2, 1.0, 0.2]), model=ms.SymbolicModel(),
                         outputs=("q", "elbow"))


def test_to_statespace_output_groups_in_the_curvature_vector_chart():
    """Straight pose in the regular chart: names follow the chart, rows the output groups."""
    pytest.importorskip("control")
    model = ms.SymbolicModel(ms.RobotParams(), "curvature_vector")
    sys = ms.to_statespace(np.zeros(4), model=model, outputs=("qd", "cables"))
    assert sys.state_labels[:2] == ["kappa_x_1", "kappa_y_1"]
    assert sys.output_labels[:4] == ["kappa_x_1_dot", "kappa_y_1_dot", "kappa_x_2_dot",
                                     "kappa_y_2_dot"]
    assert sys.output_labels[4:7] == ["cable_1_1", "cable_1_2", "cable_1_3"]
    np.testing.assert_array_equal(sys.C[:4], np.hstack([np.zeros((4, 4)), np.eye(4)]))
    np.testing.assert_array_equal(sys.C[4:], model.output_matrices(np.zeros(4))[1])
    # the straight pose is an equilibrium with zero actuation in this chart (N(0) = 0)
    np.testing.assert_allclose(ms.equilibrium(np.zeros(4), model=model), 0.0, atol=1e-15)


def test_output_matrices_are_a_named_result_and_the_statespace_has_a_name():
    """output_matrices returned an unnamed tuple and to_statespace had no default name: the
    result is OutputMatrices(tip, cables), still unpacking as the pair, and the system is
    called "msrm"."""
    from msrm_sym.facade import OutputMatrices

    q = np.array([0.3, 0.1, 0.2, 0.4])
    m = ms.load()
    result = m.output_matrices(q)
    assert isinstance(result, OutputMatrices)
    c_tip, c_cables = result
    assert result.tip is c_tip and c_tip.shape == (3, 8) and result.cables.shape == (6, 8)
    pytest.importorskip("control")
    assert ms.to_statespace(q).name == "msrm"

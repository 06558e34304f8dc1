"""The LQR example (examples/lqr.py) closes the loop. The closed-loop eigenvalues
of the linearised system are those python-control reports, and the nonlinear 1 kHz run from
a small perturbation converges and follows the linear zero-order-hold prediction."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

control = pytest.importorskip("control", reason="python-control (extra 'control') missing")
scipy_linalg = pytest.importorskip("scipy.linalg")

import msrm_sym as ms  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "lqr.py"


@pytest.fixture(scope="module")
def lqr():
    spec = importlib.util.spec_from_file_location("lqr_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_statespace_has_named_signals_and_the_model_matrices(lqr):
    model = ms.load()
    gain, poles, sys, tau_eq = lqr.design(lqr.Q_EQ, model)
    a, b = model.linearize(lqr.Q_EQ, np.zeros(4), tau_eq)
    np.testing.assert_array_equal(sys.A, a)
    np.testing.assert_array_equal(sys.B, b)
    assert sys.state_labels[:2] == ["kappa_1", "phi_1"]
    assert sys.state_labels[4] == "kappa_1_dot"
    assert sys.input_labels == ["tau_kappa_1", "tau_phi_1", "tau_kappa_2", "tau_phi_2"]
    assert sys.output_labels[4:] == ["tip_x", "tip_y", "tip_z"]
    np.testing.assert_array_equal(sys.C[4:], model.output_matrices(lqr.Q_EQ)[0])
    # the pose is an equilibrium: qdd = 0 at rest under tau_eq
    np.testing.assert_allclose(model.forward_dynamics(lqr.Q_EQ, np.zeros(4), tau_eq), 0.0,
                               atol=1e-9)


def test_closed_loop_eigenvalues_match_python_control(lqr):
    gain, poles, sys, _ = lqr.design()
    ours = np.linalg.eigvals(sys.A - sys.B @ gain)
    np.testing.assert_allclose(np.sort_complex(ours), np.sort_complex(poles), rtol=1e-8)
    assert poles.real.max() < 0
    # and the open loop (no damping) is only marginally stable: the LQR is doing the work
    assert np.abs(np.linalg.eigvals(sys.A).real).max() < 1e-9


def test_nonlinear_run_converges_like_the_linear_prediction(lqr):
    """0.5 s at 1 kHz from a 5e-3 perturbation: the deviation decays by > 20x and stays
    within 0.5 % (of the initial deviation) of the linear ZOH closed loop x+ = (Ad - Bd K) x,
    the difference being the O(|dx|^2) nonlinearity."""
    dq0 = np.array([5e-3, -2e-3, 4e-3, 3e-3])
    result, gain, _, sys = lqr.run(dq0, duration=0.5)
    x_eq = np.concatenate([lqr.Q_EQ, np.zeros(4)])
    dx = np.hstack([result.q, result.qd]) - x_eq
    dt = result.scenario.run.period
    nx, nu = sys.A.shape[0], sys.B.shape[1]
    block = np.zeros((nx + nu, nx + nu))
    block[:nx, :nx], block[:nx, nx:] = sys.A * dt, sys.B * dt
    phi = scipy_linalg.expm(block)
    closed = phi[:nx, :nx] - phi[:nx, nx:] @ gain
    pred = np.empty_like(dx)
    pred[0] = dx[0]
    for k in range(1, len(pred)):
        pred[k] = closed @ pred[k - 1]
    q_dev = np.abs(dx[:, :4]).max(axis=1)
    assert q_dev[-1] < q_dev[0] / 20
    assert np.abs(dx[:, :4] - pred[:, :4]).max() <= 5e-3 * q_dev[0]


def test_readme_lqr_snippet_runs():
    """The README's "Linearisation and LQR" block runs as printed and converges."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme.split("## Linearisation and LQR", 1)[1]
    code = section.split("```python", 1)[1].split("```", 1)[0]
    env: dict = {}
    exec(compile(code, "README.md", "exec"), env)  # noqa: S102 - our own documentation
    assert np.abs(env["run"].q[-1] - env["q_eq"]).max() < 1e-3
    assert env["poles"].real.max() < 0

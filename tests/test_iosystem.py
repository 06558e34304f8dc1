"""``ms.to_iosystem``: the nonlinear plant as a python-control ``nlsys``.

Checked against what python-control computes from it: ``find_eqpt`` must find the actuation
``ms.equilibrium`` gives (the potential forces N(q), another generated function than the
forward dynamics the system integrates) and the pose that actuation holds;
``input_output_response`` (DOP853, tolerances 1e-12) must follow ``ms.simulate``'s open-loop
run of the compiled plant (the simulation library's RK4 ``plant_period``, at a 0.1 ms step
whose error is far below 1e-8) from a bent pose under a constant torque to 1e-8, outputs
included; python-control's own linearisation of it must be ``to_statespace``'s.
"""

from __future__ import annotations

import sys
import warnings

import numpy as np
import pytest

control = pytest.importorskip("control", reason="python-control (extra 'control') missing")

import msrm_sym as ms  # noqa: E402

Q_EQ = np.array([3.0, 0.5, -2.0, 1.2])  # bent: phi is well defined in (kappa, phi)
X_EQ = np.concatenate([Q_EQ, np.zeros(4)])


@pytest.fixture(scope="module")
def model():
    return ms.load()


def test_signals_are_named_as_to_statespace_names_them(model):
    plant = ms.to_iosystem(model=model, outputs=("q", "tip"))
    linear = ms.to_statespace(Q_EQ, model=model, outputs=("q", "tip"))
    assert isinstance(plant, control.NonlinearIOSystem) and plant.isctime()
    assert plant.state_labels == linear.state_labels
    assert plant.input_labels == linear.input_labels == [
        "tau_kappa_1", "tau_phi_1", "tau_kappa_2", "tau_phi_2"]
    assert plant.output_labels == linear.output_labels
    assert plant.output_labels[4:] == ["tip_x", "tip_y", "tip_z"]
    assert plant.name == "msrm"


def test_find_eqpt_gives_the_equilibrium_actuation_and_pose(model):
    """The input that holds q = Q_EQ (outputs q fixed, inputs free) is N(Q_EQ); under that
    input, from a perturbed guess, the equilibrium state is (Q_EQ, 0)."""
    plant = ms.to_iosystem(model=model)
    guess = np.concatenate([Q_EQ + 0.1, np.zeros(4)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a constraint count python-control warns about
        x_eq, u_eq = control.find_eqpt(plant, guess, np.zeros(4), y0=Q_EQ, input_indices=[])
    np.testing.assert_allclose(u_eq, model.potential_forces(Q_EQ), rtol=0, atol=1e-10)
    np.testing.assert_allclose(x_eq, X_EQ, rtol=0, atol=1e-12)
    x_held, _ = control.find_eqpt(plant, X_EQ + 0.05, ms.equilibrium(Q_EQ, model=model))
    np.testing.assert_allclose(x_held, X_EQ, rtol=0, atol=1e-10)


def test_a_tip_force_enters_as_equilibrium_counts_it(model):
    force = np.array([0.5, -0.3, 1.0])
    plant = ms.to_iosystem(model=model, tip_force=force)
    guess = np.concatenate([Q_EQ + 0.1, np.zeros(4)])
    _, u_eq = control.find_eqpt(plant, guess, np.zeros(4), y0=Q_EQ, input_indices=[])
    expected = ms.equilibrium(Q_EQ, model=model, tip_force=force)
    assert np.abs(expected - model.potential_forces(Q_EQ)).max() > 1e-3  # the load matters
    np.testing.assert_allclose(u_eq, expected, rtol=0, atol=1e-10)


def test_input_output_response_follows_the_simulated_open_loop_plant(model):
    """A constant torque off the equilibrium moves the robot by ~0.08 1/m in 0.2 s; the
    response of the nlsys and ms.simulate's compiled plant agree to 1e-8 all along."""
    tau = ms.equilibrium(Q_EQ, model=model) + np.array([2e-3, -1e-3, 1e-3, 5e-4])
    period, duration = 1e-4, 0.2
    log = ms.defaults("log")

    def constant_torque(t, q, qd, state, q0, params, gains, options, profile, tau_meas):
        return tau, state, log

    run = ms.simulate("paper", engine="python", controller_step=constant_torque, pu=0.0,
                      forces=[], duration=duration, period=period, initial_q=tuple(Q_EQ),
                      initial_qd=(0.0,) * 4, set_point=tuple(Q_EQ))
    ticks = run.q.shape[0]
    times = period * np.arange(ticks + 1)
    plant = ms.to_iosystem(model=model, outputs=("q", "tip"))
    response = control.input_output_response(
        plant, times, np.tile(tau, (times.size, 1)).T, X_EQ, return_states=True,
        solve_ivp_method="DOP853", solve_ivp_kwargs={"rtol": 1e-12, "atol": 1e-12})
    states, outputs = response.states.T, response.outputs.T
    assert np.abs(states[-1, :4] - Q_EQ).max() > 0.05  # it moved
    np.testing.assert_allclose(states[:ticks, :4], run.q, rtol=0, atol=1e-8)
    np.testing.assert_allclose(states[:ticks, 4:], run.qd, rtol=0, atol=1e-8)
    np.testing.assert_allclose(states[-1], run.final_state, rtol=0, atol=1e-8)
    np.testing.assert_allclose(outputs[:ticks, :4], run.q, rtol=0, atol=1e-8)
    tips = model.tip_pose(run.q)[:, :3, 3]
    np.testing.assert_allclose(outputs[:ticks, 4:], tips, rtol=0, atol=1e-8)


def test_python_control_linearisation_of_it_is_to_statespace(model):
    plant = ms.to_iosystem(model=model, outputs=("q", "tip", "cables"))
    tau_eq = ms.equilibrium(Q_EQ, model=model)
    numeric = control.linearize(plant, X_EQ, tau_eq)
    exact = ms.to_statespace(Q_EQ, tau=tau_eq, model=model, outputs=("q", "tip", "cables"))
    for got, want in ((numeric.A, exact.A), (numeric.B, exact.B), (numeric.C, exact.C)):
        np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-4 * np.abs(want).max())


def test_the_symbolic_model_and_the_velocity_outputs(model):
    symbolic = ms.SymbolicModel(ms.RobotParams())
    x = np.concatenate([Q_EQ, [0.1, -0.2, 0.3, 0.05]])
    tau = np.array([0.01, 0.02, -0.01, 0.0])
    compiled = ms.to_iosystem(model=model, outputs=("qd", "cables"))
    interpreted = ms.to_iosystem(model=symbolic, outputs=("qd", "cables"))
    np.testing.assert_allclose(compiled.dynamics(0.0, x, tau),
                               interpreted.dynamics(0.0, x, tau), rtol=1e-10, atol=1e-12)
    out = compiled.output(0.0, x, tau)
    np.testing.assert_array_equal(out[:4], x[4:])
    np.testing.assert_allclose(out[4:], model.cable_lengths(Q_EQ).ravel(), rtol=1e-14)
    assert compiled.output_labels[4:7] == ["cable_1_1", "cable_1_2", "cable_1_3"]


@pytest.mark.parametrize("kwargs, match", [
    ({"outputs": ("q", "speed")}, "outputs must be a non-empty sequence"),
    ({"outputs": ()}, "outputs must be a non-empty sequence"),
    ({"outputs": "q"}, "outputs must be a non-empty sequence"),
    ({"tip_force": [1.0, 2.0]}, r"tip_force must be a finite \(3,\) force"),
    ({"tip_force": [1.0, np.nan, 0.0]}, r"tip_force must be a finite \(3,\) force"),
])
def test_bad_arguments_are_refused_by_name(model, kwargs, match):
    with pytest.raises(ValueError, match=match):
        ms.to_iosystem(model=model, **kwargs)


def test_without_python_control_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "control", None)  # import control raises ImportError
    with pytest.raises(ImportError, match=r"to_iosystem needs python-control: pip install "
                                          r"msrm_sym\[control\]"):
        ms.to_iosystem()

"""``ms.closed_loop_iosystem``: a scenario's closed loop as a discrete-time python-control
``nlsys``.

Checked against ``ms.simulate`` of the same scenario: ``control.input_output_response`` from
``ms.closed_loop_initial_state`` must follow the simulated run to 1e-8 at every tick (the
system evaluates the compiled closed-loop tick, the zero-order hold and RK4 of the
simulator, so the comparison is of the wiring: time, inputs, force pulses, set point,
state layout); the input force must add to the scenario's own pulses and the set-point input
replace its set point. Independently of the simulator, the loop under a constant tip force
must settle where the impedance law puts it: K (q - q0) = J_lin(q)^T F.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.optimize

control = pytest.importorskip("control", reason="python-control (extra 'control') missing")

import msrm_sym as ms  # noqa: E402

DURATION = 0.3
PULSE = {"start": 0.05, "end": 0.12, "force": [2.0, 0.0, -1.0]}


def _response(system, ticks: int, u, x0):
    times = 1e-3 * np.arange(ticks + 1)
    inputs = np.tile(np.asarray(u, dtype=float), (times.size, 1)).T
    return control.input_output_response(system, times, inputs, x0, return_states=True)


def test_a_held_tip_force_adds_to_the_scenarios_pulses_as_simulate_runs_them():
    """The scenario's pulse acts at its times; the constant input force is simulate's pulse
    over the whole run; on a 25 % plant (true plant != the controller's model)."""
    force = np.array([1.5, -0.5, 0.3])
    own = dict(pu=0.25, forces=[PULSE], duration=DURATION)
    system = ms.closed_loop_iosystem("paper", inputs=("tip_force",), outputs=("q", "tip"),
                                     **own)
    run = ms.simulate("paper", pu=0.25, duration=DURATION, forces=[
        PULSE, {"start": 0.0, "end": DURATION + 1.0, "force": list(force)}])
    ticks = run.q.shape[0]
    response = _response(system, ticks, force, ms.closed_loop_initial_state("paper", **own))
    states, outputs = response.states.T, response.outputs.T
    assert np.abs(run.q[-1] - run.q[0]).max() > 0.02  # it moved
    np.testing.assert_allclose(states[:ticks, :4], run.q, rtol=0, atol=1e-8)
    np.testing.assert_allclose(states[:ticks, 4:8], run.qd, rtol=0, atol=1e-8)
    np.testing.assert_allclose(states[-1, :8], run.final_state, rtol=0, atol=1e-8)
    np.testing.assert_allclose(outputs[:ticks, :4], run.q, rtol=0, atol=1e-8)
    tips = ms.load().tip_pose(run.q)[:, :3, 3]
    np.testing.assert_allclose(outputs[:ticks, 4:], tips, rtol=0, atol=1e-8)
    without = ms.simulate("paper", pu=0.25, duration=DURATION, forces=[PULSE])
    assert np.abs(without.q - run.q).max() > 1e-3  # the input force mattered


def test_the_set_point_input_replaces_the_scenarios_set_point():
    """Both input groups, set point second; PD on the nominal plant; the scenario's
    controller state starts from the set point it is given."""
    set_point = (0.5, 0.2, -0.3, 0.4)
    system = ms.closed_loop_iosystem("paper", inputs=("tip_force", "set_point"),
                                     controller="pd", duration=DURATION)
    assert system.input_labels == ["tip_force_x", "tip_force_y", "tip_force_z", "kappa_1_ref",
                                   "phi_1_ref", "kappa_2_ref", "phi_2_ref"]
    run = ms.simulate("paper", controller="pd", duration=DURATION, set_point=set_point)
    x0 = ms.closed_loop_initial_state("paper", controller="pd", set_point=set_point)
    response = _response(system, run.q.shape[0], [0.0, 0.0, 0.0, *set_point], x0)
    assert np.abs(run.q[-1] - run.q[0]).max() > 0.1
    np.testing.assert_allclose(response.outputs.T[: run.q.shape[0]], run.q, rtol=0, atol=1e-8)


def _stiffening(t):
    """A profile outside the parametric family: (M, C, K) of time."""
    return 15.0, 20.0, 60.0 + 30.0 * np.sin(20.0 * t)


def test_a_profile_outside_the_family_is_refrozen_every_tick():
    """A callable profile runs in simulate's python engine only, which samples it every tick;
    so does the system (its value frozen at t = 0 would be 1e-6 off by 1 s)."""
    own = dict(profile=_stiffening, duration=1.0, set_point=(0.5, 0.2, -0.3, 0.4))
    run = ms.simulate("paper", engine="python", **own)
    frozen = ms.simulate("paper", engine="python", **{**own, "profile": lambda t: _stiffening(0)})
    assert np.abs(frozen.q - run.q).max() > 1e-6
    system = ms.closed_loop_iosystem("paper", **own)
    response = _response(system, run.q.shape[0], [0.0, 0.0, 0.0],
                         ms.closed_loop_initial_state("paper", **own))
    np.testing.assert_allclose(response.outputs.T[:-1], run.q, rtol=0, atol=1e-8)


def test_under_a_constant_force_it_settles_at_the_impedance_equilibrium():
    """ABSM with Table 2's invariable profile (K = 30) on the nominal plant, held at a bent
    set point, pushed by a constant tip force: after 8 s it rests where K (q - q0) equals the
    load J_lin(q)^T F, solved here with scipy from the compiled model's Jacobian."""
    force, q0 = np.array([1.0, -0.5, 0.3]), np.array([3.0, 0.5, -2.0, 1.2])
    own = dict(profile="table2-invariable", pu=0.0, forces=[], set_point=tuple(q0),
               initial_q=tuple(q0))
    system = ms.closed_loop_iosystem("paper", **own)
    response = _response(system, 8000, force, ms.closed_loop_initial_state("paper", **own))
    model = ms.load()
    rest = scipy.optimize.fsolve(lambda q: 30.0 * (q - q0) - model.tip_jacobian(q)[:3].T @ force,
                                 q0, xtol=1e-13)
    assert np.abs(rest - q0).max() > 2e-3  # the load moves it
    np.testing.assert_allclose(response.outputs[:, -1], rest, rtol=0, atol=1e-4)


def test_its_signals_and_sampling_time():
    system = ms.closed_loop_iosystem("paper", outputs=("q", "qd", "cables"), period=2e-3)
    assert system.isdtime() and system.dt == 2e-3 and system.name == "msrm_closed_loop"
    assert system.nstates == 8 + ms.vector("state").size == 28
    assert system.state_labels[:8] == ms.to_iosystem().state_labels
    assert system.state_labels[8:12] == ["I_kappa_1", "I_phi_1", "I_kappa_2", "I_phi_2"]
    assert system.state_labels[-1] == "qd_r_phi_2"
    assert system.input_labels == ["tip_force_x", "tip_force_y", "tip_force_z"]
    assert len(system.output_labels) == 4 + 4 + 6 and system.output_labels[-1] == "cable_2_3"


@pytest.mark.parametrize("kwargs, match", [
    ({"inputs": ("speed",)}, "inputs must be a non-empty sequence"),
    ({"inputs": "tip_force"}, "inputs must be a non-empty sequence"),
    ({"inputs": ("set_point", "set_point")}, "inputs must be a non-empty sequence"),
    ({"outputs": ()}, "outputs must be a non-empty sequence"),
    ({"forces": [{"start": k, "end": k + 0.5, "force": [1.0, 0, 0]} for k in range(8)]},
     "fill the force vector"),
    ({"not_a_key": 1}, "not_a_key"),
])
def test_bad_arguments_are_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ms.closed_loop_iosystem("paper", **kwargs)


def test_without_python_control_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "control", None)  # import control raises ImportError
    with pytest.raises(ImportError, match=r"closed_loop_iosystem needs python-control: pip "
                                          r"install msrm_sym\[control\]"):
        ms.closed_loop_iosystem()

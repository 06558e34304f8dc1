"""The closed loop of a scenario as a discrete-time python-control ``nlsys``.

``closed_loop_iosystem(scenario)`` is the loop ``simulate`` runs: the controller step under
zero-order hold and the plant's RK4 over each controller period, one evaluation of the
compiled closed-loop tick (the simulation library's ``tick``, of which the fused engine's
chunks are the mapaccum) per sample. Its state is the plant state (q, qd) followed by the
controller state, its inputs the tip force and/or the set point, its outputs q (and the other
groups of ``to_iosystem``). ``closed_loop_initial_state(scenario)`` is the state ``simulate``
starts from, so ``control.input_output_response`` from it with the scenario's own inputs
gives ``simulate``'s run. python-control is an optional extra:
``pip install msrm_sym[control]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..control.closed_loop import FORCE_VECTOR_SIZE, PULSE_WIDTH
from ..layout import state as state_layout
from ..runtime.loader import load
from ..simulation.library import simulation_library
from ..simulation.run_inputs import controller_vectors, plant_parameters, run_inputs
from ..simulation.scenario import Scenario, load_scenario
from ..symbolic.model_functions import Structure
from .linear import OUTPUT_GROUPS, signal_names

__all__ = ["INPUT_GROUPS", "closed_loop_initial_state", "closed_loop_iosystem"]

#: Input groups of ``closed_loop_iosystem``: the tip force [N] (3) and the set point q0 (2n).
INPUT_GROUPS: tuple[str, ...] = ("tip_force", "set_point")


def _control():
    try:  # python-control is an optional extra
        import control
    except ImportError:
        raise ImportError("closed_loop_iosystem needs python-control: pip install "
                          "msrm_sym[control]") from None
    return control


def _groups(what: str, given, valid: tuple[str, ...]) -> list[str]:
    if (isinstance(given, str) or not given or any(g not in valid for g in given)
            or len(set(given)) != len(given)):
        raise ValueError(f"{what} must be a non-empty sequence of distinct groups from "
                         f"{list(valid)}, got {given!r}")
    return list(given)


def _run_of(scenario, overrides) -> tuple:
    """The scenario, its nominal robot, compiled model, true plant and run inputs."""
    sc = load_scenario(scenario, **overrides)
    nominal = sc.robot
    model = load(nominal, parametrisation=sc.model.parametrisation)
    p_true = plant_parameters(sc, nominal)
    vectors = controller_vectors(sc)
    x0, st0, inputs = run_inputs(sc, nominal, model, p_true, vectors=vectors)
    return sc, model, p_true, x0, st0, inputs


def closed_loop_initial_state(scenario: str | Scenario = "paper", **overrides) -> np.ndarray:
    """The state ``simulate`` starts the closed loop of ``scenario`` from.

    Parameters
    ----------
    scenario : str, Path or Scenario
        ``"paper"``, a TOML path or a Scenario.
    **overrides : dict
        Scenario keys, as in ``simulate`` (``set_point=...``, ``pu=0.25``).

    Returns
    -------
    numpy.ndarray
        (4n + controller state size,): q, qd (``initial_q``, ``initial_qd``) [1/m | rad and
        per s], then the controller's initial state for them and the scenario's set point
        (the compiled ``initial_state``), in ``closed_loop_iosystem``'s state order.
    """
    _, _, _, x0, st0, _ = _run_of(scenario, overrides)
    return np.concatenate([x0, st0])


def closed_loop_iosystem(scenario: str | Scenario = "paper", *,
                         inputs: Sequence[str] = ("tip_force",), outputs: Sequence[str] = ("q",),
                         name: str = "msrm_closed_loop", **overrides) -> Any:
    """The closed loop of ``scenario`` as a discrete-time python-control ``nlsys``.

    Sampling time dt = the scenario's controller period. Update: one closed-loop tick at
    t = k dt (the compiled ``tick`` that ``simulate`` runs): the controller step on the
    state and the measured load, then the plant's RK4 over [t, t + dt] with the step's
    command held. The scenario's own tip-force pulses act as in ``simulate`` (at the RK4
    stage times); the ``tip_force`` input adds a force held over each period (at every
    stage of it). The ``set_point`` input replaces the scenario's set point q0 (a scenario
    trajectory moves around it). The plant is the scenario's true plant (its uncertainty);
    the controller is its compiled law on the nominal model; a profile outside the
    parametric family is refrozen every tick, as the python engine does.

    Parameters
    ----------
    scenario : str, Path or Scenario
        ``"paper"``, a TOML path or a Scenario.
    inputs : sequence of str
        Input groups in order, from ``INPUT_GROUPS``: ``"tip_force"`` (``tip_force_x``,
        ``_y``, ``_z`` [N], world frame) and ``"set_point"`` (2n, ``kappa_1_ref``, ...).
    outputs : sequence of str
        Output groups in order, from ``OUTPUT_GROUPS`` of ``to_iosystem``: ``"q"``,
        ``"qd"``, ``"tip"`` (the last module's tip position [m]), ``"cables"`` [m], at the
        sample (the state before the tick).
    name : str
        System name for python-control.
    **overrides : dict
        Scenario keys, as in ``simulate`` (``pu=0.25``, ``controller="pd"``); ``duration``
        is not used (the response's time vector decides).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete time (``dt`` the period [s]); states ``kappa_1``, ..., ``phi_2_dot``, then
        the controller state's entries (``msrm_sym.layout.state``: ``I_kappa_1``, ...,
        ``qd_r_phi_2``); start it from :func:`closed_loop_initial_state`.

    Raises
    ------
    ImportError
        Without python-control (``pip install msrm_sym[control]``).
    ValueError
        An unknown input or output group, a bad scenario key, or a ``tip_force`` input for a
        scenario whose pulses fill every slot of the force vector.
    """
    control = _control()
    groups_in = _groups("inputs", inputs, INPUT_GROUPS)
    groups_out = _groups("outputs", outputs, OUTPUT_GROUPS)
    sc, model, p_true, _, _, run = _run_of(scenario, overrides)
    n = sc.n_modules
    nq, nx = 2 * n, 4 * n
    slot = len(sc.forces)  # the force vector's first free pulse carries the input force
    if "tip_force" in groups_in and PULSE_WIDTH * (slot + 1) > FORCE_VECTOR_SIZE:
        raise ValueError(f"inputs: the scenario's {slot} force pulses fill the force vector; "
                         "a tip_force input needs a free pulse")
    lib = simulation_library(Structure.of(sc.robot, sc.model.parametrisation), sc.run.rk4_substeps,
                             sc.impedance.form, sc.run.actuation)
    tick = lib.handle("tick")
    for port in tick.spec.inputs[1:]:
        tick.set(port.name, run[port.name])
    z, z_next, forces, q0 = tick["z"], tick["z_next"], tick["forces"], tick["q0"]
    profile_at = run.get("profile_at")
    period = sc.run.period
    pulse = slice(PULSE_WIDTH * slot, PULSE_WIDTH * (slot + 1))

    def update(t, x, u, _params):
        k = round(t / period)
        u = np.asarray(u, dtype=float)
        used = 0
        for group in groups_in:
            if group == "tip_force":  # active on [t - dt, t + 2 dt): every stage of the tick
                forces[pulse] = [(k - 1) * period, (k + 2) * period, *u[used : used + 3]]
                used += 3
            else:
                q0[:] = u[used : used + nq]
                used += nq
        if profile_at is not None:
            tick.set("profile", profile_at(k * period))
        z[0] = k
        z[1:] = x
        tick()
        return np.array(z_next[1:])

    def output(t, x, u, _params):
        q = x[:nq]
        rows = {"q": lambda: q, "qd": lambda: x[nq:nx],
                "tip": lambda: model.tip_pose(q, params=p_true)[:3, 3],
                "cables": lambda: np.ravel(model.cable_lengths(q, params=p_true))}
        return np.concatenate([rows[g]() for g in groups_out])

    names = signal_names(model)
    plant_states = names["q"] + names["qd"]
    controller_states = []  # an entry of 2n values is named per coordinate, else by index
    for entry, size in _state_entries(n):
        controller_states += ([f"{entry}_{q}" for q in names["q"]] if size == nq
                              else [f"{entry}_{i + 1}" for i in range(size)])
    input_names = {"tip_force": ["tip_force_x", "tip_force_y", "tip_force_z"],
                   "set_point": [f"{q}_ref" for q in names["q"]]}
    return control.nlsys(update, output, dt=period,
                         states=plant_states + controller_states,
                         inputs=[s for g in groups_in for s in input_names[g]],
                         outputs=[s for g in groups_out for s in names[g]], name=name)


def _state_entries(n_modules: int) -> list[tuple[str, int]]:
    """(name, size) of each entry of the controller state, in order."""
    lay = state_layout(n_modules)
    return [(entry, lay.slice(entry).stop - lay.slice(entry).start) for entry in lay.names]

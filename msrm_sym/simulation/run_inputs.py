"""The inputs of one closed-loop run: true plant, gains, controller vectors, initial state.

What every engine is given (engines/): the plant's parameter vector under the scenario's
uncertainty, the controller's gains, options and profile vectors, the force pulses and the
set-point trajectory as the generated functions' run-time vectors, and the initial plant and
controller states.
"""

from __future__ import annotations

import numpy as np

from ..control.closed_loop import FORCE_VECTOR_SIZE, PULSE_WIDTH
from ..control.gains import Gains, control_vectors
from ..params import DYNAMIC_PARAMETERS, MODULE_PARAM_NAMES, RobotParams, dynamic_indices
from .profile_sampling import user_profile_sampler
from .scenario import Scenario

__all__ = ["UNCERTAIN_PARAMETERS", "controller_vectors", "force_vector", "plant_parameters",
           "resolve_gains", "run_inputs", "validate_plant_params"]


#: The parameters the uncertainty scales: the dynamic ones. The geometry (tendon radius,
#: module length) is what the kinematics, the sensors and the task are defined by; scaling it
#: too would make M ~ m l^4 grow by (1 + PU)^5, not (1 + PU), which is not the paper's
#: "x % parametric uncertainty" (docs/design.md §5: uniform scaling makes the plant a scaled copy).
UNCERTAIN_PARAMETERS: tuple[str, ...] = DYNAMIC_PARAMETERS


def plant_parameters(scenario: Scenario, nominal: RobotParams) -> np.ndarray:
    """True plant parameter vector under the scenario's uncertainty.

    The dynamic parameters (``UNCERTAIN_PARAMETERS``) of every module scaled by (1 + PU)
    (``mode = "uniform"``: M, C, N all scale by 1 + PU), or by independent factors in
    [1 - PU, 1 + PU] each (``mode = "random"``, from ``seed``).

    Parameters
    ----------
    scenario : Scenario
        Its ``uncertainty_mode``, ``pu`` and ``seed``.
    nominal : RobotParams
        The nominal model, the parameters that are scaled.

    Returns
    -------
    numpy.ndarray
        (RobotParams.vector_size(n),), SI units, in ``RobotParams.to_vector`` order.
    """
    p = nominal.to_vector()
    idx = np.array(dynamic_indices(nominal.n_modules))
    if scenario.uncertainty.mode == "uniform":
        factors = np.full(idx.size, 1.0 + scenario.uncertainty.level)
    else:
        rng = np.random.default_rng(scenario.uncertainty.seed_sequence)
        level = scenario.uncertainty.level
        factors = rng.uniform(1.0 - level, 1.0 + level, idx.size)
    p[idx] *= factors
    return p


def force_vector(scenario: Scenario) -> np.ndarray:
    """Pulses as the plant's run-time vector [start, end, Fx, Fy, Fz] x MAX_PULSES.

    Parameters
    ----------
    scenario : Scenario
        Its ``forces`` (start, end [s], force [N] in the world frame).

    Returns
    -------
    numpy.ndarray
        (FORCE_VECTOR_SIZE,), zero past the scenario's pulses.
    """
    out = np.zeros(FORCE_VECTOR_SIZE)
    for k, pulse in enumerate(scenario.forces):
        out[PULSE_WIDTH * k : PULSE_WIDTH * (k + 1)] = [pulse.start, pulse.end, *pulse.force]
    return out


def resolve_gains(scenario: Scenario, gains: Gains | None = None) -> Gains:
    """The gains of a run of ``scenario``.

    One rule: the observer gain K_I is a scenario key (``[controller] K_I`` or the ``K_I=``
    keyword of ``simulate``), and ``gains`` gives every other gain. A ``gains`` whose K_I
    differs from the scenario's is refused, so that neither value is silently dropped
    (``Gains()`` carries K_I = 200, the shipped scenario's value).

    Parameters
    ----------
    scenario : Scenario
        The run, holding K_I [1/s].
    gains : Gains or None
        Table 1 gains and rho; None: the scenario's ``[controller.gains]`` (or the
        defaults) with its K_I.

    Returns
    -------
    Gains
    """
    if gains is None:
        return scenario.controller.gains
    if not isinstance(gains, Gains):
        raise ValueError(f"gains must be a msrm_sym.Gains, got {type(gains).__name__}")
    K_I = scenario.controller.K_I
    if gains.K_I != K_I:
        raise ValueError(
            f"gains.K_I = {gains.K_I:g} disagrees with the scenario's K_I = {K_I:g} "
            f"(Gains() carries K_I = {Gains().K_I:g} unless given): the observer gain is a "
            f"scenario key; pass gains=dataclasses.replace(gains, K_I={K_I:g}), or "
            f"K_I={gains.K_I:g} to simulate to override the scenario")
    return gains


def validate_plant_params(plant_params, nominal: RobotParams) -> np.ndarray:
    """The true plant parameter vector, checked.

    Exactly shape (RobotParams.vector_size(n),) (never broadcast from a scalar or a (1, N)
    array) and every entry in the range RobotParams accepts (finite; lengths, masses,
    stiffnesses, inertias > 0; damping and gravity >= 0).

    Parameters
    ----------
    plant_params : array_like
        The true plant parameter vector, per module ``MODULE_PARAM_NAMES`` then gravity
        (``RobotParams.vector_names``), SI units.
    nominal : RobotParams
        The nominal model (its n and mass location).

    Returns
    -------
    numpy.ndarray
        A float copy, (RobotParams.vector_size(n),).

    Raises
    ------
    ValueError
        For a non-numeric vector, another shape, or an entry out of its range.
    """
    n = nominal.n_modules
    size = RobotParams.vector_size(n)
    try:
        p = np.array(plant_params, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"plant_params must be a real vector of shape ({size},), got "
                         f"{type(plant_params).__name__}") from None
    if p.shape != (size,):
        raise ValueError(
            f"plant_params must have shape ({size},) for {n} module(s) (per module "
            f"{', '.join(MODULE_PARAM_NAMES)}; then gravity: RobotParams.vector_names), got "
            f"shape {p.shape}")
    width = len(MODULE_PARAM_NAMES)
    for i in range(n):
        block = dict(zip(MODULE_PARAM_NAMES, p[i * width : (i + 1) * width]))
        try:  # RobotParams is the one place that knows each parameter's range
            RobotParams(n_modules=1, mass_location=nominal.mass_location, gravity=p[-1],
                        **block)
        except ValueError as exc:
            raise ValueError(f"plant_params, module {i + 1} (entries {i * width}.."
                             f"{(i + 1) * width - 1}) or gravity (entry {size - 1}): "
                             f"{exc}") from None
    return p


def controller_vectors(scenario: Scenario, gains: Gains | None = None):
    """(gains, options, profile) vectors of the controller step for ``scenario``.

    The profile vector is ``scenario.profile_vector`` (the same one the impedance checker
    reads from the profile); for a profile outside the parametric family it is the frozen
    vector at t = 0 (the python engine refreezes it every tick, user_profile_sampler). With
    ``actuation = "tendons"`` the observer integrates the realised force
    (ControlOptions.realised_force).

    Parameters
    ----------
    scenario : Scenario
        The run.
    gains : Gains or None
        As in :func:`resolve_gains`.

    Returns
    -------
    tuple of numpy.ndarray
        ``gains`` (13,), ``options`` (7,) and ``profile`` (11,) vectors.

    Raises
    ------
    ValueError
        As :func:`resolve_gains`, or if K_I * period >= 2.
    """
    g = resolve_gains(scenario, gains)
    options = scenario.control_options
    prof_vec = scenario.impedance.profile_vector
    if prof_vec is None:
        prof_vec = user_profile_sampler(scenario)(0.0)
    return (*control_vectors(g, options), prof_vec)


def run_inputs(sc: Scenario, nominal: RobotParams, model, p_true: np.ndarray,
               gains: Gains | None = None, vectors: tuple | None = None
               ) -> tuple[np.ndarray, np.ndarray, dict]:
    """Initial plant state, initial controller state and constant inputs of one run.

    The constant inputs are the set point, nominal and true parameters, gains, options,
    profile, force pulses, actuator limits and trajectory (plus, for a profile outside the
    parametric family, ``profile_at``: the python engine's sampler).

    Parameters
    ----------
    sc : Scenario
        The run.
    nominal : RobotParams
        The controller's nominal model.
    model : CompiledModel
        The compiled model of ``nominal`` (its ``initial_state``).
    p_true : numpy.ndarray
        True plant parameter vector, (RobotParams.vector_size(n),).
    gains : Gains or None
        As in :func:`resolve_gains`.
    vectors : tuple or None
        ``controller_vectors(sc, gains)`` when the caller has them; None: computed here.

    Returns
    -------
    x0 : numpy.ndarray
        Initial plant state [q, qd], (4n,).
    st0 : numpy.ndarray
        Initial controller state.
    inputs : dict of str to numpy.ndarray
        ``q0``, ``params_nominal``, ``gains``, ``options``, ``profile``, ``params_true``,
        ``forces``, ``actuators``, ``trajectory`` (and ``profile_at``, a callable).
    """
    g_vec, o_vec, prof_vec = controller_vectors(sc, gains) if vectors is None else vectors
    q0 = np.asarray(sc.run.set_point, float)
    x0 = np.concatenate([sc.run.initial_q, sc.run.initial_qd]).astype(float)
    nq = 2 * sc.n_modules
    st0 = np.asarray(model.call("initial_state", x0[:nq], x0[nq:], q0), float)
    inputs = dict(q0=q0, params_nominal=nominal.to_vector(), gains=g_vec, options=o_vec,
                  profile=prof_vec, params_true=p_true, forces=force_vector(sc),
                  actuators=np.asarray(sc.actuators.vector, float),
                  trajectory=sc.trajectory_vector)
    if sc.impedance.profile_vector is None:  # python engine: the profile refrozen every tick
        inputs["profile_at"] = user_profile_sampler(sc)
    return x0, st0, inputs

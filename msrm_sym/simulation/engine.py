"""Closed-loop runs of a scenario: a thin Python loop or one fused compiled call per chunk.

``engine="python"`` calls, per controller tick, the compiled controller step (or any Python
callable with the same signature) and the compiled plant period; ``engine="fused"`` runs
``CHUNK_TICKS`` ticks per compiled call (CasADi mapaccum). Both evaluate the same generated
functions in the same order, so they agree to round-off.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from ..control.closed_loop import FORCE_VECTOR_SIZE, PULSE_WIDTH, record_layout
from ..control.gains import Gains, control_vectors
from ..layout import ENGINES
from ..params import DYNAMIC_PARAMETERS, MODULE_PARAM_NAMES, RobotParams, dynamic_indices
from ..runtime.loader import load
from ..symbolic.model_functions import Structure
from .chunks import chunk_handle
from .divergence import SimulationDiverged, check_final, check_records
from .library import CHUNK_TICKS, simulation_library
from .loop import run_python
from .profile_sampling import user_profile_sampler
from .result import SimulationResult
from .scenario import Scenario, load_scenario

__all__ = ["ENGINES", "SimulationDiverged", "controller_vectors", "fused_rollout",
           "plant_parameters", "resolve_gains", "run_inputs", "simulate",
           "validate_plant_params"]



#: The parameters the uncertainty scales: the dynamic ones. The geometry (tendon radius,
#: module length) is what the kinematics, the sensors and the task are defined by; scaling it
#: too would make M ~ m l^4 grow by (1 + PU)^5, not (1 + PU), which is not the paper's
#: "x % parametric uncertainty" (docs/design.md §5: uniform scaling makes the plant a scaled copy).
UNCERTAIN_PARAMETERS: tuple[str, ...] = DYNAMIC_PARAMETERS


def plant_parameters(scenario: Scenario, nominal: RobotParams) -> np.ndarray:
    """True plant parameter vector: the dynamic parameters (``UNCERTAIN_PARAMETERS``) of
    every module scaled by (1 + PU) (``mode = "uniform"``: M, C, N all scale by 1 + PU), or by
    independent factors in [1 - PU, 1 + PU] each (``mode = "random"``, from ``seed``)."""
    p = nominal.to_vector()
    idx = np.array(dynamic_indices(nominal.n_modules))
    if scenario.uncertainty_mode == "uniform":
        factors = np.full(idx.size, 1.0 + scenario.pu)
    else:
        rng = np.random.default_rng(scenario.seed)
        factors = rng.uniform(1.0 - scenario.pu, 1.0 + scenario.pu, idx.size)
    p[idx] *= factors
    return p


def force_vector(scenario: Scenario) -> np.ndarray:
    """Pulses as the plant's run-time vector [start, end, Fx, Fy, Fz] x MAX_PULSES."""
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
        return scenario.resolved_gains
    if not isinstance(gains, Gains):
        raise ValueError(f"gains must be a msrm_sym.Gains, got {type(gains).__name__}")
    if gains.K_I != scenario.K_I:
        raise ValueError(
            f"gains.K_I = {gains.K_I:g} disagrees with the scenario's K_I = {scenario.K_I:g} "
            f"(Gains() carries K_I = {Gains().K_I:g} unless given): the observer gain is a "
            f"scenario key; pass gains=dataclasses.replace(gains, K_I={scenario.K_I:g}), or "
            f"K_I={gains.K_I:g} to simulate to override the scenario")
    return gains


def validate_plant_params(plant_params, nominal: RobotParams) -> np.ndarray:
    """The true plant parameter vector, checked: exactly shape (RobotParams.vector_size(n),)
    (never broadcast from a scalar or a (1, N) array) and every entry in the range
    RobotParams accepts (finite; lengths, masses, stiffnesses, inertias > 0; damping and
    gravity >= 0). Returns a float copy."""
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
    """(gains, options, profile) vectors of the controller step for ``scenario``; ``gains``
    as in resolve_gains. The profile vector is ``scenario.profile_vector`` (the same one the
    impedance checker reads from the profile); for a profile outside the parametric family
    it is the frozen vector at t = 0 (the python engine refreezes it every tick,
    user_profile_sampler). With ``actuation = "tendons"`` the observer integrates the
    realised force (ControlOptions.realised_force)."""
    g = resolve_gains(scenario, gains)
    options = scenario.control_options
    prof_vec = scenario.profile_vector
    if prof_vec is None:
        prof_vec = user_profile_sampler(scenario)(0.0)
    return (*control_vectors(g, options), prof_vec)


StepFunction = Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]]


def check_takes_trajectory(step: StepFunction) -> None:
    """ValueError unless ``step`` takes the keyword ``trajectory`` (or ``**kwargs``): the
    only way a controller step of the python engine learns a scenario's set-point
    trajectory (the positional arguments carry the constant q0)."""
    try:
        parameters = inspect.signature(step).parameters.values()
    except (TypeError, ValueError):  # no signature to read: let the call decide
        return
    if not any(p.name == "trajectory" or p.kind is inspect.Parameter.VAR_KEYWORD
               for p in parameters):
        raise ValueError("controller_step: the scenario has a trajectory, so the step must "
                         "take the keyword trajectory= (its run-time vector, "
                         "msrm_sym.layout.trajectory); this one takes only the constant "
                         "set point q0")


def simulate(
    scenario: str | Scenario = "paper",
    *,
    controller: str | None = None,
    pu: float | None = None,
    engine: str = "fused",
    params: RobotParams | None = None,
    plant_params: np.ndarray | None = None,
    gains: Gains | None = None,
    controller_step: StepFunction | None = None,
    **overrides,
) -> SimulationResult:
    """Run one closed loop and return its time series and metrics.

    Precedence: keyword arguments override the scenario, through the one override path
    ``Scenario.replace`` (field names such as ``duration=2.0``, ``K_I=50``, ``pu=0.25``,
    ``profile=ParametricProfile(...)``, or dotted TOML keys as
    ``**{"impedance.profile.m0": 5}``), validated together as one Scenario. ``params``
    replaces the scenario's robot (``robot=``; its n must match initial_q). ``plant_params``
    and ``gains`` hold what a scenario does not; ``gains.K_I`` must agree with the
    scenario's K_I (resolve_gains), else ValueError.

    Parameters
    ----------
    scenario : str, Path or Scenario
        ``"paper"``, a TOML path or a Scenario.
    controller : {"absm", "sm", "pd"}, optional
        Overrides the scenario's controller.
    pu : float, optional
        Uncertainty level in [0, 1).
    engine : {"fused", "python"}
        One compiled call per chunk of ticks, or a Python loop over compiled calls.
    params : RobotParams, optional
        The nominal model the controller uses (default: the scenario's ``[robot]``).
    plant_params : array_like, optional
        The true plant parameter vector, shape exactly (RobotParams.vector_size(n),)
        (default: from the scenario's uncertainty); see validate_plant_params. Not part of
        the scenario: a re-run of ``result.scenario`` passes ``result.plant_params``.
    gains : Gains, optional
        Every gain but K_I, which the scenario holds (resolve_gains); becomes the result's
        ``scenario.gains``.
    controller_step : callable, optional
        Python engine only: (t, q, qd, state, q0, params, gains, options, profile,
        tau_meas) -> (tau, state_next, log, ...) (outputs past the third ignored),
        replacing the compiled step (whose actuator limits are the scenario's); with
        ``actuation = "tendons"`` the plant takes the log's ``tension`` and ``pressure``
        entries. With a scenario trajectory it is also given ``trajectory=`` (the
        step's run-time vector) and must take that keyword.
    **overrides : dict
        Any other scenario key (``duration=2.0``); an unknown key raises ValueError.

    Returns
    -------
    SimulationResult
        Time series sampled at the controller ticks, and the Eq. 48 metrics.

    Raises
    ------
    SimulationDiverged
        Instead of returning non-finite or runaway values (simulation/divergence.py): at
        any tick and after the last period.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> run = ms.simulate("paper", duration=0.5)
    >>> run.q.shape
    (500, 4)
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {list(ENGINES)}, got {engine!r}")
    if controller is not None:
        overrides["controller"] = controller
    if pu is not None:
        overrides["pu"] = pu
    if params is not None:
        if not isinstance(params, RobotParams):
            raise ValueError(f"params must be a msrm_sym.RobotParams, got "
                             f"{type(params).__name__}")
        overrides["robot"] = params
    sc = load_scenario(scenario, **overrides)
    if gains is not None:  # into the scenario, so that the saved run re-runs as it ran
        sc = sc.replace(gains=resolve_gains(sc, gains))
    nominal = sc.robot
    if controller_step is not None and engine != "python":
        raise ValueError("controller_step needs engine='python'")
    if controller_step is not None and sc.trajectory is not None:
        check_takes_trajectory(controller_step)
    if sc.profile_vector is None and engine != "python":
        raise ValueError("profile: a profile outside the parametric family (a UserProfile or "
                         "a callable) needs engine='python'; the compiled fused engine takes "
                         "only the family's run-time vector")
    structure = Structure.of(nominal, sc.parametrisation)
    p_true = (plant_parameters(sc, nominal) if plant_params is None
              else validate_plant_params(plant_params, nominal))
    vectors = controller_vectors(sc, gains)  # checked before anything is built
    model = load(nominal, parametrisation=sc.parametrisation)
    model.prefetch("initial_state")  # another structure compiles it beside the library
    lib = simulation_library(structure, sc.rk4_substeps, sc.impedance_form, sc.actuation)
    x0, st0, inputs = run_inputs(sc, nominal, model, p_true, gains, vectors)
    run = _run_fused if engine == "fused" else run_python
    records, final = run(lib, model, sc, x0, st0, inputs, controller_step)
    return SimulationResult.from_records(sc, engine, records, final, p_true,
                                         gains_vector=inputs["gains"],
                                         options_vector=inputs["options"],
                                         profile_vector=sc.profile_vector)


def run_inputs(sc: Scenario, nominal: RobotParams, model, p_true: np.ndarray,
               gains: Gains | None = None, vectors: tuple | None = None
               ) -> tuple[np.ndarray, np.ndarray, dict]:
    """Initial plant state x0 = [q, qd], initial controller state, and the constant inputs
    of one run (set point, nominal and true parameters, gains, options, profile, force
    pulses); ``vectors``: controller_vectors(sc, gains) when the caller has them."""
    g_vec, o_vec, prof_vec = controller_vectors(sc, gains) if vectors is None else vectors
    q0 = np.asarray(sc.set_point, float)
    x0 = np.concatenate([sc.initial_q, sc.initial_qd]).astype(float)
    nq = 2 * sc.n_modules
    st0 = np.asarray(model.call("initial_state", x0[:nq], x0[nq:], q0), float)
    inputs = dict(q0=q0, params_nominal=nominal.to_vector(), gains=g_vec, options=o_vec,
                  profile=prof_vec, params_true=p_true, forces=force_vector(sc),
                  actuators=np.asarray(sc.actuators, float),
                  trajectory=sc.trajectory_vector)
    if sc.profile_vector is None:  # python engine: the profile refrozen every tick
        inputs["profile_at"] = user_profile_sampler(sc)
    return x0, st0, inputs


def _run_fused(lib, model, sc, x0, st0, inputs, _step):
    # chunk_shared when the plant is the model (M, h once for the controller and the first
    # RK4 stage), chunk_geometry when only its dynamic parameters differ (the kinematics
    # once), else the general chunk; all bit-identical (simulation/chunks.py).
    return fused_rollout(chunk_handle(lib, inputs), sc, x0, st0, inputs)


def fused_rollout(h, sc: Scenario, x0, st0, inputs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the scenario through the compiled ``chunk`` (or ``chunk_shared``) handle ``h``:
    the records (n_ticks, record size) and the final [q, qd]; raises SimulationDiverged."""
    n_ticks = sc.n_ticks
    lay = record_layout(sc.n_modules)
    for port in h.spec.inputs[1:]:  # the shared chunk has no params_true
        h.set(port.name, inputs[port.name])
    z, spare = h["z"], h["record"]  # the handle's own record buffer (see the finally below)
    z[:] = np.concatenate([[0.0], x0, st0])
    records = np.empty((n_ticks, lay["log"].stop))
    # a predicated chunk computes only the ticks a partial chunk needs, and sums its
    # records and takes their largest magnitudes while they are in cache (shared.py): what
    # check_records tests, without reading 6.7 MB of records back
    run_ticks = getattr(h, "run_ticks", None)
    try:
        _chunks(h, sc, records, spare, run_ticks)
    finally:
        # Left writing into its own buffer again: a handle that the next run reuses must
        # not write that run's partial chunk into these records (nor keep them alive).
        h.bind_output("record", spare)
    nx = 4 * sc.n_modules
    final = np.array(z[1 : 1 + nx])
    check_final(sc, final, z[1 + nx :])
    return records, final


def _chunks(h, sc: Scenario, records: np.ndarray, spare: np.ndarray, run_ticks) -> None:
    """The chunk calls of fused_rollout, each checked (check_records) as it is done."""
    z, z_next, n_ticks = h["z"], h["z_next"], sc.n_ticks
    for start in range(0, n_ticks, CHUNK_TICKS):
        count = min(CHUNK_TICKS, n_ticks - start)
        # A whole chunk writes its records straight into the result's rows (the C-ordered
        # rows are the column-major (record size, CHUNK_TICKS) output); a last, partial one
        # into the handle's own buffer, copied after.
        whole = count == CHUNK_TICKS
        h.bind_output("record", records[start : start + count].T if whole else spare)
        if run_ticks is None:
            h()
            total = largest = None
        else:
            total, largest = run_ticks(count)
        if not whole:
            records[start : start + count] = spare.T[:count]
        check_records(sc, records[start : start + count], total, largest)
        # mapaccum returns z after every tick; a last, partial chunk of the general chunk
        # ran past the end, so the state after the run's last period is the one after tick
        # count - 1.
        z[:] = z_next[:, count - 1]

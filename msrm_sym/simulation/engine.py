"""Closed-loop runs of a scenario: a thin Python loop or one fused compiled call per chunk.

``engine="python"`` calls, per controller tick, the compiled controller step (or any Python
callable with the same signature) and the compiled plant period; ``engine="fused"`` runs
``CHUNK_TICKS`` ticks per compiled call (CasADi mapaccum). Both evaluate the same generated
functions in the same order, so they agree to round-off.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..control.gains import ControlOptions, Gains, gains_vector
from ..params import MODULE_PARAM_NAMES, RobotParams
from ..runtime.compiled import load
from ..symbolic.model_functions import Structure
from .library import CHUNK_TICKS, simulation_library
from .plant import FORCE_VECTOR_SIZE, PULSE_WIDTH, record_layout
from .result import SimulationResult
from .scenario import Scenario, load_scenario

ENGINES: tuple[str, ...] = ("fused", "python")
#: Checked every this many ticks in the Python engine (and per chunk in the fused one).
_CHECK_EVERY = 100


class SimulationDiverged(RuntimeError):
    """A run left the valid region: a non-finite state or |kappa| beyond ``kappa_limit``.

    Parameters
    ----------
    t : float
        Simulated time [s] at which the check failed.
    state : numpy.ndarray
        The state [q, qd] there.
    reason : str
        What left the valid region.
    """

    def __init__(self, t: float, state: np.ndarray, reason: str):
        self.t, self.state, self.reason = t, state, reason
        with np.printoptions(precision=4):
            super().__init__(f"simulation diverged at t = {t:.4f} s ({reason}); state {state}")


#: The parameters the uncertainty scales: the dynamic ones. The geometry (tendon radius,
#: module length) is what the kinematics, the sensors and the task are defined by; scaling it
#: too would make M ~ m l^4 grow by (1 + PU)^5, not (1 + PU), which is not the paper's
#: "x % parametric uncertainty" (docs/design.md §5: uniform scaling makes the plant a scaled copy).
UNCERTAIN_PARAMETERS: tuple[str, ...] = (
    "mass", "k_psi", "k_phi", "J_psi", "J_phi", "damping_psi", "damping_phi",
)  # fmt: skip


def plant_parameters(scenario: Scenario, nominal: RobotParams) -> np.ndarray:
    """True plant parameter vector: the dynamic parameters (``UNCERTAIN_PARAMETERS``) of
    every module scaled by (1 + PU) (``mode = "uniform"``: M, C, N all scale by 1 + PU), or by
    independent factors in [1 - PU, 1 + PU] each (``mode = "random"``, from ``seed``)."""
    p = nominal.to_vector()
    width = len(MODULE_PARAM_NAMES)
    idx = np.array([i * width + MODULE_PARAM_NAMES.index(name)
                    for i in range(nominal.n_modules) for name in UNCERTAIN_PARAMETERS])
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


def controller_vectors(scenario: Scenario, gains: Gains | None = None):
    """(gains vector, profile vector) of the controller step for ``scenario``."""
    from ..control.profiles import get_profile

    g = Gains(K_I=scenario.K_I) if gains is None else gains
    load = None if scenario.load_compensation == "default" else scenario.load_compensation
    options = ControlOptions(controller=scenario.controller, adaptation=scenario.adaptation,
                             load_compensation=load, observer=scenario.observer,
                             period=scenario.period)
    profile = get_profile(scenario.profile, alpha=scenario.alpha)
    return gains_vector(g, options), np.asarray(profile.parameter_vector(), dtype=float)


StepFunction = Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]]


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

    Parameters
    ----------
    scenario : str or Scenario
        ``"paper"``, a TOML path or a Scenario.
    controller : {"absm", "sm", "pd"}, optional
        Overrides the scenario's controller.
    pu : float, optional
        Overrides the scenario's uncertainty level, in [0, 1).
    engine : {"fused", "python"}
        One compiled call per chunk of ticks, or a Python loop over compiled calls.
    params : RobotParams, optional
        The nominal model the controller uses (default Table 3).
    plant_params : numpy.ndarray, optional
        The true plant parameter vector (default: from the scenario's uncertainty).
    gains : Gains, optional
        Controller gains (default Table 1 with the scenario's K_I).
    controller_step : callable, optional
        Python engine only: ``(t, q, qd, state, q0, params, gains, profile, tau_meas) ->
        (tau, state_next, log)``, replacing the compiled step.
    **overrides : dict
        Any other scenario key (``duration=2.0``); an unknown key raises ValueError.

    Returns
    -------
    SimulationResult
        Time series sampled at the controller ticks, and the Eq. 48 metrics.

    Raises
    ------
    SimulationDiverged
        Instead of returning non-finite values.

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
    sc = load_scenario(scenario, **overrides)
    nominal = RobotParams(n_modules=sc.n_modules) if params is None else params
    if nominal.n_modules != sc.n_modules:
        raise ValueError(f"params has {nominal.n_modules} modules, scenario {sc.n_modules}")
    if controller_step is not None and engine != "python":
        raise ValueError("controller_step needs engine='python'")
    structure = Structure.of(nominal)
    p_true = plant_parameters(sc, nominal) if plant_params is None else np.asarray(
        plant_params, float)
    model = load(nominal)
    x0, st0, inputs = run_inputs(sc, nominal, model, p_true, gains)
    lib = simulation_library(structure, sc.rk4_substeps, sc.impedance_form)
    run = _run_fused if engine == "fused" else _run_python
    records, final = run(lib, model, sc, x0, st0, inputs, controller_step)
    return SimulationResult.from_records(sc, engine, records, final, model, p_true)


def _check(sc: Scenario, rows: np.ndarray, lay: dict) -> None:
    q = rows[:, lay["q"]]
    bad = ~np.isfinite(rows).all(axis=1) | (np.abs(q[:, 0::2]) > sc.kappa_limit).any(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        row = rows[i]
        reason = ("non-finite state" if not np.isfinite(row).all()
                  else f"|kappa| > kappa_limit = {sc.kappa_limit} 1/m")
        raise SimulationDiverged(float(row[lay["t"]][0]), np.concatenate(
            [row[lay["q"]], row[lay["qd"]]]), reason)


def run_inputs(sc: Scenario, nominal: RobotParams, model, p_true: np.ndarray,
               gains: Gains | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
    """Initial plant state x0 = [q, qd], initial controller state, and the constant inputs
    of one run (set point, nominal and true parameters, gains, profile, force pulses)."""
    g_vec, prof_vec = controller_vectors(sc, gains)
    q0 = np.asarray(sc.set_point, float)
    x0 = np.concatenate([sc.initial_q, sc.initial_qd]).astype(float)
    nq = 2 * sc.n_modules
    st0 = np.asarray(model.call("initial_state", x0[:nq], x0[nq:], q0), float)
    inputs = dict(q0=q0, params_nominal=nominal.to_vector(), gains=g_vec, profile=prof_vec,
                  params_true=p_true, forces=force_vector(sc))
    return x0, st0, inputs


def _run_fused(lib, model, sc, x0, st0, inputs, _step):
    return fused_rollout(lib.handle("chunk"), sc, x0, st0, inputs)


def fused_rollout(h, sc: Scenario, x0, st0, inputs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the scenario through the compiled ``chunk`` handle ``h``: the records
    (n_ticks, record size) and the final [q, qd]; raises SimulationDiverged."""
    n_ticks = sc.n_ticks
    lay = record_layout(sc.n_modules)
    for k, name in enumerate(("q0", "params_nominal", "gains", "profile", "params_true",
                              "forces")):
        h.inputs[k + 1][:] = inputs[name]
    z = h.inputs[0]
    z[:] = np.concatenate([[0.0], x0, st0])
    records = np.empty((n_ticks, lay["log"].stop))
    final = None
    for start in range(0, n_ticks, CHUNK_TICKS):
        h()
        count = min(CHUNK_TICKS, n_ticks - start)
        rows = h.outputs[1].T  # the buffer, (CHUNK_TICKS, record size)
        records[start : start + count] = rows[:count]
        _check(sc, rows[:count], lay)
        if count < CHUNK_TICKS:  # the chunk ran past the end: tick n_ticks holds the final x
            final = np.concatenate([rows[count, lay["q"]], rows[count, lay["qd"]]])
        z[:] = h.outputs[0][:, -1]  # mapaccum returns z after every tick
    if final is None:
        final = np.asarray(z[1 : 1 + 4 * sc.n_modules]).copy()
    return records, final


def _run_python(lib, model, sc, x0, st0, inputs, user_step):
    if user_step is not None:
        return _run_python_user(lib, sc, x0, st0, inputs, user_step)
    nq = 2 * sc.n_modules
    n_ticks = sc.n_ticks
    lay = record_layout(sc.n_modules)
    load_h, plant_h = lib.handle("load_torque"), lib.handle("plant_period")
    step_h = model.new_handle("step" if sc.impedance_form == "configuration" else "step_task")
    # Wire the three functions together through their buffers (zero copy): one time
    # buffer, the plant state x read by all three, torques passed output -> input.
    t_buf, x = np.zeros(1), x0.copy()
    state = st0.copy()
    load_h.bind_input(0, x[:nq])
    load_h.bind_input(1, t_buf)
    for k, name in ((2, "params_true"), (3, "forces")):
        load_h.inputs[k][:] = inputs[name]
    for k, arr in ((0, t_buf), (1, x[:nq]), (2, x[nq:]), (3, state),
                   (8, load_h.outputs[0])):
        step_h.bind_input(k, arr)
    for k, name in ((4, "q0"), (5, "params_nominal"), (6, "gains"), (7, "profile")):
        step_h.inputs[k][:] = inputs[name]
    tau, state_next, log = step_h.outputs
    plant_h.bind_input(0, x)
    plant_h.bind_input(1, tau)
    plant_h.bind_input(2, t_buf)
    plant_h.inputs[3][:] = sc.period
    plant_h.inputs[4][:] = inputs["params_true"]
    plant_h.inputs[5][:] = inputs["forces"]
    x_next, tau_e = plant_h.outputs[0], load_h.outputs[0]
    records = np.empty((n_ticks, lay["log"].stop))
    xs = slice(lay["q"].start, lay["qd"].stop)  # q and qd are adjacent in a record
    lt, ls, ll = lay["tau_c"], lay["tau_e"], lay["log"]
    dt = sc.period
    for k in range(n_ticks):
        t_buf[0] = k * dt
        load_h()
        step_h()
        row = records[k]
        row[0] = t_buf[0]
        row[xs] = x
        row[lt] = tau
        row[ls] = tau_e
        row[ll] = log
        plant_h()
        x[:] = x_next
        state[:] = state_next
        if (k + 1) % _CHECK_EVERY == 0 or k + 1 == n_ticks:
            _check(sc, records[k + 1 - ((k % _CHECK_EVERY) + 1) : k + 1], lay)
    records[:, lay["force"]] = _forces_at(records[:, 0], inputs["forces"])
    return records, x.copy()


def _run_python_user(lib, sc, x0, st0, inputs, user_step):
    """The Python loop with a user's controller step (any callable with the step's
    signature, numpy in and out)."""
    nq = 2 * sc.n_modules
    lay = record_layout(sc.n_modules)
    dt = sc.period
    load_h, plant_h = lib.handle("load_torque"), lib.handle("plant_period")
    for h, base in ((load_h, 2), (plant_h, 4)):
        h.inputs[base][:] = inputs["params_true"]
        h.inputs[base + 1][:] = inputs["forces"]
    plant_h.inputs[3][:] = dt
    records = np.empty((sc.n_ticks, lay["log"].stop))
    x, state = x0.copy(), st0.copy()
    for k in range(sc.n_ticks):
        t = k * dt
        load_h.inputs[0][:] = x[:nq]
        load_h.inputs[1][:] = t
        load_h()
        tau_e = load_h.outputs[0].copy()
        tau, state_next, log = user_step(t, x[:nq].copy(), x[nq:].copy(), state.copy(),
                                         inputs["q0"], inputs["params_nominal"],
                                         inputs["gains"], inputs["profile"], tau_e)
        row = records[k]
        row[0] = t
        row[lay["q"]], row[lay["qd"]] = x[:nq], x[nq:]
        row[lay["tau_c"]], row[lay["tau_e"]], row[lay["log"]] = tau, tau_e, log
        plant_h.inputs[0][:] = x
        plant_h.inputs[1][:] = tau
        plant_h.inputs[2][:] = t
        plant_h()
        x[:] = plant_h.outputs[0]
        state[:] = np.asarray(state_next, float).ravel()
        if (k + 1) % _CHECK_EVERY == 0 or k + 1 == sc.n_ticks:
            _check(sc, records[k + 1 - ((k % _CHECK_EVERY) + 1) : k + 1], lay)
    records[:, lay["force"]] = _forces_at(records[:, 0], inputs["forces"])
    return records, x.copy()


def _forces_at(t: np.ndarray, forces: np.ndarray) -> np.ndarray:
    out = np.zeros((t.size, 3))
    for k in range(forces.size // PULSE_WIDTH):
        start, end, *f = forces[PULSE_WIDTH * k : PULSE_WIDTH * (k + 1)]
        out[(t >= start) & (t < end)] += f
    return out


"""The simulated robot and one closed-loop tick as CasADi Functions, and the tick's variants
for a plant that shares the controller's model or geometry (compiled by simulation/library.py).

Plant: ``M(q) qdd + h(q, qd) = tau_c + J_lin(q)^T F(t)`` with the *true* parameters, F the
force pulses on the last module's tip, integrated over one controller period by fixed-step
RK4 (``substeps`` steps, tau_c held: zero-order hold). Time is ``t = k dt`` with the integer
tick k carried in the state, so every engine sees bit-identical times at the pulse edges.

Tick: controller step (the same Function that goes into firmware) then plant period; the
fused engine runs ``tick.mapaccum`` over a chunk of ticks in one compiled call.

Actuation (``[run] actuation``): ``"torque"`` applies the step's generalized force tau_c;
``"tendons"`` applies the step's cable tensions and chamber pressures instead, held over the
period (zero-order hold on the actuator commands) and turned into a generalized force at every
RK4 stage by the plant's own line-length Jacobians, tau = -(dl/dq)^T T + A (dl_c/dq)^T p
(symbolic/actuation.py), so the pull-only limits and saturation act in the loop.

Shared variants: when the plant's parameters equal the controller's nominal ones, the
controller's M(q), C(q, qd), N(q) and the first RK4 stage's M(q) and h(q, qd) of the plant are
the same expressions of the same inputs; :func:`shared_tick` gives the tick with one parameter
input, expanded into one SX graph with CSE, so that work is done once per tick.
:func:`geometry_tick` shares only the module lengths and tendon radii (what a Monte Carlo
plant keeps). Every merged expression is the same sequence of IEEE operations on the same
values, so both are bit-identical to the general tick whenever the shared entries are equal
(docs/design.md §8).
"""

from __future__ import annotations

import functools

import casadi as ca

from .. import layout
from ..control.step import control_functions
from ..layout import ACTUATIONS, MAX_PULSES
from ..symbolic.actuation import actuator_forces
from ..symbolic.kinematics import split_params
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.parametrisation import get_parametrisation

#: The force pulses vector (``msrm_sym.layout.forces``): per pulse start [s], end [s],
#: Fx, Fy, Fz [N], MAX_PULSES times.
FORCE_LAYOUT = layout.forces(MAX_PULSES)
PULSE_WIDTH = FORCE_LAYOUT.stride
FORCE_VECTOR_SIZE = FORCE_LAYOUT.size


def record_layout(n_modules: int) -> dict[str, slice]:
    """Columns of one tick's record, by entry name.

    The entries are t, q, qd, tau_c, tau_e (true), force and the controller log
    (``msrm_sym.layout.record``).

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    dict of str to slice
        The columns of each record entry.
    """
    return layout.record(n_modules).slices()


def record_columns(n_modules: int, where: str) -> slice:
    """The record columns of one record entry or controller-log entry.

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    where : str
        A record entry (``"q"``) or ``"log.<entry>"``, an entry of the controller log inside
        the record (``"log.q_r"``).

    Returns
    -------
    slice
        The columns of ``where`` in the record.

    Raises
    ------
    KeyError
        If ``where`` names no record or log entry.
    """
    return _record_columns(n_modules, where)


@functools.lru_cache(maxsize=256)
def _record_columns(n_modules: int, where: str) -> slice:  # a slice is immutable: cached
    if where.startswith("log."):
        start = record_layout(n_modules)["log"].start
        sl = layout.log(n_modules).slices()[where[4:]]
        return slice(start + sl.start, start + sl.stop)
    return record_layout(n_modules)[where]


def tip_force(t: ca.SX, forces: ca.SX) -> ca.SX:
    """Sum of the force pulses active at time t (start <= t < end).

    Parameters
    ----------
    t : casadi.SX
        Time, scalar [s].
    forces : casadi.SX
        Force pulses vector (``msrm_sym.layout.forces``), (FORCE_VECTOR_SIZE,).

    Returns
    -------
    casadi.SX
        Tip force in the world frame, (3,) [N].
    """
    total = ca.SX.zeros(3)
    for k in range(MAX_PULSES):
        i = functools.partial(FORCE_LAYOUT.index, repetition=k)
        active = ca.logic_and(t >= forces[i("start")], t < forces[i("end")])
        force = ca.vertcat(forces[i("Fx")], forces[i("Fy")], forces[i("Fz")])
        total += ca.if_else(active, force, ca.SX.zeros(3))
    return total


@functools.lru_cache(maxsize=16)
def plant_functions(structure: Structure, substeps: int, impedance_form: str,
                    actuation: str = "torque") -> dict:
    """The plant's CasADi Functions: load torque, one plant period and one tick.

    ``load_torque`` (q, t, params, forces) -> tau_e = J_lin^T F,
    ``plant_period`` (x, tau_c, t, dt, params, forces) -> x after one period (with
    ``actuation = "tendons"``: (x, tension, pressure, t, dt, params, forces, actuators)),
    ``tick`` (z, q0, params_nominal, gains, options, profile, params_true, forces,
    actuators, trajectory) -> (z_next, record) with z = [k, q, qd, controller state].

    Parameters
    ----------
    structure : Structure
        Number of modules and chart.
    substeps : int
        Number of fixed RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` uses the controller's ``step``; any other value its
        ``step_task``.
    actuation : str, default "torque"
        What drives the plant, one of ``msrm_sym.layout.ACTUATIONS``: ``"torque"`` (tau_c)
        or ``"tendons"`` (the step's tensions and pressures).

    Returns
    -------
    dict of str to casadi.Function
        ``"load_torque"``, ``"plant_period"`` and ``"tick"`` (:func:`inlined`).

    Raises
    ------
    ValueError
        If ``actuation`` is not one of ``ACTUATIONS``.
    """
    if actuation not in ACTUATIONS:
        raise ValueError(f"actuation must be one of {list(ACTUATIONS)}, got {actuation!r}")
    tendons = actuation == "tendons"
    n = structure.n_modules
    nq = 2 * n
    model = model_functions(structure)
    q, qd, tau_c = ca.SX.sym("q", nq), ca.SX.sym("qd", nq), ca.SX.sym("tau_c", nq)
    t = ca.SX.sym("t")
    params = ca.SX.sym("params", layout.params(n).size)
    forces = ca.SX.sym("forces", FORCE_VECTOR_SIZE)
    tip = model["tip_pose"].function(q, params)[:3, 3]
    # J_lin^T F with J_lin in forward mode, the way the dynamics differentiate the tip mass's
    # position (symbolic/dynamics.py): in the expanded tick (below) common-subexpression
    # elimination then finds J_lin already computed by the forward dynamics at the same q.
    tau_e = ca.jacobian(tip, q).T @ tip_force(t, forces)
    load_torque = ca.Function("load_torque", [q, t, params, forces], [tau_e],
                              ["q", "t", "params", "forces"], ["tau_e"], {"cse": True})
    n_act = layout.actuators().size
    if tendons:  # the held commands: 3n tensions, 3n pressures, then the actuator vector
        cmd = ca.SX.sym("command", 6 * n + n_act)
        act = layout.actuators().split(cmd[6 * n:])
        tau_c = actuator_forces(get_parametrisation(structure.parametrisation), q,
                                split_params(params, n)[0], cmd[:3 * n], cmd[3 * n:6 * n],
                                act["chamber_arm"], act["chamber_area"])
    else:
        cmd = tau_c
    qdd = model["forward_dynamics"].function(q, qd, tau_c + tau_e, params)
    rhs = ca.Function("plant_rhs", [q, qd, cmd, t, params, forces], [qd, qdd], {"cse": True})

    xm = ca.MX.sym("x", 2 * nq)
    t_m, dt_m = ca.MX.sym("t"), ca.MX.sym("dt")
    p_m, f_m = ca.MX.sym("params", params.numel()), ca.MX.sym("forces", FORCE_VECTOR_SIZE)
    act_m = ca.MX.sym("actuators", n_act)
    if tendons:
        tension_m, pressure_m = ca.MX.sym("tension", 3 * n), ca.MX.sym("pressure", 3 * n)
        cmd_m = ca.vertcat(tension_m, pressure_m, act_m)
        command_in = [tension_m, pressure_m]
        command_names = ["tension", "pressure"]
    else:
        cmd_m = tau_m = ca.MX.sym("tau_c", nq)
        command_in, command_names = [tau_m], ["tau_c"]

    def deriv(state, time):
        vel, acc = rhs(state[:nq], state[nq:], cmd_m, time, p_m, f_m)
        return ca.vertcat(vel, acc)

    h = dt_m / substeps
    x = xm
    for j in range(substeps):
        tj = t_m + j * h
        k1 = deriv(x, tj)
        k2 = deriv(x + h / 2 * k1, tj + h / 2)
        k3 = deriv(x + h / 2 * k2, tj + h / 2)
        k4 = deriv(x + h * k3, tj + h)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    extra_in, extra_names = ([act_m], ["actuators"]) if tendons else ([], [])
    plant_period = ca.Function(
        "plant_period", [xm, *command_in, t_m, dt_m, p_m, f_m, *extra_in], [x],
        ["x", *command_names, "t", "dt", "params", "forces", *extra_names], ["x_next"])

    step_name = "step" if impedance_form == "configuration" else "step_task"
    step = control_functions(structure)[step_name].function
    ns = layout.state(n).size
    z = ca.MX.sym("z", 1 + 2 * nq + ns)
    q0 = ca.MX.sym("q0", nq)
    p_nom = ca.MX.sym("params_nominal", params.numel())
    gains = ca.MX.sym("gains", layout.gains().size)
    options = ca.MX.sym("options", layout.options().size)
    profile = ca.MX.sym("profile", layout.profile().size)
    trajectory = ca.MX.sym("trajectory", layout.trajectory(n).size)
    k, xz, st = z[0], z[1 : 1 + 2 * nq], z[1 + 2 * nq :]
    dtz = gains[layout.gains().index("dt")]
    tz = k * dtz
    tau_e_true = load_torque(xz[:nq], tz, p_m, f_m)
    tau, st_next, log, tension, pressure = step(tz, xz[:nq], xz[nq:], st, q0, p_nom, gains,
                                                options, profile, tau_e_true, act_m,
                                                trajectory)
    if tendons:
        x_next = plant_period(xz, tension, pressure, tz, dtz, p_m, f_m, act_m)
    else:
        x_next = plant_period(xz, tau, tz, dtz, p_m, f_m)
    force = ca.Function("tip_force", [t, forces], [tip_force(t, forces)])(tz, f_m)
    record = ca.vertcat(tz, xz, tau, tau_e_true, force, log)
    tick_calls = ca.Function(
        "tick", [z, q0, p_nom, gains, options, profile, p_m, f_m, act_m, trajectory],
        [ca.vertcat(k + 1, x_next, st_next), record],
        ["z", "q0", "params_nominal", "gains", "options", "profile", "params_true", "forces",
         "actuators", "trajectory"],
        ["z_next", "record"],
    )
    return {"load_torque": load_torque, "plant_period": plant_period,
            "tick": inlined(tick_calls)}


#: A tick of at most this many instructions (n = 1: 3.1k, n = 2: 9.4k) is generated as one SX
#: graph (:func:`inlined`); a larger one (n = 3: 23k, n = 4: 47k) keeps its controller step,
#: load torque and RK4 stages as calls, whose C compiles in parallel and about twice as fast
#: (benchmarks/README.md, "First use of another structure"), for the set-up time of a new
#: structure.
INLINE_MAX_OPERATIONS = 20_000


def inlined(tick: ca.Function) -> ca.Function:
    """``tick`` expanded into one SX graph with CSE, if small enough.

    Expanded with common-subexpression elimination when it has at most
    :data:`INLINE_MAX_OPERATIONS` operations; else ``tick`` itself is returned.

    The merged expressions are the same IEEE operations on the same values, so the result is
    bit-identical to the calls (tests/test_shared_tick.py); what it saves is the work done twice
    per tick on the same inputs: the load torque's J_lin, found again by the first RK4 stage's
    forward dynamics, the trigonometry of phi shared by controller and plant, and the calls'
    argument copies. Paper tick (before the frozen expansions): 11.8k -> 11.1k operations,
    and 15 % less time per tick
    (benchmarks/bench_paper.py).

    Parameters
    ----------
    tick : casadi.Function
        The tick (:func:`plant_functions`), an MX or SX Function.

    Returns
    -------
    casadi.Function
        The expanded SX Function of the same name, inputs and outputs, or ``tick``.
    """
    sx = tick.expand() if tick.is_a("MXFunction") else tick
    if sx.n_instructions() > INLINE_MAX_OPERATIONS:
        return tick
    args = sx.sx_in()
    return ca.Function(tick.name(), args, sx.call(args), tick.name_in(), tick.name_out(),
                       {"cse": True})


#: Name of the shared tick's parameter input: the nominal vector, which is the plant's too.
SHARED_PARAMS = "params_nominal"


def _plant_from_nominal(tick: ca.Function, name: str, entries: list[int] | None,
                        keep_plant_input: bool) -> ca.Function:
    """``tick`` expanded to SX with CSE, its plant reading ``params_true``'s ``entries``
    (None: all) from ``params_nominal``; ``keep_plant_input=False`` drops ``params_true``.
    Inputs are found by name, so the order of the rest may change."""
    names = tick.name_in()
    if SHARED_PARAMS not in names or "params_true" not in names:
        raise ValueError(f"{name}: unexpected tick inputs {names}")
    nominal, true = names.index(SHARED_PARAMS), names.index("params_true")
    sx = tick.expand() if tick.is_a("MXFunction") else tick
    args = sx.sx_in()
    call = list(args)
    if entries is None:
        call[true] = args[nominal]
    else:
        call[true] = ca.SX(args[true])
        for k in entries:
            call[true][k] = args[nominal][k]
    kept = [k for k in range(len(args)) if keep_plant_input or k != true]
    return ca.Function(name, [args[k] for k in kept], sx.call(call), [names[k] for k in kept],
                       tick.name_out(), {"cse": True})


def shared_tick(tick: ca.Function) -> ca.Function:
    """The tick whose plant uses the controller's nominal parameters.

    ``tick_shared(z, q0, params_nominal, ..., forces) -> (z_next, record)``:
    ``tick`` (:func:`plant_functions`) with ``params_true := params_nominal``, expanded to
    SX with CSE.

    Parameters
    ----------
    tick : casadi.Function
        The general tick (:func:`plant_functions`), with inputs ``params_nominal`` and
        ``params_true`` among the others (found by name, so the order of the rest may change).

    Returns
    -------
    casadi.Function
        The shared tick; its records and next state equal ``tick``'s for equal parameters.

    Raises
    ------
    ValueError
        If ``tick`` has no input ``params_nominal`` or ``params_true``.
    """
    return _plant_from_nominal(tick, "tick_shared", None, keep_plant_input=False)


#: The plant parameters that make its kinematics: the geometry of every module.
GEOMETRY = ("length", "tendon_radius")


def geometry_indices(n_modules: int) -> list[int]:
    """Indices in the parameter vector of every module's :data:`GEOMETRY` entries.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    list of int
        Indices into ``msrm_sym.layout.params(n_modules)``, module by module, in
        :data:`GEOMETRY` order.
    """
    lay = layout.params(n_modules)
    return [lay.index(name, repetition=i) for i in range(n_modules) for name in GEOMETRY]


def geometry_tick(tick: ca.Function, n_modules: int) -> ca.Function:
    """The tick whose plant takes its geometry from the nominal parameters.

    ``tick_geometry``: ``tick`` (same inputs) with the plant's geometry entries of
    ``params_true`` (:data:`GEOMETRY` of every module) read from ``params_nominal``, expanded
    to SX with CSE; equal to ``tick`` whenever those entries are equal.

    Parameters
    ----------
    tick : casadi.Function
        The general tick (:func:`plant_functions`), with inputs ``params_nominal`` and
        ``params_true`` among the others (found by name).
    n_modules : int
        Number of modules n.

    Returns
    -------
    casadi.Function
        ``tick_geometry``, with the same input names as ``tick``.

    Raises
    ------
    ValueError
        If ``tick`` has no input ``params_nominal`` or ``params_true``.
    """
    return _plant_from_nominal(tick, "tick_geometry", geometry_indices(n_modules),
                               keep_plant_input=True)

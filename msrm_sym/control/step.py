"""One controller period as a pure function: observer, impedance filter, control law,
adaptation (docs/design.md §4). The same Function is interpreted in Python, compiled for the host
and generated as float C for firmware; there is no hidden state anywhere.

Controller state (``state``, 10 n entries, in this order; ``state_layout``):

    I      (2n)  observer integral of (tau_c - N - D qd + C^T qd + r) (Eq. 40; the damping
                 term D qd is 0 in the paper's conservative model)
    p0     (2n)  generalized momentum at the first sample, M qd (Eq. 40)
    Dhat   (2n)  adaptation estimate (acceleration units by default, Eq. 20)
    q_r    (2n)  impedance reference configuration (Eq. 27)
    qd_r   (2n)  its velocity

Set point: q0, or the trajectory q*(t) around it (input ``trajectory``,
control/trajectory.py), whose velocity and acceleration the impedance filter feeds forward
(Eq. 27 with qd_0, qdd_0); the log's ``q_des`` is q*(t).

Discretisation at period dt (zero-order hold on tau): r_k = K_I (M(q_k) qd_k - p0 - I_k);
tau_k from the law; I += dt (tau_k - N_k + C^T qd_k + r_k) (explicit Euler, stable for
K_I dt < 2); Dhat += dt Dhat_dot; q_r += dt qd_r + dt^2/2 qdd_r + dt^3/6 j*,
qd_r += dt qdd_r + dt^2/2 j* with j* the trajectory's jerk (an exact zero for the constant
set point, where the update is the paper's).

Options beyond the paper, all off by default (the step is then Eq. 20 and 40 as printed):

* ``realised_force``: the actuators apply the allocation (tendons); the observer integrates
  the realised force tau - tau_unrealised instead of the demand tau_k.
* leakage Dhat_dot = -eta s - sigma Dhat (gain sigma) and a projection of every Dhat entry
  onto [-dhat_max, dhat_max] (gain dhat_max > 0);
* ``adapt_hold_saturated``: with ``realised_force``, a module whose cables saturated does
  not adapt that period.

The impedance filter is always driven by the load estimate (the observer residual r, or the
measured load with ``load_compensation = "ideal"``): it is the outer loop of every controller,
PD included. ``load_compensation`` only decides whether the inner law subtracts that estimate
from its torque; the log's ``tau_hat_e`` is the subtracted term and ``r`` the residual.

Actuation: the step ends with the allocation of tau to pull-only cable tensions and
push-only chamber pressures (control/allocation.py, limits in the last input ``actuators``);
its outputs ``tension`` and ``pressure`` are what firmware sends to the drives, and the log's
``tension``, ``pressure``, ``tau_unrealised``, ``saturated``, ``rank_deficient`` and ``rcond``
report what did not fit (docs/actuation.md).
"""

from __future__ import annotations

import functools

import casadi as ca

from .. import layout
from ..symbolic.kinematics import chain as kinematic_chain
from ..symbolic.kinematics import geometric_jacobian, split_params
from ..symbolic.model_functions import Structure, core_expressions, model_functions
from ..symbolic.parametrisation import get_parametrisation
from ..symbolic.spec import FunctionSpec, Port, make_function
from . import impedance as imp
from . import laws
from .allocation import ALLOCATION_OUTPUTS, allocate, allocation_function, allocation_ports
from .profiles import profile_function
from .trajectory import set_point_expressions

#: Entry names of the controller state and of the log (``msrm_sym.layout.state`` / ``log``).
STATE_BLOCKS: tuple[str, ...] = layout.state().names
LOG_BLOCKS: tuple[str, ...] = tuple(e.name for e in layout.log().entries if e.size > 1)
LOG_SCALARS: tuple[str, ...] = tuple(e.name for e in layout.log().entries if e.size == 1)


#: Inputs of ``step`` and ``step_task``, in order.
IN_NAMES: tuple[str, ...] = ("t", "q", "qd", "state", "q0", "params", "gains", "options",
                             "profile", "tau_meas", "actuators", "trajectory")


def state_layout(n_modules: int) -> dict[str, slice]:
    """Name -> slice of the controller state vector.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    dict of str to slice
        The entries I, p0, Dhat, q_r, qd_r, 2n elements each.
    """
    return layout.state(n_modules).slices()


def log_layout(n_modules: int) -> dict[str, slice]:
    """Name -> slice of the logged-signal vector.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    dict of str to slice
        The entries of ``msrm_sym.layout.log``.
    """
    return layout.log(n_modules).slices()


def state_size(n_modules: int) -> int:
    """Length of the controller state vector, 10 n.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    int
        The number of state entries.
    """
    return layout.state(n_modules).size


def log_size(n_modules: int) -> int:
    """Length of the logged-signal vector.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    int
        The number of log entries (``msrm_sym.layout.log``).
    """
    return layout.log(n_modules).size


def _units(structure: Structure, suffix: str = "") -> str:
    """The units of the coordinates of ``structure``'s chart, once each (``"1/m, rad"``;
    ``suffix`` ``"/s"``: their rates)."""
    units = get_parametrisation(structure.parametrisation).coordinate_units
    return ", ".join(dict.fromkeys(u + suffix for u in units))


def step_ports(structure: Structure) -> dict[str, Port]:
    """The ports of the controller step by name, with shapes, units and descriptions.

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and chart.

    Returns
    -------
    dict of str to Port
        ``t``, ``q``, ``qd``, ``state``, ``q0``, ``params``, ``gains``, ``options``,
        ``profile``, ``tau_meas``, ``actuators``, ``trajectory``, ``tau``, ``state_next``,
        ``log``.
    """
    n = structure.n_modules
    nq = 2 * n
    state_doc = ", ".join(f"{e.name} [{e.unit}]" for e in layout.state(n).entries)
    return {
        "t": Port("t", (), "s", "time since the start of the run; it enters only the periodic "
                  "profile, so firmware passes t mod the profile period from a tick count "
                  "(MSRM_PROFILE_DEFAULT_PERIOD_TICKS in msrm_layout.h)"),
        "q": Port("q", (nq,), _units(structure), "measured configuration"),
        "qd": Port("qd", (nq,), _units(structure, "/s"), "measured configuration velocity"),
        "state": Port("state", (state_size(n),), "mixed",
                      f"controller state: {state_doc} (2n each; MSRM_STATE_* in msrm_layout.h)"),
        "q0": Port("q0", (nq,), _units(structure), "set point (Omega_d); with a trajectory "
                   "its start q*(0)"),
        "params": Port("params", (layout.params(n).size,), "SI",
                       "nominal model parameters (MSRM_PARAM_* in msrm_layout.h)"),
        "gains": Port("gains", (layout.gains().size,), "mixed",
                      "gains (MSRM_GAIN_* in msrm_layout.h)"),
        "options": Port("options", (layout.options().size,), "1",
                        "controller choice and 0/1 flags (MSRM_OPTION_* in msrm_layout.h)"),
        "profile": Port("profile", (layout.profile().size,), "mixed",
                        "impedance profile parameters (MSRM_PROFILE_* in msrm_layout.h)"),
        "tau_meas": Port("tau_meas", (nq,), layout.FORCE_UNITS,
                         "measured external load (used only with ideal compensation)"),
        "actuators": Port("actuators", (layout.actuators().size,), "mixed",
                          "actuator limits of the allocation (MSRM_ACT_* in msrm_layout.h)"),
        "trajectory": Port("trajectory", (layout.trajectory(n).size,), "mixed",
                           "set-point trajectory q*(t) around q0: minimum-jerk moves and a "
                           "harmonic term, all 0 for the constant set point (MSRM_TRAJ_* in "
                           "msrm_layout.h)"),
        "tau": Port("tau", (nq,), layout.FORCE_UNITS, "actuation torque tau_c (generalized force)"),
        "state_next": Port("state_next", (state_size(n),), "mixed", "state after one period"),
        "log": Port("log", (log_size(n),), "mixed",
                    ", ".join(e.name for e in layout.log(n).entries)
                    + " (MSRM_LOG_* in msrm_layout.h)"),
    }


def _step_expressions(structure: Structure, impedance_form: str, sym: dict) -> tuple:
    n = structure.n_modules
    model = model_functions(structure)
    t, q, qd, state, q0 = sym["t"], sym["q"], sym["qd"], sym["state"], sym["q0"]
    params, gains, profile, tau_meas = sym["params"], sym["gains"], sym["profile"], sym[
        "tau_meas"]
    param = get_parametrisation(structure.parametrisation)
    opt = layout.options().split(sym["options"])
    st = layout.state(n).split(state)
    integral, p0, d_hat, q_r, qd_r = st["I"], st["p0"], st["Dhat"], st["q_r"], st["qd_r"]
    g = layout.gains().split(gains)
    dt = g["dt"]

    mass = model["mass_matrix"].function(q, params)
    bias = model["bias_forces"].function(q, qd, params)
    potential = model["potential_forces"].function(q, params)
    damping = model["damping_forces"].function(q, qd, params)
    # C^T qd = dT/dq (Christoffel C), so the observer needs no C matrix (docs/design.md §4).
    coriolis_t_qd = core_expressions(structure, ["momentum_gradient"], q, qd, params)[0]

    # Momentum observer, Eq. 40.
    residual = g["K_I"] * (mass @ qd - p0 - integral)
    ideal = opt["comp_ideal"] > 0.5
    load = ca.if_else(ideal, tau_meas, residual)
    compensate = ca.fmax(opt["comp_observer"], opt["comp_ideal"])
    tau_hat_e = compensate * load

    # Impedance outer loop, Eq. 27 / 47.
    family = profile_function()
    named = dict(zip(family.name_out(), family(t, profile)))
    m_d, c_d, k_d = named["M"], named["C"], named["K"]
    alpha = layout.profile().split(profile)["alpha"]
    prof = imp.profile_values(t, m_d, c_d, k_d)
    # the set point q*(t) and its derivatives (the constant q0 with the default trajectory)
    desired = set_point_expressions(t, q0, sym["trajectory"], n)
    if impedance_form == "configuration":
        qdd_r = imp.reference_acceleration_configuration(prof, q_r, qd_r, desired, load)
    else:
        modules, _ = split_params(params, n)
        kin = kinematic_chain(param, q_r, modules, structure.mass_location)
        jac = geometric_jacobian(kin.tip_rotations[-1], kin.tip_positions[-1], q_r)
        jac_dot = ca.jtimes(jac, q_r, qd_r)
        qdd_r = imp.reference_acceleration_task(prof, jac, jac_dot, q_r, qd_r, desired, load,
                                                g["rho"])

    # Inner control laws, Eq. 12-25, selected at run time.
    err = laws.tracking_errors(q, qd, q_r, qd_r, g["eps"], g["lambda"])
    accel_absm = laws.sliding_acceleration(err, qdd_r, g["eps"], g["lambda"], g["nu"],
                                           g["gamma"], g["delta"])
    accel_sm = laws.sliding_acceleration(err, qdd_r, g["eps"], g["lambda"], 1.0, g["gamma"],
                                         g["delta"])
    torque_units = opt["adapt_torque_units"]
    d_hat_torque = ca.if_else(torque_units > 0.5, d_hat, mass @ d_hat)
    tau_absm = laws.absm_torque(mass, bias, accel_absm, d_hat_torque, tau_hat_e)
    tau_sm = laws.sm_torque(mass, bias, accel_sm, tau_hat_e)
    tau_pd = laws.pd_torque(mass, bias, err, qdd_r, g["K_P"], g["K_D"], tau_hat_e)
    controller = opt["controller"]
    is_absm = controller < 0.5
    tau = ca.if_else(is_absm, tau_absm, ca.if_else(controller < 1.5, tau_sm, tau_pd))
    # Down to the actuators: pull-only tensions (and chamber pressures), control/allocation.py.
    alloc = allocate(param, q, tau, split_params(params, n)[0], sym["actuators"])

    # State update. With realised_force the observer integrates what the actuators produce
    # (the allocation's realised force), so a saturated module is no load to it.
    coriolis_term = opt["observer_coriolis"] * coriolis_t_qd
    applied = ca.if_else(opt["realised_force"] > 0.5, tau - alloc["tau_unrealised"], tau)
    integral_next = integral + dt * (applied - potential - damping + coriolis_term + residual)
    d_hat_rate = laws.adaptation_rate(mass, err.s, g["eta"], torque_units) - g["sigma"] * d_hat
    # anti-windup: when the actuators apply the allocation, a module whose cables saturated
    # holds its estimate this period
    saturated = ca.repmat(ca.reshape(alloc["saturated"], 1, n), 2, 1).reshape((2 * n, 1))
    holding = ca.logic_and(ca.logic_and(opt["adapt_hold_saturated"] > 0.5,
                                        opt["realised_force"] > 0.5), saturated > 0.5)
    adapting = ca.logic_and(is_absm, ca.logic_not(holding))
    d_hat_next = d_hat + dt * ca.if_else(adapting, d_hat_rate, ca.SX.zeros(2 * n))
    bound = g["dhat_max"]
    d_hat_next = ca.if_else(bound > 0, ca.fmin(ca.fmax(d_hat_next, -bound), bound), d_hat_next)
    # The update over the period is the Taylor expansion of q_r with the trajectory's jerk
    # added: without it q_r trails a moving q* by a first-order error; for the constant set
    # point the jerk is an exact zero and the update is the paper's. (Propagating q* itself
    # to t + dt cancels catastrophically in float: the firmware's q_r drifted by 6e-4.)
    jerk = desired[3]
    q_r_next = q_r + dt * qd_r + 0.5 * dt**2 * qdd_r + dt**3 / 6.0 * jerk
    qd_r_next = qd_r + dt * qdd_r + 0.5 * dt**2 * jerk
    state_next = ca.vertcat(integral_next, p0, d_hat_next, q_r_next, qd_r_next)

    # Logged signals: impedance Lyapunov derivative as printed (Eq. 32) and exact (AD of V).
    xi, xi_dot = q_r - desired[0], qd_r - desired[1]
    vdot_eq32 = imp.lyapunov_derivative_eq32(prof, alpha, xi, xi_dot)
    xs, vs = ca.SX.sym("xi", 2 * n), ca.SX.sym("xi_dot", 2 * n)
    v_fun = imp.lyapunov_function(prof, alpha, xs, vs)
    v_dot = ca.jtimes(v_fun, ca.vertcat(xs, vs, t), ca.vertcat(vs, qdd_r - desired[2], 1.0))
    vdot_exact = ca.substitute(v_dot, ca.vertcat(xs, vs), ca.vertcat(xi, xi_dot))
    v2 = 0.5 * ca.dot(err.e_p, err.e_p) + 0.5 * ca.dot(err.s, err.s)
    log = ca.vertcat(residual, tau_hat_e, q_r, qd_r, qdd_r, err.s, err.e_p, err.e_p_dot,
                     d_hat, vdot_eq32, vdot_exact, v2, m_d, c_d, k_d,
                     *[alloc[name] for name in ALLOCATION_OUTPUTS], desired[0])
    return tau, state_next, log, alloc


@functools.lru_cache(maxsize=8)
def control_functions(structure: Structure) -> dict[str, FunctionSpec]:
    """The controller's generated functions for ``structure``.

    ``initial_state``, ``step`` (configuration-space impedance, default), ``step_task``
    (task-space impedance) and ``allocate`` (:func:`allocation_function`).

    Parameters
    ----------
    structure : Structure
        Number of modules and chart.

    Returns
    -------
    dict of str to FunctionSpec
        The four functions by name.
    """
    ports = step_ports(structure)
    n = structure.n_modules
    in_names = IN_NAMES
    sym = {name: ca.SX.sym(name, *ports[name].casadi_shape) for name in in_names}
    alloc_ports = allocation_ports(n)
    specs = {}
    for name, form in (("step", "configuration"), ("step_task", "task")):
        tau, state_next, log, alloc = _step_expressions(structure, form, sym)
        specs[name] = make_function(
            name, "control",
            f"One controller period (observer, {form}-space variable impedance, the law "
            "selected by options[MSRM_OPTION_CONTROLLER] = MSRM_CONTROLLER_ABSM, _SM or _PD, "
            "adaptation, allocation to cable tensions and chamber pressures), zero-order hold",
            "Eq. 12-25, 27/47, 40; Sec. 2",
            [(ports[k], sym[k]) for k in in_names],
            [(ports["tau"], tau), (ports["state_next"], state_next), (ports["log"], log),
             (alloc_ports["tension"], alloc["tension"]),
             (alloc_ports["pressure"], alloc["pressure"])],
        )
    model = model_functions(structure)
    mass = model["mass_matrix"].function(sym["q"], sym["params"])
    init = ca.vertcat(ca.SX.zeros(2 * n), mass @ sym["qd"], ca.SX.zeros(2 * n), sym["q0"],
                      ca.SX.zeros(2 * n))
    specs["initial_state"] = make_function(
        "initial_state", "control",
        "Controller state at the first sample: I = 0, p0 = M(q) qd, Dhat = 0, q_r = q0, qd_r = 0",
        "Eq. 40, 27",
        [(ports["q"], sym["q"]), (ports["qd"], sym["qd"]), (ports["q0"], sym["q0"]),
         (ports["params"], sym["params"])],
        [(Port("state", (state_size(n),), "mixed", "initial controller state"), init)],
    )
    specs["allocate"] = allocation_function(structure)
    return specs

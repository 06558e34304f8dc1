"""The simulated robot and one closed-loop tick as CasADi Functions (compiled by library.py).

Plant: ``M(q) qdd + h(q, qd) = tau_c + J_lin(q)^T F(t)`` with the *true* parameters, F the
force pulses on the last module's tip, integrated over one controller period by fixed-step
RK4 (``substeps`` steps, tau_c held: zero-order hold). Time is ``t = k dt`` with the integer
tick k carried in the state, so every engine sees bit-identical times at the pulse edges.

Tick: controller step (the same Function that goes into firmware) then plant period; the
fused engine runs ``tick.mapaccum`` over a chunk of ticks in one compiled call.
"""

from __future__ import annotations

import functools

import casadi as ca

from .. import layout
from ..control.step import control_functions
from ..symbolic.model_functions import Structure, model_functions
from .scenario import MAX_PULSES

#: The force pulses vector (``msrm_sym.layout.forces``): per pulse start [s], end [s],
#: Fx, Fy, Fz [N], MAX_PULSES times.
FORCE_LAYOUT = layout.forces(MAX_PULSES)
PULSE_WIDTH = FORCE_LAYOUT.stride
FORCE_VECTOR_SIZE = FORCE_LAYOUT.size


def record_layout(n_modules: int) -> dict[str, slice]:
    """Columns of one tick's record: t, q, qd, tau_c, tau_e (true), force, controller log
    (``msrm_sym.layout.record``)."""
    return layout.record(n_modules).slices()


def tip_force(t: ca.SX, forces: ca.SX) -> ca.SX:
    """Sum of the pulses active at t (start <= t < end), world frame (3,) [N]."""
    total = ca.SX.zeros(3)
    for k in range(MAX_PULSES):
        i = functools.partial(FORCE_LAYOUT.index, repetition=k)
        active = ca.logic_and(t >= forces[i("start")], t < forces[i("end")])
        force = ca.vertcat(forces[i("Fx")], forces[i("Fy")], forces[i("Fz")])
        total += ca.if_else(active, force, ca.SX.zeros(3))
    return total


@functools.lru_cache(maxsize=16)
def plant_functions(structure: Structure, substeps: int, impedance_form: str) -> dict:
    """``load_torque`` (q, t, params, forces) -> tau_e = J_lin^T F,
    ``plant_period`` (x, tau_c, t, dt, params, forces) -> x after one period,
    ``tick`` (z, q0, params_nominal, gains, options, profile, params_true, forces)
    -> (z_next, record) with z = [k, q, qd, controller state]."""
    n = structure.n_modules
    nq = 2 * n
    model = model_functions(structure)
    q, qd, tau_c = ca.SX.sym("q", nq), ca.SX.sym("qd", nq), ca.SX.sym("tau_c", nq)
    t = ca.SX.sym("t")
    params = ca.SX.sym("params", layout.params(n).size)
    forces = ca.SX.sym("forces", FORCE_VECTOR_SIZE)
    tip = model["tip_pose"].function(q, params)[:3, 3]
    tau_e = ca.jtimes(tip, q, tip_force(t, forces), True)  # J_lin^T F, reverse mode
    load_torque = ca.Function("load_torque", [q, t, params, forces], [tau_e],
                              ["q", "t", "params", "forces"], ["tau_e"], {"cse": True})
    qdd = model["forward_dynamics"].function(q, qd, tau_c + tau_e, params)
    rhs = ca.Function("plant_rhs", [q, qd, tau_c, t, params, forces], [qd, qdd], {"cse": True})

    xm = ca.MX.sym("x", 2 * nq)
    tau_m, t_m, dt_m = ca.MX.sym("tau_c", nq), ca.MX.sym("t"), ca.MX.sym("dt")
    p_m, f_m = ca.MX.sym("params", params.numel()), ca.MX.sym("forces", FORCE_VECTOR_SIZE)

    def deriv(state, time):
        vel, acc = rhs(state[:nq], state[nq:], tau_m, time, p_m, f_m)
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
    plant_period = ca.Function("plant_period", [xm, tau_m, t_m, dt_m, p_m, f_m], [x],
                               ["x", "tau_c", "t", "dt", "params", "forces"], ["x_next"])

    step_name = "step" if impedance_form == "configuration" else "step_task"
    step = control_functions(structure)[step_name].function
    ns = layout.state(n).size
    z = ca.MX.sym("z", 1 + 2 * nq + ns)
    q0 = ca.MX.sym("q0", nq)
    p_nom = ca.MX.sym("params_nominal", params.numel())
    gains = ca.MX.sym("gains", layout.gains().size)
    options = ca.MX.sym("options", layout.options().size)
    profile = ca.MX.sym("profile", layout.profile().size)
    k, xz, st = z[0], z[1 : 1 + 2 * nq], z[1 + 2 * nq :]
    dtz = gains[layout.gains().index("dt")]
    tz = k * dtz
    tau_e_true = load_torque(xz[:nq], tz, p_m, f_m)
    tau, st_next, log = step(tz, xz[:nq], xz[nq:], st, q0, p_nom, gains, options, profile,
                         tau_e_true)
    x_next = plant_period(xz, tau, tz, dtz, p_m, f_m)
    force = ca.Function("tip_force", [t, forces], [tip_force(t, forces)])(tz, f_m)
    record = ca.vertcat(tz, xz, tau, tau_e_true, force, log)
    tick = ca.Function(
        "tick", [z, q0, p_nom, gains, options, profile, p_m, f_m],
        [ca.vertcat(k + 1, x_next, st_next), record],
        ["z", "q0", "params_nominal", "gains", "options", "profile", "params_true", "forces"],
        ["z_next", "record"],
    )
    return {"load_torque": load_torque, "plant_period": plant_period, "tick": tick}

"""The Python-loop engine: one controller period per iteration of a Python loop.

Each tick calls the compiled load torque, the controller step (the compiled one, or a user's
callable with its signature) and the plant period. The fused engine (fused.py) runs the same
tick in compiled chunks; this one exists for what only a Python loop can do (a Python
controller step, a profile refrozen every tick) and gives the fused engine's records
otherwise, to the sin/cos tolerance of docs/design.md §8 (its compiled step is the
committed C, with libm's sin, cos and tanh; tests/test_engines.py).
"""

from __future__ import annotations

import numpy as np

from ... import layout
from ...control.closed_loop import PULSE_WIDTH, record_layout
from ..divergence import check_final, check_records
from ..scenario import Scenario
from .plan import Plan

__all__ = ["run"]

#: Records are checked every this many ticks (the fused engine checks per chunk).
_CHECK_EVERY = 100


def run(plan: Plan, x0: np.ndarray, state0: np.ndarray,
        inputs: dict) -> tuple[np.ndarray, np.ndarray]:
    """Run the plan's scenario in a Python loop over compiled calls.

    Parameters
    ----------
    plan : Plan
        A PYTHON plan (plan.plan_run): its library, compiled model and, optionally, a
        user's controller step.
    x0 : numpy.ndarray
        Initial plant state [q, qd], (4n,).
    state0 : numpy.ndarray
        Initial controller state.
    inputs : dict
        The run's constant inputs (run_inputs.run_inputs); ``profile_at`` refreezes a profile
        outside the parametric family every tick.

    Returns
    -------
    records : numpy.ndarray
        (n_ticks, record size), rows as control/closed_loop.record_layout.
    final : numpy.ndarray
        [q, qd] after the last period, (4n,).

    Raises
    ------
    SimulationDiverged
        At the first bad tick (checked every 100 ticks), or after the last period.
    """
    lib, model, sc, user_step, st0 = plan.library, plan.model, plan.scenario, plan.step, state0
    if user_step is not None:
        return _run_python_user(lib, sc, x0, st0, inputs, user_step)
    n_ticks = sc.n_ticks
    lay = record_layout(sc.n_modules)
    # Two rows, each with its own handles of the three functions, wired through their
    # buffers (zero copy): the row of tick k holds the time, the plant state x read by all
    # three, the torques (passed output -> input) and the controller's log, so that a tick
    # writes its record with one copy; its plant writes x_next and its step the next
    # controller state straight into the other row's buffers, which tick k + 1 reads (no
    # copies of the state, and no function writes memory it still reads). The tip-force
    # columns, zero in the rows, are filled in after the loop.
    rows = [_wired_row(lib, model, sc, inputs) for _ in range(2)]
    for this, other in ((rows[0], rows[1]), (rows[1], rows[0])):
        this["plant"].bind_output("x_next", other["x"])
        this["step"].bind_output("state_next", other["state"])
    rows[0]["x"][:] = x0
    rows[0]["state"][:] = st0
    width = lay["log"].stop
    records = np.zeros((n_ticks, width))
    dt = sc.run.period
    profile_at = inputs.get("profile_at")
    # The loop writes through memoryviews: a slice assignment is one memcpy, without
    # numpy's indexing (about 100 ns less per tick for the record, 20 for the time).
    flat = memoryview(records).cast("B").cast("d")
    ticks = [(memoryview(r["row"]), memoryview(r["t"]), r["step"],
              *(r[h].caller() for h in ("load", "step", "plant"))) for r in rows]
    for start in range(0, n_ticks, _CHECK_EVERY):
        stop = min(start + _CHECK_EVERY, n_ticks)
        for k in range(start, stop):
            row, t_buf, step_h, load_call, step_call, plant_call = ticks[k & 1]
            t_buf[0] = k * dt
            if profile_at is not None:
                step_h.set("profile", profile_at(k * dt))
            load_call()
            step_call()
            flat[k * width : (k + 1) * width] = row
            plant_call()
        check_records(sc, records[start:stop])
    records[:, lay["force"]] = _forces_at(np.arange(n_ticks) * dt, inputs["forces"])
    last = rows[n_ticks & 1]  # the row the last tick's plant and step wrote into
    check_final(sc, last["x"], last["state"])
    return records, last["x"].copy()


def _wired_row(lib, model, sc, inputs) -> dict:
    """One record row with new handles of load_torque, the controller step and
    plant_period reading and writing its buffers (run_python), and a controller state
    buffer; the outputs into the next row are bound by the caller."""
    nq = 2 * sc.n_modules
    lay = record_layout(sc.n_modules)
    load_h, plant_h = lib.handle("load_torque"), lib.handle("plant_period")
    step_h = model.handle("step" if sc.impedance.form == "configuration" else "step_task")
    xs = slice(lay["q"].start, lay["qd"].stop)  # q and qd are adjacent in a record
    row = np.zeros(lay["log"].stop)
    t_buf, x, tau, tau_e = row[0:1], row[xs], row[lay["tau_c"]], row[lay["tau_e"]]
    state = np.zeros(step_h.inputs["state"].shape)
    load_h.bind("q", x[:nq])
    load_h.bind("t", t_buf)
    load_h.set("params", inputs["params_true"])
    load_h.set("forces", inputs["forces"])
    load_h.bind_output("tau_e", tau_e)
    for name, arr in (("t", t_buf), ("q", x[:nq]), ("qd", x[nq:]), ("state", state),
                      ("tau_meas", tau_e)):
        step_h.bind(name, arr)
    for name, key in (("q0", "q0"), ("params", "params_nominal"), ("gains", "gains"),
                      ("options", "options"), ("profile", "profile"),
                      ("actuators", "actuators"), ("trajectory", "trajectory")):
        step_h.set(name, inputs[key])
    step_h.bind_output("tau", tau)
    step_h.bind_output("log", row[lay["log"]])
    plant_h.bind("x", x)
    if sc.run.actuation == "tendons":  # the held commands, output -> input (plant.py)
        plant_h.bind("tension", step_h["tension"])
        plant_h.bind("pressure", step_h["pressure"])
        plant_h.set("actuators", inputs["actuators"])
    else:
        plant_h.bind("tau_c", tau)
    plant_h.bind("t", t_buf)
    plant_h.set("dt", [sc.run.period])
    plant_h.set("params", inputs["params_true"])
    plant_h.set("forces", inputs["forces"])
    return {"row": row, "t": t_buf, "x": x, "state": state, "load": load_h, "step": step_h,
            "plant": plant_h}


def _run_python_user(lib, sc, x0, st0, inputs, user_step):
    """The Python loop with a user's controller step (any callable with the step's
    signature, numpy in and out)."""
    nq = 2 * sc.n_modules
    lay = record_layout(sc.n_modules)
    dt = sc.run.period
    load_h, plant_h = lib.handle("load_torque"), lib.handle("plant_period")
    for h in (load_h, plant_h):
        h.set("params", inputs["params_true"])
        h.set("forces", inputs["forces"])
    plant_h.set("dt", [dt])
    load_q, load_t, load_out = load_h["q"], load_h["t"], load_h["tau_e"]
    plant_x, plant_t, x_next = plant_h["x"], plant_h["t"], plant_h["x_next"]
    tendons = sc.run.actuation == "tendons"
    if tendons:  # the user step's commands are the tension and pressure entries of its log
        plant_h.set("actuators", inputs["actuators"])
        lay_log = layout.log(sc.n_modules).slices()
        commands = ((plant_h["tension"], lay_log["tension"]),
                    (plant_h["pressure"], lay_log["pressure"]))
    else:
        plant_tau = plant_h["tau_c"]
    records = _new_records(sc, inputs["forces"])
    x, state = x0.copy(), st0.copy()
    profile_at = inputs.get("profile_at")
    extra = {} if sc.trajectory is None else {"trajectory": inputs["trajectory"]}
    for k in range(sc.n_ticks):
        t = k * dt
        load_q[:] = x[:nq]
        load_t[...] = t
        load_h()
        tau_e = load_out.copy()
        profile = inputs["profile"] if profile_at is None else profile_at(t)
        tau, state_next, log = user_step(t, x[:nq].copy(), x[nq:].copy(), state.copy(),
                                         inputs["q0"], inputs["params_nominal"],
                                         inputs["gains"], inputs["options"], profile,
                                         tau_e, **extra)[:3]
        row = records[k]
        row[0] = t
        row[lay["q"]], row[lay["qd"]] = x[:nq], x[nq:]
        row[lay["tau_c"]], row[lay["tau_e"]], row[lay["log"]] = tau, tau_e, log
        plant_x[:] = x
        if tendons:
            log_arr = np.asarray(log, float).ravel()
            for buf, sl in commands:
                buf[:] = log_arr[sl]
        else:
            plant_tau[:] = tau
        plant_t[...] = t
        plant_h()
        x[:] = x_next
        state[:] = np.asarray(state_next, float).ravel()
        if (k + 1) % _CHECK_EVERY == 0 or k + 1 == sc.n_ticks:
            check_records(sc, records[k + 1 - ((k % _CHECK_EVERY) + 1) : k + 1])
    check_final(sc, x, state)
    return records, x.copy()


def _new_records(sc: Scenario, forces: np.ndarray) -> np.ndarray:
    """Zeroed records (n_ticks, record size) with the tip-force columns already filled: the
    loop checks whole rows, so no column may hold stale memory when it does."""
    lay = record_layout(sc.n_modules)
    records = np.zeros((sc.n_ticks, lay["log"].stop))
    records[:, lay["force"]] = _forces_at(np.arange(sc.n_ticks) * sc.run.period, forces)
    return records


def _forces_at(t: np.ndarray, forces: np.ndarray) -> np.ndarray:
    out = np.zeros((t.size, 3))
    for k in range(forces.size // PULSE_WIDTH):
        start, end, *f = forces[PULSE_WIDTH * k : PULSE_WIDTH * (k + 1)]
        out[(t >= start) & (t < end)] += f
    return out


"""The closed-loop tick for a plant that is the controller's own model (issue 17 item 1).

When the plant's parameters equal the controller's nominal ones (no uncertainty), the
controller's M(q), C(q, qd), N(q) and the first RK4 stage's M(q) and h(q, qd) of the plant are
the same expressions of the same inputs. :func:`shared_tick` gives the tick with one
parameter input (``params_nominal``, also the plant's), expanded into one SX graph with
common-subexpression elimination, so that work is done once per tick (and the arc closed
forms, shared trigonometry and the load torque's Jacobian with it): about 20 % fewer
operations on the paper robot (benchmarks/bench_paper.py prints the counts).

Every merged expression is the same sequence of IEEE operations on the same values, so the
shared tick is bit-identical to the general tick called with ``params_true =
params_nominal`` (tests/test_shared_tick.py); the engine selects it by itself when the two
vectors are equal (engine.fused_chunk_name), and a plant that differs from the model (every
Monte Carlo run) runs the general tick as before.
"""

from __future__ import annotations

import casadi as ca

#: Name of the shared tick's parameter input: the nominal vector, which is the plant's too.
SHARED_PARAMS = "params_nominal"


def shared_tick(tick: ca.Function) -> ca.Function:
    """``tick_shared(z, q0, params_nominal, gains, profile, forces) -> (z_next, record)``:
    ``tick`` (plant.py) with ``params_true := params_nominal``, expanded to SX with CSE.

    Parameters
    ----------
    tick : casadi.Function
        The general tick, inputs (z, q0, params_nominal, gains, profile, params_true, forces).

    Returns
    -------
    casadi.Function
        The shared tick; its records and next state equal ``tick``'s for equal parameters.
    """
    names = tick.name_in()
    if names[2] != SHARED_PARAMS or names[5] != "params_true":
        raise ValueError(f"shared_tick: unexpected tick inputs {names}")
    sx = tick.expand() if tick.is_a("MXFunction") else tick
    args = sx.sx_in()
    call = list(args)
    call[5] = args[2]  # the plant is the controller's model
    inputs = [a for k, a in enumerate(args) if k != 5]
    return ca.Function("tick_shared", inputs, sx.call(call),
                       [n for k, n in enumerate(names) if k != 5], tick.name_out(),
                       {"cse": True})


def shared_chunk(tick_shared: ca.Function, chunk_ticks: int) -> ca.Function:
    """``chunk_shared``: ``chunk_ticks`` shared ticks in one call (mapaccum over z), the
    constants entering once, like the general ``chunk`` (library.py)."""
    mapped = tick_shared.mapaccum("chunk_shared_mapped", chunk_ticks, 1)
    args = tick_shared.mx_in()
    return ca.Function("chunk_shared", args, mapped.call(args), tick_shared.name_in(),
                       tick_shared.name_out())


def shared_functions(tick: ca.Function, chunk_ticks: int) -> dict[str, ca.Function]:
    """``{"tick_shared": ..., "chunk_shared": ...}`` for the simulation library."""
    one = shared_tick(tick)
    return {"tick_shared": one, "chunk_shared": shared_chunk(one, chunk_ticks)}

"""The engines that execute a closed loop, behind one contract.

``plan.py`` decides (:func:`plan_run` for one run, :func:`plan_batch` for a study's lane
group); every engine module has ``run(plan, x0, state0, inputs)``:

* ``python_loop`` (Engine.PYTHON): a Python loop over compiled calls -> (records, final);
* ``fused`` (Engine.FUSED): CHUNK_TICKS ticks per compiled call -> (records, final);
* ``batched`` (Engine.BATCHED): one plant per SIMD lane -> LaneSeries.
"""

from __future__ import annotations

from . import batched, fused, python_loop
from .plan import Chunk, Engine, Plan, plan_batch, plan_run

__all__ = ["Chunk", "Engine", "Plan", "RUNNERS", "plan_batch", "plan_run", "run"]

#: Engine -> its ``run(plan, x0, state0, inputs)``.
RUNNERS = {Engine.PYTHON: python_loop.run, Engine.FUSED: fused.run,
           Engine.BATCHED: batched.run}


def run(plan: Plan, x0, state0, inputs):
    """Execute a plan with its engine.

    Parameters
    ----------
    plan : Plan
        From :func:`plan_run` or :func:`plan_batch`.
    x0 : numpy.ndarray
        Initial plant state [q, qd], (4n,), or (P, 4n) for a lane group.
    state0 : numpy.ndarray
        Initial controller state, or (P, size) for a lane group.
    inputs : dict or list of dict
        The run's constant inputs (run_inputs.run_inputs), or each lane's.

    Returns
    -------
    tuple or LaneSeries
        (records (n_ticks, record size), final [q, qd]) for one run; LaneSeries for a lane
        group.
    """
    return RUNNERS[plan.engine](plan, x0, state0, inputs)

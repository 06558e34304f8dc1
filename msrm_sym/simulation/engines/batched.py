"""The batched engine: several plants of a study per compiled call, one per SIMD lane.

A lane group (plan.group_runs, plan.plan_batch) advances in lock-step through
:class:`~msrm_sym.simulation.library.BatchedRollout`. Each lane of the batched C performs
exactly the IEEE operations of the scalar tick (codegen/backends/lanes.py), so every run's
records, and so its metrics and divergence record, are bit-identical to the fused engine's
(tests/test_studies_lanes.py).

Lanes are independent: a diverged lane goes on computing (non-finite) values in its own lane
only, and is judged afterwards by the same checks as a single run (divergence.py), at the
same first bad tick. A group stops early once every one of its lanes has diverged.
"""

from __future__ import annotations

import threading
from typing import NamedTuple

import numpy as np

from ...control.closed_loop import record_layout
from ..divergence import (
    SimulationDiverged,
    bounded_columns,
    bounds_from_largest,
    check_final,
    check_records,
    limits,
)
from ..library import CHUNK_TICKS, batched_rollout
from .plan import Chunk, Plan

__all__ = ["LaneSeries", "batched_records", "rollout_of", "run", "study_columns"]


class LaneSeries(NamedTuple):
    """What the batched engine returns for a lane group: the series the metrics read.

    Parameters
    ----------
    t : numpy.ndarray
        (P, n_ticks) tick times [s].
    q : numpy.ndarray
        (P, n_ticks, 2n) plant configuration.
    q_r : numpy.ndarray
        (P, n_ticks, 2n) impedance reference.
    errors : list of SimulationDiverged or None
        Per lane: how it diverged, or None (its series are then its whole run).
    """

    t: np.ndarray
    q: np.ndarray
    q_r: np.ndarray
    errors: list

#: One build of a batched library per process, however many threads ask for it.
_BUILD_LOCK = threading.Lock()


def rollout_of(library, chunk: Chunk, lanes: int):
    """The (cached) compiled batched tick of ``library``'s options.

    Parameters
    ----------
    library : SimulationLibrary
        The structure and run options.
    chunk : Chunk
        GENERAL, or GEOMETRY for plants with the model's geometry.
    lanes : int
        Plants per compiled call.

    Returns
    -------
    BatchedRollout
    """
    share = "geometry" if Chunk(chunk) is Chunk.GEOMETRY else None
    with _BUILD_LOCK:
        return batched_rollout(library.structure, library.substeps, library.impedance_form,
                               lanes, share, library.flavour)


def run(plan: Plan, x0: np.ndarray, state0: np.ndarray,
        inputs: list[dict]) -> LaneSeries:
    """Run one lane group in lock-step.

    Parameters
    ----------
    plan : Plan
        A BATCHED plan (plan.plan_batch): one scenario per lane.
    x0 : numpy.ndarray
        (P, 4n) initial plant states [q, qd].
    state0 : numpy.ndarray
        (P, controller state size) initial controller states.
    inputs : list of dict
        Each lane's constant inputs (run_inputs.run_inputs).

    Returns
    -------
    LaneSeries
        As :func:`batched_records`.
    """
    batch = rollout_of(plan.library, plan.chunk, plan.lanes)
    z0 = np.column_stack([np.zeros(len(inputs)), x0, state0])
    stacked = {name: np.array([i[name] for i in inputs]) for name in batch.input_names}
    return batched_records(batch, list(plan.scenarios), z0, stacked, CHUNK_TICKS)


def study_columns(n_modules: int) -> np.ndarray:
    """The record entries a batched study keeps per tick.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    numpy.ndarray
        Indices into control/closed_loop.record_layout: t, then the bounded signals
        (divergence.bounded_columns: q, qd, q_r, ...; q and q_r are what the metrics read).
    """
    t_col = record_layout(n_modules)["t"]
    return np.r_[np.arange(t_col.start, t_col.stop), bounded_columns(n_modules)]


def batched_records(batch, scenarios: list, z0: np.ndarray, inputs: dict,
                    chunk_ticks: int) -> LaneSeries:
    """Run one lane group in lock-step, judging each lane as a single run is judged.

    The C keeps only t and the bounded signals of each record (BatchedRollout.run_columns)
    with a flag per lane for a non-finite entry anywhere in its records; the bounds are
    tested on all lanes at once. A lane flagged in a chunk of ticks has that chunk run again
    from its start with whole records, and divergence.check_records judges it on them: the
    same first bad row, coordinate and message as the fused engine.

    Parameters
    ----------
    batch : BatchedRollout
        The compiled batched tick of the group's structure and options.
    scenarios : list of Scenario
        One per lane (the limits the lane is judged by); at most ``batch.lanes``.
    z0 : numpy.ndarray
        (P, state size) initial tick states [k, q, qd, controller state].
    inputs : dict of str to numpy.ndarray
        Each tick input, (P, size).
    chunk_ticks : int
        Ticks per compiled call (divergence is looked at between calls).

    Returns
    -------
    LaneSeries
        Each lane's t, q and q_r series and its SimulationDiverged (or None).
    """

    first = scenarios[0]
    n_lanes, n_ticks, nq = len(scenarios), first.n_ticks, 2 * first.n_modules
    columns = study_columns(first.n_modules)
    kq, kqr = slice(1, 1 + nq), slice(1 + 2 * nq, 1 + 3 * nq)  # q, qd, q_r, ...
    lane_limits = np.array([limits(sc) for sc in scenarios])  # (P, m)
    out = np.empty((batch.lanes, n_ticks, columns.size))
    largest = np.empty((n_lanes, columns.size))  # per lane and kept entry, per chunk
    errors: list[Exception | None] = [None] * n_lanes
    z = np.array(z0, dtype=float)
    for start in range(0, n_ticks, chunk_ticks):
        count = min(chunk_ticks, n_ticks - start)
        z_start = z
        z, series, finite = batch.run_columns(z, inputs, count, columns, out, start, largest)
        # each lane's bounded values from its largest magnitudes (the C's); a lane flagged
        # by a conservative bound is judged exactly on its whole records below
        bound, factor = bounds_from_largest(first.n_modules, first.model.parametrisation,
                                            largest[:, 1:])
        over = ~(bound <= lane_limits * factor).all(axis=1)
        flagged = [p for p in np.flatnonzero(~finite | over) if errors[p] is None]
        if flagged:  # whole records of this chunk, for the lanes' own judgement
            rows = batch.run(z_start, inputs, count)[1]
            for p in flagged:
                try:
                    check_records(scenarios[p], np.ascontiguousarray(rows[:, p]))
                except SimulationDiverged as exc:
                    errors[p] = exc
        if all(e is not None for e in errors):
            break
    for p, sc in enumerate(scenarios):
        if errors[p] is None:
            try:
                check_final(sc, z[p, 1 : 1 + 2 * nq], z[p, 1 + 2 * nq :])
            except SimulationDiverged as exc:
                errors[p] = exc
    kept = out[:n_lanes]
    return LaneSeries(kept[:, :, 0], kept[:, :, kq], kept[:, :, kqr], errors)

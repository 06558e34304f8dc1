"""Runs of a batch advanced together, several plants per compiled call (issue 17 item 2).

What :func:`~msrm_sym.analysis.studies.tasks.run_batch` does with the tasks of one batch:
tasks whose runs have the same compiled tick (robot structure, RK4 substeps, impedance form)
and the same number of ticks form a *group*; a group of at least :func:`min_fill` runs goes
through :class:`~msrm_sym.simulation.library.BatchedRollout` (``lanes`` plants per SIMD
instruction), smaller groups run one fused chunk per run as before. Each lane of the
batched C performs exactly the IEEE operations of the scalar tick (simulation/batched.py),
so every run's records, and so its metrics and divergence record, are bit-identical to
the single rollout's (tests/test_studies_lanes.py).

Lanes are independent: a diverged lane goes on computing (non-finite) values in its own lane
only, and is judged afterwards by the same checks as a single run (divergence.py), at the
same first bad tick. A group stops early once every one of its lanes has diverged.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

#: Fewest runs worth an 8-lane call: one costs about 4 single rollouts
#: (benchmarks/bench_montecarlo.py: 8 lanes run 1.9x the runs/s of one chunk per plant).
MIN_LANE_FILL = 5


def min_fill(lanes: int) -> int:
    """Fewest runs worth a ``lanes``-wide batched call (5 of 8, 3 of 4, 2 of 2)."""
    return max(2, (MIN_LANE_FILL * lanes + 7) // 8)


def check_lanes(lanes: int | None) -> int | None:
    """Validate a study's ``lanes`` argument: None (the default width) or a power of two
    >= 1 (1: every run alone)."""
    if lanes is None:
        return None
    if (isinstance(lanes, bool) or not isinstance(lanes, int) or lanes < 1
            or lanes & (lanes - 1)):
        raise ValueError(f"lanes must be a power of two >= 1 or None, got {lanes!r}")
    return lanes


def batchable(scenario) -> bool:
    """Whether the batched tick (library.BatchedRollout) runs ``scenario``'s loop: it is
    torque-driven, so a tendon-driven run goes alone."""
    return scenario.actuation == "torque"


def group_tasks(prepared: list[tuple], lanes: int) -> tuple[list[list[int]], list[int]]:
    """Split prepared runs into lane groups and single runs.

    Parameters
    ----------
    prepared : list of tuple
        Per task ``(scenario, compiled-state key)`` (tasks.py); a scenario that is not
        :func:`batchable` runs alone.
    lanes : int
        Plants per batched call; 1 (or less) runs every task alone.

    Returns
    -------
    groups : list of list of int
        Task indices, at most ``lanes`` per group, each group of one compiled tick and
        one tick count, with at least :func:`min_fill` runs.
    singles : list of int
        The task indices left to run alone.
    """
    if lanes <= 1:
        return [], list(range(len(prepared)))
    by_key: dict = defaultdict(list)
    groups, singles = [], []
    for i, entry in enumerate(prepared):
        sc, key = entry[0], entry[1]
        if batchable(sc):
            by_key[(key, sc.n_ticks)].append(i)
        else:
            singles.append([i])
    for members in by_key.values():
        for start in range(0, len(members), lanes):
            chunk = members[start : start + lanes]
            (groups if len(chunk) >= min_fill(lanes) else singles).append(chunk)
    return groups, [i for chunk in singles for i in chunk]


def batched_records(batch, scenarios: list, z0: np.ndarray, inputs: dict,
                    chunk_ticks: int) -> list[tuple[tuple | None, Exception | None]]:
    """Run one group in lock-step; per lane what a single rollout gives the study:
    ((t, q, q_r), None) (tasks.series_columns) or (None, SimulationDiverged), judged at the
    same tick by the same checks as ``fused_rollout``.

    Parameters
    ----------
    batch : BatchedRollout
        The compiled batched tick of the group's structure and options.
    scenarios : list of Scenario
        One per lane (the limits the lane is judged by).
    z0 : numpy.ndarray
        (P, state size) initial tick states.
    inputs : dict of str to numpy.ndarray
        Each tick input, (P, size).
    chunk_ticks : int
        Ticks per compiled call (divergence is looked at between calls).
    """
    from ...simulation.divergence import (
        SimulationDiverged,
        _bounded,
        check_final,
        check_records,
    )
    from ...simulation.plant import record_layout
    from .tasks import series_columns

    n_lanes, n_ticks = len(scenarios), scenarios[0].n_ticks
    nx = 4 * scenarios[0].n_modules
    lay = record_layout(scenarios[0].n_modules)
    t_col, q_cols, qr_cols = series_columns(scenarios[0].n_modules)
    t_all = np.empty((n_lanes, n_ticks))
    q_all = np.empty((n_lanes, n_ticks, q_cols.stop - q_cols.start))
    qr_all = np.empty((n_lanes, n_ticks, qr_cols.stop - qr_cols.start))
    errors: list[Exception | None] = [None] * n_lanes
    z = np.array(z0, dtype=float)
    for start in range(0, n_ticks, chunk_ticks):
        count = min(chunk_ticks, n_ticks - start)
        z, rows = batch.run(z, inputs, count)  # rows (count, P, record size), contiguous
        span = slice(start, start + count)
        t_all[:, span] = rows[:, :, t_col].T
        q_all[:, span] = rows[:, :, q_cols].transpose(1, 0, 2)
        qr_all[:, span] = rows[:, :, qr_cols].transpose(1, 0, 2)
        # check_records' test, cheaply per lane in the lane's chart; a lane it flags is
        # judged by check_records itself (the same first bad row, coordinate and message).
        flagged = (~np.isfinite(rows).all(axis=2)).any(axis=0)
        for p, sc in enumerate(scenarios):
            if errors[p] is None and not flagged[p]:
                values, limits, *_ = _bounded(sc, rows[:, p, lay["q"]], rows[:, p, lay["qd"]])
                flagged[p] = bool((values > limits).any())
        for p in np.flatnonzero(flagged):
            if errors[p] is None:
                try:
                    check_records(scenarios[p], np.ascontiguousarray(rows[:, p]))
                except SimulationDiverged as exc:
                    errors[p] = exc
        if all(e is not None for e in errors):
            break
    for p, sc in enumerate(scenarios):
        if errors[p] is None:
            try:
                check_final(sc, z[p, 1 : 1 + nx], z[p, 1 + nx :])
            except SimulationDiverged as exc:
                errors[p] = exc
    return [(None, e) if e is not None else ((t_all[p], q_all[p], qr_all[p]), None)
            for p, e in enumerate(errors)]

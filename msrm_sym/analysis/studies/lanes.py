"""Runs of a batch advanced together, several plants per compiled call.

What :func:`~msrm_sym.analysis.studies.tasks.run_batch` does with the tasks of one batch:
tasks whose runs have the same compiled tick (robot structure, RK4 substeps, impedance form)
and the same number of ticks form a *group*; a group of at least :func:`min_fill` runs goes
through :class:`~msrm_sym.simulation.library.BatchedRollout` (``lanes`` plants per SIMD
instruction), smaller groups run one fused chunk per run as before. Each lane of the
batched C performs exactly the IEEE operations of the scalar tick (codegen/backends/lanes.py),
so every run's records, and so its metrics and divergence record, are bit-identical to
the single rollout's (tests/test_studies_lanes.py).

Lanes are independent: a diverged lane goes on computing (non-finite) values in its own lane
only, and is judged afterwards by the same checks as a single run (divergence.py), at the
same first bad tick. A group stops early once every one of its lanes has diverged.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from ...control.closed_loop import record_layout
from ...simulation.divergence import (
    SimulationDiverged,
    bounded_columns,
    bounds_from_largest,
    check_final,
    check_records,
    limits,
)
from .series import series_metrics

#: Fewest runs worth an 8-lane call: one costs about 2-4 single rollouts
#: (benchmarks/bench_montecarlo.py: 8 lanes keeping a study's record entries run 2.3-3.8x
#: the runs/s of one chunk per plant).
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


def study_columns(n_modules: int) -> np.ndarray:
    """The record entries (plant.record_layout) a batched study keeps per tick: t, then the
    bounded signals (divergence.bounded_columns: q, qd, q_r, ...; q and q_r are what the
    metrics read), in this order."""
    t_col = record_layout(n_modules)["t"]
    return np.r_[np.arange(t_col.start, t_col.stop), bounded_columns(n_modules)]


def batched_records(batch, scenarios: list, z0: np.ndarray, inputs: dict,
                    chunk_ticks: int) -> list[tuple[tuple | None, Exception | None]]:
    """Run one group in lock-step; per lane what a single rollout gives the study:
    ((metrics, t, q), None) (series.series_metrics: the Eq. 48 sums as floats; t (N,), q
    (N, 2n) for a trace) or (None, SimulationDiverged), judged at the same tick by the same
    checks as ``fused_rollout``.

    The C keeps only t and the bounded signals of each record (BatchedRollout.run_columns)
    with a flag per lane for a non-finite entry anywhere in its records; the bounds are
    tested on all lanes at once. A lane flagged in a chunk of ticks has that chunk run again
    from its start with whole records, and divergence.check_records judges it on them: the
    same first bad row, coordinate and message as a single rollout.

    Parameters
    ----------
    batch : BatchedRollout
        The compiled batched tick of the group's structure and options.
    scenarios : list of Scenario
        One per lane (the limits the lane is judged by); at most ``batch.lanes``.
    z0 : numpy.ndarray
        (P, state size) initial tick states.
    inputs : dict of str to numpy.ndarray
        Each tick input, (P, size).
    chunk_ticks : int
        Ticks per compiled call (divergence is looked at between calls).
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
        bound, factor = bounds_from_largest(first.n_modules, first.parametrisation,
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
    if all(e is not None for e in errors):
        return [(None, e) for e in errors]
    kept = out[:n_lanes]
    metrics = series_metrics(kept[:, :, 0], kept[:, :, kq], kept[:, :, kqr],
                             first.parametrisation)
    return [(None, e) if e is not None else
            (({k: float(v[p]) for k, v in metrics.items()}, kept[p, :, 0], kept[p, :, kq]),
             None) for p, e in enumerate(errors)]

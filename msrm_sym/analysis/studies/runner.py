"""The backend-neutral study runner: resume, batch, execute, check, order.

:func:`run_study` is what ``montecarlo`` and ``sweep`` share. Batch size: the first run still
to do (with one worker, the first group of lanes: :func:`probe_size`) is run here (after
building the compiled simulation here, once), and timed, unless balance alone gives
batches of at most ``PROBE_FREE_RUNS``; batches
are then as many runs as take ``BATCH_SECONDS``, but small enough that every worker gets at
least ``BATCHES_PER_WORKER`` of them (load balance, and little work lost to a kill). A Dask
task costs a few ms to schedule and return on one machine (benchmarks/bench_studies.py
measures it; benchmarks/README.md has the figures), so half-second batches keep dispatch
under 1 %; the rest of the measured overhead is the idle
tail of the last batches, which shrinks with the number of batches per worker.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

from .backends import BACKENDS, default_workers, execute, import_distributed
from .store import ProgressFile
from .tasks import StudySpec, Task, prepare, run_batch

#: Target compute time of one batch [s].
BATCH_SECONDS = 0.5
#: Fewest batches per worker when there are enough runs.
BATCHES_PER_WORKER = 4
#: A study whose balanced batches hold at most this many runs skips the timed probe: its
#: batches are sized by balance alone (the probe could only make them smaller), and a
#: probe in the caller would leave the other workers' cores idle meanwhile.
PROBE_FREE_RUNS = 16


@dataclasses.dataclass
class StudyRun:
    """What :func:`run_study` returns.

    Parameters
    ----------
    rows : list of dict
        One per task, in task order (the task's row from the worker).
    traces : dict
        Task key -> downsampled trace (runs executed now that asked for one).
    stats : dict
        ``executed``, ``resumed`` (runs taken from the progress file), ``batch_size``,
        ``batches``, ``workers``, ``seconds`` (wall), ``start_seconds`` (pool/cluster
        start), ``execute_seconds``, ``compute_seconds`` (sum over batches of their
        compute time in the workers), ``overhead`` (1 - compute / (workers x execute): the
        share of the workers' time not spent in runs), ``workers_lost`` (workers that died
        or left during the study; their batches ran again elsewhere; ``lost_workers``: their
        Dask addresses) and ``batches_rerun``
        (how many, where the backend knows: None for Dask, which reschedules them itself).
    """

    rows: list[dict]
    traces: dict
    stats: dict


def check_backend(backend: str, workers: int | None, scheduler: str | None,
                  batch_size: int | None) -> int:
    """Validate the execution arguments and return the worker count to use.

    Parameters
    ----------
    backend : {"processes", "dask"}
        Where the batches run.
    workers : int or None
        Processes or local Dask workers, >= 1; None: this machine's cores.
    scheduler : str or None
        Dask only: the address of a running cluster's scheduler.
    batch_size : int or None
        Runs per task, >= 1; None: sized by the runner.

    Returns
    -------
    int
        ``workers``, or this machine's cores for None.

    Raises
    ------
    ValueError
        An unknown backend, a scheduler without ``"dask"``, or a ``workers`` or
        ``batch_size`` that is not an integer >= 1.
    ImportError
        ``"dask"`` without the optional extra installed.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
    if scheduler is not None and backend != "dask":
        raise ValueError("scheduler is only for backend='dask'")
    if backend == "dask":
        import_distributed()  # the one-line error before any work
    workers = default_workers() if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if batch_size is not None and (isinstance(batch_size, bool)
                                   or not isinstance(batch_size, int) or batch_size < 1):
        raise ValueError(f"batch_size must be an integer >= 1 or None, got {batch_size!r}")
    return workers


def auto_batch_size(seconds_per_run: float, remaining: int, workers: int,
                    lanes: int = 1) -> int:
    """Runs per batch (module doc), rounded up to whole groups of ``lanes`` runs.

    The smaller of the runs that take ``BATCH_SECONDS`` and the runs that give every
    worker ``BATCHES_PER_WORKER`` batches, at least 1; rounded up to a multiple of
    ``lanes`` (the batched rollout's plants per call) so that no batch ends in a
    part-filled group.

    Parameters
    ----------
    seconds_per_run : float
        Compute time of one run [s] (0: balance alone decides).
    remaining : int
        Runs still to batch.
    workers : int
        Workers the batches are shared among.
    lanes : int
        Plants per batched rollout call; 1 (or less): no rounding.

    Returns
    -------
    int
        Runs per batch, >= 1.
    """
    by_time = math.ceil(BATCH_SECONDS / max(seconds_per_run, 1e-6))
    by_balance = math.ceil(remaining / (workers * BATCHES_PER_WORKER))
    size = max(1, min(by_time, by_balance))
    return size if lanes <= 1 else lanes * math.ceil(size / lanes)


def probe_size(lanes: int, todo: int, workers: int) -> int:
    """Runs of the timed first batch, run in the caller: one, or a group of ``lanes``.

    A whole group of ``lanes`` with one worker (no core idles meanwhile) when ``lanes > 1``
    and at least two groups' runs are to do, so that the probe runs batched too and times a
    batched run; else one.

    Parameters
    ----------
    lanes : int
        Plants per batched rollout call.
    todo : int
        Runs still to do.
    workers : int
        Workers of the study.

    Returns
    -------
    int
        ``lanes`` or 1.
    """
    return lanes if workers == 1 and lanes > 1 and todo >= 2 * lanes else 1


def run_study(spec: StudySpec, tasks: list[Task], *, study: str | dict,
              backend: str = "processes",
              workers: int | None = None, scheduler: str | None = None,
              batch_size: int | None = None, progress_path: Path | None = None,
              resume: bool = True, progress: bool = True, desc: str = "study") -> StudyRun:
    """Run every task once; see the module doc.

    Parameters
    ----------
    spec : StudySpec
        Base scenario and trace request.
    tasks : list of Task
        Distinct keys.
    study : str or dict
        Fingerprint of the study (store.fingerprint), or its description (store.describe,
        whose ``fingerprint`` a progress file must match and whose differences from another
        study's progress are named).
    backend : {"processes", "dask"}
        As in ``montecarlo``.
    workers : int or None
        As in ``montecarlo``.
    scheduler : str or None
        As in ``montecarlo``.
    batch_size : int or None
        As in ``montecarlo``.
    progress_path : Path or None
        JSON-lines progress file (store.ProgressFile); None: keep nothing on disk.
    resume : bool
        Skip the runs a progress file of the same study holds.
    progress : bool
        Show a progress bar (tqdm).
    desc : str
        The progress bar's label.

    Returns
    -------
    StudyRun
        The rows in task order, the traces and the run's statistics.

    Raises
    ------
    ValueError
        Bad execution arguments (:func:`check_backend`) or two tasks with the same key.
    RuntimeError
        A run missing after every batch returned, or a backend that failed.
    """
    workers = check_backend(backend, workers, scheduler, batch_size)
    start = time.perf_counter()
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("tasks: every task needs its own (point, run, controller)")
    store = None if progress_path is None else ProgressFile(progress_path, study, resume)
    done: dict = {} if store is None else {k: r for k, r in store.done.items() if k in
                                            set(keys)}
    resumed = len(done)
    todo = [t for t in tasks if t.key not in done]
    traces: dict = {}
    compute = 0.0
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=resumed, desc=desc, unit="run")

    def on_batch(result: dict) -> None:
        nonlocal compute
        fresh = [(k, r) for k, r in result["rows"] if k not in done]
        for k, r in fresh:  # a batch that ran twice (rescheduled) counts once
            done[k] = r
        traces.update(result["traces"])
        compute += result["seconds"]
        if store is not None and fresh:
            store.append(fresh)
        if bar is not None:
            bar.update(len(fresh))

    info = {"workers": 0, "start_seconds": 0.0, "execute_seconds": 0.0}
    size = batch_size or 0
    probe = None
    batches: list[list[Task]] = []
    try:
        if todo:
            prepare(spec, todo)
            balanced = auto_batch_size(0.0, len(todo), workers, spec.lane_count)
            if batch_size is None and balanced <= PROBE_FREE_RUNS:
                rest, size = todo, balanced  # no probe: no core idles while it runs
            else:
                first = probe_size(spec.lane_count, len(todo), workers)
                probe = run_batch(spec, todo[:first])  # run here: times runs, kept
                on_batch(probe)
                rest = todo[first:]
                size = batch_size or auto_batch_size(probe["seconds"] / first, len(rest),
                                                     workers, spec.lane_count)
            batches = [rest[i : i + size] for i in range(0, len(rest), size)]
            if batches:
                info = execute(backend, spec, batches, on_batch, workers=workers,
                               scheduler=scheduler)
    finally:
        if bar is not None:
            bar.close()
        if store is not None:
            store.close()
    missing = [k for k in keys if k not in done]
    if missing:  # no backend may lose a run silently
        raise RuntimeError(f"study incomplete: {len(missing)} run(s) missing, e.g. "
                           f"{missing[:3]}")
    busy = info["workers"] * info["execute_seconds"]
    batch_compute = compute - (probe["seconds"] if probe is not None else 0.0)
    stats = {"executed": len(todo), "resumed": resumed, "batch_size": size,
             "batches": len(batches), "workers": info["workers"] or 1,
             "seconds": time.perf_counter() - start,
             "start_seconds": info["start_seconds"],
             "execute_seconds": info["execute_seconds"], "compute_seconds": batch_compute,
             "overhead": None if busy <= 0 else max(0.0, 1.0 - batch_compute / busy),
             "workers_lost": info.get("workers_lost", 0),
             "lost_workers": info.get("lost_workers", []),
             "batches_rerun": info.get("batches_rerun", 0)}
    return StudyRun(rows=[done[k] for k in keys], traces=traces, stats=stats)

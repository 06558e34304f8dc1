"""Where a study's batches run: this machine's processes, or a Dask cluster.

Both backends call the same :func:`~msrm_sym.analysis.studies.tasks.run_batch` on the same
batches and hand each result to ``on_batch`` as it arrives (in completion order); the runner
orders and checks them. Neither schedules anything itself beyond handing batches out:

* ``"processes"``: a process pool on this machine whose workers die with the process that
  started them (simulation/processes.py), or this process alone for 1 worker. A worker that
  dies (OOM killer, kill -9) breaks the pool: a new one reruns the batches not yet returned,
  up to ``POOL_RESTARTS`` times.
* ``"dask"``: ``dask.distributed``; ``scheduler=None`` starts a ``LocalCluster`` of
  ``workers`` single-threaded worker processes (closed afterwards), ``"tcp://host:port"``
  uses a running cluster. A worker that dies mid-study loses nothing: the scheduler runs its
  batches again elsewhere (``distributed.scheduler.allowed-failures`` times per batch).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import multiprocessing
import os
import signal
import time
import uuid
from collections.abc import Callable

from ...simulation.processes import die_with_parent, single_threaded, terminate_on_sigterm
from .tasks import StudySpec, Task, run_batch

BACKENDS: tuple[str, ...] = ("processes", "dask")
#: The one line a missing optional extra gives.
DASK_MISSING = "backend='dask' needs the optional extra: pip install 'msrm_sym[dask]'"

OnBatch = Callable[[dict], None]
#: Seconds a study on a running Dask cluster waits for its first worker.
WAIT_FOR_WORKERS_S = 60.0


class NoWorkersError(RuntimeError):
    """The Dask scheduler has no worker connected within WAIT_FOR_WORKERS_S."""


def on_worker(function, *args):
    """``function(*args)`` on a Dask worker; an exception it raises names the worker.

    The exception is raised again with the worker's address in its message (a worker without
    a compiler said "install one" although the client had one); off a worker it is raised
    as it is.

    Parameters
    ----------
    function : callable
        What to run (``run_batch``).
    *args
        Its positional arguments.

    Returns
    -------
    object
        What ``function(*args)`` returns; a dict gains ``"worker"``, the address of the
        worker that ran it.
    """
    try:
        result = function(*args)
    except Exception as exc:
        where = _worker_address()
        if where is None:  # not on a worker: as it is
            raise exc from None
        message = f"on Dask worker {where}: {exc}"
        try:
            renamed = type(exc)(message)
        except Exception:  # an exception class that does not take one message
            renamed = RuntimeError(message)
        raise renamed from exc
    if isinstance(result, dict):
        where = _worker_address()
        if where is not None:
            result = {**result, "worker": where}
    return result


def _worker_address() -> str | None:
    """The address of the Dask worker running this code, or None off a worker."""
    try:
        from distributed import get_worker  # lazily: the dask extra, on a worker only

        return get_worker().address
    except (ImportError, ValueError):
        return None


#: A processes pool whose worker died is replaced this many times (batches it held rerun),
#: as Dask's scheduler reruns a dead worker's tasks (``allowed-failures``, 3).
POOL_RESTARTS = 3


def default_workers() -> int:
    """Worker count when none is given: this machine's cores."""
    return os.cpu_count() or 1


def execute(backend: str, spec: StudySpec, batches: list[list[Task]], on_batch: OnBatch, *,
            workers: int, scheduler: str | None = None) -> dict:
    """Run ``batches`` on ``backend``; ``on_batch(result)`` per finished batch.

    Parameters
    ----------
    backend : {"processes", "dask"}
        Where the batches run (module doc).
    spec : StudySpec
        What every worker needs besides its tasks.
    batches : list of list of Task
        The batches, each one ``run_batch`` call.
    on_batch : callable
        Called with each batch's result (``run_batch``'s dict), in completion order.
    workers : int
        Processes or local Dask workers; without a scheduler at most one per batch.
    scheduler : str or None
        Dask only: ``"tcp://host:port"`` of a running cluster; None starts a LocalCluster.

    Returns
    -------
    dict
        ``workers``: how many ran them; ``start_seconds``: starting the pool or cluster [s];
        ``execute_seconds``: from the first batch handed out to the last result [s].

    Raises
    ------
    ValueError
        An unknown ``backend``, a ``scheduler`` with ``"processes"``, or a scheduler address
        that is malformed or cannot be reached.
    RuntimeError
        The processes pool broke more than ``POOL_RESTARTS`` times.
    NoWorkersError
        No worker connected to ``scheduler`` within ``WAIT_FOR_WORKERS_S``.
    ImportError
        ``"dask"`` without the optional extra installed.
    """
    if scheduler is None:  # a pool or local cluster: no more workers than batches
        workers = max(1, min(workers, len(batches)))
    if backend == "processes":
        if scheduler is not None:
            raise ValueError("scheduler is only for backend='dask'")
        return _processes(spec, batches, on_batch, workers)
    if backend == "dask":
        return _dask(spec, batches, on_batch, workers, scheduler)
    raise ValueError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")


# -- processes ----------------------------------------------------------------------------

_POOL: dict = {}


def _init_pool_worker(spec: StudySpec, parent: tuple[int, bool]) -> None:
    """Tie this pool worker's life to the study's process and keep the spec. Never raises
    (an initializer that fails breaks the pool)."""
    # The parent's SIGTERM handler (terminate_on_sigterm) is inherited by fork: a worker
    # told to stop just stops.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(*parent)
    try:
        single_threaded()  # one worker per core: no BLAS pool beside it
    except Exception:  # noqa: BLE001 - a pool that runs on is better than none
        pass
    _POOL["spec"] = spec


def _pool_batch(batch: list[Task]) -> dict:
    return run_batch(_POOL["spec"], batch)


def _processes(spec, batches, on_batch, workers) -> dict:
    start = time.perf_counter()
    if workers == 1:
        for batch in batches:
            on_batch(run_batch(spec, batch))
        return {"workers": 1, "start_seconds": 0.0,
                "execute_seconds": time.perf_counter() - start}
    context = multiprocessing.get_context()
    # fork and spawn make this process the workers' OS parent; forkserver does not.
    parent = (os.getpid(), context.get_start_method() in ("fork", "spawn"))
    pending = dict(enumerate(batches))
    lost = rerun = 0
    for attempt in range(1 + POOL_RESTARTS):
        if attempt:  # the pool broke: its batches not done run again in a new one
            lost, rerun = lost + 1, rerun + len(pending)
        pool = cf.ProcessPoolExecutor(workers, mp_context=context,
                                      initializer=_init_pool_worker, initargs=(spec, parent))
        try:
            with terminate_on_sigterm():
                futures = {pool.submit(_pool_batch, b): k for k, b in pending.items()}
                for future in cf.as_completed(futures):
                    try:
                        result = future.result()
                    except cf.process.BrokenProcessPool:
                        break  # a worker died: start a new pool for what is left
                    on_batch(result)
                    del pending[futures[future]]
        finally:
            _stop_pool(pool)
        if not pending:
            return {"workers": workers, "start_seconds": 0.0,
                    "execute_seconds": time.perf_counter() - start,
                    "workers_lost": lost, "batches_rerun": rerun}
    raise RuntimeError(f"study: worker processes died {1 + POOL_RESTARTS} times; "
                       f"{sum(map(len, pending.values()))} run(s) not done (what finished is "
                       f"kept in the progress file of out, if given)")


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a pool now: queued batches cancelled, running ones terminated (not awaited)."""
    # No public way before Python 3.14 (terminate_workers) to stop a running worker; taken
    # before shutdown, which forgets them.
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5)


# -- dask ---------------------------------------------------------------------------------


def import_distributed():
    """The ``distributed`` module, or the one-line ImportError of a missing extra.

    Returns
    -------
    module
        ``distributed``.

    Raises
    ------
    ImportError
        ``distributed`` is not installed (message :data:`DASK_MISSING`).
    """
    try:
        import distributed
    except ImportError:
        raise ImportError(DASK_MISSING) from None
    return distributed


@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None):
    """A ``distributed.Client`` on ``scheduler``, or on a LocalCluster of ``workers``.

    The LocalCluster's workers are single-threaded processes; the cluster is closed on exit.

    Parameters
    ----------
    workers : int
        Worker processes of the LocalCluster (unused with a ``scheduler``).
    scheduler : str or None
        ``"tcp://host:port"`` of a running cluster; None starts a LocalCluster.

    Yields
    ------
    distributed.Client
        The client, closed on exit.

    Raises
    ------
    ValueError
        A ``scheduler`` that is not an address, or one that cannot be reached.
    ImportError
        ``distributed`` is not installed.
    """
    distributed = import_distributed()
    if scheduler is None:
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True,
            dashboard_address=None, silence_logs=logging.ERROR)
        try:
            with distributed.Client(cluster) as client:
                client.run(single_threaded)  # as the processes pool's workers
                yield client
        finally:
            cluster.close()
    else:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise ValueError(f"scheduler must be an address like 'tcp://host:8786' or None, "
                             f"got {scheduler!r}")
        try:
            client = distributed.Client(scheduler, timeout="20s")
        except OSError as exc:
            raise ValueError(f"scheduler: cannot reach {scheduler} ({exc})") from None
        with client:
            yield client


def _dask(spec, batches, on_batch, workers, scheduler) -> dict:
    distributed = import_distributed()
    start = time.perf_counter()
    with dask_client(workers, scheduler) as client:
        if scheduler is not None:
            try:
                client.wait_for_workers(1, timeout=WAIT_FOR_WORKERS_S)
            except TimeoutError:  # dask's WorkerStartTimeoutError
                raise NoWorkersError(
                    f"no Dask worker connected to the scheduler {scheduler} within "
                    f"{WAIT_FOR_WORKERS_S:g} s: start workers with `dask worker {scheduler}` "
                    "(each needs msrm_sym at the client's version, and a C compiler unless "
                    "its cache already holds the built libraries)") from None
        started = time.perf_counter()
        at_start = set(client.scheduler_info()["workers"])
        finished: set = set()
        token = uuid.uuid4().hex[:12]
        # pure=False and a per-study token: two studies never share a result by key.
        futures = [client.submit(on_worker, run_batch, spec, batch,
                                 key=f"msrm-study-{token}-{k}", pure=False)
                   for k, batch in enumerate(batches)]
        try:
            for future in distributed.as_completed(futures):
                result = future.result()
                finished.add(result.pop("worker", None))
                on_batch(result)
                future.release()
        finally:  # interrupted: nothing of this study keeps running on the cluster
            client.cancel([f for f in futures if not f.done()])
        gone = sorted(at_start - set(client.scheduler_info()["workers"]))
        return {"workers": len(finished - {None}) or len(at_start),
                "start_seconds": started - start,
                "execute_seconds": time.perf_counter() - started,
                "workers_lost": len(gone), "lost_workers": gone,
                "batches_rerun": None}  # Dask reschedules a lost worker's tasks itself

"""What a study is made of, and what every backend runs: tasks, seeds and the batch function.

A study is a list of :class:`Task` (one closed-loop run each) over one base
:class:`~msrm_sym.simulation.Scenario` (:class:`StudySpec`). Tasks travel to the workers in
batches; a worker evaluates a batch with :func:`run_batch`, building the compiled simulation
once per process (and per robot structure) and keeping it for every later batch, so a task
costs its rollout and the Eq. 48 metrics only. Only the metrics, the divergence record and
the sampled plant parameters travel back (plus, on request, a downsampled trace of q).

Run ``i`` of a study always uses the seed :func:`run_seed` ``(base_seed, i)``, whichever
backend, worker count or batch ran it, and a run is a pure function of its scenario, so the
per-run metrics of every backend are bit-identical.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from typing import Any

import numpy as np

#: The chart (parametrisation) the simulation library runs: the only one it builds today.
CHART = "kappa_phi"


@dataclasses.dataclass(frozen=True)
class Task:
    """One run of a study.

    Attributes
    ----------
    point : int
        Index of the grid point (0 for a Monte Carlo study).
    run : int
        Index of the random plant (its seed is ``run_seed(base_seed, run)``), or -1 for the
        scenario's own (deterministic) uncertainty.
    controller : str
        ``absm``, ``sm`` or ``pd``.
    seed : int or None
        Seed of the random plant; None keeps the scenario's uncertainty mode and seed.
    overrides : tuple of (str, object)
        Scenario keys of this grid point (``Scenario.with_overrides``).
    """

    point: int
    run: int
    controller: str
    seed: int | None
    overrides: tuple[tuple[str, Any], ...] = ()

    @property
    def key(self) -> tuple[int, int, str]:
        """What identifies the run in a study's table (one row per key)."""
        return (self.point, self.run, self.controller)


@dataclasses.dataclass(frozen=True)
class StudySpec:
    """What every worker needs besides its tasks (small, picklable; no file paths, so a
    remote worker needs no copy of the scenario file).

    Attributes
    ----------
    scenario : Scenario
        The base scenario, with the study's overrides applied.
    trace_points : int
        Samples of the downsampled trace of q returned per run (0: none).
    """

    scenario: Any
    trace_points: int = 0


def run_seed(base_seed: int, run: int) -> int:
    """Seed of random plant ``run`` of a study with seed ``base_seed``.

    Word ``run`` of the state of ``numpy.random.SeedSequence(base_seed)``: the stream of words
    does not depend on how many are drawn, so run ``i`` gets the same plant in a study of 10
    or of 10 million runs (and the plants of earlier versions of ``montecarlo``).
    """
    return int(np.random.SeedSequence(base_seed).generate_state(run + 1)[run])


def run_seeds(base_seed: int, runs: int) -> list[int]:
    """``[run_seed(base_seed, i) for i in range(runs)]``, drawn at once."""
    return np.random.SeedSequence(base_seed).generate_state(runs).tolist()


# Per process: one compiled library per robot structure; per thread: its own handles (a
# handle's buffers are not shared), so a Dask worker with several threads is safe too.
_LOCAL = threading.local()
_BUILD_LOCK = threading.Lock()


def _state(sc) -> dict:
    """This thread's compiled simulation for the structure of scenario ``sc`` (built once)."""
    cache = getattr(_LOCAL, "cache", None)
    if cache is None:
        cache = _LOCAL.cache = {}
    # The scenario's own robot is the nominal model (its [robot] table), as in simulate().
    key = (sc.robot, sc.rk4_substeps, sc.impedance_form, sc.actuation)
    if key not in cache:
        from ...runtime.compiled import load
        from ...simulation.library import simulation_library
        from ...symbolic.model_functions import Structure

        nominal = sc.robot
        with _BUILD_LOCK:  # one build per process, not one per thread
            lib = simulation_library(Structure.of(nominal), sc.rk4_substeps,
                                     sc.impedance_form, sc.actuation)
            model = load(nominal)
        cache[key] = dict(nominal=nominal, handle=lib.handle("chunk"), model=model)
    return cache[key]


def task_scenario(spec: StudySpec, task: Task):
    """The scenario of one task: the base, the grid point's keys, the controller, the plant."""
    extra = {} if task.seed is None else {"uncertainty_mode": "random", "seed": task.seed}
    return spec.scenario.with_overrides(**dict(task.overrides), controller=task.controller,
                                        **extra)


def prepare(spec: StudySpec, tasks: list[Task]) -> None:
    """Build (or load) the compiled simulation of every structure the tasks use, here: a
    build error surfaces once, in the caller, and forked workers inherit the libraries."""
    seen = set()
    for task in tasks:
        sc = task_scenario(spec, task)
        key = (sc.n_modules, sc.rk4_substeps, sc.impedance_form)
        if key not in seen:
            seen.add(key)
            _state(sc)


def run_one(spec: StudySpec, task: Task) -> tuple[dict, np.ndarray | None]:
    """One run: its row (metrics or divergence record, seed, sampled plant) and its trace.

    Returns
    -------
    row : dict
        ``diverged`` (bool); the Eq. 48 metrics of the summed curvature error (``IAE``,
        ``ITAE``, ``ISE``, ``RMSE``) or ``t_diverged`` [s] and ``diverged_coordinate``; the
        true value of every uncertain plant parameter, ``<name>_<module>`` (engine
        ``UNCERTAIN_PARAMETERS``, SI units).
    trace : numpy.ndarray or None
        (trace_points, 1 + 2n): time [s] and q at evenly spaced ticks; None when not asked
        for or diverged.
    """
    from ...control.step import log_layout
    from ...params import MODULE_PARAM_NAMES
    from ...simulation.engine import (
        UNCERTAIN_PARAMETERS,
        SimulationDiverged,
        fused_rollout,
        plant_parameters,
        run_inputs,
    )
    from ...simulation.plant import record_layout
    from ..metrics import error_metrics

    sc = task_scenario(spec, task)
    state = _state(sc)
    nominal, model = state["nominal"], state["model"]
    p_true = plant_parameters(sc, nominal)
    width = len(MODULE_PARAM_NAMES)
    row: dict = {f"{name}_{i + 1}": float(p_true[i * width + MODULE_PARAM_NAMES.index(name)])
                 for i in range(sc.n_modules) for name in UNCERTAIN_PARAMETERS}
    x0, st0, inputs = run_inputs(sc, nominal, model, p_true)
    try:
        records, _ = fused_rollout(state["handle"], sc, x0, st0, inputs)
    except SimulationDiverged as exc:
        return {"diverged": True, "t_diverged": float(exc.t),
                "diverged_coordinate": exc.coordinate, **row}, None
    lay, ll = record_layout(sc.n_modules), log_layout(sc.n_modules)
    err = records[:, lay["q"]][:, 0::2] - records[:, lay["log"]][:, ll["q_r"]][:, 0::2]
    metrics = {k: float(v) for k, v in error_metrics(records[:, 0], err)["sum"].items()}
    trace = None
    if spec.trace_points:
        idx = np.unique(np.linspace(0, len(records) - 1, spec.trace_points).round().astype(int))
        trace = np.column_stack([records[idx, 0], records[idx][:, lay["q"]]])
    return {"diverged": False, **metrics, **row}, trace


def run_batch(spec: StudySpec, tasks: list[Task]) -> dict:
    """Run a batch of tasks (the unit every backend schedules).

    Returns
    -------
    dict
        ``rows``: list of (task key, row) in task order; ``traces``: list of (key, trace) for
        the runs with one; ``seconds``: compute time of the batch in the worker [s] (what the
        scheduling overhead is measured against).
    """
    start = time.perf_counter()
    rows, traces = [], []
    for task in tasks:
        row, trace = run_one(spec, task)
        rows.append((task.key, row))
        if trace is not None:
            traces.append((task.key, trace))
    return {"rows": rows, "traces": traces, "seconds": time.perf_counter() - start}

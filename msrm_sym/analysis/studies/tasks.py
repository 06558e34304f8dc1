"""What a study is made of, and what every backend runs: tasks, seeds and the batch function.

A study is a list of :class:`Task` (one closed-loop run each) over one base
:class:`~msrm_sym.simulation.Scenario` (:class:`StudySpec`). Tasks travel to the workers in
batches; a worker evaluates a batch with :func:`run_batch`, building the compiled simulation
once per process (and per robot structure) and keeping it for every later batch, so a task
costs its rollout and the Eq. 48 metrics only. Only the metrics, the divergence record and
the sampled plant parameters travel back (plus, on request, a downsampled trace of q).

Run ``i`` of a study always draws its plant from :func:`run_seed` ``(base_seed, i)``, whichever
backend, worker count or batch ran it, and a run is a pure function of its scenario, so the
per-run metrics of every backend are bit-identical. Within a batch, runs of the same
compiled tick advance ``StudySpec.lanes`` at a time through the batched engine
(simulation/engines/batched.py), which changes no bit of any run either.
"""

from __future__ import annotations

import dataclasses
import threading
import time
import warnings
from typing import Any

import numpy as np

from ...artifacts.build import CompilerNotFoundError
from ...params import MODULE_PARAM_NAMES
from ...runtime.loader import load
from ...simulation import engines
from ...simulation.divergence import SimulationDiverged
from ...simulation.engines.batched import rollout_of
from ...simulation.engines.plan import (
    Chunk,
    batchable,
    group_runs,
    min_fill,
    plan_batch,
    plan_run,
)
from ...simulation.library import BATCH_LANES, check_flavour, simulation_library
from ...simulation.run_inputs import UNCERTAIN_PARAMETERS, plant_parameters, run_inputs
from ...simulation.scenario import canonical_key
from ...simulation.scenario_parts import UncertaintySetup
from ...symbolic.model_functions import Structure
from .series import series_columns, series_metrics

#: The default chart (parametrisation) of a study; a scenario's ``[model] parametrisation``
#: (or a grid over ``parametrisation``) runs the curvature vector (kappa_x, kappa_y).
CHART = "kappa_phi"
#: At most this many runs in one study (grid points x plants x controllers): a row of every
#: run is held in memory and written to its CSV, and a million paper runs take about five
#: hours on 2 cores.
MAX_STUDY_RUNS = 1_000_000


def check_study_size(runs: int, what: str) -> None:
    """Refuse a study of more than :data:`MAX_STUDY_RUNS` runs.

    Called before anything is built or run.

    Parameters
    ----------
    runs : int
        Number of runs of the study.
    what : str
        How they were counted (quoted in the error message).

    Raises
    ------
    ValueError
        When ``runs`` exceeds :data:`MAX_STUDY_RUNS`.
    """
    if runs > MAX_STUDY_RUNS:
        raise ValueError(f"the study would run {runs:.4g} runs ({what}), beyond "
                         f"MAX_STUDY_RUNS = {MAX_STUDY_RUNS:,}; split it into smaller studies")


@dataclasses.dataclass(frozen=True)
class Task:
    """One run of a study.

    Parameters
    ----------
    point : int
        Index of the grid point (0 for a Monte Carlo study).
    run : int
        Index of the random plant (drawn from ``run_seed(seed, run)``), or -1 for the
        scenario's own (deterministic) uncertainty.
    controller : str
        ``absm``, ``sm`` or ``pd``.
    seed : int or None
        The study's seed of the random plants; None keeps the scenario's uncertainty.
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
    """What every worker needs besides its tasks.

    Small and picklable; no file paths, so a remote worker needs no copy of the scenario file.

    Parameters
    ----------
    scenario : Scenario
        The base scenario, with the study's overrides applied.
    trace_points : int
        Samples of the downsampled trace of q returned per run (0: none).
    lanes : int or None
        Plants per batched rollout call (the batched engine); None: ``library.BATCH_LANES``;
        1: one rollout per run. The rows do not depend on it (bit-identical).
    flavour : {"default", "fma"} or None
        The build flavour of every worker's simulation libraries, which the rows do depend
        on (the FMA flavour rounds differently). None: ``$MSRM_FLAVOUR`` where the spec is
        made (the client), else ``"default"``; it is resolved then
        (:func:`~msrm_sym.simulation.library.check_flavour`), so a worker started with
        another environment runs the flavour the client asked for.
    """

    scenario: Any
    trace_points: int = 0
    lanes: int | None = None
    flavour: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "flavour", check_flavour(self.flavour))

    @property
    def lane_count(self) -> int:
        """Plants per batched call: ``lanes``, or the library's ``BATCH_LANES`` for None.

        1: every run alone, one fused chunk call per CHUNK_TICKS (1000) ticks.
        """
        if self.lanes is not None:
            return int(self.lanes)
        return BATCH_LANES


def run_seed(base_seed: int, run: int) -> np.random.SeedSequence:
    """The seed sequence of random plant ``run`` of a study with seed ``base_seed``.

    ``numpy.random.SeedSequence(base_seed, spawn_key=(run,))``: numpy's documented way of
    giving each run its own stream, with the sequence's 128-bit entropy pool, so no two runs
    of a study share a plant. Run ``i`` gets the same plant in a study of 10 or of 10 million
    runs; the scenario keys of :func:`run_plant` select it.

    Parameters
    ----------
    base_seed : int
        The study's seed.
    run : int
        Index of the run (>= 0).

    Returns
    -------
    numpy.random.SeedSequence
    """
    return UncertaintySetup(mode="random", seed=base_seed, stream=run).seed_sequence


def run_plant(base_seed: int, run: int) -> dict[str, Any]:
    """The scenario keys of random plant ``run`` of a study with seed ``base_seed``.

    Parameters
    ----------
    base_seed : int
        The study's seed.
    run : int
        Index of the run (>= 0).

    Returns
    -------
    dict
        ``uncertainty.mode = "random"``, ``uncertainty.seed = base_seed`` and
        ``uncertainty.stream = run`` (:func:`run_seed` is the plant's seed sequence).
    """
    return {"uncertainty.mode": "random", "uncertainty.seed": base_seed,
            "uncertainty.stream": run}


# Per process: one compiled library per robot structure; per thread: its own handles (a
# handle's buffers are not shared), so a Dask worker with several threads is safe too.
_LOCAL = threading.local()
_BUILD_LOCK = threading.Lock()


def _key(sc, flavour: str) -> tuple:
    """What selects a compiled simulation: the scenario's own robot (the nominal model, its
    [robot] table, as in simulate()), its chart, RK4 substeps, impedance form and actuation,
    and the study's build flavour (StudySpec.flavour)."""
    return (sc.robot, sc.model.parametrisation, sc.run.rk4_substeps, sc.impedance.form,
            sc.run.actuation, flavour)


def _state(sc, flavour: str) -> dict:
    """This thread's compiled simulation for the structure of scenario ``sc`` in build
    flavour ``flavour`` (built once)."""
    cache = getattr(_LOCAL, "cache", None)
    if cache is None:
        cache = _LOCAL.cache = {}
    key = _key(sc, flavour)
    if key not in cache:
        nominal = sc.robot
        with _BUILD_LOCK:  # one build per process, not one per thread
            lib = simulation_library(Structure.of(nominal, sc.model.parametrisation),
                                     sc.run.rk4_substeps, sc.impedance.form, sc.run.actuation,
                                     key[-1])
            model = load(nominal, parametrisation=sc.model.parametrisation)
        cache[key] = dict(nominal=nominal, model=model, lib=lib)
    return cache[key]


def task_chart(spec: StudySpec, task: Task) -> str:
    """The chart (parametrisation) a task runs in: its grid point's, else the base's.

    Parameters
    ----------
    spec : StudySpec
        The study (its base scenario).
    task : Task
        The run (its grid point's overrides).

    Returns
    -------
    str
        ``"kappa_phi"`` or ``"curvature_vector"``.
    """
    keys = {canonical_key(k): v for k, v in task.overrides}
    return keys.get("model.parametrisation", spec.scenario.model.parametrisation)


def task_scenario(spec: StudySpec, task: Task):
    """The scenario of one task: base, grid point's keys, controller and plant.

    With a ``task.seed``, the plant is random plant ``task.run`` of that seed (:func:`run_plant`).

    Parameters
    ----------
    spec : StudySpec
        The study (its base scenario).
    task : Task
        The run.

    Returns
    -------
    Scenario
        The base scenario with the task's overrides applied.
    """
    extra = {} if task.seed is None else run_plant(task.seed, task.run)
    return spec.scenario.with_overrides(**dict(task.overrides), controller=task.controller,
                                        **extra)


def prepare(spec: StudySpec, tasks: list[Task]) -> None:
    """Build (or load) the compiled simulation of every structure the tasks use, here.

    A build error surfaces once, in the caller, and forked workers inherit the libraries.

    Parameters
    ----------
    spec : StudySpec
        The study.
    tasks : list of Task
        The study's runs.
    """
    seen, kinds = set(), set()
    batched = spec.lane_count > 1 and len(tasks) >= min_fill(spec.lane_count)
    for task in tasks:
        if (task.controller, task.overrides) in kinds:  # the seed changes no structure
            continue
        kinds.add((task.controller, task.overrides))
        sc = task_scenario(spec, task)
        key = _key(sc, spec.flavour)
        if key not in seen:
            seen.add(key)
            state = _state(sc, spec.flavour)
            if batched and batchable(sc):  # a study's plants keep the model's geometry (pu)
                try:
                    rollout_of(state["lib"], Chunk.GEOMETRY, spec.lane_count)
                except CompilerNotFoundError as exc:  # not prebuilt: run_batch runs them alone
                    _warn_single_rollouts(exc)
                    batched = False


def _begin(spec: StudySpec, task: Task, sc=None, memo: dict | None = None) -> tuple:
    """(scenario, compiled-state key, compiled state, parameter row, x0, st0, inputs) of
    one run: everything before its rollout (``sc``: its task_scenario, when known).

    ``memo`` (one batch's, so one spec's): engine.run_inputs of the first run of each
    (controller, grid point), whose inputs other runs share: the random plant enters them
    only as ``params_true`` (what tests/test_studies_lanes.py's run_one comparison checks).
    """
    sc = task_scenario(spec, task) if sc is None else sc
    state = _state(sc, spec.flavour)
    nominal, model = state["nominal"], state["model"]
    p_true = plant_parameters(sc, nominal)
    width = len(MODULE_PARAM_NAMES)
    row: dict = {f"{name}_{i + 1}": float(p_true[i * width + MODULE_PARAM_NAMES.index(name)])
                 for i in range(sc.n_modules) for name in UNCERTAIN_PARAMETERS}
    kind = (task.controller, task.overrides)
    if memo is None or kind not in memo:
        x0, st0, inputs = run_inputs(sc, nominal, model, p_true)
        if memo is not None:
            memo[kind] = x0, st0, inputs
    else:
        x0, st0, inputs = memo[kind]
        inputs = {**inputs, "params_true": p_true}
    return sc, _key(sc, spec.flavour), state, row, x0, st0, inputs


def _finish(spec: StudySpec, row: dict, outcome: tuple | None,
            error: Exception | None) -> tuple[dict, np.ndarray | None]:
    """A run's row and trace from its ``(metrics, t (T,), q (T, 2n))``, or from its
    SimulationDiverged."""
    if error is not None:
        return {"diverged": True, "t_diverged": float(error.t),
                "diverged_coordinate": error.coordinate, **row}, None
    metrics, t, q = outcome
    trace = None
    if spec.trace_points:
        idx = np.unique(np.linspace(0, len(t) - 1, spec.trace_points).round().astype(int))
        trace = np.column_stack([t[idx], q[idx]])
    return {"diverged": False, **metrics, **row}, trace


def _single(begun: tuple) -> tuple[tuple | None, Exception | None]:
    """One run through the fused engine: ((metrics, t, q), None) or (None,
    SimulationDiverged)."""
    sc, _, state, _, x0, st0, inputs = begun
    plan = plan_run("fused", state["lib"], sc, inputs)
    try:
        records = engines.run(plan, x0, st0, inputs)[0]
    except SimulationDiverged as exc:
        return None, exc
    t_col, q_cols, qr_cols = series_columns(sc.n_modules)
    t, q = records[:, t_col], records[:, q_cols]
    metrics = series_metrics(t[None], q[None], records[None, :, qr_cols], sc.model.parametrisation)
    return ({k: float(v[0]) for k, v in metrics.items()}, t, q), None


def run_one(spec: StudySpec, task: Task) -> tuple[dict, np.ndarray | None]:
    """One run: its row (metrics or divergence record, sampled plant) and its trace.

    Parameters
    ----------
    spec : StudySpec
        The study.
    task : Task
        The run.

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
    begun = _begin(spec, task)
    return _finish(spec, begun[3], *_single(begun))


def _run_group(spec: StudySpec, begun: list[tuple]) -> list:
    """((metrics, t, q), None) or (None, SimulationDiverged) of each run of a lane group
    (runs sharing one compiled tick and tick count), through the batched engine."""
    sc = begun[0][0]
    inputs = [b[6] for b in begun]
    plan = plan_batch(begun[0][2]["lib"], [b[0] for b in begun], inputs, spec.lane_count)
    lanes = engines.run(plan, np.array([b[4] for b in begun]), np.array([b[5] for b in begun]),
                        inputs)
    if all(e is not None for e in lanes.errors):
        return [(None, e) for e in lanes.errors]
    metrics = series_metrics(lanes.t, lanes.q, lanes.q_r, sc.model.parametrisation)
    return [(None, e) if e is not None else
            (({k: float(v[p]) for k, v in metrics.items()}, lanes.t[p], lanes.q[p]), None)
            for p, e in enumerate(lanes.errors)]


class SingleRolloutWarning(UserWarning):
    """A study runs its plants one at a time, without the batched library.

    The batched library is not built and there is no C compiler to build it (the rows are the
    same, bit for bit, only slower).
    """


_WARNED_SINGLE = threading.Event()


def _warn_single_rollouts(exc: Exception) -> None:
    """Say once per process that the study falls back to single rollouts, and why."""
    if not _WARNED_SINGLE.is_set():
        _WARNED_SINGLE.set()
        warnings.warn(f"no batched simulation library and {exc}; running the plants one at a "
                      "time (lanes=1: the same rows, slower)", SingleRolloutWarning,
                      stacklevel=3)


def run_batch(spec: StudySpec, tasks: list[Task]) -> dict:
    """Run a batch of tasks (the unit every backend schedules).

    Runs of one compiled tick go ``spec.lane_count`` at a time through the batched engine,
    the rest alone (fused); the rows are the same either way, bit for bit.

    Parameters
    ----------
    spec : StudySpec
        The study.
    tasks : list of Task
        The batch's runs.

    Returns
    -------
    dict
        ``rows``: list of (task key, row) in task order; ``traces``: list of (key, trace) for
        the runs with one; ``seconds``: compute time of the batch in the worker [s] (what the
        scheduling overhead is measured against).
    """
    start = time.perf_counter()
    found = [(sc, _key(sc, spec.flavour))
             for sc in (task_scenario(spec, task) for task in tasks)]
    groups, singles = group_runs(found, spec.lane_count)
    done: dict = {}
    memo: dict = {}
    for group in groups:
        begun = [_begin(spec, tasks[i], found[i][0], memo) for i in group]
        try:
            outcomes = _run_group(spec, begun)
        except CompilerNotFoundError as exc:  # the batched C is not prebuilt: one at a time
            _warn_single_rollouts(exc)
            singles = [*group, *singles]
            continue
        for i, b, outcome in zip(group, begun, outcomes):
            done[i] = _finish(spec, b[3], *outcome)
    for i in sorted(singles):
        done[i] = run_one(spec, tasks[i])
    rows, traces = [], []
    for i, task in enumerate(tasks):
        row, trace = done[i]
        rows.append((task.key, row))
        if trace is not None:
            traces.append((task.key, trace))
    return {"rows": rows, "traces": traces, "seconds": time.perf_counter() - start}

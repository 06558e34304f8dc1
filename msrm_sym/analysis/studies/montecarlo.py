"""Monte Carlo over parametric uncertainty: independent factors in [1 - PU, 1 + PU] per
uncertain plant parameter (engine.UNCERTAIN_PARAMETERS), reproducible from one seed.

``runs`` random plants, each run under every controller (the same plants for each); plant
``i`` is drawn from ``run_seed(seed, i)`` on every backend (tasks.py; the scenario keys
``run_plant(seed, i)`` select it). Diverged runs (simulation/divergence.py) are counted and
reported with their run index, time and coordinate.

Outputs in ``out``: ``runs.csv`` (the table: one row per run), ``montecarlo_iae.png`` (IAE
per controller), ``montecarlo_controllers.png`` (a summary per controller, figures.py) and,
last, ``montecarlo.json`` (the summary). They are written atomically, and a previous run's
are removed before any work starts, so a killed run never leaves files that look like its
own. While a study runs, ``.progress.jsonl`` records its finished runs (store.py): started
again after an interruption with the same arguments and ``out``, it runs only the missing
ones; it is removed once the outputs are written.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path

import numpy as np

from ...simulation.engines.plan import check_lanes
from ...simulation.metrics import METRIC_NAMES
from ...simulation.processes import write_atomically
from ...simulation.scenario import canonical_key, load_scenario
from ..drawing import DRAWING
from .figures import controller_summaries, iae_boxplot
from .runner import StudyRun, check_backend, run_study
from .store import describe, to_csv, to_table
from .tasks import StudySpec, Task, check_study_size, task_chart

#: The files a run writes into ``out`` (the previous run's are removed at the start).
OUTPUT_FILES: tuple[str, ...] = ("runs.csv", "montecarlo_iae.png",
                                 "montecarlo_controllers.png", "montecarlo.json")
#: The progress file of an unfinished study in ``out``.
PROGRESS_FILE = ".progress.jsonl"
#: Leading columns of the table (then the sampled plant parameters).
COLUMNS: tuple[str, ...] = ("controller", "seed", "diverged", *METRIC_NAMES, "t_diverged",
                            "diverged_coordinate", "run", "chart")


class MonteCarloResult(dict):
    """The summary (a dict, as written to ``montecarlo.json``), with the per-run table.

    Attributes
    ----------
    table : pandas.DataFrame or list of dict
        One row per run (``COLUMNS``, then ``<parameter>_<module>`` of the sampled plant).
    traces : dict
        (run, controller) -> downsampled trace (time, q), when ``trace_points`` was given.
    """

    table: object = None
    traces: dict = {}


def montecarlo(
    runs: int = 1000,
    pu: float | None = None,
    controllers: tuple[str, ...] = ("absm", "sm", "pd"),
    seed: int = 0,
    workers: int | None = None,
    out: str | Path | None = None,
    progress: bool = True,
    scenario: str = "paper",
    *,
    backend: str = "processes",
    scheduler: str | None = None,
    batch_size: int | None = None,
    resume: bool = True,
    trace_points: int = 0,
    lanes: int | None = None,
    flavour: str | None = None,
    **overrides,
) -> MonteCarloResult:
    """``runs`` random plants per controller (the same plants for every controller).

    Parameters
    ----------
    runs : int
        Random plants, >= 1.
    pu : float or None
        Uncertainty level in [0, 1) of the random plants; None: the scenario's (its
        ``[uncertainty] level``, the Scenario default where it sets none, or an override
        ``**{"uncertainty.level": ...}``).
    controllers : tuple of str
        Each run under each of them.
    seed : int
        Base seed; plant ``i`` is drawn from ``run_seed(seed, i)``.
    workers : int or None
        Processes (``"processes"``) or LocalCluster workers (``"dask"``, no scheduler);
        None: this machine's cores.
    out : str or Path or None
        Output directory (module doc); also where progress is kept for a resume.
    progress : bool
        Progress bar.
    scenario : str
        ``"paper"`` or a TOML file; ``**overrides`` are scenario keys.
    backend : {"processes", "dask"}
        Where the batches run (backends.py).
    scheduler : str or None
        Dask only: ``"tcp://host:port"`` of a running cluster; None starts a LocalCluster.
    batch_size : int or None
        Runs per task; None: sized from a timed first run (runner.py).
    resume : bool
        With ``out``: skip the runs an interrupted attempt at the same study finished.
    trace_points : int
        Samples of q per run to bring back (``result.traces``); 0: none.
    lanes : int or None
        Plants per batched rollout call (the batched engine): runs of one compiled tick
        advance together, bit-identical to running them alone; None: the library's
        ``BATCH_LANES``; 1: one rollout per run.
    flavour : {"default", "fma"} or None
        The build flavour every worker runs (``simulate``'s ``flavour``); None:
        ``$MSRM_FLAVOUR`` here, else ``"default"``. Decided here, not by each worker's
        environment; part of the study's fingerprint, so a resume never mixes flavours.
    **overrides : dict
        Scenario keys for every run (``duration=2.0``), as in ``simulate``; an unknown key
        raises ValueError.

    Returns
    -------
    MonteCarloResult
        Per controller: count, diverged (with runs and coordinates), IAE/ITAE/ISE/RMSE
        median, mean, std, 5 % and 95 % quantiles; ``pu`` (the level the plants were drawn
        at); ``run_id``, ``backend``, ``flavour``, ``workers``,
        ``runs_per_second`` and the runner's ``stats``; ``.table`` the runs.
    """
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    if pu is not None and not 0 <= pu < 1:
        raise ValueError(f"pu must be in [0, 1), got {pu}")
    if isinstance(controllers, str):  # one name, not its letters
        controllers = (controllers,)
    if not controllers:
        raise ValueError("controllers must name at least one controller")
    check_study_size(runs * len(controllers), f"{runs} plants x {len(controllers)} controllers")
    if isinstance(trace_points, bool) or not isinstance(trace_points, int) or trace_points < 0:
        raise ValueError(f"trace_points must be an integer >= 0, got {trace_points!r}")
    check_backend(backend, workers, scheduler, batch_size)
    if pu is not None and canonical_key("pu") in {canonical_key(k) for k in overrides}:
        raise ValueError("give the uncertainty level once: pu= or the scenario key "
                         "uncertainty.level, not both")
    level = {} if pu is None else {"pu": pu}
    base = load_scenario(scenario, **level, **overrides)  # validated before any work
    pu = base.uncertainty.level
    for c in controllers:
        base.with_overrides(controller=c)
    spec = StudySpec(base, trace_points, check_lanes(lanes), flavour)
    if out is not None:
        out = prepare_out(Path(out), OUTPUT_FILES)
    run_id = uuid.uuid4().hex
    tasks = [Task(0, i, c, seed) for i in range(runs) for c in controllers]
    study = describe("montecarlo", spec, {"controllers": list(controllers), "seed": seed})
    result = run_study(spec, tasks, study=study, backend=backend, workers=workers,
                       scheduler=scheduler, batch_size=batch_size,
                       progress_path=None if out is None else out / PROGRESS_FILE,
                       resume=resume, progress=progress, desc="monte carlo")
    rows = [{"controller": t.controller, "seed": t.seed, "run": t.run, "chart": task_chart(spec, t),
             **r} for t, r in zip(tasks, result.rows)]
    summary = MonteCarloResult(_summarise(rows, controllers, runs, pu, seed, result))
    summary.update(run_id=run_id, backend=backend, flavour=spec.flavour)
    summary.table = to_table(rows, COLUMNS)
    summary.traces = {k[1:]: v for k, v in result.traces.items()}
    if out is not None:
        _write(out, summary, rows, controllers)
        (out / PROGRESS_FILE).unlink(missing_ok=True)
    return summary


def prepare_out(out: Path, files: tuple[str, ...]) -> Path:
    """Create ``out`` and remove a previous run's outputs, before any work starts.

    Parameters
    ----------
    out : pathlib.Path
        The output directory (created with its parents).
    files : tuple of str
        Names of the outputs in ``out`` to remove where they exist.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    ValueError
        ``out`` cannot be created or a file in it cannot be removed.
    """
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in files:
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise ValueError(f"out: cannot use {out} as the output directory ({exc})") from None
    return out


def _summarise(rows: list[dict], controllers, runs, pu, seed, result: StudyRun) -> dict:
    stats = result.stats
    summary = {"runs_per_controller": runs, "pu": pu, "seed": seed,
               "workers": stats["workers"], "seconds": stats["seconds"],
               "runs_per_second": stats["executed"] / stats["seconds"],
               "stats": stats, "controllers": {}}
    for c in controllers:
        mine = [r for r in rows if r["controller"] == c]
        ok = [r for r in mine if not r["diverged"]]
        gone = [r for r in mine if r["diverged"]]
        coordinates = sorted({r["diverged_coordinate"] for r in gone})
        entry = {"count": len(mine), "diverged": len(gone),
                 "diverged_runs": [r["run"] for r in gone][:50],
                 "diverged_coordinates": {k: sum(r["diverged_coordinate"] == k for r in gone)
                                          for k in coordinates}}
        for m in METRIC_NAMES:
            v = np.array([r[m] for r in ok])
            entry[m] = None if v.size == 0 else {
                "median": float(np.median(v)), "mean": float(v.mean()), "std": float(v.std()),
                "q05": float(np.quantile(v, 0.05)), "q95": float(np.quantile(v, 0.95))}
        summary["controllers"][c] = entry
    return summary


def _write(out: Path, summary: dict, rows: list[dict], controllers) -> None:
    write_atomically(out / "runs.csv", lambda p: p.write_text(to_csv(rows, COLUMNS)))
    for name, make in (("montecarlo_iae.png", lambda: iae_boxplot(rows, controllers, summary)),
                       ("montecarlo_controllers.png",
                        lambda: controller_summaries(rows, controllers))):
        with DRAWING:  # matplotlib's text layout is shared by threads (analysis/drawing.py)
            fig = make()
            write_atomically(out / name, lambda p, fig=fig: fig.savefig(p, dpi=110))
    # Last: a montecarlo.json in out means this run finished writing.
    write_atomically(out / "montecarlo.json",
                     lambda p: p.write_text(json.dumps(summary, indent=2) + "\n"))

"""Parameter sweeps: the metrics of every point of a grid of scenario keys.

``sweep(scenario, {"K_I": [100, 200, 400], "alpha": [0.5, 1.0]})`` runs the cartesian product
(6 points) under each controller; with ``runs=N`` every point is run on the same N random
plants (``run_seed(seed, i)``, as in ``montecarlo``). Same runner, backends, resume and
exactly-once guarantee as ``montecarlo`` (runner.py).

Outputs in ``out``: ``sweep.csv`` (one row per run: the grid values, controller, chart,
seed, metrics, divergence, sampled plant) and, last, ``sweep.json`` (per point and
controller: its values, runs, diverged, median and mean of each metric).
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ...simulation.engines.plan import check_lanes
from ...simulation.metrics import METRIC_NAMES
from ...simulation.processes import write_atomically
from ...simulation.scenario import load_scenario
from .montecarlo import prepare_out
from .runner import check_backend, run_study
from .store import describe, to_csv, to_table
from .tasks import StudySpec, Task, check_study_size, task_chart

OUTPUT_FILES: tuple[str, ...] = ("sweep.csv", "sweep.json")
PROGRESS_FILE = ".sweep-progress.jsonl"


def grid_points(grid: Mapping[str, Sequence]) -> list[dict]:
    """The cartesian product of ``grid`` (key -> values), first key slowest.

    Parameters
    ----------
    grid : mapping of str to sequence
        Scenario key -> its values (a non-empty sequence, not a string).

    Returns
    -------
    list of dict
        One dict key -> value per point.

    Raises
    ------
    ValueError
        An empty or non-mapping ``grid``, a key without a non-empty list of values, or a
        product beyond the study size limit (tasks.MAX_STUDY_RUNS).
    """
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError("grid must be a non-empty mapping of scenario key -> list of values")
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or not values:
            raise ValueError(f"grid[{key!r}] must be a non-empty list of values, got "
                             f"{values!r}")
    size = math.prod(len(values) for values in grid.values())
    check_study_size(size, f"a grid of {' x '.join(str(len(v)) for v in grid.values())} "
                     "points")
    keys = list(grid)
    return [dict(zip(keys, combo)) for combo in itertools.product(*grid.values())]


def sweep(
    scenario: str = "paper",
    grid: Mapping[str, Sequence] | None = None,
    *,
    runs: int | None = None,
    controllers: tuple[str, ...] | None = None,
    seed: int = 0,
    backend: str = "processes",
    workers: int | None = None,
    scheduler: str | None = None,
    batch_size: int | None = None,
    out: str | Path | None = None,
    resume: bool = True,
    progress: bool = True,
    lanes: int | None = None,
    flavour: str | None = None,
    **overrides,
):
    """Metrics at every point of ``grid`` (module doc).

    Parameters
    ----------
    scenario : str
        ``"paper"`` or a TOML file; ``**overrides`` are scenario keys for every point.
    grid : mapping of str to list
        Scenario key -> values (``Scenario.with_overrides`` keys, e.g. ``K_I``, ``alpha``,
        ``profile``, ``pu``, ``impedance_form``; ``controller`` too, unless ``controllers``).
    runs : int or None
        None: one run per point and controller, with the scenario's own (deterministic)
        uncertainty; N: the same N random plants at every point.
    controllers : tuple of str or None
        Each point under each; None: the scenario's controller.
    seed : int
        Base seed of the random plants (``runs``), as in ``montecarlo``.
    backend : {"processes", "dask"}
        Where the runs execute, as in ``montecarlo``.
    workers : int or None
        Processes or local Dask workers; None: this machine's cores.
    scheduler : str or None
        Dask only: ``"tcp://host:port"`` of a running cluster; None starts a LocalCluster.
    batch_size : int or None
        Runs per task; None: sized from a timed first run.
    out : str or Path or None
        Folder for ``sweep.csv`` / ``sweep.json`` and the progress file.
    resume : bool
        With ``out``: skip the runs an interrupted attempt at the same sweep finished.
    progress : bool
        Show a progress bar.
    lanes : int or None
        Plants per batched rollout call (the batched engine): runs of one compiled tick
        advance together, bit-identical to running them alone; None: the library's
        ``BATCH_LANES``; 1: one rollout per run.
    flavour : {"default", "fma"} or None
        The build flavour every worker runs, as in ``montecarlo``; None: ``$MSRM_FLAVOUR``
        here, else ``"default"``.
    **overrides : dict
        Scenario keys shared by every point (``duration=2.0``); an unknown key raises
        ValueError.

    Returns
    -------
    pandas.DataFrame or list of dict
        One row per run: ``point`` (index into the grid), the grid keys, ``controller``,
        ``chart``, ``run`` and ``seed`` (-1 and None without ``runs``), ``diverged``, the
        metrics, the divergence record, the sampled plant.
    """
    points = grid_points(grid)
    if runs is not None and (isinstance(runs, bool) or not isinstance(runs, int) or runs < 1):
        raise ValueError(f"runs must be an integer >= 1 or None, got {runs!r}")
    if controllers is not None and "controller" in points[0]:
        raise ValueError("give the controllers either in grid['controller'] or as "
                         "controllers=, not both")
    check_backend(backend, workers, scheduler, batch_size)
    base = load_scenario(scenario, **overrides)
    if isinstance(controllers, str):  # one name, not its letters
        controllers = (controllers,)
    controllers = tuple(controllers) if controllers else (base.controller.name,)
    per_point = (1 if runs is None else runs) * (1 if "controller" in points[0]
                                                 else len(controllers))
    check_study_size(len(points) * per_point, f"{len(points)} grid points x {per_point} "
                     "runs each")
    for k, point in enumerate(points):  # every point valid before any work
        try:
            for c in controllers:
                base.with_overrides(**{"controller": c, **point})
        except ValueError as exc:
            raise ValueError(f"grid point {k} {point}: {exc}") from None
    spec = StudySpec(base, lanes=check_lanes(lanes), flavour=flavour)
    if out is not None:
        out = prepare_out(Path(out), OUTPUT_FILES)
    plants = [(-1, None)] if runs is None else [(i, seed) for i in range(runs)]
    tasks = []
    for k, point in enumerate(points):
        own = point.pop("controller", None)
        for run, s in plants:
            for c in (own,) if own else controllers:
                tasks.append(Task(k, run, c, s, tuple(point.items())))
        if own:
            point["controller"] = own
    study = describe("sweep", spec, {"grid": {k: list(v) for k, v in grid.items()},
                                        "runs": runs is not None, "seed": seed,
                                        "controllers": list(controllers)})
    result = run_study(spec, tasks, study=study, backend=backend, workers=workers,
                       scheduler=scheduler, batch_size=batch_size,
                       progress_path=None if out is None else out / PROGRESS_FILE,
                       resume=resume, progress=progress, desc="sweep")
    rows = [{"point": t.point, **dict(t.overrides), "controller": t.controller,
             "chart": task_chart(spec, t),
             "run": t.run, "seed": t.seed, **r} for t, r in zip(tasks, result.rows)]
    # a grid over controller names it among the grid keys: one column each (dict.fromkeys)
    first = tuple(dict.fromkeys(("point", *points[0], "controller", "chart", "run", "seed",
                                 "diverged", *METRIC_NAMES)))
    if out is not None:
        write_atomically(out / "sweep.csv", lambda p: p.write_text(to_csv(rows, first)))
        summary = {"grid": {k: list(v) for k, v in grid.items()}, "runs": runs,
                   "flavour": spec.flavour, "stats": result.stats,
                   "points": _per_point(rows, points, controllers)}
        write_atomically(out / "sweep.json", lambda p: p.write_text(
            json.dumps(summary, indent=2, default=repr) + "\n"))
        (out / PROGRESS_FILE).unlink(missing_ok=True)
    return to_table(rows, first)


def _per_point(rows: list[dict], points: list[dict], controllers) -> list[dict]:
    out = []
    for k, point in enumerate(points):
        for c in (point["controller"],) if "controller" in point else controllers:
            mine = [r for r in rows if r["point"] == k and r["controller"] == c]
            ok = [r for r in mine if not r["diverged"]]
            entry = {"point": k, **point, "controller": c, "runs": len(mine),
                     "diverged": len(mine) - len(ok)}
            for m in METRIC_NAMES:
                v = np.array([r[m] for r in ok])
                entry[m] = None if v.size == 0 else {"median": float(np.median(v)),
                                                     "mean": float(v.mean())}
            out.append(entry)
    return out

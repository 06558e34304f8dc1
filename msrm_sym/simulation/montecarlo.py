"""Monte Carlo over parametric uncertainty: independent factors in [1 - PU, 1 + PU] per
uncertain plant parameter (engine.UNCERTAIN_PARAMETERS), reproducible from one seed.

Each worker process builds the compiled simulation once and then runs only the fused chunks
and the Eq. 48 metrics per sample (no per-run result assembly), so 1,000 runs of the paper
scenario fit in seconds. Diverged runs (simulation/divergence.py: non-finite values, or a
curvature, bending-plane angle or rate beyond its scenario bound) are counted and reported
with their seeds, time and coordinate.

Workers die with the process that started them: on Linux the kernel sends them SIGTERM when
it dies, even by SIGKILL (prctl PR_SET_PDEATHSIG), elsewhere a watchdog thread polls the
parent pid; a SIGTERM to the parent terminates the pool before it exits. Outputs in ``out``
are written atomically (a temporary file, then os.replace), and the previous run's outputs
there are removed before any work starts, so a killed run never leaves files that look like
its own.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import time
import uuid
from pathlib import Path

import numpy as np

from ..analysis.metrics import error_metrics
from ..control.step import log_layout
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from .engine import SimulationDiverged, fused_rollout, plant_parameters, run_inputs
from .library import simulation_library
from .plant import record_layout
from .processes import die_with_parent, terminate_on_sigterm, write_atomically
from .scenario import load_scenario

#: The files a run writes into ``out`` (the previous run's are removed at the start).
OUTPUT_FILES: tuple[str, ...] = ("runs.csv", "montecarlo_iae.png", "montecarlo.json")

_WORKER: dict = {}


def _init_worker(scenario_kw: dict, parent: tuple[int, bool] | None = None) -> None:
    """Build this process's compiled simulation.

    In a pool worker, ``parent`` is (pid of the Monte Carlo process, whether it is also
    this worker's OS parent), and the worker first ties its life to that process. Never
    raises in a worker: a multiprocessing pool would restart a worker whose initializer
    fails, forever; the error is kept and raised by the first run instead, which reports it
    to the parent."""
    if parent is not None:
        # The parent's SIGTERM handler (terminate_on_sigterm) is inherited by fork: a
        # worker told to stop just stops.
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        die_with_parent(*parent)
    try:
        from ..runtime.compiled import load

        sc = load_scenario(**scenario_kw)
        nominal = RobotParams(n_modules=sc.n_modules)
        lib = simulation_library(Structure.of(nominal), sc.rk4_substeps, sc.impedance_form)
        _WORKER.update(sc=sc, nominal=nominal, handle=lib.handle("chunk"),
                       model=load(nominal), error=None)
    except Exception as exc:
        if parent is None:
            raise
        _WORKER["error"] = exc


def _one_run(args: tuple[str, int]) -> dict:
    if _WORKER.get("error") is not None:
        raise _WORKER["error"]
    controller, seed = args
    sc = _WORKER["sc"].with_overrides(controller=controller, uncertainty_mode="random",
                                      seed=seed)
    nominal, model = _WORKER["nominal"], _WORKER["model"]
    x0, st0, inputs = run_inputs(sc, nominal, model, plant_parameters(sc, nominal))
    try:
        rows, _ = fused_rollout(_WORKER["handle"], sc, x0, st0, inputs)
    except SimulationDiverged as exc:
        return {"controller": controller, "seed": seed, "diverged": True,
                "t_diverged": exc.t, "diverged_coordinate": exc.coordinate}
    lay, ll = record_layout(sc.n_modules), log_layout(sc.n_modules)
    err = rows[:, lay["q"]][:, 0::2] - rows[:, lay["log"]][:, ll["q_r"]][:, 0::2]
    m = error_metrics(rows[:, 0], err)["sum"]
    return {"controller": controller, "seed": seed, "diverged": False, **m}


def montecarlo(
    runs: int = 1000,
    pu: float = 0.25,
    controllers: tuple[str, ...] = ("absm", "sm", "pd"),
    seed: int = 0,
    workers: int | None = None,
    out: str | Path | None = None,
    progress: bool = True,
    scenario: str = "paper",
    **overrides,
) -> dict:
    """``runs`` random plants per controller (the same plants for every controller).

    Returns a summary (per controller: count, diverged, IAE/ITAE/ISE/RMSE median, mean, std,
    5 % and 95 % quantiles; a ``run_id``) and, with ``out``, writes ``runs.csv``,
    ``montecarlo_iae.png`` (box plot of IAE per controller) and, last, ``montecarlo.json``
    (the summary, with the same ``run_id``).
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    if not 0 <= pu < 1:
        raise ValueError(f"pu must be in [0, 1), got {pu}")
    workers = workers or min(2, os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    scenario_kw = dict(scenario=scenario, pu=pu, **overrides)
    load_scenario(**scenario_kw)  # validate before starting processes
    if out is not None:
        out = _prepare_out(Path(out))
    run_id = uuid.uuid4().hex
    seeds = np.random.SeedSequence(seed).generate_state(runs).tolist()
    jobs = [(c, s) for s in seeds for c in controllers]
    start = time.perf_counter()
    # Built here first: a build error surfaces in this process, once, and forked workers
    # inherit the loaded library instead of compiling it side by side.
    _init_worker(scenario_kw)
    results: list[dict] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc="monte carlo", unit="run")
    chunk = max(1, len(jobs) // (workers * 20))
    try:
        if workers == 1:
            for job in jobs:
                results.append(_one_run(job))
                if bar:
                    bar.update()
        else:
            context = multiprocessing.get_context()
            # fork and spawn make this process the workers' OS parent; forkserver does not.
            parent = (os.getpid(), context.get_start_method() in ("fork", "spawn"))
            with terminate_on_sigterm(), context.Pool(
                    workers, initializer=_init_worker,
                    initargs=(scenario_kw, parent)) as pool:  # on exit: terminate()
                for res in pool.imap(_one_run, jobs, chunksize=chunk):
                    results.append(res)
                    if bar:
                        bar.update()
    finally:
        if bar:
            bar.close()
    elapsed = time.perf_counter() - start
    summary = _summarise(results, controllers, runs, pu, seed, workers, elapsed)
    summary["run_id"] = run_id
    if out is not None:
        _write(out, summary, results, controllers)
    return summary


def _prepare_out(out: Path) -> Path:
    """Create ``out`` and remove a previous run's outputs, before any work starts."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name in OUTPUT_FILES:
            (out / name).unlink(missing_ok=True)
    except OSError as exc:
        raise ValueError(f"out: cannot use {out} as the output directory ({exc})") from None
    return out


def _summarise(results, controllers, runs, pu, seed, workers, elapsed) -> dict:
    summary = {"runs_per_controller": runs, "pu": pu, "seed": seed, "workers": workers,
               "seconds": elapsed, "runs_per_second": len(results) / elapsed,
               "controllers": {}}
    for c in controllers:
        mine = [r for r in results if r["controller"] == c]
        ok = [r for r in mine if not r["diverged"]]
        gone = [r for r in mine if r["diverged"]]
        coordinates = sorted({r["diverged_coordinate"] for r in gone})
        entry = {"count": len(mine), "diverged": len(gone),
                 "diverged_seeds": [r["seed"] for r in gone][:50],
                 "diverged_coordinates": {k: sum(r["diverged_coordinate"] == k for r in gone)
                                          for k in coordinates}}
        for m in ("IAE", "ITAE", "ISE", "RMSE"):
            v = np.array([r[m] for r in ok])
            entry[m] = None if v.size == 0 else {
                "median": float(np.median(v)), "mean": float(v.mean()), "std": float(v.std()),
                "q05": float(np.quantile(v, 0.05)), "q95": float(np.quantile(v, 0.95))}
        summary["controllers"][c] = entry
    return summary


def _write(out: Path, summary: dict, results: list[dict], controllers) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = ("controller", "seed", "diverged", "IAE", "ITAE", "ISE", "RMSE", "t_diverged",
            "diverged_coordinate")
    lines = [",".join(keys)] + [",".join(str(r.get(k, "")) for k in keys) for r in results]
    write_atomically(out / "runs.csv", lambda p: p.write_text("\n".join(lines) + "\n"))
    fig, ax = plt.subplots(figsize=(6, 4))
    data = [[r["IAE"] for r in results if r["controller"] == c and not r["diverged"]]
            for c in controllers]
    ax.boxplot(data)
    ax.set_xticks(range(1, len(controllers) + 1), [c.upper() for c in controllers])
    ax.set_yscale("log")
    div = ", ".join(f"{c.upper()}: {summary['controllers'][c]['diverged']}" for c in controllers)
    ax.set(ylabel="IAE of summed curvature error [s/m]",
           title=f"Monte Carlo, PU = {summary['pu']:.0%}, {summary['runs_per_controller']} "
                 f"plants\n(diverged: {div})")
    fig.tight_layout()
    write_atomically(out / "montecarlo_iae.png", lambda p: fig.savefig(p, dpi=110))
    plt.close(fig)
    # Last: a montecarlo.json in out means this run finished writing.
    write_atomically(out / "montecarlo.json",
                      lambda p: p.write_text(json.dumps(summary, indent=2) + "\n"))

"""Monte Carlo over parametric uncertainty: independent factors in [1 - PU, 1 + PU] per
uncertain plant parameter (engine.UNCERTAIN_PARAMETERS), reproducible from one seed.

Each worker process builds the compiled simulation once and then runs only the fused chunks
and the Eq. 48 metrics per sample (no per-run result assembly), so 1,000 runs of the paper
scenario fit in seconds. Diverged runs are counted and reported with their seeds.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import time
from pathlib import Path

import numpy as np

from ..analysis.metrics import error_metrics
from ..control.step import log_layout
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from .engine import SimulationDiverged, fused_rollout, plant_parameters, run_inputs
from .library import simulation_library
from .plant import record_layout
from .scenario import load_scenario

_WORKER: dict = {}


def _init_worker(scenario_kw: dict) -> None:
    from ..runtime.compiled import load

    sc = load_scenario(**scenario_kw)
    nominal = RobotParams(n_modules=sc.n_modules)
    lib = simulation_library(Structure.of(nominal), sc.rk4_substeps, sc.impedance_form)
    _WORKER.update(sc=sc, nominal=nominal, handle=lib.handle("chunk"), model=load(nominal))


def _one_run(args: tuple[str, int]) -> dict:
    controller, seed = args
    sc = _WORKER["sc"].with_overrides(controller=controller, uncertainty_mode="random",
                                      seed=seed)
    nominal, model = _WORKER["nominal"], _WORKER["model"]
    x0, st0, inputs = run_inputs(sc, nominal, model, plant_parameters(sc, nominal))
    try:
        rows, _ = fused_rollout(_WORKER["handle"], sc, x0, st0, inputs)
    except SimulationDiverged as exc:
        return {"controller": controller, "seed": seed, "diverged": True, "t": exc.t}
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
    5 % and 95 % quantiles) and, with ``out``, writes ``montecarlo.json``, ``runs.csv`` and
    ``montecarlo_iae.png`` (box plot of IAE per controller).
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
    seeds = np.random.SeedSequence(seed).generate_state(runs).tolist()
    jobs = [(c, s) for s in seeds for c in controllers]
    start = time.perf_counter()
    results: list[dict] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc="monte carlo", unit="run")
    chunk = max(1, len(jobs) // (workers * 20))
    if workers == 1:
        _init_worker(scenario_kw)
        for job in jobs:
            results.append(_one_run(job))
            if bar:
                bar.update()
    else:
        with cf.ProcessPoolExecutor(workers, initializer=_init_worker,
                                    initargs=(scenario_kw,)) as pool:
            for res in pool.map(_one_run, jobs, chunksize=chunk):
                results.append(res)
                if bar:
                    bar.update()
    if bar:
        bar.close()
    elapsed = time.perf_counter() - start
    summary = _summarise(results, controllers, runs, pu, seed, workers, elapsed)
    if out is not None:
        _write(Path(out), summary, results, controllers)
    return summary


def _summarise(results, controllers, runs, pu, seed, workers, elapsed) -> dict:
    summary = {"runs_per_controller": runs, "pu": pu, "seed": seed, "workers": workers,
               "seconds": elapsed, "runs_per_second": len(results) / elapsed,
               "controllers": {}}
    for c in controllers:
        mine = [r for r in results if r["controller"] == c]
        ok = [r for r in mine if not r["diverged"]]
        entry = {"count": len(mine), "diverged": len(mine) - len(ok),
                 "diverged_seeds": [r["seed"] for r in mine if r["diverged"]][:50]}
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

    out.mkdir(parents=True, exist_ok=True)
    (out / "montecarlo.json").write_text(json.dumps(summary, indent=2) + "\n")
    keys = ("controller", "seed", "diverged", "IAE", "ITAE", "ISE", "RMSE")
    lines = [",".join(keys)] + [",".join(str(r.get(k, "")) for k in keys) for r in results]
    (out / "runs.csv").write_text("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(6, 4))
    data = [[r["IAE"] for r in results if r["controller"] == c and not r["diverged"]]
            for c in controllers]
    ax.boxplot(data)
    ax.set_xticks(range(1, len(controllers) + 1), [c.upper() for c in controllers])
    ax.set_yscale("log")
    div = ", ".join(f"{c.upper()}: {summary['controllers'][c]['diverged']}" for c in controllers)
    ax.set(ylabel="IAE of summed curvature error [s/m]",
           title=f"Monte Carlo, PU = {summary['pu']:.0%}, {summary['runs_per_controller']} "
                 f"plants (diverged: {div})")
    fig.tight_layout()
    fig.savefig(out / "montecarlo_iae.png", dpi=110)
    plt.close(fig)

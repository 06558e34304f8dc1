"""Section 6: Monte Carlo throughput of the paper scenario (one process, a pool, montecarlo())."""

from __future__ import annotations

import concurrent.futures as cf
import time

from timing import Config, say, table


def _mc_one(seed: int) -> float:
    from msrm_sym.simulation import simulate

    r = simulate("paper", controller="absm", pu=0.25, uncertainty_mode="random", seed=seed)
    return float(r.final_state[0])


def _mc_warm() -> None:
    from msrm_sym.simulation import simulate

    simulate("paper", controller="absm", duration=0.01)


def section_montecarlo(cfg: Config) -> dict:
    runs = cfg.mc_runs
    seeds = list(range(runs))
    _mc_one(0)
    t0 = time.perf_counter()
    for s in seeds:
        _mc_one(s)
    seq = time.perf_counter() - t0
    t0 = time.perf_counter()
    with cf.ProcessPoolExecutor(2, initializer=_mc_warm) as pool:
        list(pool.map(_mc_one, [0, 1]))  # both workers warm
        t2 = time.perf_counter()
        list(pool.map(_mc_one, seeds))
        t3 = time.perf_counter()
    rows = [["simulate() loop, 1 process", runs, runs / seq, ""],
            ["simulate() in ProcessPoolExecutor(2), warm", runs, runs / (t3 - t2),
             f"pool start + warm-up {t2 - t0:.2f} s"]]
    res = {"runs": runs, "simulate_1_process_runs_per_s": runs / seq,
           "simulate_pool2_runs_per_s": runs / (t3 - t2), "pool_start_s": t2 - t0}
    try:
        from msrm_sym.simulation.montecarlo import montecarlo
    except ImportError as exc:
        res["montecarlo"] = f"not available: {exc}"
        say("   msrm_sym.simulation.montecarlo: not available")
    else:
        for workers in (1, 2):
            try:
                t0 = time.perf_counter()
                summary = montecarlo(runs=runs * 2, pu=0.25, controllers=("absm",),
                                     workers=workers, progress=False)
                wall = time.perf_counter() - t0
            except Exception as exc:  # an API in flux must not sink the benchmark
                res[f"montecarlo_{workers}"] = f"failed: {type(exc).__name__}: {exc}"
                rows.append([f"montecarlo(workers={workers})", runs * 2, None, str(exc)[:60]])
                continue
            rps = summary.get("runs_per_second", runs * 2 / wall)
            res[f"montecarlo_{workers}_runs_per_s"] = rps
            rows.append([f"montecarlo(workers={workers}) incl. start", runs * 2, rps,
                         f"wall {wall:.2f} s"])
    say(table(rows, ["path (ABSM, paper 10 s, PU 25 % random)", "runs", "runs/s", "note"],
              "6. Monte Carlo throughput (2 cores, shared)"))
    return res

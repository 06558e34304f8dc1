"""Section 6: Monte Carlo throughput of the paper scenario (one process, a pool, montecarlo())."""

from __future__ import annotations

import concurrent.futures as cf
import time

from timing import HERE, Config, compare, say, table


def _mc_one(seed: int) -> float:
    from msrm_sym.simulation import simulate

    r = simulate("paper", controller="absm", pu=0.25, uncertainty_mode="random", seed=seed)
    return float(r.final_state[0])


def _mc_warm() -> None:
    from msrm_sym.simulation import simulate

    simulate("paper", controller="absm", duration=0.01)


def _batched_rows(runs: int) -> dict:
    """The same runs through library.batched_rollout (issue 17 item 2): several plants per
    compiled call in lock-step, records kept; against one fused chunk call per plant."""
    import numpy as np

    import msrm_sym as ms
    from msrm_sym.simulation import engine
    from msrm_sym.simulation.library import CHUNK_TICKS, batched_rollout, simulation_library
    from msrm_sym.simulation.scenario import load_scenario
    from msrm_sym.symbolic.model_functions import Structure

    nominal = ms.RobotParams()
    model = ms.load(nominal)
    z0s, rows = [], []
    for seed in range(runs):
        sc = load_scenario("paper", controller="absm", pu=0.25, uncertainty_mode="random",
                           seed=seed)
        x0, st0, inputs = engine.run_inputs(sc, nominal, model,
                                            engine.plant_parameters(sc, nominal))
        z0s.append(np.concatenate([[0.0], x0, st0]))
        rows.append(inputs)
    z0 = np.array(z0s)
    inputs = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    batch = batched_rollout(Structure(), sc.rk4_substeps, sc.impedance_form)
    batch.run(z0[:1], {k: v[:1] for k, v in inputs.items()}, 1)
    h = simulation_library(Structure(), sc.rk4_substeps, sc.impedance_form).handle("chunk")

    def single():
        for p in range(runs):
            for name in batch.input_names:
                h.set(name, inputs[name][p])
            h["z"][:] = z0[p]
            for _ in range(sc.n_ticks // CHUNK_TICKS):
                h()
                h["z"][:] = h["z_next"][:, -1]

    t = compare({"batched": lambda: batch.run(z0, inputs, sc.n_ticks),
                 "single": single}, 3, target_s=None)
    return {"batched_lanes": batch.lanes,
            "batched_1_process_runs_per_s": runs / t["batched"].median,
            "single_chunks_1_process_runs_per_s": runs / t["single"].median,
            "batched_speedup_vs_single": t["single"].median / t["batched"].median}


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
    batched = _batched_rows(runs)
    res.update(batched)
    rows.append([f"batched_rollout ({batched['batched_lanes']} plants per call), 1 process",
                 runs, batched["batched_1_process_runs_per_s"],
                 f"{batched['batched_speedup_vs_single']:.2f}x one fused chunk per plant (C)"])
    try:
        from msrm_sym.simulation.montecarlo import montecarlo
    except ImportError as exc:
        res["montecarlo"] = f"not available: {exc}"
        say("   msrm_sym.simulation.montecarlo: not available")
    else:
        # Issue 17 item 2: the study runner with the batched rollout (default) against one
        # rollout per run (lanes=1), interleaved, each on 1 and 2 workers.
        for workers in (1, 2):
            for lanes in (1, None):
                label = "batched" if lanes is None else "single"
                try:
                    t0 = time.perf_counter()
                    summary = montecarlo(runs=runs * 2, pu=0.25, controllers=("absm",),
                                         workers=workers, progress=False, lanes=lanes)
                    wall = time.perf_counter() - t0
                except Exception as exc:  # an API in flux must not sink the benchmark
                    res[f"montecarlo_{workers}_{label}"] = f"failed: {type(exc).__name__}: {exc}"
                    rows.append([f"montecarlo(workers={workers}, {label})", runs * 2, None,
                                 str(exc)[:60]])
                    continue
                rps = summary.get("runs_per_second", runs * 2 / wall)
                key = (f"montecarlo_{workers}_runs_per_s" if lanes is None
                       else f"montecarlo_{workers}_single_runs_per_s")
                res[key] = rps
                res[key.replace("_runs_per_s", "_runs_per_s_per_core")] = rps / workers
                rows.append([f"montecarlo(workers={workers}, {label}) incl. start", runs * 2,
                             rps, f"{rps / workers:.1f} runs/s per core, wall {wall:.2f} s"])
        for workers in (1, 2):
            b, s1 = (res.get(f"montecarlo_{workers}_runs_per_s"),
                     res.get(f"montecarlo_{workers}_single_runs_per_s"))
            if isinstance(b, float) and isinstance(s1, float):
                res[f"montecarlo_{workers}_batched_vs_single"] = b / s1
                say(f"   montecarlo, {workers} worker(s): batched {b:.1f} runs/s, single "
                    f"{s1:.1f} runs/s: {b / s1:.2f}x")
    say(table(rows, ["path (ABSM, paper 10 s, PU 25 % random)", "runs", "runs/s", "note"],
              "6. Monte Carlo throughput (2 cores, shared)"))
    return res


def _profile_child(runs: int) -> None:
    """In a fresh process (no profiler, pool or thread of the earlier sections around): the
    cProfile table of a 1-worker batched Monte Carlo, printed."""
    import cProfile
    import pstats

    from msrm_sym.analysis.studies import montecarlo

    montecarlo(runs=9, controllers=("absm",), workers=1, progress=False, duration=0.1)
    prof = cProfile.Profile()
    prof.enable()
    montecarlo(runs=runs, pu=0.25, controllers=("absm",), workers=1, progress=False)
    prof.disable()
    pstats.Stats(prof).sort_stats("tottime").print_stats(8)


def montecarlo_profile(runs: int = 64) -> list[str]:
    """Where a 1-worker batched Monte Carlo's time goes (cProfile, top entries by own time,
    measured in a child process): printed when the runs/s target is missed."""
    import subprocess
    import sys

    code = (f"import sys; sys.path.insert(0, {str(HERE)!r}); "
            f"from bench_montecarlo import _profile_child; _profile_child({runs})")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=False).stdout
    lines = [ln for ln in out.splitlines() if ln.strip()][-9:]
    say(f"   Monte Carlo, 1 worker, {runs} paper runs batched: own time by function "
        "(BatchedRollout.run holds the batched C, msrm_simb_run)")
    for ln in lines or ["(the profiling child printed nothing)"]:
        say("     " + ln)
    return lines

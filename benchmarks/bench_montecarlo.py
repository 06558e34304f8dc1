"""Section 6: Monte Carlo throughput of the paper scenario (one process, a pool, montecarlo())."""

from __future__ import annotations

import concurrent.futures as cf
import math
import time

from baseline import (
    BASELINE_COMMIT,
    ISSUE_MONTECARLO_RUNS_PER_S,
    ISSUE_MONTECARLO_TARGET,
    WANTED_MONTECARLO_SPEEDUP,
    baseline_montecarlo,
)
from timing import HERE, Config, compare, say, table


def _mc_one(seed: int) -> float:
    from msrm_sym.simulation import simulate

    r = simulate("paper", controller="absm", pu=0.25, uncertainty_mode="random", seed=seed)
    return float(r.final_state[0])


def _mc_warm() -> None:
    from msrm_sym.simulation import simulate
    from msrm_sym.simulation.processes import single_threaded

    single_threaded()  # one thread per worker, as the study pool's
    simulate("paper", controller="absm", duration=0.01)


def _batched_rows(runs: int) -> dict:
    """The same runs through library.batched_rollout (issue 17 item 2): several plants per
    compiled call in lock-step, records kept; against one fused chunk call per plant."""
    import numpy as np

    import msrm_sym as ms
    from msrm_sym.simulation import run_inputs as engine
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
    batch = batched_rollout(Structure(), sc.run.rk4_substeps, sc.impedance.form)
    batch.run(z0[:1], {k: v[:1] for k, v in inputs.items()}, 1)
    # the other lane count of the two instruction-set defaults (4: AVX2, 8: AVX-512)
    other = batched_rollout(Structure(), sc.run.rk4_substeps, sc.impedance.form,
                            lanes=other_lanes(batch.lanes))
    other.run(z0[:1], {k: v[:1] for k, v in inputs.items()}, 1)
    h = simulation_library(Structure(), sc.run.rk4_substeps, sc.impedance.form).handle("chunk")

    def single():
        for p in range(runs):
            for name in batch.input_names:
                h.set(name, inputs[name][p])
            h["z"][:] = z0[p]
            for _ in range(sc.n_ticks // CHUNK_TICKS):
                h()
                h["z"][:] = h["z_next"][:, -1]

    from msrm_sym.simulation.engines.batched import study_columns

    columns = study_columns(sc.n_modules)
    t = compare({"batched": lambda: batch.run(z0, inputs, sc.n_ticks),
                 "columns": lambda: batch.run_columns(z0, inputs, sc.n_ticks, columns),
                 "columns, other lanes": lambda: other.run_columns(z0, inputs, sc.n_ticks,
                                                                   columns),
                 "single": single}, 3, target_s=None)
    a, b = batch.run_columns(z0, inputs, sc.n_ticks, columns), other.run_columns(
        z0, inputs, sc.n_ticks, columns)
    if not all(np.array_equal(x, y, equal_nan=True) for x, y in zip(a, b)):
        raise AssertionError(f"{batch.lanes} and {other.lanes} lanes differ")
    return {"batched_lanes": batch.lanes, "other_lanes": other.lanes,
            "batched_columns_other_lanes_1_process_runs_per_s":
                runs / t["columns, other lanes"].min,
            "batched_lanes_vs_other_lanes": t["columns, other lanes"].min / t["columns"].min,
            "batched_1_process_runs_per_s": runs / t["batched"].min,
            "batched_columns_1_process_runs_per_s": runs / t["columns"].min,
            "single_chunks_1_process_runs_per_s": runs / t["single"].min,
            "batched_speedup_vs_single": t["single"].min / t["batched"].min,
            "batched_columns_speedup_vs_single": t["single"].min / t["columns"].min}


def other_lanes(lanes: int) -> int:
    """The other of the two instruction-set lane counts: 8 for 4, else 4."""
    return 8 if lanes == 4 else 4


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
                 f"{batched['batched_speedup_vs_single']:.2f}x one fused chunk per plant (C, "
                 "whole records)"])
    rows.append(["  run_columns (t, q, qd, q_r kept, as a study)", runs,
                 batched["batched_columns_1_process_runs_per_s"],
                 f"{batched['batched_columns_speedup_vs_single']:.2f}x one fused chunk per "
                 "plant"])
    rows.append([f"  the same with {batched['other_lanes']} lanes", runs,
                 batched["batched_columns_other_lanes_1_process_runs_per_s"],
                 f"the default {batched['batched_lanes']} lanes run "
                 f"{batched['batched_lanes_vs_other_lanes']:.2f}x its runs/s (identical rows)"])
    try:
        from msrm_sym.analysis.studies import montecarlo  # noqa: F401
    except ImportError as exc:
        res["montecarlo"] = f"not available: {exc}"
        say("   msrm_sym.analysis.studies.montecarlo: not available")
    else:
        res.update(_studies(runs * 2, 2 if cfg.quick else 3, rows))
    say(table(rows, ["path (ABSM, paper 10 s, PU 25 % random)", "runs", "runs/s", "note"],
              "6. Monte Carlo throughput (2 cores, shared)"))
    return res


def _study_cpu(runs: int, workers: int, lanes: int | None) -> tuple[float, float, dict]:
    """One montecarlo(): (wall [s], CPU [s] of this process and its reaped workers, its
    summary)."""
    import os

    from msrm_sym.analysis.studies import montecarlo

    c0, t0 = os.times(), time.perf_counter()
    summary = montecarlo(runs=runs, pu=0.25, controllers=("absm",), workers=workers,
                         progress=False, lanes=lanes)
    wall, c1 = time.perf_counter() - t0, os.times()
    cpu = sum(getattr(c1, k) - getattr(c0, k)
              for k in ("user", "system", "children_user", "children_system"))
    return wall, cpu, summary


def tick_share(runs: int) -> dict:
    """A 1-worker batched study with its batched C calls timed (CPU time): the share of the
    study in the tick, and the C and the rest per run [ms]."""
    from msrm_sym.simulation import library

    spent = [0.0]
    real = library.BatchedRollout.run_columns

    def timed(self, *args, **kwargs):
        c_call = self._run_columns

        def counted(*a):
            t = time.process_time()
            try:
                return c_call(*a)
            finally:
                spent[0] += time.process_time() - t

        self._run_columns = counted
        try:
            return real(self, *args, **kwargs)
        finally:
            self._run_columns = c_call

    library.BatchedRollout.run_columns = timed
    try:
        best = None
        for _ in range(3):
            spent[0] = 0.0
            t = time.process_time()
            _study_cpu(runs, 1, None)
            total = time.process_time() - t
            if best is None or total < best[0]:
                best = (total, spent[0])
    finally:
        library.BatchedRollout.run_columns = real
    total, c = best
    return {"tick_share": c / total, "tick_ms_per_run": 1e3 * c / runs,
            "rest_ms_per_run": 1e3 * (total - c) / runs}


def _studies(runs: int, repeats: int, rows: list) -> dict:
    """Issue 17 item 2: montecarlo() with the batched rollout (default) and one rollout per
    run (lanes=1), each on 1 and 2 workers, interleaved over ``repeats`` rounds; the
    fastest round of each (process start included), and its runs per CPU second (what one
    free core does: the machine is shared)."""
    import os

    from msrm_sym.simulation.library import BATCH_LANES

    res: dict = {"default_lanes": BATCH_LANES, "other_lanes": other_lanes(BATCH_LANES)}
    variants = [(w, lanes) for w in (1, 2) for lanes in (None, 1)] + [
        (1, other_lanes(BATCH_LANES)), (2, "baseline")]
    best: dict = {}
    for r in range(repeats):
        turn = r % len(variants)
        for w, lanes in variants[turn:] + variants[:turn]:
            if lanes == "baseline":  # issue 17's starting code, in a child process
                wall = baseline_montecarlo(runs, w)
                if isinstance(wall, str):
                    res["baseline_skipped"] = wall
                elif wall < best.get((w, lanes), (math.inf,))[0]:
                    best[(w, lanes)] = (wall, math.nan)
                continue
            try:
                wall, cpu, _ = _study_cpu(runs, w, lanes)
            except Exception as exc:  # an API in flux must not sink the benchmark
                res[f"montecarlo_{w}_{lanes}"] = f"failed: {type(exc).__name__}: {exc}"
                continue
            if (w, lanes) not in best or wall < best[(w, lanes)][0]:
                best[(w, lanes)] = (wall, cpu)
    baseline = best.pop((2, "baseline"), None)
    for (w, lanes), (wall, cpu) in sorted(best.items(), key=lambda kv: (kv[0][0],
                                                                      kv[0][1] or 0)):
        label = ("batched" if lanes is None else "single" if lanes == 1
                 else f"batched, {lanes} lanes")
        key = (f"montecarlo_{w}_runs_per_s" if lanes is None
               else f"montecarlo_{w}_single_runs_per_s" if lanes == 1
               else f"montecarlo_{w}_lanes_{lanes}_runs_per_s")
        res[key] = runs / wall
        res[key.replace("_runs_per_s", "_runs_per_s_per_core")] = runs / wall / w
        res[key.replace("_runs_per_s", "_runs_per_cpu_s")] = runs / cpu
        rows.append([f"montecarlo(workers={w}, {label}) incl. start", runs, runs / wall,
                     f"{runs / cpu:.1f} runs per CPU s, wall {wall:.2f} s"])
    for w in (1, 2):
        b, s1 = (res.get(f"montecarlo_{w}_runs_per_s"),
                 res.get(f"montecarlo_{w}_single_runs_per_s"))
        if isinstance(b, float) and isinstance(s1, float):
            res[f"montecarlo_{w}_batched_vs_single"] = b / s1
            say(f"   montecarlo, {w} worker(s): batched {b:.1f} runs/s, single {s1:.1f} "
                f"runs/s: {b / s1:.2f}x")
    other = res.get(f"montecarlo_1_lanes_{res['other_lanes']}_runs_per_cpu_s")
    if isinstance(other, float) and "montecarlo_1_runs_per_cpu_s" in res:
        res["montecarlo_1_default_vs_other_lanes_cpu"] = \
            res["montecarlo_1_runs_per_cpu_s"] / other
        say(f"   montecarlo, 1 worker, runs per CPU second: {BATCH_LANES} lanes (the default "
            f"here) {res['montecarlo_1_runs_per_cpu_s']:.1f}, {res['other_lanes']} lanes "
            f"{other:.1f}: {res['montecarlo_1_default_vs_other_lanes_cpu']:.2f}x")
    if "montecarlo_1_runs_per_cpu_s" in res and "montecarlo_1_single_runs_per_cpu_s" in res:
        res["montecarlo_1_batched_vs_single_cpu"] = (
            res["montecarlo_1_runs_per_cpu_s"] / res["montecarlo_1_single_runs_per_cpu_s"])
    one, two = res.get("montecarlo_1_runs_per_s"), res.get("montecarlo_2_runs_per_s")
    if isinstance(one, float) and isinstance(two, float):
        res["montecarlo_2_vs_1_workers"] = two / one
        cpu2 = res["montecarlo_2_runs_per_cpu_s"]
        res["montecarlo_2_cores_free_estimate_runs_per_s"] = 2 * cpu2
        say(f"   2 workers / 1: {two / one:.2f}x wall (load average "
            f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores); by CPU time 2 free "
            f"cores would run {2 * cpu2:.0f} runs/s")
    if baseline is not None and isinstance(two, float):
        rate = runs / baseline[0]
        res["montecarlo_2_baseline_runs_per_s"] = rate
        res["montecarlo_speedup_vs_issue_baseline"] = two / rate
        rows.append([f"issue 17's baseline (commit {BASELINE_COMMIT[:7]}), montecarlo("
                     "workers=2) incl. start", runs, rate, "its own code, in a child process"])
        then = ISSUE_MONTECARLO_RUNS_PER_S
        say(f"   Side by side with issue 17's baseline (benchmarks/baseline.py): its "
            f"montecarlo() on 2 workers runs {rate:.1f} runs/s in these rounds, "
            f"{rate / then:.2f} of the ~{then:g} the issue measured; today's runs "
            f"{two / rate:.2f}x as many; the {ISSUE_MONTECARLO_TARGET:g} runs/s target is "
            f"{WANTED_MONTECARLO_SPEEDUP:.2f}x.")
    elif "baseline_skipped" in res:
        say(f"   Issue 17's baseline not run: {res['baseline_skipped']}.")
    try:
        res.update(tick_share(runs))
    except Exception as exc:  # noqa: BLE001 - the share is a diagnosis, not a result
        res["tick_share"] = f"failed: {type(exc).__name__}: {exc}"
    else:
        say(f"   1 worker, batched: {100 * res['tick_share']:.0f} % of the CPU time in the "
            f"batched tick ({res['tick_ms_per_run']:.2f} ms per run), "
            f"{res['rest_ms_per_run']:.2f} ms per run around it")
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
        "(BatchedRollout.run_columns holds the batched C, msrm_simb_run_columns)")
    for ln in lines or ["(the profiling child printed nothing)"]:
        say("     " + ln)
    return lines

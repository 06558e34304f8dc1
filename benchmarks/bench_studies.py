"""Section 9: study throughput by backend: processes, Dask LocalCluster with 1 and 2 workers.

One Monte Carlo study of the paper scenario (ABSM, 10 s, PU 25 % random plants) per backend,
batch size chosen by the runner. Reported per backend: runs/s over the execution phase (first
batch handed out to last result; the pool or cluster start is listed apart), and the
scheduling overhead: the share of the workers' time not spent computing runs,
1 - sum(batch compute time) / (workers x execution time), which holds task dispatch, result
transfer and the idle tail. The Dask per-task round trip (no-op tasks) is measured too, and
set against the mean batch time.

Standalone: ``.venv/bin/python benchmarks/bench_studies.py [--quick]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from timing import Config, say, table  # noqa: E402


def _dask_round_trip(workers: int, tasks: int = 200) -> float | None:
    """Seconds per no-op task (submit to result) on a LocalCluster of ``workers``."""
    from msrm_sym.analysis.studies.backends import dask_client

    with dask_client(workers, None) as client:
        client.gather(client.map(abs, range(workers), pure=False))  # warm
        t0 = time.perf_counter()
        client.gather(client.map(abs, range(tasks), pure=False))
        return (time.perf_counter() - t0) / tasks


def section_studies(cfg: Config) -> dict:
    from msrm_sym.analysis.studies import montecarlo

    runs = 2 * cfg.mc_runs  # 48 quick, 200 full
    cores = os.cpu_count() or 1
    configs = [("processes", cores), ("dask", 1), ("dask", 2)]
    rows, res = [], {"runs": runs, "cores": cores}
    montecarlo(runs=1, controllers=("absm",), workers=1, progress=False)  # library built
    for backend, workers in configs:
        name = f"{backend}({workers})"
        try:
            t0 = time.perf_counter()
            s = montecarlo(runs=runs, pu=0.25, controllers=("absm",), seed=1,
                           backend=backend, workers=workers, progress=False)["stats"]
            wall = time.perf_counter() - t0
        except Exception as exc:  # a missing extra must not sink the benchmark
            res[name] = f"failed: {type(exc).__name__}: {exc}"
            rows.append([name, runs, None, None, None, str(exc)[:50]])
            continue
        rps = (s["executed"] - 1) / s["execute_seconds"]  # the first run is the probe
        batch_s = s["compute_seconds"] / max(1, s["batches"])
        res[name] = {"runs_per_s": rps, "overhead_pct": 100 * (s["overhead"] or 0.0),
                     "batch_size": s["batch_size"], "batches": s["batches"],
                     "mean_batch_s": batch_s, "start_s": s["start_seconds"], "wall_s": wall}
        rows.append([name, runs, rps, 100 * (s["overhead"] or 0.0), s["batch_size"],
                     f"start {s['start_seconds']:.2f} s, wall {wall:.2f} s, "
                     f"batch {batch_s * 1e3:.0f} ms"])
    try:
        rt = _dask_round_trip(1)
    except Exception as exc:
        res["dask_round_trip"] = f"failed: {type(exc).__name__}: {exc}"
    else:
        batch_s = res.get("dask(1)", {}).get("mean_batch_s") if isinstance(
            res.get("dask(1)"), dict) else None
        res["dask_round_trip_ms"] = rt * 1e3
        pct = None if not batch_s else 100 * rt / batch_s
        res["dask_round_trip_pct_of_batch"] = pct
        rows.append(["dask no-op task round trip", 200, 1 / rt, pct, 1,
                     f"{rt * 1e3:.2f} ms per task = % of a dask(1) batch"])
    say(table(rows, ["backend(workers)", "runs", "runs/s", "overhead % (idle tail incl.)",
                     "batch", "note"],
              f"9. Study backends (ABSM, paper 10 s, PU 25 %; {cores} cores, shared)"))
    return res


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    section_studies(Config(parser.parse_args().quick))

"""msrm_sym benchmarks: ``make bench`` (full) and ``make bench-quick`` (``--quick``).

The entry point: runs the sections, prints the targets table, writes results.json. Sections
(one module each; benchmarks/README.md explains every row):

1. ``bench_micro``: per-call cost of mass_matrix / forward_dynamics: CasADi interpreter,
   casadi.external, runtime method (checked / check=False), runtime handle, the C alone;
2. ``bench_paper``: the paper scenario (ABSM, 10 s at 1 kHz): fused, Python loop, interpreter;
3. ``bench_peers``: inverse-dynamics PD closed loop (plant != controller model): msrm_sym vs
   SymPy+numpy vs PyDy+Cython (RK4, odeint) vs JAX (jit, vmap);
4. ``bench_setup``: set-up cost (derive, generate, compile) for n = 2;
5. ``bench_scaling``: scaling with the number of modules n (codegen, operations, time per tick);
6. ``bench_montecarlo``: Monte Carlo throughput; 7. ``bench_firmware``: firmware footprint;
8. ``bench_pil``: processor in the loop: instructions per controller step, real-time factor;
9. ``bench_studies``: study backends (processes, Dask 1 and 2 workers): runs/s, overhead.

Timings are medians of interleaved repeats in one process (the machine is shared and noisy);
ratios are printed beside them. Writes benchmarks/results.json and benchmarks/scaling.png.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from baseline import WANTED_MONTECARLO_SPEEDUP, WANTED_SPEEDUP  # noqa: E402
from bench_firmware import section_firmware  # noqa: E402
from bench_micro import section_micro  # noqa: E402
from bench_montecarlo import montecarlo_profile, section_montecarlo  # noqa: E402
from bench_paper import (  # noqa: E402
    engine_profile,
    fma_profile,
    paper_breakdown,
    python_loop_estimate,
    section_paper,
)
from bench_peers import peer_breakdown, section_peers  # noqa: E402
from bench_pil import section_pil  # noqa: E402
from bench_scaling import section_scaling  # noqa: E402
from bench_setup import child_codegen, section_setup  # noqa: E402
from bench_studies import section_studies  # noqa: E402
from timing import HERE, ROOT, Config, say, table  # noqa: E402

import msrm_sym as ms  # noqa: E402

#: Targets (ISSUE brief): name -> (threshold, "max" | "min", unit). The paper run's two
#: are judged on CPU-time minima over interleaved rounds, as issue 17 measured them.
TARGETS = {
    "paper_fused_ms": (15.0, "max", "ms"),
    # Issue 30: the same run with the FMA flavour (simulate(flavour="fma")), CPU-time minimum;
    # the default flavour's is the row above, from the same rounds.
    "paper_fused_fma_ms": (15.0, "max", "ms"),
    "python_extra_us_per_tick": (3.0, "max", "us"),
    # The 15 ms side by side (benchmarks/baseline.py): fused simulate() against the chunks of
    # the code issue 17 started from, which it measured at 2.65 us of C per tick.
    "paper_speedup_vs_issue_baseline": (round(WANTED_SPEEDUP, 2), "min", "x"),
    "paper_ops_vs_lower_bound": (1.25, "max", "x"),
    # Like for like (issue 17): the PD loop as one SX graph with two parameter inputs, where
    # controller and plant each evaluate M and h, as with model mismatch (predicated C, as
    # the fused engine's chunks); the CasADi-C, MX-calls and SX-shared rows are printed only.
    "pd_speedup_vs_pydy_rk4": (40.0, "min", "x"),
    "pd_speedup_vs_pydy_odeint": (3.0, "min", "x"),
    "pd_speedup_vs_sympy_rk4": (300.0, "min", "x"),
    # Against the closed-form JAX peer (SymPy-derived M, h lambdified into JAX, kappa-safe;
    # peer_jax.py), issue 30's targets; the autodiff-built peer's ratios are printed only.
    "pd_speedup_vs_jax_jit": (8.0, "min", "x"),
    "pd_batch_speedup_vs_jax_vmap": (4.0, "min", "x"),
    "montecarlo_runs_per_s_2_cores": (150.0, "min", "runs/s"),
    # Issue 30: a 1-worker batched study per CPU second (what one free core does) and
    # against the same study with lanes=1, in the same rounds.
    "montecarlo_runs_per_cpu_s": (100.0, "min", "runs/CPU s"),
    "montecarlo_batched_vs_lanes1": (2.0, "min", "x"),
    # The 150 runs/s side by side: today's montecarlo() on 2 workers against that of the code
    # issue 17 started from (55-60 runs/s when it measured), in the same rounds.
    "montecarlo_speedup_vs_issue_baseline": (round(WANTED_MONTECARLO_SPEEDUP, 2), "min", "x"),
    # Issue 17 item 4: a single-state numpy method call (forward_dynamics, the slower one).
    "method_unchecked_us": (1.5, "max", "us"),
    "method_checked_us": (3.0, "max", "us"),
    "setup_n2_s": (15.0, "max", "s"),
}


#: The section that measures each target (by name prefix).
TARGET_SECTIONS = {"paper_": "paper", "python_": "paper", "pd_": "peers",
                   "montecarlo_": "montecarlo", "method_": "micro", "setup_": "setup"}


def evaluate_targets(measured: dict, ran: set[str] | None = None,
                     reasons: dict[str, str] | None = None) -> list[dict]:
    """The targets table: each target's measured value against its limit, printed.
    ``reasons``: why a target that ran was not measured (default: its peer is missing)."""
    out, rows = [], []
    for key, (limit, kind, unit) in TARGETS.items():
        value = measured.get(key)
        if value is None:  # a peer that is not installed (JAX), or a section not run
            section = next(v for k, v in TARGET_SECTIONS.items() if key.startswith(k))
            why = (reasons or {}).get(key, "peer not installed") \
                if ran is None or section in ran else f"section {section} not run"
            rows.append([key, f"{'<=' if kind == 'max' else '>='} {limit:g} {unit}",
                         "not measured", "SKIPPED", why])
            out.append({"target": key, "limit": limit, "kind": kind, "unit": unit,
                        "measured": None, "met": None, "margin": "not measured"})
            continue
        met = value <= limit if kind == "max" else value >= limit
        if kind == "max":
            margin = f"{value / limit:.2f}x the limit" if not met else \
                f"{(1 - value / limit):.0%} under"
        else:
            margin = f"{value / limit:.2f}x the target" if not met else \
                f"{value / limit - 1:.0%} over"
        out.append({"target": key, "limit": limit, "kind": kind, "unit": unit,
                    "measured": value, "met": met, "margin": margin})
        rows.append([key, f"{'<=' if kind == 'max' else '>='} {limit:g} {unit}",
                     f"{value:.3g} {unit}", "met" if met else "MISSED", margin])
    say(table(rows, ["target", "wanted", "measured", "", "by"], "Targets"))
    return out


#: The instruction-set flags of /proc/cpuinfo that results.json records (the batched lanes
#: and the compiler's -march=native depend on them).
ISA_FLAGS = ("avx2", "avx512f", "fma")


def cpu_description() -> dict:
    """CPU model, the :data:`ISA_FLAGS` (True / False; None where /proc/cpuinfo is not
    readable), the cores this process may use and the load average now."""
    cpu_model, flags = "", None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key = line.split(":", 1)[0].strip()
            if key == "model name" and not cpu_model:
                cpu_model = line.split(":", 1)[1].strip()
            elif key == "flags" and flags is None:
                flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {"cpu_model": cpu_model,
            "isa": {f: (None if flags is None else f in flags) for f in ISA_FLAGS},
            "cpu_count": os.cpu_count(), "cpus_usable": usable,
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def isa_text(isa: dict) -> str:
    """'AVX2 + FMA, no AVX-512' and the like, from :func:`cpu_description`'s ``isa``."""
    if any(v is None for v in isa.values()):
        return "instruction sets unknown"
    have = [n for f, n in (("avx2", "AVX2"), ("fma", "FMA"), ("avx512f", "AVX-512F"))
            if isa[f]]
    return " + ".join(have or ["no AVX2"]) + ("" if isa["avx512f"] else ", no AVX-512")


def machine_info() -> dict:
    cpu = cpu_description()
    versions = {}
    for mod in ("numpy", "sympy", "scipy", "pydy", "Cython", "matplotlib"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    cc = subprocess.run(["cc", "--version"], capture_output=True, text=True, check=False)
    from msrm_sym.simulation.library import BATCH_LANES

    return {"processor": platform.processor(), "cpu_model": cpu["cpu_model"],
            "isa": cpu["isa"], "cpu_count": cpu["cpu_count"], "cpus_usable": cpu["cpus_usable"],
            "load_average_start": cpu["load_average"], "batch_lanes": BATCH_LANES,
            "platform": platform.platform(),
            "python": platform.python_version(), "casadi": ca.__version__,
            "msrm_sym": ms.__version__, "compiler": cc.stdout.splitlines()[0] if cc.stdout
            else None, **versions}


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items() if not str(k).startswith("_")}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _missing(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is None


def targets_measured(results: dict) -> dict:
    """The measured value of every target from the sections that ran (None: not run)."""
    paper, peers = results.get("paper", {}), results.get("peers", {})
    mc, micro = results.get("montecarlo", {}), results.get("micro")
    measured = {
        # CPU-time minima, as issue 17 measured (section 2 prints the wall medians too)
        "paper_fused_ms": paper.get("fused_cpu_min_ms"),
        "paper_fused_fma_ms": paper.get("fused_fma_cpu_min_ms"),
        "python_extra_us_per_tick": paper.get("python_extra_cpu_us_per_tick"),
        "paper_speedup_vs_issue_baseline": paper.get("speedup_vs_issue_baseline"),
        "paper_ops_vs_lower_bound": paper.get("ops_vs_lower_bound"),
        **{key: peers.get(key) for key in (
            "pd_speedup_vs_pydy_rk4", "pd_speedup_vs_pydy_odeint", "pd_speedup_vs_sympy_rk4",
            "pd_speedup_vs_jax_jit", "pd_batch_speedup_vs_jax_vmap")},
        "montecarlo_runs_per_s_2_cores": mc.get(
            "montecarlo_2_runs_per_s", mc.get("simulate_pool2_runs_per_s")),
        "montecarlo_speedup_vs_issue_baseline": mc.get("montecarlo_speedup_vs_issue_baseline"),
        "montecarlo_runs_per_cpu_s": mc.get("montecarlo_1_runs_per_cpu_s"),
        "montecarlo_batched_vs_lanes1": mc.get("montecarlo_1_batched_vs_single_cpu"),
        "setup_n2_s": results["setup"]["msrm_sym"]["total_s"] if "setup" in results else None,
        "method_unchecked_us": None, "method_checked_us": None,
    }
    if micro is not None:
        measured["method_unchecked_us"] = max(micro[f]["method check=False"]["us"]
                                              for f in ("mass_matrix", "forward_dynamics"))
        measured["method_checked_us"] = max(micro[f]["method"]["us"]
                                            for f in ("mass_matrix", "forward_dynamics"))
    return measured


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats, n up to 3 (about a minute or two)")
    parser.add_argument("--out", default=str(HERE / "results.json"), help="results JSON")
    parser.add_argument("--sections", default=None,
                        help="comma-separated sections to run (micro, paper, montecarlo, peers, "
                        "setup, scaling, firmware, pil, studies; setup needs peers); "
                        "default all. Targets of sections not run print as not measured")
    parser.add_argument("--child-codegen", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--compile", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child_codegen is not None:
        child_codegen(args.child_codegen, args.compile)
        return 0
    missing = [m for m in ("pydy", "Cython", "scipy") if _missing(m)]
    if missing:
        print(f"bench: {', '.join(missing)} not installed; install the peers with "
              "`.venv/bin/pip install -e \".[bench]\"`", file=sys.stderr)
        return 2
    cfg = Config(args.quick)
    from msrm_sym.artifacts.build import FLAVOUR_ENV

    if os.environ.pop(FLAVOUR_ENV, None) is not None:  # every row names its flavour
        print(f"bench: ${FLAVOUR_ENV} ignored: the rows run the default flavour, and the "
              "FMA rows say so", file=sys.stderr)
    start = time.perf_counter()
    info = machine_info()
    say(f"msrm_sym benchmarks ({'quick' if cfg.quick else 'full'}), "
        f"{datetime.datetime.now().isoformat(timespec='seconds')}")
    load = info["load_average_start"]
    say(f"machine: {info['cpu_model'] or info['processor']} x {info['cpu_count']}, "
        f"{isa_text(info['isa'])} (batched lanes {info['batch_lanes']}), load average "
        f"{'/'.join(f'{v:.2f}' for v in load) if load else 'unknown'} "
        f"({info['platform']}); python {info['python']}, casadi {info['casadi']}, "
        f"sympy {info['sympy']}, pydy {info['pydy']}, Cython {info['Cython']}; "
        f"{info['compiler']}")
    say(f"repeats: {cfg.repeats} (fast), {cfg.medium_repeats} (rollouts of ~1 s), "
        f"{cfg.slow_repeats} (SymPy rollouts); medians of interleaved rounds; "
        "spread = (max - min) / median")
    from msrm_sym.codegen import load_manifest, source_hash
    from msrm_sym.symbolic.model_functions import Structure

    up_to_date = load_manifest(ROOT / "generated")["source_hash"] == source_hash(Structure())
    info["generated_up_to_date"] = up_to_date
    if not up_to_date:
        say("note: generated/ is out of date with the symbolic sources; the runtime uses a "
            "freshly generated copy in the cache (section 7 reads the committed generated/)")
        warnings.filterwarnings("ignore", message="generated/ is out of date")
    say()
    (HERE / "out").mkdir(exist_ok=True)  # git-ignored build folder
    work = Path(tempfile.mkdtemp(prefix="run_", dir=HERE / "out"))
    results: dict = {"date": datetime.datetime.now().isoformat(timespec="seconds"),
                     "mode": "quick" if cfg.quick else "full", "machine": info}
    sections = [
        ("micro", lambda: section_micro(cfg)),
        ("paper", lambda: section_paper(cfg, work)),
        # Before the peers: the JAX peer starts threads, and forking a pool after that
        # can deadlock.
        ("montecarlo", lambda: section_montecarlo(cfg)),
        ("peers", lambda: section_peers(cfg, work)),
        ("setup", lambda: section_setup(cfg, results["peers"], work)),
        ("scaling", lambda: section_scaling(cfg)),
        ("firmware", lambda: section_firmware(cfg, work)),
        ("pil", lambda: section_pil(cfg)),
        ("studies", lambda: section_studies(cfg)),
    ]
    chosen = [n.strip() for n in args.sections.split(",")] if args.sections else None
    known = [name for name, _ in sections]
    if chosen is not None:
        unknown = sorted(set(chosen) - set(known))
        if unknown:
            parser.error(f"--sections: unknown {unknown}; choose from {known}")
        if "setup" in chosen and "peers" not in chosen:
            parser.error("--sections: setup reuses the peers' derivations; add peers")
        sections = [(name, fn) for name, fn in sections if name in chosen]
    for name, fn in sections:
        t0 = time.perf_counter()
        results[name] = fn()
        results[name + "_section_s"] = time.perf_counter() - t0
        say()
    measured = targets_measured(results)
    # why a side-by-side target was not measured (baseline.py): its section says
    reasons = {f"{name}_speedup_vs_issue_baseline": results[name]["baseline_skipped"]
               for name in ("paper", "montecarlo")
               if "baseline_skipped" in results.get(name, {})}
    if "fma_skipped" in results.get("paper", {}):  # a CPU without fused multiply-add
        reasons["paper_fused_fma_ms"] = results["paper"]["fma_skipped"]
    results["targets"] = evaluate_targets(measured, {name for name, _ in sections}, reasons)
    missed = {t["target"] for t in results["targets"] if t["met"] is False}
    if missed:
        say()
        say("Where the time goes (missed targets)")
    if "paper_fused_ms" in missed:
        results["paper"]["breakdown"] = paper_breakdown(cfg, results["paper"])
        results["paper"]["fused_profile"] = engine_profile("fused", 10.0)
    if "paper_fused_fma_ms" in missed:
        results["paper"]["fma_profile"] = fma_profile(results["paper"])
    if "python_extra_us_per_tick" in missed:
        results["paper"]["python_profile"] = engine_profile("python")
        results["paper"]["python_estimate"] = python_loop_estimate()
    if any(m.startswith("pd_") for m in missed):
        results["peers"]["breakdown_us"] = peer_breakdown(results["peers"])
    if missed & {"montecarlo_runs_per_s_2_cores", "montecarlo_runs_per_cpu_s",
                  "montecarlo_batched_vs_lanes1"}:
        results["montecarlo"]["profile"] = montecarlo_profile()
    if missed & {"method_unchecked_us", "method_checked_us"}:
        for f in ("mass_matrix", "forward_dynamics"):
            e = results["micro"][f]
            say(f"   {f}: handle {e['handle']['us']:.2f} us = C {e['C alone (batch/64)']['us']:.2f}"
                f" us + Python {e['python_overhead_us']:.2f} us; the method adds "
                f"{e['method check=False']['us'] - e['handle']['us']:.2f} us (argument tests, "
                f"result copy), check=True {e['method']['us'] - e['method check=False']['us']:.2f}"
                " us more (one dot product over the buffers)")
    if "setup_n2_s" in missed:
        s = results["setup"]["msrm_sym"]
        say(f"   msrm_sym set-up: derive {s['derive_s']:.2f} s, generate {s['generate_s']:.2f}"
            f" s, compile {s['compile_s']:.2f} s (gcc -O2 on the host C of all roles)")
    shutil.rmtree(work, ignore_errors=True)
    total = time.perf_counter() - start
    results["total_s"] = total
    results["machine"]["load_average_end"] = cpu_description()["load_average"]
    say()
    say(f"total benchmark time {total:.1f} s; results in {Path(args.out).name}, "
        f"plot in scaling.png")
    Path(args.out).write_text(json.dumps(_jsonable(results), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

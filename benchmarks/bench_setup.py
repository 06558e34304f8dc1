"""Section 4: set-up cost (derive, generate, compile) for n = 2; the fresh codegen process;
and the first-use set-up of ``simulate`` for n = 1..6 against the issue 13 targets.

Standalone (the per-n first-use table only; cold cache per n, one fresh process each)::

    .venv/bin/python benchmarks/bench_setup.py [--n 1 2 3 4 5 6] [--out benchmarks/setup.json]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import HERE, ROOT, Config, say, table


def child_codegen(n: int, compile_: bool) -> None:
    """Run in a fresh process with MSRM_SYM_CACHE set: derive, generate (and compile)."""
    t0 = time.perf_counter()
    from msrm_sym.artifacts.build import build_library
    from msrm_sym.codegen import generate
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure, model_functions

    t1 = time.perf_counter()
    structure = Structure(n_modules=n)
    fns = model_functions(structure)
    control_functions(structure)
    t2 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        generate(structure, out_dir=tmp)
        t3 = time.perf_counter()
        t4 = t3
        if compile_:
            build_library(tmp)
            t4 = time.perf_counter()
        manifest = json.loads((Path(tmp) / "manifest.json").read_text())
    out = {"n": n, "import_s": t1 - t0, "derive_s": t2 - t1, "generate_s": t3 - t2,
           "compile_s": t4 - t3 if compile_ else None,
           "fd_instructions": int(fns["forward_dynamics"].function.n_instructions()),
           "total_instructions": sum(f["work"]["n_instructions"]
                                     for f in manifest["functions"].values())}
    print(json.dumps(out))


def run_child(n: int, compile_: bool) -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MSRM_SYM_CACHE=cache)
        cmd = [sys.executable, str(HERE / "bench.py"), "--child-codegen", str(n)]
        if compile_:
            cmd.append("--compile")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"codegen child n={n} failed:\n{proc.stderr[-3000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["process_wall_s"] = wall
    return out


def section_setup(cfg: Config, peer_res: dict, work: Path) -> dict:
    import peers
    from sympy.core.cache import clear_cache

    msrm = [run_child(2, True) for _ in range(cfg.setup_repeats)]
    sym = [peer_res["_peers"]["sympy"]]
    pdy = [peer_res["_peers"]["pydy"]]
    for k in range(1, cfg.setup_repeats):
        clear_cache()
        sym.append(peers.derive_sympy(2))
        clear_cache()
        pdy.append(peers.derive_pydy(2, tmp_dir=str(work / f"pydy{k}")))

    def med(values):
        return float(np.median(values))

    res = {
        "msrm_sym": {"derive_s": med([m["derive_s"] for m in msrm]),
                     "generate_s": med([m["generate_s"] for m in msrm]),
                     "compile_s": med([m["compile_s"] for m in msrm]),
                     "import_s": med([m["import_s"] for m in msrm]),
                     "process_wall_s": med([m["process_wall_s"] for m in msrm])},
        "sympy": {"derive_s": med([s.derive_s for s in sym]),
                  "generate_s": med([s.generate_s for s in sym]), "compile_s": 0.0},
        "pydy": {"derive_s": med([s.derive_s for s in pdy]), "generate_s": None,
                 "compile_s": med([s.compile_s for s in pdy])},
    }
    for v in res.values():
        v["total_s"] = v["derive_s"] + (v["generate_s"] or 0.0) + v["compile_s"]
    rows = [
        ["msrm_sym (CasADi -> C, all roles, host + float; gcc)", res["msrm_sym"]["derive_s"],
         res["msrm_sym"]["generate_s"], res["msrm_sym"]["compile_s"],
         res["msrm_sym"]["total_s"]],
        ["SymPy (Lagrangian; lambdify cse=True, no compile)", res["sympy"]["derive_s"],
         res["sympy"]["generate_s"], 0.0, res["sympy"]["total_s"]],
        ["PyDy (KanesMethod; Cython plant + controller)", res["pydy"]["derive_s"],
         "(in compile)", res["pydy"]["compile_s"], res["pydy"]["total_s"]],
    ]
    say(table(rows, ["tool", "derive s", "generate s", "compile s", "total s"],
              f"4. Set-up cost, n = 2 (median of {cfg.setup_repeats}; msrm_sym in a fresh "
              "process with an empty MSRM_SYM_CACHE)"))
    say(f"   msrm_sym generates {len(json.loads((ROOT / 'generated/manifest.json').read_text())['functions'])} "  # noqa: E501
        "functions (kinematics, dynamics, controllers) with a batch variant each; the peers "
        "build only the M/h/forward dynamics of section 3. The whole fresh msrm_sym process "
        f"took {res['msrm_sym']['process_wall_s']:.2f} s (Python start and imports included).")
    return res


#: Issue 13 item 6: seconds for the whole first-use set-up of an n-module simulate().
FIRST_USE_TARGETS = {4: 15.0, 6: 60.0}
#: Wall seconds for the first ``coriolis_matrix`` call after that (its one function compiled).
FIRST_CORIOLIS_TARGETS = {6: 10.0}
#: Simulated seconds of the first run (the issue's "usable for a 10 s simulation").
FIRST_USE_DURATION = 10.0
#: The same set-up before the on-demand model (issue 13's text: ms.load() + simulation
#: library, this 2-core machine); n = 6 was not measured then.
FIRST_USE_BEFORE = {3: 14.0, 4: 66.0, 5: 127.0}


def child_first_use(n: int) -> None:
    """In a fresh process with an empty MSRM_SYM_CACHE: ms.load, then a first short
    simulate() of an n-module paper-like scenario (which builds the simulation library and
    the model functions it calls), each timed; the simulation library, the compiler and the
    generator timed inside it (summed over every build)."""
    t0 = time.perf_counter()
    import msrm_sym as ms
    from msrm_sym.artifacts import build, functions
    from msrm_sym.artifacts import simulation as artifacts_simulation
    from msrm_sym.simulation import library

    spent = {"compile_s": 0.0, "generate_s": 0.0, "simulation_library_s": 0.0, "libraries": 0}

    def timed(fn, key):
        def wrapper(*args, **kwargs):
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[key] += time.perf_counter() - t
                spent["libraries"] += key == "compile_s"
        return wrapper

    build._compile = timed(build._compile, "compile_s")
    functions._generate_function = timed(functions._generate_function, "generate_s")
    artifacts_simulation.simulation_functions = timed(artifacts_simulation.simulation_functions,
                                                      "generate_s")
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    library.SimulationLibrary.__init__ = timed(library.SimulationLibrary.__init__,
                                               "simulation_library_s")
    t1 = time.perf_counter()
    model = ms.load(n_modules=n)
    t2 = time.perf_counter()
    q0 = tuple(([0.02, -0.01, 0.01, -0.03] * n)[: 2 * n])
    result = ms.simulate("paper", params=ms.RobotParams(n_modules=n), controller="absm",
                         initial_q=q0, initial_qd=(0.0,) * (2 * n),
                         set_point=(0.0,) * (2 * n), duration=FIRST_USE_DURATION, forces=[])
    t3 = time.perf_counter()
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    spent["compiler_cpu_s"] = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    model.coriolis_matrix(np.array(q0), np.full(2 * n, 0.1))
    t4 = time.perf_counter()
    print(json.dumps({"n": n, "import_s": t1 - t0, "load_s": t2 - t1,
                      "first_simulate_s": t3 - t2, "total_s": t3 - t1,
                      "simulated_s": float(result.t[-1]), "first_coriolis_s": t4 - t3, **spent}))


def run_first_use(n: int) -> dict:
    """:func:`child_first_use` in a fresh process with its own empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, MSRM_SYM_CACHE=cache)
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", str(n)]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"first-use child n={n} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def section_first_use(ns: list[int]) -> dict:
    """The first-use table for the module counts ``ns`` (cold cache each) with the targets."""
    rows, points = [], []
    for n in ns:
        p = run_first_use(n)
        target = FIRST_USE_TARGETS.get(n)
        p["target_s"], p["met"] = target, None if target is None else p["total_s"] < target
        coriolis = FIRST_CORIOLIS_TARGETS.get(n)
        p["coriolis_target_s"] = coriolis
        p["coriolis_met"] = None if coriolis is None else p["first_coriolis_s"] < coriolis
        points.append(p)
        rows.append([n, p["load_s"], p["first_simulate_s"], p["simulation_library_s"],
                     p["total_s"], p["generate_s"], p["compile_s"], p["compiler_cpu_s"],
                     p["libraries"],
                     FIRST_USE_BEFORE.get(n), target,
                     "" if target is None else ("met" if p["met"] else "MISSED"),
                     p["first_coriolis_s"], coriolis,
                     "" if coriolis is None else ("met" if p["coriolis_met"] else "MISSED")])
    say(table(rows, ["n", "load s", "1st simulate s", "of which sim library s", "total s",
                     "of which generate s", "compile s", "compiler CPU s", "libraries",
                     "before s",
                     "target s", "", "then 1st coriolis_matrix s", "target s", ""],
              f"First-use set-up of simulate() per number of modules (cold cache, fresh "
              f"process each; {os.cpu_count()} cores, shared)"))
    say(f"   load: ms.load (the function list); 1st simulate: the first simulate() call "
        f"({FIRST_USE_DURATION:g} s simulated; a shared tick that is not built compiles in the "
        "background meanwhile, simulation/shared_builds.py), with "
        "the simulation library (derive, generate and compile the fused tick) and the model "
        "function the run calls (initial_state, compiled beside the library); generate and "
        "compile: summed over the builds (they overlap). before: issue 13's "
        "measurement of ms.load() + simulation library when every model function was "
        "generated and compiled up front. compiler CPU: user + system seconds of every "
        "compiler process (the compile wall time is lower when files compile side by side, "
        "higher when other jobs share the cores). 1st coriolis_matrix: the model's first "
        "call of a function the run did not need (generated and compiled on that call).")
    return {"points": points, "targets": FIRST_USE_TARGETS, "before": FIRST_USE_BEFORE,
            "coriolis_targets": FIRST_CORIOLIS_TARGETS, "duration_s": FIRST_USE_DURATION}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=list(range(1, 7)),
                        help="module counts (default 1..6)")
    parser.add_argument("--out", default=str(HERE / "setup.json"))
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        child_first_use(args.child)
        raise SystemExit(0)
    import platform

    import casadi as ca

    res = section_first_use(args.n)
    res.update(date=datetime.datetime.now().isoformat(timespec="seconds"),
               machine={"processor": platform.processor(), "cpu_count": os.cpu_count(),
                        "python": platform.python_version(), "casadi": ca.__version__})
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
    say(f"wrote {args.out}")

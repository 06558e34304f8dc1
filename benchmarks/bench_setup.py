"""Section 4: set-up cost (derive, generate, compile) for n = 2; the fresh codegen process."""

from __future__ import annotations

import json
import os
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
    from msrm_sym.codegen import generate
    from msrm_sym.control.step import control_functions
    from msrm_sym.runtime.build import build_library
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

"""Section 5: scaling with the number of modules n (codegen, operations, tick; scaling.png)."""

from __future__ import annotations

import time

import numpy as np
from bench_paper import paper_chunk_runner
from bench_setup import run_child
from timing import HERE, Config, compare, say, table, us

import msrm_sym as ms


def _fit_exponent(ns, ys) -> float:
    x, y = np.log(np.asarray(ns, float)), np.log(np.asarray(ys, float))
    return float(np.polyfit(x, y, 1)[0])


def section_scaling(cfg: Config) -> dict:
    from msrm_sym.simulation import SimulationDiverged, simulate

    rows, data = [], []
    for n in range(1, cfg.n_max + 1):
        cg = [run_child(n, False) for _ in range(1 if n > 3 else cfg.setup_repeats)]
        codegen_s = float(np.median([c["derive_s"] + c["generate_s"] for c in cg]))
        q0 = tuple(([0.02, -0.01, 0.01, -0.03] * n)[: 2 * n])
        # The module count is the scenario's robot (robot.n_modules), not initial_q's length.
        kw = dict(controller="absm", robot=ms.RobotParams(n_modules=n), initial_q=q0,
                  initial_qd=(0.0,) * (2 * n),
                  set_point=(0.0,) * (2 * n), duration=1.0)
        t0 = time.perf_counter()
        note = ""
        try:
            simulate("paper", **kw)
        except SimulationDiverged:
            kw["forces"] = []
            note = "no force pulses (diverged with them)"
            simulate("paper", **kw)
        first_use = time.perf_counter() - t0
        chunk_run, _args, sc = paper_chunk_runner(**kw)
        t = compare({"sim": lambda kw=kw: simulate("paper", **kw), "chunk": chunk_run},
                    cfg.repeats, target_s=0.05)
        ticks = sc.n_ticks
        sim_us, c_us = us(t["sim"].median) / ticks, us(t["chunk"].median) / ticks
        data.append({"n": n, "codegen_s": codegen_s, "fd_instructions": cg[0]["fd_instructions"],
                     "all_functions_instructions": cg[0]["total_instructions"],
                     "us_per_tick": c_us, "simulate_us_per_tick": sim_us,
                     "first_use_s": first_use, "note": note})
        rows.append([n, codegen_s, cg[0]["fd_instructions"], c_us, sim_us, first_use, note])
    ns = [d["n"] for d in data]
    exps = {key: _fit_exponent(ns, [d[key] for d in data])
            for key in ("codegen_s", "fd_instructions", "us_per_tick", "simulate_us_per_tick")}
    rows.append(["growth ~ n^k", exps["codegen_s"], exps["fd_instructions"],
                 exps["us_per_tick"], exps["simulate_us_per_tick"], None,
                 "log-log least squares"])
    say(table(rows, ["n", "derive+generate s", "FD instructions", "us/tick C (chunks)",
                     "us/tick simulate()", "first use s", "note"],
              f"5. Scaling with the number of modules (n = 1..{cfg.n_max}; paper ABSM "
              "scenario with 2n entries, 1 s)"))
    say("   us/tick C: the fused chunks alone; simulate(): the whole call over 1000 ticks (its "
        "fixed set-up and result assembly included). first use: first simulate() of "
        "the process for that n (includes generating and compiling the model and simulation "
        "libraries into the cache when they are missing).")
    _plot_scaling(data, exps)
    return {"points": data, "exponents": exps}


def _plot_scaling(data: list, exps: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ns = np.array([d["n"] for d in data], float)
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, key, label in zip(axes, ("codegen_s", "fd_instructions", "us_per_tick"),
                              ("derive + generate C [s]", "forward dynamics instructions",
                               "closed-loop tick, fused C [us]")):
        y = np.array([d[key] for d in data], float)
        k = exps[key]
        c = np.exp(np.mean(np.log(y) - k * np.log(ns)))
        ax.loglog(ns, y, "o", label="measured")
        ax.loglog(ns, c * ns**k, "-", label=f"fit ~ n^{k:.2f}")
        ax.set_xlabel("modules n")
        ax.set_title(label, fontsize=10)
        ax.set_xticks(ns, [str(int(v)) for v in ns])
        ax.legend(fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(HERE / "scaling.png", dpi=120)
    plt.close(fig)

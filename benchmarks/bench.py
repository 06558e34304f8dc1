"""msrm_sym benchmarks: ``make bench`` (full) and ``make bench-quick`` (``--quick``).

Sections (benchmarks/README.md explains every row):

1. per-call cost of mass_matrix / forward_dynamics: CasADi interpreter, casadi.external,
   runtime method (checked / check=False), runtime handle, and the C alone (batch chunk);
2. the paper scenario (ABSM, 10 s at 1 kHz): fused, Python loop, CasADi interpreter;
3. peer comparison, inverse-dynamics PD closed loop: msrm_sym vs SymPy+numpy vs PyDy+Cython;
4. set-up cost (derive, generate, compile) for n = 2;
5. scaling with the number of modules n (codegen time, operation count, time per tick);
6. Monte Carlo throughput; 7. firmware footprint (operation counts, Cortex-M4F flash/stack).

Timings are medians of interleaved repeats in one process (the machine is shared and noisy);
ratios are printed beside them. Writes benchmarks/results.json and benchmarks/scaling.png.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import cProfile
import datetime
import io
import json
import math
import os
import platform
import pstats
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import casadi as ca
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from closed_loop import (  # noqa: E402
    KD,
    KP,
    Q_REF,
    STEPS,
    X0,
    MsrmPD,
    closed_loop_deriv,
    odeint_rollout,
    rk4_rollout,
)
from timing import compare, table  # noqa: E402

import msrm_sym as ms  # noqa: E402

#: Targets (ISSUE brief): name -> (threshold, "max" | "min", unit)
TARGETS = {
    "paper_fused_ms": (15.0, "max", "ms"),
    "python_extra_us_per_tick": (3.0, "max", "us"),
    "pd_speedup_vs_pydy_rk4": (40.0, "min", "x"),
    "pd_speedup_vs_sympy_rk4": (300.0, "min", "x"),
    "pd_speedup_vs_pydy_rk4 [SX inlined]": (40.0, "min", "x"),
    "pd_speedup_vs_sympy_rk4 [SX inlined]": (300.0, "min", "x"),
    "setup_n2_s": (15.0, "max", "s"),
}


class Config:
    def __init__(self, quick: bool):
        self.quick = quick
        self.repeats = 5 if quick else 7  # fast variants
        self.medium_repeats = 3 if quick else 5  # rollouts of about a second
        self.slow_repeats = 1 if quick else 5  # rollouts of several seconds (SymPy)
        self.setup_repeats = 1 if quick else 3
        self.n_max = 3 if quick else 6
        self.mc_runs = 24 if quick else 100


OUT: list[str] = []


def say(text: str = "") -> None:
    print(text, flush=True)
    OUT.append(text)


def us(seconds: float) -> float:
    return seconds * 1e6


# ------------------------------------------------------------------------------ section 1
def section_micro(cfg: Config) -> dict:
    sm = ms.SymbolicModel(ms.RobotParams())
    model = ms.load()
    p = model.param_vector
    q = X0[:4].copy()
    qd = np.array([0.3, -0.2, 0.5, 0.1])
    tau = np.array([0.1, -0.05, 0.2, 0.02])
    results = {}
    rows = []
    for name, args in (("mass_matrix", (q,)), ("forward_dynamics", (q, qd, tau))):
        fn = sm.functions[name]
        dms = [ca.DM(a) for a in (*args, p)]
        ext = ca.external(model.specs[name].symbol, str(model.library_path))
        method = getattr(model, name)
        h = model.handle(name)
        hb = model.handle(name, batch=True)
        h.inputs[-1][:] = p
        for k, a in enumerate(args):
            hb.inputs[k][:] = a
        hb.inputs[-1][:] = p
        ins = h.inputs

        if len(args) == 1:
            def handle_call(ins=ins, h=h):
                ins[0][:] = q
                h()
        else:
            def handle_call(ins=ins, h=h):
                ins[0][:] = q
                ins[1][:] = qd
                ins[2][:] = tau
                h()

        variants = {
            "interpreter fn(DM)": lambda fn=fn, dms=dms: fn(*dms),
            "casadi.external": lambda ext=ext, dms=dms: ext(*dms),
            "method": lambda m=method, a=args: m(*a),
            "method check=False": lambda m=method, a=args: m(*a, check=False),
            "handle": handle_call,
            "C alone (batch/64)": hb,
        }
        # Same numbers from every path.
        ref = np.asarray(fn(*dms)).reshape(-1)
        handle_call()
        got = {"external": np.asarray(ext(*dms)).reshape(-1),
               "method": np.asarray(method(*args)).reshape(-1),
               "handle": np.asarray(h.outputs[0]).reshape(-1)}
        for k, v in got.items():
            if not np.allclose(v, ref, rtol=1e-12, atol=1e-13):
                raise AssertionError(f"{name}: {k} differs from the interpreter")
        t = compare(variants, cfg.repeats, target_s=0.03)
        c_time = t["C alone (batch/64)"].median / model.batch_size
        entry = {}
        for vname, timing in t.items():
            per_call = c_time if vname.startswith("C alone") else timing.median
            entry[vname] = {"us": us(per_call), "spread": timing.spread}
        handle_us = entry["handle"]["us"]
        interp_us = entry["interpreter fn(DM)"]["us"]
        for vname, e in entry.items():
            rows.append([name, vname, e["us"], e["us"] / handle_us, interp_us / e["us"],
                         f"{e['spread']:.0%}"])
        entry["python_overhead_us"] = handle_us - us(c_time)
        entry["n_instructions"] = int(fn.n_instructions())
        results[name] = entry
    say(table(rows, ["function", "path", "us/call", "x handle", "speed-up vs interp",
                     "spread"], "1. Per-call cost (2 modules)"))
    for name, e in results.items():
        say(f"   {name}: {e['n_instructions']} CasADi instructions; C alone "
            f"{e['C alone (batch/64)']['us']:.3f} us, Python overhead of the handle "
            f"{e['python_overhead_us']:.3f} us (handle - C)")
    return results


# ------------------------------------------------------------------------------ section 2
def _paper_chunk_runner(**overrides):
    """The fused engine's compiled chunk called directly (no result assembly): C time.
    Returns (run() -> final [q, qd], the tick's input values, scenario)."""
    from msrm_sym.simulation import engine
    from msrm_sym.simulation.library import CHUNK_TICKS, simulation_library
    from msrm_sym.simulation.scenario import load_scenario
    from msrm_sym.symbolic.model_functions import Structure

    sc = load_scenario("paper", **{"controller": "absm", **overrides})
    nominal = ms.RobotParams(n_modules=sc.n_modules)
    nq = 2 * sc.n_modules
    model = ms.load(nominal)
    lib = simulation_library(Structure.of(nominal), sc.rk4_substeps, sc.impedance_form)
    h = lib.handle("chunk")
    g_vec, prof = engine.controller_vectors(sc)
    q0 = np.asarray(sc.set_point, float)
    x0 = np.concatenate([sc.initial_q, sc.initial_qd]).astype(float)
    st0 = np.asarray(model.call("initial_state", x0[:nq], x0[nq:], q0), float)
    values = (q0, nominal.to_vector(), g_vec, prof, engine.plant_parameters(sc, nominal),
              engine.force_vector(sc))
    for k, value in enumerate(values):
        h.inputs[k + 1][:] = value
    z0 = np.concatenate([[0.0], x0, st0])
    if sc.n_ticks % CHUNK_TICKS:
        raise ValueError(f"{sc.n_ticks} ticks are not whole chunks of {CHUNK_TICKS}")
    n_chunks = sc.n_ticks // CHUNK_TICKS

    def run():
        h.inputs[0][:] = z0
        for _ in range(n_chunks):
            h()
            h.inputs[0][:] = h.outputs[0][:, -1]
        return h.inputs[0][1 : 1 + 2 * nq].copy()

    return run, [z0, *values], sc


def section_paper(cfg: Config) -> dict:
    from msrm_sym.simulation import simulate
    from msrm_sym.simulation.plant import plant_functions
    from msrm_sym.symbolic.model_functions import Structure

    t0 = time.perf_counter()
    r_fused = simulate("paper", controller="absm", engine="fused")
    first_call = time.perf_counter() - t0
    r_python = simulate("paper", controller="absm", engine="python")
    chunk_run, args, sc = _paper_chunk_runner()
    n_ticks = sc.n_ticks
    tick = plant_functions(Structure(), sc.rk4_substeps, sc.impedance_form)["tick"]
    dargs = [ca.DM(a) for a in args]

    def interp_loop():
        z = dargs[0]
        for _ in range(n_ticks):
            z, _rec = tick(z, *dargs[1:])
        return np.asarray(z[1:9]).ravel()

    acc = tick.mapaccum("tick_interp", n_ticks, 1)
    acc_args = tick.mx_in()
    acc_fn = ca.Function("tick_interp_rollout", acc_args, acc.call(acc_args))

    def interp_mapaccum():
        zz, _recs = acc_fn(*dargs)
        return np.asarray(zz[1:9, -1]).ravel()

    fast = compare({
        "fused simulate()": lambda: simulate("paper", controller="absm", engine="fused"),
        "python simulate()": lambda: simulate("paper", controller="absm", engine="python"),
        "fused chunks only (C)": chunk_run,
    }, cfg.repeats, target_s=None)
    slow = compare({"interpreter: tick in a Python loop": interp_loop,
                    "interpreter: tick mapaccum": interp_mapaccum},
                   cfg.medium_repeats, target_s=None)
    finals = {"python": r_python.final_state, "fused chunks only (C)": chunk_run(),
              "interpreter loop": interp_loop(), "interpreter mapaccum": interp_mapaccum()}
    ref = r_fused.final_state
    dev = {k: float(np.max(np.abs(v - ref))) for k, v in finals.items()}
    for k, d in dev.items():
        if not d <= 1e-9:
            raise AssertionError(f"paper scenario: {k} final state differs by {d:.2e}")
    times = {**fast, **slow}
    fused_s = fast["fused simulate()"].median
    rows = [[name, t.median * 1e3, us(t.median) / n_ticks, t.median / fused_s,
             f"{t.spread:.0%}"] for name, t in times.items()]
    say(table(rows, ["path", "ms / 10 s run", "us/tick", "x fused", "spread"],
              f"2. Paper scenario (ABSM, {n_ticks} ticks at 1 kHz, RK4)"))
    extra = us(fast["python simulate()"].median - fused_s) / n_ticks
    c_s = fast["fused chunks only (C)"].median
    say(f"   Python loop costs {extra:.2f} us per tick over fused; fused = {c_s * 1e3:.1f} ms "
        f"in the compiled chunks + {(fused_s - c_s) * 1e3:.1f} ms set-up and result "
        f"assembly. Final states agree to {max(dev.values()):.1e} (fused is the reference). "
        f"First call of the process (loads/compiles the libraries): {first_call:.2f} s.")
    return {"n_ticks": n_ticks, "times": {k: v.as_dict() for k, v in times.items()},
            "fused_ms": fused_s * 1e3, "c_chunks_ms": c_s * 1e3,
            "python_extra_us_per_tick": extra, "final_state_deviation": dev,
            "first_call_s": first_call}


def paper_breakdown(cfg: Config, paper: dict) -> dict:
    """Where the fused time goes: operations per tick and ns per operation."""
    from msrm_sym.control.step import control_functions
    from msrm_sym.simulation.plant import plant_functions
    from msrm_sym.symbolic.model_functions import Structure

    fns = plant_functions(Structure(), 1, "configuration")
    parts = {
        "tick (all, expanded)": fns["tick"].expand().n_instructions(),
        "controller step": control_functions(Structure())["step"].function.n_instructions(),
        "load torque (J^T F)": fns["load_torque"].n_instructions(),
        "plant period (RK4, 4 stages)": fns["plant_period"].expand().n_instructions(),
    }
    per_tick_ns = paper["c_chunks_ms"] * 1e6 / paper["n_ticks"]
    ops = parts["tick (all, expanded)"]
    say(table([[k, v] for k, v in parts.items()], ["tick part", "SX instructions"],
              "   where the fused time goes"))
    say(f"   {per_tick_ns:.0f} ns of C per tick for {ops} instructions = "
        f"{per_tick_ns / ops:.2f} ns per instruction; 15 ms would need "
        f"{15e6 / paper['n_ticks']:.0f} ns per tick.")
    return {"instructions": parts, "c_ns_per_tick": per_tick_ns,
            "ns_per_instruction": per_tick_ns / ops}


def engine_profile(engine: str, duration: float = 2.0) -> list:
    """cProfile of one simulate() call: the ten functions with the most own time."""
    from msrm_sym.simulation import simulate

    ticks = int(round(duration / 1e-3))
    pr = cProfile.Profile()
    pr.enable()
    simulate("paper", controller="absm", engine=engine, duration=duration)
    pr.disable()
    stats = pstats.Stats(pr, stream=io.StringIO())
    rows = []
    for (file, line, func), (_cc, nc, tt, ct, _callers) in stats.stats.items():
        rows.append((tt, nc, f"{Path(file).name}:{line}({func})", ct))
    rows.sort(reverse=True)
    top = [[name, n, tt * 1e3, tt / ticks * 1e6] for tt, n, name, _ct in rows[:10]]
    say(table(top, [f"function ({engine} engine, {duration:g} s run)", "calls", "tottime ms",
                    "us/tick"],
              f"   where simulate(engine={engine!r}) spends its time (cProfile own time; "
              "profiling inflates it; compiled calls include their C)"))
    return top


def python_loop_estimate() -> dict:
    """What one tick of engine._run_python costs in Python: compiled calls and small array
    writes, counted in its source and timed one by one."""
    import inspect
    import re

    from msrm_sym.simulation import engine

    src = inspect.getsource(engine._run_python)
    body = src[src.index("for k in range(n_ticks)"):]
    body = body[: body.index("_forces_at")] if "_forces_at" in body else body
    lines = [ln.strip() for ln in body.splitlines()[1:]]
    writes = sum(bool(re.match(r"^[\w.]+\[.+\]\s*=(?!=)", ln)) for ln in lines)
    calls = sum(bool(re.search(r"\b\w*_h\(\)$", ln)) for ln in lines)
    model = ms.load()
    cheap = model.handle("damping_forces") if "damping_forces" in model.specs else None
    a, b4 = np.zeros(4), np.ones(4)
    row = np.zeros(62)
    variants = {"4-vector write a[:] = b": lambda: a.__setitem__(slice(None), b4),
                "record slice write row[1:5] = b": lambda: row.__setitem__(slice(1, 5), b4)}
    if cheap is not None:
        variants["handle call, 31-instruction function"] = cheap
    t = compare(variants, 5, target_s=0.02)
    write_us = us(t["4-vector write a[:] = b"].median)
    call_us = us(t["handle call, 31-instruction function"].median) if cheap else float("nan")
    est = writes * write_us + calls * call_us
    say(f"   engine._run_python, per tick: {calls} compiled calls (~{call_us:.2f} us each "
        f"without their C work) and {writes} small array writes (~{write_us:.2f} us each): "
        f"~{est:.1f} us of Python per tick before any other bookkeeping.")
    return {"compiled_calls": calls, "array_writes": writes, "call_us": call_us,
            "write_us": write_us, "estimate_us": est}


# ------------------------------------------------------------------------------ section 3
def section_peers(cfg: Config, work: Path) -> dict:
    import peers
    from sympy.core.cache import clear_cache

    params = ms.RobotParams()
    model = ms.load(params)
    p_msrm = params.to_vector()
    p_peer = peers.peer_parameters(params)

    t0 = time.perf_counter()
    pd = MsrmPD(ms.SymbolicModel(params).functions, work / "pd", p_msrm)
    msrm_build = time.perf_counter() - t0
    clear_cache()
    sym = peers.derive_sympy(2)
    clear_cache()
    pdy = peers.derive_pydy(2, tmp_dir=str(work / "pydy0"))

    # The models agree (M and h at the start and a moving state, kappa >= 0.05).
    states = [X0, np.concatenate([Q_REF, [0.3, -0.2, 0.5, 0.1]])]
    model_dev = {}
    for peer in (sym, pdy):
        worst = 0.0
        for x in states:
            m_ref = model.mass_matrix(x[:4])
            h_ref = model.bias_forces(x[:4], x[4:])
            m_p, h_p = peer.mass_and_bias(x[:4], x[4:], p_peer)
            worst = max(worst, np.max(np.abs(m_p - m_ref)) / np.max(np.abs(m_ref)),
                        np.max(np.abs(h_p - h_ref)) / np.max(np.abs(h_ref)))
        model_dev[peer.name] = float(worst)
        if not worst <= 1e-9:
            raise AssertionError(f"{peer.name}: M/h differ from msrm_sym by {worst:.1e}")

    d_sym = closed_loop_deriv(sym.mass_and_bias, sym.plant_rhs, p_peer)
    d_pydy = closed_loop_deriv(pdy.mass_and_bias, pdy.plant_rhs, p_peer)
    trajs = {}

    def keep(name, fn):
        def run():
            trajs[name] = fn()
        return run

    fast = compare({
        "msrm_sym fused (MX calls)": keep("msrm_sym fused (MX calls)", lambda: pd.fused("mx")),
        "msrm_sym fused (SX inlined)": keep("msrm_sym fused (SX inlined)",
                                            lambda: pd.fused("sx")),
        "msrm_sym Python loop (MX)": keep("msrm_sym Python loop (MX)",
                                          lambda: pd.python_loop("mx")),
        "msrm_sym Python loop (SX)": keep("msrm_sym Python loop (SX)",
                                          lambda: pd.python_loop("sx")),
    }, cfg.repeats, target_s=None)
    ode = {}

    def run_odeint():
        ode["t"], ode["x"], ode["info"] = odeint_rollout(d_pydy)

    slow = compare({
        "PyDy+Cython RK4": keep("PyDy+Cython RK4", lambda: rk4_rollout(d_pydy)),
        "PyDy+Cython odeint (tol 1e-12)": run_odeint,
    }, cfg.medium_repeats, target_s=None)
    slow.update(compare({
        "SymPy+numpy RK4": keep("SymPy+numpy RK4", lambda: rk4_rollout(d_sym)),
    }, cfg.slow_repeats, target_s=None))

    ref_name = "msrm_sym fused (MX calls)"
    ref = trajs[ref_name]
    checks = {}
    for name, tr in trajs.items():
        checks[name] = {"final": float(np.max(np.abs(tr[-1] - ref[-1]))),
                        "trajectory": float(np.max(np.abs(tr - ref)))}
        if not checks[name]["trajectory"] <= 1e-9:
            raise AssertionError(f"{name}: trajectory differs by {checks[name]['trajectory']}")
    stride = (STEPS) // (ode["t"].size - 1)
    ode_dev = float(np.max(np.abs(ode["x"] - ref[::stride])))
    checks["PyDy+Cython odeint (tol 1e-12)"] = {"final": float(np.max(np.abs(
        ode["x"][-1] - ref[-1]))), "trajectory": ode_dev, "tolerance": 1e-7}
    if not ode_dev <= 1e-7:
        raise AssertionError(f"odeint differs from RK4 by {ode_dev:.1e}")
    # Holding torque at the final state: model dependent (gravity + springs at q_ref).
    xf = ref[-1]
    tau_ref = model.mass_matrix(xf[:4]) @ (-KP * (xf[:4] - Q_REF) - KD * xf[4:]) \
        + model.bias_forces(xf[:4], xf[4:])
    tau_dev = {}
    for peer in (sym, pdy):
        m_p, h_p = peer.mass_and_bias(xf[:4], xf[4:], p_peer)
        tau_p = m_p @ (-KP * (xf[:4] - Q_REF) - KD * xf[4:]) + h_p
        tau_dev[peer.name] = float(np.max(np.abs(tau_p - tau_ref)) / np.max(np.abs(tau_ref)))
        if not tau_dev[peer.name] <= 1e-9:
            raise AssertionError(f"{peer.name}: final torque differs by {tau_dev[peer.name]}")

    times = {**fast, **slow}
    best = fast[ref_name].median
    rows = []
    for name, t in times.items():
        c = checks.get(name, {})
        rows.append([name, t.median * 1e3, us(t.median) / STEPS, t.median / best,
                     c.get("trajectory"), f"{t.spread:.0%}"])
    say(table(rows, ["tool / path", "ms / 10 s", "us/step", "x msrm fused",
                     "max |x - ref|", "spread"],
              "3. Peer comparison: inverse-dynamics PD, 2 modules, RK4 at 1 kHz, 10 s "
              "(controller in every stage)"))
    say(f"   reference: {ref_name}; RK4 rows must match it to 1e-9 over all 10001 samples; "
        f"odeint (LSODA, rtol = atol = 1e-12, {ode['info']['nfe']} evaluations) to 1e-7 on "
        f"a 10 ms grid (RK4 at 1 kHz carries its own truncation error). M and h agree to "
        f"{max(model_dev.values()):.1e}, the final holding torque to "
        f"{max(tau_dev.values()):.1e} (relative).")
    say(f"   start q(0) = {X0[:4].tolist()}, q_ref = {Q_REF.tolist()}: away from kappa = 0, "
        "where the peers' plain sin/kappa closed form loses digits (see closed_loop.py).")
    say(f"   msrm_sym PD step: {pd.n_instructions['mx']} instructions (MX calls, "
        f"expanded) / {pd.n_instructions['sx']} (SX inlined, CSE across controller and "
        f"plant); built in {msrm_build:.2f} s (compile {pd.build_s['compile']:.2f} s, "
        f"{pd.cflags}).")
    sx = fast["msrm_sym fused (SX inlined)"].median
    speed = {
        "pd_speedup_vs_pydy_rk4": slow["PyDy+Cython RK4"].median / best,
        "pd_speedup_vs_sympy_rk4": slow["SymPy+numpy RK4"].median / best,
        "pd_speedup_vs_pydy_odeint": slow["PyDy+Cython odeint (tol 1e-12)"].median / best,
        "pd_speedup_vs_pydy_rk4_sx": slow["PyDy+Cython RK4"].median / sx,
        "pd_speedup_vs_sympy_rk4_sx": slow["SymPy+numpy RK4"].median / sx,
    }
    say(f"   speed-up of msrm_sym fused over PyDy+Cython RK4 / SymPy+numpy RK4: "
        f"{speed['pd_speedup_vs_pydy_rk4']:.1f}x / {speed['pd_speedup_vs_sympy_rk4']:.0f}x "
        f"like for like (MX calls: controller and plant evaluate M and h separately, as the "
        f"peers do); {speed['pd_speedup_vs_pydy_rk4_sx']:.1f}x / "
        f"{speed['pd_speedup_vs_sympy_rk4_sx']:.0f}x with the SX-inlined step, where CasADi's "
        f"CSE computes M and h once per stage for both.")
    return {"reference": ref_name, "times": {k: v.as_dict() for k, v in times.items()},
            "checks": checks, "model_deviation": model_dev, "final_torque_deviation": tau_dev,
            "odeint": ode["info"], "msrm_build_s": msrm_build, "msrm_build": pd.build_s,
            "msrm_step_instructions": pd.n_instructions, **speed,
            "_peers": {"sympy": sym, "pydy": pdy}, "_pd": pd}


def peer_breakdown(peer_res: dict) -> dict:
    """Per RK4 stage: what the peers spend (controller M, h; plant right-hand side)."""
    import peers

    sym, pdy = peer_res["_peers"]["sympy"], peer_res["_peers"]["pydy"]
    p = peers.peer_parameters(ms.RobotParams())
    q, qd, tau = X0[:4], np.array([0.3, -0.2, 0.5, 0.1]), np.array([0.1, -0.05, 0.2, 0.02])
    x = np.concatenate([q, qd])
    pd = peer_res["_pd"]
    hs, _ = pd.handles["mx"]
    hs.inputs[0][:] = x
    hs_sx, _ = pd.handles["sx"]
    hs_sx.inputs[0][:] = x
    t = compare({
        "PyDy controller M, h (Cython)": lambda: pdy.mass_and_bias(q, qd, p),
        "PyDy plant rhs (Cython + numpy solve)": lambda: pdy.plant_rhs(x, 0.0, tau, p),
        "numpy.linalg.solve 4x4": lambda: np.linalg.solve(np.eye(4), tau),
        "SymPy controller M, h (lambdify)": lambda: sym.mass_and_bias(q, qd, p),
        "SymPy plant rhs (lambdify + solve)": lambda: sym.plant_rhs(x, 0.0, tau, p),
        "msrm_sym compiled RK4 step, MX calls (4 stages)": hs,
        "msrm_sym compiled RK4 step, SX inlined (4 stages)": hs_sx,
    }, 5, target_s=0.02)
    rows = [[k, us(v.median)] for k, v in t.items()]
    say(table(rows, ["piece", "us/call"],
              "   where the peers' time goes (per RK4 stage; a step has 4 stages)"))
    return {k: us(v.median) for k, v in t.items()}


# ------------------------------------------------------------------------------ section 4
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
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child-codegen", str(n)]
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


# ------------------------------------------------------------------------------ section 5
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
        kw = dict(controller="absm", initial_q=q0, initial_qd=(0.0,) * (2 * n),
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
        chunk_run, _args, sc = _paper_chunk_runner(**kw)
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
        "fixed set-up and result assembly, ~10 ms, included). first use: first simulate() of "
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


# ------------------------------------------------------------------------------ section 6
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


# ------------------------------------------------------------------------------ section 7
def section_firmware(cfg: Config, work: Path) -> dict:
    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    fw = None
    json_path = work / "firmware_check.json"
    proc = subprocess.run([sys.executable, "-m", "msrm_sym.firmware.check", "generated/float",
                           "--json", str(json_path)], cwd=ROOT, capture_output=True, text=True,
                          check=False)
    note = ""
    if json_path.is_file():
        fw = json.loads(json_path.read_text())
    else:
        note = f"firmware check unavailable (exit {proc.returncode}): " \
               f"{(proc.stderr or proc.stdout).strip()[-200:]}"
    per_symbol = {}
    if fw:
        for f in fw.get("files", {}).values():
            per_symbol.update(f.get("functions", {}))
    rows, res = [], {}
    for name, e in manifest["functions"].items():
        sym = e["symbol"]
        f = per_symbol.get(sym, {})
        res[name] = {"role": e["role"], "n_instructions": e["work"]["n_instructions"],
                     "sz_w": e["work"]["sz_w"], "flash_B": f.get("flash"),
                     "stack_B": f.get("worst_stack", f.get("stack"))}
        rows.append([e["role"], name, e["work"]["n_instructions"], e["work"]["sz_w"],
                     f.get("flash"), f.get("worst_stack", f.get("stack"))])
    say(table(rows, ["role", "function", "instructions", "work doubles", "M4F flash B",
                     "M4F stack B"], "7. Firmware footprint (generated/manifest.json; "
                                     "Cortex-M4F from msrm_sym.firmware.check generated/float)"))
    total = fw.get("total") if fw else None
    if total:
        say(f"   total flash {total['flash']} B, largest stack {total['max_worst_stack']} B, "
            f"check {'OK' if fw.get('ok') else 'FAILED'}")
    if note:
        say("   " + note)
    return {"functions": res, "total": total, "note": note}


# ------------------------------------------------------------------------------ targets
def evaluate_targets(measured: dict) -> list[dict]:
    out, rows = [], []
    for key, (limit, kind, unit) in TARGETS.items():
        value = measured.get(key)
        if value is None:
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


def machine_info() -> dict:
    cpu_model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu_model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for mod in ("numpy", "sympy", "scipy", "pydy", "Cython", "matplotlib"):
        try:
            versions[mod] = __import__(mod).__version__
        except ImportError:
            versions[mod] = None
    cc = subprocess.run(["cc", "--version"], capture_output=True, text=True, check=False)
    return {"processor": platform.processor(), "cpu_model": cpu_model,
            "cpu_count": os.cpu_count(), "platform": platform.platform(),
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats, n up to 3 (about a minute or two)")
    parser.add_argument("--out", default=str(HERE / "results.json"), help="results JSON")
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
    start = time.perf_counter()
    info = machine_info()
    say(f"msrm_sym benchmarks ({'quick' if cfg.quick else 'full'}), "
        f"{datetime.datetime.now().isoformat(timespec='seconds')}")
    say(f"machine: {info['cpu_model'] or info['processor']} x {info['cpu_count']} "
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
        ("paper", lambda: section_paper(cfg)),
        ("peers", lambda: section_peers(cfg, work)),
        ("setup", lambda: section_setup(cfg, results["peers"], work)),
        ("scaling", lambda: section_scaling(cfg)),
        ("montecarlo", lambda: section_montecarlo(cfg)),
        ("firmware", lambda: section_firmware(cfg, work)),
    ]
    for name, fn in sections:
        t0 = time.perf_counter()
        results[name] = fn()
        results[name + "_section_s"] = time.perf_counter() - t0
        say()
    measured = {
        "paper_fused_ms": results["paper"]["fused_ms"],
        "python_extra_us_per_tick": results["paper"]["python_extra_us_per_tick"],
        "pd_speedup_vs_pydy_rk4": results["peers"]["pd_speedup_vs_pydy_rk4"],
        "pd_speedup_vs_sympy_rk4": results["peers"]["pd_speedup_vs_sympy_rk4"],
        "pd_speedup_vs_pydy_rk4 [SX inlined]": results["peers"]["pd_speedup_vs_pydy_rk4_sx"],
        "pd_speedup_vs_sympy_rk4 [SX inlined]": results["peers"]["pd_speedup_vs_sympy_rk4_sx"],
        "setup_n2_s": results["setup"]["msrm_sym"]["total_s"],
    }
    results["targets"] = evaluate_targets(measured)
    missed = {t["target"] for t in results["targets"] if not t["met"]}
    if missed:
        say()
        say("Where the time goes (missed targets)")
    if "paper_fused_ms" in missed:
        results["paper"]["breakdown"] = paper_breakdown(cfg, results["paper"])
        results["paper"]["fused_profile"] = engine_profile("fused", 10.0)
    if "python_extra_us_per_tick" in missed:
        results["paper"]["python_profile"] = engine_profile("python")
        results["paper"]["python_estimate"] = python_loop_estimate()
    if any(m.startswith("pd_speedup") for m in missed):
        results["peers"]["breakdown_us"] = peer_breakdown(results["peers"])
    if "setup_n2_s" in missed:
        s = results["setup"]["msrm_sym"]
        say(f"   msrm_sym set-up: derive {s['derive_s']:.2f} s, generate {s['generate_s']:.2f}"
            f" s, compile {s['compile_s']:.2f} s (gcc -O2 on the host C of all roles)")
    shutil.rmtree(work, ignore_errors=True)
    total = time.perf_counter() - start
    results["total_s"] = total
    say()
    say(f"total benchmark time {total:.1f} s; results in {Path(args.out).name}, "
        f"plot in scaling.png")
    Path(args.out).write_text(json.dumps(_jsonable(results), indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

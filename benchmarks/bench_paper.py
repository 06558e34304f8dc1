"""Section 2: the paper scenario (ABSM, 10 s, 1 kHz) on every engine, and where its time goes."""

from __future__ import annotations

import cProfile
import io
import pstats
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
from baseline import (
    BASELINE_COMMIT,
    ISSUE_C_US_PER_TICK,
    ISSUE_PAPER_TICKS,
    ISSUE_TARGET_MS,
    WANTED_SPEEDUP,
    baseline_runner,
)
from timing import Config, compare, say, table, us

import msrm_sym as ms


def paper_chunk_runner(chunk: str = "chunk", flavour: str = "default", **overrides):
    """The fused engine's compiled chunk called directly (no result assembly): C time.
    ``chunk="chunk_shared"``: the tick for a plant equal to the model, ``"chunk_geometry"``:
    for a plant with the model's geometry (what the paper's 10 % error runs; shared.py);
    ``flavour``: the libraries' build flavour (``"fma"``: fused multiply-add).
    Returns (run() -> final [q, qd], the tick's input values, scenario)."""
    from msrm_sym.simulation import run_inputs as engine
    from msrm_sym.simulation.library import CHUNK_TICKS, simulation_library
    from msrm_sym.simulation.scenario import load_scenario
    from msrm_sym.symbolic.model_functions import Structure

    sc = load_scenario("paper", **{"controller": "absm", **overrides})
    nominal = ms.RobotParams(n_modules=sc.n_modules)
    nq = 2 * sc.n_modules
    model = ms.load(nominal)
    lib = simulation_library(Structure.of(nominal), sc.run.rk4_substeps, sc.impedance.form,
                             "torque", flavour)
    from msrm_sym.simulation.engines.fused import handle_of

    h = handle_of(lib, chunk)
    g_vec, o_vec, prof = engine.controller_vectors(sc)
    q0 = np.asarray(sc.run.set_point, float)
    x0 = np.concatenate([sc.run.initial_q, sc.run.initial_qd]).astype(float)
    st0 = np.asarray(model.call("initial_state", x0[:nq], x0[nq:], q0), float)
    named = {"q0": q0, "params_nominal": nominal.to_vector(), "gains": g_vec, "options": o_vec,
             "profile": prof,
             "params_true": engine.plant_parameters(sc, nominal),
             "forces": engine.force_vector(sc), "actuators": np.asarray(sc.actuators.vector),
             "trajectory": np.asarray(sc.trajectory_vector, float)}
    for name, value in named.items():
        if name in h.inputs:
            h[name][:] = value
    values = tuple(named.values())
    z0 = np.concatenate([[0.0], x0, st0])
    if sc.n_ticks % CHUNK_TICKS:
        raise ValueError(f"{sc.n_ticks} ticks are not whole chunks of {CHUNK_TICKS}")
    n_chunks = sc.n_ticks // CHUNK_TICKS

    z, z_next = h["z"], h["z_next"]

    def run():
        z[:] = z0
        for _ in range(n_chunks):
            h()
            z[:] = z_next[:, -1]
        return z[1 : 1 + 2 * nq].copy()

    return run, [z0, *values], sc


CASADI_C_ROW = "the same tick, CasADi's C (both branches of each select)"
CASADI_C_FINAL = "geometry chunk, CasADi's C"
FULL_FORM_ROW = "the same tick, predicated C without the speculative form"
FULL_FORM_FINAL = "geometry chunk, full form only"


def casadi_geometry_chunk(tick: ca.Function, args: list, sc, work: Path):
    """The geometry chunk (what the paper run takes) as CasADi's own C (``mapaccum`` of the
    same SX tick ``tick``, shared.geometry_tick, both branches of every select evaluated),
    compiled with the cache's flags: the side-by-side reference of the predicated C
    (codegen/backends/predicated.py). ``args``: the tick's input values, ``sc`` the scenario
    (paper_chunk_runner). Returns run() -> final [q, qd]."""
    from closed_loop import _compile

    chunk = _mapped_chunk(tick, "casadi_chunk_geometry")
    work.mkdir(parents=True, exist_ok=True)
    cg = ca.CodeGenerator("casadi_chunk_geometry.c", {"with_header": False})
    cg.add(chunk)
    cg.generate(str(work) + "/")
    _compile(work / "casadi_chunk_geometry.c", work / "libcasadi_chunk_geometry.so")
    return _chunk_runner(work / "libcasadi_chunk_geometry.so", chunk, tick, args, sc)


def full_form_geometry_chunk(tick: ca.Function, args: list, sc, work: Path):
    """The geometry chunk as the predicated C without its speculative form
    (``predicated.chunk_source`` without a Speculation: every guarded block tested at run
    time), compiled with the cache's flags: what the speculative tick is measured against
    (docs/design.md §8, "A speculative tick"). Returns run() -> final [q, qd]."""
    from closed_loop import _compile

    from msrm_sym.codegen.backends.predicated import chunk_source
    from msrm_sym.simulation.library import CHUNK_TICKS

    chunk = _mapped_chunk(tick, "full_form_chunk_geometry")
    work.mkdir(parents=True, exist_ok=True)
    source = work / "full_form_chunk_geometry.c"
    source.write_text(chunk_source(tick, chunk.name(), CHUNK_TICKS))
    _compile(source, work / "libfull_form_chunk_geometry.so")
    return _chunk_runner(work / "libfull_form_chunk_geometry.so", chunk, tick, args, sc)


def _mapped_chunk(tick: ca.Function, name: str) -> ca.Function:
    """CHUNK_TICKS ticks of ``tick`` (mapaccum over z, the constants once): the chunk's
    ports, which CasADi's C and the predicated C share."""
    from msrm_sym.simulation.library import CHUNK_TICKS

    mapped = tick.mapaccum("chunk_mapped", CHUNK_TICKS, 1)
    margs = tick.mx_in()  # the constants once, broadcast over the chunk, as the engine's
    return ca.Function(name, margs, mapped.call(margs))


def _chunk_runner(library: Path, chunk: ca.Function, tick: ca.Function, args: list, sc):
    """run() -> final [q, qd] of the paper run's whole chunks through ``library``'s
    ``chunk`` (CasADi's calling convention), with the tick's input values ``args``."""
    import ctypes

    from timing import CFunction

    from msrm_sym.simulation.library import CHUNK_TICKS

    h = CFunction(ctypes.CDLL(str(library)), chunk)
    for buf, value in zip(h.inputs, args):
        buf[:] = value
    z0, nz, nx = np.array(args[0]), tick.nnz_in(0), 4 * sc.n_modules
    n_chunks = sc.n_ticks // CHUNK_TICKS  # whole chunks (paper_chunk_runner checks it)

    def run():
        h.inputs[0][:] = z0
        for _ in range(n_chunks):
            h()
            h.inputs[0][:] = h.outputs[0][-nz:]
        return h.inputs[0][1 : 1 + nx].copy()

    return run


def section_paper(cfg: Config, work: Path) -> dict:
    from msrm_sym.codegen.backends.straight_line import guards, with_cse
    from msrm_sym.control.closed_loop import geometry_tick, plant_functions, shared_tick
    from msrm_sym.simulation import simulate
    from msrm_sym.symbolic.model_functions import Structure

    t0 = time.perf_counter()
    r_fused = simulate("paper", controller="absm", engine="fused")
    first_call = time.perf_counter() - t0
    r_python = simulate("paper", controller="absm", engine="python")
    chunk_run, args, sc = paper_chunk_runner("chunk_geometry")  # what simulate() runs
    general_run, _, _ = paper_chunk_runner()
    n_ticks = sc.n_ticks
    tick = plant_functions(Structure(), sc.run.rk4_substeps, sc.impedance.form)["tick"]
    tick_geometry = geometry_tick(tick, sc.n_modules)  # what the fused rows run
    casadi_run = casadi_geometry_chunk(tick_geometry, args, sc, work / "paper_casadi_chunk")
    full_run = full_form_geometry_chunk(tick_geometry, args, sc, work / "paper_full_form_chunk")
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

    # Plant = model (pu = 0): the general chunk and the shared tick (issue 17 item 1).
    nominal_general, _, _ = paper_chunk_runner(pu=0.0)
    nominal_shared, _, _ = paper_chunk_runner("chunk_shared", pu=0.0)
    shared_dev = float(np.max(np.abs(nominal_shared() - nominal_general())))
    fast_variants = {
        "fused simulate()": lambda: simulate("paper", controller="absm", engine="fused"),
        "python simulate()": lambda: simulate("paper", controller="absm", engine="python"),
        "fused chunks only (C)": chunk_run,
        CASADI_C_ROW: casadi_run,
        FULL_FORM_ROW: full_run,
        "the same, general chunk (C)": general_run,
        "plant = model: general chunk (C)": nominal_general,
        "plant = model: shared tick (C)": nominal_shared,
    }
    # The FMA flavour (opt-in: simulate(flavour="fma"), fused multiply-add builds of the
    # simulation libraries) beside the default, where this CPU has FMA.
    fma_skipped = fma_missing()
    if fma_skipped is None:
        r_fma = simulate("paper", controller="absm", engine="fused", flavour="fma")
        fma_chunk_run, _, _ = paper_chunk_runner("chunk_geometry", "fma")
        fast_variants[FMA_ROW] = lambda: simulate("paper", controller="absm", engine="fused",
                                                  flavour="fma")
        fast_variants[FMA_C_ROW] = fma_chunk_run
    fast = compare(fast_variants, cfg.repeats, target_s=None)
    # Issue 17's own measure, on which the paper targets are judged: CPU-time minima over
    # interleaved rounds (time other jobs take from the shared cores is not counted).
    cpu_variants = {"fused simulate()": fast_variants["fused simulate()"],
                    "python simulate()": fast_variants["python simulate()"],
                    "fused chunks only (C)": chunk_run}
    if fma_skipped is None:
        cpu_variants.update({row: fast_variants[row] for row in (FMA_ROW, FMA_C_ROW)})
    baseline = baseline_runner()  # issue 17's starting code, or why it is not available
    if not isinstance(baseline, str):
        cpu_variants[BASELINE_ROW] = baseline[0]
    cpu = compare(cpu_variants, 2 * cfg.repeats, target_s=None, clock=time.process_time)
    slow = compare({"interpreter: tick in a Python loop": interp_loop,
                    "interpreter: tick mapaccum": interp_mapaccum},
                   cfg.medium_repeats, target_s=None)
    finals = {"python": r_python.final_state, "fused chunks only (C)": chunk_run(),
              "general chunk": general_run(), CASADI_C_FINAL: casadi_run(),
              FULL_FORM_FINAL: full_run(),
              "interpreter loop": interp_loop(), "interpreter mapaccum": interp_mapaccum()}
    if fma_skipped is None:  # another rounding of the same operations: to 1e-9, not bits
        finals.update({FMA_ROW: r_fma.final_state, FMA_C_ROW: fma_chunk_run()})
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
    c_gap = us(fast["the same, general chunk (C)"].median - c_s) / n_ticks
    say(f"   Python loop costs {extra:.2f} us per tick over fused; at least {c_gap:.2f} us of "
        "it is C: its three compiled calls are CasADi's general C (both branches, the "
        "plant's own kinematics), like the general chunk, which runs that much per tick over "
        "the fused one (predicated, the model's geometry); over the general chunk "
        f"{extra - c_gap:.2f} us.")
    fused_cpu, c_cpu = cpu["fused simulate()"].min, cpu["fused chunks only (C)"].min
    extra_cpu = us(cpu["python simulate()"].min - fused_cpu) / n_ticks
    say(f"   CPU-time minima over {2 * cfg.repeats} interleaved rounds (issue 17's measure; "
        f"the targets are judged on it): fused simulate() {fused_cpu * 1e3:.1f} ms, of which "
        f"{c_cpu * 1e3:.1f} ms in the chunks' C; python simulate() "
        f"{cpu['python simulate()'].min * 1e3:.1f} ms, {extra_cpu:.2f} us per tick over "
        "fused. The wall-clock medians above also count what other jobs took from the "
        "shared cores.")
    fma = fma_report(cpu, fast, dev, fma_skipped)
    side_by_side = baseline_report(cpu, r_fused.final_state, baseline, n_ticks)
    say(f"   Fused = {c_s * 1e3:.1f} ms "
        f"in the compiled chunks + {(fused_s - c_s) * 1e3:.1f} ms set-up and result "
        f"assembly. Final states agree to {max(dev.values()):.1e} (fused is the reference). "
        f"First call of the process (loads/compiles the libraries): {first_call:.2f} s.")
    sx_geometry = with_cse(tick_geometry)
    n_guarded = len(guards(sx_geometry))
    predicated_x = c_s / fast[CASADI_C_ROW].median
    say(f"   The fused chunks are predicated C (codegen/backends/predicated.py): {n_guarded} of "
        "the "
        f"geometry tick's {sx_geometry.n_instructions()} instructions are values that one "
        "branch of a select keeps, computed only when it keeps them; "
        f"{predicated_x:.2f}x the time of CasADi's C of the same tick (which evaluates both "
        f"branches), final states equal to {dev[CASADI_C_FINAL]:.1e}.")
    speculative_x = c_s / fast[FULL_FORM_ROW].median
    say(f"   Each tick first runs the speculative form (straight_line.py, Speculation: the arc "
        "functions' series regime and the step's flags at their defaults assumed, checked, "
        "the full form after a miss): the chunks take "
        f"{speculative_x:.2f}x the time of the same predicated C without it, final states "
        f"equal to {dev[FULL_FORM_FINAL]:.1e}.")
    shared_x = (fast["plant = model: general chunk (C)"].median
                / fast["plant = model: shared tick (C)"].median)
    say(f"   Plant = model (no uncertainty): the shared tick (M, h once for the controller "
        f"and the first RK4 stage, selected automatically) runs {shared_x:.2f}x the general "
        f"chunk; final states differ by {shared_dev:.1e} (bit-identical: 0). The headline "
        "row above is the paper's 10 % mismatch, which runs the geometry chunk (shared.py).")
    ops = tick_operations(tick)
    say(f"   {ops['arithmetic']} arithmetic operations per tick ({ops['divisions']} divisions, "
        f"{ops['transcendental']} sqrt/sin/cos/tanh, {ops['selects']} if_else selects): "
        f"{ops['arithmetic'] / LOWER_BOUND_OPS:.2f}x issue 17's op-count lower bound of the "
        f"same algorithm ({LOWER_BOUND_OPS} per tick); "
        f"{c_s * 1e9 / n_ticks / ops['arithmetic']:.2f} ns per operation.")
    ops_shared = tick_operations(shared_tick(tick))
    ops_geometry = tick_operations(tick_geometry)
    say(f"   Shared tick (plant = model): {ops_shared['arithmetic']} arithmetic operations "
        f"({ops_shared['arithmetic'] / LOWER_BOUND_OPS:.2f}x the lower bound); geometry tick "
        f"(the plant's dynamic parameters differ, as in this scenario: what the fused rows "
        f"run): {ops_geometry['arithmetic']} ({ops_geometry['arithmetic'] / LOWER_BOUND_OPS:.2f}x)"
        "; the target is measured on the general tick (any plant).")
    return {"n_ticks": n_ticks, "times": {k: v.as_dict() for k, v in times.items()},
            "fused_ms": fused_s * 1e3, "c_chunks_ms": c_s * 1e3,
            "fused_cpu_min_ms": fused_cpu * 1e3, "c_chunks_cpu_min_ms": c_cpu * 1e3,
            "python_extra_cpu_us_per_tick": extra_cpu,
            "cpu_times": {k: v.as_dict() for k, v in cpu.items()},
            "python_extra_us_per_tick": extra, "python_extra_over_general_us": extra - c_gap,
            "final_state_deviation": dev,
            "first_call_s": first_call, "operations_per_tick": ops,
            "ops_vs_lower_bound": ops["arithmetic"] / LOWER_BOUND_OPS,
            "shared_tick_speedup": shared_x, "shared_tick_operations": ops_shared,
            "geometry_tick_operations": ops_geometry,
            "shared_tick_final_deviation": shared_dev,
            "predicated_vs_casadi_c": predicated_x, "geometry_tick_guarded": n_guarded,
            "speculative_vs_full_form": speculative_x,
            **fma, **side_by_side}


FMA_ROW = "fused simulate(), FMA flavour"
FMA_C_ROW = "fused chunks only (C), FMA flavour"


def fma_missing() -> str | None:
    """Why this machine has no FMA flavour (msrm_sym.artifacts.build.check_flavour), or None."""
    from msrm_sym.artifacts.build import FlavourUnavailableError, check_flavour

    try:
        check_flavour("fma")
    except FlavourUnavailableError as exc:
        return str(exc)
    return None


def fma_report(cpu: dict, fast: dict, dev: dict, skipped: str | None) -> dict:
    """Print the FMA flavour's paper run beside the default's (CPU-time minima of the same
    interleaved rounds, wall medians); returns the results' entries (``fma_skipped``: why
    there are none)."""
    if skipped is not None:
        say(f"   FMA flavour not run: {skipped}.")
        return {"fma_skipped": skipped}
    fma_cpu, fma_c = cpu[FMA_ROW].min, cpu[FMA_C_ROW].min
    default_cpu, default_c = cpu["fused simulate()"].min, cpu["fused chunks only (C)"].min
    worst = max(dev[FMA_ROW], dev[FMA_C_ROW])
    from msrm_sym.artifacts.build import flavour_cflags

    flags = " ".join(flavour_cflags(("-ffp-contract=off",), "fma"))
    say(f"   FMA flavour (simulate(flavour='fma'): {flags} builds of the "
        f"simulation libraries), CPU-time minima: fused simulate() {fma_cpu * 1e3:.1f} ms "
        f"(default {default_cpu * 1e3:.1f} ms, {fma_cpu / default_cpu:.2f}x), chunks' C "
        f"{fma_c * 1e3:.1f} ms (default {default_c * 1e3:.1f} ms, {fma_c / default_c:.2f}x); "
        f"wall medians {fast[FMA_ROW].median * 1e3:.1f} / "
        f"{fast['fused simulate()'].median * 1e3:.1f} ms. Final state within {worst:.1e} of "
        "the default flavour's (another rounding, not its bits).")
    return {"fused_fma_cpu_min_ms": fma_cpu * 1e3, "c_chunks_fma_cpu_min_ms": fma_c * 1e3,
            "fused_fma_ms": fast[FMA_ROW].median * 1e3,
            "c_chunks_fma_ms": fast[FMA_C_ROW].median * 1e3,
            "fma_vs_default_cpu": fma_cpu / default_cpu,
            "fma_c_vs_default_c_cpu": fma_c / default_c, "fma_final_deviation": worst}


def fma_profile(paper: dict, runs: int = 150) -> dict:
    """Where the FMA flavour's paper run spends its CPU time: the C / Python split of section
    2's rows, and perf's samples (``cpu-clock``) of ``runs`` warm simulate() calls in a child
    by shared object and symbol, where perf is installed and allowed."""
    total, c = paper["fused_fma_cpu_min_ms"], paper["c_chunks_fma_cpu_min_ms"]
    n_ticks = paper["n_ticks"]
    around = total - c
    say(f"   FMA flavour, simulate() {total:.1f} ms of CPU = {c:.1f} ms in the chunks' C "
        f"({c * 1e6 / n_ticks:.0f} ns per tick) + {around:.1f} ms around it (set-up, "
        f"result assembly, divergence tests); 15 ms needs the C at "
        f"{(15.0 - around) * 1e6 / n_ticks:.0f} ns per tick with that overhead.")
    shares = perf_shares(
        "import msrm_sym as ms\nms.simulate('paper', controller='absm', flavour='fma')",
        f"for _ in range({runs}): ms.simulate('paper', controller='absm', flavour='fma')")
    if isinstance(shares, str):
        say(f"   perf profile not taken: {shares}.")
        return {"c_ms": c, "around_ms": around, "perf_skipped": shares}
    rows = [[f"{share:.1f} %", dso, symbol, share / 100 * total] for share, dso, symbol
            in shares[:12]]
    say(table(rows, ["CPU share", "object", "symbol", "ms per run"],
              f"   where the FMA paper run's CPU time goes (perf record -e cpu-clock, {runs} "
              "warm simulate() calls)"))
    tick = sum(sh for sh, dso, _ in shares if dso.startswith("libmsrm"))
    libm = sum(sh for sh, dso, _ in shares if dso.startswith("libm."))
    say(f"   The chunk's own instructions {tick:.0f} %, libm (sin/cos, tanh) {libm:.0f} %, "
        f"everything else (Python, numpy, the kernel) {100 - tick - libm:.0f} %: at "
        f"{total:.1f} ms per run, {tick / 100 * total:.1f} + {libm / 100 * total:.1f} + "
        f"{(100 - tick - libm) / 100 * total:.1f} ms.")
    return {"c_ms": c, "around_ms": around, "tick_percent": tick, "libm_percent": libm,
            "perf": [{"share_percent": sh, "object": dso, "symbol": sym}
                     for sh, dso, sym in shares]}


_PERF_LINE = re.compile(r"^\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.+?)\s*$")


def perf_shares(setup: str, loop: str) -> list[tuple[float, str, str]] | str:
    """CPU-time shares (percent, shared object, symbol), largest first, of ``loop`` run in a
    child process after ``setup``: ``perf record -e cpu-clock`` attaches once the child is
    warm, so imports and first builds are not sampled. Returns why not as text where perf
    is missing or not allowed."""
    perf = shutil.which("perf")
    if perf is None:
        return "perf is not installed"
    code = f"{setup}\nimport time\nprint('ready', flush=True)\ntime.sleep(1.0)\n{loop}\n"
    with tempfile.TemporaryDirectory() as tmp:
        data = str(Path(tmp) / "perf.data")
        child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                                 text=True)
        try:
            if child.stdout.readline().strip() != "ready":
                return "the profiled child failed before its loop"
            record = subprocess.run([perf, "record", "-e", "cpu-clock", "-F", "2000", "-o",
                                     data, "-p", str(child.pid)], capture_output=True,
                                    text=True)
        finally:
            child.wait()
        if record.returncode != 0 or not Path(data).is_file():
            return f"perf record failed: {record.stderr.strip().splitlines()[-1:]}"
        report = subprocess.run([perf, "report", "-i", data, "--stdio", "--no-children",
                                 "--sort", "dso,symbol", "-q", "--percent-limit", "0.3"],
                                capture_output=True, text=True)
    # the symbol, without the empty columns perf pads the line with
    shares = [(float(m[1]), m[2], re.split(r"\s{2,}", m[3])[0])
              for m in map(_PERF_LINE.match, report.stdout.splitlines()) if m]
    return sorted(shares, reverse=True) or f"perf report gave no samples: {report.stderr[-200:]}"


BASELINE_ROW = "issue 17's baseline: its chunks (C)"


def baseline_report(cpu: dict, final: np.ndarray, baseline, n_ticks: int) -> dict:
    """Print the paper target judged side by side: today's fused simulate() against the
    chunks of the code issue 17 started from (benchmarks/baseline.py), CPU-time minima of the
    same interleaved rounds. Returns the results' entries (empty if the baseline is not
    available: ``baseline`` is then the reason)."""
    if isinstance(baseline, str):
        say(f"   Issue 17's baseline not run: {baseline}.")
        return {"baseline_skipped": baseline}
    if n_ticks != ISSUE_PAPER_TICKS:
        raise AssertionError(f"the paper run has {n_ticks} ticks, issue 17 measured "
                             f"{ISSUE_PAPER_TICKS}")
    base_s, fused_s = cpu[BASELINE_ROW].min, cpu["fused simulate()"].min
    issue_s = ISSUE_C_US_PER_TICK * 1e-6 * n_ticks
    speedup, wanted = base_s / fused_s, WANTED_SPEEDUP
    dev = float(np.max(np.abs(baseline[0]() - final)))
    say(f"   Side by side with issue 17's baseline (commit {BASELINE_COMMIT[:7]}: CasADi's C "
        f"of its tick, both branches, QR solve, -O2; benchmarks/baseline.py): its chunks take "
        f"{base_s * 1e3:.1f} ms of CPU in these rounds, against the {issue_s * 1e3:.1f} ms "
        f"({ISSUE_C_US_PER_TICK} us per tick) the issue measured: {base_s / issue_s:.2f}x "
        "that time (the machine, or what else runs on its cores, is not what it was then). "
        f"Fused simulate() is {speedup:.2f}x faster than those chunks; the "
        f"{ISSUE_TARGET_MS:g} ms target is {wanted:.2f}x ({issue_s * 1e3:.1f} / "
        f"{ISSUE_TARGET_MS:g}); scaled to the baseline's time then, fused would take "
        f"{fused_s * issue_s / base_s * 1e3:.1f} ms. Final states agree to {dev:.1e}.")
    return {"baseline_c_cpu_min_ms": base_s * 1e3, "baseline_machine_slowdown": base_s / issue_s,
            "speedup_vs_issue_baseline": speedup, "speedup_vs_issue_baseline_wanted": wanted,
            "baseline_final_deviation": dev}


#: Issue 17's estimate of the fewest operations per paper tick of the same algorithm (one
#: controller step, four RK4 stages of M, h and the solve, the load torque, nothing shared
#: or skipped twice): the "within 1.25x of the lower bound" target is measured against it.
LOWER_BOUND_OPS = 8400


def tick_operations(tick: ca.Function) -> dict:
    """Operation counts of one tick (expanded to SX): arithmetic (everything but inputs,
    outputs, constants and copies), divisions, sqrt/sin/cos/tanh and if_else selects."""
    names = {getattr(ca, n): n[3:] for n in dir(ca) if n.startswith("OP_")}
    fn = tick.expand() if tick.is_a("MXFunction") else tick
    counts: dict[str, int] = {}
    for k in range(fn.n_instructions()):
        op = names.get(fn.instruction_id(k), "?")
        counts[op] = counts.get(op, 0) + 1
    return {"arithmetic": sum(v for k, v in counts.items()
                              if k not in ("CONST", "INPUT", "OUTPUT", "ASSIGN")),
            "divisions": counts.get("DIV", 0),
            "transcendental": sum(counts.get(k, 0) for k in ("SQRT", "SIN", "COS", "TANH")),
            "selects": counts.get("IF_ELSE_ZERO", 0), "by_operation": counts}


def paper_breakdown(cfg: Config, paper: dict) -> dict:
    """Where the fused time goes: operations per tick and ns per operation."""
    from msrm_sym.control.closed_loop import plant_functions
    from msrm_sym.control.step import control_functions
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
    """What one tick of python_loop.run costs in Python: compiled calls and small array
    writes, counted in its source and timed one by one."""
    import inspect
    import re

    from msrm_sym.simulation.engines import python_loop as loop

    src = inspect.getsource(loop.run)
    body = src[src.index("for k in range(n_ticks)"):]
    body = body[: body.index("_forces_at")] if "_forces_at" in body else body
    lines = [ln.strip() for ln in body.splitlines()[1:]]
    writes = sum(bool(re.match(r"^[\w.]+\[.+\]\s*=(?!=)", ln)) for ln in lines)
    calls = sum(bool(re.search(r"\b\w*_(h|call)\(\)$", ln)) for ln in lines)
    model = ms.load()
    cheap = model.handle("damping_forces") if "damping_forces" in model.specs else None
    a, b4 = np.zeros(4), np.ones(4)
    row = np.zeros(62)
    variants = {"4-vector write a[:] = b": lambda: a.__setitem__(slice(None), b4),
                "record slice write row[1:5] = b": lambda: row.__setitem__(slice(1, 5), b4)}
    if cheap is not None:
        variants["handle call, 31-instruction function"] = cheap.caller()  # as the loop calls
    t = compare(variants, 5, target_s=0.02)
    write_us = us(t["4-vector write a[:] = b"].median)
    call_us = us(t["handle call, 31-instruction function"].median) if cheap else float("nan")
    est = writes * write_us + calls * call_us
    say(f"   python_loop.run, per tick: {calls} compiled calls (~{call_us:.2f} us each "
        f"without their C work) and {writes} small array writes (~{write_us:.2f} us each): "
        f"~{est:.1f} us of Python per tick before any other bookkeeping.")
    return {"compiled_calls": calls, "array_writes": writes, "call_us": call_us,
            "write_us": write_us, "estimate_us": est}

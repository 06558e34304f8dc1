"""Section 3: the inverse-dynamics PD closed loop, msrm_sym against SymPy+numpy and PyDy+Cython."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import peer_jax
from closed_loop import (
    KD,
    KP,
    Q_REF,
    STEPS,
    X0,
    MsrmPD,
    closed_loop_deriv,
    closed_loop_deriv_shared,
    odeint_rollout,
    rk4_rollout,
)
from timing import Config, compare, say, table, us

import msrm_sym as ms

ODEINT = "PyDy+Cython odeint (tol 1e-12)"
JAX = "JAX jit + lax.scan (CPU)"


def batch_comparison(cfg: Config, pd, jax_pd, p_msrm: np.ndarray, p_peer: np.ndarray) -> dict:
    """B independent plants (masses and stiffnesses +-10 %): msrm_sym's MX rollout called once
    per plant against one ``jax.jit(jax.vmap(rollout))`` call; runs per second, one process."""
    import peers

    n_plants = 16 if cfg.quick else 64
    rng = np.random.default_rng(17)
    nominal = ms.RobotParams()
    plants = []
    for _ in range(n_plants):
        scale = rng.uniform(0.9, 1.1, 3)
        plants.append(dataclasses.replace(nominal, mass=nominal.mass * scale[0],
                                      k_psi=nominal.k_psi * scale[1],
                                      k_phi=nominal.k_phi * scale[2]))
    msrm_p = [pl.to_vector() for pl in plants]
    peer_p = np.stack([peers.peer_parameters(pl) for pl in plants])
    x0s = np.tile(X0, (n_plants, 1))
    t0 = time.perf_counter()
    jax_pd.batch(x0s, peer_p)
    jax_compile = time.perf_counter() - t0
    out = {}

    def msrm_loop():
        out["msrm"] = np.stack([pd.fused("mx", params=p) for p in msrm_p])

    def jax_vmap():
        out["jax"] = jax_pd.batch(x0s, peer_p)

    t = compare({"msrm_sym MX, one call per plant": msrm_loop,
                 "JAX jit(vmap(rollout))": jax_vmap}, cfg.medium_repeats, target_s=None)
    pd.fused("mx", params=p_msrm)  # restore the nominal plant
    dev = float(np.max(np.abs(out["msrm"] - out["jax"])))
    if not dev <= 1e-9:
        raise AssertionError(f"batched trajectories differ by {dev:.1e}")
    rows = [[name, v.min, v.median, n_plants / v.median, f"{v.spread:.0%}"]
            for name, v in t.items()]
    say(table(rows, ["batch path", "min s", "median s", "runs/s", "spread"],
              f"   {n_plants} independent plants (m, k_psi, k_phi +-10 %), PD closed loop "
              f"10 s each, in one process (XLA may use several threads); JAX vmap compile "
              f"{jax_compile:.1f} s; "
              f"trajectories agree to {dev:.1e}"))
    ratio = t["JAX jit(vmap(rollout))"].median / t["msrm_sym MX, one call per plant"].median
    return {"n_plants": n_plants, "jax_vmap_compile_s": jax_compile, "deviation": dev,
            "times": {k: v.as_dict() for k, v in t.items()},
            "speed": {"pd_batch_speedup_vs_jax_vmap": ratio}}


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

    # SymPy: M and h once per stage for controller and plant (the cheapest numpy form);
    # PyDy: its Cython M, h for the controller and its generated ODE rhs for the plant.
    d_sym = closed_loop_deriv_shared(sym.mass_and_bias, p_peer)
    d_pydy = closed_loop_deriv(pdy.mass_and_bias, pdy.plant_rhs, p_peer)
    trajs = {}
    ode = {}

    def keep(name, fn):
        def run():
            trajs[name] = fn()
        return run

    def run_odeint():
        ode["t"], ode["x"], ode["info"] = odeint_rollout(d_pydy)

    ref_name = "msrm_sym fused (MX calls)"
    variants = {
        ref_name: keep(ref_name, lambda: pd.fused("mx")),
        "msrm_sym fused (SX inlined)": keep("msrm_sym fused (SX inlined)",
                                            lambda: pd.fused("sx")),
        "msrm_sym Python loop (MX)": keep("msrm_sym Python loop (MX)",
                                          lambda: pd.python_loop("mx")),
        "msrm_sym Python loop (SX)": keep("msrm_sym Python loop (SX)",
                                          lambda: pd.python_loop("sx")),
        "PyDy+Cython RK4": keep("PyDy+Cython RK4", lambda: rk4_rollout(d_pydy)),
        ODEINT: run_odeint,
        "SymPy+numpy RK4 (M, h once per stage)": keep(
            "SymPy+numpy RK4 (M, h once per stage)", lambda: rk4_rollout(d_sym)),
    }
    jax_skip = peer_jax.available()
    jax_pd = None
    compile_s = {"msrm_sym PD (generate + compile both)": pd.build_s["generate"]
                 + pd.build_s["compile"], "PyDy Cython (plant + controller)": pdy.compile_s}
    if jax_skip is None:
        jax_pd = peer_jax.JaxPD()
        compile_s["JAX XLA (jit rollout, first call)"] = jax_pd.compile_single(p_peer)
        variants[JAX] = keep(JAX, lambda: jax_pd.rollout(p_peer))
    else:
        say(f"   JAX peer skipped: {jax_skip}")
    # Every row is timed in every round (the order rotates), SymPy's too.
    times = compare(variants, cfg.peer_repeats, target_s=None)

    ref = trajs[ref_name]
    checks = {}
    for name, tr in trajs.items():
        checks[name] = {"final": float(np.max(np.abs(tr[-1] - ref[-1]))),
                        "trajectory": float(np.max(np.abs(tr - ref)))}
        if not checks[name]["trajectory"] <= 1e-9:
            raise AssertionError(f"{name}: trajectory differs by {checks[name]['trajectory']}")
    stride = (STEPS) // (ode["t"].size - 1)
    ode_dev = float(np.max(np.abs(ode["x"] - ref[::stride])))
    checks[ODEINT] = {"final": float(np.max(np.abs(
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

    best = times[ref_name].median
    rows = []
    for name, t in times.items():
        c = checks.get(name, {})
        rows.append([name, t.min * 1e3, t.median * 1e3, us(t.median) / STEPS,
                     t.median / best, c.get("trajectory"), f"{t.spread:.0%}"])
    say(table(rows, ["tool / path", "min ms", "median ms", "us/step", "x msrm MX",
                     "max |x - ref|", "spread"],
              "3. Peer comparison: inverse-dynamics PD, 2 modules, RK4 at 1 kHz, 10 s "
              f"(controller in every stage); {cfg.peer_repeats} interleaved rounds"))
    say(f"   reference and headline: {ref_name}, like for like (controller and plant "
        f"evaluate M and h separately, as they must when the controller's model differs "
        f"from the plant's, e.g. in every Monte Carlo run). RK4 rows must match it to 1e-9 "
        f"over all 10001 samples; odeint (LSODA, rtol = atol = 1e-12, "
        f"{ode['info']['nfe']} evaluations) to 1e-7 on a 10 ms grid (RK4 at 1 kHz carries "
        f"its own truncation error). M and h agree to {max(model_dev.values()):.1e}, the "
        f"final holding torque to {max(tau_dev.values()):.1e} (relative).")
    say(f"   start q(0) = {X0[:4].tolist()}, q_ref = {Q_REF.tolist()}: away from kappa = 0, "
        "where the peers' plain sin/kappa closed form loses digits (see closed_loop.py).")
    say(f"   msrm_sym PD step: {pd.n_instructions['mx']} instructions (MX calls, "
        f"expanded) / {pd.n_instructions['sx']} (SX inlined, CSE across controller and "
        f"plant); built in {msrm_build:.2f} s ({pd.cflags}).")
    say("   compile times: " + "; ".join(f"{k} {v:.2f} s" for k, v in compile_s.items()))
    sx = times["msrm_sym fused (SX inlined)"].median
    speed = {
        "pd_speedup_vs_pydy_rk4": times["PyDy+Cython RK4"].median / best,
        "pd_speedup_vs_sympy_rk4": times["SymPy+numpy RK4 (M, h once per stage)"].median
        / best,
        "pd_speedup_vs_pydy_odeint": times[ODEINT].median / best,
        "pd_speedup_vs_pydy_rk4_sx": times["PyDy+Cython RK4"].median / sx,
        "pd_speedup_vs_sympy_rk4_sx": times["SymPy+numpy RK4 (M, h once per stage)"].median
        / sx,
    }
    if jax_pd is not None:
        speed["pd_speedup_vs_jax_jit"] = times[JAX].median / best
    say(f"   speed-up of msrm_sym fused (MX) over PyDy+Cython RK4 / PyDy odeint / SymPy+numpy"
        f" RK4{' / JAX jit' if jax_pd else ''}: {speed['pd_speedup_vs_pydy_rk4']:.1f}x / "
        f"{speed['pd_speedup_vs_pydy_odeint']:.2f}x / {speed['pd_speedup_vs_sympy_rk4']:.0f}x"
        + (f" / {speed['pd_speedup_vs_jax_jit']:.1f}x" if jax_pd else "")
        + f"; with the SX-inlined step (M and h shared by controller and plant, valid only "
        f"when their models coincide) {speed['pd_speedup_vs_pydy_rk4_sx']:.1f}x / "
        f"{speed['pd_speedup_vs_sympy_rk4_sx']:.0f}x over PyDy RK4 / SymPy.")
    batch = batch_comparison(cfg, pd, jax_pd, p_msrm, p_peer) if jax_pd is not None else {}
    speed.update(batch.get("speed", {}))
    return {"reference": ref_name, "times": {k: v.as_dict() for k, v in times.items()},
            "checks": checks, "model_deviation": model_dev, "final_torque_deviation": tau_dev,
            "odeint": ode["info"], "msrm_build_s": msrm_build, "msrm_build": pd.build_s,
            "msrm_step_instructions": pd.n_instructions, "compile_s": compile_s,
            "jax_skipped": jax_skip, "batch": batch, **speed,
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

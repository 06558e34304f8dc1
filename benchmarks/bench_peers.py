"""Section 3: the inverse-dynamics PD closed loop, msrm_sym against SymPy+numpy and PyDy+Cython."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from closed_loop import (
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
from timing import Config, compare, say, table, us

import msrm_sym as ms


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

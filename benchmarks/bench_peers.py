"""Section 3: the inverse-dynamics PD closed loop, msrm_sym against SymPy+numpy, PyDy+Cython and
JAX, like for like: the plant's model differs from the controller's (masses +10 %), as in every
Monte Carlo run."""

from __future__ import annotations

import dataclasses
import time
import types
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
    MsrmPDBatch,
    closed_loop_deriv,
    odeint_rollout,
    rk4_rollout,
)
from timing import Config, compare, one_core, say, table, us

import msrm_sym as ms

REF = "msrm_sym fused, like-for-like: SX, controller model != plant model"
CASADI_C = "msrm_sym fused, like-for-like SX, CasADi's C (both branches of each select)"
MX = "msrm_sym fused, MX calls (controller != plant)"
SHARED = "msrm_sym fused, SX shared M, h (plant = model only)"
PYDY = "PyDy+Cython RK4"
ODEINT = "PyDy+Cython odeint (tol 1e-12)"
ODEINT_MSRM = "msrm_sym like-for-like rhs, odeint (tol 1e-12)"
SYMPY = "SymPy+numpy RK4 (M, h once per model per stage)"
JAX = "JAX closed form (SymPy, lambdified; kappa-safe), jit + lax.scan"
JAX_PLAIN = "JAX closed form, plain sin/kappa (not kappa-safe), jit + lax.scan"
JAX_AD = "JAX autodiff-built M, h (jacfwd, jvp), jit + lax.scan"
#: The JAX rows and their peer_jax models; the first is the reference peer of the targets.
JAX_ROWS = {JAX: "closed_form", JAX_PLAIN: "plain", JAX_AD: "autodiff"}
#: The batch's JAX rows (the plain form gives NaN at the batch's kappa = 0 starts).
JAX_BATCH_ROWS = {"JAX closed form jit(vmap(rollout))": "closed_form",
                  "JAX autodiff jit(vmap(rollout))": "autodiff"}
#: Every peer's final state against msrm_sym's (absolute; the states are O(0.3)).
FINAL_STATE_TOLERANCE = 1e-8
#: The start curvatures of every fourth plant of the batch (module 1, module 2 the next
#: entry): at and near kappa = 0, where a closed form that divides by kappa breaks down.
NEAR_ZERO_KAPPA = (0.0, 1e-9, -1e-6, 1e-4, -1e-3, 3e-2)
#: The plant of the timed rows: the controller's nominal model with every mass +10 %.
PLANT_MASS_FACTOR = 1.1


def relative(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b|."""
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _require(value: float, limit: float, what: str) -> float:
    if not value <= limit:
        raise AssertionError(f"{what}: {value:.1e} > {limit:.0e}")
    return value


def build_checks(pd: MsrmPD, p_ctrl: np.ndarray, p_plant: np.ndarray) -> dict:
    """The like-for-like build equals the MX build with the same vectors (1e-12 relative over
    the trajectory): controller = plant, and a plant 10 % different; the shared build equals
    the MX build with controller = plant; the predicated C equals CasADi's exactly."""
    pd.set_params(p_ctrl, p_ctrl)
    mx_same = pd.fused("mx")
    out = {"sx2 = mx, plant = model": _require(relative(pd.fused("sx2"), mx_same), 1e-12,
                                               "like-for-like vs MX, plant = model"),
           "sx shared = mx, plant = model": _require(relative(pd.fused("sx"), mx_same), 1e-12,
                                                     "shared vs MX, plant = model")}
    pd.set_params(p_ctrl, p_plant)
    out["sx2 = mx, plant != model"] = _require(relative(pd.fused("sx2"), pd.fused("mx")),
                                               1e-12, "like-for-like vs MX, plant != model")
    out["mismatch changes the trajectory by"] = relative(pd.fused("sx2"), mx_same)
    # the predicated C skips only what a select discards: CasADi's C of the same step, bit
    # for bit
    out["sx2 predicated = sx2 CasADi C, plant != model"] = _require(
        relative(pd.fused("sx2p"), pd.fused("sx2")), 0.0, "predicated vs CasADi's C")
    return out


def random_plants(n_plants: int, seed: int = 17) -> list:
    """RobotParams with mass, k_psi, k_phi drawn uniformly within +-10 % of nominal."""
    rng = np.random.default_rng(seed)
    nominal = ms.RobotParams()
    plants = []
    for _ in range(n_plants):
        scale = rng.uniform(0.9, 1.1, 3)
        plants.append(dataclasses.replace(nominal, mass=nominal.mass * scale[0],
                                          k_psi=nominal.k_psi * scale[1],
                                          k_phi=nominal.k_phi * scale[2]))
    return plants


def batch_starts(n_plants: int) -> np.ndarray:
    """(n_plants, 8) start states: X0, and for every fourth plant both modules' curvatures
    from :data:`NEAR_ZERO_KAPPA` (kappa = 0 exactly among them), at rest."""
    x0s = np.tile(X0, (n_plants, 1))
    for k in range(0, n_plants, 4):
        j = k // 4
        x0s[k, 0] = NEAR_ZERO_KAPPA[j % len(NEAR_ZERO_KAPPA)]
        x0s[k, 2] = NEAR_ZERO_KAPPA[(j + 1) % len(NEAR_ZERO_KAPPA)]
    return x0s


def batch_comparison(cfg: Config, pd: MsrmPD, jax_pds: dict, work: Path) -> dict:
    """B independent plants under the nominal controller: the like-for-like step SIMD-batched
    (``MsrmPDBatch``) and one fused call per plant against one ``jax.jit(jax.vmap(...))``
    call per JAX model; runs per second in one process, final states checked against one
    msrm_sym rollout per plant (every fourth plant starts at or near kappa = 0)."""
    import peers

    from msrm_sym.simulation.library import BATCH_LANES

    n_plants = 64 if cfg.quick else 1000
    n_single = min(n_plants, 64)  # the one-call-per-plant row times the first n_single
    plants = random_plants(n_plants)
    nominal = ms.RobotParams()
    pc, pc_peer = nominal.to_vector(), peers.peer_parameters(nominal)
    pps = np.stack([pl.to_vector() for pl in plants])
    pps_peer = np.stack([peers.peer_parameters(pl) for pl in plants])
    x0s = batch_starts(n_plants)
    batched = MsrmPDBatch(pd.fns["sx2"][0], work / "pd_batched", BATCH_LANES)
    pd.set_params(pc, pc)
    single = np.stack([pd.fused("sx2", x0=x0, params_plant=p)[-1] for x0, p in zip(x0s, pps)])
    compile_s = {"msrm_sym SIMD batch (generate + compile)": sum(batched.build_s.values())}
    out: dict[str, np.ndarray] = {}
    cpu: dict[str, list[float]] = {}

    def timed(name, fn):
        def run():
            c0 = time.process_time()
            out[name] = fn()
            cpu.setdefault(name, []).append(time.process_time() - c0)
        return run

    simd = f"msrm_sym like-for-like SX, SIMD batched ({BATCH_LANES} lanes)"
    one = "msrm_sym like-for-like SX, one fused call per plant"
    variants = {
        simd: timed(simd, lambda: batched.final_states(x0s, pc, pps)),
        one: timed(one, lambda: np.stack([pd.fused("sx2", x0=x0, params_plant=p)[-1]
                                          for x0, p in zip(x0s[:n_single], pps[:n_single])])),
    }
    counts = {simd: n_plants, one: n_single}
    vmaps = []
    for row, model in JAX_BATCH_ROWS.items():
        jax_pd = jax_pds.get(model)
        if jax_pd is None:
            continue
        compile_s[f"{row} (first call)"] = jax_pd.compile_batch(x0s, pc_peer, pps_peer)
        variants[row] = timed(row, lambda jax_pd=jax_pd: jax_pd.batch(x0s, pc_peer, pps_peer))
        counts[row] = n_plants
        vmaps.append(row)
    # A JAX call on 1,000 plants lasts minutes: 3 rounds in both modes.
    t = compare(variants, 3, target_s=None)
    for row in vmaps:  # the first call traced, compiled and ran once
        compile_s[f"{row} (first call - median run)"] = \
            compile_s.pop(f"{row} (first call)") - t[row].median
    pd.set_params(pc, pc)
    dev = {simd: _require(relative(out[simd], single), 1e-12, "SIMD batch vs single rollouts"),
           one: _require(relative(out[one], single[:n_single]), 0.0, "single rollouts")}
    final_dev = {name: float(np.max(np.abs(out[name] - single[:counts[name]])))
                 for name in out}
    for row in vmaps:
        _require(final_dev[row], FINAL_STATE_TOLERANCE, f"{row}: final states vs msrm_sym")
        dev[row] = relative(out[row], single)
    per_plant = {name: v.median / counts[name] for name, v in t.items()}
    per_plant_min = {name: v.min / counts[name] for name, v in t.items()}
    rows = [[name, counts[name], v.min, v.median, 1 / per_plant[name],
             float(np.median(cpu[name])) / v.median, final_dev[name], f"{v.spread:.0%}"]
            for name, v in t.items()]
    say(table(rows, ["batch path", "plants", "min s", "median s", "runs/s", "CPU/wall",
                     "max |x_f - ref|", "spread"],
              f"   {n_plants} independent plants (m, k_psi, k_phi +-10 %; every fourth starts "
              f"at kappa in {list(NEAR_ZERO_KAPPA)}) under the nominal controller, PD closed "
              f"loop 10 s each, final states, one process on one core; max |x_f - ref| = "
              f"against one like-for-like rollout per plant (all {n_plants}; JAX rows must "
              f"stay within {FINAL_STATE_TOLERANCE:g}); CPU/wall > 1: the path used more "
              "than one thread"))
    say("   compile times: " + "; ".join(f"{k} {v:.2f} s" for k, v in compile_s.items()))
    speed = {"pd_batch_simd_vs_single": per_plant[one] / per_plant[simd]}
    for row, model in JAX_BATCH_ROWS.items():
        if row not in per_plant:
            continue
        key = "pd_batch_speedup_vs_jax_vmap" + ("" if model == "closed_form" else f"_{model}")
        speed[key] = per_plant[row] / per_plant[simd]
        speed[key + "_on_minima"] = per_plant_min[row] / per_plant_min[simd]
        say(f"   per plant: SIMD batch {per_plant[simd] * 1e3:.2f} ms, one call per plant "
            f"{per_plant[one] * 1e3:.2f} ms, {row} {per_plant[row] * 1e3:.2f} ms: "
            f"{speed[key]:.1f}x on medians ({speed[key + '_on_minima']:.1f}x on minima), "
            f"SIMD {speed['pd_batch_simd_vs_single']:.2f}x single rollouts")
    return {"n_plants": n_plants, "n_single": n_single, "lanes": BATCH_LANES,
            "near_zero_kappa": list(NEAR_ZERO_KAPPA), "compile_s": compile_s,
            "deviation": dev, "final_state_deviation": final_dev,
            "times": {k: v.as_dict() for k, v in t.items()},
            "cpu_over_wall": {k: float(np.median(cpu[k])) / t[k].median for k in t},
            "per_plant_s": per_plant, "speed": speed}


def model_checks(model, peer_list, p_peer: np.ndarray) -> dict:
    """M and h of each peer against msrm_sym's (relative, at the start and a moving state)."""
    states = [X0, np.concatenate([Q_REF, [0.3, -0.2, 0.5, 0.1]])]
    out = {}
    for peer in peer_list:
        worst = 0.0
        for x in states:
            m_p, h_p = peer.mass_and_bias(x[:4], x[4:], p_peer)
            worst = max(worst, relative(m_p, model.mass_matrix(x[:4])),
                        relative(h_p, model.bias_forces(x[:4], x[4:])))
        out[peer.name] = _require(worst, 1e-9, f"{peer.name}: M/h vs msrm_sym")
    return out


#: States at and near kappa = 0 for :func:`kappa_zero_checks` (q, qd).
KAPPA_ZERO_STATES = (np.array([0.0, 0.2, 1e-9, 0.1, 0.3, -0.2, 0.5, 0.1]),
                     np.array([-1e-6, -0.4, 0.0, 0.7, -0.1, 0.4, 0.2, -0.3]))


def kappa_zero_checks(model, peer_list, p_peer: np.ndarray, required: set[str]) -> dict:
    """M and h of each peer against msrm_sym's at and near kappa = 0 (relative; NaN where a
    peer's closed form divides by kappa = 0): required to 1e-9 for the peers named in
    ``required`` (the kappa-safe ones), recorded for the others."""
    out = {}
    for peer in peer_list:
        worst = 0.0
        with np.errstate(all="ignore"):
            for x in KAPPA_ZERO_STATES:
                m_p, h_p = peer.mass_and_bias(x[:4], x[4:], p_peer)
                m_p, h_p = np.asarray(m_p, float), np.asarray(h_p, float)
                devs = [relative(m_p, model.mass_matrix(x[:4])),
                        relative(h_p, model.bias_forces(x[:4], x[4:]))]
                worst = float("nan") if np.isnan(devs).any() or np.isnan(worst) \
                    else max(worst, *devs)
        out[peer.name] = (_require(worst, 1e-9, f"{peer.name}: M/h at kappa = 0")
                          if peer.name in required else worst)
    return out


def holding_torque_checks(model, peer_list, p_peer: np.ndarray, xf: np.ndarray) -> dict:
    """The controller's torque at the final state (gravity + springs at q_ref), relative."""
    u = -KP * (xf[:4] - Q_REF) - KD * xf[4:]
    tau_ref = model.mass_matrix(xf[:4]) @ u + model.bias_forces(xf[:4], xf[4:])
    out = {}
    for peer in peer_list:
        m_p, h_p = peer.mass_and_bias(xf[:4], xf[4:], p_peer)
        out[peer.name] = _require(relative(m_p @ u + h_p, tau_ref), 1e-9,
                                  f"{peer.name}: final torque")
    return out


def section_peers(cfg: Config, work: Path) -> dict:
    """Section 3 on one core (``timing.one_core``: JAX then runs its kernels in order)."""
    with one_core() as core:
        out = _section_peers(cfg, work)
    out["pinned_core"] = core
    return out


def _section_peers(cfg: Config, work: Path) -> dict:
    import peers
    from sympy.core.cache import clear_cache

    params = ms.RobotParams()
    plant = dataclasses.replace(params, mass=params.mass * PLANT_MASS_FACTOR)
    model = ms.load(params)
    p_ctrl, p_plant = params.to_vector(), plant.to_vector()
    q_ctrl, q_plant = peers.peer_parameters(params), peers.peer_parameters(plant)

    t0 = time.perf_counter()
    pd = MsrmPD(ms.SymbolicModel(params).functions, work / "pd", p_ctrl, p_plant)
    msrm_build = time.perf_counter() - t0
    clear_cache()
    sym = peers.derive_sympy(2)
    clear_cache()
    pdy = peers.derive_pydy(2, tmp_dir=str(work / "pydy0"))
    model_dev = model_checks(model, (sym, pdy), q_ctrl)
    builds = build_checks(pd, p_ctrl, p_plant)  # leaves (controller, plant) = (p_ctrl, p_plant)
    shared_ref = None

    # Every peer with the same mismatch: controller M, h from the nominal parameters, the
    # plant's right-hand side (its own M, h, a solve) from the plant's.
    d_sym = closed_loop_deriv(sym.mass_and_bias, sym.plant_rhs, q_ctrl, q_plant)
    d_pydy = closed_loop_deriv(pdy.mass_and_bias, pdy.plant_rhs, q_ctrl, q_plant)
    trajs, ode = {}, {}

    def keep(name, fn):
        def run():
            trajs[name] = fn()
        return run

    def run_odeint():
        ode["t"], ode["x"], ode["info"] = odeint_rollout(d_pydy)

    def run_odeint_msrm():
        ode["msrm_t"], ode["msrm_x"], ode["msrm_info"] = pd.odeint()

    variants = {
        REF: keep(REF, lambda: pd.fused("sx2p")),
        CASADI_C: keep(CASADI_C, lambda: pd.fused("sx2")),
        MX: keep(MX, lambda: pd.fused("mx")),
        SHARED: keep(SHARED, lambda: pd.fused("sx")),
        "msrm_sym Python loop, like-for-like SX": keep(
            "msrm_sym Python loop, like-for-like SX", lambda: pd.python_loop("sx2")),
        "msrm_sym Python loop, MX calls": keep("msrm_sym Python loop, MX calls",
                                               lambda: pd.python_loop("mx")),
        PYDY: keep(PYDY, lambda: rk4_rollout(d_pydy)),
        ODEINT: run_odeint,
        ODEINT_MSRM: run_odeint_msrm,
        SYMPY: keep(SYMPY, lambda: rk4_rollout(d_sym)),
    }
    jax_skip = peer_jax.available()
    jax_pds: dict[str, peer_jax.JaxPD] = {}  # by model
    compile_s = {"msrm_sym PD (generate + compile, 3 builds)": pd.build_s["generate"]
                 + pd.build_s["compile"], "PyDy Cython (plant + controller)": pdy.compile_s}
    peer_list = [sym, pdy]
    if jax_skip is None:
        for row, kind in JAX_ROWS.items():
            jax_pd = jax_pds[kind] = peer_jax.JaxPD(kind)
            compile_s[f"JAX XLA {kind} (jit rollout, first call)"] = jax_pd.compile_single(
                q_ctrl, q_plant)
            variants[row] = keep(row, lambda jax_pd=jax_pd: jax_pd.rollout(q_ctrl, q_plant))
            peer_list.append(types.SimpleNamespace(name=f"jax {kind}",
                                                   mass_and_bias=jax_pd.mass_and_bias))
    else:
        say(f"   JAX peer skipped: {jax_skip}")
    model_dev.update(model_checks(model, peer_list[2:], q_ctrl))
    kappa_zero = kappa_zero_checks(model, peer_list, q_ctrl,
                                   {"jax closed_form", "jax autodiff"})
    # Every row is timed in every round (the order rotates), SymPy's too.
    times = compare(variants, cfg.peer_repeats, target_s=None)
    for row, kind in JAX_ROWS.items():
        if kind in jax_pds:
            compile_s[f"JAX XLA {kind} (jit rollout, first call - median run)"] = \
                compile_s.pop(f"JAX XLA {kind} (jit rollout, first call)") - times[row].median

    ref = trajs[REF]
    pd.set_params(p_ctrl, p_ctrl)
    shared_ref = pd.fused("mx")  # the shared build's plant is the controller's model
    pd.set_params(p_ctrl, p_plant)
    checks = {}
    for name, tr in trajs.items():
        against = shared_ref if name == SHARED else ref
        checks[name] = {"final": _require(float(np.max(np.abs(tr[-1] - against[-1]))),
                                          FINAL_STATE_TOLERANCE, f"{name}: final state"),
                        "trajectory": _require(float(np.max(np.abs(tr - against))), 1e-9,
                                               f"{name}: trajectory")}
    stride = STEPS // (ode["t"].size - 1)
    checks[ODEINT] = {"final": float(np.max(np.abs(ode["x"][-1] - ref[-1]))),
                      "trajectory": _require(float(np.max(np.abs(ode["x"] - ref[::stride]))),
                                             1e-7, "odeint vs RK4"), "tolerance": 1e-7}
    checks[ODEINT_MSRM] = {
        "final": float(np.max(np.abs(ode["msrm_x"][-1] - ref[-1]))),
        "trajectory": _require(float(np.max(np.abs(ode["msrm_x"] - ref[::stride]))), 1e-7,
                               "msrm_sym odeint vs RK4"), "tolerance": 1e-7}
    tau_dev = holding_torque_checks(model, peer_list, q_ctrl, ref[-1])

    best = times[REF].median
    rows = [[name, t.min * 1e3, t.median * 1e3, us(t.median) / STEPS, t.median / best,
             checks.get(name, {}).get("trajectory"), f"{t.spread:.0%}"]
            for name, t in times.items()]
    say(table(rows, ["tool / path", "min ms", "median ms", "us/step", "x like-for-like",
                     "max |x - ref|", "spread"],
              "3. Peer comparison: inverse-dynamics PD, 2 modules, RK4 at 1 kHz, 10 s "
              f"(controller in every stage), plant masses x{PLANT_MASS_FACTOR:g} against the "
              f"controller's model; {cfg.peer_repeats} interleaved rounds"))
    say(f"   reference and headline: {REF} (one SX graph with params_controller and "
        "params_plant: nothing parameter-dependent shared, as a Monte Carlo needs; written "
        "as the fused engine writes its chunks, the branch each select discards skipped, "
        "bit-identical to CasADi's C of the same graph, the next row); every "
        "row runs the same mismatched plant except the SX-shared one, which cannot (one "
        "parameter input; timed with plant = model, checked against MX with plant = model). "
        "All peers take the mismatch. RK4 rows must match the reference to 1e-9 over all "
        f"10001 samples; odeint (LSODA, rtol = atol = 1e-12, {ode['info']['nfe']} "
        "evaluations) to 1e-7 on a 10 ms grid. M and h agree to "
        f"{max(model_dev.values()):.1e}, the final holding torque to "
        f"{max(tau_dev.values()):.1e} (relative).")
    say("   build checks (relative, over the trajectory): " + "; ".join(
        f"{k} {v:.1e}" for k, v in builds.items()))
    say(f"   start q(0) = {X0[:4].tolist()}, q_ref = {Q_REF.tolist()}: away from kappa = 0, "
        "where the peers' plain sin/kappa closed form loses digits (see closed_loop.py). "
        "M and h at and near kappa = 0 against msrm_sym's (relative; nan: 0/0): "
        + "; ".join(f"{k} {v:.1e}" for k, v in kappa_zero.items()))
    say(f"   msrm_sym PD step, SX instructions: like-for-like {pd.n_instructions['sx2']}, MX "
        f"calls (expanded) {pd.n_instructions['mx']}, SX shared {pd.n_instructions['sx']}; "
        f"built in {msrm_build:.2f} s ({pd.cflags}).")
    say("   compile times: " + "; ".join(f"{k} {v:.2f} s" for k, v in compile_s.items()))
    speed = {"pd_speedup_vs_pydy_rk4": times[PYDY].median / best,
             "pd_speedup_vs_sympy_rk4": times[SYMPY].median / best,
             # msrm_sym's faster path to the same trajectory: its fixed-step fused RK4, or
             # the same LSODA as PyDy's on its compiled right-hand side
             "pd_speedup_vs_pydy_odeint": times[ODEINT].median / min(
                 best, times[ODEINT_MSRM].median),
             "pd_speedup_vs_pydy_odeint_fused_rk4": times[ODEINT].median / best,
             "pd_speedup_vs_pydy_odeint_same_solver": (times[ODEINT].median
                                                       / times[ODEINT_MSRM].median)}
    for label, row in (("mx", MX), ("sx_shared", SHARED)):
        speed[f"pd_speedup_vs_pydy_rk4_{label}"] = times[PYDY].median / times[row].median
        speed[f"pd_speedup_vs_sympy_rk4_{label}"] = times[SYMPY].median / times[row].median
    for row, kind in JAX_ROWS.items():
        if kind in jax_pds:
            key = "pd_speedup_vs_jax_jit" + ("" if kind == "closed_form" else f"_{kind}")
            speed[key] = times[row].median / best
            speed[key + "_on_minima"] = times[row].min / times[REF].min
    say(f"   PyDy odeint against msrm_sym: {speed['pd_speedup_vs_pydy_odeint_fused_rk4']:.2f}x "
        "for the fused fixed-step RK4 (40,000 stages against LSODA's "
        f"{ode['info']['nfe']} evaluations), "
        f"{speed['pd_speedup_vs_pydy_odeint_same_solver']:.2f}x for the same odeint on "
        f"msrm_sym's compiled right-hand side ({ode['msrm_info']['nfe']} evaluations); the "
        "target takes the faster of the two, both match the reference within the checks.")
    jax_text = (f" / {speed['pd_speedup_vs_jax_jit']:.1f}x (autodiff-built "
                f"{speed['pd_speedup_vs_jax_jit_autodiff']:.1f}x, plain sin/kappa "
                f"{speed['pd_speedup_vs_jax_jit_plain']:.1f}x)") if jax_pds else ""
    say(f"   speed-up of the like-for-like row over PyDy+Cython RK4 / PyDy odeint / SymPy+numpy"
        f" RK4{' / JAX closed form jit' if jax_pds else ''}: "
        f"{speed['pd_speedup_vs_pydy_rk4']:.1f}x / "
        f"{speed['pd_speedup_vs_pydy_odeint']:.2f}x / {speed['pd_speedup_vs_sympy_rk4']:.0f}x"
        + jax_text
        + f"; MX calls {speed['pd_speedup_vs_pydy_rk4_mx']:.1f}x / "
        f"{speed['pd_speedup_vs_sympy_rk4_mx']:.0f}x, SX shared (plant = model only) "
        f"{speed['pd_speedup_vs_pydy_rk4_sx_shared']:.1f}x / "
        f"{speed['pd_speedup_vs_sympy_rk4_sx_shared']:.0f}x over PyDy RK4 / SymPy.")
    on_min = {name: times[name].min / times[REF].min for name in times if name != REF}
    say("   the same on minima (the least disturbed samples of a shared machine), x the "
        "like-for-like row: " + "; ".join(f"{k} {v:.3g}x" for k, v in on_min.items()))
    batch = batch_comparison(cfg, pd, jax_pds, work)
    pd.set_params(p_ctrl, p_plant)
    speed.update(batch.get("speed", {}))
    return {"reference": REF, "plant_mass_factor": PLANT_MASS_FACTOR,
            "times": {k: v.as_dict() for k, v in times.items()}, "checks": checks,
            "build_checks": builds, "model_deviation": model_dev,
            "final_torque_deviation": tau_dev, "kappa_zero_deviation": kappa_zero,
            "jax_models": {row: kind for row, kind in JAX_ROWS.items() if kind in jax_pds},
            "odeint": ode["info"], "msrm_build_s": msrm_build,
            "msrm_build": pd.build_s, "msrm_step_instructions": pd.n_instructions,
            "compile_s": compile_s, "jax_skipped": jax_skip, "batch": batch,
            "ratio_on_minima": on_min, **speed,
            "_peers": {"sympy": sym, "pydy": pdy}, "_pd": pd,
            "_params": (q_ctrl, q_plant)}


def peer_breakdown(peer_res: dict) -> dict:
    """Where the time goes: the like-for-like step's operations and ns per operation, and per
    RK4 stage what the peers spend (controller M, h; plant right-hand side)."""
    from bench_paper import tick_operations

    sym, pdy = peer_res["_peers"]["sympy"], peer_res["_peers"]["pydy"]
    p_ctrl, p_plant = peer_res["_params"]
    pd = peer_res["_pd"]
    ops = {}
    for kind, label in (("sx2", "like-for-like SX"), ("mx", "MX calls"),
                        ("sx", "SX shared")):
        counts = tick_operations(pd.fns[kind][0])
        row = {"sx2": CASADI_C, "mx": MX, "sx": SHARED}[kind]  # C of every operation
        ns_step = peer_res["times"][row]["median_s"] * 1e9 / STEPS
        ops[label] = {"ops_per_step": counts["arithmetic"], "ns_per_step": ns_step,
                      "ns_per_op": ns_step / counts["arithmetic"],
                      "divisions": counts["divisions"],
                      "transcendental": counts["transcendental"]}
    say(table([[k, v["ops_per_step"], v["divisions"], v["transcendental"], v["ns_per_step"],
                v["ns_per_op"]] for k, v in ops.items()],
              ["msrm_sym PD step (4 RK4 stages)", "ops/step", "div", "sqrt/sin/cos",
               "ns/step", "ns/op"],
              "   where msrm_sym's time goes (arithmetic SX operations per RK4 step, median)"))
    q, qd, tau = X0[:4], np.array([0.3, -0.2, 0.5, 0.1]), np.array([0.1, -0.05, 0.2, 0.02])
    x = np.concatenate([q, qd])
    steps = {}
    for kind in ("sx2", "mx"):
        hs, _ = pd.handles[kind]
        hs.inputs[0][:] = x
        steps[kind] = hs
    t = compare({
        "PyDy controller M, h (Cython)": lambda: pdy.mass_and_bias(q, qd, p_ctrl),
        "PyDy plant rhs (Cython + numpy solve)": lambda: pdy.plant_rhs(x, 0.0, tau, p_plant),
        "numpy.linalg.solve 4x4": lambda: np.linalg.solve(np.eye(4), tau),
        "SymPy controller M, h (lambdify)": lambda: sym.mass_and_bias(q, qd, p_ctrl),
        "SymPy plant rhs (lambdify + solve)": lambda: sym.plant_rhs(x, 0.0, tau, p_plant),
        "msrm_sym compiled RK4 step, like-for-like SX (4 stages)": steps["sx2"],
        "msrm_sym compiled RK4 step, MX calls (4 stages)": steps["mx"],
    }, 5, target_s=0.02)
    rows = [[k, us(v.median)] for k, v in t.items()]
    say(table(rows, ["piece", "us/call"],
              "   where the peers' time goes (per RK4 stage; a step has 4 stages)"))
    nfe = peer_res["odeint"]["nfe"]
    per_eval = peer_res["times"][ODEINT]["median_s"] / nfe
    stage = peer_res["times"][REF]["median_s"] / (4 * STEPS)
    say(f"   PyDy odeint: {nfe} right-hand-side evaluations ({peer_res['odeint']['steps']} "
        f"adaptive steps) against RK4's {4 * STEPS} stages, {us(per_eval):.2f} us per "
        f"evaluation (LSODA's own work included) against msrm_sym's {us(stage):.3f} us per "
        f"stage: {4 * STEPS / nfe:.0f}x fewer evaluations, so a fixed-step 1 kHz RK4 must be "
        f"{3 * 4 * STEPS / nfe:.0f}x cheaper per evaluation to be 3x faster")
    return {"msrm_ops": ops, "pieces_us": {k: us(v.median) for k, v in t.items()},
            "odeint_us_per_evaluation": us(per_eval), "msrm_us_per_stage": us(stage)}

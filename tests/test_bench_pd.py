"""The peer benchmark's PD builds (benchmarks/closed_loop.py) compute what
their rows say: the like-for-like build keeps the controller's and the plant's parameters
apart, the SIMD batch equals the single step per plant, the JAX skip names its extra.

Independent value: with the controller's model equal to the plant's, inverse dynamics makes
the closed loop linear (qdd = u = -K_P (q - q_ref) - K_D qd), so every build's RK4 step must be
the hand-written RK4 step of that linear system.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
pytest.importorskip("scipy")  # closed_loop's odeint rollout

import closed_loop as cl  # noqa: E402
import peer_jax  # noqa: E402

import msrm_sym as ms  # noqa: E402

NOMINAL = ms.RobotParams()
HEAVY = dataclasses.replace(NOMINAL, mass=NOMINAL.mass * 1.1)
STATES = [cl.X0, np.array([0.45, -0.3, 0.2, 0.6, 0.4, -0.7, 0.9, 0.2])]
N_STEPS = 5


@pytest.fixture(scope="module")
def steps():
    fns = ms.SymbolicModel().functions
    return {kind: cl.msrm_pd_functions(fns, kind, steps=1)[0] for kind in cl.KINDS}


def linear_rk4(x: np.ndarray) -> np.ndarray:
    def f(s):
        q, qd = s[:4], s[4:]
        return np.concatenate([qd, -cl.KP * (q - cl.Q_REF) - cl.KD * qd])

    k1 = f(x)
    k2 = f(x + cl.DT / 2 * k1)
    k3 = f(x + cl.DT / 2 * k2)
    k4 = f(x + cl.DT * k3)
    return x + cl.DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def iterate(step, x, *params):
    g = cl.gains_vector()
    for _ in range(N_STEPS):
        x = np.asarray(step(x, *params, g)).ravel()
    return x


@pytest.mark.parametrize("x0", STATES)
def test_plant_equal_to_model_is_the_linear_loop(steps, x0):
    """Controller = plant: the like-for-like, MX and shared builds all give RK4 of the linear
    closed loop (relative 1e-12)."""
    p = NOMINAL.to_vector()
    expected = x0
    for _ in range(N_STEPS):
        expected = linear_rk4(expected)
    for kind in cl.KINDS:
        params = (p,) if kind == "sx" else (p, p)
        got = iterate(steps[kind], x0, *params)
        assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected)), kind


@pytest.mark.parametrize("x0", STATES)
def test_like_for_like_uses_the_plant_parameters(steps, x0):
    """Plant masses +10 %: the like-for-like build equals the MX build fed the same two vectors
    and leaves the linear loop (it did not reuse the controller's M, h for the plant)."""
    pc, pp = NOMINAL.to_vector(), HEAVY.to_vector()
    got = iterate(steps["sx2"], x0, pc, pp)
    mx = iterate(steps["mx"], x0, pc, pp)
    assert np.max(np.abs(got - mx)) <= 1e-13 * np.max(np.abs(mx))
    linear = x0
    for _ in range(N_STEPS):
        linear = linear_rk4(linear)
    assert np.max(np.abs(got - linear)) > 1e-6


def test_simd_batch_equals_the_single_step_per_plant(steps, tmp_path):
    """Three plants on 2 lanes (the last group padded): each lane's final state equals the
    like-for-like step iterated for that plant alone."""
    batch = cl.MsrmPDBatch(steps["sx2"], tmp_path, lanes=2)
    plants = [NOMINAL, HEAVY, dataclasses.replace(NOMINAL, k_psi=NOMINAL.k_psi * 0.9)]
    pps = np.stack([p.to_vector() for p in plants])
    x0s = np.stack([STATES[0], STATES[1], STATES[0]])
    got = batch.final_states(x0s, NOMINAL.to_vector(), pps, steps=N_STEPS)
    for k in range(3):
        single = iterate(steps["sx2"], x0s[k], NOMINAL.to_vector(), pps[k])
        assert np.max(np.abs(got[k] - single)) <= 1e-14 * np.max(np.abs(single)), k


def test_jax_skip_reason_names_the_extra(monkeypatch):
    """Without jax the skip reason says how to add it: the optional extra `jax`."""
    monkeypatch.setitem(sys.modules, "jax", None)  # import jax raises ImportError
    reason = peer_jax.available()
    assert reason is not None and '".[jax]"' in reason


@pytest.mark.parametrize("x0", STATES)
def test_odeint_right_hand_side_is_the_linear_loop_with_the_plant_as_model(x0):
    """The like-for-like right-hand side that msrm_sym's odeint row integrates: with the
    controller's model equal to the plant's it is the linear loop's xdot = (qd, u); with the
    +10 % plant it reads params_plant (it differs from the linear loop)."""
    rhs = cl.msrm_pd_rhs(ms.SymbolicModel().functions)
    q, qd = x0[:4], x0[4:]
    linear = np.concatenate([qd, -cl.KP * (q - cl.Q_REF) - cl.KD * qd])
    p, heavy = NOMINAL.to_vector(), HEAVY.to_vector()
    same = np.asarray(rhs(x0, p, p, cl.gains_vector())).ravel()
    np.testing.assert_allclose(same, linear, rtol=1e-12, atol=1e-10)
    other = np.asarray(rhs(x0, p, heavy, cl.gains_vector())).ravel()
    assert np.max(np.abs(other - linear)) > 1e-3


def test_the_peers_casadi_c_takes_the_simulation_sin_cos(tmp_path):
    """make bench-quick stopped at "predicated vs CasADi's C: 9.3e-16 > 0": the like-for-like
    CasADi C called libm's sin and cos while its predicated rollout (the headline row) took
    sincos.py's polynomial. Both files now call the polynomial, and no libm sin or cos."""
    import re

    import casadi as ca

    from msrm_sym.codegen.backends.sincos import scalar_sincos_source

    step, rollout = cl.msrm_pd_functions(ms.SymbolicModel().functions, "sx2", 2)
    cg = ca.CodeGenerator("msrm_pd.c", {"with_header": False})
    cg.add(step)
    cg.add(rollout)
    cl.write_pd_sources(cg, step, tmp_path, 2)
    libm = re.compile(r"(?<![\w.>])(sin|cos)\(")
    # libm only where the polynomial's own fallback calls it (|x| > 2^20, inf, NaN)
    fallback = len(libm.findall(scalar_sincos_source("msrm_sincos")))
    for name in ("msrm_pd.c", "msrm_pd_predicated.c"):
        text = (tmp_path / name).read_text()
        assert "msrm_sincos(" in text, name
        assert len(libm.findall(text)) == fallback, name

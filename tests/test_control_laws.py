"""The controller step (CasADi) against the independent numpy oracle ``reference_control``.

Each of ABSM / SM / PD, each adaptation unit and each load-compensation mode, at random
(t, q, qd, state, q0, tau_meas) with both observer forms and both Table 2 profiles; plus
closed-form properties of the laws (the sliding dynamics they impose on the exact model,
Eq. 26 for PD) and the input validation of ``Gains`` / ``ControlOptions``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from reference_control import Table2Profile, profile_vector, reference_step, unpack_log

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control.gains import (
    ADAPTATIONS,
    CONTROLLERS,
    GAIN_NAMES,
    LOAD_COMPENSATIONS,
    OPTION_NAMES,
    ControlOptions,
    Gains,
    gains_vector,
    options_vector,
)
from msrm_sym.control.step import control_functions, state_layout, state_size
from msrm_sym.symbolic.model_functions import Structure

N_MODULES = 2
NQ = 2 * N_MODULES
RTOL = 1e-10


@pytest.fixture(scope="module")
def specs():
    return control_functions(Structure())


@pytest.fixture(scope="module")
def model():
    return ms.SymbolicModel()


def random_case(rng: np.random.Generator, torque_units: bool) -> dict:
    """A random controller input: curvatures in [-8, 8] 1/m, phi in (-pi, pi], a state with
    every block non-zero (the observer integral, p0, Dhat, q_r, qd_r)."""
    q = np.empty(NQ)
    q[0::2] = rng.uniform(-8.0, 8.0, N_MODULES)
    q[1::2] = rng.uniform(-np.pi, np.pi, N_MODULES)
    qd = rng.normal(0.0, 1.0, NQ)
    lay = state_layout(N_MODULES)
    state = np.empty(state_size(N_MODULES))
    state[lay["I"]] = rng.normal(0.0, 1e-2, NQ)
    state[lay["p0"]] = rng.normal(0.0, 1e-3, NQ)
    state[lay["Dhat"]] = rng.normal(0.0, 1e-3 if torque_units else 1.0, NQ)
    state[lay["q_r"]] = q + rng.normal(0.0, 0.05, NQ)
    state[lay["qd_r"]] = rng.normal(0.0, 0.3, NQ)
    return dict(
        t=float(rng.uniform(0.0, 20.0)),
        q=q,
        qd=qd,
        state=state,
        q0=q + rng.normal(0.0, 0.1, NQ),
        tau_meas=rng.normal(0.0, 1e-2, NQ),
    )


def assert_close(actual, expected, what: str, rtol: float = RTOL) -> None:
    """Max abs difference within rtol times the largest entry of ``expected``."""
    actual, expected = np.atleast_1d(actual), np.atleast_1d(expected)
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(actual - expected).max()
    assert err <= rtol * scale, f"{what}: max error {err:.3e} vs scale {scale:.3e}"


def compare(specs, model, case, gains, options, profile, params, name="step"):
    fn = specs[name].function
    impedance = "configuration" if name == "step" else "task"
    tau, state_next, log = fn(
        case["t"],
        case["q"],
        case["qd"],
        case["state"],
        case["q0"],
        params,
        gains_vector(gains, options),
        options_vector(options),
        profile_vector(profile),
        case["tau_meas"],
        layout.actuators().defaults(), layout.trajectory(2).defaults(),
    )[:3]
    tau = np.asarray(tau).ravel()
    state_next = np.asarray(state_next).ravel()
    got = unpack_log(np.asarray(log).ravel(), N_MODULES)
    ref = reference_step(
        model,
        case["t"],
        case["q"],
        case["qd"],
        case["state"],
        case["q0"],
        params,
        gains,
        options,
        profile,
        case["tau_meas"],
        impedance=impedance,
    )
    rtol = RTOL if name == "step" else 1e-8
    tag = f"{options} {profile}"
    assert_close(tau, ref.tau, f"tau [{tag}]", rtol)
    for block, sl in state_layout(N_MODULES).items():
        assert_close(state_next[sl], ref.state_next[sl], f"state_next.{block} [{tag}]", rtol)
    for key, value in ref.log.items():
        assert_close(got[key], value, f"log.{key} [{tag}]", rtol)
    return ref


@pytest.mark.parametrize(
    "controller,adaptation,compensation",
    list(itertools.product(CONTROLLERS, ADAPTATIONS, LOAD_COMPENSATIONS)),
)
def test_step_matches_reference(specs, model, controller, adaptation, compensation):
    seed = 1000 * CONTROLLERS.index(controller) + 10 * ADAPTATIONS.index(adaptation)
    rng = np.random.default_rng(seed + LOAD_COMPENSATIONS.index(compensation))
    nominal = model.param_vector
    for k in range(30):
        case = random_case(rng, adaptation == "torque")
        # Gains away from Table 1 so every gain's slot in the vector matters.
        gains = Gains(
            K_P=rng.uniform(50, 200),
            K_D=rng.uniform(2, 20),
            eps=rng.uniform(1, 5),
            nu=rng.uniform(0.5, 3),
            gamma=rng.uniform(0.5, 2),
            lam=rng.uniform(5, 15),
            delta=rng.uniform(0.02, 0.2),
            eta=rng.uniform(100, 2000),
            K_I=rng.uniform(50, 400),
            rho=1e-4,
        )
        options = ControlOptions(
            controller=controller,
            adaptation=adaptation,
            load_compensation=compensation,
            observer=("coriolis", "paper")[k % 2],
            period=float(rng.choice([1e-3, 5e-4, 2e-3])),
        )
        profile = Table2Profile(variable=k % 3 != 2, alpha=1.0)
        params = nominal if k % 4 else nominal * rng.uniform(0.9, 1.2, nominal.size)
        compare(specs, model, case, gains, options, profile, params)


def test_default_gains_vector_layout():
    """Table 1 values in their named slots, the choices and flags in the options vector;
    PD defaults to no load compensation."""
    g = dict(zip(GAIN_NAMES, gains_vector()))
    o = dict(zip(OPTION_NAMES, options_vector()))
    table1 = dict(K_P=125, K_D=5, eps=2.9, nu=1.9, gamma=1.1, delta=0.05, eta=1000)
    for name, value in table1.items():
        assert g[name] == value, name
    assert g["lambda"] == 10.5 and g["K_I"] == 200 and g["dt"] == 1e-3
    assert len(g) == 13 and len(o) == 7
    assert o["controller"] == 0 and o["comp_observer"] == 1 and o["comp_ideal"] == 0
    assert o["adapt_torque_units"] == 0 and o["observer_coriolis"] == 1
    # the adaptation as Eq. 20 prints it: no leakage, no bound, no hold; the demand observed
    assert g["sigma"] == 0 and g["dhat_max"] == 0
    assert o["realised_force"] == 0 and o["adapt_hold_saturated"] == 0
    pd = dict(zip(OPTION_NAMES, options_vector(ControlOptions(controller="pd"))))
    assert pd["controller"] == 2 and pd["comp_observer"] == 0
    assert ControlOptions(controller="pd").load_compensation == "none"
    assert ControlOptions(controller="sm").load_compensation == "observer"


def test_initial_state(specs, model):
    rng = np.random.default_rng(5)
    q, qd, q0 = rng.normal(0, 2, NQ), rng.normal(0, 1, NQ), rng.normal(0, 1, NQ)
    state = np.asarray(specs["initial_state"].function(q, qd, q0, model.param_vector)).ravel()
    lay = state_layout(N_MODULES)
    expected = dict(I=0 * q, p0=model.mass_matrix(q) @ qd, Dhat=0 * q, q_r=q0, qd_r=0 * q)
    for block, value in expected.items():
        np.testing.assert_allclose(state[lay[block]], value, rtol=1e-13, atol=1e-300)


def test_observer_coriolis_term_is_ct_qd(specs, model):
    """The observer's C^T qd (dT/dq in the code) equals C^T qd of the Christoffel matrix:
    the difference between the two observer forms is exactly dt * C^T qd in I."""
    rng = np.random.default_rng(11)
    lay = state_layout(N_MODULES)
    for _ in range(5):
        case = random_case(rng, False)
        outs = []
        for form in ("coriolis", "paper"):
            opts = ControlOptions(observer=form, period=1e-3)
            g, o = gains_vector(Gains(), opts), options_vector(opts)
            _, nxt, _ = specs["step"].function(
                case["t"],
                case["q"],
                case["qd"],
                case["state"],
                case["q0"],
                model.param_vector,
                g,
                o,
                profile_vector(Table2Profile()),
                case["tau_meas"],
                layout.actuators().defaults(), layout.trajectory(2).defaults(),
            )[:3]
            outs.append(np.asarray(nxt).ravel()[lay["I"]])
        ct_qd = model.coriolis_matrix(case["q"], case["qd"]).T @ case["qd"]
        assert_close((outs[0] - outs[1]) / 1e-3, ct_qd, "C^T qd", 1e-7)


def test_step_task_matches_reference(specs, model):
    """Task-space impedance (Eq. 47, J^T J + rho I regularisation) at poses away from
    kappa = 0 and at the straight pose, where only rho keeps M_c invertible."""
    rng = np.random.default_rng(77)
    lay = state_layout(N_MODULES)
    for k, rho in enumerate([1e-4, 1e-4, 1e-2, 1e-4, 1.0]):
        case = random_case(rng, False)
        if k == 3:  # straight reference pose: M_c = rho I in the phi directions
            case["state"][lay["q_r"]] = 0.0
            case["q0"] = rng.normal(0.0, 0.01, NQ)
        gains = Gains(rho=rho)
        options = ControlOptions(controller=CONTROLLERS[k % 3], load_compensation="observer")
        compare(
            specs,
            model,
            case,
            gains,
            options,
            Table2Profile(),
            model.param_vector,
            name="step_task",
        )


# ----------------------------------------------------------------------------- the laws' design


def sliding_rate_of_exact_plant(model, fn, case, gains, options):
    """Apply tau to the exact plant with the measured load and return (s, s_dot, log)."""
    g, o = gains_vector(gains, options), options_vector(options)
    tau, _, log = fn(
        case["t"],
        case["q"],
        case["qd"],
        case["state"],
        case["q0"],
        model.param_vector,
        g,
        o,
        profile_vector(Table2Profile()),
        case["tau_meas"],
        layout.actuators().defaults(), layout.trajectory(2).defaults(),
    )[:3]
    tau = np.asarray(tau).ravel()
    got = unpack_log(np.asarray(log).ravel(), N_MODULES)
    qdd = model.forward_dynamics(case["q"], case["qd"], tau + case["tau_meas"])
    e_dd = qdd - got["qdd_r"]
    return got, e_dd


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("adaptation", ADAPTATIONS)
def test_law_imposes_its_error_dynamics_on_exact_plant(specs, model, controller, adaptation):
    """Exact model, ideal load compensation: ABSM gives s_dot = -nu s - gamma nu
    tanh(s/delta) + Dhat_a (Dhat_a = M^-1 Dhat for the torque law), SM the same with nu = 1
    and no Dhat, PD the error dynamics of Eq. 26."""
    rng = np.random.default_rng(3 + CONTROLLERS.index(controller))
    gains = Gains()
    options = ControlOptions(
        controller=controller, adaptation=adaptation, load_compensation="ideal"
    )
    lay = state_layout(N_MODULES)
    for _ in range(10):
        case = random_case(rng, adaptation == "torque")
        got, e_dd = sliding_rate_of_exact_plant(model, specs["step"].function, case, gains, options)
        s, e_p, e_pd = got["s"], got["e_p"], got["e_p_dot"]
        if controller == "pd":
            assert_close(e_dd, -gains.K_D * e_pd - gains.K_P * e_p, "Eq. 26", 1e-8)
            continue
        s_dot = (gains.lam + gains.eps) * e_pd + e_dd
        nu = gains.nu if controller == "absm" else 1.0
        expected = -nu * s - gains.gamma * nu * np.tanh(s / gains.delta)
        if controller == "absm":
            d_hat = case["state"][lay["Dhat"]]
            if adaptation == "torque":
                d_hat = np.linalg.solve(model.mass_matrix(case["q"]), d_hat)
            expected = expected + d_hat
        assert_close(s_dot, expected, "s_dot", 1e-8)


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("name,value", [("K_P", -1.0), ("eta", 0.0), ("delta", np.nan)])
def test_gains_reject_non_positive(name, value):
    with pytest.raises(ValueError, match=name):
        Gains(**{name: value})


def test_options_reject_unknown_controller():
    with pytest.raises(ValueError) as err:
        ControlOptions(controller="lqr")
    for valid in CONTROLLERS:
        assert repr(valid) in str(err.value)
    assert "lqr" in str(err.value)


def test_stability_condition_eq22():
    with pytest.raises(ValueError, match="Eq. 22"):
        Gains(nu=0.01, eps=0.01, lam=0.01).check_stability_condition()
    g = Gains()
    assert g.stability_margin == pytest.approx(1.9 * (2.9 + 10.5) - 0.25, rel=1e-14)
    assert "Eq. 22" in g.check_stability_condition()
    # The margin is the determinant of Phi (Eq. 22), whose positivity (with nu > 0) makes
    # E^T Phi E positive definite: check against Phi built from its definition.
    eps, lam, nu = g.eps, g.lam, g.nu
    phi = np.array([[eps + nu * lam**2, nu * lam - 0.5], [nu * lam - 0.5, nu]])
    assert np.linalg.det(phi) == pytest.approx(g.stability_margin, rel=1e-12)
    assert np.linalg.eigvalsh(phi).min() > 0
    e_p, e_v = 0.3, -0.7
    s = lam * e_p + e_v
    quad = np.array([e_p, e_v]) @ phi @ np.array([e_p, e_v])
    assert quad == pytest.approx(eps * e_p**2 - e_p * e_v + nu * s**2, rel=1e-12)

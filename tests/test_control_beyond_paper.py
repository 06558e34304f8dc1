"""The controllers beyond the paper's 0.02 1/m task: windup-safe adaptation (leakage,
projection, hold on saturation), prioritised allocation and the ``robust`` preset.

What was seen before: on a 2.24 1/m set-point step ABSM's adaptation, an integrator of s,
wound up to |Dhat| = 825 (error 0.17 at 3 s with torque actuation) and every tendon-driven
step diverged (0.57-1.08 s); saturation scaled a module's whole demand, so a small phi
demand that saturated the cables at the paper's start cut the curvature torque by 3 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_tendons import ACT, SIGMA, A, L, R, allocate, chart_jacobian, force_of, random_q

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control.gains import control_vectors

#: The default actuator limits with prioritised allocation.
PRIORITISED = layout.actuators().pack({**A, "prioritised": 1.0})

#: The three 2.24 1/m steps (per module): (chart, start, set point).
STEPS = {
    "curvature-vector": ("curvature_vector", [1, -0.5, 1, -0.5], [3, -1.5, 3, -1.5]),
    "through-straight": ("curvature_vector", [-1, 0.5, -1, 0.5], [1, -0.5, 1, -0.5]),
    "kappa-phi": ("kappa_phi", [1.118, -0.464, 1.118, -0.464], [3.354, -0.464, 3.354, -0.464]),
}  # fmt: skip


def _step_run(step: str, duration: float, pu: float, actuation: str, **keys):
    chart, start, target = STEPS[step]
    run = ms.simulate("paper", duration=duration, pu=pu, forces=[],
                      **{"model.parametrisation": chart, "run.initial_q": start,
                         "run.set_point": target, "run.actuation": actuation}, **keys)
    return run, np.linalg.norm(run.q - np.asarray(target), axis=1)


@pytest.mark.parametrize("step", STEPS)
@pytest.mark.parametrize(("pu", "by"), [(0.0, 2.0), (0.10, 3.0)])
def test_robust_preset_converges_on_the_tendon_driven_steps(step, pu, by):
    """With the robust preset, the 2.24 1/m steps converge with tendon actuation in both
    charts: no divergence, |q - q*| < 1e-2 by 2 s at PU 0 and by 3 s at PU 0.10 (the
    literal law diverged on each of them)."""
    run, error = _step_run(step, by, pu, "tendons", **ms.preset("robust"))
    assert error[-1] < 1e-2
    assert np.abs(run.d_hat).max() <= 100.0  # the projection bound


@pytest.mark.parametrize("step", ["curvature-vector", "kappa-phi"])
def test_literal_law_winds_up_and_the_tendon_driven_step_diverges(step):
    """The failure the preset fixes, as a witness that the step is hard: the literal law's
    estimate winds up past 500 with torque actuation and is still off by more than 0.1 at
    2 s; the same step on tendons diverges."""
    run, error = _step_run(step, 2.0, 0.0, "torque")
    assert np.abs(run.d_hat).max() > 500.0 and error[-1] > 0.1
    with pytest.raises(ms.SimulationDiverged):
        _step_run(step, 2.0, 0.0, "tendons")


def _one_step(options: dict, gains: dict, state_dhat: np.ndarray, reference_kappa1=0.5):
    """One call of the interpreted controller step at a bent pose with a tracking error
    (module 1's reference curvature ``reference_kappa1`` against kappa_1 = 2), returning
    (state_next, log, layouts, gains)."""
    from msrm_sym.control.step import control_functions, log_layout, state_layout
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure())["step"].function
    n = 2
    st_lay, lg_lay = state_layout(n), log_layout(n)
    q = np.array([2.0, 0.3, 1.5, -0.2])
    qd = np.array([0.5, -0.1, 0.2, 0.05])
    state = np.zeros(layout.state(n).size)
    state[st_lay["q_r"]] = [reference_kappa1, 0.3, 1.5, -0.2]
    state[st_lay["Dhat"]] = state_dhat
    params = ms.RobotParams().to_vector()
    g = ms.Gains(**gains)
    o = ms.ControlOptions(**options)
    g_vec, o_vec = control_vectors(g, o)
    prof = ms.get_profile("table2-variable").parameter_vector()
    out = step(0.0, q, qd, state, np.zeros(4), params, g_vec, o_vec, prof, np.zeros(4),
               ACT, layout.trajectory(2).defaults())
    return (np.asarray(out[1]).ravel(), np.asarray(out[2]).ravel(), st_lay, lg_lay, g)


def test_leakage_and_projection_follow_their_laws():
    """Dhat_next = clip(Dhat + dt (-eta s - sigma Dhat), -dhat_max, dhat_max), entry by
    entry, from the step's own logged s: the hand formula against the generated step."""
    d0 = np.array([40.0, -30.0, 5.0, 90.0])
    for sigma, bound in ((0.0, 0.0), (10.0, 0.0), (10.0, 60.0), (0.0, 1.0)):
        state, log, st_lay, lg_lay, g = _one_step({}, {"sigma": sigma, "dhat_max": bound},
                                                  d0)
        s = log[lg_lay["s"]]
        expected = d0 + 1e-3 * (-g.eta * s - sigma * d0)
        if bound > 0:
            expected = np.clip(expected, -bound, bound)
        np.testing.assert_allclose(state[st_lay["Dhat"]], expected, rtol=1e-13, atol=1e-12)


def test_hold_stops_the_adaptation_only_of_a_saturated_tendon_driven_module():
    """anti_windup = "hold" with the realised force (tendons): a module whose cables
    saturated keeps its Dhat, the others adapt; without realised_force (torque actuation,
    where saturation does not act) hold changes nothing."""
    d0 = np.array([1.0, 2.0, 3.0, 4.0])
    far = -40.0  # module 1's reference far away: its demand saturates, module 2's not
    free = _one_step({}, {}, d0, far)
    held = _one_step({"realised_force": True, "anti_windup": "hold"}, {}, d0, far)
    torque = _one_step({"anti_windup": "hold"}, {}, d0, far)
    saturated = held[1][held[3]["saturated"]]
    assert saturated.tolist() == [1.0, 0.0], "the test pose saturates module 1 only"
    dh = held[2]["Dhat"]
    for i, sat in enumerate(saturated):
        block = slice(2 * i, 2 * i + 2)
        if sat:
            np.testing.assert_array_equal(held[0][dh][block], d0[block])
        else:
            np.testing.assert_array_equal(held[0][dh][block], free[0][dh][block])
    np.testing.assert_array_equal(torque[0][dh], free[0][dh])


def _pattern_spread(chart: str, q_i: np.ndarray, tau_i: np.ndarray) -> np.ndarray:
    """Hand-derived minimum-norm tension pattern of a module's demand (non-deficient
    chart): T* = A^+ G^-T tau_i with A = l r [cos sigma_j; sin sigma_j], A A^T = 3/2 (l r)^2 I."""
    tau_k = np.linalg.solve(chart_jacobian(chart, q_i).T, tau_i)
    a = L * R * np.vstack([np.cos(SIGMA), np.sin(SIGMA)])
    return a.T @ tau_k / (1.5 * (L * R) ** 2)


def _split(chart: str, q_i: np.ndarray, tau_i: np.ndarray):
    if chart == "kappa_phi":
        return np.array([tau_i[0], 0.0]), np.array([0.0, tau_i[1]])
    if np.linalg.norm(q_i) < 1e-12:
        return tau_i, np.zeros(2)  # straight: no bending plane, the whole demand first
    k_hat = q_i / np.linalg.norm(q_i)
    radial = (tau_i @ k_hat) * k_hat
    return radial, tau_i - radial


@settings(max_examples=60, deadline=None)
@given(chart=st.sampled_from(["kappa_phi", "curvature_vector"]),
       qv=st.tuples(*[st.floats(-1.0, 1.0)] * 4),
       primary=st.floats(0.0, 0.9), secondary=st.floats(0.5, 20.0),
       angle=st.floats(0.0, 2 * math.pi))
def test_prioritised_allocation_realises_the_curvature_force_first(chart, qv, primary,
                                                                  secondary, angle):
    """A demand whose primary part (kappa force; radial in the curvature vector) fits the
    cables and whose secondary part does not: the prioritised allocation realises the
    primary part exactly and the largest share a of the secondary one that fits, checked
    with the hand-derived cable force (test_tendons.force_of) and the hand-derived tension
    pattern: a = 1 or the spread is exactly T_max - T_min, and any larger share would not
    fit."""
    q = random_q(chart, qv)
    span = A["T_max"] - A["T_min"]
    tau = np.zeros(4)
    for i in range(2):  # per module: primary at a fraction of what fits, secondary beyond
        q_i = q[2 * i : 2 * i + 2]
        direction = np.array([math.cos(angle + i), math.sin(angle + i)])
        prim, sec = _split(chart, q_i, direction)
        prim = prim / max(np.ptp(_pattern_spread(chart, q_i, prim)), 1e-12)
        sec = sec / max(np.ptp(_pattern_spread(chart, q_i, sec)), 1e-12)
        tau[2 * i : 2 * i + 2] = span * (primary * prim + secondary * sec)
    out = allocate(chart, q, tau, PRIORITISED)
    tension = out["tension"]
    assert np.all(tension >= A["T_min"] - 1e-9) and np.all(tension <= A["T_max"] + 1e-9)
    realised = force_of(chart, q, tension)
    np.testing.assert_allclose(out["tau_unrealised"], tau - realised, atol=1e-9)
    for i in range(2):
        q_i, t_i, r_i = q[2 * i : 2 * i + 2], tau[2 * i : 2 * i + 2], realised[2 * i : 2 * i + 2]
        prim, sec = _split(chart, q_i, t_i)
        if np.ptp(_pattern_spread(chart, q_i, sec)) < 1e-9 * span:
            continue  # no secondary demand to speak of
        share = ((r_i - prim) @ sec) / (sec @ sec)
        np.testing.assert_allclose(r_i, prim + share * sec, atol=1e-8 * np.linalg.norm(t_i))
        # the share is a projection, exact to the conditioning of the cable pattern: at
        # kappa = 10 1/m and a phi demand 2x what fits it comes out 1 + 4.5e-9 (hypothesis)
        assert -1e-7 <= share <= 1 + 1e-7
        spread = np.ptp(tension[3 * i : 3 * i + 3])
        if share < 1 - 1e-7:
            assert out["saturated"][i] == 1
            assert spread == pytest.approx(span, rel=1e-9)
            more = np.ptp(_pattern_spread(chart, q_i, prim + (share + 1e-6) * sec))
            assert more > span


def test_prioritised_allocation_keeps_the_curvature_torque_at_the_paper_start():
    """At the paper's start the (kappa, phi) demand's small phi part saturates the cables;
    uniform scaling then also cuts the kappa torque, prioritised allocation
    realises the kappa torque exactly, both checked with the hand-derived cable force."""
    run = ms.simulate("paper", duration=0.01, **{"run.actuation": "tendons"})
    q, tau = run.q[0], run.tau_c[0]
    uniform = allocate("kappa_phi", q, tau)
    prior = allocate("kappa_phi", q, tau, PRIORITISED)
    assert uniform["saturated"][0] == 1 and prior["saturated"][0] == 1
    cut = force_of("kappa_phi", q, uniform["tension"])[0] / tau[0]
    assert 0.0 < cut < 0.99  # the starved curvature torque
    assert force_of("kappa_phi", q, prior["tension"])[0] == pytest.approx(tau[0], rel=1e-9)


def test_robust_preset_keeps_the_paper_ranking_on_tendons():
    """On the paper scenario with tendon actuation in (kappa, phi), the robust preset keeps
    ABSM < SM < PD (the literal law with uniform scaling had SM's IAE doubled)."""
    iae = {c: ms.simulate("paper", controller=c, **{"run.actuation": "tendons"},
                          **ms.preset("robust")).metrics["vs_reference"]["sum"]["IAE"]
           for c in ("absm", "sm", "pd")}
    assert iae["absm"] < iae["sm"] < iae["pd"]


def test_presets_are_scenario_keys_and_the_cli_takes_them(tmp_path):
    """ms.preset gives dotted scenario keys that Scenario.replace takes; the CLI's
    --preset applies them, and a --set key beside it wins."""
    from msrm_sym.cli import main
    from msrm_sym.simulation.result import load_result

    sc = ms.load_scenario("paper", **ms.preset("robust"))
    assert (sc.controller.gains.sigma, sc.controller.gains.dhat_max,
            sc.controller.anti_windup) == (10.0, 100.0, "hold")
    assert sc.actuators.table["prioritised"] == 1.0
    assert ms.preset("paper") == {}
    with pytest.raises(ValueError, match="preset must be one of"):
        ms.preset("fast")
    code = main(["simulate", "--duration", "0.05", "--preset", "robust", "--set",
                 "controller.gains.sigma=2.0", "--out", str(tmp_path)])
    assert code == 0
    saved = load_result(tmp_path / "run.npz").scenario
    assert (saved.controller.gains.sigma, saved.controller.gains.dhat_max,
            saved.controller.anti_windup) == (2.0, 100.0, "hold")

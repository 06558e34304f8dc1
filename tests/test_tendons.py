"""The demanded generalized force allocated to pull-only cable tensions
(and push-only chamber pressures), in both charts, and the plant driven by them.

The oracle is hand-derived numpy, not the package's symbolic code: a cable at angle sigma_j
and radius r has l_j = l (1 - r (kx cos sigma_j + ky sin sigma_j)) (Eq. 3), so tensions T
give the curvature-vector force tau_k = l r sum_j T_j (cos sigma_j, sin sigma_j) (virtual
work, a cable shortens when it pulls), and a chart q -> (kx, ky) with Jacobian G gives
tau_q = G^T tau_k; in (kappa, phi), G = [[cos phi, -kappa sin phi], [sin phi, kappa cos phi]].
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.analysis.tension_metrics import TENSION_COLUMNS, tension_metrics
from msrm_sym.control.allocation import allocation_function
from msrm_sym.control.closed_loop import plant_functions
from msrm_sym.symbolic.model_functions import Structure

SIGMA = np.array([math.pi / 2 + j * 2 * math.pi / 3 for j in range(3)])
CHAMBER = SIGMA + math.pi / 3
P = ms.RobotParams()
R, L = P.tendon_radius, P.length
ACT = layout.actuators().defaults()
A = dict(zip(layout.actuators().names, ACT))
CHARTS = ("curvature_vector", "kappa_phi")


def chart_jacobian(chart: str, q_i: np.ndarray) -> np.ndarray:
    if chart == "curvature_vector":
        return np.eye(2)
    kappa, phi = q_i
    return np.array([[math.cos(phi), -kappa * math.sin(phi)],
                     [math.sin(phi), kappa * math.cos(phi)]])


def force_of(chart: str, q: np.ndarray, tension: np.ndarray,
             pressure: np.ndarray | None = None) -> np.ndarray:
    """Hand-derived generalized force (2n,) of tensions (and chamber pressures)."""
    out = []
    for i in range(q.size // 2):
        t_i = tension[3 * i : 3 * i + 3]
        tau_k = L * R * np.array([t_i @ np.cos(SIGMA), t_i @ np.sin(SIGMA)])
        if pressure is not None:
            f_i = A["chamber_area"] * pressure[3 * i : 3 * i + 3]
            tau_k += -L * A["chamber_arm"] * np.array([f_i @ np.cos(CHAMBER),
                                                        f_i @ np.sin(CHAMBER)])
        out.append(chart_jacobian(chart, q[2 * i : 2 * i + 2]).T @ tau_k)
    return np.concatenate(out)


def allocate(chart: str, q, tau, act=ACT) -> dict[str, np.ndarray]:
    fn = allocation_function(Structure(2, "tip", chart)).function
    outs = fn(q, tau, act, P.to_vector())
    return {fn.name_out(k): np.asarray(o).ravel() for k, o in enumerate(outs)}


def random_q(chart: str, draw_values) -> np.ndarray:
    a, b, c, d = draw_values
    if chart == "curvature_vector":
        return np.array([a, b, c, d]) * 20.0  # kx, ky in [-20, 20] 1/m, straight included
    # (kappa, phi) away from kappa = 0: bending angle kappa l >= 0.075 rad
    return np.array([0.5 + 19.5 * abs(a), math.pi * b, 0.5 + 19.5 * abs(c), math.pi * d])


unit = st.floats(-1.0, 1.0)
four = st.tuples(unit, unit, unit, unit)
six = st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6)


@settings(max_examples=60, deadline=None)
@given(chart=st.sampled_from(CHARTS), qv=four, pattern=six)
def test_feasible_demands_are_reproduced_within_the_bounds(chart, qv, pattern):
    """Any force that some tensions in [T_min, T_max] produce is reproduced to 1e-9 by
    tensions in [T_min, T_max] that differ from those only by a common tension per module
    (the null space of the cable map is (1, 1, 1)), with the smallest at the pretension."""
    q = random_q(chart, qv)
    given_t = A["T_min"] + (A["T_max"] - A["T_min"]) * np.asarray(pattern)
    tau = force_of(chart, q, given_t)
    out = allocate(chart, q, tau)
    tension = out["tension"]
    assert np.all(tension >= A["T_min"] - 1e-9) and np.all(tension <= A["T_max"] + 1e-9)
    np.testing.assert_allclose(force_of(chart, q, tension), tau, rtol=0, atol=1e-9)
    for i in range(2):
        diff = tension[3 * i : 3 * i + 3] - given_t[3 * i : 3 * i + 3]
        assert np.ptp(diff) < 1e-9
        assert abs(tension[3 * i : 3 * i + 3].min() - A["T_min"]) < 1e-9
        # saturated only at the boundary (spread = T_max - T_min up to round-off)
        spread = np.ptp(given_t[3 * i : 3 * i + 3])
        assert out["saturated"][i] == 0 or spread > (A["T_max"] - A["T_min"]) * (1 - 1e-12)
    assert not out["rank_deficient"].any()
    np.testing.assert_allclose(out["tau_unrealised"], 0.0, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(chart=st.sampled_from(CHARTS), qv=four, demand=four)
def test_infeasible_demands_saturate_keep_the_direction_and_are_logged(chart, qv, demand):
    """A demand 100x beyond the cables' spread is scaled to fit: tensions stay within the
    bounds, the module is flagged saturated, the realised force is s x the demand with
    0 < s < 1 per module, and tau_unrealised is the difference."""
    q = random_q(chart, qv)
    # per module a direction (angle pi a) and a size in [1, 2] x 100 x what the cables span
    ang, size = math.pi * np.asarray(demand[::2]), 1.5 + 0.5 * np.asarray(demand[1::2])
    d = np.concatenate([[size[i] * math.cos(ang[i]), size[i] * math.sin(ang[i])]
                        for i in range(2)])
    tau = 100.0 * (A["T_max"] - A["T_min"]) * L * R * d
    if chart == "kappa_phi":  # a phi force is kappa times a curvature-vector force
        tau[1::2] *= q[0::2]
    out = allocate(chart, q, tau)
    tension = out["tension"]
    assert np.all(tension >= A["T_min"] - 1e-9) and np.all(tension <= A["T_max"] + 1e-9)
    assert out["saturated"].tolist() == [1.0, 1.0]
    realised = force_of(chart, q, tension)
    np.testing.assert_allclose(out["tau_unrealised"], tau - realised, atol=1e-9)
    for i in range(2):
        r_i, t_i = realised[2 * i : 2 * i + 2], tau[2 * i : 2 * i + 2]
        s = (r_i @ t_i) / (t_i @ t_i)
        assert 0 < s < 1
        np.testing.assert_allclose(r_i, s * t_i, atol=1e-9 * np.linalg.norm(t_i))
        assert np.ptp(tension[3 * i : 3 * i + 3]) == pytest.approx(A["T_max"] - A["T_min"])


def test_rank_loss_at_the_straight_pose_is_reported_in_kappa_phi_only():
    """At kappa = 0 the phi column of the (kappa, phi) cable map vanishes: the allocation
    flags the module rank deficient (rcond = kappa l = 0), stays finite, and the phi
    demand it cannot produce shows up in tau_unrealised. The curvature-vector chart has
    rcond 1 there and reproduces the same physical demand."""
    q = np.array([0.0, 0.3, 0.0, -1.2])
    tau = np.array([0.02, 0.01, -0.03, 0.005])
    out = allocate("kappa_phi", q, tau)
    assert out["rank_deficient"].tolist() == [1.0, 1.0]
    assert out["rcond"].tolist() == [0.0, 0.0]
    assert np.all(np.isfinite(out["tension"]))
    np.testing.assert_allclose(out["tau_unrealised"][1::2], tau[1::2], rtol=1e-12)
    # away from 0 the reciprocal condition is the bending angle kappa l
    q_bent = np.array([2.0, 0.3, 0.5, -1.2])
    np.testing.assert_allclose(allocate("kappa_phi", q_bent, tau)["rcond"], [2.0 * L, 0.5 * L])
    cv = allocate("curvature_vector", np.zeros(4), tau)
    assert cv["rank_deficient"].tolist() == [0.0, 0.0] and cv["rcond"].tolist() == [1.0, 1.0]
    np.testing.assert_allclose(force_of("curvature_vector", np.zeros(4), cv["tension"]), tau,
                               atol=1e-12)


@pytest.mark.parametrize("chart", CHARTS)
def test_chambers_share_the_load_push_only(chart):
    """With the chambers on, pressures are in [0, p_max] with the smallest at 0, cables and
    chambers together reproduce the demand, and the cables carry less than alone."""
    act = ACT.copy()
    act[layout.actuators().index("chambers")] = 1.0
    q = np.array([3.0, 0.4, 1.5, -2.0])
    tau = force_of(chart, q, np.array([2.0, 10.0, 25.0, 40.0, 2.0, 12.0]))
    out = allocate(chart, q, tau, act)
    p = out["pressure"]
    assert np.all(p >= -1e-9) and np.all(p <= A["p_max"] + 1e-6) and p.max() > 0
    assert abs(p[:3].min()) < 1e-9 and abs(p[3:].min()) < 1e-9
    np.testing.assert_allclose(force_of(chart, q, out["tension"], p), tau, atol=1e-9)
    alone = allocate(chart, q, tau)
    assert np.ptp(out["tension"][:3]) < np.ptp(alone["tension"][:3])


def test_generated_c_allocation_matches_the_interpreted_function():
    """The committed host C (generated/, through ms.load) of ``allocate`` equals the CasADi
    function on random inputs, flags included (kappa_phi: rank loss and saturation)."""
    compiled = ms.load(P)
    fn = allocation_function(Structure(2, "tip", "kappa_phi")).function
    rng = np.random.default_rng(4)
    for k in range(20):
        q = rng.uniform(-5, 5, 4)
        if k % 5 == 0:
            q[0] = 0.0
        tau = rng.uniform(-0.3, 0.3, 4)
        got = compiled.call("allocate", q, tau, ACT)
        ref = fn(q, tau, ACT, P.to_vector())
        for g, r in zip(got, ref, strict=True):
            np.testing.assert_allclose(np.ravel(g), np.asarray(r).ravel(), rtol=1e-12,
                                       atol=1e-12)


def _closed_loop(chart: str, actuation: str, z0, inputs, n_ticks: int):
    tick = plant_functions(Structure(2, "tip", chart), 1, "configuration", actuation)["tick"]
    args = [inputs[tick.name_in(k)] for k in range(1, tick.n_in())]
    rows = tick.mapaccum("acc", n_ticks, 1)(z0, *args)
    return np.asarray(rows[1]).T


def test_tendon_driven_loop_matches_the_torque_driven_loop_when_nothing_saturates():
    """Curvature-vector chart (its cable map is constant): the same closed loop driven by
    the allocated tensions (held over the period) and by the demanded torque gives the same
    trajectory to 1e-10 when no tick saturates, with and without the chambers sharing the
    load; interpreted CasADi tick, 400 ticks."""
    from msrm_sym.simulation.run_inputs import controller_vectors, force_vector
    from msrm_sym.simulation.scenario import load_scenario

    chart = "curvature_vector"
    sc = load_scenario("paper", duration=0.4)
    structure = Structure(2, "tip", chart)
    q_init = np.array([0.6, -0.3, 0.4, 0.5])
    from msrm_sym.control.step import control_functions

    st0 = np.asarray(control_functions(structure)["initial_state"].function(
        q_init, np.zeros(4), np.zeros(4), P.to_vector())).ravel()
    g_vec, o_vec, prof = controller_vectors(sc)
    inputs = {"q0": np.zeros(4), "params_nominal": P.to_vector(), "gains": g_vec, "options": o_vec,
              "profile": prof, "params_true": P.to_vector() * 1.0, "forces": force_vector(sc),
              "actuators": ACT, "trajectory": layout.trajectory(2).defaults()}
    z0 = np.concatenate([[0.0], q_init, np.zeros(4), st0])
    lay = layout.record(2).slices()
    ll = layout.log(2).slices()
    torque = _closed_loop(chart, "torque", z0, inputs, 400)
    tendons = _closed_loop(chart, "tendons", z0, inputs, 400)
    log = tendons[:, lay["log"]]
    assert not log[:, ll["saturated"]].any()
    assert np.ptp(torque[:, lay["q"]], axis=0).min() > 0.1  # the loop moves
    np.testing.assert_allclose(tendons[:, lay["q"]], torque[:, lay["q"]], atol=1e-10)
    tension = log[:, ll["tension"]]
    assert tension.min() >= A["T_min"] - 1e-9 and tension.max() <= A["T_max"] + 1e-9
    # the chambers sharing the load (push only) drive the same motion
    act = ACT.copy()
    act[layout.actuators().index("chambers")] = 1.0
    shared = _closed_loop(chart, "tendons", z0, {**inputs, "actuators": act}, 400)
    pressure = shared[:, lay["log"]][:, ll["pressure"]]
    assert pressure.max() > 0 and pressure.min() >= -1e-9
    assert not shared[:, lay["log"]][:, ll["saturated"]].any()
    np.testing.assert_allclose(shared[:, lay["q"]], torque[:, lay["q"]], atol=1e-10)


def test_paper_run_on_tendons_saturates_and_logs_it_in_both_engines():
    """The paper scenario in (kappa, phi) with actuation = tendons: near the straight pose
    the phi demands exceed any cable spread, so ticks saturate or lose rank and are logged;
    the fused and the python engine agree; torque actuation stays the default."""
    kw = dict(duration=0.5, actuation="tendons")
    fused = ms.simulate("paper", **kw)
    python = ms.simulate("paper", engine="python", **kw)
    np.testing.assert_allclose(python.q, fused.q, rtol=0, atol=1e-12)
    m = tension_metrics(fused)
    assert set(m) == set(TENSION_COLUMNS)
    assert m["time_saturated"] + m["time_rank_deficient"] > 0
    assert A["T_min"] - 1e-9 <= fused.tension.min() and m["peak_tension"] <= A["T_max"] + 1e-9
    assert ms.simulate("paper", duration=0.5).scenario.run.actuation == "torque"
    with pytest.raises(ValueError, match="actuation must be one of"):
        ms.simulate("paper", duration=0.1, actuation="cables")
    with pytest.raises(ValueError, match="T_max"):
        ms.simulate("paper", duration=0.1, **{"actuators.T_max": 1.0})


def test_actuator_forces_of_the_plant_agree_with_the_hand_derivation():
    """The plant's force of given tensions/pressures (symbolic/actuation.py, a Jacobian of
    the cable-length function) equals the hand-derived virtual work in both charts."""
    from msrm_sym.symbolic.actuation import actuator_forces
    from msrm_sym.symbolic.kinematics import split_params
    from msrm_sym.symbolic.parametrisation import get_parametrisation

    rng = np.random.default_rng(7)
    for chart in CHARTS:
        q = ca.SX.sym("q", 4)
        t, p = ca.SX.sym("t", 6), ca.SX.sym("p", 6)
        par = ca.SX.sym("par", layout.params(2).size)
        expr = actuator_forces(get_parametrisation(chart), q, split_params(par, 2)[0], t, p,
                               A["chamber_arm"], A["chamber_area"])
        f = ca.Function("f", [q, t, p, par], [expr])
        for _ in range(5):
            qv, tv, pv = rng.uniform(-3, 3, 4), rng.uniform(0, 50, 6), rng.uniform(0, 2e5, 6)
            np.testing.assert_allclose(np.asarray(f(qv, tv, pv, P.to_vector())).ravel(),
                                       force_of(chart, qv, tv, pv), rtol=1e-12, atol=1e-14)


def test_pil_step_reply_carries_the_tensions_and_takes_other_limits():
    """PIL (item 4): a STEP reply is ticks, TAU, LOG; the LOG's tension and pressure
    entries are what the firmware step allocated, and decode back (float32) from the frame;
    a scenario with actuator limits other than the header's is taken (CONFIG carries the
    limits; it was refused while the firmware used the header's)."""
    from msrm_sym.firmware import frames
    from msrm_sym.firmware.pil import check_pil_scenario
    from msrm_sym.simulation.scenario import load_scenario

    n_log = layout.log(2).size
    log = np.zeros(n_log)
    sl = layout.log(2).slices()
    log[sl["tension"]] = [2.0, 7.5, 31.25, 2.0, 60.0, 12.5]
    log[sl["pressure"]] = [0.0, 1.5e5, 2.5e4, 0.0, 0.0, 3.0e3]
    payload = np.uint32(1234).tobytes() + frames.pack_floats(np.arange(4.0), log)
    tau, got_log, ticks = frames.decode_step_reply(payload, 4, n_log)
    tension, pressure = frames.step_actuation(got_log, 2)
    assert ticks == 1234
    np.testing.assert_array_equal(tension, log[sl["tension"]])
    np.testing.assert_array_equal(pressure, log[sl["pressure"]])
    check_pil_scenario(load_scenario("paper", actuation="tendons"))
    check_pil_scenario(load_scenario("paper", actuation="tendons",
                                     **{"actuators.T_max": 80.0, "actuators.prioritised": 1}))


def test_pil_runs_the_tendon_driven_loop_on_the_emulated_target():
    """msrm-sym pil with actuation = tendons (item 4): the float step's tensions come back
    in the STEP replies, drive the host plant, and match the all-double tendon run (the
    paper scenario's first 0.3 s, where it saturates and loses rank in (kappa, phi))."""
    from msrm_sym.firmware import pil as pil_mod
    from msrm_sym.firmware.toolchain import missing_reason

    reason = missing_reason(need_qemu=True)
    if reason:
        pytest.skip(reason)
    from msrm_sym.firmware.build import cached_firmware

    image = cached_firmware(pil_mod.default_control_dir())
    pr = pil_mod.run_pil("paper", duration=0.3, image=image, actuation="tendons")
    s = pr.stats
    assert s["actuation"] == "tendons" and abs(s["iae_rel_diff"]) <= 0.01
    assert s["max_abs_dtension"] < 0.05  # N, float32 against double
    assert pr.result.tension.shape == (300, 6)
    assert pr.result.tension.min() >= A["T_min"] - 1e-4
    assert pr.result.tension.max() <= A["T_max"] + 1e-4

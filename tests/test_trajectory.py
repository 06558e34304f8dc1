"""Set-point trajectories: minimum-jerk moves through waypoints and the harmonic (circle) term,
evaluated in the generated step and fed forward through the impedance filter.

Before, the set point was a constant q0 (qd_0 = qdd_0 = 0 in Eq. 27); a moving target
reached the inner laws only through the impedance filter's lag. The family is checked
against hand-derived closed forms (not the code's own output), the feed-forward against the
filter identity (no load: q_r = q*(t)), and the scenario, engines and user steps around it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control.trajectory import Trajectory, trajectory_function
from msrm_sym.simulation.scenario import load_scenario, scenario_from_toml

Q0 = np.array([1.0, -0.5, 1.0, -0.5])
TARGET = np.array([3.0, -1.5, 3.0, -1.5])


def _minimum_jerk(t, t0, t1, qa, qb):
    """q, qd, qdd of the quintic rest-to-rest move (Flash and Hogan), by hand."""
    T = t1 - t0
    s = np.clip((t - t0) / T, 0.0, 1.0)[:, None]
    inside = ((t > t0) & (t < t1))[:, None]
    d = qb - qa
    q = qa + d * (10 * s**3 - 15 * s**4 + 6 * s**5)
    qd = np.where(inside, d * (30 * s**2 - 60 * s**3 + 30 * s**4) / T, 0.0)
    qdd = np.where(inside, d * (60 * s - 180 * s**2 + 120 * s**3) / T**2, 0.0)
    return q, qd, qdd


def test_minimum_jerk_moves_match_the_quintic_by_hand():
    """Two moves (Q0 -> TARGET over 0.2-1.2 s, back over 1.2-2.0 s): position, velocity and
    acceleration of the step's family equal the hand-derived quintic and its derivatives."""
    tr = Trajectory.through([(1.2, TARGET), (2.0, Q0)], start=0.2)
    t = np.linspace(0.0, 2.5, 401)
    q, qd, qdd = tr.evaluate(t, Q0)
    first = _minimum_jerk(t, 0.2, 1.2, Q0, TARGET)
    second = _minimum_jerk(t, 1.2, 2.0, TARGET, Q0)
    np.testing.assert_allclose(q, first[0] + second[0] - TARGET, atol=1e-12)
    np.testing.assert_allclose(qd, first[1] + second[1], atol=1e-10)
    np.testing.assert_allclose(qdd, first[2] + second[2], atol=1e-8)
    # rest at every waypoint, the waypoints reached
    for k, (tk, point) in enumerate(((0.2, Q0), (1.2, TARGET), (2.0, Q0))):
        qk, qdk, qddk = tr.evaluate(np.array([tk]), Q0)
        np.testing.assert_allclose(qk[0], point, atol=1e-12, err_msg=f"waypoint {k}")
        np.testing.assert_allclose(qdk[0], 0.0, atol=1e-12)
        np.testing.assert_allclose(qddk[0], 0.0, atol=1e-9)


def test_circle_matches_the_product_rule_by_hand():
    """The harmonic term with its minimum-jerk envelope e: q = q0 + e (A cos + B sin),
    qd = e' c + e c', qdd = e'' c + 2 e' c' + e c'' (derived by hand)."""
    radius, period, ramp, start = 0.7, 1.5, 0.6, 0.25
    tr = Trajectory.circle(radius, period, 2, ramp=ramp, start=start)
    w = 2 * math.pi / period
    t = np.linspace(0.0, 3.0, 301)
    tau = t - start
    s = np.clip(tau / ramp, 0.0, 1.0)
    inside = (tau > 0) & (tau < ramp)
    e = 10 * s**3 - 15 * s**4 + 6 * s**5
    e1 = np.where(inside, (30 * s**2 - 60 * s**3 + 30 * s**4) / ramp, 0.0)
    e2 = np.where(inside, (60 * s - 180 * s**2 + 120 * s**3) / ramp**2, 0.0)
    c = np.stack([np.cos(w * tau), np.sin(w * tau)], 1) * radius
    c1 = np.stack([-np.sin(w * tau), np.cos(w * tau)], 1) * radius * w
    c2 = -(w**2) * c
    q, qd, qdd = tr.evaluate(t, np.zeros(4))
    for m in range(2):
        cols = slice(2 * m, 2 * m + 2)
        np.testing.assert_allclose(q[:, cols], e[:, None] * c, atol=1e-12)
        np.testing.assert_allclose(qd[:, cols], e1[:, None] * c + e[:, None] * c1, atol=1e-10)
        np.testing.assert_allclose(qdd[:, cols], e2[:, None] * c + 2 * e1[:, None] * c1
                                   + e[:, None] * c2, atol=1e-8)


def test_an_all_zero_vector_is_the_constant_set_point():
    """A NULL trajectory in C (zeros) or a missing input of a CasADi call: durations 0 must
    not give 0 / 0; the set point is q0 and its derivatives 0."""
    fn = trajectory_function(2)
    zeros = np.zeros(layout.trajectory(2).size)
    for t in (0.0, 0.5, 7.0):
        q, qd, qdd = (np.asarray(v).ravel() for v in fn(t, Q0, zeros))
        np.testing.assert_array_equal(q, Q0)
        np.testing.assert_array_equal(qd, 0.0)
        np.testing.assert_array_equal(qdd, 0.0)


def _circle(duration=4.0, **keys):
    sc = load_scenario("circle", duration=duration, **keys)
    return sc, ms.simulate(sc)


def test_feed_forward_keeps_the_impedance_reference_on_the_trajectory():
    """Without a load the impedance filter's reference equals q*(t) (Eq. 27 around a moving
    set point: its error starts at rest at 0 and has no input). The discrete filter holds
    qdd* over a period, so q_r trails by a first-order discretisation error, about 1e-3 at
    1 kHz on the 1 1/m circle and half that at 2 kHz; without the feed-forward the filter
    (K_d / M_d = 2 1/s^2) would trail the circle by about its radius. The robot follows q_r
    (tip error below 0.2 mm)."""
    errors = []
    for period in (1e-3, 5e-4):
        sc, run = _circle(period=period)
        q_des = run.set_point_series
        np.testing.assert_allclose(q_des, sc.trajectory.evaluate(run.t, sc.set_point)[0],
                                   atol=1e-12)
        assert np.abs(q_des).max() > 0.99  # the circle was run
        errors.append(np.abs(run.q_r - q_des).max())
        assert np.linalg.norm(run.tip_error, axis=1).max() < 2e-4
    assert errors[0] < 2e-3
    assert 1.7 < errors[0] / errors[1] < 2.3  # first order in the period


def test_waypoint_step_with_tendons_converges_in_both_charts():
    """The 2.24 1/m step as a 0.5 s minimum-jerk move, tendon-driven with the robust preset:
    q stays within 1e-2 of q*(t) from 1 s on, in both charts (the same robot state)."""
    for chart, start, end in (
            ("curvature_vector", Q0, TARGET),
            ("kappa_phi", [1.118, -0.464] * 2, [3.354, -0.464] * 2)):
        run = ms.simulate("paper", duration=2.0, pu=0.10, forces=[],
                          **{"model.parametrisation": chart, "run.initial_q": list(start),
                             "run.set_point": list(start), "run.actuation": "tendons"},
                          trajectory=Trajectory.through([(0.6, list(end))], start=0.1),
                          **ms.preset("robust"))
        late = run.t >= 1.0
        assert np.abs(run.q - run.set_point_series)[late].max() < 1e-2, chart
        np.testing.assert_allclose(run.set_point_series[-1], end, atol=1e-12)


def test_the_engines_agree_bit_for_bit_with_a_trajectory():
    """The fused chunk and the Python loop run the same generated step: equal records."""
    sc = load_scenario("circle", duration=1.5)
    fused, python = ms.simulate(sc), ms.simulate(sc, engine="python")
    np.testing.assert_array_equal(fused.q, python.q)
    np.testing.assert_array_equal(fused.q_des, python.q_des)


def test_no_trajectory_logs_the_constant_set_point():
    run = ms.simulate("paper", duration=0.2)
    np.testing.assert_array_equal(run.q_des, np.broadcast_to(run.scenario.set_point,
                                                             run.q.shape))


def test_a_trajectory_survives_toml_and_a_saved_result(tmp_path):
    sc = load_scenario("circle", duration=1.0).replace(
        trajectory=Trajectory.through([(0.5, [0.5, 0.2, 0.5, 0.2])]))
    again = scenario_from_toml(sc.to_toml())
    assert again == sc
    np.testing.assert_array_equal(again.trajectory_vector, sc.trajectory_vector)
    run = ms.simulate(sc)
    loaded = ms.load_result(run.to_npz(tmp_path / "run.npz"))
    assert loaded == run


@pytest.mark.parametrize(("table", "message"), [
    ({"waypoints": [[0.5, 1, 0, 1, 0], [0.4, 1, 1, 1, 1]]}, "must be after"),
    ({"waypoints": [[0.5, 1, 0, 1]]}, "waypoint 0 must be"),
    ({"waypoints": [[0.5, 99.0, 0, 1, 0]]}, "beyond kappa_limit"),
    ({"interpolation": "cubic", "waypoints": [[0.5, 1, 0, 1, 0]]}, "interpolation"),
    ({"circle": {"radius": -1.0, "period": 2.0}}, "radius"),
    ({"circle": {"radius": 1.0}}, "needs radius and period"),
    ({"speed": 2}, "unknown keys"),
    ({"waypoints": [[0.1 * (k + 1), 0, 0, 0, 0] for k in range(layout.MAX_MOVES + 1)]},
     "at most"),
])
def test_bad_trajectories_are_refused_by_name(table, message):
    with pytest.raises(ValueError, match=message):
        load_scenario("paper", trajectory=table)


def test_a_chart_change_does_not_silently_remap_a_trajectory():
    """A minimum-jerk move in one chart is not one in the other: refused unless the
    trajectory is given with the new chart."""
    sc = load_scenario("circle")
    with pytest.raises(ValueError, match="give the trajectory in the new chart"):
        sc.replace(parametrisation="kappa_phi")
    moved = sc.replace(parametrisation="kappa_phi", trajectory=None)
    assert moved.trajectory is None


def test_a_user_step_must_take_the_trajectory():
    """A python-engine controller step learns the trajectory only as the keyword
    trajectory=; one without it is refused up front instead of tracking q0."""
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure(parametrisation="curvature_vector"))["step"].function

    def old_style(t, q, qd, state, q0, params, gains, options, profile, tau_meas):
        return step(t, q, qd, state, q0, params, gains, options, profile, tau_meas,
                    layout.actuators().defaults(), layout.trajectory(2).defaults())

    with pytest.raises(ValueError, match="keyword trajectory="):
        ms.simulate("circle", duration=0.1, engine="python", controller_step=old_style)

    def new_style(t, q, qd, state, q0, params, gains, options, profile, tau_meas, *,
                  trajectory):
        out = step(t, q, qd, state, q0, params, gains, options, profile, tau_meas,
                   layout.actuators().defaults(), trajectory)
        return [np.asarray(o).ravel() for o in out[:3]]

    sc = load_scenario("circle", duration=0.3)
    ours = ms.simulate(sc, engine="python", controller_step=new_style)
    np.testing.assert_allclose(ours.q, ms.simulate(sc).q, atol=1e-12)

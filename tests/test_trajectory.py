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
from emitter_cases import LIBM_RTOL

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
    q, qd, qdd, _ = tr.evaluate(t, Q0)
    first = _minimum_jerk(t, 0.2, 1.2, Q0, TARGET)
    second = _minimum_jerk(t, 1.2, 2.0, TARGET, Q0)
    np.testing.assert_allclose(q, first[0] + second[0] - TARGET, atol=1e-12)
    np.testing.assert_allclose(qd, first[1] + second[1], atol=1e-10)
    np.testing.assert_allclose(qdd, first[2] + second[2], atol=1e-8)
    # rest at every waypoint, the waypoints reached
    for k, (tk, point) in enumerate(((0.2, Q0), (1.2, TARGET), (2.0, Q0))):
        qk, qdk, qddk, _ = tr.evaluate(np.array([tk]), Q0)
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
    q, qd, qdd, _ = tr.evaluate(t, np.zeros(4))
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
        q, qd, qdd, jerk = (np.asarray(v).ravel() for v in fn(t, Q0, zeros))
        np.testing.assert_array_equal(q, Q0)
        np.testing.assert_array_equal(qd, 0.0)
        np.testing.assert_array_equal(qdd, 0.0)
        np.testing.assert_array_equal(jerk, 0.0)


def _circle(duration=4.0, **keys):
    sc = load_scenario("circle", duration=duration, **keys)
    return sc, ms.simulate(sc)


def test_feed_forward_keeps_the_impedance_reference_on_the_trajectory():
    """Without a load the impedance filter's reference equals q*(t) (Eq. 27 around a moving
    set point: its error starts at rest at 0 and has no input). The step's update adds the
    trajectory's jerk to the filter's Taylor expansion, so q_r leaves q* only by the
    update's third-order remainder and by what the load estimate drives (with the exact
    model, the observer's own first-order residual, about 2e-5 N m^2 at 1 kHz): within 3e-6
    of the 1 1/m circle at 1 kHz, and more than 2.5 times closer at 2 kHz. Holding qdd* over
    the period trailed by 1.1e-3; without any feed-forward the filter (K_d / M_d =
    2 1/s^2) would trail the circle by about its radius. The robot follows q_r: tip error
    below 0.2 mm at PU 0.10."""
    errors = []
    for period in (1e-3, 5e-4):
        sc, run = _circle(period=period, pu=0.0)
        q_des = run.set_point_series
        np.testing.assert_allclose(q_des, sc.trajectory.evaluate(run.t, sc.run.set_point)[0],
                                   atol=1e-12)
        assert np.abs(q_des).max() > 0.99  # the circle was run
        errors.append(np.abs(run.q_r - q_des).max())
    assert errors[0] < 3e-6
    assert errors[0] / errors[1] > 2.5
    _, run = _circle()
    assert np.linalg.norm(run.tip_error, axis=1).max() < 2e-4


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


def test_the_engines_agree_with_a_trajectory():
    """The fused chunk and the Python loop run the same generated step: equal records, to
    LIBM_RTOL (docs/design.md §8, "One sin/cos": the fused engine's chunks take sincos.py's
    sin and cos, the Python loop's compiled step, the committed C, libm's)."""
    sc = load_scenario("circle", duration=1.5)
    fused, python = ms.simulate(sc), ms.simulate(sc, engine="python")
    np.testing.assert_allclose(fused.q, python.q, rtol=0, atol=LIBM_RTOL * np.abs(python.q).max())
    np.testing.assert_allclose(fused.q_des, python.q_des, rtol=0,
                               atol=LIBM_RTOL * np.abs(python.q_des).max())


def test_no_trajectory_logs_the_constant_set_point():
    run = ms.simulate("paper", duration=0.2)
    np.testing.assert_array_equal(run.q_des, np.broadcast_to(run.scenario.run.set_point,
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


def test_the_readme_tracking_example_runs_as_written(capsys):
    """The README's trajectory section runs and its two claims hold: the circle's tip RMS
    error about 0.005 mm, and the tendon-driven move within 1e-2 of q*(t) all along."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("## Trajectory tracking", 1)[1].split("\n## ", 1)[0]
    (code,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    exec(compile(code, "README.md trajectory block", "exec"), {"__name__": "readme"})
    tip_rms, worst = (float(v) for v in capsys.readouterr().out.split())
    assert 2e-4 < tip_rms < 1e-2
    assert worst < 1e-2


def test_the_written_out_minimum_jerk_derivatives_are_casadis_ad():
    """minimum_jerk_derivatives (written out for the tick's cost) against CasADi's AD of the
    clipped quintic, before, inside and after a move, and at a sub-MIN_DURATION duration.
    At the move's first instant itself the jerk jumps; the step reads it as before the move
    (0), CasADi's AD gives the kink half of it."""
    import casadi as ca

    from msrm_sym.control.trajectory import minimum_jerk, minimum_jerk_derivatives

    t, start, duration = ca.SX.sym("t"), ca.SX.sym("start"), ca.SX.sym("duration")
    ad = [minimum_jerk((t - start) / ca.fmax(duration, 1e-9))]
    for _ in range(3):
        ad.append(ca.jacobian(ad[-1], t))
    ours = ca.Function("ours", [t, start, duration],
                       minimum_jerk_derivatives(t, start, duration))
    theirs = ca.Function("ad", [t, start, duration], ad)
    for args in ((0.1, 0.2, 0.7), (0.2001, 0.2, 0.7), (0.45, 0.2, 0.7), (0.8999, 0.2, 0.7),
                 (1.3, 0.2, 0.7), (5.0, 0.0, 0.0)):
        a = np.array([float(v) for v in ours(*args)])
        b = np.array([float(v) for v in theirs(*args)])
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9, err_msg=str(args))
    np.testing.assert_array_equal([float(v) for v in ours(0.0, 0.0, 1.0)], 0.0)

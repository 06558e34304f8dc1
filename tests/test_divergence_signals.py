"""Divergence on everything that can run away: the impedance reference, the controller's
generalized forces and its adaptation, not only the plant state (simulation/divergence.py).

The reproducer is a fault-injection finding: task-space impedance with tendon actuation in
the (kappa, phi) chart returned a "successful" run whose reference reached 4.8e36 and whose
commanded torque reached 1.5e75 while saturated cables held the plant (max |q| 0.32).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.analysis.studies import sweep
from msrm_sym.runtime.loader import load
from msrm_sym.simulation.divergence import FORCE_LIMIT_FACTOR, limit_value
from msrm_sym.simulation.engines.plan import ENGINES
from msrm_sym.simulation.scenario import load_scenario

#: The fault-injection reproducer, as the finding wrote it.
RUNAWAY_REFERENCE = {
    "run.period": 0.002, "run.duration": 0.036, "pu": 0.0, "run.actuation": "tendons",
    "impedance.form": "task",
    "run.initial_q": [0.04598158834829645, 0.2539299419096781, -6.775493338784244e-05,
                      -0.3230424794536786],
    "run.initial_qd": [0, 0, 0, 0],
    "forces": [{"start": 0.02, "end": 0.06, "force": [0.778, 0.656, 0.0]}],
}  # fmt: skip
#: The controller signals (SIGNALS names) whose runaway is now divergence.
CONTROLLER_SIGNALS = ("q_r.", "qd_r.", "tau_c[", "r[", "tau_hat_e[", "Dhat[")


def _step_integrating_the_demand():
    """The compiled-from-CasADi controller step as a Python controller_step, with the
    options' realised_force flag forced to 0: the observer integrates the demanded force,
    as every step did before the flag (the reproducer's configuration)."""
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure())["step_task"].function
    flag = layout.options().index("realised_force")

    def demanded(t, q, qd, state, q0, params, gains, options, profile, tau_meas):
        options = np.array(options, float)
        options[flag] = 0.0
        out = step(t, q, qd, state, q0, params, gains, options, profile, tau_meas,
                   layout.actuators().defaults(), layout.trajectory(2).defaults())
        tau, state_next, log = (np.array(o).ravel() for o in out[:3])
        return tau, state_next, log

    return demanded


def test_runaway_reference_under_saturated_cables_is_divergence():
    """The reproducer returned max|q_r| 4.8e36, max|tau_c| 1.5e75 and IAE 7.9e33 as a valid
    run: the observer integrated the demanded force that saturated cables did not produce,
    so its residual, the reference it drives and the torque ran away while the plant was
    held. That step (realised_force = 0) now raises SimulationDiverged naming a controller
    signal while the plant is still inside its bounds."""
    with pytest.raises(ms.SimulationDiverged) as info:
        ms.simulate("paper", engine="python", controller_step=_step_integrating_the_demand(),
                    **RUNAWAY_REFERENCE)
    exc = info.value
    assert exc.coordinate.startswith(CONTROLLER_SIGNALS), exc.coordinate
    assert exc.limit is not None and abs(exc.value) > exc.limit
    assert np.isfinite(exc.state).all() and np.abs(exc.state[:4]).max() < 40.0


@pytest.mark.parametrize("engine", ENGINES)
def test_tendon_observer_integrates_the_realised_force(engine):
    """With tendon actuation the step's observer integrates the realised force (the
    allocation's tau - tau_unrealised), so the reproducer is an ordinary run, and the
    observer's own equation is the witness: its residual r settles on the true load tau_e
    (J^T F), although the cables leave up to about 2.6 of the demand unrealised; a residual
    of the demanded force would carry that unrealised part."""
    kw = {**RUNAWAY_REFERENCE, "run.period": 0.001, "run.duration": 0.5}
    run = ms.simulate("paper", engine=engine, **kw)
    assert np.abs(run.q_r).max() < 1.0 and np.abs(run.tau_c).max() < 10.0
    assert run.saturated.mean() > 0.5  # the cables saturate most of the run
    unrealised = np.abs(run.tau_unrealised).max()
    assert unrealised > 1.0
    assert np.abs(run.tau_e_hat - run.tau_e)[-100:].max() < 0.01 * unrealised


def test_controller_signals_are_judged_in_the_batched_lanes(batched_calls):
    """The batched engine of the studies (torque-driven lanes; a tendon-driven run such as
    the reproducer runs alone, through the fused engine above) judges the same signals:
    grid points with a tight force_limit or adaptation_limit diverge on tau_c/r/tau_hat_e
    or Dhat, the others not, and every row equals the one-rollout-per-run sweep."""
    seen = batched_calls
    grid = {"force_limit": [0.1, 1e4], "adaptation_limit": [1.0, 1e6]}
    kw = dict(runs=3, controllers=("absm",), seed=2, workers=1, progress=False,
              batch_size=12, duration=2.5)
    single = pd.DataFrame(sweep("paper", grid, lanes=1, **kw))
    assert seen == []
    batched = pd.DataFrame(sweep("paper", grid, lanes=4, **kw))
    assert seen and sum(seen) >= 8
    assert single.equals(batched)
    force, dhat = batched.force_limit == 0.1, batched.adaptation_limit == 1.0
    assert batched.diverged[force | dhat].all() and not batched.diverged[~(force | dhat)].any()
    tight_force, tight_dhat = force & ~dhat, dhat & ~force
    coordinate = batched.diverged_coordinate
    assert coordinate[tight_force].str.match(r"(tau_c|r|tau_hat_e)\[").all()
    assert coordinate[tight_dhat].str.startswith("Dhat[").all()


@pytest.mark.parametrize("engine", ENGINES)
def test_force_limit_bounds_the_commanded_force(engine):
    """force_limit bounds |tau_c|: with a limit below the paper run's largest commanded
    force, the run stops at the first tick (found on an unbounded run) where some entry of
    tau_c, r or tau_hat_e exceeds it."""
    duration, limit = 2.5, 0.1
    free = ms.simulate("paper", duration=duration, engine=engine)
    over = np.maximum.reduce([np.abs(free.tau_c), np.abs(free.tau_e_hat)]) > limit
    assert over.any()
    k = int(np.argmax(over.any(axis=1)))
    with pytest.raises(ms.SimulationDiverged) as info:
        ms.simulate("paper", duration=duration, engine=engine, force_limit=limit)
    exc = info.value
    assert exc.t == free.t[k] and exc.limit == limit and exc.limit_name == "force_limit"
    assert exc.coordinate.startswith(("tau_c[", "r[", "tau_hat_e["))


def test_adaptation_limit_bounds_dhat():
    """adaptation_limit bounds |Dhat| entry by entry: ABSM's estimate reaches about 38 in
    the paper run, so a limit of 1 stops it where |Dhat| first exceeds 1."""
    free = ms.simulate("paper", duration=2.0)
    k = int(np.argmax((np.abs(free.d_hat) > 1.0).any(axis=1)))
    with pytest.raises(ms.SimulationDiverged) as info:
        ms.simulate("paper", duration=2.0, adaptation_limit=1.0)
    exc = info.value
    assert exc.coordinate.startswith("Dhat[") and exc.limit_name == "adaptation_limit"
    assert exc.t == free.t[k]


def test_reference_in_the_final_controller_state_is_bounded():
    """After the last period the controller state's q_r is judged too: a step whose last
    update sends q_r beyond kappa_limit is divergence at t = duration, named q_r.kappa_1."""
    from msrm_sym.control.step import control_functions, state_layout
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure())["step"].function
    q_r = state_layout(2)["q_r"]

    def reference_jumps_at_the_end(t, *args):
        tau, state, log = (np.array(o).ravel() for o in step(
            t, *args, layout.actuators().defaults(), layout.trajectory(2).defaults())[:3])
        if t > 0.0085:
            state[q_r.start] = 100.0
        return tau, state, log

    with pytest.raises(ms.SimulationDiverged) as info:
        ms.simulate(duration=0.01, engine="python", controller_step=reference_jumps_at_the_end)
    assert (info.value.coordinate, info.value.limit_name) == ("q_r.kappa_1", "kappa_limit")
    assert info.value.t == pytest.approx(0.01)


def test_derived_force_limit_is_the_elastic_force_at_the_limits():
    """The default force_limit is FORCE_LIMIT_FACTOR times the largest elastic generalized
    force at the coordinate limits; the elastic forces are read off the model's own
    potential forces (gravity 0) at kappa = kappa_limit and at phi = phi_limit."""
    robot = ms.RobotParams(gravity=0.0)
    sc = load_scenario("paper", robot=robot)
    model = load(robot)
    at_kappa = np.asarray(model.call("potential_forces", [sc.run.kappa_limit, 0, 0, 0]))
    at_phi = np.asarray(model.call("potential_forces", [1.0, sc.run.phi_limit, 0, 0]))
    elastic = max(abs(at_kappa.ravel()[0]), abs(at_phi.ravel()[1]))
    assert limit_value(sc, "force_limit") == pytest.approx(FORCE_LIMIT_FACTOR * elastic,
                                                           rel=1e-12)
    assert limit_value(sc.replace(force_limit=3.0), "force_limit") == 3.0
    # Dhat (acceleration units) from rest past the rate limit in one period
    assert limit_value(sc, "adaptation_limit") == pytest.approx(200.0 / 1e-3)


def test_limits_are_scenario_keys_and_round_trip(tmp_path):
    """force_limit and adaptation_limit are [run] keys, > 0; left out they stay derived and
    are not written to TOML, given they round-trip."""
    sc = load_scenario("paper")
    assert sc.run.force_limit is None and "force_limit" not in sc.to_dict()["run"]
    given = sc.replace(**{"run.force_limit": 50.0, "run.adaptation_limit": 1e4})
    path = tmp_path / "limits.toml"
    path.write_text(given.to_toml())
    again = load_scenario(path)
    assert (again.run.force_limit, again.run.adaptation_limit) == (50.0, 1e4)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="force_limit must be a number > 0"):
            sc.replace(force_limit=bad)

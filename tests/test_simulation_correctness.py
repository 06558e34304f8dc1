"""simulate(): no silent wrong number, no false alarm, no runaway work (each
test's docstring says what it reproduces)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from msrm_sym import layout
from msrm_sym.control.gains import GAIN_NAMES, Gains
from msrm_sym.params import RobotParams
from msrm_sym.simulation import SimulationDiverged, load_scenario, run_inputs, simulate, single_run
from msrm_sym.simulation.engines import python_loop

ENGINES = ("fused", "python")


@pytest.fixture
def no_build(monkeypatch):
    """Fail at once if simulate() gets as far as loading or compiling anything: the checks
    under test must come first."""

    def refuse(*args, **kwargs):
        raise AssertionError("simulate() started building before validating its input")

    monkeypatch.setattr(single_run, "load", refuse)
    monkeypatch.setattr(single_run, "simulation_library", refuse)


def _last_period_pulse(force):
    """A pulse inside the last period of a 10-tick run only (ticks at 0, ..., 9 ms; the RK4
    stages of the last period evaluate the load at 9.5 ms)."""
    return [{"start": 0.0094, "end": 0.0096, "force": force}]


def _python_step():
    """The controller step through CasADi's interpreter, as a Python controller_step."""
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure())["step"].function

    def python_step(*args):
        constant = (layout.actuators().defaults(), layout.trajectory(2).defaults())
        return [np.array(o).ravel() for o in step(*args, *constant)][:3]

    return python_step


# ---------------------------------------------------------------- item 5: the final state
@pytest.mark.parametrize("engine", ENGINES)
def test_blow_up_in_the_last_period_is_reported(engine):
    """A 3e6 N pulse inside the last period returned final_state with
    |kappa| = 67 (limit 40) and no error."""
    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=0.01, engine=engine, forces=_last_period_pulse([3e6, 0.0, 0.0]))
    exc = info.value
    assert exc.t == pytest.approx(0.01)  # after the last period, not at a tick
    assert exc.limit is not None and abs(exc.value) > exc.limit
    names = {"kappa_limit": "kappa_", "phi_limit": "phi_", "kappa_rate_limit": "kappa_dot_",
             "phi_rate_limit": "phi_dot_"}
    assert exc.coordinate.startswith(names[exc.limit_name])


@pytest.mark.parametrize("engine", ENGINES)
def test_non_finite_state_after_the_last_period_is_reported(engine):
    """A pulse in the last period that overflows the state returned a NaN
    final_state without an error."""
    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=0.01, engine=engine, forces=_last_period_pulse([1e300, 0.0, 0.0]))
    assert info.value.t == pytest.approx(0.01) and info.value.limit is None
    assert not np.isfinite(info.value.value) and "not finite" in str(info.value)


def test_non_finite_force_is_bad_input():
    """A pulse of force [nan, 0, 0] was accepted and produced a NaN
    final_state; it is refused as input now."""
    with pytest.raises(ValueError, match=r"forces\[0\]: start and force must be finite"):
        load_scenario("paper", forces=_last_period_pulse([float("nan"), 0.0, 0.0]))


def test_non_finite_controller_state_after_the_last_tick_is_reported():
    """A controller whose state turns NaN in its last update (plant
    still finite) returned normally."""
    step = _python_step()

    def nan_at_the_end(t, *args):
        tau, state, log = step(t, *args)
        if t > 0.0085:  # the last tick of a 10-tick run
            state[3] = np.nan
        return tau, state, log

    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=0.01, engine="python", controller_step=nan_at_the_end)
    assert info.value.coordinate == "controller_state[3]" and info.value.index == 3
    assert info.value.t == pytest.approx(0.01)


def test_cli_simulate_exits_1_and_writes_nothing_when_the_last_period_diverges(tmp_path):
    """The CLI exited 0 and wrote the runaway final state into run.npz."""
    from msrm_sym.cli import main

    pulse = json.dumps(_last_period_pulse([3e6, 0.0, 0.0]))
    code = main(["simulate", "--duration", "0.01", "--set", f"forces={pulse}", "--out",
                 str(tmp_path)])
    assert code == 1 and not (tmp_path / "run.npz").exists()


# ---------------------------------------------------------------- item 6: the whole state
def test_winding_phi_is_divergence():
    """A PD run on a random 25 % plant whose phi winds past 80 rad, with
    |kappa| < 40 throughout, was returned as a valid run."""
    kw = dict(controller="pd", pu=0.25, uncertainty_mode="random", seed=1116311783)
    with pytest.raises(SimulationDiverged) as info:
        simulate(**kw)
    exc = info.value
    # Independent witness, with the bounds out of the way: phi winds, kappa stays < 40.
    loose = simulate(**kw, phi_limit=1e4, kappa_rate_limit=1e6, phi_rate_limit=1e6)
    phi = np.abs(loose.q[:, 1::2])
    assert phi.max() > 10 * np.pi and np.abs(loose.q[:, 0::2]).max() < 40.0
    assert exc.coordinate.startswith(("phi_", "kappa_dot_", "phi_dot_"))
    assert exc.t < loose.t[np.argmax((phi > 2 * np.pi).any(axis=1))] + 1e-12


@pytest.mark.parametrize("engine", ENGINES)
def test_divergence_names_coordinate_index_value_and_limit(engine):
    """SimulationDiverged said only "non-finite state" or "|kappa| >
    kappa_limit"; it now names the first value out of bounds. Checked against the first
    tick of an unbounded run where |kappa_dot| exceeds 0.5."""
    reference = simulate(duration=2.5, engine=engine)
    over = np.abs(reference.qd[:, 0::2]) > 0.5
    k = int(np.argmax(over.any(axis=1)))
    module = int(np.argmax(over[k]))
    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=2.5, engine=engine, kappa_rate_limit=0.5)
    exc = info.value
    assert exc.t == reference.t[k]
    assert (exc.coordinate, exc.index) == (f"kappa_dot_{module + 1}", 2 * module)
    assert exc.value == reference.qd[k, 2 * module]
    assert (exc.limit, exc.limit_name) == (0.5, "kappa_rate_limit")
    assert f"kappa_dot_{module + 1}" in str(exc) and "kappa_rate_limit = 0.5" in str(exc)


def test_non_finite_torque_names_its_column():
    """Any non-finite recorded value (here the controller's torque, with
    the state still finite) is divergence, reported by name and tick."""
    step = _python_step()

    def nan_torque_at_tick_5(t, *args):
        tau, state, log = step(t, *args)
        if abs(t - 0.005) < 1e-9:
            tau[1] = np.nan
        return tau, state, log

    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=0.01, engine="python", controller_step=nan_torque_at_tick_5)
    assert (info.value.coordinate, info.value.index) == ("tau_c[1]", 1)
    assert info.value.t == 0.005 and np.isfinite(info.value.state).all()


def test_record_check_fast_path_agrees_with_the_row_by_row_test():
    """check_records accepts the common chunk with two reductions (the sum of all entries,
    one comparison of all bounded values): entries of an unbounded column (the true load
    tau_e) whose sum overflows to inf while each is finite are no divergence, and a single
    inf, a NaN (among huge values that would hide it from a plain maximum) or one bound
    crossed in any row still names its column."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.divergence import check_records

    sc = load_scenario("paper")
    lay = record_layout(sc.n_modules)
    rows = np.zeros((50, lay["log"].stop))
    tau = lay["tau_c"].start
    rows[:, lay["tau_e"]] = 1e308  # finite, but the sum of the columns overflows
    with np.errstate(over="ignore"):
        assert not np.isfinite(rows.sum())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nor a warning of the overflow
        check_records(sc, rows)
    for column, value, name in ((tau + 1, np.inf, "tau_c[1]"), (tau + 2, np.nan, "tau_c[2]"),
                                (lay["qd"].start + 1, 2 * sc.run.phi_rate_limit, "phi_dot_1")):
        bad = rows.copy()
        bad[37, column] = value
        with pytest.raises(SimulationDiverged) as info:
            check_records(sc, bad)
        assert info.value.coordinate == name


def test_bounds_are_scenario_keys(tmp_path):
    """The bounds are configurable in [run], must be > 0, and the start of
    a run must lie inside them."""
    path = tmp_path / "bounds.toml"
    path.write_text("[run]\nkappa_limit = 30.0\nphi_limit = 3.0\nkappa_rate_limit = 50.0\n"
                    "phi_rate_limit = 60.0\n")
    sc = load_scenario(path)
    run = sc.run
    assert (run.kappa_limit, run.phi_limit, run.kappa_rate_limit, run.phi_rate_limit) == (
        30.0, 3.0, 50.0, 60.0)
    defaults = load_scenario("paper")
    assert defaults.run.phi_limit == pytest.approx(2 * np.pi)
    with pytest.raises(ValueError, match="phi_rate_limit must be a number > 0"):
        load_scenario("paper", phi_rate_limit=0.0)
    with pytest.raises(ValueError, match=r"initial_q\[1\] \(phi_1\) = 7.0 is beyond phi_limit"):
        load_scenario("paper", initial_q=(0.02, 7.0, 0.01, -0.03))


# ---------------------------------------------------------------- item 7: gains precedence
def test_gains_without_K_I_do_not_drop_the_scenarios_K_I():
    """A scenario with K_I = 50 ran with K_I = 200 once gains=Gains(rho=...)
    was passed. Two sources that disagree are an error now."""
    sc = load_scenario("paper", K_I=50.0)
    with pytest.raises(ValueError, match=r"gains.K_I = 200 disagrees with the scenario's "
                                         r"K_I = 50"):
        simulate(sc, gains=Gains(rho=1e-3), duration=0.05)
    with pytest.raises(ValueError, match="K_I"):
        simulate(K_I=1000.0, gains=Gains(), duration=0.05)


def test_gains_that_agree_run_with_the_scenarios_K_I():
    """With gains that agree, the run is the scenario's run (same K_I in the
    gains vector and bit-identical trajectory), and differs from a K_I = 200 run."""
    sc = load_scenario("paper", K_I=50.0, duration=0.5)
    with_gains = simulate(sc, gains=Gains(K_I=50.0))
    without = simulate(sc)
    np.testing.assert_array_equal(with_gains.q, without.q)
    assert not np.array_equal(without.q, simulate(duration=0.5).q)
    vec, _, _ = run_inputs.controller_vectors(sc, Gains(K_I=50.0, rho=1e-3))
    assert vec[GAIN_NAMES.index("K_I")] == 50.0 and vec[GAIN_NAMES.index("rho")] == 1e-3


def test_reproduce_task_space_runs_keep_the_scenarios_K_I(tmp_path, monkeypatch):
    """``reproduce()`` passed gains=Gains(rho=rho) to the task-space runs, so
    a scenario's K_I was replaced by 200 there."""
    from msrm_sym.analysis import reproduce as reproduce_module

    calls = []
    real = reproduce_module.simulate

    def spy(**kw):
        calls.append(kw)
        return real(**kw)

    monkeypatch.setattr(reproduce_module, "simulate", spy)
    monkeypatch.setattr(reproduce_module, "_draw", lambda *args: [])
    reproduce_module.reproduce(tmp_path, load_scenario("paper", K_I=50.0), duration=0.01)
    task = [kw for kw in calls if kw.get("impedance_form") == "task"]
    assert len(task) == len(reproduce_module.TASK_RHOS)
    assert sorted(kw["gains"].rho for kw in task) == sorted(reproduce_module.TASK_RHOS)
    assert all(kw["gains"].K_I == 50.0 for kw in task)


# ---------------------------------------------------------------- item 8: plant_params shape
@pytest.mark.parametrize("bad", [0.3, [0.3], np.full((1, 19), 0.3), np.ones(18), np.ones(20),
                                 np.ones((19, 1))], ids=["scalar", "list1", "row", "18", "20",
                                                         "column"])
def test_plant_params_shape_is_exact(bad, no_build):
    """``plant_params`` = 0.3, [0.3] or a (1, 19) array was broadcast to all
    19 plant parameters (gravity and lengths included)."""
    with pytest.raises(ValueError, match=r"plant_params must have shape \(19,\)"):
        simulate(plant_params=bad, duration=0.01)


@pytest.mark.parametrize("index, value, match", [
    (2, -0.25, r"module 1 .*mass must be > 0"),
    (9 + 1, 0.0, r"module 2 .*length must be > 0"),
    (7, float("nan"), r"damping_psi must be finite"),
    (18, -9.81, r"gravity must be >= 0"),
])
def test_plant_params_values_are_checked(index, value, match, no_build):
    """A plant vector with a negative mass, a zero length, a NaN or a
    negative gravity was simulated."""
    p = RobotParams().to_vector()
    p[index] = value
    with pytest.raises(ValueError, match=match):
        simulate(plant_params=p, duration=0.01)


def test_valid_plant_params_are_the_plant():
    """A valid vector is used as given (the scenario's own plant vector
    reproduces the default run exactly)."""
    sc = load_scenario("paper", duration=0.2)
    nominal = RobotParams()
    p = run_inputs.plant_parameters(sc, nominal)
    np.testing.assert_array_equal(simulate(sc, plant_params=list(p)).q, simulate(sc).q)


# ---------------------------------------------------------------- item 9: whole periods
@pytest.mark.parametrize("duration, hint", [(0.0025, "use 0.002 or 0.003 s"),
                                            (0.0115, "use 0.011 or 0.012 s")])
def test_duration_must_be_a_whole_number_of_periods(duration, hint):
    """0.0025 s at 1 ms ran 2 ticks and 0.0115 s ran 12 (half-to-even
    rounding), silently."""
    with pytest.raises(ValueError, match="whole number of periods") as info:
        load_scenario("paper", duration=duration)
    assert hint in str(info.value)


@pytest.mark.parametrize("duration, period, ticks", [(10.0, 1e-3, 10_000), (0.3, 0.1, 3),
                                                     (10.0, 1e-4, 100_000), (2.5, 1e-3, 2500)])
def test_whole_durations_are_accepted(duration, period, ticks):
    """Durations that are whole numbers of periods up to round-off pass."""
    # K_I below 2 / period (the observer's stability, a scenario check of its own)
    assert load_scenario("paper", duration=duration, period=period,
                         K_I=1.0).n_ticks == ticks


# ---------------------------------------------------------------- item 12: stale memory
class _StaleHeapNumpy:
    """numpy, except that ``empty`` returns NaN-filled memory (what old heap bytes may hold)."""

    def __getattr__(self, name):
        return getattr(np, name)

    @staticmethod
    def empty(shape, dtype=float, **kwargs):
        return np.full(shape, np.nan, dtype=dtype)


@pytest.mark.parametrize("user_step", [False, True], ids=["compiled-step", "user-step"])
def test_python_engine_does_not_read_unwritten_record_columns(monkeypatch, user_step):
    """The python engine allocated its records with np.empty, filled the
    force columns only after the loop but checked whole rows every 100 ticks, so stale heap
    NaNs raised SimulationDiverged on a valid run."""
    monkeypatch.setattr(python_loop, "np", _StaleHeapNumpy())
    kw = dict(duration=0.3, forces=[{"start": 0.1, "end": 0.2, "force": [1.0, 2.0, 0.0]}])
    step = _python_step() if user_step else None
    result = simulate(engine="python", controller_step=step, **kw)
    expected = np.where(((result.t >= 0.1) & (result.t < 0.2))[:, None], [1.0, 2.0, 0.0], 0.0)
    np.testing.assert_array_equal(result.force, expected)
    assert np.isfinite(result.q).all()


# ---------------------------------------------------------------- item 15: bounds first
def test_rk4_substeps_are_bounded_before_any_build(no_build):
    """``rk4_substeps`` = 20000 was accepted and took 7.3 GB and 110 s of
    code generation before failing."""
    with pytest.raises(ValueError, match=r"rk4_substeps must be an integer in \[1, 64\]"):
        simulate(rk4_substeps=20000, duration=0.01)
    assert load_scenario("paper", rk4_substeps=64).run.rk4_substeps == 64


def test_long_runs_are_refused_with_a_memory_estimate(no_build):
    """A duration of 1e5 s got as far as allocating 46.2 GiB of records
    (1e8 ticks x 62 values x 8 bytes) and raised MemoryError. Since the allocation entries of
    the log and its set point q_des a record has 88 values: 1e8 x 88 x 8 B =
    65.6 GiB."""
    with pytest.raises(ValueError, match=r"need 65.6 GiB, beyond the limit of 1 GiB") as info:
        simulate(duration=1e5)
    assert "100000000 ticks" in str(info.value)
    # A 2-module record is t, q, qd, tau_c, tau_e (4 each), the force (3) and the log.
    from msrm_sym.control.step import log_size

    assert load_scenario("paper").record_bytes == 10_000 * (1 + 4 * 4 + 3 + log_size(2)) * 8


def test_fused_chunks_sum_their_records_and_judge_as_the_python_loop():
    """The predicated chunks sum their records while they write them, the finiteness half
    of check_records (simulation/engines/fused.py passes the sum): a 1e300 pulse in the middle of a
    chunk sends the state out of bounds and then to overflow; the fused run (the geometry
    chunk of the paper's 10 % error) raises at the tick, coordinate and value the Python
    loop, which sums in numpy, raises at. A sum that is not finite over finite records (an
    overflow) is no divergence, and a crossed bound is found with a finite sum."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.divergence import check_records

    forces = [{"start": 0.4005, "end": 0.4015, "force": [1e300, 0.0, 0.0]}]
    raised = {}
    for engine in ENGINES:
        with pytest.raises(SimulationDiverged) as info:
            simulate(duration=1.0, engine=engine, forces=forces)
        raised[engine] = info.value
    fused, loop = raised["fused"], raised["python"]
    assert 0.4 < fused.t < 0.5
    assert (fused.t, fused.coordinate, fused.index) == (loop.t, loop.coordinate, loop.index)
    assert same_value(fused.value, loop.value)
    sc = load_scenario("paper")
    rows = np.zeros((20, record_layout(sc.n_modules)["log"].stop))
    check_records(sc, rows, total=np.inf)  # finite records: the exact test finds nothing
    rows[7, record_layout(sc.n_modules)["q"].start] = 2 * sc.run.kappa_limit
    with pytest.raises(SimulationDiverged) as info:
        check_records(sc, rows, total=float(rows.sum()))
    assert info.value.coordinate == "kappa_1" and info.value.limit_name == "kappa_limit"


def same_value(a: float, b: float) -> bool:
    """Equal, or both NaN."""
    return a == b or (np.isnan(a) and np.isnan(b))


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_record_check_from_a_chunks_summary_judges_as_the_rows(chart):
    """check_records from a predicated chunk's summary (the sum and each entry's largest
    magnitude, no reading of the rows) raises exactly when the row-by-row test does, with
    the same coordinate: inside the bounds, exactly on a bound (in the curvature-vector
    chart |kappa| = hypot(kappa_x, kappa_y), which the summary bounds only from above, so
    such rows go to the exact test), and past one."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.divergence import check_records

    sc = load_scenario("paper", parametrisation=chart)
    lay = record_layout(sc.n_modules)
    q0, qd0 = lay["q"].start, lay["qd"].start
    rng = np.random.default_rng(3)
    base = np.zeros((30, lay["log"].stop))
    base[:, q0:q0 + 4] = rng.uniform(-0.5, 0.5, (30, 4))
    base[:, qd0:qd0 + 4] = rng.uniform(-0.5, 0.5, (30, 4))
    on_bound, past = base.copy(), base.copy()
    if chart == "curvature_vector":  # |kappa_1| = 3-4-5 times kappa_limit / 5, exactly
        on_bound[11, q0:q0 + 2] = [0.6 * sc.run.kappa_limit, 0.8 * sc.run.kappa_limit]
        past[11, q0:q0 + 2] = [0.6 * sc.run.kappa_limit, 0.81 * sc.run.kappa_limit]
    else:
        on_bound[11, q0] = -sc.run.kappa_limit
        past[11, q0] = -np.nextafter(sc.run.kappa_limit, np.inf)
    for rows in (base, on_bound, past):
        outcomes = []
        for summary in ((None, None), (float(rows.sum()), np.abs(rows).max(axis=0))):
            try:
                check_records(sc, rows, *summary)
                outcomes.append(None)
            except SimulationDiverged as exc:
                outcomes.append((exc.t, exc.coordinate, exc.value))
        assert outcomes[0] == outcomes[1]
        assert (outcomes[0] is None) == (rows is not past)


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_a_runs_stop_magnitudes_are_its_limits_entry_by_entry(chart):
    """stop_magnitudes: each bounded record entry gets the scenario's limit of its value
    (in the curvature-vector chart both entries of a |kappa| pair get kappa_limit, since
    |kappa_x| <= |kappa|); the time, the load and the force are unbounded (inf)."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.divergence import limit_value, stop_magnitudes

    sc = load_scenario("paper", parametrisation=chart)
    lay, run = record_layout(sc.n_modules), sc.run
    stop = stop_magnitudes(sc)
    assert stop.shape == (lay["log"].stop,)
    per_module = ([run.kappa_limit, run.kappa_limit] if chart == "curvature_vector"
                  else [run.kappa_limit, run.phi_limit])
    rates = ([run.kappa_rate_limit] * 2 if chart == "curvature_vector"
             else [run.kappa_rate_limit, run.phi_rate_limit])
    assert stop[lay["q"]].tolist() == per_module * sc.n_modules
    assert stop[lay["qd"]].tolist() == rates * sc.n_modules
    force = limit_value(sc, "force_limit")
    assert (stop[lay["tau_c"]] == force).all()
    for group in ("t", "tau_e", "force"):
        assert np.isinf(stop[lay[group]]).all(), group


def test_the_parts_of_a_run_are_judged_as_its_rows():
    """check_parts from per-part summaries raises where check_records of all the rows
    raises (the first bad row, in a later part), and passes rows inside the bounds."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.divergence import check_parts, check_records

    sc = load_scenario("paper")
    lay = record_layout(sc.n_modules)
    rows = np.zeros((25, lay["log"].stop))
    rows[:, lay["q"].start] = np.linspace(-0.5, 0.5, 25)

    def summaries(rows, part=10):
        return np.array([[rows[k : k + part].sum(), *np.abs(rows[k : k + part]).max(axis=0)]
                         for k in range(0, len(rows), part)])

    check_parts(sc, rows, summaries(rows), 10)
    rows[17, lay["qd"].start + 1] = 2 * sc.run.phi_rate_limit
    rows[21, lay["q"].start] = np.nan
    with pytest.raises(SimulationDiverged) as whole:
        check_records(sc, rows)
    with pytest.raises(SimulationDiverged) as parts:
        check_parts(sc, rows, summaries(rows), 10)
    assert (parts.value.t, parts.value.coordinate) == (whole.value.t, whole.value.coordinate)
    assert parts.value.coordinate == "phi_dot_1"


def test_a_compiled_stop_without_a_divergence_goes_on_from_there():
    """The fused engine's one-call run (simulation/engines/fused.py): the C stops after a part whose
    sum is not finite, which a finite sum of finite records can be (an overflow, no
    divergence); the run then goes on from the state after that part, and its records are
    every tick's. A stand-in handle stops after its first part once."""
    from msrm_sym.control.closed_loop import record_layout
    from msrm_sym.simulation.engines import fused

    sc = load_scenario("paper", duration=2.5)
    size = record_layout(sc.n_modules)["log"].stop

    class Stopping:
        part_ticks = 1000
        record_size = size

        def __init__(self):
            self.ports = {"z": np.zeros(9), "z_next": np.zeros((9, 1000))}
            self.calls = []

        def __getitem__(self, name):
            return self.ports[name]

        def run(self, records, stop):
            start = self.ports["z"][0]  # the tick the call starts at
            self.calls.append((int(start), len(records)))
            ticks = len(records) if len(self.calls) > 1 else 1000
            records[:ticks] = 0.0
            records[:ticks, 0] = start + np.arange(ticks)
            # the state after the last tick, z[0] its tick count, in the last part's column
            self.ports["z_next"][0, (ticks - 1) % 1000] = start + ticks
            summaries = np.zeros((-(-ticks // 1000), 1 + size))
            summaries[0, 0] = np.inf if len(self.calls) == 1 else 0.0
            return ticks, summaries

    h, records = Stopping(), np.full((sc.n_ticks, size), np.nan)
    fused._predicated(h, sc, records)
    assert h.calls == [(0, 2500), (1000, 1500)]
    assert records[:, 0].tolist() == list(range(2500))
    assert h["z"][0] == 2500

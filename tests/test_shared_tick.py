"""The tick that shares M and h between controller and plant when the plant
is the controller's model (simulation/engines/plan.py): selected by itself, bit-identical."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.control.closed_loop import plant_functions, record_layout, shared_tick
from msrm_sym.control.step import log_layout
from msrm_sym.simulation import run_inputs, simulate
from msrm_sym.simulation.engines import fused
from msrm_sym.simulation.engines.plan import geometry_is_shared, plant_is_model
from msrm_sym.simulation.library import shared_library, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure


def _arithmetic(fn: ca.Function) -> int:
    sx = fn.expand() if fn.is_a("MXFunction") else fn
    skip = {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_ASSIGN}
    return sum(sx.instruction_id(k) not in skip for k in range(sx.n_instructions()))


def _assert_records_match(rec_g, rec_s, n_modules: int) -> None:
    """Every column bit for bit but the allocation's diagnostic tau_unrealised, a difference
    of nearly equal forces (demanded minus realised) whose last bits follow the order CSE
    evaluates them in; it feeds nothing back (the state is bit-identical): to 1e-12."""
    lay = record_layout(n_modules)
    diag = slice(lay["log"].start + log_layout(n_modules)["tau_unrealised"].start,
                 lay["log"].start + log_layout(n_modules)["tau_unrealised"].stop)
    exact = np.ones(rec_g.shape[1], bool)
    exact[diag] = False
    assert np.array_equal(rec_g[:, exact], rec_s[:, exact])
    np.testing.assert_allclose(rec_s[:, diag], rec_g[:, diag], rtol=1e-12, atol=1e-17)


def _run(name: str, sc, inputs, x0, st0):
    options = (Structure(), sc.run.rk4_substeps, sc.impedance.form)
    h = (shared_library(*options).handle() if name == "chunk_shared"
         else simulation_library(*options).handle(name))
    return fused.fused_rollout(h, sc, x0, st0, inputs)


@pytest.mark.parametrize("controller", ["absm", "sm", "pd"])
def test_shared_chunk_equals_the_general_chunk_bit_for_bit(controller):
    """Plant = model (pu = 0): 1.5 s (two chunks, pulses included) of the shared chunk
    equal the general chunk fed params_true = params_nominal, every record and the final
    state."""
    sc = load_scenario("paper", controller=controller, pu=0.0, duration=1.5)
    nominal = ms.RobotParams()
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal),
                                        run_inputs.plant_parameters(sc, nominal))
    assert plant_is_model(inputs)
    rec_g, final_g = _run("chunk", sc, inputs, x0, st0)
    rec_s, final_s = _run("chunk_shared", sc, inputs, x0, st0)
    assert np.array_equal(final_g, final_s)
    _assert_records_match(rec_g, rec_s, sc.n_modules)


def test_simulate_selects_the_shared_chunk_only_for_a_plant_equal_to_the_model(monkeypatch):
    """simulate() with pu = 0 runs chunk_shared (and gives the general chunk's result); the
    paper's 10 % uniform error (dynamic parameters only) runs chunk_geometry; a plant of
    another module length runs the general chunk; the general library holds no shared tick
    (its compile cost is unchanged). The shared chunks are built (or found) first: with an
    empty cache a run takes the general chunk while they build in the background, and this
    test failed then."""
    for share in ("model", "geometry"):
        shared_library(Structure(), 1, "configuration", share)
    used = []
    real = fused.fused_rollout

    def spy(h, *args):
        used.append(h.spec.name)
        return real(h, *args)

    monkeypatch.setattr(fused, "fused_rollout", spy)
    nominal_run = simulate("paper", controller="absm", pu=0.0, duration=1.0)
    mismatch_run = simulate("paper", controller="absm", duration=1.0)
    longer = dataclasses.replace(ms.RobotParams(), length=0.16).to_vector()
    simulate("paper", controller="absm", duration=1.0, plant_params=longer)
    # pu = 0: the model; the paper's 10 %: only dynamic parameters; another length: neither
    assert used == ["chunk_shared", "chunk_geometry", "chunk"]
    sc = load_scenario("paper", controller="absm", pu=0.0, duration=1.0)
    nominal = ms.RobotParams()
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal),
                                        run_inputs.plant_parameters(sc, nominal))
    rec, _ = real(simulation_library(Structure(), 1, "configuration").handle("chunk"),
                  sc, x0, st0, inputs)
    assert np.array_equal(nominal_run.q, rec[:, 1:5])
    assert not np.array_equal(mismatch_run.q, nominal_run.q)
    assert "chunk_shared" not in simulation_library(Structure(), 1, "configuration").specs


def test_shared_tick_does_fewer_operations():
    """The controller's M, C, N and the first stage's M, h are evaluated once: the shared
    tick saves at least 80 % of one evaluation of M and h (the bias forces), and at least
    10 % of the general tick's arithmetic operations on the paper robot."""
    from msrm_sym.symbolic.model_functions import model_functions

    tick = plant_functions(Structure(), 1, "configuration")["tick"]
    general, shared = _arithmetic(tick), _arithmetic(shared_tick(tick))
    m = model_functions(Structure())
    mass, bias = m["mass_matrix"].function, m["bias_forces"].function
    nq, n_par = mass.size1_in(0), mass.size1_in(1)
    q, qd, p = ca.SX.sym("q", nq), ca.SX.sym("qd", nq), ca.SX.sym("p", n_par)
    one_point = _arithmetic(ca.Function("mh", [q, qd, p], [mass(q, p), bias(q, qd, p)],
                                        {"cse": True}))
    assert general - shared > 0.8 * one_point, (general, shared, one_point)
    assert shared < 0.9 * general, (general, shared)


def test_inlined_tick_equals_the_tick_of_calls_bit_for_bit(monkeypatch):
    """The general tick is one SX graph with CSE (plant.inlined), not MX calls of the step,
    load torque and plant period: over 200 ticks of the paper scenario (10 % mismatch, a
    pulse included) the CasADi interpreter gives the same next states and records from both,
    bit for bit, and the inlined one does at least 5 % fewer operations (the load torque's
    J_lin is the first RK4 stage's)."""
    from msrm_sym.control import closed_loop as plant

    inlined = plant_functions(Structure(), 1, "configuration")["tick"]
    assert inlined.is_a("SXFunction")
    monkeypatch.setattr(plant, "INLINE_MAX_OPERATIONS", 0)
    calls = plant.plant_functions.__wrapped__(Structure(), 1, "configuration")["tick"]
    assert calls.is_a("MXFunction")
    assert _arithmetic(inlined) < 0.95 * _arithmetic(calls)
    sc = load_scenario("paper", controller="absm", duration=1.0)
    nominal = ms.RobotParams()
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal),
                                        run_inputs.plant_parameters(sc, nominal))
    assert not plant_is_model(inputs)
    forces = inputs["forces"].copy()
    forces[:5] = [0.05, 0.1, 0.0, 0.2, 0.1]  # a pulse inside the 200 ticks: start, end, F
    constants = [forces if name == "forces" else inputs[name] for name in calls.name_in()[1:]]
    z_a = z_b = np.concatenate([[0.0], x0, st0])
    for _ in range(200):
        z_a, rec_a = (np.asarray(v).ravel() for v in calls(z_a, *constants))
        z_b, rec_b = (np.asarray(v).ravel() for v in inlined(z_b, *constants))
        assert np.array_equal(z_a, z_b) and np.array_equal(rec_a, rec_b)


def test_geometry_chunk_equals_the_general_chunk_bit_for_bit():
    """The paper's 10 % error scales only dynamic parameters: 1.5 s (pulses included) of
    chunk_geometry, which takes the plant's lengths and tendon radii from params_nominal,
    equal the general chunk bit for bit (the allocation's diagnostic to 1e-12, as above), and
    it does at least 8 % fewer operations."""
    from msrm_sym.control.closed_loop import geometry_tick

    sc = load_scenario("paper", controller="absm", duration=1.5)
    nominal = ms.RobotParams()
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal),
                                        run_inputs.plant_parameters(sc, nominal))
    assert geometry_is_shared(inputs, 2) and not plant_is_model(inputs)
    options = (Structure(), sc.run.rk4_substeps, sc.impedance.form)
    rec_g, final_g = fused.fused_rollout(simulation_library(*options).handle("chunk"), sc,
                                          x0, st0, inputs)
    rec_s, final_s = fused.fused_rollout(shared_library(*options, "geometry").handle(), sc,
                                          x0, st0, inputs)
    assert np.array_equal(final_g, final_s)
    _assert_records_match(rec_g, rec_s, sc.n_modules)
    tick = plant_functions(Structure(), 1, "configuration")["tick"]
    assert _arithmetic(geometry_tick(tick, 2)) < 0.92 * _arithmetic(tick)


def test_a_run_shorter_than_a_chunk_computes_only_its_ticks(monkeypatch):
    """Reproduces a short run's cost: ``simulate(duration=0.25)`` computed all 1000 ticks of
    its chunk, and a 1.25 s run 2000. A predicated chunk's ``run`` computes only the ticks
    asked for (250, and 1250 as a part of 1000 and one of 250: the parts' states show that
    no tick past the run's end was computed), with the records of a longer run's first rows,
    bit for bit; records or bounds of another shape are refused by name. (It failed with an
    empty cache before it built the shared chunk itself: the runs took the general chunk
    then.)"""
    from msrm_sym.runtime.chunk_handle import PredicatedChunkHandle

    calls = []
    real = PredicatedChunkHandle.run

    def spy(self, records, stop):
        self["z_next"][:] = np.nan  # what the call writes shows; the rest stays NaN
        done, summaries = real(self, records, stop)
        written = np.isfinite(self["z_next"]).all(axis=0)
        calls.append((len(records), done, len(summaries), int(written.sum()),
                      float(self["z_next"][0, -1])))
        return done, summaries

    # built (or found) first, so the runs take it: with an empty cache the first run would
    # take the general chunk while the shared one builds in the background
    h = shared_library(Structure(), 1, "configuration", "geometry").handle()
    monkeypatch.setattr(PredicatedChunkHandle, "run", spy)
    short = simulate("paper", controller="absm", duration=0.25)
    longer = simulate("paper", controller="absm", duration=1.25)
    # (ticks asked for, computed, parts, states written, the tick count z[0] of the last
    # column): the 1.25 s run's last part wrote 250 states over its first part's, whose
    # last is the state after tick 1000
    assert calls[0][:4] == (250, 250, 1, 250) and np.isnan(calls[0][4])
    assert calls[1][:4] == (1250, 1250, 2, 1000) and calls[1][4] == 1000.0
    assert np.array_equal(short.q, longer.q[:250])
    assert np.array_equal(short.tau_c, longer.tau_c[:250])
    records, stop = np.zeros((10, h.record_size)), np.full(h.record_size, np.inf)
    for bad_records, bad_stop in ((records.T, stop), (records[:, :-1], stop),
                                  (records.astype(np.float32), stop), (records, stop[:-1]),
                                  (records, [np.inf] * h.record_size)):
        with pytest.raises(ValueError, match=r"run: (records|stop) must be a C-contiguous "
                                             "float64 array of shape"):
            real(h, bad_records, bad_stop)


def test_a_diverging_run_stops_after_the_part_that_left_the_bounds():
    """``run`` stops after the first part whose records leave the given magnitudes, or whose
    sum is not finite, and says how many ticks it computed: the early stop of a diverging
    run, now that one C call runs all the parts. With a bound on the time column (record
    entry 0, t = 0.001 k at tick k) the run stops after the part in which t passes it; with
    no bounds it computes every tick; a NaN in the state stops it after its first part. The
    records it computed are the unbounded run's."""
    sc = load_scenario("paper", controller="absm", duration=3.0)
    nominal = ms.RobotParams()
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal),
                                            run_inputs.plant_parameters(sc, nominal))
    h = shared_library(Structure(), 1, "configuration", "geometry").handle()
    for port in h.spec.inputs[1:]:
        h.set(port.name, inputs[port.name])
    z0 = np.concatenate([[0.0], x0, st0])
    size = h.record_size

    def run(stop, z=z0):
        h["z"][:] = z
        records = np.full((sc.n_ticks, size), np.nan)
        done, summaries = h.run(records, stop)
        return done, summaries, records

    free = np.full(size, np.inf)
    done, summaries, everything = run(free)
    assert (done, len(summaries)) == (3000, 3)
    # the largest t of each part: the time a tick starts at, 0.001 k for tick k
    np.testing.assert_allclose(summaries[:, 1], [0.999, 1.999, 2.999])
    bounded = free.copy()
    bounded[0] = 1.5  # t passes 1.5 s in the second part
    done, summaries, records = run(bounded)
    assert (done, len(summaries)) == (2000, 2)
    assert np.array_equal(records[:2000], everything[:2000])
    assert np.isnan(records[2000:]).all()
    broken = z0.copy()
    broken[1] = np.nan
    done, summaries, _ = run(free, broken)
    assert (done, len(summaries)) == (1000, 1) and np.isnan(summaries[0, 0])


def test_a_reused_chunk_handle_never_writes_into_an_earlier_runs_records():
    """Reproduces a hazard of reusing a chunk handle (the studies' single runs keep one per
    worker, simulate() one per thread): a run of whole chunks left the handle writing into
    its last chunk of records, so the next run's partial chunk overwrote those rows of the
    earlier result. A rollout now leaves the handle on its own buffer; two simulate() calls
    in a row give the results of each alone."""
    sc_whole = load_scenario("paper", controller="absm", duration=2.0)
    sc_part = load_scenario("paper", controller="sm", duration=1.5)  # other records
    nominal = ms.RobotParams()
    model = ms.load(nominal)
    h = shared_library(Structure(), 1, "configuration", "geometry").handle()
    runs = []
    for sc in (sc_whole, sc_part):
        x0, st0, inputs = run_inputs.run_inputs(sc, nominal, model,
                                            run_inputs.plant_parameters(sc, nominal))
        runs.append(fused.fused_rollout(h, sc, x0, st0, inputs)[0])
        if len(runs) == 1:
            kept = runs[0].copy()
    assert np.array_equal(runs[0], kept)
    first = simulate("paper", duration=2.0)
    kept = first.q.copy()
    second = simulate("paper", controller="sm", duration=1.5)
    assert np.array_equal(first.q, kept)
    assert np.array_equal(second.q, simulate("paper", controller="sm", duration=1.5).q)


def test_simulate_in_threads_gives_each_run_its_own_result():
    """simulate() keeps one chunk handle per thread: runs of different scenarios in four
    threads at once give, bit for bit, what each gives alone (a handle shared between
    threads would mix their buffers)."""
    import concurrent.futures as cf

    kinds = [dict(controller=c, duration=d) for c in ("absm", "sm", "pd") for d in (1.0, 1.5)]
    alone = [simulate("paper", **kw).q for kw in kinds]
    with cf.ThreadPoolExecutor(4) as pool:
        for _ in range(2):
            together = list(pool.map(lambda kw: simulate("paper", **kw).q, kinds * 2))
            for k, q in enumerate(together):
                assert np.array_equal(q, alone[k % len(kinds)]), kinds[k % len(kinds)]

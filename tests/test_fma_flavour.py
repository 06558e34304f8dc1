"""The FMA flavour: opt-in builds of the simulation libraries with fused multiply-add.

``flavour="fma"`` (or ``$MSRM_FLAVOUR=fma``) compiles the simulation libraries with
``build.FMA_CFLAGS`` (fused multiply-add, and divisions by a reciprocal), as cache entries
of their own; the default flavour keeps ``-ffp-contract=off`` and its bits. The FMA runs
are checked against CasADi's interpreter (the independent reference: it evaluates the same
SX tick one operation at a time, without code generation) and against the default
flavour, to the relative tolerance of docs/design.md §8 ("The FMA flavour"), per record
entry relative to that entry's largest magnitude over the run.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from emitter_cases import LIBM_RTOL

import msrm_sym as ms
from msrm_sym.analysis.studies import tasks as tasks_module
from msrm_sym.artifacts import build
from msrm_sym.artifacts.simulation import shared_entry
from msrm_sym.control.closed_loop import plant_functions
from msrm_sym.simulation import run_inputs, simulate, single_run
from msrm_sym.simulation.engines import batched as batched_engine
from msrm_sym.simulation.engines import fused
from msrm_sym.simulation.engines.plan import Chunk, chunk_for
from msrm_sym.simulation.library import shared_library, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure

#: The agreement the FMA flavour is held to (docs/design.md §8, "The FMA flavour"): relative
#: to each record entry's largest magnitude over the run.
RTOL = 1e-9


def _fma_missing() -> str | None:
    try:
        build.check_flavour("fma")
    except build.FlavourUnavailableError as exc:
        return str(exc)
    return None


needs_fma = pytest.mark.skipif(_fma_missing() is not None,
                               reason=f"no FMA flavour here: {_fma_missing()}")


@pytest.fixture
def no_flavour_variable(monkeypatch):
    """Runs without $MSRM_FLAVOUR, whatever the calling shell set."""
    monkeypatch.delenv(build.FLAVOUR_ENV, raising=False)


def _paper_inputs(controller: str, duration: float, plant_params=None):
    """(scenario, x0, st0, inputs) of a shortened paper run."""
    sc = load_scenario("paper", controller=controller, duration=duration)
    nominal = ms.RobotParams()
    p_true = run_inputs.plant_parameters(sc, nominal) if plant_params is None else plant_params
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, ms.load(nominal), p_true)
    return sc, x0, st0, inputs


def _interpreter_records(sc, x0, st0, inputs) -> np.ndarray:
    """The general tick evaluated by CasADi's interpreter, tick by tick: (n_ticks, record)."""
    tick = plant_functions(Structure(), sc.run.rk4_substeps, sc.impedance.form)["tick"]
    z = ca.DM(np.concatenate([[0.0], x0, st0]))
    constants = [ca.DM(inputs[name]) for name in tick.name_in()[1:]]
    records = []
    for _ in range(sc.n_ticks):
        z, record = tick(z, *constants)
        records.append(np.asarray(record).ravel())
    return np.array(records)


def _worst_relative(records: np.ndarray, reference: np.ndarray) -> float:
    """The largest deviation of any record entry over the run, relative to that entry's
    largest magnitude in ``reference`` (absolute for an entry that is 0 throughout)."""
    scale = np.max(np.abs(reference), axis=0)
    error = np.max(np.abs(records - reference), axis=0)
    return float(np.max(error / np.where(scale > 0, scale, 1.0)))


@needs_fma
@pytest.mark.parametrize("controller", ["absm", "sm", "pd"])
def test_fma_paper_run_agrees_with_the_interpreter_and_the_default(controller):
    """1.5 s of the paper scenario (the geometry chunk, as simulate() takes it: the run goes
    through the kappa = 0 set point, where the arc series are selected) built with FMA: every
    record entry within RTOL of CasADi's interpreter and of the default flavour, which
    agrees with the interpreter to LIBM_RTOL (its own sin and cos, docs/design.md §8); and
    the FMA build is another build (its records are not the default's bits)."""
    sc, x0, st0, inputs = _paper_inputs(controller, 1.5)
    options = (Structure(), sc.run.rk4_substeps, sc.impedance.form, "geometry")
    runs = {flavour: fused.fused_rollout(shared_library(*options, flavour).handle(), sc, x0,
                                         st0, inputs)
            for flavour in build.FLAVOURS}
    reference = _interpreter_records(sc, x0, st0, inputs)
    assert _worst_relative(runs["default"][0], reference) < LIBM_RTOL
    fma_records, fma_final = runs["fma"]
    assert not np.array_equal(fma_records, runs["default"][0])
    assert _worst_relative(fma_records, reference) < RTOL
    assert _worst_relative(fma_records, runs["default"][0]) < RTOL
    np.testing.assert_allclose(fma_final, runs["default"][1], rtol=0,
                               atol=RTOL * np.max(np.abs(runs["default"][1])))


@needs_fma
def test_fma_general_chunk_agrees_with_the_interpreter():
    """A plant of another geometry (modules 5 % longer) takes the general chunk, CasADi's C:
    1 s of it built with FMA stays within RTOL of the interpreter."""
    longer = ms.RobotParams(length=1.05 * ms.RobotParams().length).to_vector()
    sc, x0, st0, inputs = _paper_inputs("absm", 1.0, plant_params=longer)
    lib = simulation_library(Structure(), sc.run.rk4_substeps, sc.impedance.form, "torque", "fma")
    assert chunk_for(lib, inputs) is Chunk.GENERAL
    records, _ = fused.fused_rollout(lib.handle("chunk"), sc, x0, st0, inputs)
    reference = _interpreter_records(sc, x0, st0, inputs)
    assert not np.array_equal(records, reference)
    assert _worst_relative(records, reference) < RTOL


@needs_fma
def test_simulate_takes_the_flavour_by_keyword_or_environment(no_flavour_variable,
                                                              monkeypatch):
    """simulate(flavour="fma") and $MSRM_FLAVOUR=fma run the same FMA libraries (the same
    bits); without either, simulate() runs the default flavour's library object."""
    fma = simulate("paper", duration=0.5, flavour="fma")
    default = simulate("paper", duration=0.5)
    assert not np.array_equal(fma.q, default.q)
    np.testing.assert_allclose(fma.q, default.q, rtol=0, atol=RTOL * np.max(np.abs(default.q)))
    options = (Structure(), 1, "configuration")
    assert simulation_library(*options) is simulation_library(*options, "torque", "default")
    assert simulation_library(*options).flavour == "default"
    monkeypatch.setenv(build.FLAVOUR_ENV, "fma")
    assert simulation_library(*options).flavour == "fma"
    from_env = simulate("paper", duration=0.5)
    assert np.array_equal(from_env.q, fma.q) and np.array_equal(from_env.qd, fma.qd)
    assert np.array_equal(simulate("paper", duration=0.5, flavour="default").q, default.q)


@needs_fma
def test_flavours_are_separate_cache_entries_and_the_default_keeps_its_flags():
    """The FMA library is a cache entry of its own (its flags are in the key); the default
    flavour's flags are the ones every build had (-ffp-contract=off, no -mfma), so its key
    and library, and with them its bits, are unchanged."""
    entry = shared_entry(Structure(), 1, "configuration", "geometry")
    default_flags = build.flavour_cflags(build.host_cflags(), "default")
    fma_flags = build.flavour_cflags(build.host_cflags(), "fma")
    assert default_flags == build.host_cflags()
    assert "-ffp-contract=off" in default_flags and "-mfma" not in default_flags
    assert not set(build.FMA_DIVISION_CFLAGS) & set(default_flags)  # no reciprocals either
    assert "-ffp-contract=fast" in fma_flags and "-ffp-contract=off" not in fma_flags
    assert set(build.FMA_DIVISION_CFLAGS) <= set(fma_flags)
    assert build.library_key(entry, default_flags) != build.library_key(entry, fma_flags)
    default_lib, fma_lib = build.build_library(entry), build.build_library(entry, flavour="fma")
    assert default_lib != fma_lib
    assert default_lib.parent.name == f"lib-{build.library_key(entry, build.host_cflags())}"
    assert fma_lib.parent.name == f"lib-{build.library_key(entry, fma_flags)}"


def test_unknown_flavours_are_refused_by_name(no_flavour_variable, monkeypatch):
    """A flavour that is not one of FLAVOURS is a ValueError naming the argument, or the
    environment variable it came from, before anything is built."""
    with pytest.raises(ValueError, match=r"flavour must be one of \['default', 'fma'\], got "
                                         r"'fast'"):
        simulate("paper", duration=0.01, flavour="fast")
    monkeypatch.setenv(build.FLAVOUR_ENV, "FMA")
    with pytest.raises(ValueError, match=r"\$MSRM_FLAVOUR must be one of .* got 'FMA'"):
        simulation_library(Structure(), 1, "configuration")
    with pytest.raises(ValueError, match="flavour must be one of"):
        build.build_library(flavour=None)


def test_fma_is_refused_where_the_cpu_has_none(no_flavour_variable, monkeypatch):
    """On an x86-64 CPU whose /proc/cpuinfo lists no 'fma', flavour="fma" raises
    FlavourUnavailableError saying so, before anything is built; ARMv8 has FMA in its base
    set (no -mfma), other machines are refused."""
    def refuse(*args, **kwargs):
        raise AssertionError("simulate() started building before refusing the flavour")

    monkeypatch.setattr(single_run, "load", refuse)
    monkeypatch.setattr(single_run, "simulation_library", refuse)
    monkeypatch.setattr(build.platform, "machine", lambda: "x86_64")
    monkeypatch.setattr(build, "_cpu_flags", lambda: frozenset({"sse2", "avx", "avx2"}))
    build._fma_flags.cache_clear()
    try:
        with pytest.raises(build.FlavourUnavailableError, match="no fused multiply-add"):
            simulate("paper", duration=0.01, flavour="fma")
        assert build.check_flavour("default") == "default"
        monkeypatch.setattr(build.platform, "machine", lambda: "aarch64")
        build._fma_flags.cache_clear()
        arm_flags = build.flavour_cflags(build.HOST_CFLAGS, "fma")
        assert "-mfma" not in arm_flags and "-ffp-contract=off" not in arm_flags
        assert {"-ffp-contract=fast", *build.FMA_DIVISION_CFLAGS} <= set(arm_flags)
        monkeypatch.setattr(build.platform, "machine", lambda: "riscv64")
        build._fma_flags.cache_clear()
        with pytest.raises(build.FlavourUnavailableError, match="'riscv64'"):
            build.check_flavour("fma")
    finally:
        build._fma_flags.cache_clear()


@needs_fma
def test_fma_is_refused_for_the_python_engine_and_the_committed_c(no_flavour_variable):
    """The Python loop calls the model library's controller step, which is never built with
    FMA: engine="python" with flavour="fma" is a ValueError, as is an FMA build of the
    committed generated C."""
    with pytest.raises(ValueError, match="needs engine='fused'"):
        simulate("paper", duration=0.01, engine="python", flavour="fma")
    with pytest.raises(ValueError, match="committed C"):
        build.build_library(flavour="fma")


def _flavour_spy(monkeypatch) -> list:
    """The flavours of the batched rollouts the process builds from now on, in order."""
    seen = []
    real = batched_engine.batched_rollout

    def spy(*args, **kwargs):
        rollout = real(*args, **kwargs)
        seen.append(rollout.flavour)
        return rollout

    monkeypatch.setattr(batched_engine, "batched_rollout", spy)
    return seen


#: A short paper study of four plants in one lane group (the FMA batched lanes are built
#: once per suite, by the first of these tests).
_STUDY = dict(pu=0.25, duration=0.3)
_TASKS = [tasks_module.Task(0, i, "absm", 3) for i in range(4)]


@needs_fma
def test_a_study_takes_the_flavour_of_the_environment_set_after_a_default_study(
        no_flavour_variable, monkeypatch):
    """Reproduces a stale flavour: a study's thread kept its compiled simulation per
    structure only, so after a default study in the process, one made under
    $MSRM_FLAVOUR=fma ran the default libraries. Now its lane groups take the FMA batched
    rollout and its metrics agree with the default study's within RTOL."""
    seen = _flavour_spy(monkeypatch)
    spec = tasks_module.StudySpec(load_scenario("paper", **_STUDY), lanes=4)
    assert spec.flavour == "default"
    default = dict(tasks_module.run_batch(spec, _TASKS)["rows"])
    assert seen and set(seen) == {"default"}
    seen.clear()
    monkeypatch.setenv(build.FLAVOUR_ENV, "fma")
    spec = tasks_module.StudySpec(load_scenario("paper", **_STUDY), lanes=4)
    fma = dict(tasks_module.run_batch(spec, _TASKS)["rows"])
    assert seen and set(seen) == {"fma"}
    assert fma.keys() == default.keys()
    for key, row in default.items():
        for name in ("IAE", "ITAE", "ISE", "RMSE"):
            assert fma[key][name] == pytest.approx(row[name], rel=RTOL, abs=0)
    assert any(fma[key]["IAE"] != row["IAE"] for key, row in default.items())


@needs_fma
def test_a_worker_runs_the_flavour_of_the_client_not_of_its_own_environment(
        no_flavour_variable, monkeypatch):
    """Reproduces a study whose workers chose the flavour: each worker read its own
    $MSRM_FLAVOUR when it built its libraries, so a Dask worker started without it ran the
    default flavour for a client that had set MSRM_FLAVOUR=fma (the study's rows then came
    from another build than asked for). Now the StudySpec resolves the flavour where it is
    made and carries it, pickled, to the worker: here the spec is made under
    $MSRM_FLAVOUR=fma and run, after a pickle round trip, where the variable is unset."""
    import pickle

    seen = _flavour_spy(monkeypatch)
    monkeypatch.setenv(build.FLAVOUR_ENV, "fma")
    client_spec = tasks_module.StudySpec(load_scenario("paper", **_STUDY), lanes=4)
    shipped = pickle.dumps(client_spec)
    monkeypatch.delenv(build.FLAVOUR_ENV)  # the worker's environment
    worker_spec = pickle.loads(shipped)
    assert worker_spec.flavour == "fma"
    rows = dict(tasks_module.run_batch(worker_spec, _TASKS)["rows"])
    assert seen and set(seen) == {"fma"}
    explicit = tasks_module.StudySpec(load_scenario("paper", **_STUDY), lanes=4,
                                      flavour="fma")
    assert dict(tasks_module.run_batch(explicit, _TASKS)["rows"]) == rows


@needs_fma
def test_montecarlo_takes_a_flavour_and_records_it(no_flavour_variable, monkeypatch):
    """montecarlo(flavour="fma") runs the FMA lanes (the rows of the same plants through
    run_batch with an FMA spec, bit for bit) and says so in its summary."""
    seen = _flavour_spy(monkeypatch)
    summary = ms.montecarlo(runs=4, controllers=("absm",), seed=3, workers=1, lanes=4,
                            progress=False, flavour="fma", **_STUDY)
    assert summary["flavour"] == "fma"
    assert seen and set(seen) == {"fma"}
    spec = tasks_module.StudySpec(load_scenario("paper", **_STUDY), lanes=4, flavour="fma")
    rows = dict(tasks_module.run_batch(spec, _TASKS)["rows"])
    table = summary.table
    iae = table["IAE"] if not isinstance(table, list) else [r["IAE"] for r in table]
    assert [float(v) for v in iae] == [rows[(0, i, "absm")]["IAE"] for i in range(4)]


def test_a_study_fingerprint_names_its_flavour(no_flavour_variable):
    """Reproduces a resume across flavours: the fingerprint that a progress file must match
    left the flavour out, so a study interrupted under MSRM_FLAVOUR=fma resumed in the default
    flavour and mixed rows of two builds. Now the flavour is part of the description, and
    an FMA spec's fingerprint differs from the default one's."""
    from msrm_sym.analysis.studies.store import describe

    scenario = load_scenario("paper", duration=0.05)
    default = describe("montecarlo", tasks_module.StudySpec(scenario), {"seed": 0})
    assert default["flavour"] == "default"
    if _fma_missing() is None:
        fma = describe("montecarlo", tasks_module.StudySpec(scenario, flavour="fma"),
                       {"seed": 0})
        assert fma["flavour"] == "fma"
        assert fma["fingerprint"] != default["fingerprint"]
    with pytest.raises(ValueError, match=r"flavour must be one of"):
        tasks_module.StudySpec(scenario, flavour="FMA")


def test_the_command_line_passes_the_flavour_to_simulate_and_the_studies():
    """--flavour on simulate, montecarlo and sweep; an unknown flavour is a usage error."""
    from msrm_sym.cli import build_parser
    from msrm_sym.cli.arguments import study_kwargs

    parser = build_parser()
    for command in ("montecarlo", "sweep"):
        extra = ["--grid", "K_I=[1,2]"] if command == "sweep" else []
        args = parser.parse_args([command, *extra, "--flavour", "fma"])
        assert study_kwargs(args)["flavour"] == "fma"
        assert study_kwargs(parser.parse_args([command, *extra]))["flavour"] is None
    assert parser.parse_args(["simulate", "--flavour", "fma"]).flavour == "fma"
    with pytest.raises(SystemExit):
        parser.parse_args(["simulate", "--flavour", "fast"])

"""The first use of another structure derives and compiles what it calls.

A structure other than the committed one is built one function at a time (runtime/ondemand.py),
the model's specs are derived on first access (symbolic/spec.py LazySpecs), and the
simulation library's largest functions are compiled as files of their own
(codegen/backends/split.py).
None of this may change a number: the on-demand functions are compared bit for bit with the
full generated directory of the same structure, and the split simulation library with the
unsplit one.
"""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.artifacts import build, functions
from msrm_sym.codegen.backends import split as csplit
from msrm_sym.runtime import compiled, loader
from msrm_sym.runtime.ondemand import OnDemandModel
from msrm_sym.simulation import library
from msrm_sym.symbolic.model_functions import Structure, model_functions


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))
    ms.load.cache_clear()
    library.simulation_library.cache_clear()
    yield tmp_path
    ms.load.cache_clear()
    library.simulation_library.cache_clear()


def _inputs(spec, rng):
    return [rng.uniform(0.05, 0.4, p.shape) for p in spec.inputs[:-1]]


def _outputs(value) -> tuple:
    return value if isinstance(value, tuple) else (value,)


def test_load_builds_nothing_and_a_call_builds_one_function(private_cache):
    model = ms.load(n_modules=3)
    assert isinstance(model, OnDemandModel)
    assert not list(private_cache.glob("fn-*")) and len(list(private_cache.glob("index-*"))) == 1
    assert "linearized_dynamics" in model.specs and len(model.specs) >= 22
    q = np.linspace(-0.3, 0.4, 6)
    mass = model.mass_matrix(q)
    assert [p.name for p in private_cache.glob("fn-*")] and len(model.libraries) == 1
    np.testing.assert_allclose(mass, ms.SymbolicModel(ms.RobotParams(n_modules=3)).mass_matrix(q),
                               rtol=1e-14)
    with pytest.raises(KeyError, match="available"):
        model.spec("no_such_function")


def test_on_demand_functions_equal_the_full_generated_directory_bit_for_bit(private_cache):
    """Functions of a 1-module model, one library per function, against the three role files
    generated and compiled together (the path every other structure took before): one of
    each role, those with conditionals and trigonometry (tip_jacobian_dot_qd differed in the
    last bit before the on-demand C went through the same text passes) and the largest."""
    structure = Structure(n_modules=1)
    params = ms.RobotParams(n_modules=1)
    full_dir = loader.generated_dir_for(structure)
    full = compiled.CompiledModel(params, build.build_library(full_dir),
                                  loader.load_manifest(full_dir))
    lazy = OnDemandModel(params, structure)
    assert sorted(lazy.specs) == sorted(full.specs)
    rng = np.random.default_rng(7)
    for name in ("tip_jacobian_dot_qd", "configuration_from_cables", "backbone",
                 "forward_dynamics", "linearized_dynamics", "step", "initial_state"):
        spec = full.spec(name)
        handles = full.handle(name), lazy.handle(name)
        for k, port in enumerate(spec.inputs):  # every input, params and gains too
            value = rng.uniform(0.05, 0.4, port.size)
            for h in handles:
                h.inputs[k].reshape(-1)[:] = value
        for h in handles:
            h()
        for a, b in zip(handles[0].outputs, handles[1].outputs):
            np.testing.assert_array_equal(a, b, err_msg=name)
        if spec.inputs[-1].name == "params":  # the batch functions too
            stack = [np.stack([a, a * 0.5]) for a in _inputs(spec, rng)]
            for a, b in zip(_outputs(full.call(name, *stack)), _outputs(lazy.call(name, *stack))):
                np.testing.assert_array_equal(a, b, err_msg=name)


def test_a_simulation_derives_only_what_it_uses():
    """The plant and the controllers use the mass matrix, bias forces, energies and forward
    dynamics; the linearisation and the Coriolis matrix (two thirds of the derivation for 4
    modules) are not created."""
    from msrm_sym.control.closed_loop import plant_functions

    structure = Structure(n_modules=3, mass_location="arc_com")  # a structure no test built
    plant_functions(structure, 1, "configuration")
    specs = model_functions(structure)
    assert specs.is_built("forward_dynamics") and specs.is_built("mass_matrix")
    assert not specs.is_built("linearized_dynamics") and not specs.is_built("coriolis_matrix")
    assert specs["coriolis_matrix"].function.size_out(0) == (6, 6)  # built on access


def test_split_simulation_library_runs_bit_identical(private_cache, monkeypatch):
    """The 1-module simulation library with its functions in separate files (split at 100
    lines) and in one file: the same records to the last bit."""
    sc = dict(params=ms.RobotParams(n_modules=1), initial_q=(0.02, -0.01),
              initial_qd=(0.0, 0.0), set_point=(0.0, 0.0), duration=0.3)
    original = csplit.split_large_functions
    written = []

    def split(path, min_lines=1500):
        written.extend(original(path, 100))
        return written

    monkeypatch.setattr(csplit, "split_large_functions", split)
    split_run = ms.simulate("paper", **sc)
    assert written, "nothing was split"
    monkeypatch.setattr(csplit, "split_large_functions", lambda path, min_lines=1500: [])
    monkeypatch.setenv("MSRM_SYM_CACHE", str(private_cache / "unsplit"))
    library.simulation_library.cache_clear()
    whole_run = ms.simulate("paper", **sc)
    np.testing.assert_array_equal(split_run.q, whole_run.q)
    np.testing.assert_array_equal(split_run.tau_c, whole_run.tau_c)
    np.testing.assert_array_equal(split_run.final_state, whole_run.final_state)


def test_split_leaves_an_unexpected_file_alone(tmp_path):
    path = tmp_path / "x.c"
    path.write_text("int f(void) { return 0; }\n")
    assert csplit.split_large_functions(path, 0) == []
    assert path.read_text() == "int f(void) { return 0; }\n"


def test_prefetch_compiles_in_the_background_and_the_first_call_waits(private_cache):
    """simulate() starts initial_state's compiler before it builds the simulation library;
    the call then uses that library (one entry, one library) and gives the interpreter's
    value."""
    model = ms.load(n_modules=1)
    model.prefetch("initial_state")
    assert "initial_state" in model._compiling
    x = np.array([0.1, -0.2])
    state = model.handle("initial_state")
    for k, value in enumerate((x, -x, x, model.param_vector)):
        state.inputs[k].reshape(-1)[:] = value
    state()
    assert list(model.libraries) == ["initial_state"] and not model._compiling
    assert len(list(private_cache.glob("fn-*"))) == 1
    mass = ms.SymbolicModel(ms.RobotParams(n_modules=1)).mass_matrix(x)
    np.testing.assert_allclose(state.outputs[0][2:4], mass @ -x, rtol=1e-14)  # p0 = M qd
    with pytest.raises(KeyError, match="no_such"):
        model.prefetch("no_such")


def _initial_momentum_in_child(mass: float) -> list:
    model = ms.load(ms.RobotParams(n_modules=1, mass=mass))  # a new model in this process
    model.prefetch("initial_state")
    h = model.handle("initial_state")
    h.inputs[0].reshape(-1)[:] = [0.1, -0.2]
    h.inputs[1].reshape(-1)[:] = [0.3, 0.1]
    h()
    return h.outputs[0][2:4].tolist()


def test_prefetch_after_fork_compiles_in_the_child(private_cache):
    """A Monte Carlo worker forked from a process that prefetched: its own prefetch must not
    wait on a compile thread that only the parent has (a thread pool created by the parent
    would hang it)."""
    import multiprocessing

    parent = ms.load(n_modules=1)
    parent.prefetch("initial_state")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        momentum = pool.apply_async(_initial_momentum_in_child, (0.3,)).get(timeout=120)
    sym = ms.SymbolicModel(ms.RobotParams(n_modules=1, mass=0.3))
    np.testing.assert_allclose(momentum, sym.mass_matrix([0.1, -0.2]) @ [0.3, 0.1],
                               rtol=1e-14)


def test_a_large_function_compiles_at_o0_with_the_same_bits(private_cache, monkeypatch):
    """A function above LARGE_FUNCTION_INSTRUCTIONS (here: any, the limit set to 0)
    compiles at -O0 (the compiler's time on one large block; docs/design.md §8) and gives
    the bits of its -O2 build (-ffp-contract=off: no level changes an operation)."""
    structure = Structure(n_modules=1)
    directory = functions.function_entry(structure, "forward_dynamics")
    optimised = functions.build_function(directory)
    monkeypatch.setattr(functions, "LARGE_FUNCTION_INSTRUCTIONS", 0)
    assert functions.function_optimisation(1) == "-O0"
    plain = functions.build_function(directory)
    assert plain != optimised  # another library, keyed on its flags
    assert build.find_library(directory, optimisation="-O0") == plain
    ms.load.cache_clear()
    model = ms.load(n_modules=1)
    assert model.spec("forward_dynamics") and model.libraries["forward_dynamics"] == plain
    monkeypatch.setattr(functions, "LARGE_FUNCTION_INSTRUCTIONS", 10**9)
    ms.load.cache_clear()
    reference = ms.load(n_modules=1)
    reference.spec("forward_dynamics")
    assert reference.libraries["forward_dynamics"] == optimised
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, qd, tau = rng.uniform(-3, 3, 2), rng.normal(size=2), rng.normal(0, 0.05, 2)
        assert np.array_equal(model.forward_dynamics(q, qd, tau),
                              reference.forward_dynamics(q, qd, tau))

"""The compiled runtime: agrees with the interpreter, checks its input, is thread-safe."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from conftest import random_states

import msrm_sym as ms


@pytest.fixture(scope="module")
def compiled():
    return ms.load()


def _args_for(spec, q, qd, tau, cables):
    values = {"q": q, "qd": qd, "tau": tau, "cables": cables, "s": 0.7}
    return [values[p.name] for p in spec.inputs[:-1]]


def test_compiled_matches_interpreted_to_1e_14(compiled, model2):
    qs, qds, taus = random_states(4, 30, seed=1)
    qs[:4] = 0.0
    qs[4:8, 0::2] = 0.0
    for q, qd, tau in zip(qs, qds, taus):
        cables = model2.cable_lengths(q)
        for name, spec in model2.specs.items():
            if name.startswith("actuator") and np.any(q[0::2] == 0):
                continue  # J_AC is singular at zero curvature by construction
            args = _args_for(spec, q, qd, tau, cables)
            outs_a, outs_b = compiled.call(name, *args), model2.call(name, *args)
            if not isinstance(outs_b, tuple):  # several outputs come as a tuple
                outs_a, outs_b = (outs_a,), (outs_b,)
            for a, b in zip(map(np.asarray, outs_a), map(np.asarray, outs_b)):
                scale = max(np.abs(b).max(), 1e-300)
                assert np.abs(a - b).max() <= 1e-14 * scale, name


def test_batch_matches_single_calls(compiled):
    qs, qds, taus = random_states(4, 150, seed=2)
    batch = compiled.forward_dynamics(qs, qds, taus)
    assert batch.shape == (150, 4)
    single = np.array([compiled.forward_dynamics(q, qd, t) for q, qd, t in zip(qs, qds, taus)])
    np.testing.assert_array_equal(batch, single)
    masses = compiled.mass_matrix(qs)
    assert masses.shape == (150, 4, 4)
    np.testing.assert_array_equal(masses[77], compiled.mass_matrix(qs[77]))
    energies = compiled.kinetic_energy(qs, qds)
    assert energies.shape == (150,)
    cables = compiled.cable_lengths(qs)
    np.testing.assert_array_equal(compiled.configuration_from_cables(cables)[3],
                                  compiled.configuration_from_cables(cables[3]))


def test_batch_with_a_per_item_parameter_stack(compiled):
    qs, _, _ = random_states(4, 10, seed=3)
    params = np.tile(compiled.param_vector, (10, 1))
    params[:, 2] *= np.linspace(0.5, 1.5, 10)
    out = compiled.potential_forces(qs, params=params)
    for k in range(10):
        np.testing.assert_array_equal(out[k], compiled.potential_forces(qs[k], params=params[k]))


@pytest.mark.parametrize("model_kind", ["symbolic", "compiled"])
def test_bad_input_raises_value_error_naming_the_argument(model_kind, compiled, model2):
    model = compiled if model_kind == "compiled" else model2
    with pytest.raises(ValueError, match=r"q must have shape \(4,\)"):
        model.mass_matrix(np.zeros(3))
    with pytest.raises(ValueError, match=r"qd must have shape \(4,\)"):
        model.coriolis_matrix(np.zeros(4), np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"cables must have shape \(2, 3\)"):
        model.configuration_from_cables(np.zeros(6))
    with pytest.raises(ValueError, match="q must be a real array"):
        model.mass_matrix("straight")
    with pytest.raises(ValueError, match="q has a non-finite value at index"):
        model.mass_matrix([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="tau has a non-finite value"):
        model.forward_dynamics(np.zeros(4), np.zeros(4), [np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match="params must have shape"):
        model.mass_matrix(np.zeros(4), params=np.zeros(5))
    with pytest.raises(ValueError, match="stacked arguments differ"):
        model.coriolis_matrix(np.zeros((3, 4)), np.zeros((5, 4)))
    with pytest.raises(ValueError, match="must be real"):
        model.mass_matrix(np.zeros(4, dtype=complex))


def test_integer_and_non_contiguous_input_is_converted(compiled):
    expected = compiled.mass_matrix(np.array([1.0, 0.0, 2.0, 1.0]))
    np.testing.assert_array_equal(compiled.mass_matrix(np.array([1, 0, 2, 1])), expected)
    wide = np.zeros((4, 3))
    wide[:, 1] = [1.0, 0.0, 2.0, 1.0]
    np.testing.assert_array_equal(compiled.mass_matrix(wide[:, 1]), expected)
    stack = np.zeros((8, 4))
    stack[::2] = [1.0, 0.0, 2.0, 1.0]
    np.testing.assert_array_equal(compiled.mass_matrix(stack[::2])[1], expected)


def test_nan_passes_through_without_crash_when_unchecked(compiled):
    out = compiled.forward_dynamics([np.nan, 0, 0, 0], np.zeros(4), np.zeros(4), check=False)
    assert out.shape == (4,) and np.isnan(out).any()
    out = compiled.mass_matrix(np.full((70, 4), np.inf), check=False)
    assert out.shape == (70, 4, 4)
    # shape checks stay on: no buffer can be over-read
    with pytest.raises(ValueError):
        compiled.mass_matrix(np.zeros(100), check=False)


def test_eight_threads_get_the_same_results_as_one(compiled):
    qs, qds, taus = random_states(4, 400, seed=9)
    expected = [compiled.forward_dynamics(q, qd, t) for q, qd, t in zip(qs, qds, taus)]
    results: dict[int, list] = {}
    barrier = threading.Barrier(8)

    def worker(k):
        barrier.wait()
        results[k] = [compiled.forward_dynamics(q, qd, t) for q, qd, t in zip(qs, qds, taus)]

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(8):
        np.testing.assert_array_equal(np.array(results[k]), np.array(expected))


def test_handle_is_the_low_overhead_path(compiled, model2):
    h = compiled.handle("mass_matrix")
    q = np.array([0.3, 0.1, -0.2, 2.0])
    h.inputs[0][:] = q
    h.inputs[1][:] = compiled.param_vector
    h()
    np.testing.assert_array_equal(h.outputs[0], model2.mass_matrix(q))


def test_other_module_counts_are_generated_on_first_use():
    model = ms.load(n_modules=3)
    sym = ms.SymbolicModel(ms.RobotParams(n_modules=3))
    q = np.linspace(-1, 1, 6)
    np.testing.assert_allclose(model.mass_matrix(q), sym.mass_matrix(q), rtol=1e-14)
    assert model.tip_pose(np.zeros(6))[2, 3] == pytest.approx(0.45)
    with pytest.raises(ValueError, match="contradicts"):
        ms.load(ms.RobotParams(n_modules=2), n_modules=3)


def test_missing_compiler_is_reported(monkeypatch):
    from msrm_sym.artifacts import build

    monkeypatch.delenv("CC", raising=False)  # a CC that is not found is its own error
    monkeypatch.setattr(build.shutil, "which", lambda name: None)
    with pytest.raises(build.CompilerNotFoundError, match="apt-get install gcc"):
        build.find_compiler()

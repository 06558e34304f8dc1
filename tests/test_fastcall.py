"""The fast single-state numpy methods of CompiledModel (runtime/fastcall.py,
the C extension of runtime/fastext.py where it builds, the ctypes path where not) give what
the handle and the general ``call`` path give, for every argument form, in every thread."""

from __future__ import annotations

import inspect
import sys
import threading

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.facade import ModelBase
from msrm_sym.runtime import fastext
from msrm_sym.runtime.compiled import CompiledModel

Q = np.array([0.02, -0.01, 0.01, -0.03])
QD = np.array([0.3, -0.2, 0.5, 0.1])
TAU = np.array([0.1, -0.05, 0.2, 0.02])


@pytest.fixture(scope="module")
def model():
    return ms.load()


def test_fast_methods_equal_the_general_path_and_the_interpreter(model):
    """Bit-identical to ModelBase's method (the general call path) and within 1e-12 of the
    CasADi interpreter (SymbolicModel), for one-, two- and three-argument functions."""
    sm = ms.SymbolicModel(ms.RobotParams())
    for name, args in (("mass_matrix", (Q,)), ("bias_forces", (Q, QD)),
                       ("forward_dynamics", (Q, QD, TAU)), ("kinetic_energy", (Q, QD))):
        fast = getattr(model, name)
        assert fast.__qualname__ == f"CompiledModel.{name}"  # a fast method is in use
        assert fast is not getattr(ModelBase, name)
        general = getattr(ModelBase, name)(model, *args)
        for check in (True, False):
            got = fast(*args, check=check)
            assert np.array_equal(got, general)
        np.testing.assert_allclose(fast(*args), getattr(sm, name)(*args), rtol=1e-12,
                                   atol=1e-15)


def test_results_are_fresh_arrays(model):
    """Each call returns its own array: changing one result or calling again changes no
    earlier result (the buffers are not handed out)."""
    a = model.mass_matrix(Q)
    b = model.mass_matrix(Q + 0.01)
    assert not np.shares_memory(a, b)
    kept = a.copy()
    b[:] = 0.0
    assert np.array_equal(model.mass_matrix(Q), kept)


def test_other_argument_forms_take_the_general_path(model):
    """Lists, int arrays, stacks, keyword arguments and params= give the general path's
    results; wrong shapes and non-finite values its errors, naming the argument."""
    ref = ModelBase.forward_dynamics(model, Q, QD, TAU)
    assert np.array_equal(model.forward_dynamics(list(Q), QD, TAU), ref)
    assert np.array_equal(model.forward_dynamics(q=Q, qd=QD, tau=TAU), ref)
    stack = model.forward_dynamics(np.stack([Q, Q]), QD, TAU)
    assert stack.shape == (2, 4) and np.array_equal(stack[1], ref)
    assert np.array_equal(model.mass_matrix(np.zeros(4, dtype=int)),
                          ModelBase.mass_matrix(model, np.zeros(4)))
    p = model.param_vector * 1.5  # every length, mass and inertia
    assert np.array_equal(model.mass_matrix(Q, params=p),
                          ModelBase.mass_matrix(model, Q, params=p))
    assert not np.array_equal(model.mass_matrix(Q, params=p), model.mass_matrix(Q))
    with pytest.raises(ValueError, match="qd must have shape"):
        model.forward_dynamics(Q, QD[:3], TAU)
    with pytest.raises(ValueError, match=r"tau has a non-finite value at index \(2,\)"):
        model.forward_dynamics(Q, QD, np.array([0.0, 0.0, np.nan, 0.0]))
    out = model.forward_dynamics(Q, QD, np.array([0.0, 0.0, np.nan, 0.0]), check=False)
    assert np.isnan(out).any()
    assert np.array_equal(model.forward_dynamics(Q, QD, TAU), ref)  # nothing left behind


def test_a_second_thread_gets_the_same_results(model):
    """The fast method belongs to the thread that first used it; another thread's calls go
    through its own private buffers, concurrently, with the same results."""
    ref = model.forward_dynamics(Q, QD, TAU)
    results, barrier = [], threading.Barrier(3)

    def worker():
        barrier.wait()
        results.append(all(np.array_equal(model.forward_dynamics(Q, QD, TAU), ref)
                           for _ in range(200)))

    threads = [threading.Thread(target=worker) for _ in range(2)]
    for t in threads:
        t.start()
    barrier.wait()
    mine = all(np.array_equal(model.forward_dynamics(Q, QD, TAU), ref) for _ in range(200))
    for t in threads:
        t.join()
    assert mine and results == [True, True]


# ---------------------------------------------------------------- the C extension
def _extension_or_skip():
    if fastext.extension() is None:
        pytest.skip(f"fast-method extension not built here: {fastext.unavailable_reason()}")


def _plain_functions(model):
    """Every function with a fast method: name -> its spec."""
    return {name: spec for name, spec in model.specs.items()
            if type(getattr(model, name, None)).__name__ == "FastCall"}


def _handle_outputs(model, name, args):
    h = model.handle(name)
    for view, value in zip(h.inputs, args):
        view[...] = value
    h()
    outs = [float(v[0]) if not p.shape else v.copy()
            for v, p in zip(h.outputs, h.spec.outputs)]
    return outs[0] if len(outs) == 1 else tuple(outs)


def _same(a, b) -> bool:
    a, b = (a, b) if isinstance(a, tuple) else ((a,), (b,))
    return len(a) == len(b) and all(
        type(x) is type(y) and np.array_equal(x, y) and np.shape(x) == np.shape(y)
        for x, y in zip(a, b))


def test_extension_methods_are_bit_identical_to_the_handle(model):
    """Every function of the plain form (vector, non-square matrix and scalar ports) gives
    the handle's bits, in user shape (a transposed copy of C's
    column-major matrices would show on the non-square ones), checked and unchecked."""
    _extension_or_skip()
    functions = _plain_functions(model)
    assert {"mass_matrix", "forward_dynamics", "configuration_from_cables",
            "module_tip_positions", "kinetic_energy"} <= set(functions)
    assert "output_matrices" not in functions  # a named result: the general path (two
    # outputs through FastCall: the heap test below builds one)
    rng = np.random.default_rng(17)
    for name, spec in functions.items():
        for _ in range(3):
            args = [rng.uniform(0.05, 0.4, p.shape) for p in spec.inputs[:-1]]
            ref = _handle_outputs(model, name, args)
            for check in (True, False):
                got = getattr(model, name)(*args, check=check)
                assert _same(got, ref), name
                for out in got if isinstance(got, tuple) else (got,):
                    assert isinstance(out, float) or out.flags.c_contiguous


def test_extension_work_area_on_the_heap_gives_the_same_bits(model):
    """A work area too large for the C stack is allocated per call: the same results (a
    FastCall whose stack limit is 0 takes that path for every function)."""
    _extension_or_skip()
    from msrm_sym.runtime.fastcall import _extension_method

    for name, args in (("forward_dynamics", (Q, QD, TAU)), ("output_matrices", (Q,))):
        heap = _extension_method(model.function(name), getattr(ModelBase, name), 0)
        assert type(heap).__name__ == "FastCall"
        assert _same(heap(*args), _handle_outputs(model, name, args))
        with pytest.raises(ValueError, match="non-finite"):
            heap(*(np.full_like(a, np.nan) for a in args))


def test_extension_reads_strided_arrays_by_their_strides(model):
    """Views (every other entry, reversed, Fortran-ordered matrices) give the results of
    their contiguous copies: the extension reads through the strides, never past them."""
    _extension_or_skip()
    long = np.zeros(8)
    long[::2] = Q
    rev = Q[::-1].copy()[::-1]
    raw = np.zeros(33, dtype=np.uint8)
    unaligned = np.frombuffer(raw.data, dtype=np.float64, count=4, offset=1)
    for q in (long[::2], rev):
        assert not q.flags.c_contiguous or q.strides[0] < 0
        assert np.array_equal(model.mass_matrix(q), model.mass_matrix(Q))
    assert not unaligned.flags.aligned  # passed to the general path, which copies it
    assert np.array_equal(model.mass_matrix(unaligned), model.mass_matrix(np.zeros(4)))
    cables = model.cable_lengths(Q)
    fortran = np.asfortranarray(cables)
    assert np.array_equal(model.configuration_from_cables(fortran),
                          model.configuration_from_cables(cables.copy()))


def test_extension_bad_input_names_the_argument(model):
    """Wrong shapes, dtypes that cannot be converted and non-finite values raise the general
    path's ValueError naming the argument; keyword forms and params= work as before."""
    _extension_or_skip()
    fd = model.forward_dynamics
    with pytest.raises(ValueError, match="tau must have shape"):
        fd(Q, QD, np.zeros((4, 1)))
    with pytest.raises(ValueError, match="q must have shape"):
        model.mass_matrix(np.zeros(5))
    with pytest.raises(ValueError, match=r"qd has a non-finite value at index \(1,\)"):
        fd(Q, np.array([0.0, np.inf, 0.0, 0.0]), TAU)
    with pytest.raises((ValueError, TypeError), match="q"):
        model.mass_matrix(np.array(["a", "b", "c", "d"]))
    # an output overflowing to inf from finite inputs is the output error
    with np.errstate(over="ignore"):
        with pytest.raises(ValueError, match="forward_dynamics"):
            fd(Q, QD, np.full(4, 1e308))
        assert np.isinf(fd(Q, QD, np.full(4, 1e308), check=False)).any()
    assert np.array_equal(fd(Q, QD, TAU, check=np.False_), fd(Q, QD, TAU))
    assert np.array_equal(fd(Q, QD, tau=TAU), fd(Q, QD, TAU))
    assert np.array_equal(fd(Q, QD, TAU, params=None, check=False), fd(Q, QD, TAU))
    p = model.param_vector * 1.5
    assert np.array_equal(fd(Q, QD, TAU, params=p), ModelBase.forward_dynamics(
        model, Q, QD, TAU, params=p))
    with pytest.raises(TypeError):
        fd(Q, QD)
    assert np.array_equal(model.mass_matrix(Q.astype(np.float32)),
                          model.mass_matrix(Q.astype(np.float32).astype(float)))
    assert list(inspect.signature(model.mass_matrix).parameters) == ["q", "params", "check"]
    assert model.mass_matrix.__doc__ == ModelBase.mass_matrix.__doc__


def test_extension_keeps_no_references(model):
    """Ten thousand calls leave the arguments' reference counts as they were (no leak of
    the inputs, of the results or of the fallback's)."""
    _extension_or_skip()
    q, qd, tau = Q.copy(), QD.copy(), TAU.copy()
    before = [sys.getrefcount(a) for a in (q, qd, tau)]
    for _ in range(10_000):
        model.forward_dynamics(q, qd, tau)
        model.forward_dynamics(q, qd, tau=tau, check=False)
    assert [sys.getrefcount(a) for a in (q, qd, tau)] == before


def test_extension_threads_share_no_buffers(model):
    """Four threads call one fast method concurrently, each with its own state: every result
    is that state's (a shared work area would mix them)."""
    _extension_or_skip()
    states = [Q * (1 + k) for k in range(4)]
    refs = [_handle_outputs(model, "forward_dynamics", (q, QD, TAU)) for q in states]
    barrier, ok = threading.Barrier(4), [False] * 4

    def worker(k):
        barrier.wait()
        ok[k] = all(np.array_equal(model.forward_dynamics(states[k], QD, TAU), refs[k])
                    for _ in range(2000))

    threads = [threading.Thread(target=worker, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert ok == [True] * 4


def test_on_demand_model_gets_extension_methods(tmp_path, monkeypatch):
    """An OnDemandModel (n_modules=1, built per function into the cache) gets the same fast
    methods, bit-identical to its handles."""
    _extension_or_skip()
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))
    ms.load.cache_clear()
    try:
        lazy = ms.load(n_modules=1)
        q = np.array([0.02, -0.01])
        assert type(lazy.mass_matrix).__name__ == "FastCall"
        assert _same(lazy.mass_matrix(q), _handle_outputs(lazy, "mass_matrix", (q,)))
    finally:
        ms.load.cache_clear()


def _no_python_h(monkeypatch):
    monkeypatch.setattr(fastext.sysconfig, "get_paths", lambda: {"include": "/nonexistent"})
    return "Python.h"


def _no_compiler(monkeypatch):
    from msrm_sym.artifacts.build import CompilerNotFoundError

    def missing():
        raise CompilerNotFoundError("no C compiler found")

    monkeypatch.setattr(fastext, "find_compiler", missing)
    return "no C compiler"


def _disabled(monkeypatch):
    monkeypatch.setenv(fastext.DISABLE_ENV, "1")
    return fastext.DISABLE_ENV


@pytest.mark.parametrize("cause", [_disabled, _no_python_h, _no_compiler])
def test_without_the_extension_the_ctypes_path_gives_the_same_results(model, monkeypatch,
                                                                      tmp_path, cause):
    """Where the extension cannot be built (no Python.h, no compiler, or switched off by
    $MSRM_NO_FAST_EXTENSION) a new model falls back to the ctypes fast methods, with the
    reason recorded, and gives the same bits as the handle."""
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))  # no extension built before
    reason = cause(monkeypatch)
    fastext.reset()
    try:
        assert fastext.extension() is None and reason in (fastext.unavailable_reason() or "")
        fallback = CompiledModel(model.params, model.library_path, model.manifest)
        assert type(fallback.forward_dynamics).__name__ == "function"
        assert fallback.forward_dynamics.__qualname__ == "CompiledModel.forward_dynamics"
        for name, args in (("mass_matrix", (Q,)), ("forward_dynamics", (Q, QD, TAU)),
                           ("output_matrices", (Q,))):
            ref = _handle_outputs(model, name, args)
            assert _same(getattr(fallback, name)(*args), ref)
            assert _same(getattr(model, name)(*args), ref)
        assert not list(tmp_path.glob("fastcall-*"))
    finally:
        monkeypatch.undo()
        fastext.reset()


def test_handle_caller_is_one_extension_call_with_the_handles_results(model, monkeypatch):
    """FunctionHandle.caller (the Python engine's per-tick calls): through the extension's
    invoke it writes the same bits into the handle's outputs as calling the handle, reads
    inputs bound after it was made, and keeps the handle alive; with the extension switched
    off it is the handle itself."""
    if fastext.extension() is None:
        pytest.skip(f"fast-call extension not built: {fastext.unavailable_reason()}")
    h = model.handle("forward_dynamics")
    h["q"][:], h["qd"][:], h["tau"][:] = Q, QD, TAU
    h()
    ref = h["qdd"].copy()
    call = model.handle("forward_dynamics").caller()
    other = call.handle
    assert other is not h and callable(call) and not isinstance(call, type(h))
    other["qd"][:], other["tau"][:] = QD, TAU
    q = Q.copy()
    other.bind("q", q)
    other["qdd"][:] = 0.0
    assert call() is None
    assert np.array_equal(other["qdd"], ref)
    q[0] += 0.1  # a bound input is read at call time
    call()
    assert not np.array_equal(other["qdd"], ref)
    monkeypatch.setenv(fastext.DISABLE_ENV, "1")
    fastext.reset()
    try:
        plain = model.handle("mass_matrix")
        assert plain.caller() is plain
    finally:
        monkeypatch.undo()
        fastext.reset()

"""A list (tuple, int list) argument of a numpy method is converted once and takes the fast
path (runtime/_fastcall.c, runtime/fastcall.py, runtime/call.py), with the general path's
results and errors.

Independent values: the general path (``ModelBase``'s method on ``np.asarray(list,
dtype=float)``), bit for bit; the CasADi interpreter (SymbolicModel) to 1e-12.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.facade import ModelBase
from msrm_sym.runtime import fastext
from msrm_sym.runtime.compiled import CompiledModel
from msrm_sym.runtime.fastcall import plain_arguments, real_array

Q = [0.02, -0.01, 0.01, -0.03]
QD = (0.3, -0.2, 0.5, 0.1)
TAU = [1, 0, -2, 0]  # ints


@pytest.fixture(scope="module")
def model():
    return ms.load()


@pytest.fixture(scope="module")
def ctypes_model(model):
    """The same model's methods without the extension (the ctypes fast path)."""
    other = CompiledModel(model.params, model.library_path, model.manifest)
    for name in ("mass_matrix", "forward_dynamics"):
        other.__dict__[name] = other.function(name).method(getattr(ModelBase, name),
                                                           extension=False)
    return other


def _general(model, name, *args, **kw):
    return getattr(ModelBase, name)(model, *(np.asarray(a, dtype=float) for a in args), **kw)


@pytest.mark.parametrize("which", ["extension", "ctypes", "call"])
def test_lists_give_the_general_path_s_bits(model, ctypes_model, which):
    """Lists, tuples and int lists: bit-identical to the general path on float64 arrays of
    the same values, and to the interpreter within 1e-12."""
    if which == "extension" and fastext.extension() is None:
        pytest.skip(f"no extension: {fastext.unavailable_reason()}")
    m = ctypes_model if which == "ctypes" else model
    for name, args in (("mass_matrix", (Q,)), ("forward_dynamics", (Q, QD, TAU))):
        if which == "call":
            got = m.call(name, *args)
        else:
            got = getattr(m, name)(*args)
        assert np.array_equal(got, _general(model, name, *args)), (which, name)
        for check in (True, False):
            if which != "call":
                assert np.array_equal(getattr(m, name)(*args, check=check), got)
    sm = ms.SymbolicModel(ms.RobotParams())
    np.testing.assert_allclose(model.forward_dynamics(Q, QD, TAU),
                               sm.forward_dynamics(np.array(Q), np.array(QD),
                                                   np.array(TAU, float)),
                               rtol=1e-12, atol=1e-15)


def test_a_list_does_not_take_the_general_path(model, monkeypatch):
    """Reproduces a list argument taking the general path (about 18 us instead of the fast
    method's 1-2 us): the method no longer reaches ``model.call`` for a list of the port's
    shape, and still does for a stack."""
    if fastext.extension() is None:
        pytest.skip(f"no extension: {fastext.unavailable_reason()}")
    fresh = CompiledModel(model.params, model.library_path, model.manifest)
    calls = []
    real = fresh.call

    def counting(*args, **kwargs):
        calls.append(args[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(fresh, "call", counting)
    fresh.mass_matrix(Q)
    fresh.forward_dynamics(Q, QD, TAU)
    assert calls == []
    stack = fresh.mass_matrix([Q, Q])  # a stack: the general path's
    assert calls == ["mass_matrix"] and stack.shape == (2, 4, 4)


def _error(fn, *args, **kw):
    with pytest.raises(Exception) as info:
        fn(*args, **kw)
    return type(info.value), str(info.value)


@pytest.mark.parametrize("which", ["extension", "ctypes"])
def test_list_errors_are_the_general_path_s(model, ctypes_model, which):
    """Non-finite entries, complex values, ragged and non-numeric lists and wrong lengths
    raise what the general path raises for the same list (type and message; naming the
    argument where it does); check=False lets NaN through."""
    if which == "extension" and fastext.extension() is None:
        pytest.skip(f"no extension: {fastext.unavailable_reason()}")
    m = ctypes_model if which == "ctypes" else model
    nan_tau = [0.0, 0.0, float("nan"), 0.0]
    kind, text = _error(m.forward_dynamics, Q, QD, nan_tau)
    assert (kind, text) == _error(ModelBase.forward_dynamics, model, Q, QD, nan_tau)
    assert "tau has a non-finite value at index (2,)" in text
    assert np.isnan(m.forward_dynamics(Q, QD, nan_tau, check=False)).any()
    for bad in ([0.0, 1j, 0.0, 0.0], [0.0, [1.0, 2.0], 0.0, 0.0], ["a", "b", "c", "d"],
                [0.0, 0.0, 0.0]):
        assert _error(m.mass_matrix, bad) == _error(ModelBase.mass_matrix, model, bad), bad
    assert "q must be real" in _error(m.mass_matrix, [0.0, 1j, 0.0, 0.0])[1]
    assert "q must have shape" in _error(m.mass_matrix, [0.0, 0.0, 0.0])[1]


def test_list_calls_keep_no_references(model):
    """Ten thousand list calls leave the list's and its items' reference counts as they
    were (the converted array is released)."""
    if fastext.extension() is None:
        pytest.skip(f"no extension: {fastext.unavailable_reason()}")
    q = [0.02, -0.01, 0.01, -0.03]
    before = [sys.getrefcount(q), *(sys.getrefcount(v) for v in q)]
    for _ in range(10_000):
        model.mass_matrix(q)
        model.mass_matrix(q, check=False)
    assert [sys.getrefcount(q), *(sys.getrefcount(v) for v in q)] == before


def test_real_array_takes_only_real_sequences():
    """real_array: float64 arrays from lists, tuples and numbers of booleans, integers or
    floats; None for complex, ragged, non-numeric values and other types (those go to the
    general path); plain_arguments None when a shape differs."""
    assert real_array([1, 2]).dtype == np.float64
    assert np.array_equal(real_array((True, 2, 3.5)), [1.0, 2.0, 3.5])
    assert real_array(2.0).shape == ()
    for bad in ([1j], [[1.0], 2.0], ["a"], np.zeros(3, dtype=int), {1.0}):
        assert real_array(bad) is None
    assert plain_arguments(([1.0, 2.0],), ((2,),))[0].dtype == np.float64
    assert plain_arguments(([1.0, 2.0],), ((3,),)) is None

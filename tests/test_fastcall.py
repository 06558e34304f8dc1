"""Issue 17 item 4: the fast single-state numpy methods of CompiledModel (runtime/fastcall.py)
give what the general ``call`` path gives, for every argument form, in every thread."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.facade import ModelBase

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
        assert fast.__qualname__ == f"CompiledModel.{name}"  # the fast method is in use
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

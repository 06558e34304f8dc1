"""Property: nothing done through handles reaches the numpy methods.

After arbitrary writes, binds and calls through any handle (single or batch, any function,
any port, any values including NaN, inf and 1e300), interleaved with method calls that pass
other parameters, every method of the model returns bit-identical results to a freshly
constructed model on the same library.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.runtime.compiled import CompiledModel

MODEL = ms.load()
FUNCTIONS = sorted(MODEL.specs)
#: the functions the numpy API evaluates (their last input is the model's params)
METHOD_FUNCTIONS = [n for n in FUNCTIONS if MODEL.specs[n].inputs[-1].name == "params"]
_RNG = np.random.default_rng(10)
_Q = np.array([0.7, -0.4, 1.3, 2.2])
ARGUMENTS = {
    "q": _Q,
    "qd": np.array([0.2, -1.0, 0.4, 0.3]),
    "tau": np.array([0.01, -0.02, 0.005, 0.0]),
    "q0": np.zeros(4),
    "cables": MODEL.cable_lengths(_Q),
    "s": np.array(0.7),  # normalised arc length of the backbone
    "actuators": layout.actuators().defaults(),  # allocate's limits
}
STACK = {name: value + 0.01 * _RNG.standard_normal((5, *value.shape))
         for name, value in ARGUMENTS.items()}


def _args(name: str, source: dict) -> list:
    return [source[p.name] for p in MODEL.specs[name].inputs[:-1]]


def _all_results(model) -> dict:
    out = {}
    for name in METHOD_FUNCTIONS:
        out[name] = model.call(name, *_args(name, ARGUMENTS), check=False)
        out[name + " (stack)"] = model.call(name, *_args(name, STACK), check=False)
    out["mass_matrix method"] = model.mass_matrix(_Q)
    out["forward_dynamics method"] = model.forward_dynamics(
        _Q, ARGUMENTS["qd"], ARGUMENTS["tau"])
    return out


@pytest.fixture(scope="module")
def fresh_results() -> dict:
    fresh = CompiledModel(MODEL.params, MODEL.library_path, MODEL.manifest)
    return _all_results(fresh)


values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e300, -1e-300, 2.0]),
)
operations = st.tuples(
    st.sampled_from(["write", "call", "bind", "method", "method other params"]),
    st.sampled_from(FUNCTIONS),
    st.booleans(),  # batch handle
    st.integers(min_value=0, max_value=8),  # input position (modulo the function's count)
    values,
)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ops=st.lists(operations, min_size=1, max_size=15))
def test_writes_through_any_handle_leave_every_method_bit_identical(ops, fresh_results):
    handles: dict = {}
    bound: list[np.ndarray] = []
    for action, name, batch, position, value in ops:
        if action.startswith("method"):
            fn = METHOD_FUNCTIONS[position % len(METHOD_FUNCTIONS)]
            params = None
            if action == "method other params":
                with np.errstate(over="ignore"):  # a huge value may give inf: allowed here
                    params = MODEL.param_vector * (1.0 + abs(value) if np.isfinite(value)
                                                   else 3.0)
            MODEL.call(fn, *_args(fn, ARGUMENTS), params=params, check=False)
            continue
        h = handles.get((name, batch))
        if h is None:
            h = handles[(name, batch)] = MODEL.handle(name, batch=batch)
        k = position % len(h.inputs)
        if action == "write":
            h.inputs[k][...] = value
        elif action == "bind":
            shape = h.inputs[k].shape
            if len(h.inputs.ports[k].shape) < 2:
                array = np.full(shape, value)
            elif batch:  # a batch of matrices: items column-major, one after another
                array = np.full((shape[0], shape[2], shape[1]), value).transpose(0, 2, 1)
            else:
                array = np.full(shape, value, order="F")
            h.bind(k, array)
            bound.append(array)
        else:
            h()
    for array in bound:  # writes into bound arrays after binding
        array[...] = 7.0
    for h in handles.values():
        h()
    got = _all_results(MODEL)
    assert got.keys() == fresh_results.keys()
    for key, expected in fresh_results.items():
        for a, b in zip(_outputs(got[key]), _outputs(expected), strict=True):
            np.testing.assert_array_equal(a, b, err_msg=key)


def _outputs(result) -> list:
    return list(result) if isinstance(result, tuple) else [result]

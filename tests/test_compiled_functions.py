"""CasADi Functions compiled to C through the artifact layer (artifacts/compiled_functions.py)
give the interpreter's results bit for bit, keep their ports, and refuse bad names."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from msrm_sym.artifacts.compiled_functions import compiled_functions


def _functions():
    x, p = ca.SX.sym("x", 3), ca.SX.sym("p", 2)
    f = ca.Function("f", [x, p], [ca.sin(x) * p[0] + ca.exp(-x) / (1 + p[1] ** 2)],
                    ["x", "p"], ["y"])
    g = ca.Function("g", [x, p], [ca.jacobian(f(x, p), x)], ["x", "p"], ["dy_dx"])
    return f, g


def test_compiled_functions_equal_the_interpreter_bit_for_bit():
    f, g = _functions()
    compiled = compiled_functions("test_fns", [f, g])
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, p = rng.normal(size=3) * 3, rng.normal(size=2)
        assert np.array_equal(np.array(compiled["f"](x, p)), np.array(f(x, p)))
        assert np.array_equal(np.array(compiled["g"](x, p)), np.array(g(x, p)))
    assert compiled["f"].name_in() == ["x", "p"] and compiled["g"].name_out() == ["dy_dx"]
    mapped = compiled["f"].map(4)  # a compiled Function maps like any other
    xs = rng.normal(size=(3, 4))
    assert np.array_equal(np.array(mapped(xs, [0.5, 2.0])), np.array(f.map(4)(xs, [0.5, 2.0])))


def test_compiled_functions_refuse_bad_labels_and_duplicate_names():
    f, _ = _functions()
    with pytest.raises(ValueError, match="label must be an identifier"):
        compiled_functions("not ok", [f])
    with pytest.raises(ValueError, match="distinct names"):
        compiled_functions("dups", [f, f])

"""Local expansions about a frozen point (msrm_sym/symbolic/frozen.py): derivatives taken through
them before resolution are the function's exact derivatives, and an unresolved point cannot
be evaluated."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from msrm_sym.symbolic.frozen import EXPANSION_ORDER, expansions, resolve


def _derivatives(expr: ca.SX, x: ca.SX, order: int) -> list[ca.SX]:
    out, d = [expr], expr
    for _ in range(order):
        d = ca.jacobian(d, x)
        out.append(d)
    return out


@pytest.mark.parametrize("x_value", [0.0, 0.3, -1.7])
def test_derivatives_through_the_expansion_are_exact_to_its_order(x_value):
    """sin(v) expanded about a frozen v0 with v = x^2 + 1: the derivatives of orders 0-5 in x,
    taken before resolve(), equal the hand-derived derivatives of sin(x^2 + 1)."""
    x = ca.SX.sym("x")
    (f,) = expansions(x**2 + 1, lambda v: [ca.sin(v)])
    got = ca.Function("d", [x], resolve(_derivatives(f, x, EXPANSION_ORDER)))(x_value)
    v, s, c = x_value**2 + 1, math.sin(x_value**2 + 1), math.cos(x_value**2 + 1)
    x1 = x_value
    want = [  # d^k/dx^k sin(x^2 + 1), by hand (Faa di Bruno with v' = 2x, v'' = 2)
        s,
        2 * x1 * c,
        2 * c - 4 * x1**2 * s,
        -12 * x1 * s - 8 * x1**3 * c,
        -12 * s - 48 * x1**2 * c + 16 * x1**4 * s,
        -120 * x1 * c + 160 * x1**3 * s + 32 * x1**5 * c,
    ]
    assert v > 0
    np.testing.assert_allclose([float(g) for g in got], want, rtol=1e-13, atol=1e-13)


def test_a_companion_is_differentiated_along_its_curve():
    """f(v, c) = c^3 with the companion c = sqrt(v), dc/dv = 1/(2c): at v = x^2 + 1 the first
    three x-derivatives are those of (x^2 + 1)^(3/2)."""
    x = ca.SX.sym("x")
    v = x**2 + 1
    (f,) = expansions(v, lambda v0, c0: [c0**3], (ca.sqrt(v), lambda v0, c0: 0.5 / c0))
    got = [float(g) for g in ca.Function("d", [x], resolve(_derivatives(f, x, 3)))(0.8)]
    want = [float(g) for g in ca.Function("e", [x], _derivatives(v**1.5, x, 3))(0.8)]
    np.testing.assert_allclose(got, want, rtol=1e-13)


def test_an_unresolved_frozen_point_is_refused_not_evaluated():
    """A Function built from an expansion without resolve() would read the frozen symbol as
    an unknown: CasADi refuses it (free variables), so no number comes out."""
    x = ca.SX.sym("x")
    (f,) = expansions(2 * x, lambda v: [v**2])
    with pytest.raises(RuntimeError, match="free"):
        ca.Function("bad", [x], [ca.jacobian(f, x)])
    assert float(ca.Function("ok", [x], resolve([ca.jacobian(f, x)]))(3.0)) == 24.0

"""The arc series' tail (symbolic/smooth.py): dropped below U_TAIL only where it is invisible.

Below ``U_TAIL`` the Taylor series of S, Cf and G stops at ``HEAD_TERMS`` terms. The dropped
terms, and their first three u-derivatives (the model takes J, Jdot qd and the linearisation's
third), must stay below 2^-54 of the function's own (a quarter of an ulp at most), checked
here against the exact series in 60-digit mpmath. Above the threshold every operation must be
the ten-term Horner chain's, so the committed C and every simulation keep their bits there.
"""

from __future__ import annotations

import math

import casadi as ca
import mpmath as mp
import numpy as np
import pytest

from msrm_sym.symbolic import smooth

#: (name, public function, first factorial of its series: S = sum (-u)^k / (2k + 1)!, ...)
FUNCTIONS = (("S", smooth.sinc_sq, 1), ("Cf", smooth.versine_sq, 2),
             ("G", smooth.arc_moment_sq, 3))


def _exact_derivative(first_factorial: int, order: int, u: mp.mpf, start: int = 0) -> mp.mpf:
    """The ``order``-th u-derivative of sum_{k >= start} (-u)^k / (2k + f)!, 60 terms."""
    total = mp.mpf(0)
    for k in range(max(start, order), 60):
        total += (mp.mpf(-1) ** k / mp.factorial(2 * k + first_factorial)
                  * mp.ff(k, order) * u ** (k - order))
    return total


@pytest.mark.parametrize("name, _function, first", FUNCTIONS)
def test_the_dropped_terms_are_below_a_quarter_ulp_below_the_threshold(name, _function, first):
    """For u in [0, U_TAIL] the terms from HEAD_TERMS on, and their first three derivatives,
    are at most 2^-54 of the function's value and derivatives (the exact series, mpmath)."""
    mp.mp.dps = 60
    grid = [mp.mpf(0), *(mp.mpf(smooth.U_TAIL) * mp.mpf(2) ** -e for e in range(0, 40, 3)),
            mp.mpf(smooth.U_TAIL)]
    for u in grid:
        for order in range(4):
            dropped = _exact_derivative(first, order, u, start=smooth.HEAD_TERMS)
            whole = _exact_derivative(first, order, u)
            assert abs(dropped) <= mp.mpf(2) ** -54 * abs(whole), (name, order, u)
    # the exact series is the closed form (the reference is the function it claims to be)
    x = mp.sqrt(mp.mpf("0.3"))
    closed = {1: mp.sin(x) / x, 2: (1 - mp.cos(x)) / x**2, 3: (x - mp.sin(x)) / x**3}[first]
    assert abs(_exact_derivative(first, 0, mp.mpf("0.3")) - closed) < mp.mpf(10) ** -50


def _ten_term_horner(u, first_factorial: int):
    """The series as the whole ten-term Horner chain (what smooth.py evaluated before)."""
    coeffs = [(-1) ** k / math.factorial(2 * k + first_factorial) for k in range(10)]
    acc = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = c + u * acc
    return acc


@pytest.mark.parametrize("name, function, first", FUNCTIONS)
def test_at_and_above_the_threshold_the_series_is_the_ten_term_chain_bit_for_bit(
        name, function, first):
    """u in [U_TAIL, 1): the value and its first two u-derivatives are the ten-term chain's
    bits; below the threshold they are within an ulp of the exact series (mpmath)."""
    u = ca.SX.sym("u")
    ours, reference = function(u), _ten_term_horner(u, first)
    outs = [ours, ca.jacobian(ours, u), ca.hessian(ours, u)[0]]
    refs = [reference, ca.jacobian(reference, u), ca.hessian(reference, u)[0]]
    f = ca.Function("f", [u], outs + refs)
    above = [smooth.U_TAIL, np.nextafter(smooth.U_TAIL, 1), 3e-4, 0.01, 0.2, 0.9,
             np.nextafter(1.0, 0)]
    for value in above:
        got = [float(v) for v in f(value)]
        assert got[:3] == got[3:], (name, value)
    mp.mp.dps = 60
    for value in (0.0, 1e-12, 3e-7, 5e-5, np.nextafter(smooth.U_TAIL, 0)):
        got = [float(v) for v in f(value)][:3]
        for order, g in enumerate(got):
            exact = float(_exact_derivative(first, order, mp.mpf(value)))
            assert abs(g - exact) <= 2.0**-52 * abs(exact), (name, value, order)

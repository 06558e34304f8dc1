"""Entire functions of the bending angle that make the PCC kinematics exact at zero curvature.

The constant-curvature arc divides by the curvature (``sin(theta)/kappa``,
``(1 - cos theta)/kappa``), which is 0/0 at the straight pose and loses about eight digits by
kappa = 1e-5. Written in ``u = theta^2`` the three quotients below are entire (analytic
everywhere), so the kinematics, the dynamics and all their derivatives are regular at u = 0
(docs/design.md §2). Each is evaluated by its Taylor polynomial for u < 1 and by the closed form
above.

Hand-written because no library offers these: CasADi has no ``sinc`` with exact derivatives at
0, and ``casadi.if_else`` evaluates both branches, so the closed-form branch gets a safe
argument (u >= 1) that keeps NaN out of every derivative.

Cost: SX has no short-circuiting ``if_else`` (casadi/casadi#1805, #1968),
so the discarded branch and its derivatives are paid on every call. The three closed forms
therefore share one sqrt, one sin/cos pair and one reciprocal. Two alternatives were measured
on the paper run and rejected: a branch-free form (the Taylor series at u/4^4 carried back by
the double-angle identities, exact to 4e-16 on u < 256) has ~15 % more operations and ran 40 %
slower (a long serial chain, and its second derivatives multiply through every step); the
Taylor branch alone, wrong above u = 1, would bound the saving at ~8 %.

Where the chart has a smooth signed bending angle theta (theta^2 = u; (kappa, phi): theta =
kappa l), the closed forms take it directly: sin(theta)/theta and its relatives are even in
theta, so no square root is needed, and none of its derivatives (each a division) enters the
Jacobians, the Christoffel sums and the bias forces. On the paper tick that is 385 -> 257
divisions and 4 % fewer operations (benchmarks/bench_paper.py). The curvature-vector chart has
no such angle (|kappa| is not smooth at 0) and takes sqrt(u), whose derivatives are regular on
the closed-form branch u >= 1.

Truncation: 10 Taylor terms leave a remainder below u^10/21! ~ 2e-20 on u < 1, and the third
u-derivative of the remainder below 1e-17, far below double rounding.

The series' tail: below u = 2^-13 (|theta| < 0.011, where the paper's ABSM and SM runs stay)
the terms from u^6 on are below 2^-54 of the function, and their first three u-derivatives
below 2^-54 of the function's (tests/test_smooth_tail.py, with mpmath), so Horner's rule
stops at six terms there: the u^6 .. u^9 part of the chain enters as
``if_else(u >= 2^-13, u * tail, 0)``. Above the threshold every operation is the ten-term
chain's, bit for bit; below it the value is the six-term polynomial, which rounds
differently only where the dropped part, below a quarter of an ulp, tips a rounding.
CasADi's C pays one select per polynomial for it; the fused engine's predicated C skips the
tail's operations below the threshold, and its speculative tick
(codegen/backends/straight_line.py, ``Speculation``) assumes :data:`SERIES_REGIME`, and
after a miss :data:`SERIES` alone (benchmarks/README.md, "A speculative tick").
"""

from __future__ import annotations

import math

import casadi as ca

from .frozen import expansions

_N_TERMS = 10
_U_SWITCH = 1.0
#: Terms of the series below :data:`U_TAIL` (module doc, "The series' tail").
HEAD_TERMS = 6
#: Below this u the series stops at :data:`HEAD_TERMS` terms: 2^-13, |theta| < 0.011.
U_TAIL = 2.0**-13
#: The arc functions' series regime as the comparison their selects test, with the truth
#: value it has there: ``u < 1`` (the series, not the closed form; |theta| < 1). Read as
#: (operator, left operand, right operand, truth), None standing for the argument u: what a
#: speculative tick may assume (artifacts/simulation.py hands it to
#: codegen/backends/straight_line.py).
SERIES = (("<", None, _U_SWITCH, True),)
#: The paper's regime: :data:`SERIES` and ``U_TAIL <= u`` false (the series without its
#: tail; |theta| < 0.011).
SERIES_REGIME = (*SERIES, ("<=", U_TAIL, None, False))


def _taylor(u: ca.SX, first_factorial: int) -> ca.SX:
    """sum_k (-1)^k u^k / (2k + first_factorial)!  by Horner's rule (k = 0 .. _N_TERMS-1),
    the terms from HEAD_TERMS on only where u >= U_TAIL (module doc)."""
    coeffs = [(-1) ** k / math.factorial(2 * k + first_factorial) for k in range(_N_TERMS)]
    acc = coeffs[-1]
    for c in reversed(coeffs[HEAD_TERMS:-1]):
        acc = c + u * acc
    acc = coeffs[HEAD_TERMS - 1] + ca.if_else(u >= U_TAIL, u * acc, 0)
    for c in reversed(coeffs[:HEAD_TERMS - 1]):
        acc = c + u * acc
    return acc


def _branch(u: ca.SX, theta: ca.SX | None, series: ca.SX, which: int) -> ca.SX:
    """``series`` where u < 1, else closed form ``which`` (0: S, 1: Cf, 2: G) at a safe
    argument (u >= 1, |theta| >= 1), so the discarded branch stays finite with its
    derivatives."""
    small = u < _U_SWITCH
    # Shifted where small (a comparison is 1.0 or 0.0): u + 1 >= 1 and |theta + 2| >= 1 on
    # the series' range. A shift, unlike if_else(small, 1, u), has a zero derivative, so the
    # derivative seeds of the discarded branch pass through without selects of their own.
    if theta is None:
        closed = _closed_forms_of_square(u + small)
    else:
        closed = _closed_forms_of_angle(_safe_angle(u, theta))
    return ca.if_else(small, series, closed[which])


def _safe_angle(u: ca.SX, theta: ca.SX) -> ca.SX:
    """theta where u >= 1, else theta + 2 (|.| >= 1 on the series' range |theta| < 1)."""
    return theta + 2.0 * (u < _U_SWITCH)


def _closed_forms_of_angle(x: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """S, Cf, G at |x| >= 1 from one sin/cos pair and one reciprocal 1/x (all even in x).

    Shared by the three functions (the Functions' common-subexpression elimination merges
    them), so the branch that CasADi evaluates but discards costs as little as possible.
    1 - cos x has no cancellation for |x| >= 1."""
    inv_x = 1.0 / x
    inv_v = inv_x * inv_x  # 1 / x^2
    sin_x = ca.sin(x)
    return sin_x * inv_x, (1.0 - ca.cos(x)) * inv_v, (x - sin_x) * inv_x * inv_v


def _closed_forms_of_square(v: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """S, Cf, G at v = x^2 >= 1 from one sqrt, one sin/cos pair and one reciprocal 1/v."""
    x = ca.sqrt(v)
    inv_v = 1.0 / v
    sin_x = ca.sin(x)
    inv_x = x * inv_v  # 1 / x
    return sin_x * inv_x, (1.0 - ca.cos(x)) * inv_v, (x - sin_x) * inv_x * inv_v


def sinc_sq(u: ca.SX, theta: ca.SX | None = None) -> ca.SX:
    """S(u) = sin(x)/x with x = sqrt(u); S(0) = 1.

    Parameters
    ----------
    u : casadi.SX
        Squared bending angle u = x^2 = kappa^2 l^2 >= 0 (scalar).
    theta : casadi.SX, optional
        A signed angle with theta^2 = u, smooth in the coordinates, where the chart has one
        (module doc); without it the closed form takes sqrt(u).

    Returns
    -------
    casadi.SX
        S(u).
    """

    return _branch(u, theta, _taylor(u, 1), 0)


def versine_sq(u: ca.SX, theta: ca.SX | None = None) -> ca.SX:
    """Cf(u) = (1 - cos x)/x^2 with x = sqrt(u); Cf(0) = 1/2.

    Parameters
    ----------
    u : casadi.SX
        Squared bending angle u = x^2 = kappa^2 l^2 >= 0 (scalar).
    theta : casadi.SX, optional
        A signed angle with theta^2 = u, smooth in the coordinates, where the chart has one
        (module doc); without it the closed form takes sqrt(u).

    Returns
    -------
    casadi.SX
        Cf(u).
    """

    return _branch(u, theta, _taylor(u, 2), 1)


def arc_moment_sq(u: ca.SX, theta: ca.SX | None = None) -> ca.SX:
    """G(u) = (x - sin x)/x^3 with x = sqrt(u); G(0) = 1/6 (centre of mass of the arc).

    Parameters
    ----------
    u : casadi.SX
        Squared bending angle u = x^2 = kappa^2 l^2 >= 0 (scalar).
    theta : casadi.SX, optional
        A signed angle with theta^2 = u, smooth in the coordinates, where the chart has one
        (module doc); without it the closed form takes sqrt(u).

    Returns
    -------
    casadi.SX
        G(u).
    """

    return _branch(u, theta, _taylor(u, 3), 2)


def arc_functions(u: ca.SX, theta: ca.SX | None = None) -> tuple[ca.SX, ca.SX, ca.SX]:
    """S(u), Cf(u), G(u) as local expansions in u about a frozen point (frozen.py).

    What the kinematics use, so that the model's derivatives pass through each branch once per
    evaluation point instead of once per derivative they take.

    With the chart's signed angle theta the closed forms read it (a frozen companion of u, with
    dtheta/du = 1/(2 theta) taken at the closed forms' safe argument, finite everywhere).

    Parameters
    ----------
    u : casadi.SX
        Squared bending angle u = kappa^2 l^2 >= 0 (scalar).
    theta : casadi.SX, optional
        The chart's signed bending angle kappa l with theta^2 = u, or None (then the closed
        forms take sqrt(u)).

    Returns
    -------
    tuple of casadi.SX
        (S(u), Cf(u), G(u)), each equal to the exact function with its derivatives once the
        frozen points are resolved (:func:`~msrm_sym.symbolic.frozen.resolve`).
    """
    if theta is None:
        return tuple(expansions(u, lambda v: (sinc_sq(v), versine_sq(v), arc_moment_sq(v))))

    def functions(v, th):
        return sinc_sq(v, th), versine_sq(v, th), arc_moment_sq(v, th)

    return tuple(expansions(u, functions, (theta, lambda v, th: 0.5 / _safe_angle(v, th))))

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

Cost (issue 17 item 1a): SX has no short-circuiting ``if_else`` (casadi/casadi#1805, #1968),
so the discarded branch and its derivatives are paid on every call. The three closed forms
therefore share one sqrt, one sin/cos pair and one reciprocal. Two alternatives were measured
on the paper run and rejected: a branch-free form (the Taylor series at u/4^4 carried back by
the double-angle identities, exact to 4e-16 on u < 256) has ~15 % more operations and ran 40 %
slower (a long serial chain, and its second derivatives multiply through every step); the
Taylor branch alone, wrong above u = 1, would bound the saving at ~8 %.

Truncation: 10 Taylor terms leave a remainder below u^10/21! ~ 2e-20 on u < 1, and the third
u-derivative of the remainder below 1e-17, far below double rounding.
"""

from __future__ import annotations

import math

import casadi as ca

_N_TERMS = 10
_U_SWITCH = 1.0


def _taylor(u: ca.SX, first_factorial: int) -> ca.SX:
    """sum_k (-1)^k u^k / (2k + first_factorial)!  by Horner's rule (k = 0 .. _N_TERMS-1)."""
    coeffs = [(-1) ** k / math.factorial(2 * k + first_factorial) for k in range(_N_TERMS)]
    acc = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = c + u * acc
    return acc


def _branch(u: ca.SX, series: ca.SX, closed_of_safe_u) -> ca.SX:
    small = u < _U_SWITCH
    safe_u = ca.if_else(small, _U_SWITCH, u)
    return ca.if_else(small, series, closed_of_safe_u(safe_u))


def _closed_forms(v: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """S, Cf, G at v >= 1 from one sqrt, one sin/cos pair and one reciprocal 1/v.

    Shared by the three functions (the Functions' common-subexpression elimination merges
    them), so the branch that CasADi evaluates but discards costs as little as possible.
    1 - cos x has no cancellation for x >= 1."""
    x = ca.sqrt(v)
    inv_v = 1.0 / v
    sin_x = ca.sin(x)
    inv_x = x * inv_v  # 1 / x
    return sin_x * inv_x, (1.0 - ca.cos(x)) * inv_v, (x - sin_x) * inv_x * inv_v


def sinc_sq(u: ca.SX) -> ca.SX:
    """S(u) = sin(x)/x with x = sqrt(u); S(0) = 1."""

    return _branch(u, _taylor(u, 1), lambda v: _closed_forms(v)[0])


def versine_sq(u: ca.SX) -> ca.SX:
    """Cf(u) = (1 - cos x)/x^2 with x = sqrt(u); Cf(0) = 1/2."""

    return _branch(u, _taylor(u, 2), lambda v: _closed_forms(v)[1])


def arc_moment_sq(u: ca.SX) -> ca.SX:
    """G(u) = (x - sin x)/x^3 with x = sqrt(u); G(0) = 1/6 (centre of mass of the arc)."""

    return _branch(u, _taylor(u, 3), lambda v: _closed_forms(v)[2])

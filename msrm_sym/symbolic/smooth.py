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


def sinc_sq(u: ca.SX) -> ca.SX:
    """S(u) = sin(x)/x with x = sqrt(u); S(0) = 1."""

    def closed(v):
        x = ca.sqrt(v)
        return ca.sin(x) / x

    return _branch(u, _taylor(u, 1), closed)


def versine_sq(u: ca.SX) -> ca.SX:
    """Cf(u) = (1 - cos x)/x^2 with x = sqrt(u); Cf(0) = 1/2."""

    def closed(v):
        # 2 sin^2(x/2) avoids the cancellation of 1 - cos x.
        h = ca.sin(0.5 * ca.sqrt(v))
        return 2.0 * h * h / v

    return _branch(u, _taylor(u, 2), closed)


def arc_moment_sq(u: ca.SX) -> ca.SX:
    """G(u) = (x - sin x)/x^3 with x = sqrt(u); G(0) = 1/6 (centre of mass of the arc)."""

    def closed(v):
        x = ca.sqrt(v)
        return (x - ca.sin(x)) / (x * v)

    return _branch(u, _taylor(u, 3), closed)

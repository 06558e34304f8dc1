"""Scalar functions differentiated once per evaluation point: local expansions about a frozen point.

The arc functions S, Cf, G of the bending angle (smooth.py) are branches (Taylor series below
|theta| = 1, closed form above) and CasADi's SX evaluates both branches of an ``if_else``, so
every derivative the model takes through them (J, Jdot qd, the Christoffel sums, the bias
forces, in every RK4 stage) carries both branches' derivative chains. Here instead each use
is written as its Taylor polynomial about a *frozen* point v0, a fresh SX symbol standing for
the value v of its argument:

    f(v) = sum_k f^(k)(v0) / k! (v - v0)^k,   k = 0 .. EXPANSION_ORDER

The coefficients f^(k)(v0) are derivatives of the scalar branch expression in v0 alone. All
the model's algorithmic differentiation in q then sees a polynomial in v with constant
coefficients; :func:`resolve` substitutes v0 := v afterwards, when a Function is built
(spec.make_function), which turns every factor (v - v0) into an exact structural zero, so the
expressions keep exactly the derivative terms of the original function, to any order up to
EXPANSION_ORDER, and the unused coefficients drop out of the graph. Paper tick: 10.7k -> 8.6k
operations, 249 -> 160 divisions (benchmarks/bench_paper.py).

A frozen symbol left unresolved cannot produce a wrong number: casadi.Function refuses an
expression with free symbols.

Hand-written because CasADi has no user-defined SX operation with its own derivative
(casadi/casadi#555) and its SX stop_diff exists only for MX (casadi.stop_diff).
"""

from __future__ import annotations

import itertools
import math
import threading
from collections.abc import Callable, Sequence

import casadi as ca

#: Highest order whose derivatives are exact before :func:`resolve` (the model takes at most
#: three: J, Jdot qd and the linearisation's d(qdd)/dq); after it, derivatives are exact to
#: any order (they differentiate the substituted branch expression).
EXPANSION_ORDER = 5

_PREFIX = "msrm_frozen_"
_counter = itertools.count()
_lock = threading.Lock()
#: frozen symbol name -> (symbol, the expression it stands for)
_points: dict[str, tuple[ca.SX, ca.SX]] = {}


def _frozen(value: ca.SX) -> ca.SX:
    with _lock:
        name = f"{_PREFIX}{next(_counter)}"
    symbol = ca.SX.sym(name)
    _points[name] = (symbol, value)
    return symbol


def expansions(value: ca.SX, functions_of: Callable[..., Sequence[ca.SX]],
               companion: tuple[ca.SX, Callable[[ca.SX, ca.SX], ca.SX]] | None = None
               ) -> list[ca.SX]:
    """Functions of the scalar ``value`` as local polynomials about a frozen point.

    Each f_j of ``functions_of(v)`` becomes its Taylor polynomial of order
    :data:`EXPANSION_ORDER` in (value - v0) about a fresh frozen symbol v0 (module doc).

    Parameters
    ----------
    value : casadi.SX
        Scalar argument v, an expression of the model's symbols.
    functions_of : callable
        ``v0 -> [f_1(v0), ...]``: the exact functions as SX expressions of a scalar symbol
        (``(v0, c0) -> ...`` with a companion).
    companion : (casadi.SX, callable), optional
        A second scalar c = c(v) the functions may also read (frozen too), with
        ``dc_dv(v0, c0)``, its derivative along v, for the coefficients.

    Returns
    -------
    list of casadi.SX
        The expansions, equal to ``f_j(value)`` with all their derivatives once resolved.
    """
    v0 = _frozen(value)
    if companion is None:
        point, seed, values = v0, ca.SX(1.0), functions_of(v0)
    else:
        c0 = _frozen(companion[0])
        point, seed = ca.vertcat(v0, c0), ca.vertcat(1.0, companion[1](v0, c0))
        values = functions_of(v0, c0)
    delta = value - v0
    out = []
    for f in values:
        coefficients, d = [f], f
        for k in range(1, EXPANSION_ORDER + 1):
            d = ca.jtimes(d, point, seed)  # d/dv along the curve (v, c(v))
            coefficients.append(d / math.factorial(k))
        acc = coefficients[-1]
        for c in reversed(coefficients[:-1]):
            acc = c + delta * acc
        out.append(acc)
    return out


def resolve(expressions: Sequence[ca.SX]) -> list[ca.SX]:
    """``expressions`` with every frozen point replaced by the value it stands for.

    Parameters
    ----------
    expressions : sequence of casadi.SX
        Expressions that may contain frozen symbols (from :func:`expansions`).

    Returns
    -------
    list of casadi.SX
        The same expressions of the model's symbols only.
    """
    found = {s.name() for e in expressions for s in ca.symvar(e)
             if s.name().startswith(_PREFIX)}
    if not found:
        return list(expressions)
    pairs = [_points[n] for n in sorted(found)]
    olds = ca.vertcat(*[p[0] for p in pairs])
    news = ca.vertcat(*[p[1] for p in pairs])
    return list(ca.substitute(list(expressions), [olds], [news]))

"""The operations and awkward values that the C emitters' interpreter comparisons run
(tests/test_batched.py: vector lanes, tests/test_predicated.py: one value per local)."""

from __future__ import annotations

import casadi as ca
import numpy as np

#: x, y pairs: zeros of both signs (alone, and tied with each other: which one fmax and fmin
#: return), negative, NaN (either and both), inf, equal values.
AWKWARD_X = np.array([0.0, -0.0, 1.5, -2.25, np.nan, np.inf, 3.0, -0.7,
                      0.0, -0.0, np.nan, -np.inf, 2.0, -1.0, 0.0, 5e-324])
AWKWARD_Y = np.array([0.5, -1.0, 1.5, 2.0, 1.0, -3.0, np.nan, -0.7,
                      -0.0, 0.0, np.nan, np.inf, np.inf, -np.inf, 0.0, -5e-324])


def operations(x, y) -> list:
    """Every operation a changed tick may bring: libm functions, pow, sign, comparisons,
    logic, select, the unary shortcuts, and sin and cos of one value."""
    small = x / (1 + x * x)  # in [-0.5, 0.5]: inside every domain below
    return [ca.sin(x), ca.cos(x), ca.tan(small), ca.asin(small), ca.acos(small),
            ca.atan(x), ca.sinh(small), ca.cosh(small), ca.tanh(x), ca.asinh(x),
            ca.acosh(1 + x * x), ca.atanh(small), ca.exp(small), ca.expm1(small),
            ca.log(1 + x * x), ca.log1p(x * x), ca.fabs(x), ca.floor(x), ca.ceil(x),
            ca.erf(x), ca.sign(x), ca.sqrt(x * x), ca.fmax(x, y), ca.fmin(x, y),
            ca.power(ca.fabs(x), y), ca.constpow(ca.fabs(x), 3.5), ca.atan2(x, y),
            ca.fmod(x, y), ca.copysign(x, y), x == y, x != y, ca.logic_or(x, y),
            ca.logic_and(x, y), ca.logic_not(x), x < y, x <= y, ca.if_else(x < y, x, y),
            -x, x * x, 2 * x, 1 / x, ca.sin(y) * ca.cos(y)]


#: The entries of :func:`operations` that take sin, cos or tanh (sincos.py's and tanh.py's in
#: the fast paths, libm's in the interpreter), each with how many units in the last place it
#: may lie from libm's: sin and cos within 1 ulp of the exact value each, tanh.py's within
#: 2.5 and glibc's within 2 (its documented bound on x86_64).
LIBM_REPLACED_ULPS = {0: 2.0, 1: 2.0, 8: 4.5, -1: 2.0}


def same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Entrywise: the same bits (so +0 and -0 differ), or NaN in both."""
    return (a.view(np.int64) == b.view(np.int64)) | (np.isnan(a) & np.isnan(b))


#: How far the simulation libraries (fused chunks, batched lanes: sin and cos from
#: codegen/backends/sincos.py, tanh from tanh.py) may lie from CasADi's interpreter and the
#: committed C (libm's): per record entry, relative to that entry's largest magnitude over
#: the run (docs/design.md §8, "One sin/cos").
LIBM_RTOL = 1e-11


def worst_relative(records: np.ndarray, reference: np.ndarray) -> float:
    """The largest deviation of any record entry over a run, relative to that entry's
    largest magnitude in ``reference`` (absolute for an entry that is 0 throughout); records
    of shape (ticks, entries)."""
    scale = np.max(np.abs(reference), axis=0)
    error = np.max(np.abs(records - reference), axis=0)
    return float(np.max(error / np.where(scale > 0, scale, 1.0)))


def near_libm(got: np.ndarray, expected: np.ndarray, ulps: float = 2.0) -> np.ndarray:
    """Entrywise: the same bits, or both finite within ``ulps`` units in the last place of
    ``expected`` (:data:`LIBM_REPLACED_ULPS` for each function)."""
    with np.errstate(invalid="ignore"):
        close = np.abs(got - expected) <= ulps * np.spacing(np.abs(expected))
    return same_bits(got, expected) | (np.isfinite(got) & np.isfinite(expected) & close)

"""libm's sin, cos and tanh in CasADi's C replaced by the functions the simulation C shares.

The text passes of the simulation entries' CasADi C (artifacts/simulation.py) and of the
benchmarks' peers of it: each call of ``sin``, ``cos`` and ``tanh`` becomes the call of the
one-lane function that the predicated chunks and the batched lanes evaluate (sincos.py,
tanh.py), defined after the ``<math.h>`` include, so a run keeps its bits whichever compiled
tick runs it (docs/design.md §8, "One sin/cos").
"""

from __future__ import annotations

import re

from .sincos import scalar_sincos_source
from .tanh import scalar_tanh_source

__all__ = ["with_polynomial_functions", "with_polynomial_sin_cos", "with_polynomial_tanh"]

_MATH_INCLUDE = "#include <math.h>\n"
#: A call of libm's sin or cos in C (not asin, acos, sinh, cosh or a member).
_SIN_COS_CALL = re.compile(r"(?<![\w.>])(sin|cos)\(")
#: A call of libm's tanh in C (not atanh or a member).
_TANH_CALL = re.compile(r"(?<![\w.>])(tanh)\(")
#: msrm_sin and msrm_cos: the two halves of scalar_sincos_source's function.
_SIN_COS_DEFINITIONS = (scalar_sincos_source("msrm_sincos")
                        + "static inline double msrm_sin(double x) {\n"
                        "  double s, c;\n  msrm_sincos(x, &s, &c);\n  return s;\n}\n"
                        "static inline double msrm_cos(double x) {\n"
                        "  double s, c;\n  msrm_sincos(x, &s, &c);\n  return c;\n}\n")


def _replaced(source: str, call: re.Pattern, definitions: str, what: str) -> str:
    """``source`` with each ``call`` of a libm function ``f`` made a call of ``msrm_f`` and
    ``definitions`` inserted after the ``<math.h>`` include (unchanged when nothing is
    called)."""
    if _MATH_INCLUDE not in source:
        raise ValueError(f"{what}: the source has no '#include <math.h>' line")
    if not call.search(source):
        return source
    head, include, rest = call.sub(r"msrm_\1(", source).partition(_MATH_INCLUDE)
    return head + include + definitions + rest


def with_polynomial_sin_cos(source: str) -> str:
    """C with each call of libm's ``sin`` and ``cos`` replaced by the polynomial's.

    ``msrm_sin(x)`` and ``msrm_cos(x)``, the two halves of
    :func:`~msrm_sym.codegen.backends.sincos.scalar_sincos_source`'s function, are defined
    after the ``<math.h>`` include.

    Parameters
    ----------
    source : str
        C source that includes ``<math.h>``.

    Returns
    -------
    str
        The source with the definitions added and the calls replaced (unchanged when it
        calls neither).

    Raises
    ------
    ValueError
        If ``source`` has no ``#include <math.h>`` line.
    """
    return _replaced(source, _SIN_COS_CALL, _SIN_COS_DEFINITIONS, "with_polynomial_sin_cos")


def with_polynomial_tanh(source: str) -> str:
    """C with each call of libm's ``tanh`` replaced by tanh.py's.

    ``msrm_tanh(x)``, :func:`~msrm_sym.codegen.backends.tanh.scalar_tanh_source`'s function,
    is defined after the ``<math.h>`` include.

    Parameters
    ----------
    source : str
        C source that includes ``<math.h>``.

    Returns
    -------
    str
        The source with the definition added and the calls replaced (unchanged when it calls
        no tanh).

    Raises
    ------
    ValueError
        If ``source`` has no ``#include <math.h>`` line.
    """
    return _replaced(source, _TANH_CALL, scalar_tanh_source("msrm_tanh"),
                     "with_polynomial_tanh")


def with_polynomial_functions(source: str) -> str:
    """C with the calls of libm's ``sin``, ``cos`` and ``tanh`` replaced.

    Parameters
    ----------
    source : str
        C source that includes ``<math.h>``.

    Returns
    -------
    str
        :func:`with_polynomial_tanh` of :func:`with_polynomial_sin_cos` of ``source``.

    Raises
    ------
    ValueError
        If ``source`` has no ``#include <math.h>`` line.
    """
    return with_polynomial_tanh(with_polynomial_sin_cos(source))

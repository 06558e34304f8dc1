"""libm's sin, cos and tanh in CasADi's C replaced by the functions the simulation C shares.

The text pass of the simulation entries' CasADi C (artifacts/simulation.py) and of the
benchmarks' peers of it: each call of ``sin``, ``cos`` and ``tanh`` becomes the call of the
one-lane function that the predicated chunks and the batched lanes evaluate (sincos.py,
tanh.py), so a run keeps its bits whichever compiled tick runs it (docs/design.md §8, "One
sin/cos").
"""

from __future__ import annotations

from .sincos import with_polynomial_sin_cos
from .tanh import with_polynomial_tanh

__all__ = ["with_polynomial_functions"]


def with_polynomial_functions(source: str) -> str:
    """C with the calls of libm's ``sin``, ``cos`` and ``tanh`` replaced.

    Parameters
    ----------
    source : str
        C source that includes ``<math.h>``.

    Returns
    -------
    str
        :func:`~msrm_sym.codegen.backends.tanh.with_polynomial_tanh` of
        :func:`~msrm_sym.codegen.backends.sincos.with_polynomial_sin_cos` of ``source``.

    Raises
    ------
    ValueError
        If ``source`` has no ``#include <math.h>`` line.
    """
    return with_polynomial_tanh(with_polynomial_sin_cos(source))

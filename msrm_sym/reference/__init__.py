"""Independent reference derivation of the robot model (SymPy + mpmath), for tests.

See :mod:`msrm_sym.reference.sympy_model`. The names below are loaded lazily, so that
``python -m msrm_sym.reference.sympy_model`` does not import the module twice.
"""

from __future__ import annotations

import importlib

__all__ = [
    "OUTPUT_NAMES",
    "ReferenceModel",
    "derive",
    "directional_derivatives",
    "evaluate",
    "latex_one_module",
    "simplified_one_module",
    "to_float",
    "working_precision",
    "write_latex",
]


def __getattr__(name: str):
    if name in __all__:
        return getattr(importlib.import_module("msrm_sym.reference.sympy_model"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)

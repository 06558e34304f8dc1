"""Independent reference derivation of the robot model (SymPy + mpmath), for tests."""

from msrm_sym.reference.sympy_model import (
    OUTPUT_NAMES,
    ReferenceModel,
    derive,
    evaluate,
    latex_one_module,
    to_float,
    working_precision,
    write_latex,
)

__all__ = [
    "OUTPUT_NAMES",
    "ReferenceModel",
    "derive",
    "evaluate",
    "latex_one_module",
    "to_float",
    "working_precision",
    "write_latex",
]

"""Text passes over CasADi's generated C: single precision, and warning-free strict builds.

1. Single precision for firmware.

CasADi's ``casadi_real=float`` option changes the declared type only: the code still calls
``sin``/``sqrt`` (double) and writes double literals (``5.0000000000000000e-01``), so every
expression is promoted to double and back, which on a Cortex-M4F (single-precision FPU) means
slow software double arithmetic. No CasADi option does this mapping, hence this small pass: it
appends ``f`` to floating literals and maps the C99 math functions to their ``float`` variants.
``-Wdouble-promotion -Werror`` in the tests proves nothing is left in double.

2. ``-Wall -Wextra -Werror``: CasADi's function bodies do not use every parameter of the
standard signature (``iw``, ``w``, ``mem``); each function gets ``(void)name;`` statements.
"""

from __future__ import annotations

import re

#: C99 <math.h> functions that CasADi may emit, each with a float variant ``<name>f``.
MATH_FUNCTIONS: tuple[str, ...] = (
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
    "asinh", "acosh", "atanh", "exp", "expm1", "log", "log1p", "log10", "sqrt", "cbrt",
    "pow", "fabs", "floor", "ceil", "fmod", "fmin", "fmax", "erf", "erfc", "copysign",
    "hypot", "round", "trunc", "remainder",
)  # fmt: skip

_FLOAT_LITERAL = re.compile(
    r"(?<![\w.])((?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)(?![\w.])"
)
_MATH_CALL = re.compile(r"(?<![\w.])(" + "|".join(MATH_FUNCTIONS) + r")\s*\(")


def _is_comment(line: str) -> bool:
    stripped = line.lstrip()
    return stripped.startswith(("/*", "*", "//"))


def to_single_precision(source: str) -> str:
    """Rewrite C source so that literals are ``float`` and math calls use ``<name>f``.

    Comment lines are left alone (they hold version numbers and documentation).
    """
    out = []
    for line in source.splitlines(keepends=True):
        if not _is_comment(line) and not line.lstrip().startswith("#"):
            line = _FLOAT_LITERAL.sub(r"\1f", line)
            line = _MATH_CALL.sub(lambda m: m.group(1) + "f(", line)
        out.append(line)
    return "".join(out)


_FUNCTION_DEFINITION = re.compile(
    r"^(?:static |CASADI_SYMBOL_EXPORT )?[\w\s\*]+?\b\w+\(([^()]*)\)\s*\{\s*$"
)


def mark_parameters_used(source: str) -> str:
    """After each one-line function definition header, add ``(void)p;`` for its parameters."""
    out = []
    for line in source.splitlines(keepends=True):
        out.append(line)
        m = _FUNCTION_DEFINITION.match(line)
        if not m or line.startswith((" ", "\t")):
            continue
        names = []
        for param in m.group(1).split(","):
            param = param.strip()
            if param and param != "void":
                names.append(re.findall(r"\w+", param)[-1])
        if names:
            out.append("  " + " ".join(f"(void){n};" for n in names) + "\n")
    return "".join(out)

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

3. ``-Wmissing-prototypes -Wconversion``: the helpers (``casadi_sq``,
``casadi_fmax``, ``casadi_copy``) become ``static``; the source includes its own header, so
every exported function has its prototype, and the three configuration queries get theirs;
a float used as a condition (``a7?x:0``, ``!a7``) is compared with 0 explicitly, which is the
same C semantics (NaN included) without the float-to-bool conversion that clang's
``-Wconversion`` refuses.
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

    Comment lines and preprocessor lines are left alone (they hold version numbers and
    documentation).

    Parameters
    ----------
    source : str
        C source.

    Returns
    -------
    str
        The rewritten source.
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
    """Add ``(void)p;`` for the parameters of each function after its definition line.

    Only one-line function definition headers at column 0 are marked.

    Parameters
    ----------
    source : str
        C source.

    Returns
    -------
    str
        The source with the marks.
    """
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


_HELPER_DEFINITION = re.compile(r"^((?:casadi_real|casadi_int|void|int) casadi_\w+\()",
                                re.MULTILINE)
_FLOAT_CONDITION = re.compile(r"\((a\d+)\?")
_FLOAT_NOT = re.compile(r"\(!(a\d+)\)")
_FLOAT_LOGIC = re.compile(r"\((a\d+)(&&|\|\|)(a\d+)\)")
_CONFIGURATION_MARK = "/* Configuration this file was compiled with */\n"


def strict_prototypes(source: str, header_name: str, prefix: str) -> str:
    """Make helpers static, include the own header, declare the configuration queries.

    Parameters
    ----------
    source : str
        C source written by ``casadi.CodeGenerator``.
    header_name : str
        The file name of this source's header (``msrm_control.h``).
    prefix : str
        CasADi's symbol prefix (``msrm_control_``).

    Returns
    -------
    str
        The source with static helpers, the header included after ``<math.h>`` and the
        prototypes of ``<prefix>_casadi_version``, ``_casadi_int_size`` and
        ``_casadi_real_size``.
    """
    source = _HELPER_DEFINITION.sub(r"static \1", source)
    include = f'#include "{header_name}" /* prototypes of the exported functions */\n'
    source = source.replace("#include <math.h>\n", "#include <math.h>\n" + include, 1)
    queries = (
        f"CASADI_SYMBOL_EXPORT void {prefix}_casadi_version(int* major, int* minor, int* patch);\n"
        f"CASADI_SYMBOL_EXPORT int {prefix}_casadi_int_size(void);\n"
        f"CASADI_SYMBOL_EXPORT int {prefix}_casadi_real_size(void);\n"
    )
    return source.replace(_CONFIGURATION_MARK, _CONFIGURATION_MARK + queries, 1)


def explicit_float_conditions(source: str) -> str:
    """Compare each float used as a condition with 0 explicitly.

    ``(a7?`` -> ``(a7!=0?``, ``(!a7)`` -> ``(a7==0)`` and ``(a7&&a8)`` ->
    ``(a7!=0&&a8!=0)`` (likewise ``||``) outside comments.

    Parameters
    ----------
    source : str
        C source.

    Returns
    -------
    str
        The rewritten source.
    """
    out = []
    for line in source.splitlines(keepends=True):
        if not _is_comment(line):
            line = _FLOAT_NOT.sub(r"(\1==0)", _FLOAT_CONDITION.sub(r"(\1!=0?", line))
            line = _FLOAT_LOGIC.sub(r"(\1!=0\2\3!=0)", line)
        out.append(line)
    return "".join(out)


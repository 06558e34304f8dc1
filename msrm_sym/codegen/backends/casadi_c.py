"""CasADi's C printer: the one place that calls ``casadi.CodeGenerator``, and the text passes
that make its output strict C (``codegen/c_passes.py``)."""

from __future__ import annotations

import tempfile
from collections.abc import Iterable
from pathlib import Path

import casadi as ca

from .. import c_passes

__all__ = ["render", "renamed", "work_sizes"]


def renamed(fn: ca.Function, symbol: str) -> ca.Function:
    """A copy of ``fn`` under the exported C name ``symbol``.

    The same graph; SX stays SX (with common subexpressions once), MX stays MX.

    Parameters
    ----------
    fn : casadi.Function
        The function to rename.
    symbol : str
        The exported C symbol (``msrm_<role>_<name>``).

    Returns
    -------
    casadi.Function
        ``fn`` named ``symbol``, with ``fn``'s input and output names.
    """
    args = fn.sx_in() if fn.is_a("SXFunction") else fn.mx_in()
    opts = {"cse": True} if fn.is_a("SXFunction") else {}
    return ca.Function(symbol, args, fn.call(args), fn.name_in(), fn.name_out(), opts)


def work_sizes(fn: ca.Function) -> dict:
    """Operation count and the work-array sizes a caller must allocate.

    The manifest entry of one function (CasADi's virtual machine's sizes).

    Parameters
    ----------
    fn : casadi.Function
        The generated function.

    Returns
    -------
    dict
        ``n_instructions``, ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w`` (ints).
    """
    return {
        "n_instructions": int(fn.n_instructions()),
        "sz_arg": int(fn.sz_arg()),
        "sz_res": int(fn.sz_res()),
        "sz_iw": int(fn.sz_iw()),
        "sz_w": int(fn.sz_w()),
    }


def render(stem: str, functions: Iterable[ca.Function], options: dict, *,
           text_passes: bool = True, single_precision: bool = False) -> tuple[str, str | None]:
    """The C of ``functions`` in one file ``<stem>.c``.

    Parameters
    ----------
    stem : str
        File name without suffix (the source includes ``<stem>.h`` when it has a header).
    functions : iterable of casadi.Function
        Added in order (their names are the C symbols, after ``options["prefix"]``'s file-level
        helpers).
    options : dict
        Options of ``casadi.CodeGenerator`` (``with_header``, ``casadi_real``, ``casadi_int``,
        ``prefix``).
    text_passes : bool, optional
        Apply the strict-C passes (unused-parameter marks, strict prototypes, explicit float
        conditions) that every committed and on-demand file gets (default True).
    single_precision : bool, optional
        Float literals and float math functions first (the firmware build).

    Returns
    -------
    source : str
        The C source after the passes.
    header : str or None
        CasADi's own header (``with_header``; read for its work-size macros), else None.
    """
    cg = ca.CodeGenerator(f"{stem}.c", options)
    for fn in functions:
        cg.add(fn)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(str(Path(tmp)) + "/")
        source = (Path(tmp) / f"{stem}.c").read_text()
        header_path = Path(tmp) / f"{stem}.h"
        header = header_path.read_text() if header_path.is_file() else None
    if single_precision:
        source = c_passes.to_single_precision(source)
    if text_passes:
        source = c_passes.mark_parameters_used(source)
        source = c_passes.strict_prototypes(source, f"{stem}.h", options.get("prefix", ""))
        source = c_passes.explicit_float_conditions(source)
    return source, header

"""Banners and per-function documentation for the generated C (SymForce-style headers)."""

from __future__ import annotations

from ..symbolic.spec import FunctionSpec, Port


def banner(role: str, description: str, source_hash: str, casadi_version: str,
           chart: str = "") -> str:
    """The comment at the top of every generated file.

    Parameters
    ----------
    role : str
        The role of the file (``"kinematics"``, ``"dynamics"``, ``"control"``).
    description : str
        What the build is (the backend's banner text).
    source_hash : str
        The source hash (``manifest.source_hash``); its first 16 characters are quoted.
    casadi_version : str
        The CasADi version that generated the code.
    chart : str, optional
        A line naming the chart (``generator.chart_line``); empty: none.

    Returns
    -------
    str
        The C comment, ending in a newline.
    """
    return (
        "/* SPDX-License-Identifier: MIT */\n"
        "/* ------------------------------------------------------------------------------\n"
        f" * GENERATED FILE - DO NOT EDIT. msrm_sym {role} functions,\n"
        f" * {description}.\n"
        + (f" * {chart}.\n" if chart else "")
        + " * Regenerate with `make codegen` (msrm_sym/codegen); edits here are lost.\n"
        f" * Source hash {source_hash[:16]}, CasADi {casadi_version}.\n"
        " *\n"
        " * Calling convention (CasADi): int f(const casadi_real** arg, casadi_real** res,\n"
        " *   casadi_int* iw, casadi_real* w, int mem); returns 0 on success. arg[k] points to\n"
        " *   input k, res[k] to output k, all dense; matrices are stored column-major.\n"
        " *   iw and w are work arrays of at least <F>_SZ_IW and <F>_SZ_W elements (0: may be\n"
        " *   NULL). No heap, no global state: reentrant and thread-safe.\n"
        " * ------------------------------------------------------------------------------ */\n"
    )


def _port_line(kind: str, k: int, port: Port) -> str:
    shape = "scalar" if not port.shape else "x".join(map(str, port.casadi_shape))
    line = f" *   {kind}[{k}] {port.name:<10} {shape:<7} [{port.unit}] {port.description}\n"
    if len(port.shape) == 2:
        rows = port.shape[0]
        line += (f" *          column-major: element (i, j) is {kind}[{k}][i + {rows}*j] "
                 f"(not a C [{port.shape[0]}][{port.shape[1]}] array)\n")
    return line


def _work_line(name: str, size: int, ctype: str) -> str:
    return f"{name} unused: pass NULL" if size == 0 else f"{name}: {ctype}[{size}]"


def _in_place_line(spec: FunctionSpec, pairs: set[tuple[int, int]]) -> str:
    same = [(i, j) for i, p in enumerate(spec.inputs) for j, r in enumerate(spec.outputs)
            if p.size == r.size and p.size > 1]
    allowed = [f"{spec.outputs[j].name} may be the memory of {spec.inputs[i].name}"
               for i, j in same if (i, j) in pairs]
    text = "; ".join(allowed) if allowed else "no output may overlap an input"
    if allowed:
        text += "; no other output may overlap an input"
    return f" * In place: {text} (checked on this code).\n"


def function_doc(spec: FunctionSpec, symbol: str, facts: dict, batch: int | None) -> str:
    """Doc block placed before a function's declaration in the header.

    Parameters
    ----------
    spec : FunctionSpec
        The function (description, equation, ports).
    symbol : str
        Its exported C symbol.
    facts : dict
        ``c_work`` (the work sizes of the generated C), ``arithmetic_operations``,
        ``n_instructions``, ``in_place`` (pairs (input, output) that may alias),
        ``null_inputs``/``null_outputs`` (whether NULL pointers are allowed), and optionally
        ``stack`` (the line of :func:`stack_text`).
    batch : int or None
        Items per call of the function's ``<symbol>_batch`` map; None or 0: no batch map.

    Returns
    -------
    str
        The C comment.
    """
    work = facts["c_work"]
    ctype = "casadi_real"
    null = []
    if facts["null_inputs"]:
        null.append("any input may be NULL (it reads as zeros)")
    if facts["null_outputs"]:
        null.append("any output may be NULL (it is not written)")
    lines = [
        "/* ------------------------------------------------------------------------------\n",
        f" * {symbol}\n",
        " *\n",
        f" * {spec.description} (paper: {spec.equation}).\n",
        " *\n",
        " * Inputs:\n",
        *[_port_line("arg", k, p) for k, p in enumerate(spec.inputs)],
        " * Outputs:\n",
        *[_port_line("res", k, p) for k, p in enumerate(spec.outputs)],
        f" * Operations: {facts['arithmetic_operations']} arithmetic ({facts['n_instructions']} "
        "CasADi instructions with inputs, outputs and constants).\n",
        f" * Work: arg needs {work['sz_arg']} pointers, res {work['sz_res']}; "
        f"{_work_line('iw', work['sz_iw'], 'casadi_int')}; {_work_line('w', work['sz_w'], ctype)};"
        " mem: pass 0 (checkout/release/incref/decref are no-ops: no memory objects).\n",
        f" * NULL: {'; '.join(null) if null else 'every pointer must be valid'}.\n",
        _in_place_line(spec, facts["in_place"]),
    ]
    if facts.get("stack"):
        lines.append(facts["stack"])
    if batch:
        lines.append(f" * {symbol}_batch: the same for {batch} items at once (below).\n")
    lines.append(
        " * ------------------------------------------------------------------------------ */\n"
    )
    return "".join(lines)


def stack_text(figures: dict, linker_symbol: str) -> str:
    """The header's stack line of one function.

    Parameters
    ----------
    figures : dict or None
        ``stack_record.figures_for`` of the file; ``{}`` or None: not measured for this code.
    linker_symbol : str
        The function's linker symbol (its key in ``figures["functions"]``).

    Returns
    -------
    str
        One comment line: the own frame and worst in-file call chain [B], or "not measured".
    """
    entry = figures.get("functions", {}).get(linker_symbol) if figures else None
    if not entry or entry["stack"] is None:
        return (" * Stack: not measured for this code (make firmware-check records it, make "
                "codegen quotes it).\n")
    chain = "unbounded" if entry["worst_stack"] is None else f"{entry['worst_stack']} B"
    flags = " ".join(f for f in figures["flags"] if f.startswith(("-mcpu", "-O")))
    return (f" * Stack ({figures['compiler']} {flags}, make firmware-check): own frame "
            f"{entry['stack']} B, worst in-file call chain {chain} (library calls such as "
            "sinf not included).\n")


def batch_doc(symbol: str, batch: int, work: dict) -> str:
    """Doc block of the ``<symbol>_batch`` map.

    Parameters
    ----------
    symbol : str
        The exported C symbol of the mapped function.
    batch : int
        Items per call.
    work : dict
        The map's work sizes: ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w``.

    Returns
    -------
    str
        The C comment.
    """
    return (
        "/* ------------------------------------------------------------------------------\n"
        f" * {symbol}_batch\n"
        " *\n"
        f" * {symbol} for {batch} items at once: every input and output is the horizontal\n"
        f" * concatenation of {batch} items (column-major).\n"
        f" * Work: arg needs {work['sz_arg']} pointers, res {work['sz_res']}; "
        f"{_work_line('iw', work['sz_iw'], 'casadi_int')}; "
        f"{_work_line('w', work['sz_w'], 'casadi_real')}; mem: pass 0.\n"
        " * ------------------------------------------------------------------------------ */\n"
    )


def port_macros(spec: FunctionSpec, symbol: str) -> str:
    """Upper-case index and size macros of every input and output.

    ``#define <SYMBOL>_IN_<NAME> k`` and ``#define <SYMBOL>_IN_<NAME>_SIZE n``, likewise
    ``_OUT_``.

    Parameters
    ----------
    spec : FunctionSpec
        The function (its ports).
    symbol : str
        Its exported C symbol.

    Returns
    -------
    str
        The macro lines.
    """
    up = symbol.upper()
    out = []
    for kind, ports in (("IN", spec.inputs), ("OUT", spec.outputs)):
        for k, port in enumerate(ports):
            name = port.name.upper()
            out.append(f"#define {up}_{kind}_{name} {k}\n")
            out.append(f"#define {up}_{kind}_{name}_SIZE {port.size}\n")
    return "".join(out)

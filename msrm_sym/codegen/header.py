"""Banners and per-function documentation for the generated C (SymForce-style headers)."""

from __future__ import annotations

import re

from ..symbolic.spec import FunctionSpec, Port

PRECISION_TEXT = {
    "host": "double precision (host build: casadi_real = double, casadi_int = long long)",
    "float": "single precision (firmware build: casadi_real = float, casadi_int = int; "
    "float literals and float math functions)",
}


def banner(role: str, precision: str, source_hash: str, casadi_version: str) -> str:
    """The comment at the top of every generated file."""
    return (
        "/* ------------------------------------------------------------------------------\n"
        f" * GENERATED FILE - DO NOT EDIT. msrm_sym {role} functions,\n"
        f" * {PRECISION_TEXT[precision]}.\n"
        " * Regenerate with `make codegen` (msrm_sym/codegen); edits here are lost.\n"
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
    return f" *   {kind}[{k}] {port.name:<10} {shape:<7} [{port.unit}] {port.description}\n"


def function_doc(spec: FunctionSpec, symbol: str, work: dict, batch: int | None) -> str:
    """Doc block placed before a function's declaration in the header."""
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
        f" * Operations: {work['n_instructions']}. Work: SZ_ARG {work['sz_arg']}, SZ_RES "
        f"{work['sz_res']}, SZ_IW {work['sz_iw']}, SZ_W {work['sz_w']}.\n",
    ]
    if batch:
        lines.append(
            f" * {symbol}_batch evaluates {batch} items: every input and output is the\n"
            f" *   horizontal concatenation of {batch} items (column-major).\n"
        )
    lines.append(
        " * ------------------------------------------------------------------------------ */\n"
    )
    return "".join(lines)


def port_macros(spec: FunctionSpec, symbol: str) -> str:
    """Upper-case index and size macros of every input and output."""
    up = symbol.upper()
    out = []
    for kind, ports in (("IN", spec.inputs), ("OUT", spec.outputs)):
        for k, port in enumerate(ports):
            name = port.name.upper()
            out.append(f"#define {up}_{kind}_{name} {k}\n")
            out.append(f"#define {up}_{kind}_{name}_SIZE {port.size}\n")
    return "".join(out)


def document_header(casadi_header: str, docs: dict[str, str], macros: dict[str, str]) -> str:
    """Insert each doc block before the function's declaration and its macros after the
    CasADi work-size macros (``<symbol>_SZ_W``)."""
    out = []
    for line in casadi_header.splitlines(keepends=True):
        m = re.match(r"int (\w+)\(const casadi_real\*\* arg", line)
        if m and m.group(1) in docs:
            out.append(docs[m.group(1)])
        out.append(line)
        m = re.match(r"#define (\w+)_SZ_W \d+", line)
        if m and m.group(1) in macros:
            up = m.group(1).upper()
            for suffix in ("ARG", "RES", "IW", "W"):
                out.append(f"#define {up}_SZ_{suffix} {m.group(1)}_SZ_{suffix}\n")
            out.append(macros[m.group(1)])
    return "".join(out)

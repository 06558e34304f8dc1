"""Facts about a generated function read from the code itself, so that its header states the
truth: the work sizes the C actually uses, the arithmetic operation count, and
which outputs may share memory with which inputs.

The work sizes of a CasADi Function (``fn.sz_w()``) are those of CasADi's virtual machine; the
generated SX code keeps its temporaries in local variables and needs only what its own
``<symbol>_SZ_*`` macros say (``w`` is often unused). The header quotes those macros.

In-place: the SX code is straight-line; output j may overwrite input i when every read of
``arg[i]`` comes before the first write of ``res[j]`` in the function body. That is checked on
the text of the body, so the promise holds for exactly the code that ships.
"""

from __future__ import annotations

import re

import casadi as ca

#: Instructions that move data rather than compute (inputs, outputs, constants).
_NON_ARITHMETIC = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}


def arithmetic_operations(fn: ca.Function) -> int:
    """Number of arithmetic instructions of an SX Function.

    CasADi's ``n_instructions`` minus the inputs, outputs, constants and parameters it also
    counts; for a function that is not SX, ``n_instructions`` itself.

    Parameters
    ----------
    fn : casadi.Function
        The generated function.

    Returns
    -------
    int
        The count.
    """
    if not fn.is_a("SXFunction"):
        return int(fn.n_instructions())
    return sum(1 for k in range(fn.n_instructions()) if fn.instruction_id(k) not in
               _NON_ARITHMETIC)


def c_work_sizes(casadi_header: str, symbol: str) -> dict:
    """The work sizes from the ``<symbol>_SZ_*`` macros of CasADi's header.

    Parameters
    ----------
    casadi_header : str
        The text of the header CasADi generated with the source.
    symbol : str
        The exported C symbol of the function.

    Returns
    -------
    dict
        ``sz_arg``, ``sz_res``, ``sz_iw``, ``sz_w`` (ints).

    Raises
    ------
    ValueError
        If one of the four macros is missing.
    """
    out = {}
    for key in ("ARG", "RES", "IW", "W"):
        m = re.search(rf"^#define {re.escape(symbol)}_SZ_{key} (\d+)$", casadi_header, re.M)
        if m is None:
            raise ValueError(f"no {symbol}_SZ_{key} in the generated header")
        out[f"sz_{key.lower()}"] = int(m.group(1))
    return out


def _body(source: str, symbol: str) -> str:
    """The body of the internal function that exported ``symbol`` calls."""
    wrapper = re.search(rf"int {re.escape(symbol)}\(const casadi_real\*\* arg.*?\{{(.*?)\n}}",
                        source, re.S)
    if wrapper is None:
        raise ValueError(f"no definition of {symbol} in the generated source")
    inner = re.search(r"return (casadi_f\d+)\(", wrapper.group(1))
    if inner is None:
        return wrapper.group(1)
    body = re.search(rf"static int {inner.group(1)}\(const casadi_real\*\* arg.*?\{{(.*?)\n}}",
                     source, re.S)
    if body is None:
        raise ValueError(f"no body of {inner.group(1)} in the generated source")
    return body.group(1)


def in_place_pairs(source: str, symbol: str, n_in: int, n_out: int) -> set[tuple[int, int]]:
    """The pairs ``(input i, output j)`` where ``res[j]`` may be ``arg[i]``'s memory.

    A pair qualifies when every line of the function body that reads ``arg[i]`` comes before
    the first line that writes ``res[j]``.

    Parameters
    ----------
    source : str
        The generated C source.
    symbol : str
        The exported C symbol of the function.
    n_in : int
        Number of inputs.
    n_out : int
        Number of outputs.

    Returns
    -------
    set of tuple of int
        The pairs (i, j).

    Raises
    ------
    ValueError
        If the source has no definition of ``symbol`` or of the function it calls.
    """
    lines = _body(source, symbol).splitlines()
    last_read = {i: -1 for i in range(n_in)}
    first_write = {j: len(lines) for j in range(n_out)}
    for k, line in enumerate(lines):
        for i in map(int, re.findall(r"arg\[(\d+)\]", line)):
            last_read[i] = k
        for j in map(int, re.findall(r"res\[(\d+)\]\[", line)):
            first_write[j] = min(first_write[j], k)
    return {(i, j) for i in range(n_in) for j in range(n_out) if last_read[i] < first_write[j]}


def null_pointers_allowed(source: str, symbol: str) -> tuple[bool, bool]:
    """Whether the function's inputs and outputs may be NULL pointers.

    Inputs may when every read of an input is guarded (``arg[i]? ... : 0``, a NULL input reads
    as zeros), outputs when every write of an output is (``if (res[j]!=0)``).

    Parameters
    ----------
    source : str
        The generated C source.
    symbol : str
        The exported C symbol of the function.

    Returns
    -------
    inputs : bool
        Every input may be NULL.
    outputs : bool
        Every output may be NULL.

    Raises
    ------
    ValueError
        If the source has no definition of ``symbol`` or of the function it calls.
    """
    inputs = outputs = True
    for line in _body(source, symbol).splitlines():
        for i in re.findall(r"arg\[(\d+)\]\[", line):
            inputs &= f"arg[{i}]? arg[{i}][" in line
        for j in re.findall(r"res\[(\d+)\]\[", line):
            outputs &= f"if (res[{j}]!=0) res[{j}][" in line
    return inputs, outputs

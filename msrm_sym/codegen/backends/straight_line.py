"""Straight-line C from CasADi's SX instruction list, one local value per instruction, with the
discarded branches of ``if_else`` skipped.

CasADi's own C of an SX function evaluates every instruction, both branches of each
``if_else`` included, through a work array that its register allocation reuses. This emitter
writes the same instructions in the same order, each result its own local (SSA: the compiler
keeps them in registers instead of a reused array), evaluates sin and cos of one value
together, and moves the values that only one branch of a select keeps into a block that runs
only when the select keeps them (:func:`guards`). Every kept value is the same IEEE operation
on the same operands as in CasADi's code (build with ``-ffp-contract=off``, as
artifacts/build.py does), except sin and cos: every one, paired or alone, is the dialect's
``sincos`` (sincos.py's polynomial in both dialects, so the two dialects keep each other's
bits, and libm's to its error bound).

Two dialects use it: one value per local (codegen/backends/predicated.py, the fused engine's
chunks) and one vector of plants per local (codegen/backends/lanes.py, studies). Written here
because no library emits C from CasADi's instruction list with skipped branches: CasADi's
``if_else(..., short_circuit=True)`` exists only for MX, as calls of separate functions.
"""

from __future__ import annotations

import dataclasses
import platform
from collections.abc import Callable

import casadi as ca

__all__ = ["EMITTER_OPTIONS", "INLINE_MIN_MAX", "SIGN_C", "Dialect", "guards", "min_max",
           "operand_writers", "sin_cos_pairs", "straight_line_body", "with_cse"]

#: CasADi's libm operations: unary and binary, by the C function that evaluates them
#: (msrm_sign is CasADi's sign: -1, 1, or x itself for 0 and NaN; :data:`SIGN_C`).
LIBM_UNARY = {
    ca.OP_SQRT: "sqrt", ca.OP_SIN: "sin", ca.OP_COS: "cos", ca.OP_TAN: "tan",
    ca.OP_ASIN: "asin", ca.OP_ACOS: "acos", ca.OP_ATAN: "atan", ca.OP_SINH: "sinh",
    ca.OP_COSH: "cosh", ca.OP_TANH: "tanh", ca.OP_ASINH: "asinh", ca.OP_ACOSH: "acosh",
    ca.OP_ATANH: "atanh", ca.OP_EXP: "exp", ca.OP_EXPM1: "expm1", ca.OP_LOG: "log",
    ca.OP_LOG1P: "log1p", ca.OP_FABS: "fabs", ca.OP_FLOOR: "floor", ca.OP_CEIL: "ceil",
    ca.OP_ERF: "erf", ca.OP_SIGN: "msrm_sign",
}
LIBM_BINARY = {ca.OP_FMAX: "fmax", ca.OP_FMIN: "fmin", ca.OP_POW: "pow",
               ca.OP_CONSTPOW: "pow", ca.OP_ATAN2: "atan2", ca.OP_FMOD: "fmod",
               ca.OP_COPYSIGN: "copysign"}

#: Whether fmax and fmin are written inline (a dialect's ``binary`` entries for them) rather
#: than called per value: on x86-64, where CasADi's interpreter computes fmax(x, y) as y if
#: x < y or x is NaN, else x (so a tie of +0 and -0 gives x), fmin as y if y < x or x is
#: NaN, else x: what GCC makes of C's fmax and fmin there, unlike glibc's own functions,
#: which return y on that tie. Elsewhere (aarch64's fmaxnm orders -0 below +0) the call
#: stays. The operation tests compare both forms with the interpreter, ties of signed zeros
#: and NaNs included. Inline, a batched paper tick runs in 0.84x the time (its 22
#: saturations were 176 function calls per group of 8 plants).
INLINE_MIN_MAX = platform.machine().lower() in ("x86_64", "amd64")
#: What the emitted C depends on beyond its sources: part of the cache keys of its entries.
EMITTER_OPTIONS = "inline-min-max" if INLINE_MIN_MAX else "libm-min-max"
#: CasADi's sign (LIBM_UNARY's msrm_sign) in C, for a dialect's header.
SIGN_C = "static inline double msrm_sign(double x) { return x < 0 ? -1 : (x > 0 ? 1 : x); }\n"


def min_max(select: Callable[[str, str, str], str], either: str) -> dict[int, str]:
    """A dialect's ``binary`` templates of fmax and fmin that match the interpreter.

    Inline forms (:data:`INLINE_MIN_MAX`) of fmax(a, b): b if a < b or a is NaN, else a; and of
    fmin(a, b): b if b < a or a is NaN, else a.

    Parameters
    ----------
    select : callable
        ``select(mask, then, otherwise)`` -> the dialect's C expression that is ``then`` where
        the C condition ``mask`` holds, else ``otherwise``.
    either : str
        The dialect's C operator of "or" on masks (``"||"``, ``"|"``).

    Returns
    -------
    dict of int to str
        CasADi operation (``OP_FMAX``, ``OP_FMIN``) -> expression template of ``{a}``, ``{b}``;
        empty where the libm call stays.
    """
    if not INLINE_MIN_MAX:
        return {}
    a_is_nan = "({a} != {a})"
    return {ca.OP_FMAX: select(f"({{a}} < {{b}}) {either} {a_is_nan}", "{b}", "{a}"),
            ca.OP_FMIN: select(f"({{b}} < {{a}}) {either} {a_is_nan}", "{b}", "{a}")}


@dataclasses.dataclass(frozen=True)
class Dialect:
    """How one kind of local value is written in C.

    Parameters
    ----------
    value_type : str
        C type of a local value (``"double"``, the vector type ``"V"``).
    zero : str
        C expression of that type's zero (``"0.0"``, ``"Z"``).
    binary : dict of int to str
        CasADi operation -> expression template of operands ``{a}``, ``{b}``.
    unary : dict of int to str
        CasADi operation -> expression template of operand ``{a}``.
    libm : callable
        ``libm(name, operands, v)``: the statement that sets the declared ``v`` to a libm
        function (:data:`LIBM_UNARY`, :data:`LIBM_BINARY`; sin and cos go to ``sincos``) of
        the operands.
    sincos : callable
        ``sincos(a, s, c)``: the statement setting ``s`` and ``c`` to sin and cos of ``a``
        (every sin and cos of a function, paired or alone).
    load : callable
        ``load(v, i, j)``: the declaration of ``v`` as entry ``j`` of input ``i``.
    store : callable
        ``store(i, j, a)``: the statement writing ``a`` to entry ``j`` of output ``i`` (when
        wanted).
    const : callable
        ``const(x)``: a constant ``x`` (float) as C.
    test : callable
        ``test(c)``: the C condition that a guarded block of truth value ``c`` runs under.
    """

    value_type: str
    zero: str
    binary: dict[int, str]
    unary: dict[int, str]
    libm: Callable[[str, list[str], str], str]
    sincos: Callable[[str, str, str], str]
    load: Callable[[str, int, int], str]
    store: Callable[[int, int, str], str]
    const: Callable[[float], str]
    test: Callable[[str], str]


def c_double(value: float) -> str:
    """A double constant as C (repr's round trip; inf and NaN by name)."""
    text = repr(float(value))
    return {"inf": "INFINITY", "-inf": "-INFINITY", "nan": "NAN"}.get(text, text)


def with_cse(fn: ca.Function) -> ca.Function:
    """``fn`` expanded to SX with common subexpressions once.

    The same operations on the same values (bit-identical), which separate functions of the
    scalar code cannot share.

    Parameters
    ----------
    fn : casadi.Function
        An SX function, or an MX function (expanded first).

    Returns
    -------
    casadi.Function
        The SX function of the same name, inputs and outputs, with CSE applied.
    """
    sx = fn.expand() if fn.is_a("MXFunction") else fn
    return ca.Function(sx.name(), sx.sx_in(), sx.call(sx.sx_in()), {"cse": True})


def operand_writers(sx: ca.Function) -> list[tuple[int, ...]]:
    """For each instruction, the instructions that computed its operands.

    The last writer of each work slot it reads (empty for inputs and constants): the value
    graph that work slots, reused by CasADi's register allocation, hide.

    Parameters
    ----------
    sx : casadi.Function
        An SX function.

    Returns
    -------
    list of tuple of int
        Entry k: the instruction numbers of instruction k's operands, in operand order.
    """
    written: dict[int, int] = {}  # work slot -> instruction that last wrote it
    out = []
    for k in range(sx.n_instructions()):
        op = sx.instruction_id(k)
        out.append(() if op in (ca.OP_INPUT, ca.OP_CONST) else
                   tuple(written[slot] for slot in sx.instruction_input(k)))
        if op != ca.OP_OUTPUT:
            for slot in sx.instruction_output(k):
                written[slot] = k
    return out


def sin_cos_pairs(sx: ca.Function, writers: list[tuple[int, ...]]
                  ) -> tuple[dict[int, int], dict[int, int]]:
    """Instructions taking sin and cos of the same value, in pairs.

    Each pair is evaluated in one statement, the dialect's ``sincos``: one range reduction
    and both polynomials (codegen/backends/sincos.py), for about the price of one of them.

    Parameters
    ----------
    sx : casadi.Function
        An SX function.
    writers : list of tuple of int
        The operands' instructions, :func:`operand_writers` of ``sx``.

    Returns
    -------
    firsts : dict of int to int
        {first instruction of a pair: pair number}.
    laters : dict of int to int
        {second instruction of a pair: pair number}.
    """
    waiting: dict[tuple, int] = {}  # (op, operand's writer) -> instruction not yet paired
    firsts: dict[int, int] = {}
    laters: dict[int, int] = {}
    for k in range(sx.n_instructions()):
        op = sx.instruction_id(k)
        if op in (ca.OP_SIN, ca.OP_COS):
            other = ca.OP_COS if op == ca.OP_SIN else ca.OP_SIN
            first = waiting.pop((other, writers[k][0]), None)
            if first is None:
                waiting.setdefault((op, writers[k][0]), k)
            else:
                firsts[first] = laters[k] = len(laters)
    return firsts, laters


def guards(sx: ca.Function, writers: list[tuple[int, ...]] | None = None) -> dict[int, int]:
    """Instructions whose value reaches the outputs only under one condition.

    That is, only as the value operand of ``if_else_zero(c, .)`` of one condition c, computed
    before the instruction.

    CasADi's SX evaluates both branches of an ``if_else``; :func:`straight_line_body` runs
    the values guarded by c in blocks that are skipped when c is 0 (in every lane: the select
    discards them then): on the paper tick the arc functions' closed forms at the safe
    argument, discarded while |theta| < 1 (among them 10 of 21 sin/cos pairs per tick), or
    their series beyond. Each output keeps its bits.

    Parameters
    ----------
    sx : casadi.Function
        An SX function.
    writers : list of tuple of int, optional
        :func:`operand_writers` of ``sx``; computed when not given.

    Returns
    -------
    dict of int to int
        {instruction: the instruction that computed its condition c}.
    """
    n = sx.n_instructions()
    writers = operand_writers(sx) if writers is None else writers
    users: dict[int, list[tuple[int, int]]] = {}  # instruction -> (user, operand position)
    for k in range(n):
        for pos, w in enumerate(writers[k]):
            users.setdefault(w, []).append((k, pos))
    guard: dict[int, int | None] = {}
    for k in reversed(range(n)):
        if sx.instruction_id(k) == ca.OP_OUTPUT or k not in users:
            guard[k] = None
            continue
        found: set = set()
        for u, pos in users[k]:
            if sx.instruction_id(u) == ca.OP_IF_ELSE_ZERO and pos == 1:
                found.add(writers[u][0])
            else:
                found.add(guard.get(u))
        g = found.pop() if len(found) == 1 else None
        guard[k] = g if g is not None and g < k else None
    return {k: g for k, g in guard.items() if g is not None}


def straight_line_body(sx: ca.Function, dialect: Dialect, what: str) -> list[str]:
    """The C statements of an SX function in one dialect.

    Every instruction in CasADi's order, the guarded ones (:func:`guards`) in blocks under
    ``dialect.test``.

    Parameters
    ----------
    sx : casadi.Function
        An SX function, CSE applied (:func:`with_cse`).
    dialect : Dialect
        How its local values are written.
    what : str
        Names the function in errors.

    Returns
    -------
    list of str
        The statements, one per line (those of a guarded block indented by two spaces).

    Raises
    ------
    NotImplementedError
        For a CasADi operation the dialect does not translate (the message names it).
    """
    op_names = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}
    writers = operand_writers(sx)
    firsts, laters = sin_cos_pairs(sx, writers)
    guarded = guards(sx, writers)
    value_of: dict[int, str] = {}  # instruction -> the local value holding its result
    seconds = {pair: k for k, pair in laters.items()}
    firsts_of = {pair: k for k, pair in firsts.items()}
    T, zero = dialect.value_type, dialect.zero

    def arg(i: int) -> str:  # the local value of operand i of the instruction at hand
        return value_of[operands[i]]

    body: list[str] = []
    pending: dict[int, list[str]] = {}  # guard -> the deferred assignments of its block
    member_of: dict[int, int] = {}  # deferred instruction -> its guard

    def flush(instructions) -> None:
        """Emit, before what comes next, the block of every pending value among these."""
        for w in instructions:
            g = member_of.get(w)
            if g is None or g not in pending:
                continue
            flush([g])  # the condition itself may wait in a block of its own
            lines_g = pending.pop(g)
            body.append(f"if ({dialect.test(value_of[g])}) {{")
            body.extend("  " + line for line in lines_g)
            body.append("}")

    def emit(k: int, g: int | None, statement: str) -> None:
        """A statement that sets a declared value: now, or in the block of guard g."""
        if g is None:
            body.append(statement)
        else:
            pending.setdefault(g, []).append(statement)
            member_of[k] = g

    for k in range(sx.n_instructions()):
        op = sx.instruction_id(k)
        ins, outs = sx.instruction_input(k), sx.instruction_output(k)
        v = f"v{k}"
        operands = writers[k]
        g = guarded.get(k)
        if k in laters:  # the other of a pair: computed at the first
            value_of[k] = f"ps{laters[k]}" if op == ca.OP_SIN else f"pc{laters[k]}"
            if firsts_of[laters[k]] in member_of:
                member_of[k] = member_of[firsts_of[laters[k]]]
            continue
        deferrable = g is not None and (
            op in dialect.binary or op in dialect.unary or op in LIBM_UNARY
            or op in LIBM_BINARY or (k in firsts and guarded.get(seconds[firsts[k]]) == g))
        if deferrable:
            flush([g])  # its condition is computed before the block that tests it
            # every operand of a deferred value is a value of the same block or computed
            # before; values of another guard's block are emitted first
            flush([w for w in operands if member_of.get(w) != g])
        else:
            flush(operands)
            g = None
        if k in firsts:  # sin and cos of one value in one statement, now
            pair = firsts[k]
            body.append(f"{T} ps{pair} = {zero}, pc{pair} = {zero};")
            emit(k, g, dialect.sincos(arg(0), f"ps{pair}", f"pc{pair}"))
            value_of[k] = f"ps{pair}" if op == ca.OP_SIN else f"pc{pair}"
            continue
        if op in (ca.OP_SIN, ca.OP_COS):  # alone: the pair's statement, the other unused
            other = f"{v}_unused"
            body.append(f"{T} {v} = {zero}, {other} = {zero};")
            emit(k, g, dialect.sincos(arg(0), *((v, other) if op == ca.OP_SIN else (other, v))))
            value_of[k] = v
            continue
        if op == ca.OP_CONST:
            expr = dialect.const(sx.instruction_constant(k))
        elif op == ca.OP_INPUT:
            body.append(dialect.load(v, ins[0], ins[1]))
            value_of[k] = v
            continue
        elif op == ca.OP_OUTPUT:
            body.append(dialect.store(outs[0], outs[1], arg(0)))
            continue
        elif op == ca.OP_ASSIGN:
            value_of[k] = arg(0)
            if operands and operands[0] in member_of:
                member_of[k] = member_of[operands[0]]
            continue
        elif op in dialect.binary:
            expr = dialect.binary[op].format(a=arg(0), b=arg(1))
        elif op in dialect.unary:
            expr = dialect.unary[op].format(a=arg(0))
        elif op in LIBM_UNARY or op in LIBM_BINARY:
            name = LIBM_UNARY[op] if op in LIBM_UNARY else LIBM_BINARY[op]
            body.append(f"{T} {v} = {zero};")
            emit(k, g, dialect.libm(name, [arg(i) for i in range(len(operands))], v))
            value_of[k] = v
            continue
        else:
            raise NotImplementedError(
                f"{what}: CasADi operation {op_names.get(op, op)} has no translation")
        if g is None:
            body.append(f"const {T} {v} = {expr};")
        else:
            body.append(f"{T} {v} = {zero};")
            emit(k, g, f"{v} = {expr};")
        value_of[k] = v
    flush(list(member_of))
    return body

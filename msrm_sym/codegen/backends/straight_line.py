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
chunks) and one vector of plants per local (codegen/backends/lanes.py, studies).

A :class:`Speculation` writes a second, faster form of the same function: the guard
conditions it names (comparisons such as the arc functions' regime tests, symbolic/smooth.py
``SERIES_REGIME``, and conditions of run-constant inputs such as the step's 0/1 flags at
given values) take the truth value it assumes as constants, so the compiler drops the blocks
they skip and the tests of the blocks they run, and the code is straight-line again; each
such condition is still computed and compared with its assumption, and the function returns
1 when one differs (a *miss*), and the caller then runs the next form for that call: a
speculative form that assumes less (:func:`tick_forms` takes a sequence of speculations),
else the full form. Where no condition differs every kept value is the same operation on the
same operands as in the full form, so the outputs are its bits. Only truth-valued
conditions (comparisons, logic) are speculated: their values are exactly 1.0 or 0.0, so the
constant is their value.

A tick in a loop of ticks reads one changing input, the state, and inputs that stay the same
over the call (parameters, gains, options). Its instructions that depend on no state are the
call's constants (:class:`CallConstants`): computed once per call, before the loop, by a
function of their own, and read by every tick from an array (the same operations on the same
operands, so the same bits; the compiler cannot hoist them out of a loop of calls of a tick
it does not inline). On the paper's geometry chunk these are about 300 of its 8,900
operations, 21 of them divisions (the time saved: benchmarks/README.md, "Call constants and
one call per run").

Written here because no library emits C from CasADi's instruction list with skipped
branches: CasADi's ``if_else(..., short_circuit=True)`` exists only for MX, as calls of
separate functions.
"""

from __future__ import annotations

import dataclasses
import platform
from collections.abc import Callable, Sequence
from typing import NamedTuple

import casadi as ca
import numpy as np

__all__ = ["EMITTER_OPTIONS", "INLINE_MIN_MAX", "SIGN_C", "CallConstants", "Dialect",
           "InstructionGraph", "Speculation", "TickForms", "c_function", "call_constants",
           "guards", "instruction_graph", "min_max", "operand_writers", "sin_cos_pairs",
           "speculated_conditions", "straight_line_body", "tick_call", "tick_forms",
           "with_cse"]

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
#: and NaNs included. Inline, a batched paper tick's 22 saturations are no longer 176
#: function calls per group of 8 plants (benchmarks/README.md, "Third round").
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
    miss : callable
        ``miss(c, truth)``: the statement that sets the local ``int miss`` to 1 when the
        truth value ``c`` is not ``truth`` (in any lane), for a :class:`Speculation`.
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
    miss: Callable[[str, bool], str]


#: The comparison operators a :class:`Speculation` names, by CasADi operation.
_COMPARISONS = {"<": ca.OP_LT, "<=": ca.OP_LE}
#: Operations whose value is a truth value, exactly 1.0 or 0.0: what may be speculated.
_TRUTH_VALUED = frozenset({ca.OP_LT, ca.OP_LE, ca.OP_EQ, ca.OP_NE, ca.OP_NOT, ca.OP_AND,
                           ca.OP_OR})


@dataclasses.dataclass(frozen=True)
class Speculation:
    """What a speculative form of a function assumes (module doc).

    Guard conditions, by their comparison or by the run-constant inputs they read, and the
    truth value each is assumed to have.

    Parameters
    ----------
    comparisons : tuple of (str, float or None, float or None, bool)
        ``(operator, left, right, truth)``: a guard condition ``left operator right``
        (operator ``"<"`` or ``"<="``) with one operand the constant given and the other,
        given as None, not a constant, is assumed to have truth value ``truth``. Matching is
        by the comparison alone: a condition the model did not mean only costs a miss where
        it does not hold, never a wrong value.
    inputs : tuple of (str, tuple of (int, float))
        ``(input name, ((entry, value), ...))``: entries of inputs that are constant over a
        call (the step's flags), at assumed values. Every truth-valued instruction that
        depends on these entries and no other input (a guard condition, or a flag's test
        that a condition or a product reads) is assumed to have its value there (CasADi's
        interpreter computes it).
    """

    comparisons: tuple[tuple[str, float | None, float | None, bool], ...] = ()
    inputs: tuple[tuple[str, tuple[tuple[int, float], ...]], ...] = ()

    def __post_init__(self) -> None:
        for op, left, right, truth in self.comparisons:
            if op not in _COMPARISONS or (left is None) == (right is None) \
                    or not isinstance(truth, bool):
                raise ValueError(f"Speculation: each comparison is (one of "
                                 f"{list(_COMPARISONS)}, a constant or None, None or a "
                                 f"constant, a bool), got {(op, left, right, truth)!r}")
        for name, entries in self.inputs:
            if not isinstance(name, str) or not all(
                    isinstance(k, int) and k >= 0 and isinstance(v, float) for k, v in entries):
                raise ValueError(f"Speculation: each input is (its name, ((entry >= 0, float "
                                 f"value), ...)), got {(name, entries)!r}")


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
    return ca.Function(sx.name(), sx.sx_in(), sx.call(sx.sx_in()), sx.name_in(),
                       sx.name_out(), {"cse": True})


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


@dataclasses.dataclass(frozen=True)
class InstructionGraph:
    """What the emitters read from an SX function's instruction list, found once.

    Parameters
    ----------
    writers : list of tuple of int
        :func:`operand_writers`.
    guarded : dict of int to int
        :func:`guards`.
    firsts, laters : dict of int to int
        :func:`sin_cos_pairs`.
    """

    writers: list[tuple[int, ...]]
    guarded: dict[int, int]
    firsts: dict[int, int]
    laters: dict[int, int]


def instruction_graph(sx: ca.Function) -> InstructionGraph:
    """The operands, guards and sin/cos pairs of ``sx``'s instructions.

    Parameters
    ----------
    sx : casadi.Function
        An SX function.

    Returns
    -------
    InstructionGraph
    """
    writers = operand_writers(sx)
    firsts, laters = sin_cos_pairs(sx, writers)
    return InstructionGraph(writers, guards(sx, writers), firsts, laters)


@dataclasses.dataclass(frozen=True)
class CallConstants:
    """The instructions of a tick that depend on no state: computed once per call.

    Parameters
    ----------
    computed : frozenset of int
        Every instruction (no input, constant or output) whose value depends on no entry
        of the state input (input 0): the call's constants.
    slots : dict of int to int
        Those that an instruction of the tick reads: instruction -> its index in the
        constants array.
    """

    computed: frozenset[int]
    slots: dict[int, int]

    @property
    def size(self) -> int:
        """Entries of the constants array (at least 1: C has no empty arrays)."""
        return max(1, len(self.slots))


def call_constants(sx: ca.Function, graph: InstructionGraph | None = None) -> CallConstants:
    """The instructions of tick ``sx`` that depend on no entry of its state (input 0).

    In a loop of ticks only input 0 changes from tick to tick (module doc).

    Parameters
    ----------
    sx : casadi.Function
        The tick, CSE applied (:func:`with_cse`).
    graph : InstructionGraph, optional
        :func:`instruction_graph` of ``sx``; found when not given.

    Returns
    -------
    CallConstants
    """
    writers = (instruction_graph(sx) if graph is None else graph).writers
    varies = _depends_on(sx, writers, lambda port, entry: port == 0)
    computed = {k for k in range(sx.n_instructions()) if not varies[k]
                and sx.instruction_id(k) not in (ca.OP_INPUT, ca.OP_CONST, ca.OP_OUTPUT)}
    read = sorted({w for k in range(sx.n_instructions()) if k not in computed
                   for w in writers[k]} & computed)
    return CallConstants(frozenset(computed), {k: j for j, k in enumerate(read)})


def _depends_on(sx: ca.Function, writers: list[tuple[int, ...]],
                reads: Callable[[int, int], bool]) -> list[bool]:
    """For each instruction of ``sx``, whether its value depends on an input entry (port,
    entry) for which ``reads`` holds: one pass in instruction order."""
    out: list[bool] = []
    for k in range(sx.n_instructions()):
        if sx.instruction_id(k) == ca.OP_INPUT:
            out.append(reads(*sx.instruction_input(k)[:2]))
        else:
            out.append(any(out[w] for w in writers[k]))
    return out


def speculated_conditions(sx: ca.Function, speculation: Speculation | None,
                          graph: InstructionGraph | None = None) -> dict[int, bool]:
    """The conditions of ``sx`` that ``speculation`` assumes, with their truth values.

    Parameters
    ----------
    sx : casadi.Function
        An SX function; :attr:`Speculation.inputs` name its inputs (``sx.name_in()``).
    speculation : Speculation or None
        What to assume; None: nothing.
    graph : InstructionGraph, optional
        :func:`instruction_graph` of ``sx``; found when not given.

    Returns
    -------
    dict of int to bool
        {instruction: its assumed truth value}: the guard conditions (:func:`guards`) that
        match a comparison, and every truth-valued instruction of the assumed inputs alone.

    Raises
    ------
    ValueError
        For an input ``speculation`` names that ``sx`` does not have, or an entry beyond it.
    """
    if speculation is None:
        return {}
    graph = instruction_graph(sx) if graph is None else graph
    writers = graph.writers
    conditions = sorted(g for g in set(graph.guarded.values())
                        if sx.instruction_id(g) in _TRUTH_VALUED)
    wanted = {(_COMPARISONS[op], left, right): truth
              for op, left, right, truth in speculation.comparisons}

    def constant(k: int) -> float | None:
        return (float(sx.instruction_constant(k)) if sx.instruction_id(k) == ca.OP_CONST
                else None)

    found: dict[int, bool] = {}
    for g in conditions:
        op = sx.instruction_id(g)
        if op in _COMPARISONS.values():
            left, right = (constant(w) for w in writers[g])
            if (left is None) != (right is None) and (op, left, right) in wanted:
                found[g] = wanted[(op, left, right)]
    if speculation.inputs:
        found.update(_run_constant_conditions(sx, speculation, writers))
    return found


def _run_constant_conditions(sx: ca.Function, speculation: Speculation,
                             writers: list[tuple[int, ...]]) -> dict[int, bool]:
    """The truth-valued instructions of ``sx`` that depend on the assumed input entries
    alone, with their truth there (CasADi's interpreter evaluates them)."""
    names = sx.name_in()
    assumed = {}
    for name, entries in speculation.inputs:
        if name not in names:
            raise ValueError(f"Speculation: {sx.name()} has no input {name!r} (it has "
                             f"{names})")
        port = names.index(name)
        for k, value in entries:
            if k >= sx.nnz_in(port):
                raise ValueError(f"Speculation: input {name!r} of {sx.name()} has "
                                 f"{sx.nnz_in(port)} entries, not entry {k}")
            assumed[(port, k)] = value
    other = _depends_on(sx, writers, lambda port, entry: (port, entry) not in assumed)
    chosen = [k for k in range(sx.n_instructions())
              if sx.instruction_id(k) in _TRUTH_VALUED and not other[k]]
    if not chosen:
        return {}
    values = [np.zeros(sx.nnz_in(i)) for i in range(sx.n_in())]
    for (port, k), value in assumed.items():
        values[port][k] = value
    nodes = sx.instructions_sx()
    at = ca.Function("conditions", sx.sx_in(), [ca.vertcat(*(nodes[g] for g in chosen))])
    truth = np.asarray(at(*values)).ravel() != 0
    return {g: bool(t) for g, t in zip(chosen, truth)}


def tick_call(full: str, fast: Sequence[str], args: str) -> str:
    """The C statement that runs one tick inside a loop of ticks.

    Parameters
    ----------
    full : str
        The C name of the full form.
    fast : sequence of str
        The C names of the speculative forms (module doc), the one that assumes most first;
        empty for none.
    args : str
        The call's arguments.

    Returns
    -------
    str
        ``full(args);``, or, with speculative forms, the statement that runs the first while
        it holds, from its first miss on the next, and the full form after the last one's
        first miss (the loop declares ``int level = 0``: the form the call has reached).
    """
    if not fast:
        return f"{full}({args});"
    cases = [f"case {k}:\n      if (!{name}({args})) break;\n      level = {k + 1};\n"
             "      /* fall through */" for k, name in enumerate(fast)]
    return ("switch (level) {\n    " + "\n    ".join(cases)
            + f"\n    default:\n      {full}({args});\n    }}")


def c_function(name: str, body: list[str], exported: bool = False,
               speculative: bool = False, constants: str | None = None,
               prologue: bool = False) -> str:
    """A C function of ``(arg, res)`` with the statements ``body``.

    Its parameters are ``const double **arg, double **res``, and ``const T *constants``
    where the body reads a call's constants (:class:`CallConstants`); the function that
    computes them (``prologue``) takes ``const double **arg, T *constants``.

    Parameters
    ----------
    name : str
        Its C name.
    body : list of str
        :func:`straight_line_body`'s statements.
    exported : bool, optional
        ``void name(...)``, a symbol of the library; else ``static``.
    speculative : bool, optional
        The speculative form: ``static int``, returning the miss flag it declares.
    constants : str, optional
        The C type T of the constants the body reads; None: it reads none.
    prologue : bool, optional
        The body computes the constants (of type ``constants``) instead: ``static void``.

    Returns
    -------
    str
        The definition.
    """
    if speculative:
        head, first, last = f"static int {name}", ["  int miss = 0;"], ["  return miss;"]
    else:
        head, first, last = ("" if exported else "static ") + f"void {name}", [], []
    if prologue:
        params = f"const double **arg, {constants} *constants"
    else:
        params = "const double **arg, double **res" + (
            "" if constants is None else f", const {constants} *constants")
    return "\n".join([f"{head}({params}) {{", *first, *("  " + line for line in body),
                      *last, "}"]) + "\n"


class TickForms(NamedTuple):
    """A tick's C in one dialect, as :func:`tick_forms` writes it.

    Parameters
    ----------
    source : str
        The function of the call's constants, the full form and the speculative forms
        (one per speculation that assumes a condition not assumed before).
    setup : str
        The statements that compute the call's constants, before the loop of ticks (after
        the inputs are set up).
    call : str
        :func:`tick_call`: the statement that runs one tick in a loop of ticks.
    speculative : int
        The number of speculative forms (with any, the loop declares ``int level = 0``).
    """

    source: str
    setup: str
    call: str
    speculative: int


def tick_forms(sx: ca.Function, dialect: Dialect, name: str, what: str, arg: str, res: str,
               speculation: Speculation | Sequence[Speculation] | None = None) -> TickForms:
    """A tick's full and speculative forms, and the function of its call constants.

    ``name`` (the full form), ``name_fast``, ``name_fast2``, ... (one speculative form per
    speculation that assumes a condition of the tick, and assumes other conditions than the
    forms before it) and ``name_constants`` (the call's constants every form reads). A tick
    runs the first speculative form while its conditions hold, the next from its first miss
    on (:func:`tick_call`), and the full form after the last one's: so a run that leaves
    the first form's regime for good (a robot bent past the series' tail) keeps what the
    next still assumes (the arc functions' series), instead of the full form. The
    instruction graph is found once for every form, the speculations and the constants.

    Parameters
    ----------
    sx : casadi.Function
        The tick, CSE applied (:func:`with_cse`); input 0 is the state, which changes from
        tick to tick, the others stay the same over a call.
    dialect : Dialect
        How its local values are written.
    name : str
        C name of the full form.
    what : str
        Names the function in errors.
    arg, res : str
        The C names of the input and output pointer arrays of a tick in the loop of ticks.
    speculation : Speculation or sequence of Speculation, optional
        What the speculative forms assume, the one that assumes most first; None: no
        speculative form.

    Returns
    -------
    TickForms

    Raises
    ------
    NotImplementedError
        For a CasADi operation the dialect does not translate (the message names it).
    """
    graph = instruction_graph(sx)
    levels = (() if speculation is None else
              (speculation,) if isinstance(speculation, Speculation) else tuple(speculation))
    constants = call_constants(sx, graph)
    T = dialect.value_type
    source = c_function(f"{name}_constants", straight_line_body(
        sx, dialect, what, graph=graph, constants=constants, prologue=True), constants=T,
        prologue=True)
    source += c_function(name, straight_line_body(sx, dialect, what, graph=graph,
                                                  constants=constants), constants=T)
    fast: list[str] = []
    written: list[dict[int, bool]] = []
    for level in levels:
        speculate = speculated_conditions(sx, level, graph)
        if not speculate or speculate in written:  # nothing assumed, or a form already there
            continue
        written.append(speculate)
        fast.append(f"{name}_fast" + ("" if len(fast) == 0 else str(len(fast) + 1)))
        source += c_function(fast[-1], straight_line_body(sx, dialect, what, speculate, graph,
                                                          constants), speculative=True,
                             constants=T)
    setup = (f"{T} call_constants[{constants.size}];\n"
             f"  {name}_constants({arg}, call_constants);")
    return TickForms(source, setup, tick_call(name, fast, f"{arg}, {res}, call_constants"),
                     len(fast))


def straight_line_body(sx: ca.Function, dialect: Dialect, what: str,
                       speculate: dict[int, bool] | None = None,
                       graph: InstructionGraph | None = None,
                       constants: CallConstants | None = None,
                       prologue: bool = False) -> list[str]:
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
    speculate : dict of int to bool, optional
        :func:`speculated_conditions`: each of these conditions is computed, compared with
        its assumed truth by ``dialect.miss``, and read everywhere as that constant (the
        speculative form, module doc; the caller declares ``int miss = 0``).
    graph : InstructionGraph, optional
        :func:`instruction_graph` of ``sx``; found when not given.
    constants : CallConstants, optional
        The call's constants (:func:`call_constants`): a tick reads those it needs from
        ``constants[slot]`` and skips the others; None (default): every instruction.
    prologue : bool, optional
        Instead, the statements that compute ``constants`` (no guarded blocks: each once
        per call) and store each slot to ``constants[slot]``.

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
    graph = instruction_graph(sx) if graph is None else graph
    writers, guarded, firsts, laters = graph.writers, graph.guarded, graph.firsts, graph.laters
    value_of: dict[int, str] = {}  # instruction -> the local value holding its result
    seconds = {pair: k for k, pair in laters.items()}
    firsts_of = {pair: k for k, pair in firsts.items()}
    T, zero = dialect.value_type, dialect.zero

    def arg(i: int) -> str:  # the local value of operand i of the instruction at hand
        return value_of[operands[i]]

    def assumed(k: int) -> str:  # a speculated condition's assumed truth, as a constant
        # parenthesised: a vector literal's commas inside a macro's argument
        return f"({dialect.const(1.0 if speculate[k] else 0.0)})"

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
        if constants is not None and k in constants.computed:
            if not prologue:  # computed before the loop of ticks: read, where needed
                slot = constants.slots.get(k)
                if slot is not None:
                    body.append(f"const {T} {v} = constants[{slot}];")
                    value_of[k] = v
                    if speculate is not None and k in speculate:
                        body.append(dialect.miss(v, speculate[k]))
                        value_of[k] = assumed(k)
                continue
            g = None
        elif prologue and op not in (ca.OP_INPUT, ca.OP_CONST):
            continue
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
        if speculate is not None and k in speculate:  # checked, then read as the constant
            emit(k, g, dialect.miss(v, speculate[k]))
            value_of[k] = assumed(k)
    flush(list(member_of))
    if prologue:
        body.extend(f"constants[{slot}] = {value_of[k]};"
                    for k, slot in constants.slots.items())
    return body

"""The speculative tick (codegen/backends/straight_line.py, ``Speculation``): the guard
conditions it assumes are read as constants, checked every tick, and a miss hands the tick
and the rest of the call to the next form (one that assumes less, else the full form), so
every output keeps the full form's bits.

A toy tick evaluates the arc functions of symbolic/smooth.py (whose selects test the
assumed comparisons) at a sequence of arguments that stays inside the assumed regime (the
series without its tail) or leaves it: below ``U_TAIL``, between it and 1, beyond 1 (the
closed form), NaN. Both emitters (one value per local, one vector of lanes) are held to the
bits of the same C without the speculation; a variant whose full form is replaced by an
early return shows which calls ran the speculative form alone.
"""

from __future__ import annotations

import ctypes

import casadi as ca
import numpy as np
import pytest

from msrm_sym.artifacts.build import build_library
from msrm_sym.artifacts.simulation import SPECULATION
from msrm_sym.codegen.backends.lanes import batched_chunk_source
from msrm_sym.codegen.backends.predicated import chunk_source
from msrm_sym.codegen.backends.straight_line import (
    Speculation,
    speculated_conditions,
    with_cse,
)
from msrm_sym.symbolic import smooth

#: The arc functions' regime alone (the toy ticks have no flags).
ARC = Speculation(SPECULATION[0].comparisons)
#: The simulation libraries' two levels without the flags: the series without its tail,
#: then the series alone.
LEVELS = tuple(Speculation(level.comparisons) for level in SPECULATION)

#: Arguments u of the arc functions inside the assumed regime (u < U_TAIL)...
INSIDE = [0.0, 1e-12, 3e-7, 2e-5, np.nextafter(smooth.U_TAIL, 0)]
#: ... and outside it: the tail, the closed form, NaN.
OUTSIDE = [smooth.U_TAIL, 3e-4, 0.4, 1.0, 2.5, np.nan]


def _arc_tick(n_values: int) -> ca.Function:
    """A tick whose state holds ``n_values`` arguments u: it records S, Cf and G of the first
    and their first two u-derivatives, and rotates the state, so tick t evaluates value t."""
    z = ca.SX.sym("z", n_values)
    u = z[0]
    values = [f(u) for f in (smooth.sinc_sq, smooth.versine_sq, smooth.arc_moment_sq)]
    record = []
    for v in values:
        d1 = ca.jacobian(v, u)
        record += [v, d1, ca.jacobian(d1, u)]
    return ca.Function("tick", [z], [ca.vertcat(z[1:], z[0]), ca.vertcat(*record)], ["z"],
                       ["z_next", "record"])


def _library(tmp_path, name: str, source: str):
    folder = tmp_path / name
    (folder / "host").mkdir(parents=True)
    (folder / "host" / "chunk.c").write_text(source)
    return ctypes.CDLL(str(build_library(folder)))


def _without_full_form(source: str, call: str) -> str:
    """``source`` whose last miss handler returns 7 instead of running the full form."""
    handler = f"    default:\n      {call};"
    assert source.count(handler) >= 1
    return source.replace(handler, "    default:\n      return 7;")


#: Ticks of the one-lane chunk, and the size of its state.
N_VALUES = len(INSIDE) + len(OUTSIDE)


def _run_chunk(lib, values, flags=None) -> tuple[int, np.ndarray, np.ndarray]:
    """``chunk_ticks`` over the N_VALUES ``values`` (and the ``flags`` input of
    :func:`_flag_tick`): (status, z_next (ticks, n), record (ticks, 9))."""
    n = len(values)
    assert n == N_VALUES
    inputs = [np.asarray(values, float)] + ([] if flags is None else [np.asarray(flags, float)])
    z_next, record = np.full((n, n), -1.0), np.full((n, 9), -1.0)
    arg = (ctypes.c_void_p * len(inputs))(*(a.ctypes.data for a in inputs))
    res = (ctypes.c_void_p * 2)(z_next.ctypes.data, record.ctypes.data)
    lib.chunk_ticks.restype = ctypes.c_int
    status = lib.chunk_ticks(arg, res, ctypes.c_longlong(n), None)
    return status, z_next, record


@pytest.fixture(scope="module")
def one_lane(tmp_path_factory):
    """The chunk C of the toy tick: speculative, plain, speculative without its full form."""
    tmp = tmp_path_factory.mktemp("speculation")
    n = N_VALUES
    tick = _arc_tick(n)
    speculative = chunk_source(tick, "chunk", n, ARC)
    assert "chunk_tick_fast" in speculative
    return {"speculative": _library(tmp, "speculative", speculative),
            "plain": _library(tmp, "plain", chunk_source(tick, "chunk", n)),
            "no_full_form": _library(tmp, "no_full_form", _without_full_form(
                speculative, "chunk_tick(a, r, call_constants)"))}


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.tobytes() == b.tobytes()


@pytest.mark.parametrize("order", ["inside", "leaves", "starts_outside"])
def test_speculative_chunk_has_the_plain_chunks_bits(one_lane, order):
    """Inside the regime, leaving it mid-call (the rest of the call on the full form), and
    starting outside it: records and states equal the plain chunk's bit for bit."""
    values = {"inside": INSIDE + INSIDE[::-1] + INSIDE[:1],
              "leaves": INSIDE + OUTSIDE,
              "starts_outside": OUTSIDE[::-1] + INSIDE}[order]
    status, z, record = _run_chunk(one_lane["speculative"], values)
    status_ref, z_ref, record_ref = _run_chunk(one_lane["plain"], values)
    assert status == status_ref == 0
    assert _same(record, record_ref) and _same(z, z_ref)


def test_only_a_call_that_leaves_the_regime_runs_the_full_form(one_lane):
    """With the full form replaced by 'return 7', a call inside the regime still returns 0
    with the plain chunk's records (the speculative form alone computed them, and its
    checks held), and each argument outside the regime makes the call return 7 at its tick."""
    values = INSIDE + INSIDE[::-1] + INSIDE[:1]
    status, _, record = _run_chunk(one_lane["no_full_form"], values)
    assert status == 0
    assert _same(record, _run_chunk(one_lane["plain"], values)[2])
    for outside in OUTSIDE:
        values = INSIDE[:2] + [outside] + INSIDE + INSIDE[:N_VALUES - 3 - len(INSIDE)]
        status, _, record = _run_chunk(one_lane["no_full_form"], values)
        assert status == 7, outside
        assert (record[3:] == -1.0).all()  # no tick after the miss ran


@pytest.fixture(scope="module")
def four_lanes(tmp_path_factory):
    """The batched C of the toy tick on 4 lanes: speculative, plain, without full form."""
    tmp = tmp_path_factory.mktemp("speculation_lanes")
    tick = _arc_tick(3)
    speculative = batched_chunk_source(tick, "lanes_", 4, ARC)
    return {"speculative": _library(tmp, "speculative", speculative),
            "plain": _library(tmp, "plain", batched_chunk_source(tick, "lanes_", 4)),
            "no_full_form": _library(tmp, "no_full_form", _without_full_form(
                speculative, "lanes_tick(arg, res, call_constants)"))}


def _run_lanes(lib, lanes_values) -> tuple[int, np.ndarray]:
    """``run`` of 3 ticks; ``lanes_values[j]`` the 3 arguments of lane j: (status, records)."""
    z = np.ascontiguousarray(np.asarray(lanes_values, float).T)  # entry-major: (3, lanes)
    records = np.full(3 * 9 * 4, -1.0)
    lib.lanes_run.restype = ctypes.c_int
    status = lib.lanes_run(ctypes.c_int(3), z.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                           None, records.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
    return status, records


def _lanes_with(outside: float | None) -> list[list[float]]:
    """Three arguments for each of four lanes inside the first level's regime, with lane
    2's second one ``outside`` (None: all inside)."""
    lanes = [[1e-6, 2e-5, 0.0], [0.0, 3e-7, 1e-9], [4e-5, 0.0, 1e-12], [1e-8, 1e-8, 1e-8]]
    if outside is not None:
        lanes[2][1] = outside
    return lanes


@pytest.mark.parametrize("outside", [None, 3e-4, 2.5, np.nan])
def test_lanes_speculate_together_and_miss_together(four_lanes, outside):
    """Four lanes inside the regime take the speculative form alone; one lane outside it
    (tail, closed form, NaN) sends the group to the full form; the records are the plain
    batched C's bits either way."""
    lanes = _lanes_with(outside)
    status, records = _run_lanes(four_lanes["speculative"], lanes)
    status_ref, records_ref = _run_lanes(four_lanes["plain"], lanes)
    assert status == status_ref == 0
    assert _same(records, records_ref)
    assert _run_lanes(four_lanes["no_full_form"], lanes)[0] == (0 if outside is None else 7)


def test_the_paper_tick_speculates_on_the_arc_regime_and_the_flags_only():
    """In the paper's geometry tick every speculated condition is one of smooth.py's regime
    tests (u < 1 assumed true, U_TAIL <= u assumed false) or depends on the step's 0/1 flags
    alone (options, actuators); both kinds are found, and the controller choice is not
    assumed (every law takes the speculative form)."""
    from msrm_sym import layout
    from msrm_sym.control.closed_loop import geometry_tick, plant_functions
    from msrm_sym.symbolic.model_functions import Structure

    sx = with_cse(geometry_tick(plant_functions(Structure(), 1, "configuration")["tick"], 2))
    found = speculated_conditions(sx, SPECULATION[0])
    flags = {(sx.name_in().index(name), vector.index(e.name))
             for name, vector in (("options", layout.options()),
                                  ("actuators", layout.actuators()))
             for e in vector.entries if e.flag}
    others = ca.vertcat(*(sx.sx_in(i)[k] for i in range(sx.n_in()) for k in range(sx.nnz_in(i))
                          if (i, k) not in flags))
    nodes = sx.instructions_sx()
    arc = flag_only = 0
    for k, truth in found.items():
        if (sx.instruction_id(k), truth) in ((ca.OP_LT, True), (ca.OP_LE, False)) \
                and ca.depends_on(nodes[k], others):
            arc += 1
        else:
            assert not ca.depends_on(nodes[k], others), k
            flag_only += 1
    assert arc and flag_only
    for level in SPECULATION:
        assumed_options = dict(dict(level.inputs)["options"])
        assert layout.options().index("controller") not in assumed_options
    # the second level assumes the series (u < 1) and the flags, not the tail
    second = speculated_conditions(sx, SPECULATION[1])
    assert set(second) < set(found)
    assert all((sx.instruction_id(k), truth) != (ca.OP_LE, False) for k, truth in second.items())


#: Arguments u between the series' tail and the closed form: the second level's regime.
TAIL = [smooth.U_TAIL, 3e-4, 0.4, np.nextafter(1.0, 0)]


@pytest.fixture(scope="module")
def two_levels(tmp_path_factory):
    """The toy tick's chunk and lanes with both levels (LEVELS), and without the full form."""
    tmp = tmp_path_factory.mktemp("speculation_levels")
    chunk = chunk_source(_arc_tick(N_VALUES), "chunk", N_VALUES, LEVELS)
    lanes = batched_chunk_source(_arc_tick(3), "lanes_", 4, LEVELS)
    assert "chunk_tick_fast2" in chunk and "lanes_tick_fast2" in lanes
    return {"chunk": _library(tmp, "chunk", chunk),
            "chunk_no_full_form": _library(tmp, "chunk_nf", _without_full_form(
                chunk, "chunk_tick(a, r, call_constants)")),
            "lanes": _library(tmp, "lanes", lanes),
            "lanes_no_full_form": _library(tmp, "lanes_nf", _without_full_form(
                lanes, "lanes_tick(arg, res, call_constants)"))}


def test_a_call_past_the_tail_takes_the_second_level_not_the_full_form(one_lane, two_levels):
    """Reproduces: a run whose arguments leave the series' tail (a robot bent past |theta| =
    0.011, the paper's regime) ran the full form for the rest of every call, losing what
    the series regime alone still allows. With two levels such a call finishes on the
    second speculative form (with the full form replaced by 'return 7' it still returns 0,
    with the plain chunk's bits); only the closed form or NaN reach the full form. The
    single-level chunk sends the same call to its full form."""
    values = INSIDE + TAIL + INSIDE[:N_VALUES - len(INSIDE) - len(TAIL)]
    status, z, record = _run_chunk(two_levels["chunk_no_full_form"], values)
    status_ref, z_ref, record_ref = _run_chunk(one_lane["plain"], values)
    assert status == status_ref == 0
    assert _same(record, record_ref) and _same(z, z_ref)
    assert _run_chunk(one_lane["no_full_form"], values)[0] == 7  # one level: the full form
    for beyond in (1.0, 2.5, np.nan):
        values = INSIDE + TAIL[:2] + [beyond] + INSIDE[:N_VALUES - len(INSIDE) - 3]
        assert _run_chunk(two_levels["chunk_no_full_form"], values)[0] == 7, beyond
        status, z, record = _run_chunk(two_levels["chunk"], values)
        status_ref, z_ref, record_ref = _run_chunk(one_lane["plain"], values)
        assert status == status_ref == 0
        assert _same(record, record_ref) and _same(z, z_ref)


@pytest.mark.parametrize("outside", [None, 3e-4, 2.5, np.nan])
def test_lanes_take_the_second_level_together(four_lanes, two_levels, outside):
    """One lane in the tail sends the group to the second form (no full form needed), one
    beyond the series or NaN to the full form; the records are the plain C's bits."""
    lanes = _lanes_with(outside)
    status, records = _run_lanes(two_levels["lanes"], lanes)
    status_ref, records_ref = _run_lanes(four_lanes["plain"], lanes)
    assert status == status_ref == 0
    assert _same(records, records_ref)
    needs_full = outside is not None and not outside < 1.0
    assert _run_lanes(two_levels["lanes_no_full_form"], lanes)[0] == (7 if needs_full else 0)


def test_a_level_that_assumes_nothing_new_is_not_written_again():
    """A second speculation that assumes the same conditions as the first (or none) adds no
    form: the tick has one speculative form and the level counter counts it once."""
    from msrm_sym.codegen.backends.predicated import _DIALECT
    from msrm_sym.codegen.backends.straight_line import tick_forms

    sx = with_cse(_arc_tick(3))
    forms = tick_forms(sx, _DIALECT, "t", "test", "a", "r", (ARC, ARC, Speculation()))
    assert forms.speculative == 1 and "t_fast2" not in forms.source
    assert tick_forms(sx, _DIALECT, "t", "test", "a", "r", LEVELS).speculative == 2


def _flag_tick(n_values: int) -> ca.Function:
    """The arc tick with 0/1 flag inputs: the record is negated where flag 0 is set, doubled
    where flag 1 is (both selects of the record: the tick reads the flags' conditions), and
    tripled where flag 2 is (a factor 1 + 2 (flag 2 > 0.5) of no state: a call constant)."""
    z, flags = ca.SX.sym("z", n_values), ca.SX.sym("flags", 3)
    z_next, record = _arc_tick(n_values)(z)
    record = ca.if_else(flags[0] > 0.5, -record, record)
    record = ca.if_else(flags[1] > 0.5, 2 * record, record) * (1 + 2 * (flags[2] > 0.5))
    return ca.Function("tick", [z, flags], [z_next, record], ["z", "flags"],
                       ["z_next", "record"])


def test_a_run_constant_flag_is_assumed_at_its_value_and_checked(tmp_path):
    """Speculation.inputs: the flags' conditions read as their assumed values (0, 0, 0); a
    call with those flags runs the speculative form alone, a call with flag 0 or 1 set
    misses at its first tick. Flag 2 is read only by a call constant (computed once per
    call, before the ticks, from the flag as it is), so the speculative form assumes nothing
    of it and runs alone with it set too. Every record has the plain chunk's bits."""
    speculation = Speculation(ARC.comparisons,
                              inputs=(("flags", ((0, 0.0), (1, 0.0), (2, 0.0))),))
    tick = _flag_tick(N_VALUES)
    sx = with_cse(tick)
    assert len(speculated_conditions(sx, speculation)) > \
        len(speculated_conditions(sx, ARC))
    source = chunk_source(tick, "chunk", N_VALUES, speculation)
    libs = {"speculative": _library(tmp_path, "s", source),
            "plain": _library(tmp_path, "p", chunk_source(tick, "chunk", N_VALUES)),
            "no_full_form": _library(tmp_path, "n", _without_full_form(
                source, "chunk_tick(a, r, call_constants)"))}
    values = INSIDE + INSIDE[::-1] + INSIDE[:1]
    for flags, fast in (([0.0, 0.0, 0.0], True), ([1.0, 0.0, 0.0], False),
                        ([0.0, 1.0, 0.0], False), ([0.0, 0.0, 1.0], True)):
        out = {name: _run_chunk(lib, values, flags) for name, lib in libs.items()}
        assert out["speculative"][0] == out["plain"][0] == 0
        assert _same(out["speculative"][2], out["plain"][2]), flags
        assert out["no_full_form"][0] == (0 if fast else 7), flags


def test_a_speculation_naming_a_missing_input_is_refused():
    """An input the function does not have, or an entry past its end, is a ValueError."""
    sx = with_cse(_flag_tick(3))
    with pytest.raises(ValueError, match="has no input 'options'"):
        speculated_conditions(sx, Speculation(inputs=(("options", ((0, 0.0),)),)))
    with pytest.raises(ValueError, match="has 3 entries, not entry 5"):
        speculated_conditions(sx, Speculation(inputs=(("flags", ((5, 0.0),)),)))


@pytest.mark.parametrize("bad", [("<", 1.0, 1.0, True), ("<", None, None, True),
                                 (">", None, 1.0, True), ("<", None, 1.0, 1)])
def test_a_malformed_speculation_is_refused(bad):
    """Each comparison needs one of '<' / '<=', exactly one constant operand and a bool;
    each input its name and (entry, float value) pairs."""
    with pytest.raises(ValueError, match="Speculation: each comparison"):
        Speculation((bad,))
    with pytest.raises(ValueError, match="Speculation: each input"):
        Speculation(inputs=(("options", ((0, 1),)),))

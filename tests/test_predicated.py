"""The fused chunk as straight-line C that skips discarded branches
(codegen/backends/predicated.py): every operation, either side of a select and the chunk's calling
convention against CasADi's interpreter, bit for bit but sin and cos (sincos.py's polynomial
against libm's: within 2 ulp; tests/test_sincos.py holds it to the exact values). (The
paper's shared and geometry chunks against CasADi's own C of the general chunk:
tests/test_shared_tick.py.)"""

from __future__ import annotations

import ctypes

import casadi as ca
import numpy as np
import pytest
from emitter_cases import (
    AWKWARD_X,
    AWKWARD_Y,
    LIBM_REPLACED_ULPS,
    near_libm,
    operations,
    same_bits,
)

from msrm_sym.artifacts.build import build_library
from msrm_sym.codegen.backends.predicated import chunk_source


def _cyclic_tick(outputs, n_values: int) -> ca.Function:
    """A tick whose state holds ``n_values`` (x, y) pairs: it records ``outputs`` of the first
    pair and rotates the state by one pair, so that tick t evaluates pair t."""
    z = ca.SX.sym("z", 2 * n_values)
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    fn = ca.Function("ops", [x, y], [ca.vertcat(*outputs(x, y))])
    record = fn(z[0], z[1])
    return ca.Function("tick", [z], [ca.vertcat(z[2:], z[:2]), record], ["z"],
                       ["z_next", "record"]), fn


def _compiled(tmp_path, tick: ca.Function, ticks: int):
    (tmp_path / "host").mkdir()
    (tmp_path / "host" / "chunk.c").write_text(chunk_source(tick, "chunk", ticks))
    return ctypes.CDLL(str(build_library(tmp_path)))


def _call(lib, inputs, outputs) -> int:
    """chunk(arg, res, NULL, NULL, 0) with numpy arrays (None: a NULL pointer)."""
    arg = (ctypes.c_void_p * len(inputs))(*[None if a is None else a.ctypes.data
                                            for a in inputs])
    res = (ctypes.c_void_p * len(outputs))(*[None if r is None else r.ctypes.data
                                             for r in outputs])
    lib.chunk.restype = ctypes.c_int
    return lib.chunk(arg, res, None, None, 0)


def test_every_operation_equals_the_interpreter(tmp_path):
    """Each translated operation (libm functions, pow, sign, comparisons, logic, select) on
    awkward pairs (0, -0, negative, NaN, inf) equals CasADi's interpreter bit for bit, sin,
    cos (alone and of one value) and tanh within their bounds of it (LIBM_REPLACED_ULPS),
    and the chunk chains the state column to column as mapaccum."""
    xs, ys = AWKWARD_X, AWKWARD_Y
    tick, ops = _cyclic_tick(operations, len(xs))
    lib = _compiled(tmp_path, tick, len(xs))
    z0 = np.ravel(np.column_stack([xs, ys]))
    z_next = np.empty((len(xs), z0.size))  # column-major (2n, ticks): row t is column t
    record = np.empty((len(xs), tick.nnz_out(1)))
    assert _call(lib, [z0], [z_next, record]) == 0
    z_ref, _ = (np.asarray(v) for v in tick.mapaccum(len(xs))(z0))
    assert np.array_equal(z_next.T, z_ref, equal_nan=True)
    with np.errstate(all="ignore"):
        for t, (x, y) in enumerate(zip(xs, ys)):
            expected = np.asarray(ops(x, y)).ravel()
            same = same_bits(record[t], expected)
            for k, ulps in LIBM_REPLACED_ULPS.items():
                same[k] = near_libm(record[t, k], expected[k], ulps)
            assert same.all(), (t, np.flatnonzero(~same), record[t], expected)


def test_a_discarded_branch_is_skipped_with_the_interpreters_bits(tmp_path):
    """The closed branch of sin(x)/x (a division, sin, cos and sqrt of its own) runs only
    where the select keeps it: values on the series side and x = 0, where the dropped branch
    divides by zero, give the interpreter's bits, on the closed side its values to 4 ulp
    (sincos.py's sin and cos); a tick whose closed branch runs and one whose series runs
    alternate."""
    def outputs(x, y):
        closed = ca.sin(x) / x + ca.cos(x) * ca.sqrt(ca.fabs(x)) / (x * x)
        series = 1 - x * x / 6 + x**4 / 120
        return [ca.if_else(ca.fabs(x) >= 1, closed, series), y * 2]

    from msrm_sym.codegen.backends.straight_line import guards, with_cse

    xs = [0.0, 1.5, 0.1, -2.0, -0.5, 3.0, 0.9, 1.0]
    tick, ops = _cyclic_tick(outputs, len(xs))
    sx = with_cse(tick)
    assert {ca.OP_SIN, ca.OP_COS, ca.OP_DIV, ca.OP_SQRT} <= {
        sx.instruction_id(k) for k in guards(sx)}
    source = chunk_source(tick, "chunk", len(xs))
    assert "!= 0) {" in source  # a guarded block
    lib = _compiled(tmp_path, tick, len(xs))
    record = np.empty((len(xs), 2))
    z0 = np.ravel(np.column_stack([xs, np.arange(len(xs))]))
    assert _call(lib, [z0], [None, record]) == 0  # no z_next: the chunk's own buffers
    for t, x in enumerate(xs):
        expected = np.asarray(ops(x, t)).ravel()
        if abs(x) < 1:
            assert np.array_equal(record[t], expected), (t, x)
        else:
            assert near_libm(record[t], expected, 4.0).all(), (t, x)


def test_null_arguments_are_zeros_and_null_results_are_skipped(tmp_path):
    """CasADi's convention: a NULL input reads as zeros, a NULL output is not written."""
    z, c = ca.SX.sym("z", 2), ca.SX.sym("c", 3)
    tick = ca.Function("tick", [z, c], [z + c[:2], ca.vertcat(z[0] * c[2], z[1])],
                       ["z", "c"], ["z_next", "record"])
    lib = _compiled(tmp_path, tick, 4)
    z0, record = np.array([1.0, 2.0]), np.full((4, 2), -1.0)
    assert _call(lib, [z0, None], [None, record]) == 0
    assert record.tolist() == [[0.0, 2.0]] * 4
    z_next = np.empty((4, 2))
    assert _call(lib, [z0, np.array([1.0, 0.5, 3.0])], [z_next, None]) == 0
    assert z_next.tolist() == [[2.0, 2.5], [3.0, 3.0], [4.0, 3.5], [5.0, 4.0]]


def test_the_ticks_entry_computes_only_the_ticks_asked_for(tmp_path):
    """Reproduces the cost of a run shorter than a chunk: ``simulate(duration=0.1)`` computed
    all 1000 ticks of its chunk. ``chunk_ticks(arg, res, n, total)`` runs the first n ticks
    only: the same columns as the whole call, the columns past n untouched, the sum of the
    records it wrote in ``total`` (NULL: none), and a count outside [0, chunk ticks]
    refused with nothing written."""
    z = ca.SX.sym("z", 2)
    tick = ca.Function("tick", [z], [ca.vertcat(z[0] + 1, 2 * z[1]), z[0] * z[1]],
                       ["z"], ["z_next", "record"])
    lib = _compiled(tmp_path, tick, 5)
    lib.chunk_ticks.restype = ctypes.c_int
    z0 = np.array([1.0, 3.0])
    whole, whole_record = np.empty((5, 2)), np.empty((5, 1))
    assert _call(lib, [z0], [whole, whole_record]) == 0
    assert whole_record.ravel().tolist() == [3.0, 12.0, 36.0, 96.0, 240.0]
    for n in (0, 2, 5):
        z_next, record = np.full((5, 2), -7.0), np.full((5, 1), -7.0)
        arg = (ctypes.c_void_p * 1)(z0.ctypes.data)
        res = (ctypes.c_void_p * 2)(z_next.ctypes.data, record.ctypes.data)
        summary = np.full(2, -1.0)  # the sum, then the record entry's largest magnitude
        assert lib.chunk_ticks(arg, res, ctypes.c_longlong(n),
                               ctypes.c_void_p(summary.ctypes.data)) == 0
        assert np.array_equal(z_next[:n], whole[:n]) and (z_next[n:] == -7.0).all()
        assert np.array_equal(record[:n], whole_record[:n]) and (record[n:] == -7.0).all()
        assert summary[0] == sum(whole_record.ravel()[:n].tolist())
        assert summary[1] == max([0.0, *whole_record.ravel()[:n].tolist()])
        assert lib.chunk_ticks(arg, res, ctypes.c_longlong(n), None) == 0
    z_next[:] = -7.0
    for n in (-1, 6):
        assert lib.chunk_ticks(arg, res, ctypes.c_longlong(n), None) == 1
        assert (z_next == -7.0).all()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_the_records_sum_is_not_finite_when_an_entry_is_not(tmp_path, bad):
    """The summary ``chunk_ticks`` returns for the divergence test: a NaN or an infinity in
    one record entry of one tick makes its sum non-finite (the finite records of the other
    ticks do not hide it), as does a sum of finite entries that overflows; the largest
    magnitudes are per entry, over every tick."""
    z = ca.SX.sym("z", 2)
    one_tick = ca.Function("tick", [z], [ca.vertcat(z[0] + 1, z[1]),
                                         ca.vertcat(z[0], ca.if_else(z[0] == 2, z[1], 0.0))],
                           ["z"], ["z_next", "record"])
    every_tick = ca.Function("tick", [z], [ca.vertcat(z[0] + 1, z[1]), z],
                             ["z"], ["z_next", "record"])
    for name, tick, z1, finite in (("one", one_tick, bad, False),
                                   ("every", every_tick, 1e308, False),
                                   ("fits", every_tick, 1e307, True)):
        (tmp_path / name).mkdir()
        lib = _compiled(tmp_path / name, tick, 4)
        lib.chunk_ticks.restype = ctypes.c_int
        z0 = np.array([0.0, z1])
        z_next, record = np.empty((4, 2)), np.empty((4, 2))
        arg = (ctypes.c_void_p * 1)(z0.ctypes.data)
        res = (ctypes.c_void_p * 2)(z_next.ctypes.data, record.ctypes.data)
        summary = np.empty(3)
        assert lib.chunk_ticks(arg, res, ctypes.c_longlong(4),
                               ctypes.c_void_p(summary.ctypes.data)) == 0
        assert np.isfinite(summary[0]) == finite, (name, summary)
        assert summary[1] == 3.0  # z[0] runs 0, 1, 2, 3
        if name == "one":
            assert same_bits(record[:, 1], np.array([0.0, 0.0, bad, 0.0])).all()
        else:
            assert summary[2] == z1


def test_empty_ports_compile_and_run(tmp_path):
    """Empty ports (an input of no entries, a record of none, as the PD benchmark's chunk
    has): no zero-length C arrays, the state still chained tick to tick."""
    z, empty = ca.SX.sym("z", 2), ca.SX.sym("e", 0)
    tick = ca.Function("tick", [z, empty], [2 * z, ca.SX(0, 1)], ["z", "e"],
                       ["z_next", "record"])
    lib = _compiled(tmp_path, tick, 3)
    z_next = np.empty((3, 2))
    assert _call(lib, [np.array([1.0, -1.0]), None], [z_next, None]) == 0
    assert z_next.tolist() == [[2.0, -2.0], [4.0, -4.0], [8.0, -8.0]]


def test_unfit_ticks_are_refused_by_name():
    """A tick whose state output differs from its state, a matrix port, or an operation
    without a translation: a clear error naming it, no C written."""
    z = ca.SX.sym("z", 2)
    with pytest.raises(ValueError, match="z_next of z's size 2"):
        chunk_source(ca.Function("t", [z], [z[0], z]), "c", 3)
    m = ca.SX.sym("m", 2, 2)
    with pytest.raises(ValueError, match="input 1 of t must be a dense column, got 2x2"):
        chunk_source(ca.Function("t", [z, m], [z, z]), "c", 3)
    with pytest.raises(NotImplementedError, match="OP_ERFINV"):
        chunk_source(ca.Function("t", [z], [z, ca.erfinv(z)]), "c", 3)

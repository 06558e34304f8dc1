"""A tick's call constants (codegen/backends/straight_line.py, CallConstants): the values of
no state are computed once per call, before the loop of ticks, and every tick reads them;
the outputs are CasADi's interpreter's bits, one lane and four, and a call with other
constants gets its own (nothing of a call stays for the next)."""

from __future__ import annotations

import ctypes
import re

import casadi as ca
import numpy as np

from msrm_sym.artifacts.build import build_library
from msrm_sym.codegen.backends.lanes import batched_chunk_source
from msrm_sym.codegen.backends.predicated import chunk_source
from msrm_sym.codegen.backends.straight_line import call_constants, with_cse

TICKS = 5


def _tick() -> ca.Function:
    """z_next = z + c0 / c1 (a call constant the tick reads); record: z0 sqrt(c2) (another),
    c0 c1 + 1 (a constant output, whose product only the constants read) and z1 (c0 - c2)
    (a constant read under a select of the state: z0 > 0)."""
    z, c = ca.SX.sym("z", 2), ca.SX.sym("c", 3)
    step = c[0] / c[1]
    record = ca.vertcat(z[0] * ca.sqrt(c[2]), c[0] * c[1] + 1,
                        ca.if_else(z[0] > 0, z[1] * (c[0] - c[2]), z[1]))
    return ca.Function("tick", [z, c], [z + step, record], ["z", "c"], ["z_next", "record"])


def _interpreted(z0: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """TICKS ticks by CasADi's interpreter: (states (TICKS, 2), records (TICKS, 3))."""
    tick, z, states, records = _tick(), z0, [], []
    for _ in range(TICKS):
        z_next, record = tick(z, c)
        z = np.asarray(z_next).ravel()
        states.append(z)
        records.append(np.asarray(record).ravel())
    return np.array(states), np.array(records)


def _library(tmp_path, name: str, source: str) -> ctypes.CDLL:
    (tmp_path / name / "host").mkdir(parents=True)
    (tmp_path / name / "host" / "chunk.c").write_text(source)
    return ctypes.CDLL(str(build_library(tmp_path / name)))


def test_the_values_of_no_state_are_the_call_constants():
    """The division, the square root, c0 - c2 and the product are of no state; the tick
    reads the first three (their users vary with z) and the product + 1, not the product."""
    sx = with_cse(_tick())
    constants = call_constants(sx)
    ops = {k: sx.instruction_id(k) for k in constants.computed}
    assert sorted(ops.values()) == sorted([ca.OP_DIV, ca.OP_SQRT, ca.OP_SUB, ca.OP_MUL,
                                           ca.OP_ADD])
    read = {ops[k] for k in constants.slots}
    assert read == {ca.OP_DIV, ca.OP_SQRT, ca.OP_SUB, ca.OP_ADD}
    assert sorted(constants.slots.values()) == list(range(4))


def test_one_lane_computes_them_once_per_call_with_the_interpreters_bits(tmp_path):
    """The tick's own C has no division and no square root (its constants function has
    them); TICKS ticks give the interpreter's states and records bit for bit, for two calls
    with other constants in turn, each as a fresh library gives it."""
    source = chunk_source(_tick(), "chunk", TICKS)
    tick_body = source[source.index("static void chunk_tick(") :]
    tick_body = tick_body[: tick_body.index("\n}\n")]
    assert " / " not in tick_body and "sqrt(" not in tick_body
    assert re.search(r"static void chunk_tick_constants\(.*?sqrt\(", source, re.S)
    lib = _library(tmp_path, "one", source)
    lib.chunk.restype = ctypes.c_int
    for z0, c in ((np.array([0.5, -2.0]), np.array([1.0, 3.0, 2.0])),
                  (np.array([-1.0, 4.0]), np.array([-0.7, 0.1, 5.0])),
                  (np.array([0.5, -2.0]), np.array([1.0, 3.0, 2.0]))):
        z_next, record = np.full((TICKS, 2), np.nan), np.full((TICKS, 3), np.nan)
        arg = (ctypes.c_void_p * 2)(z0.ctypes.data, c.ctypes.data)
        res = (ctypes.c_void_p * 2)(z_next.ctypes.data, record.ctypes.data)
        assert lib.chunk(arg, res, None, None, 0) == 0
        states, records = _interpreted(z0, c)
        assert np.array_equal(z_next, states) and np.array_equal(record, records)


def test_four_lanes_read_their_own_constants_with_the_interpreters_bits(tmp_path):
    """The batched loop: each of 4 lanes, with its own constants, gives the interpreter's
    records of that lane bit for bit."""
    lib = _library(tmp_path, "lanes", batched_chunk_source(_tick(), "lanes_", 4))
    rng = np.random.default_rng(3)
    z0 = rng.uniform(-1, 1, (4, 2))
    c = np.column_stack([rng.uniform(-2, 2, 4), rng.uniform(0.5, 2, 4), rng.uniform(0, 3, 4)])
    z = np.ascontiguousarray(z0.T)  # entry-major: (entries, lanes)
    constants = np.ascontiguousarray(c.T)
    records = np.full((TICKS, 3, 4), np.nan)
    pointers = (ctypes.c_void_p * 1)(constants.ctypes.data)
    lib.lanes_run.restype = ctypes.c_int
    assert lib.lanes_run(ctypes.c_int(TICKS), ctypes.c_void_p(z.ctypes.data), pointers,
                         ctypes.c_void_p(records.ctypes.data)) == 0
    for lane in range(4):
        states, expected = _interpreted(z0[lane], c[lane])
        assert np.array_equal(records[:, :, lane], expected), lane
        assert np.array_equal(z[:, lane], states[-1]), lane

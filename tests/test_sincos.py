"""One sin/cos for the fused engine's predicated chunks and the batched lanes
(codegen/backends/sincos.py): within its stated error bound of the exact values (mpmath, 300
bits), the one-value chunk and the lanes bit-identical to each other, sin or cos alone the
same bits as the pair's, and libm's own values beyond the supported range."""

from __future__ import annotations

import ctypes
import math

import casadi as ca
import mpmath
import numpy as np
import pytest
from emitter_cases import same_bits

from msrm_sym.artifacts.build import build_library
from msrm_sym.codegen.backends.lanes import batched_chunk_source, batched_source
from msrm_sym.codegen.backends.predicated import chunk_source
from msrm_sym.codegen.backends.sincos import SUPPORTED_RANGE, ULP_BOUND, sincos_source

#: Values per call of the one-value chunk (its ticks; each tick takes one triple).
TICKS = 512


def _nudged(x: float, steps: int) -> float:
    """x moved by ``steps`` doubles (negative: down)."""
    for _ in range(abs(steps)):
        x = math.nextafter(x, math.inf if steps > 0 else -math.inf)
    return x


def _awkward() -> np.ndarray:
    """0, -0, the smallest subnormal, tiny values about the 2^-26 switch, multiples of pi/4
    and pi/2 (the doubles nearest, and 3 doubles either side: the reduction's cancellation),
    1e5 and the ends of the supported range."""
    xs = [0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-300, 1e-20, 1e-8,
          1e-5, 0.1, 0.5, 1.0, 2.0, 3.0, 10.0, 1e3, 1e5, -1e5, 12345.678,
          SUPPORTED_RANGE, -SUPPORTED_RANGE, _nudged(SUPPORTED_RANGE, -1)]
    xs += [_nudged(2.0**-26, d) for d in (-1, 0, 1)] + [-2.0**-26]
    for k in [*range(-40, 41), 100, 1001, 12345, 63662, 99999, 333333, 667544, -667543]:
        xs += [_nudged(k * math.pi / 2, d) for d in range(-3, 4)]
        xs += [_nudged(k * math.pi / 4, d) for d in (-1, 0, 1)]
    return np.array(xs)


def _random() -> np.ndarray:
    """Uniform on [-10, 10] (the model's angles), on the whole range, and log-uniform."""
    rng = np.random.default_rng(30)
    return np.concatenate([rng.uniform(-10, 10, 600),
                           rng.uniform(-SUPPORTED_RANGE, SUPPORTED_RANGE, 300),
                           np.exp(rng.uniform(-30, math.log(SUPPORTED_RANGE), 300))
                           * rng.choice([-1.0, 1.0], 300)])


def _outside() -> np.ndarray:
    """Beyond the supported range (libm's reduction there), inf and NaN."""
    return np.array([_nudged(SUPPORTED_RANGE, 1), -_nudged(SUPPORTED_RANGE, 1), 3e6, 1e7,
                     6381956970095103.0 * 2.0**797, 1e22, 1e300, -1e300, np.inf, -np.inf,
                     np.nan])


def _ulps(got: np.ndarray, xs: np.ndarray, exact) -> np.ndarray:
    """|got - f(x)| in units in the last place of the exact f(x) (mpmath, 300 bits)."""
    out = np.empty(len(xs))
    with mpmath.workprec(300):
        for i, (g, x) in enumerate(zip(got, xs)):
            e = exact(mpmath.mpf(float(x)))
            if e == 0:
                out[i] = 0.0 if g == 0 else np.inf
                continue
            ulp = mpmath.mpf(2) ** max(int(mpmath.floor(mpmath.log(abs(e), 2))) - 52, -1074)
            out[i] = float(abs(mpmath.mpf(float(g)) - e) / ulp)
    return out


def _triples():
    """The function both emitters translate: sin and cos of x (a pair), sin of y and cos of u
    alone."""
    x, y, u = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("u")
    return x, y, u, [ca.sin(x), ca.cos(x), ca.sin(y), ca.cos(u)]


@pytest.fixture(scope="module")
def chunk(tmp_path_factory):
    """xs -> (n, 4) records of the one-value predicated chunk (a tick per value)."""
    x, y, u, outs = _triples()
    fn = ca.Function("f", [x, y, u], [ca.vertcat(*outs)])
    z = ca.SX.sym("z", 3 * TICKS)
    tick = ca.Function("tick", [z], [ca.vertcat(z[3:], z[:3]), fn(z[0], z[1], z[2])],
                       ["z"], ["z_next", "record"])
    out = tmp_path_factory.mktemp("chunk")
    (out / "host").mkdir()
    (out / "host" / "chunk.c").write_text(chunk_source(tick, "chunk", TICKS))
    lib = ctypes.CDLL(str(build_library(out)))
    lib.chunk.restype = ctypes.c_int

    def run(xs: np.ndarray) -> np.ndarray:
        padded = np.resize(xs, -(-len(xs) // TICKS) * TICKS)
        records = []
        for start in range(0, len(padded), TICKS):
            z0 = np.repeat(padded[start:start + TICKS], 3)
            record = np.empty((TICKS, 4))
            arg = (ctypes.c_void_p * 1)(z0.ctypes.data)
            res = (ctypes.c_void_p * 2)(None, record.ctypes.data)
            assert lib.chunk(arg, res, None, None, 0) == 0
            records.append(record)
        return np.concatenate(records)[:len(xs)]

    return run


def _lanes_runner(directory, lanes: int):
    """xs -> (n, 4) of the batched C with ``lanes`` plants per call."""
    x, y, u, outs = _triples()
    fn = ca.Function("f", [x, y, u], [ca.vertcat(*outs)])
    (directory / "host").mkdir()
    (directory / "host" / "ops.c").write_text(batched_source(fn, "ops", lanes))
    lib = ctypes.CDLL(str(build_library(directory)))

    def run(xs: np.ndarray) -> np.ndarray:
        padded = np.resize(xs, -(-len(xs) // lanes) * lanes)
        out = np.empty((len(padded) // lanes, 4, lanes))
        for g in range(len(padded) // lanes):
            group = np.ascontiguousarray(padded[g * lanes:(g + 1) * lanes])
            args = (ctypes.c_void_p * 3)(*[group.ctypes.data] * 3)
            lib.ops(args, (ctypes.c_void_p * 1)(out[g].ctypes.data))
        return out.transpose(0, 2, 1).reshape(-1, 4)[:len(xs)]

    return run


@pytest.fixture(scope="module")
def lanes(tmp_path_factory):
    """lanes (1, 4, 8) -> the runner of :func:`_lanes_runner`."""
    return {n: _lanes_runner(tmp_path_factory.mktemp(f"lanes{n}"), n) for n in (1, 4, 8)}


def test_within_the_bound_of_the_exact_values(chunk):
    """On awkward arguments (zeros, subnormals, the tiny switch, multiples of pi/4 and pi/2
    and the doubles beside them, 1e5, the ends of the range) and random ones, sin and cos
    are within ULP_BOUND (1 ulp) of mpmath's 300-bit values; libm's are held to the same
    scale as a check of the measure (glibc: below 1 ulp)."""
    xs = np.concatenate([_awkward(), _random()])
    got = chunk(xs)
    for column, exact in ((0, mpmath.sin), (1, mpmath.cos)):
        errors = _ulps(got[:, column], xs, exact)
        worst = int(np.argmax(errors))
        assert errors[worst] <= ULP_BOUND, (exact.__name__, xs[worst], errors[worst])
    libm = _ulps(np.array([math.sin(x) for x in xs[:200]]), xs[:200], mpmath.sin)
    assert libm.max() <= 1.0


def test_the_lanes_and_the_one_value_chunk_give_the_same_bits(chunk, lanes):
    """Every lane of 1, 4 and 8 lanes gives the one-value chunk's bits, in and beyond the
    supported range, and a small argument reduced beside a larger one in its vector those it
    gets alone; sin or cos alone gives the pair's bits."""
    xs = np.concatenate([_awkward(), _random(), _outside()])
    one = chunk(xs)
    for n, run in lanes.items():
        assert same_bits(run(xs), one).all(), n
    assert same_bits(one[:, 2], one[:, 0]).all() and same_bits(one[:, 3], one[:, 1]).all()
    # |x| < 0.78 alone skips the reduction (n = 0); beside a larger lane it is reduced
    small = np.concatenate([_awkward(), _random()])
    small = small[np.abs(small) < 0.78]
    beside = np.ravel(np.column_stack([small, np.full_like(small, 2.0)]))
    assert same_bits(lanes[4](beside)[::2], chunk(small)).all()


def test_signed_zeros_and_tiny_arguments(chunk):
    """sin keeps the sign of zero and returns x itself below 2^-26 (the correctly rounded
    value there); cos of them is 1."""
    xs = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-300, -2.0**-27])
    got = chunk(xs)
    assert same_bits(got[:, 0], xs).all()
    assert (got[:, 1] == 1.0).all()


def test_beyond_the_supported_range_it_is_libms(chunk, lanes):
    """Beyond |x| = 2^20, and for inf and NaN, each lane is libm's sin and cos (the bits
    Python's math module gets from it; NaN for inf and NaN), also beside lanes in range,
    which keep the polynomial's values."""
    outside = _outside()
    got = chunk(outside)
    expected_sin = np.array([math.sin(x) if math.isfinite(x) else math.nan for x in outside])
    expected_cos = np.array([math.cos(x) if math.isfinite(x) else math.nan for x in outside])
    assert same_bits(got[:, 0], expected_sin).all() and same_bits(got[:, 1], expected_cos).all()
    mixed = np.array([0.5, 1e7, -2.0, np.nan, 3.0, -1e9, 1e-3, 2.0**20])
    inside = np.isfinite(mixed) & (np.abs(mixed) <= SUPPORTED_RANGE)
    alone = chunk(mixed[inside])
    together = lanes[8](mixed)
    assert same_bits(together[inside], alone).all()
    assert same_bits(together[~inside], chunk(mixed[~inside])).all()


def test_the_lanes_call_no_libm_sin_or_cos_on_their_path():
    """The batched C evaluates every sin and cos (paired or alone) through msrm_sincos on
    whole vectors: libm's sin and cos appear once each, in its branch for arguments beyond
    the supported range, not per lane in the tick."""
    z = ca.SX.sym("z", 3)
    record = ca.vertcat(ca.sin(z[0]), ca.cos(z[0]), ca.sin(z[1]), ca.cos(z[2]))
    tick = ca.Function("tick", [z], [z, record])
    source = batched_chunk_source(tick, "t_", 4)
    helper = sincos_source("msrm_sincos", "V", 4)
    assert helper in source
    rest = source.replace(helper, "")
    assert "sin(" not in rest.replace("msrm_sincos(", "") and "cos(" not in rest.replace(
        "msrm_sincos(", "")
    assert rest.count("msrm_sincos(") == 3
    assert helper.count("sin(x[j])") == helper.count("cos(x[j])") == 1


def test_lanes_must_be_a_power_of_two():
    for bad in (0, 3, 6):
        with pytest.raises(ValueError, match="lanes must be a power of two"):
            sincos_source("f", "V", bad)


def test_casadis_c_of_the_simulation_entries_takes_the_same_sin_and_cos(tmp_path, chunk):
    """CasADi's C with with_polynomial_sin_cos (the simulation entries' general chunk) gives
    the predicated chunk's bits for sin and cos, libm's for asin and sinh (untouched), and
    a source without <math.h> is refused."""
    from msrm_sym.codegen.backends import casadi_c
    from msrm_sym.codegen.backends.polynomial import with_polynomial_sin_cos

    x = ca.SX.sym("x")
    small = x / (1 + x * x)
    fn = ca.Function("f", [x], [ca.vertcat(ca.sin(x), ca.cos(x), ca.asin(small), ca.sinh(small))])
    source, _ = casadi_c.render("f", [fn], {"with_header": False}, text_passes=False)
    replaced = with_polynomial_sin_cos(source)
    assert "asin(" in replaced and "sinh(" in replaced
    (tmp_path / "host").mkdir()
    (tmp_path / "host" / "f.c").write_text(replaced)
    lib = ctypes.CDLL(str(build_library(tmp_path)))
    xs = np.concatenate([_awkward(), _outside()])
    got = np.empty((len(xs), 4))
    for i, value in enumerate(xs):
        arg = (ctypes.c_void_p * 1)(ctypes.cast(ctypes.pointer(ctypes.c_double(value)),
                                                ctypes.c_void_p))
        out = np.empty(4)
        w = np.empty(max(fn.sz_w(), 1))
        iw = np.empty(max(fn.sz_iw(), 1), dtype=np.int64)
        assert lib.f(arg, (ctypes.c_void_p * 1)(out.ctypes.data), iw.ctypes.data,
                     w.ctypes.data, 0) == 0
        got[i] = out
    assert same_bits(got[:, :2], chunk(xs)[:, :2]).all()
    with np.errstate(invalid="ignore", over="ignore"):
        small_x = xs / (1 + xs * xs)
    for column, libm in ((2, math.asin), (3, math.sinh)):
        expected = [libm(v) if math.isfinite(v) else math.nan for v in small_x]
        assert same_bits(got[:, column], np.array(expected)).all(), libm
    with pytest.raises(ValueError, match="math.h"):
        with_polynomial_sin_cos("double f(double x) { return sin(x); }\n")

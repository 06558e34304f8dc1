"""tanh.py's tanh: within its stated ulp bound of the exact value (mpmath) on awkward and
random arguments, the same bits one lane wide and in vector lanes, and the text pass that
puts it into CasADi's C."""

from __future__ import annotations

import ctypes

import mpmath
import numpy as np
import pytest
from emitter_cases import same_bits

from msrm_sym.artifacts.build import build_library
from msrm_sym.codegen.backends.polynomial import with_polynomial_tanh
from msrm_sym.codegen.backends.tanh import ULP_BOUND, scalar_tanh_source, tanh_source

_PROGRAM = """#include <math.h>
#include <string.h>
typedef double V __attribute__((vector_size(32)));
{lanes}{one}
void lanes(const double **arg, double **res) {{
  for (int i = 0; i + 4 <= (int)arg[1][0]; i += 4) {{
    V v, t;
    memcpy(&v, arg[0] + i, sizeof v);
    msrm_tanh4(&v, &t);
    memcpy(res[0] + i, &t, sizeof t);
  }}
}}
void one(const double **arg, double **res) {{
  for (int i = 0; i < (int)arg[1][0]; ++i) res[0][i] = msrm_tanh(arg[0][i]);
}}
"""


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """The 4-lane and the one-lane tanh, compiled as the simulation libraries are."""
    root = tmp_path_factory.mktemp("tanh")
    (root / "host").mkdir()
    (root / "host" / "tanh.c").write_text(_PROGRAM.format(
        lanes=tanh_source("msrm_tanh4", "V", 4), one=scalar_tanh_source("msrm_tanh")))
    lib = ctypes.CDLL(str(build_library(root)))

    def run(name: str, x: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(x, dtype=float)
        out = np.empty_like(x)
        count = np.array([float(x.size)])
        getattr(lib, name)((ctypes.c_void_p * 2)(x.ctypes.data, count.ctypes.data),
                           (ctypes.c_void_p * 1)(out.ctypes.data))
        return out

    return run


def _arguments() -> np.ndarray:
    """Zeros, subnormals, the edges of the reduction (2|x| = (k + 1/2) ln2 and the
    neighbouring doubles), where tanh rounds to 1, beyond the clamp at 22, and random ones
    (log-uniform over 1e-10 ... 25, uniform over [-3, 3]), with both signs."""
    rng = np.random.default_rng(20261224)
    xs = [0.0, 5e-324, 1e-310, 1e-300, 2.0**-28, 1e-8, 0.1, 0.25, 0.5, 0.55, 1.0, 2.0, 5.0,
          10.0, 18.0, 19.0, 19.1, 20.0, 21.99, 22.0, 22.01, 30.0, 710.0, 1e300, 1.7e308]
    for k in range(64):
        edge = (k + 0.5) * np.log(2.0) / 2
        xs += [np.nextafter(edge, -np.inf), edge, np.nextafter(edge, np.inf)]
    xs += list(10.0 ** rng.uniform(-10, 1.4, 3000)) + list(rng.uniform(-3, 3, 3000))
    x = np.array(xs)
    x = np.concatenate([x, -x])
    return x[: x.size // 4 * 4]


def test_tanh_is_within_its_bound_of_the_exact_value(compiled):
    x = _arguments()
    got = compiled("lanes", x)
    mpmath.mp.prec = 120
    worst = 0.0
    for xi, gi in zip(x, got):
        exact = mpmath.tanh(mpmath.mpf(float(xi)))
        ulp = np.spacing(abs(float(exact))) if exact != 0 else np.spacing(0.0)
        worst = max(worst, float(abs(mpmath.mpf(float(gi)) - exact)) / ulp)
    assert worst <= ULP_BOUND, worst
    assert np.array_equal(np.signbit(got), np.signbit(x))  # tanh(-0) = -0, odd everywhere


def test_one_lane_and_four_lanes_give_the_same_bits_and_ieee_specials(compiled):
    x = np.concatenate([_arguments()[:2000], [np.inf, -np.inf, np.nan, -0.0]])
    x = x[: x.size // 4 * 4]
    # and vectors whose lanes all take a short path (beyond 22; below 2^-28) or mix them
    x = np.concatenate([x, [30.0, 25.0, 1e300, np.inf, 1e-30, -1e-20, 5e-324, 0.0, 30.0,
                            0.3, -1e-30, np.nan]])
    lanes, one = compiled("lanes", x), compiled("one", x)
    assert same_bits(lanes, one).all()
    specials = compiled("one", np.array([np.inf, -np.inf, np.nan, -0.0]))
    assert specials[0] == 1.0 and specials[1] == -1.0 and np.isnan(specials[2])
    assert specials[3] == 0.0 and np.signbit(specials[3])


def test_the_text_pass_replaces_libm_tanh_only():
    source = ("#include <math.h>\n"
              "double f(double x) { return tanh(x) + atanh(x) + s.tanh(x) + p->tanh(x); }\n")
    replaced = with_polynomial_tanh(source)
    body = replaced.splitlines()[-1]
    assert body.count("msrm_tanh(") == 1 and "atanh(x)" in body
    assert "s.tanh(x)" in body and "p->tanh(x)" in body
    assert "double msrm_tanh(double x)" in replaced
    assert with_polynomial_tanh("#include <math.h>\nint g;\n") == "#include <math.h>\nint g;\n"
    with pytest.raises(ValueError, match="no '#include <math.h>' line"):
        with_polynomial_tanh("double f(double x) { return tanh(x); }\n")
    for bad in (0, 3, 6):
        with pytest.raises(ValueError, match="lanes must be a power of two"):
            tanh_source("f", "V", bad)

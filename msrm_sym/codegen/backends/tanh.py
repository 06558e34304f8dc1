"""tanh of doubles as C: one algorithm for vector lanes and for one value.

The counterpart of sincos.py for the other transcendental function of the closed-loop tick
(the sliding-mode laws' boundary layer, ``tanh(s / phi)``): the batched lanes (lanes.py)
evaluate it with the vector C of :func:`tanh_source`; the shared chunks (predicated.py) and
CasADi's C of the simulation entries (polynomial.py's ``with_polynomial_tanh``) with the
scalar C of :func:`scalar_tanh_source`, the same operations in the same order. So a plant
advanced alone and the same plant in a lane keep the same bits, and the lanes run it as SIMD
instructions instead of a libm call per lane.

The algorithm, with ``a = min(|x|, 22)`` (beyond 22, tanh is 1 to the last bit):

* ``e = expm1(2 a)``: Cody-Waite reduction ``2 a = k ln2 + r`` with ``k`` the nearest
  integer (ln2 in fdlibm's two parts ``ln2_hi + ln2_lo``, ``k ln2_hi`` exact for
  ``|k| < 2^11``), so ``|r| <= ln2 / 2``; ``expm1(r)`` by its Taylor polynomial of degree 14
  (the remainder below 2^-60 of the result there), evaluated in Estrin's scheme;
  ``e = 2^k expm1(r) + (2^k - 1)``, both terms exact in binary, one rounding;
* ``tanh(a) = e / (e + 2)``, and the sign of ``x`` copied onto it (so ``tanh(-0) = -0``);
  NaN gives NaN; ``tanh(x) = x`` for ``|x| < 2^-28`` (correctly rounded there).

Two branches per vector, on all its lanes at once, each giving what the full path gives:
every lane beyond 22 (or inf, NaN) takes 1 at once, every lane below 2^-28 takes ``x``; so a
lane's bits never depend on its neighbours.

Its error is at most :data:`ULP_BOUND` units in the last place (tests/test_tanh.py holds it
against mpmath on awkward and random arguments). CasADi's interpreter and the committed C
call libm's tanh, so the simulation libraries agree with them to that bound per operation,
not bit for bit (docs/design.md §8, "One sin/cos").

Written by hand for the reason sincos.py gives (no maintained vector libm can be vendored
into one generated C file with the same code path for one lane and for several).
"""

from __future__ import annotations

from .sincos import check_lanes

__all__ = ["ULP_BOUND", "scalar_tanh_source", "tanh_source"]

#: The stated error bound, in units in the last place of the exact result
#: (tests/test_tanh.py).
ULP_BOUND = 2.5

#: 1/k! for k = 2..14, the Taylor coefficients of expm1 after the linear term.
_TAYLOR = [1.0 / f for f in (2.0, 6.0, 24.0, 120.0, 720.0, 5040.0, 40320.0, 362880.0,
                             3628800.0, 39916800.0, 479001600.0, 6227020800.0,
                             87178291200.0)]


def _polynomial() -> str:
    """``(expm1(r) - r) / r^2`` as C of ``r``, ``r2``, ``r4``, ``r8``: the Taylor polynomial in
    Estrin's scheme (its terms in parallel: a dependency chain of 7 operations instead of
    Horner's 24, which the tick waits for)."""
    c = [f"{v!r}" for v in _TAYLOR]  # c[0] = 1/2! ... c[12] = 1/14!
    pair = [f"({c[i]} + r * {c[i + 1]})" for i in range(0, 12, 2)]
    return (f"(({pair[0]} + r2 * {pair[1]}) + r4 * ({pair[2]} + r2 * {pair[3]}))"
            f" + r8 * (({pair[4]} + r2 * {pair[5]}) + r4 * {c[12]})")


_TEMPLATE = """\
/* tanh of each of the {lanes} doubles of *x into *tanh_x: expm1 by Cody-Waite reduction
   and a Taylor polynomial, then e / (e + 2) (msrm_sym/codegen/backends/tanh.py). */
static inline void {name}(const {vector} *x_in, {vector} *tanh_x) {{
  typedef unsigned long long msrm_bits __attribute__((vector_size({size})));
  typedef long long msrm_ints __attribute__((vector_size({size})));
  const {vector} x = *x_in;
  const msrm_bits bits = (msrm_bits)x, sign = bits & 0x8000000000000000ULL;
  const {vector} magnitude = ({vector})(bits & 0x7fffffffffffffffULL);
  const {vector} cap = ({vector}){{0}} + 22.0;
  /* |x| < 22 (not NaN), and |x| < 2^-28, where tanh(x) = x to the last bit */
  const msrm_bits below = (msrm_bits)(magnitude < cap);
  const msrm_bits tiny = (msrm_bits)(magnitude < 3.7252902984619140625e-09);
  unsigned long long any_below = 0, all_tiny = ~0ULL;
  msrm_bits th;
  int j;
  for (j = 0; j < {lanes}; ++j) {{
    any_below |= below[j];
    all_tiny &= tiny[j];
  }}
  if (!any_below) {{ /* every lane beyond 22, inf or NaN: 1, what the path below gives */
    th = (msrm_bits)(cap - cap + 1.0);
  }} else if (all_tiny) {{
    th = (msrm_bits)magnitude;
  }} else {{
    /* a = min(|x|, 22); NaN gives 22 here and is put back below */
    const {vector} a = ({vector})(((msrm_bits)magnitude & below) | ((msrm_bits)cap & ~below));
    const {vector} y = a + a;
    /* k = y / ln2 rounded to the nearest integer (in the low bits of t), r = y - k ln2 */
    const {vector} t = y * 1.44269504088896338700e+00 + 6755399441055744.0;
    const {vector} fk = t - 6755399441055744.0;
    const {vector} r = (y - fk * 6.93147180369123816490e-01)
        - fk * 1.90821492927058770002e-10;
    /* expm1(r) = r + r^2 (1/2 + r/6 + ...), |r| <= ln2/2 */
    const {vector} r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    const {vector} em = r + r2 * ({polynomial});
    /* 2^k from the exponent bits; expm1(y) = 2^k expm1(r) + (2^k - 1) */
    const msrm_ints k = (msrm_ints)((msrm_bits)t & 0xfffULL);
    const {vector} two_k = ({vector})((msrm_bits)(k + 1023) << 52);
    const {vector} e = two_k * em + (two_k - 1.0);
    th = ((msrm_bits)(e / (e + 2.0)) & ~tiny) | ((msrm_bits)magnitude & tiny);
  }}
  {{
    const msrm_bits nan = (msrm_bits)(x != x);
    *tanh_x = ({vector})(((msrm_bits)x & nan) | ((th | sign) & ~nan));
  }}
}}
"""


def tanh_source(name: str, vector: str, lanes: int) -> str:
    """C of ``static inline void name(const V *x, V *tanh_x)`` on vectors.

    Parameters
    ----------
    name : str
        C name of the function.
    vector : str
        The C vector type of ``lanes`` doubles (GCC's ``vector_size``), declared before.
    lanes : int
        Doubles per vector (a power of two >= 1).

    Returns
    -------
    str
        The C definition.

    Raises
    ------
    ValueError
        If ``lanes`` is not a power of two >= 1.
    """
    check_lanes(lanes)
    return _TEMPLATE.format(name=name, vector=vector, lanes=lanes, size=8 * lanes,
                            polynomial=_polynomial())


_SCALAR_TEMPLATE = """\
/* tanh of one double: the operations of each lane of the vector function of
   msrm_sym/codegen/backends/tanh.py, on scalars (the same bits; a call, as libm's was, so
   the registers of the code around it stay as they were). */
static __attribute__((noinline)) double {name}(double x) {{
  unsigned long long bits, magnitude_bits, th_bits;
  double magnitude, th;
  __builtin_memcpy(&bits, &x, sizeof bits);
  magnitude_bits = bits & 0x7fffffffffffffffULL;
  __builtin_memcpy(&magnitude, &magnitude_bits, sizeof magnitude);
  if (!(magnitude < 22.0)) {{ /* beyond 22, inf or NaN (put back below) */
    th = 1.0;
  }} else if (magnitude < 3.7252902984619140625e-09) {{
    th = magnitude;
  }} else {{
    const double y = magnitude + magnitude;
    const double t = y * 1.44269504088896338700e+00 + 6755399441055744.0;
    const double fk = t - 6755399441055744.0;
    const double r = (y - fk * 6.93147180369123816490e-01) - fk * 1.90821492927058770002e-10;
    const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    const double em = r + r2 * ({polynomial});
    unsigned long long t_bits, two_k_bits;
    double two_k, e;
    __builtin_memcpy(&t_bits, &t, sizeof t_bits);
    two_k_bits = (unsigned long long)((long long)(t_bits & 0xfffULL) + 1023) << 52;
    __builtin_memcpy(&two_k, &two_k_bits, sizeof two_k);
    e = two_k * em + (two_k - 1.0);
    th = e / (e + 2.0);
  }}
  if (x != x) return x;
  __builtin_memcpy(&th_bits, &th, sizeof th_bits);
  th_bits |= bits & 0x8000000000000000ULL;
  __builtin_memcpy(&th, &th_bits, sizeof th);
  return th;
}}
"""


def scalar_tanh_source(name: str) -> str:
    """C of ``static double name(double x)``: :func:`tanh_source` on one scalar.

    The same operations in the same order on one double (so the same bits as every lane of
    the vector function, tests/test_tanh.py), as plain scalar C, and not inlined: a call, as
    libm's was (the one-lane vector form, inlined, made the paper run slower:
    benchmarks/README.md, "One tanh for scalar and lanes").

    Parameters
    ----------
    name : str
        C name of the function.

    Returns
    -------
    str
        The C definition.
    """
    return _SCALAR_TEMPLATE.format(name=name, polynomial=_polynomial())

"""sin and cos of doubles as C: one polynomial for one value and for vector lanes.

The fused engine's shared chunks (predicated.py, one value per local) and the batched lanes
(lanes.py, one vector of plants per local) both evaluate sin and cos with the C that
:func:`sincos_source` writes, on GCC's vector types: one lane for the scalar chunk, ``lanes``
for the batched tick; CasADi's C of the simulation entries calls the one-lane function too
(polynomial.py's ``with_polynomial_sin_cos``). It is the same text and the same IEEE operations
(``-ffp-contract=off``) everywhere, so a plant advanced alone and the same plant in a lane
keep the same bits, and the lanes run it as SIMD instructions instead of a libm call per
lane.

The algorithm is fdlibm's (Sun Microsystems, 1993; as in FreeBSD's msun and musl:
``e_rem_pio2.c``, ``k_sin.c``, ``k_cos.c``), written without branches on a lane's value:

* Cody-Waite reduction ``x = n pi/2 + r``: ``n`` the nearest integer to ``x 2/pi``, pi/2 in
  three parts of at most 32 significant bits (each product with ``n`` exact for
  ``|n| < 2^21``) and a fourth of 53, their sum within 2^-160 of pi/2; ``r`` carried as
  ``hi + lo`` (exact two-sums);
* the minimax polynomials of ``sin`` (degree 13) and ``cos`` (degree 14) on
  [-pi/4, pi/4] (Remez error below 2^-58), with ``lo`` as the tail of the argument;
* the quadrant ``n mod 4`` by swapping and sign bits; ``sin(x) = x`` for ``|x| < 2^-26``
  (the sign of zero kept).

Where every lane has ``|x| < 0.78`` (so ``n = 0``) the reduction is skipped: it gives
``hi = x + 0``, ``lo = 0`` there, the values that path sets, so a lane's bits do not depend
on its neighbours.

Arguments with ``|x| <= 2^20`` (:data:`SUPPORTED_RANGE`; the model's angles stay far below)
take that path, with an error of at most 1 ulp (:data:`ULP_BOUND`; tests/test_sincos.py
holds it against mpmath on awkward and random arguments). Beyond it, and for inf and NaN,
the lane calls libm's ``sin`` and ``cos`` (so no argument gets a wrong value). CasADi's
interpreter and the committed C (generated/, the firmware) call libm, so the simulation
libraries agree with them to that bound per operation, not bit for bit (docs/design.md §8,
"One sin/cos").

Written by hand because no maintained C library can be vendored into this generated C:
SLEEF needs its own build (CMake, generated per-ISA headers) and dispatches to per-ISA
kernels, which would give the scalar chunk and the lanes different code paths; the entries
here are single C files compiled on first use, on any C99 compiler with GCC's vector
extensions (GCC, Clang).
"""

from __future__ import annotations

__all__ = ["SUPPORTED_RANGE", "ULP_BOUND", "check_lanes", "scalar_sincos_source",
           "sincos_source"]

#: The largest |x| [rad] the polynomial path takes (then |n| < 2^20, and the reduction's
#: products are exact); beyond it, and for inf and NaN, libm's sin and cos.
SUPPORTED_RANGE = 2.0**20
#: The stated error bound of the polynomial path, in units in the last place of the exact
#: result (tests/test_sincos.py).
ULP_BOUND = 1.0

_TEMPLATE = """\
/* sin and cos of each of the {lanes} doubles of *x into *sin_x, *cos_x: fdlibm's algorithm
   (msrm_sym/codegen/backends/sincos.py); libm's for |x| > 2^20, inf and NaN. */
static inline void {name}(const {vector} *x_in, {vector} *sin_x, {vector} *cos_x) {{
  typedef unsigned long long msrm_bits __attribute__((vector_size({size})));
  const {vector} x = *x_in;
  const msrm_bits bits = (msrm_bits)x, abs_bits = bits & 0x7fffffffffffffffULL;
  const msrm_bits small = (msrm_bits)(abs_bits < 0x3fe8f5c28f5c28f6ULL); /* |x| < 0.78 */
  unsigned long long all_small = ~0ULL;
  {vector} hi, lo;
  msrm_bits n;
  int j;
  for (j = 0; j < {lanes}; ++j) all_small &= small[j];
  if (all_small) {{ /* n = 0: what the reduction below gives there, bit for bit */
    hi = x + 0.0;
    lo = hi - hi;
    n = (msrm_bits)lo;
  }} else {{
    /* n = x 2/pi rounded to the nearest integer: fn, and n in the low bits of y */
    const {vector} y = x * 6.36619772367581382433e-01 + 6755399441055744.0;
    const {vector} fn = y - 6755399441055744.0;
    /* x - n pi/2 = hi + lo: pi/2 in parts of 31, 32, 28 and 53 bits (fdlibm's pio2_1,
       pio2_2, pio2_3, pio2_3t), n times each of the first three exact; two-sums */
    const {vector} r0 = x - fn * 1.57079632673412561417e+00;
    const {vector} p2 = fn * 6.07710050630396597660e-11;
    const {vector} p3 = fn * 2.02226624871116645580e-21;
    const {vector} a = r0 - p2, a_v = a - r0, a_err = (r0 - (a - a_v)) + (-p2 - a_v);
    const {vector} b = a - p3, b_v = b - a, b_err = (a - (b - b_v)) + (-p3 - b_v);
    const {vector} tail = (a_err + b_err) - fn * 8.47842766036889956997e-32;
    const {vector} hi_v = (hi = b + tail) - b;
    lo = (b - (hi - hi_v)) + (tail - hi_v);
    n = (msrm_bits)y;
  }}
  {{
    /* fdlibm's kernels (k_sin.c, k_cos.c) on [-pi/4, pi/4], lo the argument's tail */
    const {vector} z = hi * hi, w = z * z, v = z * hi;
    const {vector} rs = 8.33333333332248946124e-03 + z * (-1.98412698298579493134e-04
        + z * 2.75573137070700676789e-06) + z * w * (-2.50507602534068634195e-08
        + z * 1.58969099521155010221e-10);
    const {vector} sin_r = hi - ((z * (0.5 * lo - v * rs) - lo)
        - v * -1.66666666666666324348e-01);
    const {vector} rc = z * (4.16666666666666019037e-02 + z * (-1.38888888888741095749e-03
        + z * 2.48015872894767294178e-05)) + w * w * (-2.75573143513906633035e-07
        + z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11));
    const {vector} hz = 0.5 * z, one_hz = 1.0 - hz;
    const {vector} cos_r = one_hz + (((1.0 - one_hz) - hz) + (z * rc - hi * lo));
    /* quadrant n mod 4: sin and cos swapped for odd n; sign of sin from bit 1 of n, of cos
       from bit 1 of n + 1; sin x = x for |x| < 2^-26 (so sin(-0) = -0) */
    const msrm_bits odd = -(n & 1), tiny = (msrm_bits)(abs_bits < 0x3e50000000000000ULL);
    const msrm_bits s = ((((msrm_bits)cos_r & odd) | ((msrm_bits)sin_r & ~odd))
                         ^ ((n & 2) << 62));
    msrm_bits c = ((((msrm_bits)sin_r & odd) | ((msrm_bits)cos_r & ~odd))
                   ^ (((n + 1) & 2) << 62));
    msrm_bits sin_bits = (bits & tiny) | (s & ~tiny);
    if (!all_small) {{ /* beyond 2^20, inf and NaN: libm's sin and cos, lane by lane */
      const msrm_bits outside = (msrm_bits)(abs_bits > 0x4130000000000000ULL);
      unsigned long long any_outside = 0;
      for (j = 0; j < {lanes}; ++j) any_outside |= outside[j];
      if (__builtin_expect(any_outside != 0, 0)) {{
        double libm_sin[{lanes}], libm_cos[{lanes}];
        {vector} ls, lc;
        for (j = 0; j < {lanes}; ++j) {{
          libm_sin[j] = outside[j] ? sin(x[j]) : 0.0;
          libm_cos[j] = outside[j] ? cos(x[j]) : 0.0;
        }}
        __builtin_memcpy(&ls, libm_sin, sizeof ls);
        __builtin_memcpy(&lc, libm_cos, sizeof lc);
        sin_bits = ((msrm_bits)ls & outside) | (sin_bits & ~outside);
        c = ((msrm_bits)lc & outside) | (c & ~outside);
      }}
    }}
    *sin_x = ({vector})sin_bits;
    *cos_x = ({vector})c;
  }}
}}
"""


def check_lanes(lanes: int) -> None:
    """Refuse a lane count that is not a power of two >= 1.

    Parameters
    ----------
    lanes : int
        Doubles per vector.

    Raises
    ------
    ValueError
        If ``lanes`` is not a power of two >= 1.
    """
    if lanes < 1 or lanes & (lanes - 1):
        raise ValueError(f"lanes must be a power of two >= 1, got {lanes}")


def sincos_source(name: str, vector: str, lanes: int) -> str:
    """C of ``static inline void name(const V *x, V *sin_x, V *cos_x)`` on vectors.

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
        The C definition (it needs ``<math.h>`` for the calls beyond :data:`SUPPORTED_RANGE`).

    Raises
    ------
    ValueError
        If ``lanes`` is not a power of two >= 1.
    """
    check_lanes(lanes)
    return _TEMPLATE.format(name=name, vector=vector, lanes=lanes, size=8 * lanes)


def scalar_sincos_source(name: str) -> str:
    """C of ``static inline void name(double x, double *sin_x, double *cos_x)``.

    The one-lane instance of :func:`sincos_source`: the same operations as every lane of
    the vector one.

    Parameters
    ----------
    name : str
        C name of the function.

    Returns
    -------
    str
        The C definitions (a one-double vector type ``{name}_v1``, its vector function
        ``{name}_v1`` and ``name``).
    """
    vector = f"{name}_d1"
    return (f"typedef double {vector} __attribute__((vector_size(8)));\n"
            + sincos_source(f"{name}_v1", vector, 1)
            + f"static inline void {name}(double x, double *sin_x, double *cos_x) {{\n"
            f"  const {vector} v = {{x}};\n"
            f"  {vector} s, c;\n"
            f"  {name}_v1(&v, &s, &c);\n"
            "  *sin_x = s[0];\n"
            "  *cos_x = c[0];\n"
            "}\n")

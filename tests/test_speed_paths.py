"""The structured mass-matrix solve and the host compiler flags."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from msrm_sym.artifacts import build
from msrm_sym.symbolic.dynamics import spd_solve


@pytest.mark.parametrize("n,k", [(1, 1), (2, 1), (4, 1), (4, 3), (6, 2)])
def test_spd_solve_matches_numpy(n, k):
    """The unrolled LDL^T solve equals numpy's LU solve on random SPD
    matrices (condition numbers up to ~1e4) to a relative 1e-12."""
    a_sym, b_sym = ca.SX.sym("a", n, n), ca.SX.sym("b", n, k)
    solve = ca.Function("solve", [a_sym, b_sym], [spd_solve(a_sym, b_sym)])
    rng = np.random.default_rng(n * 10 + k)
    for _ in range(20):
        q, _ = np.linalg.qr(rng.normal(size=(n, n)))
        a = q @ np.diag(np.logspace(0, rng.uniform(0, 4), n)) @ q.T
        a = 0.5 * (a + a.T)
        b = rng.normal(size=(n, k))
        expected = np.linalg.solve(a, b)
        got = np.asarray(solve(a, b))
        assert np.allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_spd_solve_reads_only_the_lower_triangle():
    """The factorisation uses A[i, j] with i >= j only (M is symmetrised upstream)."""
    a_sym, b_sym = ca.SX.sym("a", 3, 3), ca.SX.sym("b", 3)
    x = spd_solve(a_sym, b_sym)
    upper = [a_sym[i, j] for i in range(3) for j in range(i + 1, 3)]
    assert not any(ca.depends_on(x, u) for u in upper)


def test_portable_flags_when_asked(monkeypatch):
    """$MSRM_PORTABLE_BUILD (the wheel's prebuild) gives the portable flags,
    without -march=native; otherwise native flags, when the compiler takes them, key apart."""
    monkeypatch.setenv(build.PORTABLE_ENV, "1")
    assert build.host_cflags() == build.HOST_CFLAGS
    assert not any(f.startswith("-march") for f in build.HOST_CFLAGS)
    assert "-ffp-contract=off" in build.HOST_CFLAGS
    monkeypatch.delenv(build.PORTABLE_ENV)
    native = build.host_cflags()
    assert native[: len(build.HOST_CFLAGS)] == build.HOST_CFLAGS
    if native != build.HOST_CFLAGS:
        assert "-march=native" in native
        from msrm_sym._paths import generated_dir

        assert build.library_key(generated_dir(), native) != build.library_key(generated_dir())


def test_arc_functions_against_mpmath_on_both_branches():
    """The shared closed form (one sin/cos pair, one reciprocal) and the
    Taylor branch agree with 80-digit S, Cf, G on 0 <= u <= 400 to 4e-16 absolute."""
    import mpmath

    from msrm_sym.symbolic.smooth import arc_moment_sq, sinc_sq, versine_sq

    u = ca.SX.sym("u")
    fn = ca.Function("arc", [u], [ca.vertcat(sinc_sq(u), versine_sq(u), arc_moment_sq(u))])
    mpmath.mp.dps = 80
    for value in [0.0, 1e-20, 1e-8, 0.3, 0.999999, 1.0, 1.000001, 2.0, 9.87, 36.0, 100.0, 400.0]:
        x = mpmath.sqrt(mpmath.mpf(value))
        ref = ([1, mpmath.mpf(1) / 2, mpmath.mpf(1) / 6] if value == 0 else
               [mpmath.sin(x) / x, (1 - mpmath.cos(x)) / x**2, (x - mpmath.sin(x)) / x**3])
        got = np.asarray(fn(value)).ravel()
        for g, r in zip(got, ref):
            assert abs(g - float(r)) < 4e-16, (value, g, r)

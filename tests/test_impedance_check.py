"""Theorem 2 checker against independent closed forms (numpy, dense grids) and SymPy.

The reference values here never call the checker's code: each condition is written out by
hand for the profile at hand and evaluated with numpy on a dense time grid.
"""

from __future__ import annotations

import json
import math

import casadi as ca
import numpy as np
import pytest
import sympy as sp

from msrm_sym.analysis.impedance_check import (
    ALPHA_SEARCH_MAX,
    ImpedanceCheck,
    check_impedance,
    repair_profile,
)
from msrm_sym.control.profiles import (
    ParametricProfile,
    Table2VariableProfile,
    UserProfile,
    get_profile,
)

WM, WK = math.pi / 5, math.pi / 2


def table2_cond2(t, alpha, k_scale=1.0):
    """Condition 2 of Eq. 28 for Table 2 with C = Mdot + alpha M, reduced by hand
    (docs/design.md §4): (2 alpha^2 + 2 alpha) Mdot + Kdot - 2 alpha K."""
    m_dot = 10 * WM * np.cos(WM * t)
    k = 30 + 20 * k_scale * np.sin(WK * t)
    k_dot = 20 * k_scale * WK * np.cos(WK * t)
    return (2 * alpha**2 + 2 * alpha) * m_dot + k_dot - 2 * alpha * k


def bisect(predicate, good, bad, iterations=45):
    for _ in range(iterations):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if predicate(mid) else (good, mid)
    return good


def runs(t, failing):
    """[t_first, t_last] of each run of True in ``failing`` (dense-grid reference)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], failing.astype(np.int8), [0]])))
    return [(t[a], t[b - 1]) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


# ----------------------------------------------------------------------------- Table 2
def test_table2_over_10_s_admissible_alpha_matches_independent_derivation():
    t = np.linspace(0.0, 10.0, 200001)

    def ok(alpha):
        return table2_cond2(t, alpha).max() <= 0.0

    assert ok(1.0) and not ok(0.5) and not ok(4.0)
    low, high = bisect(ok, 1.0, 0.5), bisect(ok, 1.0, 4.0)
    assert low == pytest.approx(0.86, abs=0.005) and high == pytest.approx(2.91, abs=0.01)

    check = check_impedance("table2-variable", alpha=1.0, t_end=10.0)
    assert check.holds and all(c.holds for c in check.conditions)
    assert check.alpha_range == pytest.approx((low, high), abs=1e-6)
    assert len(check.alpha_intervals) == 1
    cond1, cond2 = check.conditions
    assert abs(cond1.max_lhs) < 1e-9  # identically 0 for C = Mdot + alpha M
    assert cond2.max_lhs == pytest.approx(table2_cond2(t, 1.0).max(), rel=1e-9)
    assert cond1.violations == () and cond2.violations == ()


def test_table2_over_20_s_fails_for_every_alpha_and_where():
    # a positive maximum over a subset of times proves the failure: a coarser grid suffices
    coarse = np.linspace(0.0, 20.0, 4001)
    alphas = np.geomspace(1e-3, 1e3, 1201)
    worst = table2_cond2(coarse[:, None], alphas[None, :]).max(axis=0)
    assert worst.min() > 0.0  # no alpha passes
    t = np.linspace(0.0, 20.0, 200001)

    check = check_impedance("table2-variable", alpha=1.0, t_end=20.0)
    assert not check.holds
    assert check.alpha_range is None and check.alpha_intervals == ()
    cond1, cond2 = check.conditions
    assert cond1.holds and not cond2.holds
    failing = table2_cond2(t, 1.0) > 0.0
    reference = runs(t, failing)
    assert len(cond2.violations) == len(reference) == 2
    for (a, b), (ra, rb) in zip(cond2.violations, reference, strict=True):
        assert a == pytest.approx(ra, abs=2e-4) and b == pytest.approx(rb, abs=2e-4)
    # docs/design.md §4: near t = 11 s
    assert cond2.violations[0][0] == pytest.approx(11.0, abs=0.05)
    assert cond2.fraction_violated == pytest.approx(failing.mean(), abs=1e-3)
    assert cond2.fraction_violated == pytest.approx(0.08, abs=0.005)  # docs/design.md §4: about 8 %
    # the grid maximum is a lower bound of the true one, close to it on this dense grid
    assert 0.0 <= cond2.max_lhs - table2_cond2(t, 1.0).max() < 1e-6
    # with alpha = None the profile's own alpha (C = Mdot + alpha M) is checked
    auto = check_impedance("table2-variable", t_end=20.0)
    assert auto.alpha == 1.0 and auto.alpha_rule == "profile" and not auto.holds


def test_violation_ends_are_roots_not_grid_points():
    coarse = check_impedance("table2-variable", alpha=1.0, t_end=20.0, n_points=201)
    fine = check_impedance("table2-variable", alpha=1.0, t_end=20.0, n_points=20001)
    ends = np.array(coarse.conditions[1].violations).ravel()
    np.testing.assert_allclose(ends, np.array(fine.conditions[1].violations).ravel(), atol=1e-8)
    # the ends are where lhs = tolerance (RTOL relative to the terms), i.e. roots of lhs
    assert np.max(np.abs(table2_cond2(ends, 1.0))) <= coarse.tolerance + 1e-12


def test_a_violation_between_two_grid_points_is_found():
    """Constant M, C; K = 30 + 20 sin(wk t): condition 2 is Kdot - 2 alpha K, whose peaks
    just exceed 0 for alpha slightly below 10 pi / sqrt(2000)."""
    alpha = 0.7024
    profile = ParametricProfile(m0=15, c0=20, k0=30, k1=20, wk=WK)
    grid = np.linspace(0.0, 10.0, 41)

    def cond2(t):
        return 20 * WK * np.cos(WK * t) - 2 * alpha * (30 + 20 * np.sin(WK * t))

    assert cond2(grid).max() < 0.0  # every grid point passes
    dense = np.linspace(0.0, 10.0, 1000001)
    reference = runs(dense, cond2(dense) > 0.0)
    assert len(reference) >= 2
    check = check_impedance(profile, alpha=alpha, t_end=10.0, n_points=41)
    result = check.conditions[1]
    assert not result.holds and len(result.violations) == len(reference)
    for (a, b), (ra, rb) in zip(result.violations, reference, strict=True):
        assert a == pytest.approx(ra, abs=1e-5) and b == pytest.approx(rb, abs=1e-5)
    assert result.max_lhs == pytest.approx(cond2(dense).max(), rel=1e-6)


# ----------------------------------------------------------------------------- alpha rules
def uncoupled(t, alpha, m0, m1, wm, c0, k0, k1, wk):
    """(cond1, cond2) of Eq. 28 for M = m0 + m1 sin(wm t), C = c0, K = k0 + k1 sin(wk t)."""
    m = m0 + m1 * np.sin(wm * t)
    m_dot = m1 * wm * np.cos(wm * t)
    m_ddot = -m1 * wm**2 * np.sin(wm * t)
    k = k0 + k1 * np.sin(wk * t)
    k_dot = k1 * wk * np.cos(wk * t)
    cond1 = m_dot + alpha * m - c0
    cond2 = (alpha**2 + 2 * alpha) * m_dot - alpha * m_ddot + k_dot - 2 * alpha * k
    return cond1, cond2


def test_invariable_profile_alpha_by_eq34():
    check = check_impedance("table2-invariable", t_end=20.0)
    assert check.alpha_rule == "eq34"
    assert check.alpha == pytest.approx(4.0 / 3.0, rel=1e-12)  # (20 - 0) / 15
    assert check.holds and check.alpha_range[0] == 0.0
    assert check.alpha_range[1] == pytest.approx(4.0 / 3.0, rel=1e-10)
    assert check.conditions[1].max_lhs == pytest.approx(-2 * 4 / 3 * 30, rel=1e-12)


def test_eq34_for_a_variable_mass_with_independent_damping():
    kw = dict(m0=15, m1=5, wm=1.0, c0=40, k0=30, k1=10, wk=2.0)
    t = np.linspace(0.0, 10.0, 400001)
    m = 15 + 5 * np.sin(t)
    expected = ((40 - 5 * np.cos(t)) / m).min()  # Eq. 34 with the sign of Eq. 35
    check = check_impedance(ParametricProfile(**kw), t_end=10.0)
    assert check.alpha_rule == "eq34" and check.holds
    assert check.alpha == pytest.approx(expected, rel=1e-8)
    c1, c2 = uncoupled(t, check.alpha, **kw)
    assert check.conditions[0].max_lhs == pytest.approx(c1.max(), abs=1e-8)
    assert check.conditions[1].max_lhs == pytest.approx(c2.max(), rel=1e-8)


def test_midpoint_rule_when_eq34_fails_condition_2():
    kw = dict(m0=15, m1=5, wm=2.0, c0=80, k0=30, k1=17, wk=2.0)
    t = np.linspace(0.0, 10.0, 200001)
    a34 = ((80 - 10 * np.cos(2 * t)) / (15 + 5 * np.sin(2 * t))).min()
    assert uncoupled(t, a34, **kw)[1].max() > 0.0  # the Eq. 34 alpha fails condition 2

    def ok(alpha):
        return all(c.max() <= 0.0 for c in uncoupled(t, alpha, **kw))

    check = check_impedance(ParametricProfile(**kw), t_end=10.0)
    assert check.alpha_rule == "alpha_range_midpoint" and check.holds
    low, high = check.alpha_range
    assert check.alpha == pytest.approx(0.5 * (low + high))
    assert ok(check.alpha)
    assert low == pytest.approx(bisect(ok, check.alpha, 0.0), abs=1e-6)
    assert high == pytest.approx(bisect(ok, check.alpha, a34), abs=1e-6)


def test_fallback_when_no_alpha_passes():
    check = check_impedance(ParametricProfile(m0=15, m1=10, wm=2.0, c0=5, k0=30), t_end=5.0)
    assert check.alpha_rule == "profile_fallback" and check.alpha == 1.0
    assert check.alpha_range is None and not check.holds


def test_given_alpha_for_coupled_damping_changes_c():
    check = check_impedance("table2-variable", alpha=2.0, t_end=10.0)
    assert check.alpha_rule == "given" and check.alpha == 2.0
    assert abs(check.conditions[0].max_lhs) < 1e-9  # C = Mdot + 2 M: still identically 0
    t = np.linspace(0.0, 10.0, 100001)
    assert check.conditions[1].max_lhs == pytest.approx(table2_cond2(t, 2.0).max(), rel=1e-8)
    assert check.profile["alpha"] == 1.0  # the profile object itself is unchanged


# ----------------------------------------------------------------------------- other forms
def test_derived_form_is_the_derivative_of_the_proofs_lyapunov_function():
    t, a = sp.symbols("t alpha", positive=True)
    m, c, k, xi = (sp.Function(name)(t) for name in ("M", "C", "K", "Xi"))
    xi_dot = xi.diff(t)
    xi_ddot = -(c * xi_dot + k * xi) / m  # Eq. 27 with tau_e = 0
    mu = -(a**2) * m - a * m.diff(t) + k + a * c  # the proof's choice
    upsilon = xi_dot + a * xi
    v = (m * upsilon**2 + mu * xi**2) / 2  # Eq. 29
    v_dot = v.diff(t).subs(xi.diff(t, 2), xi_ddot)
    cond1 = m.diff(t) / 2 + a * m - c
    cond2 = k.diff(t) + a * c.diff(t) - a * m.diff(t, 2) - 2 * a * k
    assert sp.simplify(sp.expand(v_dot - (cond1 * xi_dot**2 + cond2 * xi**2 / 2))) == 0

    # for Table 2 the derived condition 1 is -Mdot / 2: fails while M decreases
    check = check_impedance("table2-variable", t_end=10.0, form="derived")
    first = check.conditions[0]
    assert check.form == "derived" and not first.holds and check.alpha_range is None
    assert np.array(first.violations) == pytest.approx(np.array([[2.5, 7.5]]), abs=1e-9)
    assert first.max_lhs == pytest.approx(math.pi, rel=1e-9)  # max of -Mdot/2 = 2 pi / 2
    grid = np.linspace(0.0, 10.0, 200001)
    m_dot = 10 * WM * np.cos(WM * grid)
    k = 30 + 20 * np.sin(WK * grid)
    derived2 = 20 * WK * np.cos(WK * grid) + m_dot - 2 * k  # Kdot + alpha^2 Mdot - 2 alpha K
    assert check.conditions[1].max_lhs == pytest.approx(derived2.max(), rel=1e-8)


def test_matrix_profile_uses_the_largest_eigenvalue():
    """diag(Table 2 mass, 15) with C = Mdot + alpha M: the admissible alpha set is the
    intersection of those of the two scalar entries."""

    def stiffness(t):
        return 30 + 20 * ca.sin(WK * t)

    matrix = UserProfile(lambda t: ca.diag(ca.vertcat(15 + 10 * ca.sin(WM * t), 15.0)),
                         stiffness, alpha=1.0)  # fmt: skip
    check = check_impedance(matrix, t_end=10.0, n_points=2001)
    t = np.linspace(0.0, 10.0, 100001)

    def ok(alpha):
        second = 20 * WK * np.cos(WK * t) - 2 * alpha * (30 + 20 * np.sin(WK * t))
        return table2_cond2(t, alpha).max() <= 0.0 and second.max() <= 0.0

    assert check.holds and ok(1.0)
    assert check.alpha_range == pytest.approx(
        (bisect(ok, 1.0, 0.1), bisect(ok, 1.0, 5.0)), abs=1e-6
    )
    assert check.conditions[1].max_lhs == pytest.approx(
        max(table2_cond2(t, 1.0).max(), (20 * WK * np.cos(WK * t) - 60 - 40 * np.sin(WK * t))
            .max()), rel=1e-7)  # fmt: skip


# ----------------------------------------------------------------------------- repair
def test_repair_scales_the_stiffness_amplitude_to_the_largest_passing_value():
    t = np.linspace(0.0, 20.0, 200001)
    s_star = bisect(lambda s: table2_cond2(t, 1.0, s).max() <= 0.0, 0.0, 1.0)
    repaired, check = repair_profile("table2-variable", t_end=20.0)
    assert isinstance(repaired, ParametricProfile) and check.holds
    assert repaired.name == "table2-variable-repaired"
    assert repaired["k1"] == pytest.approx(20.0 * math.floor(s_star * 1e4) / 1e4, abs=20e-4)
    assert repaired["k1"] <= 20.0 * s_star
    unchanged = {k: v for k, v in repaired.parameters.items() if k != "k1"}
    assert unchanged == {k: v for k, v in Table2VariableProfile().parameters.items() if k != "k1"}
    assert table2_cond2(t, 1.0, repaired["k1"] / 20.0).max() <= 0.0
    assert "k1 20 ->" in check.notes[-1]


def test_repair_of_a_passing_profile_returns_it_unchanged():
    profile = get_profile("table2-variable")
    same, check = repair_profile(profile, t_end=10.0)
    assert same is profile and check.holds


def test_repair_errors():
    user = UserProfile(lambda t: 15.0, lambda t: 30 + 29 * ca.sin(5 * t), damping=lambda t: 1.0)
    with pytest.raises(ValueError, match="parametric"):
        repair_profile(user, t_end=5.0)
    with pytest.raises(ValueError, match="constant stiffness"):
        repair_profile("table2-invariable", t_end=5.0, alpha=3.0)  # cond1: 45 - 20 > 0
    wavy = ParametricProfile(m0=15, c0=20, k0=30, k1=5, wk=1.0)
    with pytest.raises(ValueError, match="even with constant stiffness"):
        repair_profile(wavy, t_end=5.0, alpha=3.0)


# ----------------------------------------------------------------------------- interface
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(t_end=0.0), "t_end must be finite and > 0"),
        (dict(t_end=-3.0), "-3.0"),
        (dict(t_end=float("nan")), "t_end"),
        (dict(t_end="soon"), "t_end must be a number"),
        (dict(n_points=0), "n_points must be an integer >= 3, got 0"),
        (dict(n_points=-5), "got -5"),
        (dict(n_points=2.5), "n_points"),
        (dict(n_points=True), "n_points"),
        (dict(alpha=0.0), "alpha must be finite and > 0"),
        (dict(alpha=-1.0), "alpha"),
        (dict(form="exact"), r"'exact'.*paper.*derived"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        check_impedance("table2-variable", **kwargs)


def test_unknown_profile_name_lists_choices():
    with pytest.raises(ValueError, match=r"'table3'.*valid choices: table2-variable"):
        check_impedance("table3")
    with pytest.raises(ValueError, match="ImpedanceProfile"):
        check_impedance(42)


def test_result_serialises_and_prints():
    check = check_impedance("table2-variable", alpha=1.0, t_end=20.0)
    assert isinstance(check, ImpedanceCheck)
    data = json.loads(json.dumps(check.to_dict()))
    assert data["holds"] is False and data["alpha_range"] is None
    assert data["alpha"] == 1.0 and data["alpha_rule"] == "given"
    assert [c["name"] for c in data["conditions"]] == ["cond1", "cond2"]
    assert len(data["conditions"][1]["violations"]) == 2
    assert data["assumptions"]["positive_definite"] is True
    text = str(check)
    assert "cond2" in text and "NO" in text and "FAILS" in text and "[10.99" in text
    passing = check_impedance("table2-invariable", t_end=5.0).to_dict()
    assert passing["alpha_range"][0] == 0.0 and passing["holds"] is True
    unbounded = check_impedance(ParametricProfile(m0=15, c0=1e9, k0=30), t_end=1.0)
    assert unbounded.alpha_range[1] == math.inf
    assert unbounded.to_dict()["alpha_range"][1] is None
    assert f"{ALPHA_SEARCH_MAX:g}" in str(unbounded)

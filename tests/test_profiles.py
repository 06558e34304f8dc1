"""Impedance profiles: parameter layout, CasADi expressions, evaluation, registry, errors."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from msrm_sym.control import profiles as pr


def table2_by_hand(t, alpha=1.0):
    """Table 2 variable profile and its time derivatives written out by hand."""
    wm, wk = math.pi / 5, math.pi / 2
    m = 15 + 10 * np.sin(wm * t)
    m_dot = 10 * wm * np.cos(wm * t)
    m_ddot = -10 * wm**2 * np.sin(wm * t)
    k = 30 + 20 * np.sin(wk * t)
    k_dot = 20 * wk * np.cos(wk * t)
    return dict(M=m, Mdot=m_dot, Mddot=m_ddot, C=m_dot + alpha * m,
                Cdot=m_ddot + alpha * m_dot, K=k, Kdot=k_dot)  # fmt: skip


def test_parameter_layout_and_table2_vectors():
    assert pr.PROFILE_PARAMETER_NAMES == (
        "m0", "m1", "wm", "c0", "c1", "wc", "beta", "alpha", "k0", "k1", "wk",
    )  # fmt: skip
    assert pr.PARAMETER_NAMES is pr.PROFILE_PARAMETER_NAMES
    assert pr.N_PARAMETERS == 11 and set(pr.PARAMETER_UNITS) == set(pr.PARAMETER_NAMES)
    np.testing.assert_array_equal(
        pr.get_profile("table2-variable", alpha=1.5).parameter_vector(),
        [15, 10, math.pi / 5, 0, 0, 0, 1, 1.5, 30, 20, math.pi / 2],
    )
    np.testing.assert_array_equal(
        pr.get_profile("table2-invariable").parameter_vector(),
        [15, 0, 0, 20, 0, 0, 0, 1, 30, 0, 0],
    )
    np.testing.assert_array_equal(pr.table2_vector(False, 2.0)[[0, 3, 7, 8]], [15, 20, 2, 30])
    np.testing.assert_array_equal(
        pr.table2_vector(True), pr.Table2VariableProfile().parameter_vector()
    )


@pytest.mark.parametrize("alpha", [1.0, 0.7])
def test_profile_terms_match_closed_form(alpha):
    p = pr.table2_vector(True, alpha)
    for t in (0.0, 0.37, 2.5, 7.9, 13.3):
        terms = pr.profile_terms(t, p)
        expected = table2_by_hand(t, alpha)
        for name in pr.ProfileTerms._fields:
            assert float(getattr(terms, name)) == pytest.approx(
                expected[name], rel=1e-14, abs=1e-13
            ), name


def test_profile_expressions_is_symbolic_in_t_and_the_parameter_vector():
    """The controller step's use: SX t and SX p in, differentiable SX out."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p", pr.N_PARAMETERS)
    m, c, k, alpha = pr.profile_expressions(t, p)
    assert all(isinstance(x, ca.SX) for x in (m, c, k, alpha))
    f = ca.Function("f", [t, p], [m, ca.jacobian(m, t), c, ca.jacobian(c, t), k, alpha])
    for vec, a in ((pr.table2_vector(True, 1.3), 1.3), (pr.table2_vector(False), 1.0)):
        m_v, md_v, c_v, cd_v, k_v, a_v = (float(x) for x in f(4.2, vec))
        if vec[6] == 1.0:
            ref = table2_by_hand(4.2, a)
            assert (m_v, md_v, c_v, cd_v, k_v) == pytest.approx(
                (ref["M"], ref["Mdot"], ref["C"], ref["Cdot"], ref["K"]), rel=1e-14
            )
        else:
            assert (m_v, md_v, c_v, cd_v, k_v) == (15.0, 0.0, 20.0, 0.0, 30.0)
        assert a_v == a
    # t may be an expression: the derivatives are still time derivatives evaluated at t
    t0 = ca.SX.sym("t0")
    terms = pr.profile_terms(t0 + 0.5, pr.table2_vector(True))
    value = ca.Function("g", [t0], [terms.Mdot])(1.0)
    assert float(value) == pytest.approx(table2_by_hand(1.5)["Mdot"], rel=1e-14)
    with pytest.raises(ValueError, match="11 entries"):
        pr.profile_expressions(t, np.zeros(5))


def test_numeric_and_symbolic_evaluation():
    prof = pr.get_profile("table2-variable", alpha=2.0)
    ref = table2_by_hand(1.7, 2.0)
    assert isinstance(prof.mass(1.7), float)
    assert prof.mass(1.7) == pytest.approx(ref["M"], rel=1e-15)
    assert prof.damping(1.7) == pytest.approx(ref["C"], rel=1e-14)
    assert prof.stiffness(1.7) == pytest.approx(ref["K"], rel=1e-15)
    times = np.linspace(0.0, 20.0, 7)
    np.testing.assert_allclose(prof.damping(times), table2_by_hand(times, 2.0)["C"], rtol=1e-14)
    assert prof.stiffness(times).shape == (7,)
    t = ca.SX.sym("t")
    assert isinstance(prof.stiffness(t), ca.SX)
    assert float(ca.Function("k", [t], [prof.stiffness(t)])(1.7)) == pytest.approx(ref["K"])


def test_registry_and_errors():
    assert set(pr.PROFILE_NAMES) == {"table2-variable", "table2-invariable", "constant",
                                     "parametric"}  # fmt: skip
    with pytest.raises(ValueError, match=r"'wobbly'.*table2-variable.*table2-invariable"):
        pr.get_profile("wobbly")
    with pytest.raises(ValueError, match="table2-variable"):
        pr.get_profile("table2-variable", beta=0)
    const = pr.get_profile("constant", m=2.0, c=3.0, k=4.0)
    assert (const.mass(0.0), const.damping(5.0), const.stiffness(9.0)) == (2.0, 3.0, 4.0)
    assert not const.damping_follows_alpha
    assert pr.get_profile("table2-variable").damping_follows_alpha
    par = pr.get_profile("parametric", m0=2, k0=3, c0=1)
    assert par.describe() == "M = 2, C = 1, K = 3"


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(m0=5, m1=6, wm=1.0, k0=1), "M_d must stay positive"),
        (dict(m0=5, k0=1, k1=-2, wk=1.0), "K_d must stay positive"),
        (dict(m0=1, k0=1, beta=0.5), "beta must be 0"),
        (dict(m0=1, k0=1, alpha=0.0), "alpha must be > 0"),
        (dict(m0=1, k0=1, c1=float("nan")), "finite"),
        (dict(m0=1, k0=1, stiffness=3), "unknown profile parameter"),
        (dict(m0="x", k0=1), "must be a number"),
    ],
)
def test_parametric_validation(kw, match):
    with pytest.raises(ValueError, match=match):
        pr.ParametricProfile(**kw)


def test_parametric_copies():
    prof = pr.Table2VariableProfile()
    assert pr.ParametricProfile.from_vector(prof.parameter_vector(), name=prof.name) == prof
    assert prof.with_alpha(2.0)["alpha"] == 2.0 and prof["alpha"] == 1.0
    rep = prof.scaled_stiffness(amplitude=0.5)
    assert rep["k1"] == 10.0 and rep["wk"] == prof["wk"] and rep.name.endswith("-repaired")
    assert prof.replace(k0=40.0)["k0"] == 40.0
    with pytest.raises(ValueError, match="unknown profile parameter"):
        prof.replace(q=1.0)
    with pytest.raises(ValueError, match="11 entries"):
        pr.ParametricProfile.from_vector([1.0, 2.0])
    info = prof.to_dict()
    assert info["family"] == "parametric" and info["parameters"]["k1"] == 20.0
    assert prof.max_frequency() == pytest.approx(math.pi / 2)
    assert hash(prof) == hash(pr.Table2VariableProfile())


def test_user_profile_alpha_form_and_matrix():
    user = pr.UserProfile(lambda t: 15 + 10 * ca.sin(math.pi * t / 5),
                          lambda t: 30 + 20 * ca.sin(math.pi * t / 2), alpha=1.2)  # fmt: skip
    ref = table2_by_hand(3.3, 1.2)
    assert user.damping(3.3) == pytest.approx(ref["C"], rel=1e-14)
    assert user.damping_follows_alpha and user.with_alpha(2.0).alpha == 2.0
    with pytest.raises(pr.NotParametricError, match="run-time parameter vector"):
        user.parameter_vector()
    assert issubclass(pr.NotParametricError, TypeError)
    assert user.to_dict()["family"] == "user"

    matrix = pr.UserProfile(lambda t: ca.diag(ca.vertcat(2 + ca.sin(t), 3.0)), 5.0,
                            damping=lambda t: 7.0)  # fmt: skip
    assert not matrix.damping_follows_alpha
    np.testing.assert_allclose(matrix.mass(0.5), np.diag([2 + math.sin(0.5), 3.0]))
    np.testing.assert_allclose(matrix.stiffness(0.0), 5.0 * np.eye(2))  # scalar -> times I
    assert matrix.damping(np.array([0.0, 1.0, 2.0])).shape == (3, 2, 2)


def test_user_profile_errors():
    with pytest.raises(ValueError, match="either|damping"):
        pr.UserProfile(lambda t: 1.0, lambda t: 1.0)
    free = ca.SX.sym("free")
    with pytest.raises(ValueError, match="t only"):
        pr.UserProfile(lambda t: 1 + free * t, lambda t: 1.0, alpha=1.0)
    with pytest.raises(ValueError, match="square"):
        pr.UserProfile(lambda t: ca.SX.ones(2, 1), lambda t: 1.0, alpha=1.0)
    with pytest.raises(ValueError, match="one size"):
        pr.UserProfile(lambda t: ca.SX.eye(2), lambda t: ca.SX.eye(3), alpha=1.0)
    with pytest.raises(ValueError, match="alpha must be > 0"):
        pr.UserProfile(lambda t: 1.0, lambda t: 1.0, alpha=-1.0)

"""The independent SymPy reference model: sanity checks, and agreement with the CasADi model.

The reference (``msrm_sym.reference``) is derived from docs/design.md §2-3 independently of
``msrm_sym.symbolic``; the first group of tests checks it against hand-derived facts (straight
pose, circular arc, Euler-Lagrange identities), the second compares the CasADi model through
the public API at random states.
"""

from __future__ import annotations

import dataclasses
import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from msrm_sym.params import RobotParams
from msrm_sym.reference import (
    derive,
    directional_derivatives,
    evaluate,
    simplified_one_module,
    to_float,
    write_latex,
)
from msrm_sym.reference.sympy_model import (
    THETA,
    arc_centre_of_mass,
    arc_position,
    module_transform,
)

STRUCTURES = [(1, "tip"), (2, "tip"), (1, "arc_com"), (2, "arc_com")]


@pytest.fixture(scope="session")
def ref_models():
    """All reference derivations used by the tests (derived once; n = 2 takes a few s)."""
    return {key: derive(*key) for key in STRUCTURES}


def _rel(a, b) -> float:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    den = np.linalg.norm(b)
    num = np.linalg.norm(a - b)
    return float(num / den) if den > 0 else float(num)


def _mp_rel(a, b):
    num = mpmath.mnorm(a - b, "F")
    den = mpmath.mnorm(b, "F")
    return num / den if den else num


def _random_state(rng, n, kappa_range=(0.05, 10.0)):
    q = []
    for _ in range(n):
        kappa = rng.uniform(*kappa_range) * rng.choice([-1.0, 1.0])
        phi = math.pi - rng.uniform(0.0, 2.0 * math.pi)  # (-pi, pi]
        q += [kappa, phi]
    qd = rng.uniform(-2.0, 2.0, 2 * n)
    tau = rng.uniform(-0.2, 0.2, 2 * n)
    return np.array(q), qd, tau


# ============================================================================ reference only
@pytest.mark.parametrize("key", STRUCTURES)
def test_straight_pose(ref_models, key):
    n = key[0]
    q = [0.0, 0.7, 0.0, -2.1][: 2 * n]
    res = evaluate(ref_models[key], q, dps=40)
    with mpmath.workdps(40):
        expected = mpmath.eye(4)
        expected[2, 3] = n * mpmath.mpf(RobotParams().length)
        assert _mp_rel(res["tip_pose"], expected) < mpmath.mpf(10) ** -38


def test_planar_arc_symbolic():
    """phi = 0: the closed form is exactly the circular arc in the x-z plane."""
    kappa, length = sp.symbols("kappa l", positive=True)
    th = kappa * length
    expected = sp.Matrix(
        [
            [sp.cos(th), 0, sp.sin(th), (1 - sp.cos(th)) / kappa],
            [0, 1, 0, 0],
            [-sp.sin(th), 0, sp.cos(th), sp.sin(th) / kappa],
            [0, 0, 0, 1],
        ]
    )
    diff = (module_transform(kappa, 0, length) - expected).applyfunc(sp.simplify)
    assert diff == sp.zeros(4, 4)


@pytest.mark.parametrize("kappa", [-7.0, -0.3, 0.01, 2.5, 20.0])
def test_planar_arc_numeric(ref_models, kappa):
    res = evaluate(ref_models[(1, "tip")], [kappa, 0.0], dps=40)
    with mpmath.workdps(40):
        k = mpmath.mpf(kappa)
        th = k * mpmath.mpf(RobotParams().length)
        c, s = mpmath.cos(th), mpmath.sin(th)
        expected = mpmath.matrix(
            [[c, 0, s, (1 - c) / k], [0, 1, 0, 0], [-s, 0, c, s / k], [0, 0, 0, 1]]
        )
        assert _mp_rel(res["tip_pose"], expected) < mpmath.mpf(10) ** -35


def test_rotation_is_tangent_frame():
    """R is orthonormal, det 1, and its z column is the arc tangent dp/dl (docs/design.md §2)."""
    kappa, phi, length = sp.symbols("kappa phi l", real=True)
    h = module_transform(kappa, phi, length)
    rot = h[:3, :3]
    assert (rot.T * rot - sp.eye(3)).applyfunc(sp.simplify) == sp.zeros(3, 3)
    assert sp.simplify(rot.det()) == 1
    tangent = h[:3, 3].diff(length)
    assert (tangent - rot[:, 2]).applyfunc(sp.simplify) == sp.zeros(3, 1)


@pytest.mark.parametrize("kappa,phi", [(3.0, 0.4), (-1.5, -2.0), (1e-9, 1.0)])
def test_two_equal_modules_are_one_long_arc(ref_models, kappa, phi):
    """Chaining: two modules with equal (kappa, phi) form one arc of length 2 l."""
    res = evaluate(ref_models[(2, "tip")], [kappa, phi, kappa, phi], dps=40)
    k, p, length = sp.symbols("k p L", real=True)
    single = sp.lambdify((k, p, length), module_transform(k, p, length), modules="mpmath")
    with mpmath.workdps(200):
        expected = mpmath.matrix(
            single(
                mpmath.mpf(kappa), mpmath.mpf(phi), 2 * mpmath.mpf(RobotParams().length)
            ).tolist()
        )
    with mpmath.workdps(40):
        assert _mp_rel(res["tip_pose"], expected) < mpmath.mpf(10) ** -35


@pytest.mark.parametrize("kappa", [-4.0, 0.2, 9.0])
def test_arc_centre_of_mass_against_quadrature(kappa):
    k, p, length = sp.symbols("k p L", real=True)
    com = sp.lambdify((k, p, length), arc_centre_of_mass(k, p, length), modules="mpmath")
    pos = sp.lambdify((k, p, length), arc_position(k, p, length), modules="mpmath")
    with mpmath.workdps(30):
        l_, phi = mpmath.mpf("0.15"), mpmath.mpf("0.8")
        got = mpmath.matrix(com(mpmath.mpf(kappa), phi, l_).tolist())
        for i in range(3):
            quad = mpmath.quad(lambda s, i=i: pos(mpmath.mpf(kappa), phi, s)[i, 0], [0, l_]) / l_
            assert abs(got[i] - quad) < mpmath.mpf(10) ** -25


@pytest.mark.parametrize("location,factor", [("tip", 4), ("arc_com", 36)])
def test_one_module_at_zero_curvature_analytic(ref_models, location, factor):
    """Hand-derived limits at kappa = 0: |dp/dkappa| = l^2/2 (tip) or l^2/6 (arc centre)."""
    rp = RobotParams(n_modules=1, mass_location=location)
    phi = -0.9
    res = evaluate(ref_models[(1, location)], [0.0, phi], dps=45)
    with mpmath.workdps(45):
        l_, m = mpmath.mpf(rp.length), mpmath.mpf(rp.mass)
        expected_m = mpmath.diag(
            [m * l_**4 / factor + mpmath.mpf(rp.J_psi) * l_**2, mpmath.mpf(rp.J_phi)]
        )
        expected_n = mpmath.matrix([0, mpmath.mpf(rp.k_phi) * mpmath.mpf(phi)])
        assert _mp_rel(res["M"], expected_m) < mpmath.mpf(10) ** -40
        assert _mp_rel(res["N"], expected_n) < mpmath.mpf(10) ** -40


@pytest.mark.parametrize("key", STRUCTURES)
def test_mass_matrix_spd_and_skew_symmetry(ref_models, key):
    n, _ = key
    rng = np.random.default_rng(11)
    for trial in range(8):
        q, qd, _tau = _random_state(rng, n, (0.0, 12.0))
        if trial == 0:
            q[::2] = 0.0
        res = evaluate(ref_models[key], q, qd, dps=30)
        with mpmath.workdps(30):
            mass, skew = res["M"], res["Mdot"] - 2 * res["C"]
            assert _mp_rel(mass.T, mass) == 0
            assert min(mpmath.eigsy(mass)[0]) > 0
            scale = mpmath.mnorm(res["Mdot"], "F") + mpmath.mnorm(res["C"], "F")
            assert mpmath.mnorm(skew + skew.T, "F") < mpmath.mpf(10) ** -25 * scale


@pytest.mark.parametrize("key", [(1, "tip"), (2, "tip"), (2, "arc_com")])
def test_coriolis_matches_euler_lagrange(ref_models, key):
    """C qd = d/dt(dT/dqd) - M qdd - dT/dq = Mdot qd - dT/dq (direct Euler-Lagrange)."""
    model = ref_models[key]
    dtdq = sp.lambdify(
        [list(model.q), list(model.qd), list(model.params)],
        [model.T.diff(x) for x in model.q],
        modules="mpmath",
        cse=True,
    )
    rng = np.random.default_rng(5)
    pvec = RobotParams(n_modules=key[0], mass_location=key[1]).to_vector()
    for _ in range(4):
        q, qd, _ = _random_state(rng, key[0], (0.3, 8.0))
        res = evaluate(model, q, qd, dps=40)
        with mpmath.workdps(80):
            grad = mpmath.matrix(
                dtdq(
                    [mpmath.mpf(v) for v in q],
                    [mpmath.mpf(v) for v in qd],
                    [mpmath.mpf(v) for v in pvec],
                )
            )
            qdm = mpmath.matrix([mpmath.mpf(v) for v in qd])
            lhs = res["C"] * qdm
            rhs = res["Mdot"] * qdm - grad
            assert _mp_rel(lhs, rhs) < mpmath.mpf(10) ** -35


def test_forward_dynamics_power_balance(ref_models):
    """dE/dt = qd . (tau - D qd) with damping: checks qdd, C, N and D together."""
    model = ref_models[(2, "tip")]
    rp = dataclasses.replace(RobotParams(), damping_psi=0.3, damping_phi=0.02)
    rng = np.random.default_rng(3)
    q, qd, tau = _random_state(rng, 2)
    res = evaluate(model, q, qd, tau, params=rp, dps=40)
    with mpmath.workdps(40):
        qdm = mpmath.matrix([mpmath.mpf(v) for v in qd])
        taum = mpmath.matrix([mpmath.mpf(v) for v in tau])
        l_ = mpmath.mpf(rp.length)
        damp = mpmath.diag([l_**2 * mpmath.mpf(rp.damping_psi), mpmath.mpf(rp.damping_phi)] * 2)
        # dE/dt = qd^T M qdd + 0.5 qd^T Mdot qd + N^T qd
        de = (qdm.T * res["M"] * res["qdd"])[0] + (qdm.T * res["Mdot"] * qdm)[0] / 2
        de += (res["N"].T * qdm)[0]
        power = (qdm.T * (taum - damp * qdm))[0]
        assert abs(de - power) < mpmath.mpf(10) ** -35 * (abs(power) + 1)


@pytest.mark.parametrize("kappa", [1e-12, 1e-6, 1e-2, 1.0, 20.0])
def test_precision_two_levels_agree(ref_models, kappa):
    """The precision strategy: dps = 50 and dps = 80 agree to 50 digits at every kappa."""
    model = ref_models[(2, "tip")]
    q, qd, tau = [kappa, 0.3, kappa, -1.2], [0.4, -0.7, 1.1, 0.2], [0.05, -0.02, 0.01, 0.03]
    a = evaluate(model, q, qd, tau, dps=50)
    b = evaluate(model, q, qd, tau, dps=80)
    with mpmath.workdps(80):
        for key in ("tip_pose", "M", "C", "N", "qdd"):
            assert _mp_rel(a[key], b[key]) < mpmath.mpf(10) ** -49, key


def test_precision_at_zero_curvature(ref_models):
    """kappa = 0 is evaluated at 1e-60; the O(kappa) error is checked against 1e-90 and -1e-60
    and the no-verify heuristic precision against the verified one."""
    model = ref_models[(2, "arc_com")]
    q, qd, tau = [0.0, 0.3, 0.0, -1.2], [0.4, -0.7, 1.1, 0.2], [0.05, -0.02, 0.01, 0.03]
    a = evaluate(model, q, qd, tau, dps=50)
    b = evaluate(model, q, qd, tau, dps=50, kappa_zero="1e-90")
    c = evaluate(model, [-1e-60, 0.3, -1e-60, -1.2], qd, tau, dps=50)
    d = evaluate(model, q, qd, tau, dps=50, verify=False)
    with mpmath.workdps(60):
        for key in ("tip_pose", "M", "C", "N", "qdd"):
            assert _mp_rel(a[key], b[key]) < mpmath.mpf(10) ** -50, key
            assert _mp_rel(a[key], c[key]) < mpmath.mpf(10) ** -50, key
            assert _mp_rel(a[key], d[key]) < mpmath.mpf(10) ** -50, key


def test_kappa_zero_is_used_as_given(ref_models):
    """``kappa_zero`` stands in for a zero kappa exactly as if q held that decimal string:
    it was converted at mpmath's default 15 digits, outside the working precision, so a
    stand-in of more digits became another number (0.1000000000000000000001 became 0.1)."""
    model = ref_models[(2, "arc_com")]
    zero = "0.1000000000000000000001"
    qd, tau = [0.4, -0.7, 1.1, 0.2], [0.05, -0.02, 0.01, 0.03]
    a = evaluate(model, [0.0, 0.3, 0.0, -1.2], qd, tau, dps=50, kappa_zero=zero)
    b = evaluate(model, [zero, 0.3, zero, -1.2], qd, tau, dps=50)
    c = evaluate(model, ["0.1", 0.3, "0.1", -1.2], qd, tau, dps=50)
    with mpmath.workdps(60):
        for key in ("tip_pose", "M", "C", "N", "qdd"):
            assert _mp_rel(a[key], b[key]) < mpmath.mpf(10) ** -50, key
        assert _mp_rel(a["M"], c["M"]) > mpmath.mpf(10) ** -30  # the 1e-22 is seen


@pytest.mark.parametrize("location", ["tip", "arc_com"])
def test_simplified_one_module_matches_raw(ref_models, location, tmp_path):
    """The simplified n = 1 expressions (docs/model.md) equal the raw derivation."""
    simple = simplified_one_module(location)
    model = simple["model"]
    rp = RobotParams(n_modules=1, mass_location=location)
    subs = dict(zip(model.params, rp.to_vector().tolist(), strict=True))
    kappa, phi = 2.7, -0.4
    subs.update({model.q[0]: kappa, model.q[1]: phi, THETA: kappa * rp.length})
    raw = to_float(evaluate(model, [kappa, phi], params=rp, dps=30))
    zero = to_float(evaluate(model, [0.0, phi], params=rp, dps=30))
    for key, want in (("M", raw["M"]), ("N", raw["N"]), ("M0", zero["M"]), ("N0", zero["N"])):
        got = np.array(simple[key].evalf(30, subs=subs).tolist(), dtype=float)
        assert _rel(got.reshape(np.shape(want)), want) < 1e-14, key
    path = write_latex(tmp_path / "latex.md")
    text = path.read_text()
    assert text.count("$$") == 12 and "J_{\\psi}" in text


@pytest.mark.parametrize("kappa", [1e-3, 0.7, -6.0])
def test_directional_derivatives_match_sympy(ref_models, kappa):
    """The finite-difference derivatives of order 1-3 against exact SymPy derivatives (n = 1)."""
    model = ref_models[(1, "tip")]
    direction = [5.0, 0.7]
    exprs = []
    for f in (model.tip_pose, model.M, model.N):
        for _order in range(3):
            f = sum(
                (f.diff(x) * sp.Rational(d) for x, d in zip(model.q, direction, strict=True)),
                sp.zeros(*f.shape),
            )
            exprs.append(f)
    fn = sp.lambdify([list(model.q), list(model.params)], exprs, modules="mpmath", cse=True)
    got = directional_derivatives(model, [kappa, 0.4], direction, names=("tip_pose", "M", "N"))
    pvec = RobotParams(n_modules=1).to_vector()
    with mpmath.workdps(300):  # the closed form at kappa = 1e-3 cancels about 30 digits
        exact = fn([mpmath.mpf(kappa), mpmath.mpf(0.4)], [mpmath.mpf(v) for v in pvec])
        exact = [mpmath.matrix(e.tolist()) for e in exact]
        for i, name in enumerate(("tip_pose", "M", "N")):
            for order in range(3):
                ref = exact[3 * i + order]
                err = mpmath.mnorm(got[name][order] - ref, "F")
                assert err < mpmath.mpf(10) ** -30 * (mpmath.mnorm(ref, "F") + 1e-3), (name, order)


# ============================================================================ against CasADi
def _compare_random(ref_models, symbolic_model, n, location, count, seed):
    ref = ref_models[(n, location)]
    cas = symbolic_model(n, location)
    rng = np.random.default_rng(seed)
    worst = {}
    for _ in range(count):
        q, qd, tau = _random_state(rng, n)
        want = to_float(evaluate(ref, q, qd, tau, dps=20))
        got = {
            "tip_pose": cas.tip_pose(q),
            "M": cas.mass_matrix(q),
            "C": cas.coriolis_matrix(q, qd),
            "N": cas.potential_forces(q),
            "T": cas.kinetic_energy(q, qd),
            "U": cas.potential_energy(q),
            "qdd": cas.forward_dynamics(q, qd, tau),
        }
        for key, value in got.items():
            value = np.asarray(value, dtype=float).reshape(np.shape(want[key]))
            err = _rel(value, want[key])
            if err > worst.get(key, (-1.0,))[0]:
                worst[key] = (err, q.tolist())
    bad = {k: v for k, v in worst.items() if not v[0] <= 1e-10}
    assert not bad, f"relative errors above 1e-10 (error, q): {bad}"


@pytest.mark.parametrize("n", [1, 2])
def test_casadi_matches_reference_tip(ref_models, symbolic_model, n):
    _compare_random(ref_models, symbolic_model, n, "tip", 50, seed=100 + n)


@pytest.mark.parametrize("n", [1, 2])
def test_casadi_matches_reference_arc_com(ref_models, symbolic_model, n):
    _compare_random(ref_models, symbolic_model, n, "arc_com", 10, seed=200 + n)

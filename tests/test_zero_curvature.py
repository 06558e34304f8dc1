"""The CasADi model at and near zero curvature, against the 50-digit SymPy/mpmath reference.

docs/design.md §2: values and derivatives (to third order) must be exact to ~1e-13 relative at
kappa = 0, 1e-12, ... although the closed form is 0/0 there. The reference
(``msrm_sym.reference``) evaluates the plain closed form with mpmath at a working precision
raised by the digits that the cancellation loses (see ``evaluate``), so it is an independent
value to compare with at every kappa.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from msrm_sym.params import RobotParams
from msrm_sym.reference import derive, directional_derivatives, evaluate, to_float

#: ... 7 and -20 put theta = kappa l past the series/closed-form switch at |theta| = 1, the
#: negative one checking that the (kappa, phi) closed forms, which take the signed theta
#: directly (symbolic/smooth.py), are even in it.
KAPPAS = [0.0, 1e-12, 1e-8, 1e-6, 1e-4, 1e-2, 1.0, 7.0, 20.0, -1e-8, -20.0]
PHIS = [0.3, -1.2]
STRUCTURES = [(2, "tip"), (1, "tip"), (2, "arc_com")]
TOL = 1e-12


def _state(n, kappa):
    rng = np.random.default_rng(7 + n)
    q = np.array([v for i in range(n) for v in (kappa, PHIS[i % 2])])
    return q, rng.uniform(-1.5, 1.5, 2 * n), rng.uniform(-0.2, 0.2, 2 * n)


def _rel(a, b, floor: float = 0.0) -> float:
    """Norm-wise relative error of a against b, relative to max(|b|, floor)."""
    a = np.asarray(a, dtype=float).reshape(np.shape(b))
    den = max(float(np.linalg.norm(b)), floor)
    return float(np.linalg.norm(a - b) / den) if den > 0 else float(np.linalg.norm(a))


@pytest.mark.parametrize("key", STRUCTURES, ids=lambda k: f"{k[0]}-{k[1]}")
@pytest.mark.parametrize("kappa", KAPPAS)
def test_values_near_zero_curvature(symbolic_model, key, kappa):
    n, location = key
    cas = symbolic_model(*key)
    q, qd, tau = _state(n, kappa)
    want = to_float(evaluate(derive(n, location), q, qd, tau, dps=50))
    got = {
        "tip_pose": cas.tip_pose(q),
        "M": cas.mass_matrix(q),
        "C": cas.coriolis_matrix(q, qd),
        "N": cas.potential_forces(q),
        "qdd": cas.forward_dynamics(q, qd, tau),
    }
    # C vanishes at kappa = 0 for one module (M is even in kappa): there the reference is
    # O(1e-60) and the error is measured against the scale |M| |qd| l of dM/dkappa kappadot.
    floor = {"C": np.linalg.norm(want["M"]) * np.linalg.norm(qd) * RobotParams().length}
    errors = {name: _rel(value, want[name], floor.get(name, 0.0)) for name, value in got.items()}
    bad = {name: f"{err:.2e}" for name, err in errors.items() if not err <= TOL}
    assert not bad, f"relative error above {TOL} at q={q.tolist()}: {bad}"


# ---------------------------------------------------------------------------- no NaN at 0
def _inputs(fn: ca.Function, model, q, qd, tau, cables):
    values = {"q": q, "qd": qd, "tau": tau, "params": model.param_vector, "cables": cables,
              "s": 0.7}
    args = []
    for i in range(fn.n_in()):
        name = fn.name_in(i)
        assert name in values, f"{fn.name()}: unknown input {name!r}; extend this test"
        args.append(ca.DM(np.reshape(values[name], fn.size_in(i), order="F")))
    return args


def _non_finite(cas, q, qd, tau, cables, with_cables: bool) -> list[str]:
    bad = []
    for name, fn in cas.functions.items():
        if ("cables" in fn.name_in()) != with_cables:
            continue
        for i, out in enumerate(fn.call(_inputs(fn, cas, q, qd, tau, cables))):
            if not np.all(np.isfinite(np.asarray(out))):
                bad.append(f"{name}:{fn.name_out(i)}")
    return bad


@pytest.mark.parametrize("key", STRUCTURES, ids=lambda k: f"{k[0]}-{k[1]}")
def test_configuration_functions_finite_at_zero_curvature(symbolic_model, key):
    """Every function of (q, qd, tau, params) in model.functions is finite at kappa = 0."""
    cas = symbolic_model(*key)
    q, qd, tau = _state(key[0], 0.0)
    bad = _non_finite(cas, q, qd, tau, None, with_cables=False)
    assert not bad, f"NaN/inf at kappa = 0: {bad}"


@pytest.mark.parametrize("key", STRUCTURES, ids=lambda k: f"{k[0]}-{k[1]}")
def test_actuator_functions_report_the_straight_pose_singularity(symbolic_model, key):
    """kappa(l1, l2, l3) is a cone (sqrt of a quadratic form) at l1 = l2 = l3 and the phi row
    grows like 1/kappa, so J_AC = dq/dl does not exist at the straight pose. The inverse map
    itself is finite there (phi = 0 by convention); the Jacobians raise a clear ValueError
    instead of returning a silent NaN (docs/design.md §2: maps that invert J must say so)."""
    cas = symbolic_model(*key)
    q, _, _ = _state(key[0], 0.0)
    cables = cas.cable_lengths(q)
    assert np.all(np.isfinite(cables))
    assert np.all(np.isfinite(cas.configuration_from_cables(cables)))
    for name in ("actuator_jacobian", "actuator_tip_jacobian"):
        with pytest.raises(ValueError, match="singular at zero curvature"):
            cas.call(name, cables)


#: Reference quantity -> name of the CasADi function in ``model.functions``.
FUNCTION_OF = {
    "tip_pose": "tip_pose",
    "M": "mass_matrix",
    "N": "potential_forces",
    "qdd": "forward_dynamics",
}
DERIVATIVE_FUNCTIONS = list(FUNCTION_OF.values())


@pytest.mark.parametrize("key", STRUCTURES, ids=lambda k: f"{k[0]}-{k[1]}")
@pytest.mark.parametrize("name", DERIVATIVE_FUNCTIONS)
def test_derivatives_finite_at_zero_curvature(symbolic_model, key, name):
    """d/dq, d2/dq2, d3/dq3 (SX, repeated ca.jacobian) at kappa = 0 exactly: all finite."""
    cas = symbolic_model(*key)
    n = key[0]
    fn = cas.functions[name]
    q0, qd, tau = _state(n, 0.0)
    qs = ca.SX.sym("q", 2 * n)
    args = []
    for i in range(fn.n_in()):
        if fn.name_in(i) == "q":
            args.append(qs)
        else:
            args.append(_inputs(fn, cas, q0, qd, tau, None)[i])
    expr = ca.vec(fn.call(args)[0])
    derivs = []
    for _order in range(3):
        expr = ca.vec(ca.jacobian(expr, qs))
        derivs.append(expr)
    eval_fn = ca.Function("d", [qs], derivs)
    bad = []
    for order, value in enumerate(eval_fn(ca.DM(q0)), start=1):
        value = np.asarray(value)
        if not np.all(np.isfinite(value)):
            bad.append((order, int(np.sum(~np.isfinite(value)))))
    assert not bad, f"{name}: non-finite derivatives (order, count) at kappa = 0: {bad}"


# ---------------------------------------------------------------------------- derivatives
DERIVATIVE_KAPPAS = [0.0, 1e-12, 1e-8, 1e-4, 1e-2, 1.0, 7.0, 20.0, -20.0]


def _casadi_directional(fn: ca.Function, model, q0, direction, qd, tau) -> list[np.ndarray]:
    """d^k/dt^k vec(f(q0 + t direction)) at t = 0, k = 1..3, by CasADi AD on SX."""
    t = ca.SX.sym("t")
    values = {
        "q": ca.DM(q0) + t * ca.DM(direction),
        "qd": ca.DM(qd),
        "tau": ca.DM(tau),
        "params": ca.DM(model.param_vector),
    }
    expr = ca.vec(fn.call([values[fn.name_in(i)] for i in range(fn.n_in())])[0])
    derivs = []
    for _order in range(3):
        expr = ca.jacobian(expr, t)
        derivs.append(expr)
    return [np.asarray(x).ravel() for x in ca.Function("dir", [t], derivs)(0)]


def _mp_vec(value) -> np.ndarray:
    return np.array([float(value[i, j]) for j in range(value.cols) for i in range(value.rows)])


@pytest.mark.parametrize("key", STRUCTURES, ids=lambda k: f"{k[0]}-{k[1]}")
@pytest.mark.parametrize("kappa", DERIVATIVE_KAPPAS)
def test_derivative_values_near_zero_curvature(symbolic_model, key, kappa):
    """Orders 1-3 along a direction, CasADi AD against high-precision central differences of
    the 50-digit reference (``directional_derivatives``), at and near kappa = 0.

    The direction has kappa components of order 1/l, so every quantity changes by O(1) of its
    size over t = 1; the error is relative to max(|d^k f|, |f|).
    """
    n, location = key
    cas = symbolic_model(*key)
    ref = derive(n, location)
    q0, qd, tau = _state(n, kappa)
    direction = np.array([v for i in range(n) for v in ((5.0, 0.7), (-4.0, -0.9))[i % 2]])
    want = directional_derivatives(ref, q0, direction, qd, tau)
    values = to_float(evaluate(ref, q0, qd, tau, dps=30))
    bad = {}
    for name, fname in FUNCTION_OF.items():
        got = _casadi_directional(cas.functions[fname], cas, q0, direction, qd, tau)
        for order in range(3):
            ref_d = _mp_vec(want[name][order])
            scale = max(np.linalg.norm(ref_d), np.linalg.norm(values[name]))
            err = np.linalg.norm(got[order] - ref_d) / scale
            if not err <= TOL:
                bad[f"{name} order {order + 1}"] = f"{err:.2e}"
    assert not bad, f"derivative errors above {TOL} at q={q0.tolist()}: {bad}"

"""The peer benchmark's kappa-safe closed forms (benchmarks/peers.py, peer_jax.py): the entire
arc functions, the PCC module written with them, the written-out Cholesky solve, the batch's
start states at kappa = 0, and the JAX peers' M and h at and near kappa = 0.

Independent values: each arc function against its closed form differentiated by SymPy and
evaluated with 60 digits (and the straight module's limits at kappa = 0 by hand); the
Cholesky solve against numpy.linalg.solve; the JAX peers' M and h against msrm_sym's
compiled model (another derivation: series about frozen points, CasADi).
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
pytest.importorskip("scipy")  # closed_loop's odeint rollout

import bench_peers  # noqa: E402
import peer_jax  # noqa: E402
import peers  # noqa: E402

import msrm_sym as ms  # noqa: E402

X = sp.Symbol("x")
ZERO_ORDER = {"F": sp.sin(X) / X, "G": (1 - sp.cos(X)) / X**2}
POINTS = [0.0, 1e-9, -1e-3, 0.3, 1.999, 2.0, 2.001, -3.0, 10.0, 100.0]


def reference(family: str, order: int, x: float) -> float:
    """E_order(x) = (-1/x d/dx)^order E_0 by SymPy, evaluated with 60 digits (x = 1e-40
    for 0: the functions are entire and even, so the value at 0 to 1e-80)."""
    expr = ZERO_ORDER[family]
    for _ in range(order):
        expr = -sp.diff(expr, X) / X
    at = sp.Rational(1, 10**40) if x == 0 else sp.nsimplify(x, rational=True)
    return float(sp.N(expr.subs(X, at), 60, maxn=600))


@pytest.mark.parametrize("family", ["F", "G"])
@pytest.mark.parametrize("order", [0, 1, 2, 3])
def test_arc_functions_match_their_closed_forms_to_1e_13(family, order):
    """Series below |x| = 2, closed form above: relative 1e-13 everywhere, x = 0 included
    (where the closed form alone is 0/0)."""
    for x in POINTS:
        got = float(peers.arc_function(family, order, np.array(x)))
        want = reference(family, order, x)
        assert abs(got - want) <= 1e-13 * abs(want), (family, order, x, got, want)


def test_arc_functions_at_zero_are_the_hand_values():
    """F_0(0) = 1, F_1(0) = 1/3, F_2(0) = 1/15 (1 / (2n + 1)!!); G_0(0) = 1/2,
    G_1(0) = 1/12 (the series of (1 - cos x)/x^2 = 1/2 - x^2/24 + ...)."""
    at = {("F", 0): 1.0, ("F", 1): 1 / 3, ("F", 2): 1 / 15, ("G", 0): 0.5, ("G", 1): 1 / 12}
    for (family, order), want in at.items():
        assert float(peers.arc_function(family, order, np.array(0.0))) == pytest.approx(
            want, rel=1e-15)


def test_entire_module_equals_the_plain_form_and_is_straight_at_zero():
    """pcc_module(entire=True) is the plain closed form (kappa = 0.7 and -2.3, 30 digits),
    and at kappa = 0 the straight module [0, 0, l] with R = I (the plain form is 0/0)."""
    kappa, phi, length = sp.symbols("kappa phi l")
    rot_e, pos_e = peers.pcc_module(kappa, phi, length, entire=True)
    rot_p, pos_p = peers.pcc_module(kappa, phi, length, entire=False)
    ns = peers.arc_namespace(np)
    entire = sp.lambdify((kappa, phi, length), [rot_e, pos_e], modules=[ns, "numpy"])
    for k in (0.7, -2.3):
        want = [np.array(sp.N(m.subs({kappa: k, phi: 0.4, length: 0.15}), 30), dtype=float)
                for m in (rot_p, pos_p)]
        got = entire(k, 0.4, 0.15)
        for g, w in zip(got, want):
            np.testing.assert_allclose(np.asarray(g, float), w, rtol=1e-14, atol=1e-16)
    rot0, pos0 = (np.asarray(m, float) for m in entire(0.0, 0.4, 0.15))
    np.testing.assert_allclose(rot0, np.eye(3), atol=1e-16)
    np.testing.assert_allclose(pos0.ravel(), [0.0, 0.0, 0.15], atol=1e-16)


def test_written_out_cholesky_solve_matches_numpy():
    """cholesky_solve (scalar operations, used by the closed-form JAX peer) solves random
    symmetric positive definite 4x4 systems as numpy.linalg.solve does (1e-13)."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        a = rng.normal(size=(4, 4))
        spd = a @ a.T + 0.1 * np.eye(4)
        b = rng.normal(size=4)
        got = np.array(peer_jax.cholesky_solve(spd.tolist(), b.tolist(), np))
        np.testing.assert_allclose(got, np.linalg.solve(spd, b), rtol=1e-13, atol=1e-13)


def test_batch_starts_include_kappa_zero():
    """Every fourth plant of the timed batch starts at a curvature of NEAR_ZERO_KAPPA (0
    exactly among them), the others at the benchmark's X0."""
    x0s = bench_peers.batch_starts(24)
    assert (x0s[1::4] == bench_peers.X0).all()
    assert 0.0 in x0s[::4, 0] and 0.0 in x0s[::4, 2]
    assert set(x0s[::4, 0]) <= set(bench_peers.NEAR_ZERO_KAPPA)


STATES = [bench_peers.KAPPA_ZERO_STATES[0], bench_peers.KAPPA_ZERO_STATES[1],
          np.array([0.5, 0.2, 0.4, 0.1, 0.3, -0.2, 0.5, 0.1]),
          np.array([20.0, -0.7, -17.0, 1.1, 0.4, 0.2, -0.6, 0.3])]  # theta > 2: closed form

#: Run in a child process: JAX starts threads, and a test process that has imported it must
#: not fork afterwards (the studies' process pools do), so the suite never imports it itself.
_JAX_CHILD = r"""
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import peer_jax, peers
import msrm_sym as ms
states = [np.array(x) for x in json.loads(sys.argv[2])]
p = peers.peer_parameters(ms.RobotParams())
out = {}
for kind in peer_jax.MODELS:
    model = peer_jax.JaxPD(kind)
    out[kind] = [[np.asarray(v).tolist() for v in model.mass_and_bias(x[:4], x[4:], p)]
                 for x in states]
try:
    peer_jax.JaxPD("hand")
    out["refused"] = ""
except ValueError as exc:
    out["refused"] = str(exc)
print("RESULT " + json.dumps(out))
"""


@pytest.fixture(scope="module")
def jax_peers():
    """Each JAX peer's (M, h) at every state of STATES, computed in a child process."""
    if importlib.util.find_spec("jax") is None:  # not imported here: see _JAX_CHILD
        pytest.skip("jax not installed; the optional extra `jax` adds the JAX peers: "
                    '`.venv/bin/pip install -e ".[jax]"`')
    bench = str(Path(__file__).resolve().parents[1] / "benchmarks")
    proc = subprocess.run([sys.executable, "-c", _JAX_CHILD, bench,
                           json.dumps([x.tolist() for x in STATES])],
                          capture_output=True, text=True, timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


@pytest.mark.parametrize("kind", ["closed_form", "autodiff"])
def test_jax_peers_match_msrm_sym_at_and_near_kappa_zero(jax_peers, kind):
    """Reproduces the bug of the earlier JAX peer: its tips divided by kappa, so M and h were
    NaN at kappa = 0 and lost digits near it. The kappa-safe peers give msrm_sym's M and h
    (relative 1e-12) at kappa = 0, 1e-9, -1e-6, away from 0 and where |theta| > 2."""
    model = ms.load()
    for x, (m, h) in zip(STATES, jax_peers[kind]):
        m, h = np.array(m), np.array(h)
        m_ref, h_ref = model.mass_matrix(x[:4]), model.bias_forces(x[:4], x[4:])
        assert np.max(np.abs(m - m_ref)) <= 1e-12 * np.max(np.abs(m_ref)), (kind, x)
        assert np.max(np.abs(h - h_ref)) <= 1e-12 * np.max(np.abs(h_ref)), (kind, x)


def test_plain_jax_peer_breaks_at_kappa_zero(jax_peers):
    """The plain sin/kappa row is what the fix avoids: NaN at kappa = 0 (so the batch, whose
    starts include kappa = 0, does not run it), right away from it."""
    m, h = (np.array(v) for v in jax_peers["plain"][1])  # STATES[1]: kappa_2 = 0 exactly
    assert np.isnan(m).any() or np.isnan(h).any()
    m = np.array(jax_peers["plain"][2][0])
    m_ref = ms.load().mass_matrix(STATES[2][:4])
    assert np.max(np.abs(m - m_ref)) <= 1e-12 * np.max(np.abs(m_ref))


def test_unknown_jax_model_is_refused(jax_peers):
    """A model name outside MODELS is a ValueError naming the choices."""
    assert "closed_form" in jax_peers["refused"]

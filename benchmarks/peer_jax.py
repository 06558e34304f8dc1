"""The JAX peers: the PD closed loop of closed_loop.py in jax.numpy, jit-compiled by XLA.

Three ways to get the model's M and h into JAX, each its own row (:data:`MODELS`):

* ``"closed_form"`` (the reference peer; JSRM, the closest soft-robot peer, lambdifies
  SymPy-derived closed forms into JAX too): SymPy derives one PCC module's rotation R and
  tip position p, their derivatives in (kappa, phi) and their first and second time
  derivatives along (kappa_dot, phi_dot) in closed form, ``lambdify(..., modules="jax",
  cse=True)`` turns them into JAX, and the chain rule composes the modules in scalar JAX
  operations: tip positions, Jacobians J_i, Jdot_i qd, M = sum m J^T J + lumped inertias,
  h = sum m J^T (Jdot qd) + springs - gravity (:func:`closed_form_terms`). The position is
  written without a division by kappa, l F_0(theta) and l theta G_0(theta) with the entire
  functions F_0 = sin(x)/x and G_0 = (1 - cos x)/x^2 and their derivative families
  (``peers.ArcF``, ``peers.ArcG``, ``peers.arc_function``: a power series below |x| = 2,
  the closed form above): the plain form gives NaN at kappa = 0 and loses every digit near it;
* ``"plain"``: the same with the plain sin(theta)/kappa, (1 - cos theta)/kappa closed form:
  what the peer costs without the kappa = 0 fix (only for starts away from kappa = 0; the
  batch, whose starts include kappa = 0, does not run it);
* ``"autodiff"`` (the earlier peer): the tip positions in ``jax.numpy`` (kappa-safe as
  above), tip Jacobians by ``jax.jacfwd``, Jdot qd by two nested ``jax.jvp``, the same
  structured M and h.

The plant's acceleration: a Cholesky factorisation of M, for the closed forms written out for
the 4x4 matrix in scalar JAX operations (``solve="unrolled"``; ``"lapack"``:
``jax.scipy.linalg.cho_factor`` / ``cho_solve``, one LAPACK call each per RK4 stage, which
the autodiff peer uses). Fixed-step RK4 under ``jax.lax.scan``, float64
(``jax_enable_x64``), CPU jaxlib. The controller's M, h take ``params_controller`` and the
plant's ``params_plant`` (model mismatch, as msrm_sym's like-for-like build). One rollout
is ``jax.jit(rollout)``; a batch of independent plants ``jax.jit(jax.vmap(final_state))``
(one controller model, a plant and a start state per row, only the final states returned, as
msrm_sym's batch). XLA compiles each on its first call: that time is reported as the peer's
compile time. bench_peers.py runs the section on one core (``timing.one_core``): XLA's
thunk executor otherwise spreads each step's small kernels over a thread pool, whose work
stealing the measurements of benchmarks/README.md (section 3) found costly.

JAX is an optional peer (about 600 MB, the extra ``jax`` of pyproject.toml, not part of
``dev``): :func:`available` says why it is skipped.
"""

from __future__ import annotations

import time

import numpy as np
from closed_loop import DT, KD, KP, NQ, Q_REF, STEPS, X0

#: The ways to build M and h (module docstring), the first the reference peer.
MODELS = ("closed_form", "plain", "autodiff")
#: The solves of the plant's M for the closed forms: the written-out 4x4 Cholesky (the
#: default: no LAPACK call per RK4 stage) and jax.scipy.linalg.cho_solve.
CLOSED_FORM_SOLVES = ("unrolled", "lapack")


def available() -> str | None:
    """None when jax imports, else the reason the JAX rows are skipped."""
    try:
        import jax  # noqa: F401
    except ImportError as exc:
        return (f"jax not installed ({exc}); the optional extra `jax` adds the rows: "
                "`.venv/bin/pip install -e \".[jax]\"` (about 600 MB, not in `dev`)")
    return None


def _autodiff_model(jnp, jax):
    """(q, qd, p) -> (M, h) of the 2-module peer model by automatic differentiation,
    p = [m, l, k_psi, k_phi, J_psi, J_phi] * n + [g] (peers.peer_parameters)."""
    import peers

    n = NQ // 2

    def tips(q, p):
        rot, pos, out = jnp.eye(3), jnp.zeros(3), []
        for i in range(n):
            kappa, phi, length = q[2 * i], q[2 * i + 1], p[6 * i + 1]
            theta = kappa * length
            c, s, cp, sph = jnp.cos(theta), jnp.sin(theta), jnp.cos(phi), jnp.sin(phi)
            r_i = jnp.array([
                [cp**2 * (c - 1) + 1, sph * cp * (c - 1), cp * s],
                [sph * cp * (c - 1), cp**2 * (1 - c) + c, sph * s],
                [-cp * s, -sph * s, c]])
            # (1 - cos theta) / kappa and sin(theta) / kappa without dividing by kappa
            versine = length * theta * peers.arc_function("G", 0, theta, jnp)
            p_i = jnp.array([cp * versine, sph * versine,
                             length * peers.arc_function("F", 0, theta, jnp)])
            pos = pos + rot @ p_i
            rot = rot @ r_i
            out.append(pos)
        return out

    def stacked(q, p):
        return jnp.stack(tips(q, p))  # (n, 3)

    def mass_and_bias(q, qd, p):
        # Structured Euler-Lagrange terms of point masses (as msrm_sym's dynamics.py): with
        # J_i = d tip_i / dq, M = sum m J_i^T J_i + lumped inertias and the bias
        # sum m J_i^T (Jdot_i qd) + springs - gravity, Jdot_i qd the second directional
        # derivative of tip_i along qd (nested jvp); cheaper than jax.hessian of T.
        jac = jax.jacfwd(stacked)(q, p)  # (n, 3, nq)
        accel = jax.jvp(lambda qq: jax.jvp(lambda q3: stacked(q3, p), (qq,), (qd,))[1],
                        (q,), (qd,))[1]  # (n, 3)
        masses, lengths = p[0:6 * n:6], p[1:6 * n:6]
        k_psi, k_phi = p[2:6 * n:6], p[3:6 * n:6]
        j_psi, j_phi = p[4:6 * n:6], p[5:6 * n:6]
        lumped = jnp.stack([j_psi * lengths**2, j_phi], axis=1).reshape(-1)
        springs = jnp.stack([k_psi * lengths**2 * q[0::2], k_phi * q[1::2]], axis=1).reshape(-1)
        mass = jnp.einsum("i,ikq,ikr->qr", masses, jac, jac) + jnp.diag(lumped)
        bias = jnp.einsum("i,ikq,ik->q", masses, jac, accel) + springs \
            - p[-1] * jnp.einsum("i,iq->q", masses, jac[:, 2, :])
        return mass, bias

    return mass_and_bias


def _matvec(a, v):
    return [sum(a[r][c] * v[c] for c in range(3)) for r in range(3)]


def _matmul(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def _add(*vs):
    return [sum(parts) for parts in zip(*vs)]


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def closed_form_terms(jnp, entire: bool = True):
    """The closed form per module, composed by the chain rule: SymPy derives one module's
    R, p, their derivatives in (kappa, phi) and their first and second time derivatives
    along (kappa_dot, phi_dot) (at zero acceleration), lambdified into JAX; the tips,
    Jacobians and Jdot qd of the chain, M and h are products of those in scalar JAX code.

    Returns ``(terms, info)``: ``terms(q, qd, p)`` with q, qd sequences of NQ scalars and p
    the peers' parameter vector gives (M as NQ lists of NQ scalars, h as NQ scalars);
    ``info`` the derive / lambdify seconds and the module expressions' operation count
    before CSE. ``entire``: ``peers.pcc_module``'s kappa-safe position (False: the plain
    sin/kappa form).
    """
    import peers
    import sympy as sp

    t0 = time.perf_counter()
    kappa, phi, length, kd, fd = sp.symbols("kappa phi l kappa_dot phi_dot")
    rot, pos = peers.pcc_module(kappa, phi, length, entire=entire)
    parts = []
    for expr in (rot, pos):
        d_k, d_f = expr.diff(kappa), expr.diff(phi)
        rate = d_k * kd + d_f * fd
        second = rate.diff(kappa) * kd + rate.diff(phi) * fd
        parts += [expr, d_k, d_f, rate, second]
    flat_exprs = [e for m in parts for e in m]
    t1 = time.perf_counter()
    namespace = peers.arc_namespace(jnp)
    flat = sp.lambdify([kappa, phi, length, kd, fd], flat_exprs, modules=[namespace, "jax"],
                       cse=True)
    t2 = time.perf_counter()
    n = NQ // 2

    def local(k, f, ln, kdot, fdot):
        v = flat(k, f, ln, kdot, fdot)
        mats = [[v[9 * i + 3 * r:9 * i + 3 * r + 3] for r in range(3)] for i in range(5)]
        vecs = [v[45 + 3 * i:48 + 3 * i] for i in range(5)]
        return mats, vecs  # [R, dR/dkappa, dR/dphi, Rdot, Rddot], the same of p

    def terms(q, qd, p):
        rw = pw = rwd = pwd = rwdd = pwdd = None  # world frame of the module base
        jac_cols, accels = [], []  # per tip: its 2n Jacobian columns, its Jdot qd
        frames = []  # per module: (base rotation, local R, dR/dq_a, dp/dq_a)
        for i in range(n):
            (r, dr_k, dr_f, rd, rdd), (pl, dp_k, dp_f, pd_, pdd) = local(
                q[2 * i], q[2 * i + 1], p[6 * i + 1], qd[2 * i], qd[2 * i + 1])
            if rw is None:  # the base: identity rotation, no motion
                pw_new, pwd_new, pwdd_new = pl, pd_, pdd
                rw_new, rwd_new, rwdd_new = r, rd, rdd
            else:
                pw_new = _add(pw, _matvec(rw, pl))
                pwd_new = _add(pwd, _matvec(rwd, pl), _matvec(rw, pd_))
                pwdd_new = _add(pwdd, _matvec(rwdd, pl), [2 * e for e in _matvec(rwd, pd_)],
                                _matvec(rw, pdd))
                rw_new = _matmul(rw, r)
                rwd_new = [[a + b for a, b in zip(x, y)]
                           for x, y in zip(_matmul(rwd, r), _matmul(rw, rd))]
                rwdd_new = [[a + 2 * b + c for a, b, c in zip(x, y, z)]
                            for x, y, z in zip(_matmul(rwdd, r), _matmul(rwd, rd),
                                               _matmul(rw, rdd))]
            frames.append((rw, r, (dr_k, dr_f), (dp_k, dp_f), pl))
            rw, pw, rwd, pwd, rwdd, pwdd = rw_new, pw_new, rwd_new, pwd_new, rwdd_new, pwdd_new
            accels.append(pwdd)
            cols = []
            for j in range(n):  # d tip_i / d q_(j, a): a tangent through modules j..i
                for a in range(2):
                    if j > i:
                        cols.append(None)
                        continue
                    base, _, d_r, d_p, _ = frames[j]
                    dr_, dp_ = (d_r[a], d_p[a]) if base is None else \
                        (_matmul(base, d_r[a]), _matvec(base, d_p[a]))
                    for k in range(j + 1, i + 1):
                        r_k, p_k = frames[k][1], frames[k][4]
                        dp_ = _add(dp_, _matvec(dr_, p_k))
                        if k < i:
                            dr_ = _matmul(dr_, r_k)
                    cols.append(dp_)
            jac_cols.append(cols)
        g = p[-1]
        mass = [[0.0] * NQ for _ in range(NQ)]
        bias = [0.0] * NQ
        for i in range(n):
            m_i, cols = p[6 * i], jac_cols[i]
            for r_ in range(NQ):
                if cols[r_] is None:
                    continue
                bias[r_] = bias[r_] + m_i * (_dot(cols[r_], accels[i]) - g * cols[r_][2])
                for c_ in range(r_, NQ):
                    if cols[c_] is not None:
                        mass[r_][c_] = mass[r_][c_] + m_i * _dot(cols[r_], cols[c_])
        for i in range(n):
            ln, k_psi, k_phi, j_psi, j_phi = (p[6 * i + k] for k in (1, 2, 3, 4, 5))
            mass[2 * i][2 * i] = mass[2 * i][2 * i] + j_psi * ln**2
            mass[2 * i + 1][2 * i + 1] = mass[2 * i + 1][2 * i + 1] + j_phi
            bias[2 * i] = bias[2 * i] + k_psi * ln**2 * q[2 * i]
            bias[2 * i + 1] = bias[2 * i + 1] + k_phi * q[2 * i + 1]
        for r_ in range(NQ):
            for c_ in range(r_):
                mass[r_][c_] = mass[c_][r_]
        return mass, bias

    return terms, {"derive_s": t1 - t0, "lambdify_s": t2 - t1,
                   "count_ops": int(sp.count_ops(flat_exprs))}


def cholesky_solve(a, b, jnp):
    """x with a x = b for a symmetric positive definite a (NQ lists of NQ scalars) and b
    (NQ scalars): the Cholesky factor a = L L^T and two triangular solves, written out."""
    n = len(b)
    low = [[None] * n for _ in range(n)]
    for j in range(n):
        low[j][j] = jnp.sqrt(a[j][j] - sum(low[j][k] ** 2 for k in range(j)))
        for i in range(j + 1, n):
            low[i][j] = (a[i][j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
    y = [None] * n
    for i in range(n):
        y[i] = (b[i] - sum(low[i][k] * y[k] for k in range(i))) / low[i][i]
    x = [None] * n
    for i in reversed(range(n)):
        x[i] = (y[i] - sum(low[k][i] * x[k] for k in range(i + 1, n))) / low[i][i]
    return x


class JaxPD:
    """jit(rollout) and jit(vmap(final_state)) of the PD closed loop; compile times measured.

    ``model``: one of :data:`MODELS`; ``solve`` (the closed forms): one of
    :data:`CLOSED_FORM_SOLVES`.
    """

    def __init__(self, model: str = "closed_form", solve: str = "unrolled"):
        import jax

        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp
        import jax.scipy.linalg  # noqa: F401  (cho_factor, cho_solve)

        if model not in MODELS:
            raise ValueError(f"model must be one of {MODELS}, got {model!r}")
        if solve not in CLOSED_FORM_SOLVES:
            raise ValueError(f"solve must be one of {CLOSED_FORM_SOLVES}, got {solve!r}")
        self.jax, self.jnp, self.model, self.solve = jax, jnp, model, solve
        self.info: dict = {}
        q_ref = jnp.asarray(Q_REF)

        def lapack_solve(m, rhs):
            # M is symmetric positive definite: Cholesky, as msrm_sym's LDL^T (measured 1.5x
            # faster per step than jnp.linalg.solve's LU, single and vmapped)
            return jax.scipy.linalg.cho_solve(jax.scipy.linalg.cho_factor(m), rhs)

        if model == "autodiff":
            mass_and_bias = _autodiff_model(jnp, jax)

            def deriv(x, pc, pp):
                q, qd = x[:NQ], x[NQ:]
                m, h = mass_and_bias(q, qd, pc)  # controller (its own model)
                tau = m @ (-KP * (q - q_ref) - KD * qd) + h
                m_p, h_p = mass_and_bias(q, qd, pp)  # plant
                return jnp.concatenate([qd, lapack_solve(m_p, tau - h_p)])
        else:
            terms, self.info = closed_form_terms(jnp, entire=model == "closed_form")

            def mass_and_bias(q, qd, p):
                m, h = terms([q[i] for i in range(NQ)], [qd[i] for i in range(NQ)], p)
                return jnp.array(m), jnp.stack(h)

            def deriv(x, pc, pp):
                q, qd = [x[i] for i in range(NQ)], [x[NQ + i] for i in range(NQ)]
                m, h = terms(q, qd, pc)  # controller (its own model)
                u = [-KP * (q[i] - Q_REF[i]) - KD * qd[i] for i in range(NQ)]
                tau = [sum(m[i][j] * u[j] for j in range(NQ)) + h[i] for i in range(NQ)]
                m_p, h_p = terms(q, qd, pp)  # plant
                rhs = [tau[i] - h_p[i] for i in range(NQ)]
                if solve == "unrolled":
                    acc = cholesky_solve(m_p, rhs, jnp)
                else:
                    acc = list(lapack_solve(jnp.array(m_p), jnp.stack(rhs)))
                return jnp.stack(qd + acc)

        def step(x, pc, pp):
            k1 = deriv(x, pc, pp)
            k2 = deriv(x + DT / 2 * k1, pc, pp)
            k3 = deriv(x + DT / 2 * k2, pc, pp)
            k4 = deriv(x + DT * k3, pc, pp)
            return x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        def rollout(x0, pc, pp):
            def body(x, _):
                x_next = step(x, pc, pp)
                return x_next, x_next

            _, traj = jax.lax.scan(body, x0, None, length=STEPS)
            return jnp.concatenate([x0[None, :], traj])

        def final_state(x0, pc, pp):
            return jax.lax.fori_loop(0, STEPS, lambda _, x: step(x, pc, pp), x0)

        self._mass_and_bias = jax.jit(mass_and_bias)
        self._single = jax.jit(rollout)
        self._batch = jax.jit(jax.vmap(final_state, in_axes=(0, None, 0)))
        self.compile_s: dict[str, float] = {}

    def mass_and_bias(self, q: np.ndarray, qd: np.ndarray, p: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """M (NQ, NQ) and h (NQ,) at one state, with the peers' parameter vector ``p``."""
        m, h = self._mass_and_bias(self.jnp.asarray(q), self.jnp.asarray(qd),
                                   self.jnp.asarray(p))
        return np.asarray(m), np.asarray(h)

    def compile_single(self, pc: np.ndarray, pp: np.ndarray) -> float:
        """Seconds of the first call (trace + XLA compile + one run)."""
        t0 = time.perf_counter()
        self.rollout(pc, pp)
        self.compile_s["single"] = time.perf_counter() - t0
        return self.compile_s["single"]

    def compile_batch(self, x0s: np.ndarray, pc: np.ndarray, pps: np.ndarray) -> float:
        """Seconds of the batch's first call (trace + XLA compile + one run)."""
        t0 = time.perf_counter()
        self.batch(x0s, pc, pps)
        self.compile_s["batch"] = time.perf_counter() - t0
        return self.compile_s["batch"]

    def rollout(self, pc: np.ndarray, pp: np.ndarray, x0: np.ndarray = X0) -> np.ndarray:
        """Trajectory (STEPS + 1, 2 NQ) with the controller's and the plant's parameters."""
        jnp = self.jnp
        out = self._single(jnp.asarray(x0), jnp.asarray(pc), jnp.asarray(pp))
        return np.asarray(out.block_until_ready())

    def batch(self, x0s: np.ndarray, pc: np.ndarray, pps: np.ndarray) -> np.ndarray:
        """Final states (B, 2 NQ) of B independent plants (``pps`` (B, n_par), start states
        ``x0s`` (B, 2 NQ)) under one controller model ``pc``."""
        jnp = self.jnp
        out = self._batch(jnp.asarray(x0s), jnp.asarray(pc), jnp.asarray(pps))
        return np.asarray(out.block_until_ready())

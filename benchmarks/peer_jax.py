"""The JAX peer: the PD closed loop of closed_loop.py written in jax.numpy, jit-compiled by XLA.

The way JAX-based soft-robot simulators are written: the same plain PCC closed form as the
SymPy and PyDy peers (peers.py: sin(theta)/kappa, lumped mass at each module tip), the
tip Jacobians by ``jax.jacfwd`` and the structured M = sum m J^T J (+ lumped inertias) and
bias forces (``jax.jvp`` twice for Jdot qd), as msrm_sym's dynamics.py; the plant's
acceleration by a Cholesky solve of M (``jax.scipy.linalg.cho_solve``); fixed-step RK4
under ``jax.lax.scan``; float64 (``jax_enable_x64``); CPU jaxlib.
The controller's M, h take ``params_controller`` and the plant's ``params_plant`` (model
mismatch, as msrm_sym's like-for-like build). One rollout is ``jax.jit(rollout)``; a batch of
independent plants is ``jax.jit(jax.vmap(final_state))`` (one controller model, a plant per
row, only the final states returned, as msrm_sym's batch). XLA compiles each on its first
call: that time is reported as the peer's compile time.

JAX is an optional peer (about 600 MB, the extra ``jax`` of pyproject.toml, not part of
``dev``): :func:`available` says why it is skipped.
"""

from __future__ import annotations

import time

import numpy as np
from closed_loop import DT, KD, KP, NQ, Q_REF, STEPS, X0


def available() -> str | None:
    """None when jax imports, else the reason the JAX rows are skipped."""
    try:
        import jax  # noqa: F401
    except ImportError as exc:
        return (f"jax not installed ({exc}); the optional extra `jax` adds the rows: "
                "`.venv/bin/pip install -e \".[jax]\"` (about 600 MB, not in `dev`)")
    return None


def _model(jnp, jax):
    """(q, qd, p) -> (M, h) of the 2-module peer model, p = [m, l, k_psi, k_phi, J_psi,
    J_phi] * n + [g] (peers.peer_parameters)."""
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
            p_i = jnp.array([cp * (1 - c) / kappa, sph * (1 - c) / kappa, s / kappa])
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


class JaxPD:
    """jit(rollout) and jit(vmap(rollout)) of the PD closed loop; compile times measured."""

    def __init__(self):
        import jax

        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp
        import jax.scipy.linalg  # noqa: F401  (cho_factor, cho_solve)

        self.jax, self.jnp = jax, jnp
        mass_and_bias = _model(jnp, jax)
        q_ref = jnp.asarray(Q_REF)

        def deriv(x, pc, pp):
            q, qd = x[:NQ], x[NQ:]
            m, h = mass_and_bias(q, qd, pc)  # controller (its own model)
            tau = m @ (-KP * (q - q_ref) - KD * qd) + h
            m_p, h_p = mass_and_bias(q, qd, pp)  # plant
            # M is symmetric positive definite: Cholesky, as msrm_sym's LDL^T (measured 1.5x
            # faster per step than jnp.linalg.solve's LU, single and vmapped)
            acc = jax.scipy.linalg.cho_solve(jax.scipy.linalg.cho_factor(m_p), tau - h_p)
            return jnp.concatenate([qd, acc])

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

        self.mass_and_bias = jax.jit(mass_and_bias)
        self._single = jax.jit(rollout)
        self._batch = jax.jit(jax.vmap(final_state, in_axes=(0, None, 0)))
        self.compile_s: dict[str, float] = {}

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
        """Final states (B, 2 NQ) of B independent plants (``pps`` (B, n_par)) under one
        controller model ``pc``."""
        jnp = self.jnp
        out = self._batch(jnp.asarray(x0s), jnp.asarray(pc), jnp.asarray(pps))
        return np.asarray(out.block_until_ready())

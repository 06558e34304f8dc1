"""Theorem 2 left-hand sides (Eq. 28/33) of one profile as compiled CasADi functions.

Theorem 2 says the unloaded impedance model (Eq. 27, tau_e = 0) is uniformly globally
asymptotically stable if M_d, C_d, K_d are symmetric positive definite, continuously
differentiable, and a constant ``alpha > 0`` exists with, for all t,

* condition 1: ``Mdot + alpha M - C <= 0``
* condition 2: ``(alpha^2 + 2 alpha) Mdot - alpha Mddot + alpha Cdot + Kdot - 2 alpha K <= 0``

(``form="paper"``, as printed). :func:`check_impedance` evaluates both on a time grid over
``[0, t_end]``, with all time derivatives by CasADi AD of the profile expressions; for matrix
profiles a condition ``Q(t) <= 0`` means ``lambda_max(sym(Q(t))) <= 0`` (for scalar times
identity that is the scalar). It reports the maximum of each left-hand side, the time intervals
where it fails, the set of alpha for which both hold, and a verdict.

``form="derived"`` uses the conditions that the proof's own Lyapunov function gives.
Differentiating V of Eq. 29 along Eq. 27 with mu as in the proof gives
``Vdot = Xi_dot^T (Mdot/2 + alpha M - C) Xi_dot + 1/2 Xi^T (Kdot + alpha Cdot - alpha Mddot
- 2 alpha K) Xi`` (the cross term vanishes), so the derived conditions are

* ``Mdot/2 + alpha M - C <= 0`` and ``Kdot + alpha Cdot - alpha Mddot - 2 alpha K <= 0``.

Eq. 32 (and so Eq. 28/33) as printed carries an extra ``Mdot/2`` in condition 1 and an extra
``(alpha^2 + 2 alpha) Mdot`` in condition 2 (``control.impedance.lyapunov_derivative_eq32``
finds the same). For Table 2's
``C = Mdot + alpha M`` the derived condition 1 is ``-Mdot/2 <= 0``, which fails whenever M
decreases, for every alpha. The default stays the paper's form; the tests verify the derived
form symbolically (SymPy).

Tolerance: a condition holds at t when ``lhs <= RTOL (1 + alpha)^2 s(t)`` (RTOL = 1e-12), with
s(t) the sum of the magnitudes of the alpha-free profile terms (M, Mdot, Mddot, C, dC/dalpha,
Cdot, K, Kdot): condition 1 is identically zero for ``C = Mdot + alpha M`` and must not fail on
rounding, while the ends of intervals move by only ~1e-12 relative.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from ...control.profile_base import ImpedanceProfile, time_derivative

#: Condition forms: as printed in Eq. 28/33, or derived from V of Eq. 29 (module docstring).
CONDITION_FORMS: tuple[str, ...] = ("paper", "derived")
#: Relative tolerance of the conditions (module docstring).
RTOL: float = 1.0e-12

_EXPRESSIONS = {
    "paper": (
        "Mdot + alpha M - C <= 0",
        "(alpha^2 + 2 alpha) Mdot - alpha Mddot + alpha Cdot + Kdot - 2 alpha K <= 0",
    ),
    "derived": (
        "Mdot/2 + alpha M - C <= 0",
        "Kdot + alpha Cdot - alpha Mddot - 2 alpha K <= 0",
    ),
}


def _lambda_max(values: np.ndarray) -> np.ndarray:
    """(N,) scalars pass through; (N, n, n) -> largest eigenvalue of the symmetric part."""
    if values.ndim == 1:
        return values
    return np.linalg.eigvalsh(0.5 * (values + values.transpose(0, 2, 1)))[:, -1]


def _lambda_min(values: np.ndarray) -> np.ndarray:
    if values.ndim == 1:
        return values
    return np.linalg.eigvalsh(0.5 * (values + values.transpose(0, 2, 1)))[:, 0]


class _Theorem2:
    """Theorem 2 left-hand sides of one profile as compiled CasADi Functions of (t, alpha)."""

    def __init__(self, profile: ImpedanceProfile, form: str) -> None:
        t, a = ca.SX.sym("t"), ca.SX.sym("alpha")
        mass, damping, stiffness = profile.expressions(t, a)
        self.n = mass.shape[0]
        m_dot = time_derivative(mass, t)
        m_ddot = time_derivative(m_dot, t)
        c_dot = time_derivative(damping, t)
        k_dot = time_derivative(stiffness, t)
        if form == "paper":  # Eq. 28 / 33 as printed
            g1 = m_dot + a * mass - damping
            g2 = (a**2 + 2 * a) * m_dot - a * m_ddot + a * c_dot + k_dot - 2 * a * stiffness
        else:  # from V of Eq. 29 (module docstring)
            g1 = 0.5 * m_dot + a * mass - damping
            g2 = k_dot + a * c_dot - a * m_ddot - 2 * a * stiffness
        mu = stiffness + a * damping - a**2 * mass - a * m_dot

        def magnitude(x: ca.SX) -> ca.SX:
            return ca.fabs(x) if x.shape == (1, 1) else ca.norm_fro(x)

        alpha_free = [mass, m_dot, m_ddot, stiffness, k_dot]
        for expr in (damping, c_dot):  # C is affine in alpha: value at 0 and slope
            alpha_free += [ca.substitute(expr, a, ca.SX(0)), ca.jacobian(ca.vec(expr), a)]
        scale = sum(magnitude(x) for x in alpha_free)
        self.conditions = ca.Function("theorem2", [t, a], [g1, g2, scale])
        self.aux = ca.Function("theorem2_aux", [t, a], [mass, m_dot, damping, stiffness, mu])
        # Each condition is elementwise a polynomial of degree <= 2 in alpha (C is affine in
        # alpha by construction): its coefficients on the grid make alpha sweeps cheap.
        coefs = []
        for g in (g1, g2):
            d1 = time_derivative(g, a)
            d2 = time_derivative(d1, a)
            if ca.depends_on(d2, a):  # pragma: no cover - C is affine in alpha by design
                raise ValueError(f"profile {profile.name!r}: C must be affine in alpha")
            coefs += [0.5 * d2, ca.substitute(d1, a, ca.SX(0)), ca.substitute(g, a, ca.SX(0))]
        self.coefficients = ca.Function("theorem2_coefficients", [t], [*coefs, scale])
        self._maps: dict[tuple[str, int], ca.Function] = {}
        self._grid: np.ndarray | None = None
        self._grid_coefficients: list[np.ndarray] = []

    def grid_coefficients(self, grid: np.ndarray) -> list[np.ndarray]:
        """[a1, b1, c1, a2, b2, c2, s] on ``grid`` (cached): lhs_k = a_k alpha^2 + b_k alpha
        + c_k, each (N,) or (N, n, n); s (N,) the tolerance scale."""
        if self._grid is None or self._grid.shape != grid.shape or np.any(self._grid != grid):
            self._grid = grid.copy()
            self._grid_coefficients = self.evaluate(self.coefficients, grid)
        return self._grid_coefficients

    def grid_excess(self, grid: np.ndarray, alpha: float) -> tuple[np.ndarray, np.ndarray]:
        """lambda_max(lhs_k) - tolerance on ``grid`` for k = 1, 2, from the coefficients."""
        a1, b1, c1, a2, b2, c2, scale = self.grid_coefficients(grid)
        tol = RTOL * (1.0 + alpha) ** 2 * scale
        e1 = _lambda_max((a1 * alpha + b1) * alpha + c1) - tol
        e2 = _lambda_max((a2 * alpha + b2) * alpha + c2) - tol
        return e1, e2

    def evaluate(self, fun: ca.Function, times: np.ndarray, *args: float) -> list[np.ndarray]:
        """Outputs of one of the evaluator's functions on a time grid.

        Parameters
        ----------
        fun : casadi.Function
            ``coefficients``, ``conditions`` or ``aux`` of this evaluator.
        times : numpy.ndarray
            (N,) times [s].
        *args : float
            The function's scalar inputs after the time (e.g. alpha).

        Returns
        -------
        list of numpy.ndarray
            One per output: (N,) for scalars, (N, n, n) for matrices.
        """
        key = (fun.name(), times.size)
        mapped = self._maps.get(key)
        if mapped is None:
            mapped = fun.map(times.size)
            self._maps[key] = mapped
        outs = mapped(times.reshape(1, -1), *args)
        outs = outs if isinstance(outs, (list, tuple)) else [outs]
        result = []
        for out in outs:
            arr = np.asarray(out.full())
            rows = arr.shape[0]
            if rows == 1:
                result.append(arr.reshape(-1))
            else:
                result.append(arr.reshape(rows, times.size, rows).transpose(1, 0, 2))
        return result

    def excess(self, times: np.ndarray, alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lhs1, lhs2, tolerance) at ``times``: lambda_max of each left-hand side."""
        g1, g2, scale = self.evaluate(self.conditions, times, alpha)
        return _lambda_max(g1), _lambda_max(g2), RTOL * (1.0 + alpha) ** 2 * scale

    def condition_fun(self, k: int, alpha: float, excess: bool) -> Callable[[np.ndarray], Any]:
        def fun(times: np.ndarray) -> np.ndarray:
            lhs1, lhs2, tol = self.excess(times, alpha)
            lhs = (lhs1, lhs2)[k]
            return lhs - tol if excess else lhs

        return fun

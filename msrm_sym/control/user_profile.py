"""UserProfile: an impedance profile from arbitrary CasADi expressions of time."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca

from .profile_base import ImpedanceProfile, _positive_alpha, time_derivative

ProfileCallable = Callable[[ca.SX], Any]


class UserProfile(ImpedanceProfile):
    """Profile from arbitrary CasADi expressions of time.

    Parameters
    ----------
    mass, stiffness: ``f(t: SX) -> SX`` (or constants) for M_d(t) and K_d(t); scalars (times
        identity) or square matrices of one size (Theorem 2 wants them symmetric positive
        definite; the checker uses their symmetric part).
    damping: ``f(t) -> SX`` for C_d(t); or None, together with ``alpha``, for
        ``C = Mdot + alpha M`` (Mdot by CasADi AD).
    alpha: > 0. With ``damping=None`` it defines C; with an explicit damping it is only the
        check's fall-back alpha (default 1).
    name: label.

    Not a member of the parametric family: :meth:`parameter_vector` raises
    :class:`NotParametricError`, because the generated controller takes only the family's
    run-time vector; arbitrary expressions are structure and need their own code generation.
    """

    def __init__(
        self,
        mass: ProfileCallable | float,
        stiffness: ProfileCallable | float,
        damping: ProfileCallable | float | None = None,
        alpha: float | None = None,
        name: str = "user",
    ) -> None:
        if damping is None and alpha is None:
            raise ValueError(
                "UserProfile needs damping=C(t), or alpha for C = Mdot + alpha M"
            )
        self._mass = mass
        self._stiffness = stiffness
        self._damping = damping
        self.alpha = 1.0 if alpha is None else _positive_alpha(alpha)
        self.name = str(name)
        self._function()  # validate shapes and free symbols now, not at first use

    @property
    def damping_follows_alpha(self) -> bool:
        return self._damping is None

    @staticmethod
    def _call(fun: ProfileCallable | float, t: ca.SX, what: str) -> ca.SX:
        value = fun(t) if callable(fun) else fun
        try:
            return ca.SX(value)
        except (NotImplementedError, RuntimeError, TypeError) as exc:
            raise ValueError(
                f"user profile {what}(t) must give a CasADi SX expression, got {value!r}"
            ) from exc

    def expressions(self, t: ca.SX, alpha: Any = None) -> tuple[ca.SX, ca.SX, ca.SX]:
        mass = self._call(self._mass, t, "M")
        stiffness = self._call(self._stiffness, t, "K")
        if self._damping is None:
            damping = time_derivative(mass, t) + (self.alpha if alpha is None else alpha) * mass
        else:
            damping = self._call(self._damping, t, "C")
        shapes = {ex.shape for ex in (mass, damping, stiffness)}
        matrix_shapes = {s for s in shapes if s != (1, 1)}
        if any(r != c for r, c in shapes) or len(matrix_shapes) > 1:
            raise ValueError(
                f"user profile {self.name!r}: M, C, K must be scalars or square matrices of "
                f"one size, got shapes {sorted(shapes)}"
            )
        if matrix_shapes:  # a scalar next to matrices means scalar times identity
            eye = ca.SX.eye(next(iter(matrix_shapes))[0])
            mass, damping, stiffness = (
                ex * eye if ex.shape == (1, 1) else ex for ex in (mass, damping, stiffness)
            )
        return mass, damping, stiffness

    def with_alpha(self, alpha: float) -> UserProfile:
        return UserProfile(self._mass, self._stiffness, self._damping, alpha=alpha, name=self.name)

    def describe(self) -> str:
        damping = "Mdot + alpha M" if self._damping is None else "user C(t)"
        return f"M(t), K(t) user expressions, C = {damping}, alpha = {self.alpha:.6g}"
